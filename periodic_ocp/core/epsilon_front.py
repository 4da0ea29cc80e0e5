"""ε-constraint Pareto fronts on callables: warm-started sweeps with verification (beyond seed 001).

The flap paper reads its Pareto front off response surfaces (Sec. VI.C); the true front of a model is
traced here by the ε-constraint method — minimise the first objective subject to the second
``<= ε`` for a sequence of ε — with any solver ``solve(epsilon, warm_start) -> result`` that raises
when it does not converge.  :func:`epsilon_constraint_front` runs one warm-started chain;
:func:`swept_front` runs several chains (from different starts, up or down in ε) and keeps the best
point per ε, because a single chain follows one local branch (shown on the paper's Eq. 17 surfaces,
``tests/test_response_surface.py``).  :func:`surface_epsilon_solver` is such a solver on response
surfaces (scipy SLSQP).
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Mapping

import numpy as np
from scipy.optimize import minimize

from .response_surface import QuadraticSurface

__all__ = ["FrontPoint", "epsilon_constraint_front", "swept_front", "surface_epsilon_solver"]


@dataclass
class FrontPoint:
    """One ε-constraint point: the budget, the solver's result, its check and the time it took."""

    epsilon: float
    result: Any = None
    verification: Any = None
    error: str | None = None
    wall_time_s: float = 0.0
    reused: bool = False
    branch: str = ""  # the sweep that produced it, in swept_front


def epsilon_constraint_front(solve: Callable[[float, Any], Any], epsilons: Iterable[float], *,
                             warm_start: Any = None,
                             verify: Callable[[float, Any], Any] | None = None,
                             describe: Callable[[Any], str] = lambda r: "",
                             finished: Mapping[float, Any] | None = None,
                             on_point: Callable[[FrontPoint], None] | None = None,
                             on_failure: str = "raise",
                             log: Callable[[str], None] = print) -> list[FrontPoint]:
    """Trace ``min f1 s.t. f2 <= ε`` over ``epsilons`` in the order given (beyond seed 001).

    ``solve(epsilon, warm_start) -> result`` must raise on a non-converged solve; the first point is
    started from ``warm_start``, every later one from its neighbour's result (the last successful
    one).  ``verify(epsilon, result)`` (e.g. a fixed-placement re-solve) may return a record or
    raise.  ``finished`` maps ε already solved (a resumed sweep) to their results, which are reused
    and still seed the next warm start.  ``on_point`` is called after every point (to write it at
    once).  One progress line per point.  ``on_failure="record"`` keeps going after a failure
    (recorded in ``error``, never as a number) instead of raising.
    """
    if on_failure not in ("raise", "record"):
        raise ValueError(f"on_failure must be 'raise' or 'record', got {on_failure!r}")
    eps = [float(e) for e in epsilons]
    if not eps:
        raise ValueError("epsilon_constraint_front: no epsilon given")
    finished = dict(finished or {})
    points: list[FrontPoint] = []
    start = warm_start
    for i, e in enumerate(eps, 1):
        t0 = time.perf_counter()
        p = FrontPoint(epsilon=e)
        try:
            if e in finished:
                p.result, p.reused = finished[e], True
            else:
                p.result = solve(e, start)
            if verify is not None and not p.reused:
                p.verification = verify(e, p.result)
            start = p.result
        except Exception as exc:
            if on_failure == "raise":
                raise
            p.error = f"{type(exc).__name__}: {exc}"[:300]
        p.wall_time_s = time.perf_counter() - t0
        points.append(p)
        if on_point is not None:
            on_point(p)
        status = "reused" if p.reused else ("FAILED " + p.error if p.error else describe(p.result))
        log(f"  [{i}/{len(eps)}] epsilon={e:.6g} {status} ({p.wall_time_s:.1f} s)")
    return points


def swept_front(solve: Callable[[float, Any], Any], epsilons: Iterable[float], *,
                objective: Callable[[Any], float], sweeps: Mapping[str, tuple[str, Any]],
                verify: Callable[[float, Any], Any] | None = None,
                describe: Callable[[Any], str] = lambda r: "",
                finished: Mapping[str, Mapping[float, Any]] | None = None,
                log: Callable[[str], None] = print) -> list[FrontPoint]:
    """ε-constraint front from several warm-started sweeps; per ε the lowest ``objective(result)``.

    A warm-started sweep follows one local branch: on a discontinuous front it carries its branch
    past the gap, where another branch dominates it, and near a saddle it may leave a start along
    the wrong descent direction (both seen on seed 001's Eq. 17 surfaces).  So ``sweeps`` maps a
    name to ``(direction, start)`` — ``"down"`` runs ε decreasing, ``"up"`` increasing, each chain
    warm-started from its neighbour (e.g. the RSM's A downward, B upward, C downward); failures are
    recorded, the best point per ε is kept and only then verified.  ``finished`` maps a sweep name
    to its already-solved ``{ε: result}`` (resume).  Returned in increasing ε; ``branch`` names the
    winning sweep.
    """
    eps = sorted({float(e) for e in epsilons})
    if not sweeps:
        raise ValueError("swept_front: no sweep given")
    runs = {}
    for name, (direction, start) in sweeps.items():
        if direction not in ("down", "up"):
            raise ValueError(f"swept_front: sweep {name!r}: direction must be 'down' or 'up', got {direction!r}")
        order = eps[::-1] if direction == "down" else eps
        log(f"sweep {name} ({direction}, {len(order)} points)")
        pts = epsilon_constraint_front(solve, order, warm_start=start, describe=describe,
                                       finished=(finished or {}).get(name), on_failure="record", log=log)
        for p in pts:
            p.branch = name
        runs[name] = {p.epsilon: p for p in pts}
    best = []
    for e in eps:
        cands = [r[e] for r in runs.values()]
        ok = [p for p in cands if p.error is None]
        if not ok:
            best.append(cands[0])
            continue
        p = min(ok, key=lambda q: float(objective(q.result)))
        if verify is not None:
            p.verification = verify(p.epsilon, p.result)
        best.append(p)
    wins = {name: sum(p.branch == name and p.error is None for p in best) for name in runs}
    log(f"swept front: points won per sweep {wins}, {sum(p.error is not None for p in best)} failed in every sweep")
    return best


def surface_epsilon_solver(objective: QuadraticSurface, constraint: QuadraticSurface, alpha: float,
                           ) -> Callable[[float, Any], np.ndarray]:
    """``solve(ε, x0)``: min ``objective`` s.t. ``constraint <= ε`` in the box ``[-alpha, alpha]^k``
    (scipy SLSQP with exact gradients), for :func:`epsilon_constraint_front` on response surfaces.
    A failed solve raises with SLSQP's status, message and iterations."""
    def solve(eps: float, x0) -> np.ndarray:
        x0 = np.zeros(objective.k) if x0 is None else np.clip(np.asarray(x0, float), -alpha, alpha)
        res = minimize(lambda z: float(objective(z)), x0, jac=objective.gradient, method="SLSQP",
                       bounds=[(-alpha, alpha)] * objective.k,
                       constraints=[{"type": "ineq", "fun": lambda z: eps - float(constraint(z)),
                                     "jac": lambda z: -constraint.gradient(z)}],
                       options={"ftol": 1e-12, "maxiter": 200})
        if not res.success or float(constraint(res.x)) > eps + 1e-8:
            raise RuntimeError(f"SLSQP status {res.status} ({res.message}) after {res.nit} iterations "
                               f"at epsilon = {eps:.6g}")
        return np.asarray(res.x, float)
    return solve
