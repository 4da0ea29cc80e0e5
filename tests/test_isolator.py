"""The Ch. 9 isolator: closed form, time marching to steady state, the OCP against the seed's T-matrix."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from periodic_ocp.core import CollocationGrid, FreeControl, HarmonicControl, harmonics_from_samples
from periodic_ocp.isolator import (TABLE_9_1, build_isolator_ocp, harmonic_input,
                                   passive_transmissibility, periodic_steady_state)

P = TABLE_9_1


@pytest.mark.parametrize("device", ["stiffness", "damper"])
def test_passive_transmissibility_closed_form(device):
    p = P.with_device(device)
    w = p.omega
    closed = abs(p.K0 + 1j * w * p.C0) / abs(p.K0 - p.m * w**2 + 1j * w * p.C0)
    assert passive_transmissibility(p) == pytest.approx(closed, rel=1e-14)
    ss = periodic_steady_state(p)
    assert ss.support_amplitudes([1])[1] == pytest.approx(closed, rel=1e-9)
    # seed Fig. 9.6b: "41 % of the excitation force"
    assert closed == pytest.approx(0.41, abs=0.005)


def time_marching_steady_state(p, u_of_t, n_periods=60, n=512):
    """scipy integration from rest, run to steady state; harmonics of Fs over the last period."""
    def f(t, y):
        u = u_of_t(t)
        return [y[1], (p.disturbance(t) - p.damping(u) * y[1] - p.stiffness(u) * y[0]) / p.m]
    T = p.period
    t_last = (n_periods - 1) * T + T * np.arange(n) / n
    s = solve_ivp(f, (0, n_periods * T), [0, 0], method="DOP853", rtol=1e-12, atol=1e-14, t_eval=t_last)
    u = np.array([u_of_t(t) for t in s.t])
    return harmonics_from_samples(p.support_force(s.y[0], s.y[1], u), [0, 1, 2, 3, 4, 5])


@pytest.mark.parametrize("device", ["stiffness", "damper"])
def test_collocation_matches_time_marching_to_1e6(device):
    p = P.with_device(device)
    u = np.array([0.65, -0.76])  # the seed's scaled stiffness input (Fig. 9.8)
    ocp = build_isolator_ocp(p, CollocationGrid(60, 3, "legendre", p.period), HarmonicControl("u", [2]),
                             n_report=5)
    sol = ocp.solve(fix_controls={"u": u})
    ref = time_marching_steady_state(p, harmonic_input(u[0], u[1], p.omega))
    got = sol.coef["Fs"][0][:11]
    big = np.abs(ref) > 1e-3
    np.testing.assert_allclose(got[big], ref[big], rtol=1e-6)
    np.testing.assert_allclose(got[~big], ref[~big], atol=1e-7)


def test_collocation_sensitivity_matches_finite_differences_of_shooting():
    # the analytical T-matrix (CasADi, implicit function theorem) against perturbation of the exact orbit
    p = P
    ocp = build_isolator_ocp(p, CollocationGrid(60, 4, "legendre", p.period), HarmonicControl("u", [2]))
    u0 = np.array([0.3, -0.4])
    S = ocp.sensitivity(ocp.solve(fix_controls={"u": u0}), "Fs", ["u"])[0, 1:3, :]
    d = 1e-5
    z = lambda u: periodic_steady_state(p, harmonic_input(u[0], u[1], p.omega)).z
    fd = np.column_stack([(z(u0 + d * e) - z(u0 - d * e)) / (2 * d) for e in np.eye(2)])
    np.testing.assert_allclose(S, fd, rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize("device,objective", [("stiffness", "first_harmonic"), ("damper", "total_force")])
def test_free_form_ocp_verified_by_resimulation_and_beats_scaled_tmatrix(device, objective):
    p = P.with_device(device)
    g = CollocationGrid(60, 3, "legendre", p.period)
    ocp = build_isolator_ocp(p, g, FreeControl("u", -1, 1, degree=1), objective)
    sol = ocp.solve()
    knots = sol.controls["u"]
    ctrl = ocp.controls[0]
    u_of_t = lambda t: float(ctrl.evaluate(knots, [t], p.period)[0])
    ss = periodic_steady_state(p, u_of_t, breakpoints=g.t_start)
    c = sol.coef["Fs"][0]
    # the OCP's claim against an independent exact re-simulation of its own u(t): 1 %
    assert np.hypot(c[1], c[2]) == pytest.approx(ss.support_amplitudes([1])[1], rel=0.01)
    if objective == "total_force":
        assert np.sqrt(sol.objective) == pytest.approx(ss.rms_force, rel=0.01)
    # |u| ≤ 1 on a dense grid
    dense = np.linspace(0, p.period, 50001)
    assert np.max(np.abs(ctrl.evaluate(knots, dense, p.period))) <= 1 + 1e-7
    # the seed's scaled T-matrix input (Fig. 9.8 / Fig. 9.10) on the same exact model
    seed_u = np.array([0.6498, -0.7601]) if device == "stiffness" else np.array([-2.4527, -2.1057]) / 3.2327
    ref = periodic_steady_state(p, harmonic_input(seed_u[0], seed_u[1], p.omega))
    if objective == "first_harmonic":
        assert ss.support_amplitudes([1])[1] < 0.8 * ref.support_amplitudes([1])[1]
    else:
        assert ss.rms_force < 0.95 * ref.rms_force


def test_harmonic_ocp_reaches_scaled_tmatrix_level_seed_fig_9_8():
    # restricted to 2Ω with |u| ≤ 1 the optimum is (nearly) the scaled T-matrix input: 28 % at Ω, 10 % at 3Ω
    p = P
    ocp = build_isolator_ocp(p, CollocationGrid(60, 3, "legendre", p.period),
                             HarmonicControl("u", [2], -1, 1, initial=[0.6, -0.8]))
    sol = ocp.solve()
    c = sol.coef["Fs"][0]
    assert np.hypot(c[1], c[2]) == pytest.approx(0.28, abs=0.005)   # seed Fig. 9.8: 0.28
    assert np.hypot(c[5], c[6]) == pytest.approx(0.10, abs=0.01)    # seed Fig. 9.8: 0.10
    assert np.hypot(*sol.controls["u"]) == pytest.approx(1.0, abs=1e-4)  # the limit is active
