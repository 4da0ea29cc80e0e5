"""The Python API in three functions: :func:`load` a problem, :func:`solve` one of its cases,
:func:`sweep` many on any executor.  All three are thin layers over the study pipeline
(:class:`~periodic_ocp.studies.problem.RotorProblem`, :class:`~periodic_ocp.studies.case.Case`,
:func:`~periodic_ocp.studies.runner.run_cases`), so a result from Python is the record
``periodic-ocp run`` writes for the same problem and case.
"""
from __future__ import annotations

from concurrent.futures import Executor
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping

from .studies.case import Case
from .studies.problem import RotorProblem
from .studies.record import CaseRecord

__all__ = ["load", "solve", "sweep"]


def load(path: str | Path, overrides: Mapping[str, Any] | None = None) -> RotorProblem:
    """Load and validate a problem file.

    Parameters
    ----------
    path : str or Path
        A TOML problem file (``problems/*.toml``); its ``include = [...]`` files are merged underneath.
    overrides : mapping, optional
        Dotted keys to change before validation, e.g. ``{"grid.n_elements": 12, "flight.mu": 0.3}``;
        a callable value is applied to the old value, ``None`` deletes the key (as
        :meth:`RotorProblem.with_overrides <periodic_ocp.studies.problem.RotorProblem.with_overrides>`).

    Returns
    -------
    RotorProblem
        Frozen and validated; ``.cases`` lists its ``[cases.NAME]`` as :class:`~periodic_ocp.Case`.

    Raises
    ------
    ConfigError
        One line naming the offending key (a missing file, bad TOML, a bad or unknown key).

    Examples
    --------
    >>> import periodic_ocp as po
    >>> p = po.load("problems/ch8_dampers.toml", {"grid.n_elements": 12})
    >>> p.kind, [c.name for c in p.cases][:3]
    ('semi_active', ['tmatrix', 'tmatrix_scaled', 'ocp'])
    >>> po.load("problems/ch8_dampers.toml", {"flight.mu": 0.7})
    Traceback (most recent call last):
    ...
    periodic_ocp.config.ConfigError: problems/ch8_dampers.toml (modified): flight.mu: must be < 0.5, got 0.7
    """
    return RotorProblem.load(path, overrides)


def _case(problem: RotorProblem, case: Case | str) -> Case:
    if isinstance(case, Case):
        return case
    names = [c.name for c in problem.cases]
    if case not in names:
        raise KeyError(f"{problem.source}: no case {case!r}; the problem has {', '.join(names)}")
    return problem.cases[names.index(case)]


def solve(problem: RotorProblem, case: Case | str, *, log: Callable[[str], None] | None = None) -> CaseRecord:
    """Run one case of a problem: the joint OCP or one of the baselines (T-matrix, non-gradient search).

    The method is the case's: ``"ocp"`` (one IPOPT solve of trim, response and the periodic device
    modulation with the limits as path constraints), ``"ocp_free"``, ``"tmatrix"`` /
    ``"tmatrix_scaled"`` (seed Eq. 3.3–3.5, scaled to the limits as §9.2.2), ``"ga"`` (§3.1.2) or
    ``"fixed"``.

    Parameters
    ----------
    problem : RotorProblem
        From :func:`load`; its ``kind`` needs a model adapter (``semi_active``).
    case : Case or str
        A case of the problem by name, or any :class:`~periodic_ocp.Case` (e.g.
        ``Case.make("ocp", {"lag_damper": [2, 3]}, 0.8)``).
    log : callable, optional
        Receives progress lines (default: silent).

    Returns
    -------
    CaseRecord
        ``Jz`` (vibration index, 100 = uncontrolled; DESIGN.md / seed Eq. 3.4), ``Ju``, ``J``, the N_b/rev
        hub loads in % of the steady thrust/torque (``hub_Np_percent``), the inputs in the seed's
        ΔP_n sin(nψ + φ_n) form [%, deg], ``solver`` (status, iterations), ``verification`` (OCP: re-solve
        and Newton shooting agree).

    Raises
    ------
    SolveError
        IPOPT did not converge (its status and iterations) — never a number.
    KeyError
        ``case`` names no case of the problem.

    Examples
    --------
    A two-mode (1F/1L), 12-element rotor with 2/rev flap and lag damping within ±80 %:

    >>> import periodic_ocp as po
    >>> p = po.load("problems/ch8_dampers.toml", {"grid.n_elements": 12, "model.mode_set": "1F/1L"})
    >>> rec = po.solve(p, "ocp")
    >>> rec.solver["status"], rec.verification["verified"], 0 < rec.Jz < 100
    ('Solve_Succeeded', True, True)
    """
    from .studies.runner import run_cases

    c = _case(problem, case)
    records = run_cases(problem, [c], log=log or (lambda m: None), errors="raise")
    return records[c.name]


