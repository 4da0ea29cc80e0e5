"""The one case runner: ``run_cases(problem, cases, executor=...)`` — resumable, fingerprinted, a
progress line per case, on any :class:`concurrent.futures.Executor` (a local process pool, or a
``dask.distributed`` client's ``Client.get_executor()``).  The CLI, every script and every sweep use it.

Resumable and fingerprinted: with ``out``, every finished case is written at once to
``out/cases/<name>.json`` together with its fingerprint (the problem's physics — every key but
``cases`` and ``title`` — and the case's fields).  A second run reuses a record only if its
fingerprint matches, so an interrupted study continues where it stopped and a changed problem or case
is recomputed, never mixed in.  Cases that are the same computation under different names (equal
:attr:`~.case.Case.fingerprint`) run once; the record is copied under each name.

Spawn-safe: a worker gets everything as arguments — the :class:`~.problem.RotorProblem` (pickled as
its data), the :class:`~.case.Case` objects of one model group and the model kind — and builds its
model itself; no module global is filled by a ``main()``.

Model adapters
--------------
A problem ``kind`` plugs in by an adapter object (registered in :data:`ADAPTERS`, ``"module:name"``)
with three methods — a new rotor kind (e.g. the trailing-edge flap rotor of issue 8) is a new adapter,
not a new runner:

``group_key(problem, case) -> hashable``
    cases with equal keys share one model (built once per worker);
``build(problem, case) -> model``
    the plant and its declared OCP (for the semi-active rotor a
    :class:`~periodic_ocp.rotor.semi_active.SemiActiveRotor` with its baseline solved);
``run(model, problem, case, log) -> CaseRecord``
    the case's method on the model, as a :class:`~.record.CaseRecord` (the flap rotor fills its
    optional fields ``Jv``, ``Jv_baseline``, ``flap_power``, ``flaps``, ``actuator``, ``voltage``);
``progress(record) -> str``
    the one-line progress text of a finished case.

A case that raises is recorded with ``error`` (``errors="record"``, the sweeps' default) or re-raised
(``errors="raise"``, the CLI: a non-converged solve is exit status 3); so are the cases of a worker that
died.  An interrupt (Ctrl-C, SIGTERM, an interrupted IPOPT solve) is never a failed case: the runner
cancels what has not started, terminates pool workers (:mod:`.execute`, the loop shared with
:func:`~.sweep.run_sweep`), says how many cases finished and where their records are, and re-raises
it (the CLI exits 130/143); the next run resumes from the records.
"""
from __future__ import annotations

import hashlib
import importlib
import json
import time
from dataclasses import replace
from concurrent.futures import Executor
from pathlib import Path
from typing import Callable, Iterable

from .case import Case
from .execute import run_tasks
from .output import json_default
from .problem import RotorProblem
from .record import CaseRecord

__all__ = ["run_cases", "ADAPTERS", "adapter", "case_fingerprint"]

#: problem kind -> "module:attribute" of its model adapter
ADAPTERS = {"semi_active": "periodic_ocp.studies.semi_active:ADAPTER",
            "isolator": "periodic_ocp.studies.isolator:ADAPTER",
            "rotor": "periodic_ocp.studies.rotor:ADAPTER",
            "flap_placement": "periodic_ocp.studies.flap_placement:ADAPTER",
            "flap_control": "periodic_ocp.studies.flap:ADAPTER"}


def adapter(kind: str):
    if kind not in ADAPTERS:
        raise ValueError(f"no model adapter for kind {kind!r} (known: {sorted(ADAPTERS)})")
    module, name = ADAPTERS[kind].split(":")
    return getattr(importlib.import_module(module), name)


def case_fingerprint(problem: RotorProblem, case: Case) -> str:
    return hashlib.sha1(f"{problem.physics_fingerprint()}:{case.fingerprint}".encode()).hexdigest()


def _run_one(ad, models: dict, problem: RotorProblem, case: Case, log, errors: str) -> CaseRecord:
    key = ad.group_key(problem, case)
    try:
        ts = time.perf_counter()
        if key not in models:
            models[key] = ad.build(problem, case)
        setup = time.perf_counter() - ts
        rec = ad.run(models[key], problem, case, log)
        rec.setup_s = setup
    except Exception as exc:   # an interrupted solve raises Interrupted (a KeyboardInterrupt): not here
        if errors == "raise":
            raise
        rec = CaseRecord(name=case.name, kind=problem.kind, method=case.method,
                         error=f"{type(exc).__name__}: {exc}"[:300])
    rec.problem = problem.source
    rec.fingerprint = case_fingerprint(problem, case)
    return rec


def run_group(problem: RotorProblem, cases: list, errors: str = "record") -> list:
    """Run ``cases`` (one model group) in this process; a top-level function for worker processes."""
    ad = adapter(problem.kind)
    models: dict = {}
    return [_run_one(ad, models, problem, c, lambda m: None, errors) for c in cases]


