"""Shared fixtures: the problem files and a tiny semi-active rotor problem (Ch. 8 blade, lag damper,
2F/2L/1T, 12 elements — small enough for every method in a few seconds).

Test-session default: no background C compilation of model functions (a cold cache would start a
minute-long compiler run per model); tests of the compiled path ask for it explicitly."""
import os
from pathlib import Path

import pytest

os.environ.setdefault("PERIODIC_OCP_COMPILE", "0")

from periodic_ocp.studies.problem import RotorProblem

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = ROOT / "problems"


@pytest.fixture(scope="session")
def problems_dir() -> Path:
    return PROBLEMS


@pytest.fixture(scope="session")
def tiny_damper_problem() -> RotorProblem:
    """problems/ch8_dampers.toml on a coarse grid and mode set, its cases replaced by one per method
    (lag damper 2,3/rev, ±80 %)."""
    lag = {"lag_damper": [2, 3]}
    cases = {
        "tmatrix": dict(method="tmatrix", inputs=lag, unconstrained=True),
        "tmatrix_scaled": dict(method="tmatrix_scaled", inputs=lag),
        "ocp": dict(method="ocp", inputs=lag),
        "ocp_free": dict(method="ocp_free", inputs=lag, free_harmonics=4, verify=False),
        "ga": dict(method="ga", inputs=lag, population=4, generations=1),
        "fixed": dict(method="fixed", inputs={"lag_damper": [2]}, amplitudes_percent=[30.0], phases_deg=[45.0]),
    }
    return RotorProblem.load(PROBLEMS / "ch8_dampers.toml",
                             {"grid.n_elements": 12, "model.mode_set": "2F/2L/1T", "cases": cases})


@pytest.fixture(scope="session")
def blade_and_devices():
    """``blade_and_devices(name) -> (BladeData, devices)`` of ``problems/<name>``, read once per session."""
    from periodic_ocp.config import load_problem
    from periodic_ocp.rotor.blade_config import read_blade_and_devices

    cache: dict = {}

    def get(name: str):
        if name not in cache:
            cache[name] = read_blade_and_devices(load_problem(PROBLEMS / name))
        return cache[name]

    return get


@pytest.fixture(scope="session")
def lag_damper_rotor(blade_and_devices):
    """The Ch. 8 blade (both Table 8.1 dampers) at μ = 0.35, 2F/2L/2T, 24 elements, Drees inflow, the
    lag damper modulated at 2,3/rev within ±80 %; baseline solved."""
    from periodic_ocp.core import CollocationGrid
    from periodic_ocp.rotor.inflow import DreesInflow
    from periodic_ocp.rotor.rotor_config import section_aero
    from periodic_ocp.rotor.rotor_data import TABLE_H1
    from periodic_ocp.rotor.semi_active import SemiActiveRotor, device_inputs

    blade, devices = blade_and_devices("blade_dampers.toml")
    aero = section_aero(TABLE_H1, root_cutout=0.04)
    args = dict(fem=blade.fem, devices=devices, rotor=TABLE_H1, aero=aero, inflow=DreesInflow(), mu=0.35,
                mode_set="2F/2L/2T", grid=CollocationGrid(24, 3))
    sa = SemiActiveRotor(args, device_inputs(devices, {"lag_damper": [2, 3]}, damping_limit=0.8))
    sa.baseline()
    return sa
