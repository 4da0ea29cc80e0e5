"""Identification on the shipped reference actuator (issue 9 acceptance: μ1, μ2 within 2 % of the
stroke on the fitted loops and 5 % on a held-out frequency) and the smooth surrogate inside a
periodic collocation problem (periodic_ocp.core) against the exact dynamic model."""
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import interp1d

from periodic_ocp.actuators import build_actuator, identify, load_actuator_data, sine_loop
from periodic_ocp.actuators.surrogate import _exp_step
from periodic_ocp.core import CollocationGrid, Parameter, PeriodicOCP, harmonic_basis

DATA = Path(__file__).resolve().parents[1] / "problems" / "data" / "actuator_apa.toml"


@pytest.fixture(scope="module")
def ident():
    return identify(load_actuator_data(DATA))


def test_shipped_major_loop_is_the_reference_quasi_static_loop(ident):
    d = ident.data
    truth = d.reference.static_model()
    up = truth.output(d.loop_u)[0]
    down = truth.output(np.r_[d.loop_u, d.loop_u[::-1]])[0][d.loop_u.size:][::-1]
    np.testing.assert_allclose(up, d.loop_up, atol=1e-5)  # the file's rounding
    np.testing.assert_allclose(down, d.loop_down, atol=1e-5)


def test_static_identification_matches_the_reference(ident):
    # μ0 on the 10 V plane vs the 1 V reference: the Everett values at the levels are exact, so
    # only the between-levels interpolation error remains (well under 1 % of the stroke)
    truth = ident.data.reference.static_model()
    for a, m in [(85, 65), (40, 75), (25, 110)]:
        _, u = sine_loop(a, m, 1, 256)
        assert np.max(np.abs(ident.static.periodic_output(u) - truth.periodic_output(u))) < 0.01 * 8.0


def test_rate_measures_reproduce_fitted_and_held_out_loops(ident):
    m = ident.measures
    assert m["rate_fit"]["rank"] == m["rate_fit"]["unknowns"]
    assert max(r["dynamic_error_of_stroke"] for r in m["fitted_loops"]) < 0.02
    assert max(r["dynamic_error_of_stroke"] for r in m["held_out_loops"]) < 0.05
    # and the rate dependence is real: the static model misses the 5/rev major loop by > 10 %
    assert max(r["static_error_of_stroke"] for r in m["fitted_loops"]) > 0.10


def test_bouc_wen_exact_step_against_ode_integration():
    # dz/du = A − β sgn(du) z − γ |z| over a rising and a falling sweep: exponential steps vs RK45
    A, beta, gamma = -0.04, 0.044, -0.039
    for z0, du in [(0.5, 60.0), (-0.3, -80.0), (0.02, -50.0)]:
        sg = np.sign(du)  # dz/d|u| = A sg − β z − γ sg |z|
        f = lambda s, z: [A * sg - beta * z[0] - gamma * sg * abs(z[0])]
        ref = solve_ivp(f, (0, abs(du)), [z0], rtol=1e-11, atol=1e-13).y[0, -1]
        assert _exp_step(np.array([z0]), np.array([du]), A, beta, gamma)[0] == pytest.approx(ref, abs=1e-8)


@pytest.mark.parametrize("kind", ["preisach_dynamic", "preisach"])
def test_surrogate_in_periodic_collocation_reproduces_exact_model(ident, kind):
    act = build_actuator(ident, kind)
    H, coef = [0, 2, 4], np.array([65.0, 50.0, 0.0, 0.0, 30.0])  # u = 65 + 50 cos2ψ + 30 sin4ψ [V]
    nx = act.n_states
    assert nx == (3 if kind == "preisach_dynamic" else 1)
    t, x, xd = ca.SX.sym("t"), ca.SX.sym("x", nx), ca.SX.sym("xd", nx)
    p = ca.SX.sym("p", 5)
    E = ca.vertcat(1, ca.cos(2 * t), ca.sin(2 * t), ca.cos(4 * t), ca.sin(4 * t))
    Ed = ca.vertcat(0, -2 * ca.sin(2 * t), 2 * ca.cos(2 * t), -4 * ca.sin(4 * t), 4 * ca.cos(4 * t))
    u, ud = ca.dot(E, p), ca.dot(Ed, p)
    res = ca.Function("r", [t, x, xd, ca.SX.sym("u", 0), p], [act.residual()(x, xd, u, ud)])
    out = ca.Function("y", [t, x, xd, ca.SX.sym("u", 0), p], [act.delta()(x, u)])
    ocp = PeriodicOCP(CollocationGrid(64, 3), nx, res, params=[Parameter("v", 5)], outputs=out,
                      output_names=["delta"])
    psi = 2 * np.pi * np.arange(256) / 256
    u_s = harmonic_basis(H, psi) @ coef
    h0 = act.initial_guess(u_s, psi)
    f = interp1d(np.r_[psi, 2 * np.pi], np.c_[h0, h0[:, :1]], axis=1)
    sol = ocp.solve(initial=lambda tq: f(np.mod(tq, 2 * np.pi)), fix_params={"v": coef})
    assert sol.stats.success
    lo, hi = act.bounds()
    assert np.all(sol.x(psi) > lo[:, None]) and np.all(sol.x(psi) < hi[:, None])
    exact = act.delta_of_voltage(u_s, psi)
    err = np.max(np.abs(sol.y(psi)[0] - exact)) / act.stroke
    key = "dynamic" if kind == "preisach_dynamic" else "static"
    reported = ident.measures["surrogate_max_error_of_stroke"][key]
    assert reported < 0.025
    assert err <= reported
    # the NLP's smoothed surrogate agrees with the surrogate's own exact-step periodic response
    assert np.max(np.abs(sol.y(psi)[0] - act.surrogate.periodic_output(u_s)[0])) < 0.005
