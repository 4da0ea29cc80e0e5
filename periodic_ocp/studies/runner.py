"""The one case runner: ``run_cases(problem, cases, executor=...)`` — resumable, fingerprinted, a
progress line per case, on any :class:`concurrent.futures.Executor` (a local process pool, or a
``dask.distributed`` client's ``Client.get_executor()``).  The CLI, every script and every sweep use it.

Resumable and fingerprinted: with ``out``, every finished case is written at once to
``out/cases/<name>.json`` together with its fingerprint (the problem's physics — every key but
``cases`` and ``title`` — and the case's fields).  A second run reuses a record only if its
fingerprint matches, so an interrupted study continues where it stopped and a changed problem or case
is recomputed, never mixed in.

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
died.  An interrupt (Ctrl-C, or IPOPT's ``User_Requested_Stop``) is never a failed case: the runner
cancels what has not started, says how many cases finished and where their records are, and
re-raises ``KeyboardInterrupt`` (the CLI exits 130); the next run resumes from the records.
"""
from __future__ import annotations

import hashlib
import importlib
import json
import time
from concurrent.futures import Executor, as_completed
from pathlib import Path
from typing import Callable, Iterable

from .case import Case
from .output import json_default
from .problem import RotorProblem
from .record import CaseRecord

__all__ = ["run_cases", "ADAPTERS", "adapter", "case_fingerprint"]

#: problem kind -> "module:attribute" of its model adapter
ADAPTERS = {"semi_active": "periodic_ocp.studies.semi_active:ADAPTER",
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
    except Exception as exc:
        if _interrupted(exc):   # an interrupted solve is an interrupt, never a failed case
            raise KeyboardInterrupt(str(exc)) from exc
        if errors == "raise":
            raise
        rec = CaseRecord(name=case.name, kind=problem.kind, method=case.method,
                         error=f"{type(exc).__name__}: {exc}"[:300])
    rec.problem = problem.source
    rec.fingerprint = case_fingerprint(problem, case)
    return rec


def _interrupted(exc: BaseException) -> bool:
    """IPOPT's user-interrupt status (CasADi turns Ctrl-C inside a solve into it)."""
    stats = getattr(exc, "attempts", None) or []
    return any("User_Requested_Stop" in str(getattr(a, "status", "")) for a in stats)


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
              errors: str = "record", compute: bool = True) -> dict:
    """Run ``cases`` (default: the problem file's) on ``problem``; return ``{name: CaseRecord}`` in
    case order.  ``out``: resume from and write to ``out/cases``; ``executor``: run the model groups
    in parallel on it (``None``: in this process, one model per group); ``compute=False``: only read
    the finished records (a report from what is on disk)."""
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
    todo = []
    for c in cases:
        rec = _read_done(cdir, problem, c)
        if rec is not None:
            records[c.name] = rec
        else:
            todo.append(c)
    n, done = len(cases), [len(records)]
    if records:
        log(f"{len(records)} of {n} cases already done (resumed from {cdir})")
    if not compute:
        return {name: records[name] for name in names if name in records}

    def finish(rec: CaseRecord):
        records[rec.name] = rec
        done[0] += 1
        if cdir is not None:
            (cdir / f"{rec.name}.json").write_text(json.dumps(rec.to_dict(), indent=1, default=json_default))
        text = f"error: {rec.error}" if rec.error else ad.progress(rec)
        log(f"[{done[0]}/{n}] {rec.name}: {text}")

    futures: dict = {}
    try:
        if executor is None:
            models: dict = {}
            for c in todo:
                finish(_run_one(ad, models, problem, c, log, errors))
        else:
            groups: dict = {}
            for c in todo:
                groups.setdefault(ad.group_key(problem, c), []).append(c)
            futures = {executor.submit(run_group, problem, g, errors): g for g in groups.values()}
            for fut in as_completed(futures):
                try:
                    group = fut.result()
                except KeyboardInterrupt:
                    raise
                except Exception as exc:   # a worker that died (or could not unpickle): its cases are errors
                    if errors == "raise":
                        raise
                    group = [CaseRecord(name=c.name, kind=problem.kind, method=c.method, problem=problem.source,
                                        fingerprint=case_fingerprint(problem, c),
                                        error=f"worker failed: {type(exc).__name__}: {exc}"[:300])
                             for c in futures[fut]]
                for rec in group:
                    finish(rec)
    except KeyboardInterrupt:
        for fut in futures:
            fut.cancel()
        where = f"; their records are in {cdir}" if cdir is not None else ""
        log(f"interrupted: {done[0]} of {n} cases finished{where}")
        raise
    return {name: records[name] for name in names}
