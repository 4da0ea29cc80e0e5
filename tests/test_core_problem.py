"""Periodic collocation NLP: closed forms, a second method (monodromy shooting), finite differences."""
import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from periodic_ocp.core import (CollocationGrid, FreeControl, HarmonicControl, IpoptOptions, Parameter,
                               PeriodicOCP, SolveError, harmonics_from_samples)

K, C = 2.0, 0.3


def sym(nu=0, np_=0):
    return (ca.SX.sym("t"), ca.SX.sym("x", 2), ca.SX.sym("xd", 2), ca.SX.sym("u", nu), ca.SX.sym("p", np_))


def forced_oscillator(eps=0.0, nu=0, np_=0, forcing=None):
    """x'' + C x' + K (1 + eps cos 2t + u) x = f(t, p)."""
    t, x, xd, u, p = sym(nu, np_)
    f = ca.cos(t) if forcing is None else forcing(t, p)
    k = K * (1 + eps * ca.cos(2 * t) + (u[0] if nu else 0))
    r = ca.vertcat(xd[0] - x[1], xd[1] + C * x[1] + k * x[0] - f)
    y = ca.vertcat(x[0], k * x[0] + C * x[1])
    return (ca.Function("r", [t, x, xd, u, p], [r]), ca.Function("y", [t, x, xd, u, p], [y]))


@pytest.mark.parametrize("scheme,degree", [("legendre", 3), ("radau", 3), ("legendre", 4)])
def test_linear_oscillator_matches_closed_form(scheme, degree):
    res, out = forced_oscillator()
    ocp = PeriodicOCP(CollocationGrid(30, degree, scheme), 2, res, outputs=out, output_names=["x", "Fs"])
    ocp.add_harmonics("h", [0, 1, 2, 3])
    sol = ocp.solve()
    H = 1 / (K - 1 + 1j * C)  # x = Re(H e^{it})
    ref_x = [0, H.real, -H.imag, 0, 0, 0, 0]
    # Radau IIA d=3 is order 5 (error ~5e-8 at N=30), Legendre order 2d
    np.testing.assert_allclose(sol.coef["h"][0], ref_x, atol=2e-7 if scheme == "radau" else 1e-9)
    G = (K + 1j * C) * H  # support force K x + C x'
    np.testing.assert_allclose(sol.coef["h"][1][1:3], [G.real, -G.imag], atol=4e-7 if scheme == "radau" else 1e-9)
    assert sol.stats.success and sol.stats.iterations <= 2


def monodromy_orbit(eps, n=1024):
    """Periodic orbit of the Mathieu-type oscillator by one monodromy shot (independent of collocation)."""
    def f(t, y):
        k = K * (1 + eps * np.cos(2 * t))
        return [y[1], np.cos(t) - C * y[1] - k * y[0]]

    def f0(t, y):
        k = K * (1 + eps * np.cos(2 * t))
        return [y[1], -C * y[1] - k * y[0]]

    kw = dict(method="DOP853", rtol=1e-12, atol=1e-13)
    yp = solve_ivp(f, (0, 2 * np.pi), [0, 0], **kw).y[:, -1]
    Phi = np.column_stack([solve_ivp(f0, (0, 2 * np.pi), e, **kw).y[:, -1] for e in np.eye(2)])
    y0 = np.linalg.solve(np.eye(2) - Phi, yp)
    ts = 2 * np.pi * np.arange(n) / n
    s = solve_ivp(f, (0, 2 * np.pi), y0, t_eval=ts, **kw)
    return s.y


@pytest.mark.parametrize("scheme", ["legendre", "radau"])
def test_parametric_oscillator_matches_monodromy_shooting(scheme):
    eps = 0.4
    res, out = forced_oscillator(eps)
    ocp = PeriodicOCP(CollocationGrid(40, 4, scheme), 2, res, outputs=out, output_names=["x", "Fs"])
    H = [0, 1, 2, 3, 4, 5]
    ocp.add_harmonics("h", H)
    sol = ocp.solve()
    Y = monodromy_orbit(eps)
    ref = harmonics_from_samples(Y[0], H)
    scale = np.max(np.abs(ref))
    np.testing.assert_allclose(sol.coef["h"][0], ref, atol=1e-8 * scale)


def test_sensitivity_matches_finite_differences():
    res, out = forced_oscillator(eps=0.2, nu=1)
    g = CollocationGrid(30, 3, "legendre")
    ocp = PeriodicOCP(g, 2, res, controls=[HarmonicControl("u", [1, 2])], outputs=out,
                      output_names=["x", "Fs"])
    ocp.add_harmonics("h", [1, 3], outputs=["Fs"])
    u0 = np.array([0.1, -0.05, 0.2, 0.03])
    sol = ocp.solve(fix_controls={"u": u0})
    S = ocp.sensitivity(sol, "h", ["u"])[0]  # (n_coef, n_u)
    d = 1e-6
    fd = np.column_stack([
        (ocp.solve(fix_controls={"u": u0 + d * e}).coef["h"][0]
         - ocp.solve(fix_controls={"u": u0 - d * e}).coef["h"][0]) / (2 * d) for e in np.eye(4)])
    np.testing.assert_allclose(S, fd, rtol=1e-6, atol=1e-9)


