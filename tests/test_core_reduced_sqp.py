"""Reduced-space SQP of the periodic OCP against a closed-form optimum and against IPOPT at a tight
tolerance (a second method); warm start with multipliers; problems it does not apply to go to IPOPT."""
import casadi as ca
import numpy as np
import pytest

from periodic_ocp.core import CollocationGrid, HarmonicControl, IpoptOptions, Parameter, PeriodicOCP
from periodic_ocp.core.numpy_call import NumpyFunction
from periodic_ocp.core.reduced_sqp import reduced_structure

from test_core_newton import duffing

K, C, A, BETA = 2.0, 0.3, 1.5, 0.2


def forced_oscillator(limit=np.inf):
    """x'' + C x' + K x = a cos t + u(t), u = u_c cos t + u_s sin t; J = |X₁|² + β |u|² (X₁ the
    1/rev coefficients of x); the forcing amplitude a is fixed by an equation (a 'trim' row)."""
    t, x, xd, u, p = ca.SX.sym("t"), ca.SX.sym("x", 2), ca.SX.sym("xd", 2), ca.SX.sym("u", 1), ca.SX.sym("p", 1)
    r = ca.vertcat(xd[0] - x[1], xd[1] + C * x[1] + K * x[0] - p[0] * ca.cos(t) - u[0])
    ocp = PeriodicOCP(CollocationGrid(24, 3), 2, ca.Function("r", [t, x, xd, u, p], [r]),
                      outputs=ca.Function("y", [t, x, xd, u, p], [x[0]]), output_names=["x"],
                      controls=[HarmonicControl("u", [1], -limit, limit)],
                      params=[Parameter("a", 1, -10.0, 10.0, 0.0)])
    ocp.add_harmonics("h", [1], outputs=["x"])
    ocp.add_constraint("trim", lambda s: s.p["a"] - A)
    ocp.set_objective(lambda s: ca.sumsqr(s.coef["h"]) + BETA * ca.sumsqr(s.c["u"]))
    return ocp


def test_unconstrained_optimum_equals_the_closed_form():
    """X₁ = H (a + u_c − i u_s), H = 1/(K − 1 + iC): J = |H|²|a + u_c − i u_s|² + β(u_c² + u_s²) is least at
    u_c = −|H|² a/(|H|² + β), u_s = 0."""
    ocp = forced_oscillator()
    sol = ocp.solve()
    assert sol.stats.linear_solver.startswith("reduced SQP")
    H2 = 1.0 / ((K - 1) ** 2 + C ** 2)
    uc = -H2 * A / (H2 + BETA)
    np.testing.assert_allclose(sol.controls["u"], [uc, 0.0], atol=1e-9)
    # the objective of the collocated response: 24 cubic elements, 1e-9 of the continuous one
    assert sol.objective == pytest.approx(H2 * (A + uc) ** 2 + BETA * uc ** 2, rel=1e-8)
    assert sol.params["a"][0] == pytest.approx(A, abs=1e-12)


def test_active_path_bound_equals_the_closed_form():
    """With |u| ≤ 0.3 < |u_c*| the bound is active: u = (−0.3, 0) and the bound multiplier positive."""
    ocp = forced_oscillator(limit=0.3)
    sol = ocp.solve()
    assert sol.stats.linear_solver.startswith("reduced SQP")
    lim = 0.3 * (1 - ocp.controls[0].margin)     # the sampled bound is tightened by its margin
    assert np.linalg.norm(sol.controls["u"]) == pytest.approx(lim, rel=1e-6)
    np.testing.assert_allclose(sol.controls["u"], [-lim, 0.0], atol=1e-6)


@pytest.mark.parametrize("limit", [0.5, 0.08])
def test_nonlinear_parametric_control_equals_ipopt(limit):
    """Duffing oscillator with a 2,3/rev stiffness modulation (nonlinear in states and input), the forcing
    amplitude held by an equation; free and active bound: the same optimum as IPOPT at tol 1e-12 without
    its bound relaxation (IPOPT's default relaxes the path rows by ~1e-8 and finds an objective ~1e-8
    lower there)."""
    ocp = duffing(0.4)
    ocp.add_constraint("trim", lambda s: s.p["a"] - 1.2)
    ocp.controls[0].lower, ocp.controls[0].upper = -limit, limit
    ocp._built = None
    red = ocp.solve()
    ref = ocp.solve(options=IpoptOptions(method="ipopt", tol=1e-12, extra={"bound_relax_factor": 0.0}))
    assert red.stats.linear_solver.startswith("reduced SQP") and ref.stats.linear_solver == "mumps"
    assert red.objective == pytest.approx(ref.objective, rel=1e-10)
    np.testing.assert_allclose(red.controls["u"], ref.controls["u"], atol=1e-6)
    np.testing.assert_allclose(red.Xc, ref.Xc, atol=1e-7)
    # warm start from the optimum with its multipliers: optimal at the first KKT check, or after one
    # step when the optimum was accepted by its Newton decrement
    again = ocp.solve(initial=red, warm_multipliers=True)
    assert again.stats.iterations <= 1 and again.objective == pytest.approx(red.objective, rel=1e-12)


