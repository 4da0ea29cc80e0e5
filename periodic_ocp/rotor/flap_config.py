"""Read the flap tables of a problem file (``kind = "flap_control"``) into flaps, actuator and cases.

``[flaps]``            section data shared by the flaps (flap paper Table 1): ``chord_ratio`` (c_f/c,
                       0.20), ``mass_ratio`` (m_f/m0, 0.10), ``cg_aft_hinge`` (X_g^f as a fraction of
                       c_f, 0.20), ``span`` (0.06, Sec. VI), ``aerodynamics`` ("unsteady" (default:
                       the quasi-steady form moves the controlled 4/rev hub loads by up to 41 % of
                       their baseline, far beyond issue 8's 5 %) | "quasi_steady"), ``n_gauss`` (4)
``[flaps.NAME]``       ``station`` (centre x /R; inside the aerodynamic span, no overlap)
``[control]``          ``harmonics`` (2–5, Eq. 8; each ≥ 1: zero mean), ``delta_limit_deg`` (4),
                       ``delta_bound`` (true: |δ| ≤ delta_limit_deg is a constraint of the OCP and
                       the T-matrix scaling; false: the paper's unconstrained Eq. 9 controller,
                       delta_limit_deg then only the authority the answers are checked against),
                       ``beta`` (one per flap or one for all; 1e-6, see FlapRotor), ``perturbation_deg``
                       (0.5: T₀ step), ``iterations`` (3: Eq. 12 steps), ``power_budget_W`` (optional
                       OCP constraint on P_t), ``free_harmonics`` (8: ocp_free uses 1…8/rev)
``[flight]``           ``mu`` (0.30)
``[actuator]``         optional (issue 9): ``data`` (actuator data file, relative to the problem file or
                       ``problems/``), ``perturbation_V`` (10: T₀ step), ``harmonics`` of the voltage
                       (default [control] harmonics).  With it the inputs are voltages and each case
                       names its ``actuator`` ("linear" | "preisach" | "preisach_dynamic")
``[cases.NAME]``       ``method`` = "tmatrix" | "ocp" | "ocp_free"; optional ``power_budget_W``
Bad values raise a one-line :class:`~periodic_ocp.config.ConfigError` naming the key.
"""
from __future__ import annotations

import math

from ..config import Table
from .flaps import Flap, FlapError, FlapSection

__all__ = ["read_flaps", "read_control", "read_flap_cases", "delta_limit_of", "METHODS"]

METHODS = ("tmatrix", "ocp", "ocp_free")
#: the voltage actuators of a problem with an ``[actuator]`` table (issue 9); without it the flap
#: deflection itself is the input ("deflection")
ACTUATORS = ("linear", "preisach", "preisach_dynamic")


def read_flaps(t: Table) -> list[Flap]:
    aero = t.str("aerodynamics", "unsteady", choices=("quasi_steady", "unsteady"))
    kw = {}
    for key, default in (("chord_ratio", 0.20), ("mass_ratio", 0.10), ("cg_aft_hinge", 0.20), ("span", 0.06)):
        kw[key] = t.float(key, default)
    kw["n_gauss"] = t.int("n_gauss", 4, ge=1, le=12)
    try:
        sec = FlapSection(unsteady=aero == "unsteady", **kw)
    except FlapError as err:
        raise t.error(err.field, err.message) from None
    flaps = []
    for name, ft in _flap_tables(t).items():
        flaps.append(Flap(name, ft.float("station", gt=0.0, lt=1.0), sec))
        ft.done()
    if not flaps:
        raise t.error("NAME", "at least one flap [flaps.NAME] with a station is needed")
    t.done()
    return flaps


def _flap_tables(t: Table) -> dict:
    return {k: t.table(k) for k in t.keys() if isinstance(t._get(k, None), dict)}


def read_control(t: Table, n_flaps: int) -> dict:
    hs = t.ints("harmonics", [2, 3, 4, 5], min_length=1)
    if any(n <= 0 for n in hs) or len(set(hs)) != len(hs):
        raise t.error("harmonics", f"distinct harmonics >= 1 needed (zero-mean flap motion), got {hs}")
    beta = t.floats("beta", [1e-6], ge=0.0)
    if len(beta) not in (1, n_flaps):
        raise t.error("beta", f"one value or one per flap ({n_flaps}) needed, got {len(beta)}")
    if (beta[0] * n_flaps if len(beta) == 1 else sum(beta)) >= 1.0:
        raise t.error("beta", "the beta values must sum to less than 1 (Eq. 11)")
    out = dict(harmonics=tuple(hs), beta=beta, delta_limit_deg=t.float("delta_limit_deg", 4.0, gt=0.0, le=30.0),
               perturbation=math.radians(t.float("perturbation_deg", 0.5, gt=0.0, le=5.0)),
               iterations=t.int("iterations", 3, ge=1, le=20),
               power_budget_W=t.float("power_budget_W", None, gt=0.0),
               free_harmonics=t.int("free_harmonics", 8, ge=2, le=20),
               delta_bound=t.bool("delta_bound", True))
    t.done()
    return out


def delta_limit_of(control: dict) -> float | None:
    """The FlapRotor ``delta_limit_deg`` of a read ``[control]``: the bound, or None when
    ``delta_bound = false`` (unconstrained Eq. 9)."""
    return control["delta_limit_deg"] if control.get("delta_bound", True) else None


def read_flap_cases(problem: Table) -> dict:
    cases = {}
    for name, t in problem.named_tables("cases").items():
        cases[name] = dict(method=t.str("method", choices=METHODS), power_budget_W=t.float("power_budget_W", None, gt=0.0))
        if "actuator" in problem.keys():
            cases[name]["actuator"] = t.str("actuator", choices=ACTUATORS)
        t.done()
    if not cases:
        raise problem.error("cases", "at least one case [cases.NAME] with a method is needed")
    return cases


def flap_error(problem: Table, err: FlapError):
    """A FlapError of the geometry check as a ConfigError naming the problem-file key."""
    return problem.error(err.field, err.message)
