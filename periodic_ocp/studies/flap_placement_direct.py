"""Flap placement solved directly on the true model: the stations as NLP variables (beyond seed 001).

:func:`free_flap_rotor` is a :class:`~periodic_ocp.rotor.flap_rotor.FlapRotor` whose flap centres are
NLP parameters bounded by the move limits (Table 2); the flap loads are integrated on Gauss points
that move with x over the smooth spanwise modal basis (:class:`~periodic_ocp.rotor.flaps.SpanwiseShapes`),
so IPOPT sees true derivatives in x.

* :func:`direct_placement` — min J (Eq. 9, Jv + β|u|²) over (x1, x2, flap input, trim, response),
  optionally s.t. P_t ≤ a budget (the ε-constraint of the front); verified by the fixed-placement OCP
  of the FE model (``rotor/flap_cases.build_flap_rotor``) at the found stations.
* :func:`gradient_check` — d(J*)/dx from IPOPT's multipliers of the stations held fixed (the
  optimal-value sensitivity) against central differences of J* from fixed-station re-solves.
"""
from __future__ import annotations

import dataclasses
import time

import numpy as np

from ..rotor.flap_actuation import LinearFlapActuator
from ..rotor.flap_cases import build_flap_rotor
from ..rotor.flap_config import delta_limit_of
from ..rotor.flap_rotor import FlapRotor

__all__ = ["free_flap_rotor", "direct_placement", "gradient_check", "fixed_placement_ocp"]


def free_flap_rotor(cfg: dict, bounds, stations=None, mu: float | None = None) -> FlapRotor:
    """The flap rotor of a flap_placement configuration with its stations free inside ``bounds``
    (one (lower, upper) per flap), starting at ``stations`` (default: the problem's)."""
    m, c = cfg["model"], cfg["control"]
    mm = m["model"]
    flaps = cfg["flaps"] if stations is None else [dataclasses.replace(f, station=float(s))
                                                   for f, s in zip(cfg["flaps"], stations)]
    beta = c["beta"]
    fr = FlapRotor(m["blade"].fem, m["devices"], m["rotor"], m["aero"], mm["inflow"], cfg["mu"] if mu is None else mu,
                   flaps=flaps, actuator=LinearFlapActuator(tuple(c["harmonics"])),
                   delta_limit_deg=delta_limit_of(c), beta=beta[0] if len(beta) == 1 else beta,
                   mode_set=mm["mode_set"], grid=m["grid"], nonlinear=mm["nonlinear"], n_gauss=mm["n_gauss"],
                   options=m["solver"], station_bounds=bounds)
    fr.baseline()
    return fr


def fixed_placement_ocp(cfg: dict, stations, seed=None, mu: float | None = None):
    """The FE model's OCP at fixed ``stations`` (the placement study's evaluation), seeded by ``seed``."""
    placed = [dataclasses.replace(f, station=float(s)) for f, s in zip(cfg["flaps"], stations)]
    fr = build_flap_rotor(cfg["model"], placed, cfg["control"], cfg["mu"] if mu is None else mu)
    return fr, fr.solve_ocp(seed=seed)


def _summary(fr: FlapRotor, r, ref: dict) -> dict:
    J = fr.J(r.Z, r.inputs)
    return dict(stations=r.info["stations"], Jv=r.Jv, J=J, P_t=r.flap_power["P_t"], P_t_W=r.flap_power["P_t_W"],
                F_v=r.Jv / ref["Jv"], F_p=r.flap_power["P_t"] / ref["P_t"], F_J=J / ref["J"],
                status=r.info.get("status"), iterations=r.info.get("iterations"), wall_time_s=r.wall_time_s,
                power_budget_satisfied=r.info.get("power_budget_satisfied"))


def direct_placement(fr: FlapRotor, cfg: dict, ref: dict, *, power_budget: float | None = None, initial=None,
                     seed=None, verify: bool = True, log=print) -> tuple[dict, object]:
    """min J over the stations and the flap input on ``fr`` (:func:`free_flap_rotor`); ``ref``: the
    initial configuration's OCP ``Jv``, ``J``, ``P_t`` (normalisation).  Returns (summary, result)."""
    t0 = time.perf_counter()
    r = fr.solve_ocp(seed=seed, power_budget=power_budget, initial=initial)
    out = _summary(fr, r, ref)
    if verify:
        fe, rv = fixed_placement_ocp(cfg, out["stations"], seed=r.inputs)
        Jfe = fe.J(rv.Z, rv.inputs)
        out["verification"] = dict(method="FE-model fixed-placement OCP at the found stations",
                                   Jv=rv.Jv, J=Jfe, P_t=rv.flap_power["P_t"], F_v=rv.Jv / ref["Jv"],
                                   F_J=Jfe / ref["J"], F_p=rv.flap_power["P_t"] / ref["P_t"],
                                   J_rel_diff=float((Jfe - out["J"]) / out["J"]), status=rv.info.get("status"))
    out["wall_time_s"] = time.perf_counter() - t0
    log(f"direct placement: stations ({out['stations'][0]:.4f}, {out['stations'][1]:.4f}), F_J = {out['F_J']:.4f}, "
        f"F_v = {out['F_v']:.4f}, F_p = {out['F_p']:.4f} ({out['wall_time_s']:.0f} s)")
    return out, r


def _station_multiplier(fr: FlapRotor, sol) -> np.ndarray:
    """d(objective*)/d(stations) of a solve with the stations held fixed: −λ_x of their fixed bounds
    (IPOPT's bound multipliers; the objective is J / Jv_baseline of the free rotor's solve)."""
    sl = fr.ocp._built.wsl["p:flap_station"]
    return -np.asarray(sol._lam_x[sl], float)


def gradient_check(fr: FlapRotor, stations, start, h: float = 0.004) -> dict:
    """d(J*/Jv0)/dx at ``stations``: the multipliers of the stations fixed vs central differences of
    fixed-station re-solves (step ``h`` in R, warm-started from ``start``, a Solution)."""
    x0 = np.asarray(stations, float)
    r0 = fr.solve_ocp(stations=x0, initial=start)
    g_mult = _station_multiplier(fr, r0.rotor.solution)
    g_fd = np.zeros_like(x0)
    for i in range(x0.size):
        v = []
        for s in (1, -1):
            x = x0.copy()
            x[i] += s * h
            x[i] = np.clip(x[i], *fr.station_bounds[i])
            v.append((fr.solve_ocp(stations=x, initial=r0.rotor.solution).info["objective"], x[i]))
        g_fd[i] = (v[0][0] - v[1][0]) / (v[0][1] - v[1][1])
    return dict(stations=x0.tolist(), step=h, objective=r0.info["objective"], gradient_multiplier=g_mult.tolist(),
                gradient_fd=g_fd.tolist(),
                rel_diff=float(np.max(np.abs(g_mult - g_fd)) / max(np.max(np.abs(g_fd)), 1e-300)))
