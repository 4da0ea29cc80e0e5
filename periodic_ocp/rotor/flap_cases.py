"""Flap rotors from the shared rotor-model tables, and helpers of the flap_control cases.

``build_flap_rotor`` makes a :class:`~.flap_rotor.FlapRotor`; ``expand_inputs`` carries 2–5/rev
inputs into a larger harmonic set (the ``ocp_free`` seed); ``compare_aero_models`` is the
quasi-steady/unsteady check.  The cases themselves run on the study pipeline
(:mod:`periodic_ocp.studies.flap`'s adapter through :func:`~periodic_ocp.studies.runner.run_cases`).
"""
from __future__ import annotations

import numpy as np

from .flap_actuation import LinearFlapActuator
from .flap_config import delta_limit_of
from .flap_rotor import FlapRotor

__all__ = ["build_flap_rotor", "expand_inputs", "compare_aero_models"]


def build_flap_rotor(model: dict, flaps, control: dict, mu: float, harmonics=None, *, actuator=None,
                     beta=None) -> FlapRotor:
    """``model``: blade, devices, rotor, aero, model, grid, solver (studies.rotor.read_rotor_model);
    ``actuator``: the flap-input model (default the deflection's own ``harmonics``); ``beta``: β of
    Eq. 9 in the actuator's input units (default ``control["beta"]``)."""
    m = model["model"]
    beta = control["beta"] if beta is None else list(np.ravel(beta))
    act = actuator or LinearFlapActuator(tuple(harmonics or control["harmonics"]))
    inflow = m["inflow"]
    if getattr(inflow, "data_size", 0):   # a wake's field is per rotor (each couples its own wake)
        import copy

        inflow = copy.deepcopy(inflow)
    return FlapRotor(model["blade"].fem, model["devices"], model["rotor"], model["aero"], inflow, mu,
                     flaps=flaps, actuator=act,
                     delta_limit_deg=delta_limit_of(control), beta=beta[0] if len(beta) == 1 else beta,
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