def test_free_parameter_without_an_equation_goes_to_ipopt():
    ocp = duffing(0.4)      # a is free (bounded) and held by no equation: not reduced-structured
    sol = ocp.solve()
    assert sol.stats.linear_solver == "mumps"
    lbx, ubx = np.array([-1.0, -1.0, -1.0]), np.array([1.0, 1.0, 1.0])
    assert reduced_structure(lbx, ubx, np.zeros(2), np.zeros(2), [2]) is not None
    assert reduced_structure(lbx, ubx, np.zeros(1), np.zeros(1), [2]) is None   # 1 equation, 2 dependents
    assert reduced_structure(lbx, ubx, np.zeros(3), np.zeros(3), []) is None    # no inputs


def test_numpy_function_equals_the_casadi_call():
    x, p = ca.MX.sym("x", 3), ca.MX.sym("p", 2)
    e = ca.vertcat(ca.sin(x[0]) * p[0], x[1] * x[2], p[1])
    f = ca.Function("f", [x, p], [e, ca.jacobian(e, x)])
    xv, pv = np.array([0.3, -1.2, 2.0]), np.array([1.5, -0.7])
    g, J = NumpyFunction(f)(xv, pv)
    g0, J0 = f(xv, pv)
    np.testing.assert_array_equal(g, np.array(g0).ravel())
    np.testing.assert_array_equal(J.toarray(), np.array(J0))


def test_an_equality_on_the_inputs_only_is_a_qp_row():
    """A mean u₀ held at zero by an equation on the control alone (the isolator's zero-mean cases): the
    reduced SQP keeps it as a QP equality and reaches the closed form of the 1/rev-only problem."""
    t, x, xd, u, p = ca.SX.sym("t"), ca.SX.sym("x", 2), ca.SX.sym("xd", 2), ca.SX.sym("u", 1), ca.SX.sym("p", 1)
    r = ca.vertcat(xd[0] - x[1], xd[1] + C * x[1] + K * x[0] - p[0] * ca.cos(t) - u[0])
    ocp = PeriodicOCP(CollocationGrid(24, 3), 2, ca.Function("r", [t, x, xd, u, p], [r]),
                      outputs=ca.Function("y", [t, x, xd, u, p], [x[0]]), output_names=["x"],
                      controls=[HarmonicControl("u", [0, 1])], params=[Parameter("a", 1, -10.0, 10.0, 0.0)])
    ocp.add_harmonics("h", [0, 1], outputs=["x"])
    ocp.add_constraint("trim", lambda s: s.p["a"] - A)
    ocp.add_constraint("zero_mean", lambda s: s.c["u"][0])
    ocp.set_objective(lambda s: ca.sumsqr(s.coef["h"]) + BETA * ca.sumsqr(s.c["u"]) - s.coef["h"][0, 0])
    sol = ocp.solve()
    assert sol.stats.linear_solver.startswith("reduced SQP")
    H2 = 1.0 / ((K - 1) ** 2 + C ** 2)
    np.testing.assert_allclose(sol.controls["u"], [0.0, -H2 * A / (H2 + BETA), 0.0], atol=1e-9)


def test_second_order_check_on_the_active_null_space():
    """diag(1, −1): a saddle unless the second coefficient is held by an active row or bound."""
    from periodic_ocp.core.reduced_sqp import _negative_curvature

    H = np.diag([1.0, -1.0])
    A = np.array([[0.0, 1.0], [1.0, 1.0]])
    assert _negative_curvature(H, A, np.zeros(2), np.zeros(2))
    assert not _negative_curvature(H, A, np.array([0.3, 0.0]), np.zeros(2))     # row e₂ active
    assert not _negative_curvature(H, A, np.zeros(2), np.array([0.0, -0.2]))    # bound on c₂ active
    assert _negative_curvature(H, A, np.zeros(2), np.array([0.5, 0.0]))         # only c₁ held


def test_warm_start_to_a_wider_bound_leaves_the_old_active_set():
    """A solution at |u| ≤ 0.3 (bound active) warm-starts the problem at |u| ≤ 1.5 (the closed-form
    optimum u_c* ≈ −1.23 is inside): the old multipliers sit on rows now slack, so the warm start is not
    optimal and the solve must reach the closed form, as a cold solve does."""
    ocp = forced_oscillator(limit=0.3)
    tight = ocp.solve()
    wide = ocp.solve(initial=tight, warm_multipliers=True, control_bounds={"u": (-1.5, 1.5)})
    cold = ocp.solve(control_bounds={"u": (-1.5, 1.5)})
    H2 = 1.0 / ((K - 1) ** 2 + C ** 2)
    uc = -H2 * A / (H2 + BETA)
    assert 0.3 < abs(uc) < 1.5
    for sol in (wide, cold):
        assert sol.stats.linear_solver.startswith("reduced SQP")
        np.testing.assert_allclose(sol.controls["u"], [uc, 0.0], atol=1e-9)
