"""Read the rotor-model tables of a problem file: ``[aero]``, ``[model]``, ``[grid]``, ``[solver]``.

The blade (``[blade]``, ``[devices.*]``) is read by :mod:`.blade_config`, the rotor/vehicle data
(``[rotor]``, ``[tail_rotor]``, ``[horizontal_tail]``, ``[fuselage]``, ``[air]``) by
:mod:`.rotor_data`; this module adds

``[aero]``    ``root_cutout`` (x below which no airloads act; default: the hub offset — the seed
              gives no cut-out, and aerodynamic loads over the whole elastic span reproduce Table
              4.1a's 4/rev Fz to 0.6 % where a 0.2R cut-out gives 38 % less), ``compressibility``
              (true), ``non_circulatory`` (true), ``reverse_flow_width`` (0.01), ``mach_cap`` (0.9)
``[model]``   ``mode_set`` ("2F/2L/2T"), ``nonlinear`` (true: Hodges–Dowell quadratic terms),
              ``n_gauss`` (4 per element), ``inflow`` ("drees" | "uniform")
``[grid]``    ``n_elements`` (36), ``degree`` (3), ``scheme`` ("legendre")
``[solver]``  ``linear_solver`` ("mumps"), ``tol`` (1e-8), ``max_iter`` (300), ``print_level`` (0),
              ``mu_strategy`` ("monotone" | "adaptive"; IPOPT's default when absent) and
              ``[solver.ipopt]`` raw IPOPT options (names as in the IPOPT documentation)

Section data (γ, a, Cd0, Cd2, Cm, c/R, tip Mach) come from ``[rotor]`` (Table H.1).
"""
from __future__ import annotations

from ..config import Table
from ..core.ipopt_options import check_ipopt_option
from ..core import CollocationGrid, IpoptOptions
from .airloads import SectionAero
from .inflow import inflow_model
from .modes import parse_mode_set
from .rotor_data import RotorData

__all__ = ["section_aero", "read_aero", "read_model", "read_grid", "read_solver"]


def section_aero(rotor: RotorData, **options) -> SectionAero:
    """The section aerodynamics of a rotor's data (γ, a, Cd0, Cd2, Cm, c/R, tip Mach from Table H.1)
    with the modelling ``options`` of :class:`SectionAero` (root cut-out, switches …)."""
    return SectionAero(lock_number=rotor.lock_number, lift_slope=rotor.lift_slope, cd0=rotor.cd0,
                       cd2=rotor.cd2, cm0=rotor.cm0, chord=rotor.chord, tip_mach=rotor.tip_mach, **options)


def read_aero(t: Table, rotor: RotorData, hub_offset: float) -> SectionAero:
    aero = section_aero(
        rotor,
        root_cutout=t.float("root_cutout", hub_offset, ge=0.0, lt=1.0),
        reverse_flow_width=t.float("reverse_flow_width", 0.01, gt=0.0, le=0.2),
        mach_cap=t.float("mach_cap", 0.9, gt=0.3, lt=1.0),
        compressibility=t.bool("compressibility", True),
        non_circulatory=t.bool("non_circulatory", True))
    t.done()
    return aero


def read_model(t: Table) -> dict:
    mode_set = t.str("mode_set", "2F/2L/2T")
    try:
        parse_mode_set(mode_set)
    except ValueError as exc:
        raise t.error("mode_set", str(exc)) from None
    out = dict(mode_set=mode_set, nonlinear=t.bool("nonlinear", True), n_gauss=t.int("n_gauss", 4, ge=2, le=10),
               inflow=t.str("inflow", "drees", choices=("drees", "uniform", "free_wake")))
    if out["inflow"] != "free_wake":  # the free wake needs the rotor: read_inflow builds it
        out["inflow"] = inflow_model(out["inflow"])
    t.done()
    return out


def read_inflow(problem: Table, model: dict, rotor: RotorData, aero: SectionAero) -> None:
    """``[model] inflow = "free_wake"``: its model from ``[inflow.free_wake]`` (:mod:`.wake.config`)."""
    if model["inflow"] == "free_wake":
        from .wake.config import read_free_wake

        inflow = problem.table("inflow", {})
        model["inflow"] = read_free_wake(inflow.table("free_wake", {}), rotor, aero.root_cutout)
        inflow.done()
    elif "inflow" in problem:
        raise problem.error("inflow", "the [inflow.free_wake] table needs [model] inflow = \"free_wake\"")


def read_grid(t: Table, n_elements: int = 36) -> CollocationGrid:
    g = CollocationGrid(t.int("n_elements", n_elements, ge=8, le=400), t.int("degree", 3, ge=2, le=6),
                        t.str("scheme", "legendre", choices=("legendre", "radau")))
    t.done()
    return g


def read_solver(t: Table) -> IpoptOptions:
    extra = {}
    mu = t.str("mu_strategy", None, choices=("monotone", "adaptive"))
    if mu is not None:
        extra["mu_strategy"] = mu
    if "ipopt" in t:  # raw IPOPT options, e.g. [solver.ipopt] max_cpu_time = 600
        raw = t.table("ipopt")
        for k in raw.keys():
            v = raw._get(k, None)
            if not isinstance(v, (int, float, str)) or isinstance(v, bool):
                raise raw.error(k, f"expected a number or a string, got {v!r}")
            try:  # against IPOPT's own option list, before any solve
                check_ipopt_option(k, v)
            except ValueError as exc:
                raise raw.error(k, str(exc).split(": ", 1)[1]) from None
            extra[k] = v
        raw.done()
    o = IpoptOptions(linear_solver=t.str("linear_solver", "mumps", choices=("mumps", "spral")),
                     tol=t.float("tol", 1e-8, gt=0.0, lt=1e-2), max_iter=t.int("max_iter", 300, ge=1),
                     print_level=t.int("print_level", 0, ge=0, le=12), expand=False, extra=extra,
                     derivatives=t.str("derivatives", "auto", choices=("auto", "graph", "nodes", "compiled")),
                     method=t.str("method", "auto", choices=("auto", "reduced", "ipopt")))
    t.done()
    return o
