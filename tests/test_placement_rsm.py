"""The placement study on a synthetic model with known answers (closed forms and seed 001 Eq. 17).

Model: J_v = 7.3 · (Eq. 17 F_v + c · x1³), P_t = 0.02 · Eq. 17 F_p, with x the scaled stations
(Table 2 limits).  With c = 0 the study must return Eq. 17 itself (the centre normalises to
A0 = 1), zero RSM error and the paper's A/B/C; with c ≠ 0 the central-difference Hessian of the
model is exact for a cubic, so it must equal the closed form H + diag(6 c x1, 0).
"""
import json
import tomllib
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import minimize

from periodic_ocp.core.response_surface import MoveLimits, QuadraticSurface, rotatable_alpha
from periodic_ocp.studies.placement_rsm import run_placement_rsm

PAPER = tomllib.loads((Path(__file__).parents[1] / "problems/data/flap_placement_paper.toml").read_text())
LIM = MoveLimits((0.59, 0.77), (0.71, 0.89), rotatable_alpha(2))
FV = QuadraticSurface.from_dict(PAPER["eq17"]["F_v"])
FP = QuadraticSurface.from_dict(PAPER["eq17"]["F_p"])


def model(c):
    def evaluate(stations):
        x = LIM.to_scaled(stations)
        return 7.3 * (FV(x) + c * x[0] ** 3), 0.02 * FP(x)
    return evaluate


def test_quadratic_model_returns_eq17_and_the_papers_configurations():
    batches = []

    def counting_map(f, pts):
        batches.append(len(pts))
        return [f(p) for p in pts]

    out = run_placement_rsm(model(0.0), LIM, n_grid=101, map=counting_map, log=lambda s: None)
    for nm, s in (("F_v", FV), ("F_p", FP)):
        got = np.array([out["rsm"][nm][k] for k in ("A0", "A1", "A2", "A11", "A12", "A22")])
        np.testing.assert_allclose(got, s.coefficients, atol=1e-12)
        assert out["rsm"][nm]["r2"] == pytest.approx(1.0)
    assert out["ccd"][0]["F_v"] == 1.0 and len(out["ccd"]) == 9
    for label in ("A", "B", "C"):
        c, ref = out["configurations"][label], PAPER["configurations"][label]
        np.testing.assert_allclose(c["stations"], ref["stations"], atol=5e-3)
        assert c["F_v_error_percent"] == pytest.approx(0.0, abs=1e-9)
        assert c["F_p"] == pytest.approx(c["F_p_rsm"], abs=1e-10)
    h = out["hessian_check"]
    assert h["F_v"]["kind_model"] == "saddle" and h["F_p"]["kind_model"] == "minimum"
    np.testing.assert_allclose(h["F_v"]["eigenvalues_model"], np.linalg.eigvalsh(FV.hessian()), atol=1e-9)
    assert out["evaluations"] == 9 + 3 + 9 + 9  # CCD, A/B/C, two stencils; nothing twice
    assert batches == [9, 3, 9, 9]  # each stage one batch through map


def test_cubic_model_hessian_check_is_the_closed_form_and_front_is_verified():
    c3 = 0.05
    ev = model(c3)

    def solve(eps, warm):  # min J_v s.t. P_t <= eps · P_t(initial), stations free in the box
        p0 = ev(LIM.centre)[1]
        res = minimize(lambda x: ev(LIM.to_physical(x))[0], np.asarray(warm, float), method="SLSQP",
                       bounds=[(-LIM.alpha, LIM.alpha)] * 2,
                       constraints=[{"type": "ineq", "fun": lambda x: eps - ev(LIM.to_physical(x))[1] / p0}],
                       options={"ftol": 1e-12})
        if not res.success:
            raise RuntimeError(f"SLSQP status {res.status} after {res.nit} iterations")
        return res.x

    def summary(x):
        j0 = ev(LIM.centre)
        j = ev(LIM.to_physical(x))
        return {"F_v": j[0] / j0[0], "F_p": j[1] / j0[1], "stations": LIM.to_physical(x).tolist(),
                "status": "Solve_Succeeded"}

    def verify(eps, x):  # the fixed-placement re-evaluation must satisfy the budget
        assert summary(x)["F_p"] <= eps + 1e-8
        return "verified"

    out = run_placement_rsm(ev, LIM, n_grid=101, epsilon_solve=solve, epsilon_summary=summary,
                            epsilon_verify=verify, epsilon_points=6, log=lambda s: None)
    h = out["hessian_check"]["F_v"]
    x0 = np.array(h["x"])
    H_true = FV.hessian() + np.diag([6 * c3 * x0[0], 0.0])  # the centre normalises J_v by 7.3 · A0
    np.testing.assert_allclose(h["eigenvalues_model"], np.linalg.eigvalsh(H_true), atol=1e-8)
    assert max(abs(r["error_percent"]["F_v"]) for r in out["ccd"]) > 0  # no longer an exact fit
    front = out["pareto"]
    assert len(front) == 6 and all(r["verification"] == "verified" for r in front)
    assert not any(r["dominated_by_ccd"] for r in front)
    assert {r["sweep"] for r in front} <= {"A", "B", "C"}
    json.dumps(out)  # the summary is JSON as it stands
