"""The flap_control cases on one model: T-matrix, joint OCP (2–5/rev) and band-limited free OCP.

``build_flap_rotor`` makes a :class:`~.flap_rotor.FlapRotor` from the shared rotor-model tables;
``run_flap_cases`` solves the cases (the OCPs seeded by the T-matrix answer when one is run first),
verifies every OCP optimum (:meth:`FlapRotor.verify`) and returns one record per case
(:meth:`FlapRotor.record`).
"""
from __future__ import annotations

import numpy as np

from .flap_actuation import LinearFlapActuator
from .flap_rotor import FlapRotor

__all__ = ["build_flap_rotor", "run_flap_cases", "expand_inputs"]


def build_flap_rotor(model: dict, flaps, control: dict, mu: float, harmonics=None) -> FlapRotor:
    """``model``: blade, devices, rotor, aero, model, grid, solver (studies.rotor.read_rotor_model)."""
    m = model["model"]
    beta = control["beta"]
    return FlapRotor(model["blade"].fem, model["devices"], model["rotor"], model["aero"], m["inflow"], mu,
                     flaps=flaps, actuator=LinearFlapActuator(tuple(harmonics or control["harmonics"])),
                     delta_limit_deg=control["delta_limit_deg"], beta=beta[0] if len(beta) == 1 else beta,
                     mode_set=m["mode_set"], grid=model["grid"], nonlinear=m["nonlinear"], n_gauss=m["n_gauss"],
                     options=model["solver"])


def expand_inputs(u, src: FlapRotor, dst: FlapRotor) -> np.ndarray:
    """Inputs of ``src`` (its harmonics) written into ``dst``'s larger harmonic set (zeros elsewhere)."""
    hs, hd = list(src.actuator.harmonics), list(dst.actuator.harmonics)
    out = np.zeros(dst.n_inputs)
    u = np.asarray(u, float).ravel()
    for j in range(src.n_flaps):
        for i, n in enumerate(hs):
            if n in hd:
                k = hd.index(n)
                out[j * 2 * len(hd) + 2 * k: j * 2 * len(hd) + 2 * k + 2] = u[j * 2 * len(hs) + 2 * i: j * 2 * len(hs) + 2 * i + 2]
    return out


def run_flap_cases(model: dict, flaps, control: dict, mu: float, cases: dict, log=print) -> dict:
    fr = build_flap_rotor(model, flaps, control, mu)
    free = None
    b = fr.baseline()
    log(f"baseline: Jv0 = {b.Jv:.4e} (m0Ω²R² / m0Ω²R³ units), {b.wall_time_s:.1f} s")
    tm = None
    records = {}
    order = sorted(cases.items(), key=lambda kv: kv[1]["method"] != "tmatrix")  # T-matrix first: it seeds the OCPs
    for name, c in order:
        m = c["method"]
        budget_W = c.get("power_budget_W") or control.get("power_budget_W")
        if m == "tmatrix":
            r = fr.tmatrix(delta=control["perturbation"], iterations=control["iterations"])
            tm = r
            rec = fr.record(r, m)
            rec["tmatrix"] = dict(scale=r.info["scale"], history=r.info["history"],
                                  beta_sensitivity=fr.beta_sensitivity(r.info["T"], r.info["z0"],
                                                                       [1e-8, 1e-7, 1e-6, 1e-5, 1e-4]))
        else:
            rot = fr
            seed = None if tm is None else tm.inputs
            if m == "ocp_free":
                if free is None:
                    free = build_flap_rotor(model, flaps, control, mu,
                                            harmonics=range(1, control["free_harmonics"] + 1))
                rot = free
                seed = None if tm is None else expand_inputs(tm.inputs, fr, free)
            budget = None if budget_W is None else budget_W / rot.power_unit_W
            r = rot.solve_ocp(seed=seed, power_budget=budget)
            if tm is not None:
                r.response_solves += tm.response_solves
            rec = rot.record(r, m, rot.verify(r))
            rec["power_budget_W"] = budget_W
        records[name] = rec
        log(f"{name} ({m}): Jv/Jv0 = {rec['Jv_ratio']:.4f}, P_t = {rec['flap_power']['P_t_W']:.3f} W, "
            f"peak δ = {max(f['delta_peak_deg'] for f in rec['flaps']):.2f}°, {rec['wall_time_s']:.1f} s, "
            f"{rec['response_solves']} response solves")
    return records


def compare_aero_models(model: dict, flaps, control: dict, mu: float, u) -> dict:
    """4/rev hub loads of the same flap inputs with the quasi-steady and the unsteady (indicial)
    flap aerodynamics: the largest change of a component, in % of its quasi-steady amplitude and in %
    of its baseline amplitude (the issue's 5 % criterion for keeping the quasi-steady default)."""
    from dataclasses import replace

    from .hub_loads import HUB_COMPONENTS

    out = {}
    for kind in ("quasi_steady", "unsteady"):
        fl = [replace(f, section=replace(f.section, unsteady=kind == "unsteady")) for f in flaps]
        fr = build_flap_rotor(model, fl, control, mu)
        r = fr.evaluate(u)
        out[kind] = dict(hub_4p=r.rotor.hub_np_amplitude(), base=fr.baseline().rotor.hub_np_amplitude(),
                         Jv=r.Jv, P_t_W=r.flap_power["P_t_W"])
    q, s, b = out["quasi_steady"]["hub_4p"], out["unsteady"]["hub_4p"], out["quasi_steady"]["base"]
    return dict(hub_4p_quasi_steady=dict(zip(HUB_COMPONENTS, q.tolist())),
                hub_4p_unsteady=dict(zip(HUB_COMPONENTS, s.tolist())),
                max_change_percent_of_own=float(100 * np.max(np.abs(s - q) / q)),
                max_change_percent_of_baseline=float(100 * np.max(np.abs(s - q) / b)),
                Jv=dict(quasi_steady=out["quasi_steady"]["Jv"], unsteady=out["unsteady"]["Jv"]),
                P_t_W=dict(quasi_steady=out["quasi_steady"]["P_t_W"], unsteady=out["unsteady"]["P_t_W"]))
