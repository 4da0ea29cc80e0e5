"""Shared fixtures: the problem files and a tiny semi-active rotor problem (Ch. 8 blade, lag damper,
2F/2L/1T, 12 elements — small enough for every method in a few seconds)."""
from pathlib import Path

import pytest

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
