"""periodic_ocp: optimal periodic semi-active/active control of helicopter rotor vibration.

The blade (or isolator) equations with periodic stiffness/damping modulation are posed as a periodic
collocation boundary-value problem in CasADi and solved by IPOPT jointly with trim; the seeds'
T-matrix, genetic-algorithm and adaptive controllers run on the same model as baselines.

The public API (every name in ``__all__``; documented in ``docs/``)::

    import periodic_ocp as po
    p = po.load("problems/ch8_dampers.toml", {"grid.n_elements": 24})   # validated, frozen
    ocp, tm = po.solve(p, "ocp"), po.solve(p, "tmatrix_scaled")          # CaseRecords
    print(ocp.Jz, tm.Jz)

Names are imported on first use, so ``import periodic_ocp`` stays cheap (the CLI's error paths do not
load CasADi).
"""
from __future__ import annotations

import importlib

__version__ = "0.1.0"

#: public name -> "module:attribute"
_PUBLIC = {
    # problems, cases, records and the three API functions
    "load": "periodic_ocp.api:load",
    "solve": "periodic_ocp.api:solve",
    "sweep": "periodic_ocp.api:sweep",
    "RotorProblem": "periodic_ocp.studies.problem:RotorProblem",
    "Case": "periodic_ocp.studies.case:Case",
    "CaseRecord": "periodic_ocp.studies.record:CaseRecord",
    "ConfigError": "periodic_ocp.config:ConfigError",
    "SolveError": "periodic_ocp.core.solver:SolveError",
    # baselines and the independent check, on any plant u -> z
    "tmatrix_control": "periodic_ocp.control.tmatrix:tmatrix_control",
    "nongradient_search": "periodic_ocp.control.search:nongradient_search",
    "verify": "periodic_ocp.control.verify:verify",
    # the Ch. 9 isolator
    "IsolatorParams": "periodic_ocp.isolator:IsolatorParams",
    "passive_transmissibility": "periodic_ocp.isolator:passive_transmissibility",
    "periodic_steady_state": "periodic_ocp.isolator:periodic_steady_state",
    "build_isolator_ocp": "periodic_ocp.isolator:build_isolator_ocp",
    # model pieces: blade, modes, devices, flaps, inflow, actuators
    "BladeProperties": "periodic_ocp.rotor.properties:BladeProperties",
    "uniform_blade": "periodic_ocp.rotor.properties:uniform_blade",
    "BladeFEM": "periodic_ocp.rotor.fem:BladeFEM",
    "rotating_modes": "periodic_ocp.rotor.modes:rotating_modes",
    "RootElementStiffness": "periodic_ocp.rotor.devices:RootElementStiffness",
    "DualSpring": "periodic_ocp.rotor.devices:DualSpring",
    "SingleSpring": "periodic_ocp.rotor.devices:SingleSpring",
    "TorsionSpring": "periodic_ocp.rotor.devices:TorsionSpring",
    "Damper": "periodic_ocp.rotor.devices:Damper",
    "Flap": "periodic_ocp.rotor.flaps:Flap",
    "FlapSet": "periodic_ocp.rotor.flaps:FlapSet",
    "UniformInflow": "periodic_ocp.rotor.inflow:UniformInflow",
    "DreesInflow": "periodic_ocp.rotor.inflow:DreesInflow",
    "inflow_model": "periodic_ocp.rotor.inflow:inflow_model",
    "build_actuator": "periodic_ocp.actuators.data:build_actuator",
    "LinearActuator": "periodic_ocp.actuators.model:LinearActuator",
}

__all__ = sorted(_PUBLIC)


def __getattr__(name: str):
    if name not in _PUBLIC:
        raise AttributeError(f"module 'periodic_ocp' has no attribute {name!r}")
    module, attr = _PUBLIC[name].split(":")
    value = getattr(importlib.import_module(module), attr)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_PUBLIC))