def test_parameter_with_constraint_and_square_response_solve():
    # unknown forcing amplitude p chosen so that the cos coefficient of x is 0.5
    res, out = forced_oscillator(forcing=lambda t, p: p[0] * ca.cos(t), np_=1)
    ocp = PeriodicOCP(CollocationGrid(40, 4), 2, res, params=[Parameter("amp", 1, 0, 10, 1.0)],
                      outputs=out, output_names=["x", "Fs"])
    ocp.add_harmonics("h", [1], outputs=["x"])
    ocp.add_constraint("target", lambda s: s.coef["h"][0, 0], 0.5, 0.5)
    sol = ocp.solve()
    H = 1 / (K - 1 + 1j * C)
    assert sol.params["amp"][0] == pytest.approx(0.5 / H.real, rel=1e-7)
    # the same assembly with the parameter fixed and the constraint off is the square response
    sq = ocp.solve(fix_params={"amp": 2.0}, disable=("target",))
    assert sq.coef["h"][0, 0] == pytest.approx(2.0 * H.real, rel=1e-8)
    # implicit sensitivity: d(amp)/d(...) not needed; d coef / d amp with constraint off = H.real
    S = ocp.sensitivity(sq, "h", ["amp"])
    assert S[0, 0, 0] == pytest.approx(H.real, rel=1e-8)


def stiffness_ocp(control, n=40):
    """Minimise |Fs(1/rev)|² of the oscillator with a bounded stiffness modulation (nonlinear NLP)."""
    res, out = forced_oscillator(nu=1)
    ocp = PeriodicOCP(CollocationGrid(n, 3), 2, res, controls=[control], outputs=out,
                      output_names=["x", "Fs"])
    ocp.add_harmonics("h", [1], outputs=["Fs"])
    ocp.set_objective(lambda s: ca.sumsqr(s.coef["h"]))
    return ocp


def test_warm_start_reduces_iterations_and_keeps_optimum():
    ocp = stiffness_ocp(HarmonicControl("u", [2, 3], -0.5, 0.5))
    cold = ocp.solve()
    warm = ocp.solve(initial=cold, warm_multipliers=True)
    assert warm.objective == pytest.approx(cold.objective, rel=1e-7)
    assert warm.stats.iterations < cold.stats.iterations


def test_harmonic_bound_holds_on_dense_grid():
    ctrl = HarmonicControl("u", [1, 2, 3], -0.5, 0.5)
    sol = stiffness_ocp(ctrl).solve()
    t = np.linspace(0, 2 * np.pi, 20001)
    u = sol.u(t)[0]
    assert np.max(np.abs(u)) <= 0.5 + 1e-7
    assert np.max(np.abs(u)) > 0.49  # the bound is active, so the check is not vacuous


@pytest.mark.parametrize("degree", [0, 1])
def test_free_control_bound_holds_between_knots(degree):
    sol = stiffness_ocp(FreeControl("u", -0.5, 0.5, degree=degree)).solve()
    u = sol.u(np.linspace(0, 2 * np.pi, 20001))[0]
    assert np.max(np.abs(u)) <= 0.5 + 1e-7


def test_transcriptions_agree_on_the_optimum():
    vals = []
    for scheme in ("legendre", "radau"):
        res, out = forced_oscillator(nu=1)
        ocp = PeriodicOCP(CollocationGrid(40, 3, scheme), 2, res,
                          controls=[HarmonicControl("u", [2], -0.5, 0.5)], outputs=out)
        ocp.add_harmonics("h", [1], outputs=[1])
        ocp.set_objective(lambda s: ca.sumsqr(s.coef["h"]))
        vals.append(ocp.solve().objective)
    assert vals[0] == pytest.approx(vals[1], rel=1e-6)


def test_non_convergence_is_an_error_with_status():
    ocp = stiffness_ocp(HarmonicControl("u", [2, 3], -0.5, 0.5))
    with pytest.raises(SolveError) as err:
        ocp.solve(options=IpoptOptions(max_iter=2, fallback=False))
    assert err.value.stats.status == "Maximum_Iterations_Exceeded"
    assert err.value.stats.iterations == 2
    assert "Maximum_Iterations_Exceeded" in str(err.value)


def test_infeasible_problem_is_an_error():
    res, out = forced_oscillator(forcing=lambda t, p: p[0] * ca.cos(t), np_=1)
    ocp = PeriodicOCP(CollocationGrid(10, 2), 2, res, params=[Parameter("amp", 1, 0, 0.1)],
                      outputs=out)
    ocp.add_harmonics("h", [1], outputs=[0])
    ocp.add_constraint("target", lambda s: s.coef["h"][0, 0], 5.0, 5.0)  # needs amp ≈ 5.5
    with pytest.raises(SolveError) as err:
        ocp.solve(options=IpoptOptions(fallback=False))
    assert not err.value.stats.success


