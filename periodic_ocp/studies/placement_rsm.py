"""The response-surface placement study on any model ``evaluate(stations) -> (J_v, P_t)`` (seed 001 Sec. V–VI).

Rotor-agnostic: the flap rotor plugs in its fixed-placement optimal control as ``evaluate`` (the raw
objectives at one pair of flap stations, in any consistent units) and gets the paper's study:

1. the central composite design in the scaled variables, evaluated through ``map`` (the builtin, an
   executor's ``map`` or the study pipeline's resumable runner);
2. F_v, F_p = the raw values over those of the centre point (the initial configuration, Sec. V);
3. second-order surfaces (Eq. 15–16), stationary points, configurations A, B, C and the Pareto front
   (:func:`periodic_ocp.core.response_surface.analyse_placement`);
4. A, B, C re-evaluated with the model: RSM against analysis with the error in % (Tables 3–4 layout);
5. the model's own Hessian at each surface's stationary point by central differences (the check of
   the saddle/minimum verdicts of Sec. VI.B);
6. optionally the ε-constraint front of the model, ``epsilon_solve(ε, warm) -> result`` with the
   placement free, swept from the RSM's A (down), B (up) and C (down) and verified.

Points already evaluated are not evaluated again (A may coincide with a CCD point).  The summary
follows the CLI contract of the placement issue: ``ccd``, ``rsm``, ``configurations``, ``pareto``,
``hessian_check``, ``front`` and ``wall_time_s`` (the caller adds ``direct``).
"""
from __future__ import annotations

import time
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from ..core.epsilon_front import swept_front
from ..core.response_surface import (KNEE_RULE, MoveLimits, analyse_placement, central_composite, dominated_by,
                                     finite_difference_hessian)

__all__ = ["ModelEvaluations", "run_placement_rsm"]


class ModelEvaluations:
    """Memoised ``evaluate(stations) -> (J_v, P_t)`` over batches, each batch through ``map``."""

    def __init__(self, evaluate: Callable[[tuple], Sequence[float]], map: Callable = map,
                 log: Callable[[str], None] = print):
        self._evaluate, self._map, self._log = evaluate, map, log
        self.cache: dict[tuple, np.ndarray] = {}
        self.count = 0

    @staticmethod
    def key(stations) -> tuple:
        return tuple(round(float(s), 12) for s in stations)

    def __call__(self, stations_list) -> np.ndarray:
        keys = [self.key(s) for s in stations_list]
        todo = list(dict.fromkeys(k for k in keys if k not in self.cache))
        if todo:
            t0 = time.perf_counter()
            for k, v in zip(todo, self._map(self._evaluate, todo)):
                v = np.asarray(v, float).ravel()
                if v.size != 2 or not np.all(np.isfinite(v)):
                    raise ValueError(f"evaluate{k} must return two finite numbers (J_v, P_t), got {v}")
                self.cache[k] = v
            self.count += len(todo)
            self._log(f"  evaluated {len(todo)} placement(s) in {time.perf_counter() - t0:.1f} s")
        return np.array([self.cache[k] for k in keys])