def _read_done(cdir: Path | None, problem: RotorProblem, case: Case) -> CaseRecord | None:
    if cdir is None:
        return None
    f = cdir / f"{case.name}.json"
    if not f.exists():
        return None
    try:
        rec = CaseRecord.from_dict(json.loads(f.read_text()))
    except (ValueError, TypeError):
        return None
    return rec if rec.fingerprint == case_fingerprint(problem, case) and rec.ok else None


def run_cases(problem: RotorProblem, cases: Iterable[Case] | None = None, *, out: Path | None = None,
              executor: Executor | None = None, log: Callable[[str], None] = print,
              errors: str = "record", compute: bool = True, workers: int = 1,
              timeout: float | None = None) -> dict:
    """Run ``cases`` (default: the problem file's) on ``problem``; return ``{name: CaseRecord}`` in
    case order.  ``out``: resume from and write to ``out/cases``; ``executor``: run the model groups
    in parallel on it (``None``: in this process, one model per group); ``compute=False``: only read
    the finished records (a report from what is on disk); ``workers``: a local pool of that many
    processes (crashed workers replaced, see :mod:`.execute`); ``timeout``: seconds per model group
    before it is recorded as timed out (local pool)."""
    if errors not in ("record", "raise"):
        raise ValueError(f"errors must be 'record' or 'raise', got {errors!r}")
    cases = list(problem.cases if cases is None else cases)
    names = [c.name for c in cases]
    if len(set(names)) != len(names):
        raise ValueError(f"case names must be unique: {names}")
    ad = adapter(problem.kind)
    cdir = None
    if out is not None:
        cdir = Path(out) / "cases"
        cdir.mkdir(parents=True, exist_ok=True)
    records: dict = {}
    todo, twins, first = [], {}, {}
    for c in cases:
        rec = _read_done(cdir, problem, c)
        if rec is not None:
            records[c.name] = rec
        elif c.fingerprint in first:     # the same computation under another name: run it once
            twins.setdefault(first[c.fingerprint], []).append(c.name)
        else:
            first[c.fingerprint] = c.name
            todo.append(c)
    n, done = len(cases), [len(records)]
    if records:
        log(f"{len(records)} of {n} cases already done (resumed from {cdir})")
    if not compute:
        return {name: records[name] for name in names if name in records}

    def finish(rec: CaseRecord):
        for twin in twins.get(rec.name, ()):
            finish(replace(rec, name=twin))
        records[rec.name] = rec
        done[0] += 1
        if cdir is not None:
            (cdir / f"{rec.name}.json").write_text(json.dumps(rec.to_dict(), indent=1, default=json_default))
        text = f"error: {rec.error}" if rec.error else ad.progress(rec)
        log(f"[{done[0]}/{n}] {rec.name}: {text}")

    try:
        if executor is None and workers <= 1 and timeout is None:   # here, one model per group
            models: dict = {}
            run_tasks(lambda c: [_run_one(ad, models, problem, c, log, errors)], [(c,) for c in todo],
                      lambda i, group, err: [finish(r) for r in group], errors="raise")
        else:
            groups: dict = {}
            for c in todo:
                groups.setdefault(ad.group_key(problem, c), []).append(c)
            groups = list(groups.values())

            def done_group(i, group, err):   # err: the worker died, timed out or could not unpickle
                for rec in group or [CaseRecord(name=c.name, kind=problem.kind, method=c.method,
                                                problem=problem.source, fingerprint=case_fingerprint(problem, c),
                                                error=f"worker failed: {err}"[:300]) for c in groups[i]]:
                    finish(rec)
            run_tasks(run_group, [(problem, g, errors) for g in groups], done_group, executor=executor,
                      workers=workers, timeout=timeout, errors=errors)
    except KeyboardInterrupt:
        where = f"; their records are in {cdir}" if cdir is not None else ""
        log(f"interrupted: {done[0]} of {n} cases finished{where}")
        raise
    return {name: records[name] for name in names}


def run_problem(problem, out: Path, log: Callable[[str], None] = print) -> tuple:
    """``periodic-ocp run`` of a kind whose every case goes through :func:`run_cases`: the
    RotorProblem of ``problem``, its records (``out/cases/*.json``, resumable) and the flat
    ``out/records.csv``.  A case that fails raises (the CLI's exit 2/3)."""
    from .problem import RotorProblem
    from .record import write_csv

    rp = RotorProblem.of(problem)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    records = run_cases(rp, out=out, log=log, errors="raise")
    write_csv(records, out / "records.csv")
    return rp, records


def model_summary(cfg: dict) -> dict:
    """The model block of a rotor summary: mode set, inflow model, grid."""
    return dict(mode_set=cfg["model"]["mode_set"], inflow=cfg["model"]["inflow"].name,
                grid=dict(n_elements=cfg["grid"].n_elements, degree=cfg["grid"].degree))
