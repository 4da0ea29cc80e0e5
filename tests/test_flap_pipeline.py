"""The flap rotor on the one study pipeline (kind "flap_control" through run_cases), on a small model
(2F/1L/1T, 8 Legendre elements, quasi-steady flap aerodynamics):

* the record carries issue 8's summary keys and a second run resumes from the records by fingerprint;
* the controller is control.tmatrix_control on the plant FlapRotor.z: its one-step input equals the
  closed-form stationary point of Eq. 9 on the identified T₀, u* = −(T₀ᵀW_Z T₀ + W_u)⁻¹ T₀ᵀW_Z z₀,
  computed here by an independent numpy least-squares of the stacked system [√W_Z T₀; √W_u] u ≈ [−√W_Z z₀; 0];
* the declared objective's J equals Eq. 9 evaluated by hand on the record's Z and inputs.
"""
from pathlib import Path

import numpy as np
import pytest

from periodic_ocp.config import load_problem
from periodic_ocp.studies.problem import RotorProblem
from periodic_ocp.studies.runner import run_cases

ROOT = Path(__file__).resolve().parents[1]
SMALL = {"model.mode_set": "2F/1L/1T", "grid.n_elements": 8, "flaps.aerodynamics": "quasi_steady",
         "control.iterations": 1, "cases": {"tmatrix": {"method": "tmatrix"}}}


@pytest.fixture(scope="module")
def small_problem():
    return RotorProblem.load(ROOT / "problems" / "flap_control.toml", SMALL)


def test_flap_cases_run_through_run_cases_and_resume(small_problem, tmp_path):
    lines = []
    recs = run_cases(small_problem, out=tmp_path, log=lines.append)
    r = recs["tmatrix"].to_dict()
    for key in ("method", "Jv", "Jv_baseline", "hub_4p", "flap_power", "flaps", "status", "wall_time_s",
                "response_solves"):
        assert r[key] is not None, key
    assert set(r["hub_4p"]) == {"Fx", "Fy", "Fz", "Mx", "My", "Mz"}
    assert [f["station"] for f in r["flaps"]] == [0.65, 0.83]
    assert set(r["flaps"][0]["delta_harmonics"]) == {"2", "3", "4", "5"}
    assert r["Jv"] < r["Jv_baseline"] and r["flap_power"]["P_t_W"] > 0
    assert r["response_solves"] == 18   # 1 + 16 perturbations + the Eq. 13 input (the paper's 17 calls + 1)
    again = []
    recs2 = run_cases(small_problem, out=tmp_path, log=again.append)
    assert any("1 of 1 cases already done" in x for x in again)
    assert recs2["tmatrix"].Jv == recs["tmatrix"].Jv


def test_tmatrix_input_is_the_closed_form_eq9_optimum(small_problem):
    from periodic_ocp.studies.flap import FlapStudy

    fr = FlapStudy(small_problem.config).rotor
    tm = fr.tmatrix(iterations=1, scale=False)
    T, z0 = tm.info["T"], tm.info["z0"]
    beta = 1e-6                                    # problems/flap_control.toml [control] beta, both flaps
    wz, wu = 1.0 - 2 * beta, np.full(T.shape[1], beta)
    A = np.vstack([np.sqrt(wz) * T, np.diag(np.sqrt(wu))])
    b = np.concatenate([-np.sqrt(wz) * z0, np.zeros(T.shape[1])])
    u_ref = np.linalg.lstsq(A, b, rcond=None)[0]
    assert np.allclose(tm.inputs, u_ref, rtol=1e-8, atol=1e-12 * np.abs(u_ref).max())
    # the declared objective (rotor/objective.py) is Eq. 9 on Z and u
    assert fr.J(tm.Z, tm.inputs) == pytest.approx(wz * tm.Z @ tm.Z + beta * tm.inputs @ tm.inputs, rel=1e-12)
    assert fr.objective.__class__.__name__ == "FlapVibrationObjective"