def run_placement_rsm(evaluate: Callable[[tuple], Sequence[float]], limits: MoveLimits, *,
                      n_centre: int = 1, n_grid: int = 401, region: str = "box", fd_step: float | None = 0.25,
                      map: Callable = map, names: tuple[str, str] = ("F_v", "F_p"),
                      epsilon_solve: Callable[[float, Any], Any] | None = None,
                      epsilon_points: int = 12,
                      epsilon_summary: Callable[[Any], Mapping[str, Any]] | None = None,
                      epsilon_verify: Callable[[float, Any], Any] | None = None,
                      epsilon_finished: Mapping[str, Mapping[float, Any]] | None = None,
                      log: Callable[[str], None] = print) -> dict:
    """The whole response-surface study on ``evaluate``; returns the JSON-ready summary.

    ``epsilon_solve(ε, warm)`` solves min J_v s.t. P_t <= ε·P_t(initial) with the placement free; the
    warm start of its first call is the scaled ``x`` of an RSM configuration (a numpy vector), later
    ones the neighbour's result.  ``epsilon_summary(result)`` must return ``F_v``, ``F_p`` (normalised
    by the initial configuration's), ``stations`` and ``status``.  ``epsilon_finished`` maps a sweep
    name (``"A"``, ``"B"``, ``"C"``) to its solved ``{ε: result}`` to resume an interrupted front.

    The flap study's call (rotor API of ``rotor/flap_cases.py``; ``evaluate`` top level so that a
    process pool can pickle it, the rotor inputs read once per process)::

        def evaluate(stations):
            model, flaps, control, mu = _inputs()
            placed = [dataclasses.replace(f, station=float(s)) for f, s in zip(flaps, stations)]
            fr = build_flap_rotor(model, placed, control, mu)
            r = fr.solve_ocp(seed=fr.tmatrix().inputs)   # or fr.tmatrix() for the paper's controller
            return r.Jv, r.flap_power["P_t"]

        s = read_placement(problem.table("placement"))
        summary = run_placement_rsm(evaluate, s.limits, n_centre=s.centre_points, n_grid=s.grid,
                                    region=s.region, fd_step=s.fd_step, map=pool.map,
                                    epsilon_points=s.epsilon_points, epsilon_solve=..., ...)
    """
    t_start = time.perf_counter()
    ev = ModelEvaluations(evaluate, map, log)
    X = central_composite(limits.k, limits.alpha, n_centre)
    log(f"placement RSM: {len(X)}-point central composite design (alpha = {limits.alpha:.4f})")
    raw = ev(limits.to_physical(X))
    ref = raw[:1].copy()  # the centre: the initial configuration (Sec. V)
    if np.any(ref <= 0):
        raise ValueError(f"the initial configuration's objectives must be positive to normalise, got {ref[0]}")
    F = raw / ref
    t_ccd = time.perf_counter() - t_start
    rsm = analyse_placement(limits=limits, design=X, responses={names[0]: F[:, 0], names[1]: F[:, 1]},
                            n_grid=n_grid, region=region)
    out = rsm.to_dict()
    out["ccd"] = [{"x1": float(x[0]), "x2": float(x[1]), "stations": [float(s) for s in limits.to_physical(x)],
                   names[0]: float(f[0]), names[1]: float(f[1]), "raw": [float(v) for v in r],
                   "error_percent": {names[j]: float(rsm.fits[names[j]].errors_percent[i]) for j in range(2)}}
                  for i, (x, f, r) in enumerate(zip(X, F, raw))]
    # A, B, C with the model (Tables 3-4 layout)
    labels = list(rsm.configurations)
    Fc = ev([rsm.configurations[k].stations for k in labels]) / ref
    for k, f in zip(labels, Fc):
        c = out["configurations"][k]
        for j, nm in enumerate(names):
            c[nm] = float(f[j])
            c[f"{nm}_error_percent"] = 100.0 * (c[f"{nm}_rsm"] - f[j]) / f[j]
    # the model's Hessian at the surfaces' stationary points
    if fd_step is not None:
        out["hessian_check"] = {}
        for j, nm in enumerate(names):
            sp = rsm.stationary[nm]
            if not sp.inside:
                continue
            x0 = np.clip(sp.x, -limits.alpha + fd_step, limits.alpha - fd_step)
            fj = lambda x, j=j: float(ev([limits.to_physical(x)])[0, j] / ref[0, j])  # noqa: E731
            # the whole stencil as one batch through ``map`` (and the cache)
            batch = lambda _f, pts, j=j: list(ev([limits.to_physical(p) for p in pts])[:, j] / ref[0, j])  # noqa: E731
            g, H, lam, kind = finite_difference_hessian(fj, x0, fd_step, map=batch)
            out["hessian_check"][nm] = {
                "x": [float(v) for v in x0], "step": fd_step, "eigenvalues_model": [float(v) for v in lam],
                "kind_model": kind, "eigenvalues_rsm": [float(v) for v in sp.eigenvalues], "kind_rsm": sp.kind,
                "agree": kind == sp.kind, "gradient_model": [float(v) for v in g]}
    # the model's epsilon-constraint front
    if epsilon_solve is not None:
        if epsilon_summary is None:
            raise ValueError("run_placement_rsm: epsilon_solve needs epsilon_summary")
        c = rsm.configurations
        lo, hi = out["configurations"]["B"][names[1]], out["configurations"]["A"][names[1]]
        eps = np.linspace(lo, hi, epsilon_points)
        sweeps = {"A": ("down", c["A"].x), "B": ("up", c["B"].x)}
        if "C" in c and c["C"].rule != KNEE_RULE:   # a C at a front gap starts the branch past it
            sweeps["C"] = ("down", c["C"].x)
        pts = swept_front(epsilon_solve, eps, objective=lambda r: float(epsilon_summary(r)[names[0]]),
                          sweeps=sweeps, verify=epsilon_verify, finished=epsilon_finished,
                          describe=lambda r: ", ".join(f"{k}={v:.4g}" for k, v in epsilon_summary(r).items()
                                                       if isinstance(v, float)), log=log)
        out["pareto"] = []
        for p in pts:
            row = {"epsilon": p.epsilon, "sweep": p.branch}
            if p.error is not None:
                row.update(status="failed", error=p.error)
            else:
                s = dict(epsilon_summary(p.result))
                row.update(s, verification=p.verification,
                           dominated_by_ccd=bool(dominated_by([[s[names[0]], s[names[1]]]], F)[0]))
            out["pareto"].append(row)
    out["evaluations"] = ev.count
    out["wall_time_s"] = time.perf_counter() - t_start
    out["ccd_wall_time_s"] = t_ccd
    log(f"placement RSM: {ev.count} model evaluations, {out['wall_time_s']:.1f} s "
        f"(the nine-point design {t_ccd:.1f} s)")
    return out