def _points(points) -> list[tuple[RotorProblem, Case]]:
    out = []
    for pt in points:
        if isinstance(pt, RotorProblem):
            out += [(pt, c) for c in pt.cases]
        else:
            problem, case = pt
            out.append((problem, _case(problem, case)))
    return out


def sweep(points: Iterable, *, executor: Executor | None = None,
          log: Callable[[str], None] = print) -> list[CaseRecord]:
    """Solve many (problem, case) points, in parallel on any :class:`concurrent.futures.Executor`.

    Points that share a model (same problem, same model group of its adapter) are solved by one
    worker, which builds the model once.  For a resumable study of one problem use
    :func:`~periodic_ocp.studies.runner.run_cases` with ``out=``.

    Parameters
    ----------
    points : iterable
        ``(problem, case)`` pairs (``case`` a :class:`~periodic_ocp.Case` or a case name), or problems
        (each standing for all its cases).  Variants come from
        :meth:`~periodic_ocp.studies.problem.RotorProblem.with_overrides`.
    executor : concurrent.futures.Executor, optional
        ``ProcessPoolExecutor(2)``, or a ``dask.distributed`` client's ``client.get_executor()``;
        ``None`` runs in this process.
    log : callable
        Progress lines, one per finished point.

    Returns
    -------
    list of CaseRecord
        In point order.  A failed point is a record with ``error`` set (the status and iterations of
        a non-converged solve), never a number.

    Examples
    --------
    Two advance ratios of a two-mode, 12-element rotor, 2/rev lag damping within ±80 %:

    >>> import periodic_ocp as po
    >>> p = po.load("problems/ch8_dampers.toml", {"grid.n_elements": 12, "model.mode_set": "1F/1L"})
    >>> case = po.Case.make("ocp", {"lag_damper": [2]}, 0.8)
    >>> recs = po.sweep([(p.with_overrides({"flight.mu": mu}), case) for mu in (0.2, 0.35)], log=None)
    >>> [r.ok and r.Jz < 100 for r in recs]
    [True, True]
    """
    from concurrent.futures import as_completed

    from .studies.runner import adapter, case_fingerprint, run_group

    pts = _points(points)
    log = log or (lambda m: None)
    jobs: list = []        # (problem, [cases]) per model group
    where: list = []       # point -> (job, position)
    keys: dict = {}
    for p, c in pts:
        key = (p.fingerprint, adapter(p.kind).group_key(p, c))
        if key not in keys:
            keys[key] = len(jobs)
            jobs.append((p, []))
        j = keys[key]
        where.append((j, len(jobs[j][1])))
        jobs[j][1].append(c)
    done: dict = {}

    def finish(j: int, recs: list) -> None:
        done[j] = recs
        for r in recs:
            text = f"error: {r.error}" if r.error else adapter(r.kind).progress(r)
            log(f"[{sum(map(len, done.values()))}/{len(pts)}] {r.name}: {text}")

    if executor is None:
        for j, (p, cs) in enumerate(jobs):
            finish(j, run_group(p, cs, "record"))
    else:
        futures = {executor.submit(run_group, p, cs, "record"): j for j, (p, cs) in enumerate(jobs)}
        for fut in as_completed(futures):
            j = futures[fut]
            try:
                recs = fut.result()
            except Exception as exc:   # a worker that died: its points are errors, never numbers
                p, cs = jobs[j]
                recs = [CaseRecord(name=c.name, kind=p.kind, method=c.method, problem=p.source,
                                   fingerprint=case_fingerprint(p, c),
                                   error=f"worker failed: {type(exc).__name__}: {exc}"[:300]) for c in cs]
            finish(j, recs)
    return [done[j][k] for j, k in where]
