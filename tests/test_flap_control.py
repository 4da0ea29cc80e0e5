"""The flap controllers on one small model (2F/1L/1T, 8 Legendre elements): the joint OCP's J is at
or below the paper's T-matrix controller's (Eq. 9) on the same model and limits, the ±4° limit holds
on a dense grid, a flap-power budget is honoured by the exact Eq. 7, and the optimum re-solves."""
import math

import numpy as np
import pytest

from periodic_ocp.config import load_problem, problem_from_dict
from periodic_ocp.core import CollocationGrid
from periodic_ocp.rotor.flap_rotor import FlapRotor
from periodic_ocp.rotor.flaps import Flap, FlapSection
from periodic_ocp.studies.rotor import read_rotor_model


@pytest.fixture(scope="module")
def solved():
    d = load_problem("problems/flap_baseline.toml").to_dict()
    d["model"]["mode_set"] = "2F/1L/1T"
    cfg = read_rotor_model(problem_from_dict(d, "test"))
    m = cfg["model"]
    sec = FlapSection()
    fr = FlapRotor(cfg["blade"].fem, [], cfg["rotor"], cfg["aero"], m["inflow"], 0.3,
                   flaps=[Flap("inboard", 0.65, sec), Flap("outboard", 0.83, sec)], mode_set=m["mode_set"],
                   grid=CollocationGrid(8, 3, "legendre"), nonlinear=m["nonlinear"], n_gauss=m["n_gauss"],
                   options=cfg["solver"])
    tm = fr.tmatrix(iterations=1)
    ocp = fr.solve_ocp(seed=tm.inputs)
    return fr, tm, ocp


def test_tmatrix_uses_the_papers_17_calls_and_reduces_vibration(solved):
    fr, tm, _ = solved
    # 1 zero-input + 16 perturbations (identification) + 1 Eq. 13 input (+ its scaled version)
    assert 18 <= tm.response_solves <= 19
    assert tm.Jv < fr.baseline().Jv


def test_ocp_at_or_below_tmatrix_with_limits_on_dense_grid(solved):
    fr, tm, ocp = solved
    assert fr.J(ocp.Z, ocp.inputs) <= fr.J(tm.Z, tm.inputs) * (1 + 1e-9)
    assert fr.peak_violation(ocp.inputs, n_dense=50000) == 0.0
    assert fr.peak_violation(tm.inputs, n_dense=50000) == 0.0
    # the optimum's Jv re-evaluated with the inputs fixed (square response solve)
    again = fr.evaluate(ocp.inputs)
    assert again.Jv == pytest.approx(ocp.Jv, rel=1e-5)


@pytest.mark.slow
def test_power_budget_holds_on_exact_eq7(solved):
    fr, _, ocp = solved
    budget = 0.5 * ocp.flap_power["P_t"]
    r = fr.solve_ocp(seed=ocp.inputs * 0.5, power_budget=budget)
    assert r.info["power_budget_satisfied"]
    assert r.flap_power["P_t"] <= budget * (1 + 1e-4)        # exact Eq. 7 on a dense grid
    assert r.Jv >= ocp.Jv * (1 - 1e-6)   # a budget cannot improve the vibration