def test_spral_and_mumps_agree():
    vals = []
    for ls in ("mumps", "spral"):
        ocp = stiffness_ocp(HarmonicControl("u", [2], -0.5, 0.5))
        vals.append(ocp.solve(options=IpoptOptions(linear_solver=ls, fallback=False)).objective)
    assert vals[0] == pytest.approx(vals[1], rel=1e-7)


def test_bad_declarations_refused():
    res, out = forced_oscillator()
    with pytest.raises(ValueError, match="n_elements"):
        CollocationGrid(1)
    with pytest.raises(ValueError, match="scheme"):
        CollocationGrid(4, 3, "lobatto")
    with pytest.raises(ValueError, match="input 'u'"):
        PeriodicOCP(CollocationGrid(4), 2, res, controls=[HarmonicControl("u", [1])])
    with pytest.raises(ValueError, match="lower bound"):
        HarmonicControl("u", [1], 1.0, -1.0)
    with pytest.raises(ValueError, match="HSL"):
        IpoptOptions(linear_solver="ma57", hsllib=None)


def test_one_sided_harmonic_bound_holds_between_samples():
    # only a floor (like the stiffness devices' K ≥ floor·K̄): tightened too, so an optimum on the
    # floor passes the dense post-solve check
    ctrl = HarmonicControl("u", [1, 2, 3], lower=-0.3)
    sol = stiffness_ocp(ctrl).solve()
    u = sol.u(np.linspace(0, 2 * np.pi, 200001))[0]
    assert np.min(u) >= -0.3 - 1e-7
    assert np.min(u) < -0.29  # the floor is active


def cancelled_forcing(bound):
    """x'' + C x' + K x = u(t) + sin t with |u| ≤ bound, minimising the 1/rev response of x."""
    t, x, xd, u, p = sym(nu=1)
    res = ca.Function("r", [t, x, xd, u, p], [ca.vertcat(xd[0] - x[1], xd[1] + C * x[1] + K * x[0] - u[0] - ca.sin(t))])
    out = ca.Function("y", [t, x, xd, u, p], [x[0]])
    ocp = PeriodicOCP(CollocationGrid(30, 3, "legendre"), 2, res, controls=[HarmonicControl("u", [1], -bound, bound)],
                      outputs=out, output_names=["x"])
    ocp.add_harmonics("h", [1])
    ocp.set_objective(lambda s: ca.sumsqr(s.coef["h"]))
    return ocp


def test_per_solve_control_bounds_equal_a_problem_declared_with_them():
    """A limit given per solve (same NLP, warm from the ±0.5 optimum) gives the optimum of a problem
    declared with that limit (second transcription), with the bound active."""
    ocp = cancelled_forcing(0.5)
    wide = ocp.solve()
    n_solvers = len(ocp._built.solvers)
    narrow = ocp.solve(initial=wide, warm_multipliers=True, control_bounds={"u": (-0.3, 0.3)})
    ref = cancelled_forcing(0.3).solve()
    np.testing.assert_allclose(narrow.controls["u"], ref.controls["u"], atol=1e-7)
    np.testing.assert_allclose(narrow.coef["h"], ref.coef["h"], atol=1e-8)
    assert abs(np.max(np.abs(narrow.u(np.linspace(0, 2 * np.pi, 2000)))) - 0.3) < 1e-4
    assert len(ocp._built.solvers) == n_solvers  # no new NLP
    with pytest.raises(KeyError, match="'v'"):
        ocp.solve(control_bounds={"v": (-1, 1)})


def test_fixed_input_beyond_its_bound_gives_the_closed_form_response_without_path_rows():
    """x'' + C x' + K x = u(t), u = 2 cos t fixed although the control is bounded by ±0.5: the
    response solve drops the control's path rows (no slack for them) and still gives the closed form
    x = Re(2 e^{it} / (K − 1 + iC)); the optimum afterwards keeps the bound (its rows are back)."""
    ocp = cancelled_forcing(0.5)
    sol = ocp.solve(fix_controls={"u": [2.0, 0.0]})
    H = 1 / (K - 1 + 1j * C)
    z = 2 * H - 1j * H  # forcing 2 cos t + sin t = Re((2 - i) e^{it})
    np.testing.assert_allclose(sol.coef["h"][0], [z.real, -z.imag], atol=1e-9)
    b = ocp._built
    assert ("path:u",) in b.variants and sol._lam_g.size == b.lbg.size
    opt = ocp.solve(initial=sol)
    assert opt.stats.success and opt.problem.controls[0].max_violation(opt.controls["u"], 2 * np.pi) <= 1e-7
    assert np.max(np.abs(opt.u(np.linspace(0, 2 * np.pi, 400)))) > 0.49  # the bound is active
