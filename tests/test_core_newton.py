"""Square periodic-response solves by Newton/Broyden steps on a kept LU: the closed form of a linear
response, IPOPT at a tight tolerance on a nonlinear one, the kept factorisation, the IPOPT fallback."""
import casadi as ca
import numpy as np
import pytest

import periodic_ocp.core.problem as problem_module
from periodic_ocp.core import CollocationGrid, HarmonicControl, IpoptOptions, Parameter, PeriodicOCP
from periodic_ocp.core.newton import square_structure

K, C = 2.0, 0.3


def duffing(alpha):
    """x'' + C x' + K (1 + u) x + alpha x³ = a cos t; u = 2,3/rev harmonic control, a a parameter."""
    t, x, xd, u, p = ca.SX.sym("t"), ca.SX.sym("x", 2), ca.SX.sym("xd", 2), ca.SX.sym("u", 1), ca.SX.sym("p", 1)
    r = ca.vertcat(xd[0] - x[1], xd[1] + C * x[1] + K * (1 + u[0]) * x[0] + alpha * x[0] ** 3 - p[0] * ca.cos(t))
    y = ca.vertcat(x[0])
    R = ca.Function("r", [t, x, xd, u, p], [r])
    Y = ca.Function("y", [t, x, xd, u, p], [y])
    ocp = PeriodicOCP(CollocationGrid(24, 3), 2, R, outputs=Y, output_names=["x"],
                      controls=[HarmonicControl("u", [2, 3], -0.5, 0.5)],
                      params=[Parameter("a", 1, 0.0, 5.0, 1.0)])
    ocp.add_harmonics("h", [1, 3], outputs=["x"])
    ocp.set_objective(lambda s: ca.sumsqr(s.coef["h"]))
    return ocp


def test_linear_response_equals_the_closed_form_by_newton():
    """x'' + C x' + K x = a cos t (control fixed at zero): x = Re(a e^{it}/(K − 1 + iC))."""
    ocp = duffing(0.0)
    sol = ocp.solve(fix_controls={"u": np.zeros(4)}, fix_params={"a": 1.5}, objective_weight=0.0)
    assert sol.stats.linear_solver.startswith("newton")
    H = 1.5 / (K - 1 + 1j * C)
    np.testing.assert_allclose(sol.coef["h"][0, :2], [H.real, -H.imag], atol=1e-9)


def test_nonlinear_response_equals_ipopt_and_reuses_the_factorisation():
    ocp = duffing(0.4)
    tight = IpoptOptions(newton=False, tol=1e-12)
    for k, u in enumerate(([0.2, -0.1, 0.05, 0.1], [0.3, 0.1, -0.2, 0.0])):
        fix = dict(fix_controls={"u": u}, fix_params={"a": 1.2}, objective_weight=0.0)
        n = ocp.solve(**fix)
        i = ocp.solve(options=tight, **fix)
        assert n.stats.linear_solver.startswith("newton") and i.stats.linear_solver == "mumps"
        # the second solve of the same structure takes its steps on the first one's factorisation
        assert ("0 factorisations" in n.stats.linear_solver) == (k == 1)
        np.testing.assert_allclose(n.coef["h"], i.coef["h"], rtol=1e-9, atol=1e-11)
        np.testing.assert_allclose(n.Xc, i.Xc, atol=1e-9)


def test_no_convergence_falls_back_to_ipopt(monkeypatch):
    monkeypatch.setattr(problem_module, "NEWTON_TOL", 0.0)  # unreachable: Newton gives up
    ocp = duffing(0.4)
    sol = ocp.solve(fix_controls={"u": [0.2, 0.0, 0.0, 0.1]}, fix_params={"a": 1.0}, objective_weight=0.0)
    assert sol.stats.success and sol.stats.linear_solver == "mumps"


def test_optimisation_and_inequalities_are_not_square():
    ocp = duffing(0.4)
    opt = ocp.solve(fix_params={"a": 1.0})
    assert not opt.stats.linear_solver.startswith("newton")
    lbx, ubx = np.array([0.0, 1.0, -1.0]), np.array([0.0, 2.0, 1.0])
    assert square_structure(lbx, ubx, np.zeros(2), np.zeros(2)) is not None
    assert square_structure(lbx, ubx, np.array([0.0, -1.0]), np.array([0.0, 1.0])) is None  # an inequality
    assert square_structure(lbx, ubx, np.zeros(1), np.zeros(1)) is None  # 1 equation, 2 unknowns
    off = square_structure(lbx, ubx, np.array([0.0, 0.0, -np.inf]), np.array([0.0, 0.0, np.inf]))
    assert off is not None and list(off[1]) == [0, 1]  # a switched-off row is left out
