"""``kind = "flap_control"``: active trailing-edge flaps (flap paper, Sec. III–IV) — a thin runner.

Problem file: the rotor-model tables of :mod:`.rotor` (``[blade]``, ``[rotor]`` …, ``[model]``,
``[grid]``, ``[solver]``, ``[aero]``) plus ``[flaps]``, ``[control]``, ``[flight]`` and
``[cases.NAME]`` (:mod:`periodic_ocp.rotor.flap_config`).  Everything else is in
:mod:`periodic_ocp.rotor.flap_cases`.  Summary: ``cases`` {name: method, Jv, Jv_baseline, hub_4p,
flap_power, flaps, status, wall_time_s, response_solves, …}.
"""
from __future__ import annotations

from pathlib import Path

from ..config import Table
from ..rotor.flap_cases import run_flap_cases
from ..rotor.flap_config import read_control, read_flap_cases, read_flaps
from ..rotor.flaps import FlapError
from .rotor import read_rotor_model


def run(problem: Table, out: Path, log) -> dict:
    problem.str("kind", choices=("flap_control",))
    title = problem.str("title", "trailing-edge flap control")
    model = read_rotor_model(problem)
    flaps = read_flaps(problem.table("flaps"))
    control = read_control(problem.table("control", {}), len(flaps))
    flight = problem.table("flight", {})
    mu = flight.float("mu", 0.30, ge=0.0, lt=0.5)
    flight.done()
    cases = read_flap_cases(problem)
    problem.done()
    try:
        records = run_flap_cases(model, flaps, control, mu, cases, log)
    except FlapError as err:
        raise problem.error(err.field, err.message) from None
    return dict(title=title, mu=mu, cases=records)
