"""Time-domain controllers on the semi-active isolator (seed 000, §9.3–9.4, Figs. 9.11–9.18)."""
import numpy as np
import pytest
from scipy.optimize import fsolve

from periodic_ocp.control.isolator_loops import (adaptive_loop, closed_loop, cycle_amplitudes,
                                                 offline_tmatrix, open_loop, steady_state_plant)
from periodic_ocp.control.tmatrix import (Identification, optimal_gain, optimal_input,
                                          scale_to_limit, single_harmonic_peak)
from periodic_ocp.isolator import TABLE_9_1, passive_transmissibility, simulate

P = TABLE_9_1
PASSIVE = passive_transmissibility(P)


@pytest.fixture(scope="module")
def ident():
    return offline_tmatrix(P)


def _scale(u):
    return scale_to_limit(u, single_harmonic_peak, 1.0)


def test_cycle_amplitudes_of_a_known_signal():
    t = P.period * np.arange(5 * 64 + 1) / 64
    f = 0.3 * np.sin(P.omega * t + 0.4) + 0.1 * np.cos(3 * P.omega * t)
    tc, a = cycle_amplitudes(t, f, P)
    np.testing.assert_allclose(a, 0.3, atol=1e-12)
    np.testing.assert_allclose(cycle_amplitudes(t, f, P, 3)[1], 0.1, atol=1e-12)
    np.testing.assert_allclose(tc, P.period * np.arange(1, 6))


def test_state_is_continuous_across_updates_and_the_phase_change(ident):
    """The loop integrates in blocks; one uninterrupted solve_ivp run of the same input and phase step
    (periodic_ocp.isolator.simulate) must give the same history."""
    ph = np.radians(60)
    ol = open_loop(P, ph, t_change=4 * np.pi, t_end=12 * np.pi, ident=ident, rtol=1e-11, atol=1e-13)
    u = ol.u_final
    w2 = 2 * P.omega
    t, x, v, uu, F, Fs = simulate(P, 12 * np.pi, lambda t: u[0] * np.cos(w2 * t) + u[1] * np.sin(w2 * t),
                                  phase_of_t=lambda t: ph if t >= 4 * np.pi else 0.0, rtol=1e-11,
                                  atol=1e-13, max_step=P.period / 64, n_out_per_period=64)
    np.testing.assert_allclose(ol.t, t, atol=1e-12)
    np.testing.assert_allclose(ol.Fs, Fs, atol=2e-7)
    np.testing.assert_allclose(ol.F, F, atol=1e-12)


@pytest.mark.parametrize("deg", [0, 45])
def test_open_loop_time_domain_reaches_the_exact_periodic_steady_state(ident, deg):
    ol = open_loop(P, np.radians(deg), ident=ident)
    np.testing.assert_allclose(ol.u_final, _scale(optimal_input(ident.T, ident.z0)), atol=1e-14)
    exact = np.hypot(*steady_state_plant(P, np.radians(deg))(ol.u_final)) / P.F0
    assert ol.settled and ol.steady_amplitude == pytest.approx(exact, abs=1e-7)


def test_open_loop_is_worse_than_passive_beyond_the_seeds_40_degrees(ident):
    """Fig. 9.14: open loop above the passive level for |φ| > 40°.  Our crossing is at −36.5°/+37.9°
    (the script solves it); here: better at ±30°, worse at ±45°."""
    for deg, worse in ((30, False), (-30, False), (45, True), (-45, True)):
        ol = open_loop(P, np.radians(deg), ident=ident, t_end=24 * np.pi)
        assert (ol.steady_amplitude > PASSIVE) is worse


def test_closed_loop_without_phase_change_converges_to_the_steady_state_fixed_point(ident):
    """Second method: the fixed point u* = scale(u* + T̄ z_ss(u*)) of the exact steady-state map.
    It lies on |u| = 1 (hence a root in the angle only), and it is close to the open-loop optimum
    scale(T̄ z0): they coincide for a linear plant, here the bilinear curvature moves it by ≈ 1.5°
    at the same |Fs(Ω)| to 0.05 %."""
    cl = closed_loop(P, 0.0, ident=ident, t_end=30 * np.pi)
    gain, z = optimal_gain(ident.T), steady_state_plant(P)

    def resid(a):
        u = np.array([np.cos(a[0]), np.sin(a[0])])
        step = u + gain @ z(u)
        return [np.arctan2(step[1], step[0]) - a[0]]

    a0 = np.arctan2(cl.u_final[1], cl.u_final[0])
    a_star = fsolve(resid, [a0 + 0.05], xtol=1e-12)[0]
    u_star = np.array([np.cos(a_star), np.sin(a_star)])
    assert np.linalg.norm(u_star + gain @ z(u_star)) > 1  # the scaling is active at the fixed point
    assert cl.settled
    np.testing.assert_allclose(cl.u_final, u_star, atol=1e-4)
    u_open = _scale(optimal_input(ident.T, ident.z0))
    assert np.degrees(abs(a_star - np.arctan2(u_open[1], u_open[0]))) < 2.0
    assert cl.steady_amplitude == pytest.approx(np.hypot(*z(u_open)), rel=5e-4)


def test_closed_loop_after_phase_change_with_the_seeds_T_reproduces_the_seeds_inputs(ident):
    """§9.4.3.1: after φ = 45° / 90° the seed's inputs are (−0.3097, −0.9508) / (−0.9265, −0.3762).
    Ours with the exact off-line T differ by ≈ 0.05 / 0.08; with the rotation-scaling T that
    reproduces the seed's own unscaled input (1.8186, −2.1271) (its T is ≈ 4° off the exact
    Jacobian) they agree to 0.005."""
    Zc, Uc = complex(ident.z0[0], -ident.z0[1]), complex(1.8186, 2.1271)
    G = -Zc / Uc
    T_seed = np.array([[G.real, G.imag], [-G.imag, G.real]])
    seed_ident = Identification(T=T_seed, z0=ident.z0, u0=np.zeros(2), delta=np.zeros(2),
                                n_evaluations=0, wall_time=0.0)
    for deg, seed in ((45, [-0.3097, -0.9508]), (90, [-0.9265, -0.3762])):
        cs = closed_loop(P, np.radians(deg), ident=seed_ident)
        assert cs.settled
        np.testing.assert_allclose(cs.u_final, seed, atol=5e-3)
        cl = closed_loop(P, np.radians(deg), ident=ident)
        assert 0.03 < np.linalg.norm(cl.u_final - seed) < 0.1
        assert PASSIVE > cl.steady_amplitude > 0.29  # better than open loop/passive, worse than before


def test_adaptive_controller_retains_its_effectiveness_after_a_90_degree_change():
    """Figs. 9.16–9.18: the adaptive loop returns to the pre-change level.  Reference: the best
    scaled 2Ω input is the same for any disturbance phase (time-shift invariance), 0.2796 Fo."""
    ad = adaptive_loop(P, np.radians(90))
    tc, a = ad.cycle_amplitudes()
    before = a[int(round(ad.t_change / P.period)) - 1]
    assert ad.settled
    assert ad.steady_amplitude == pytest.approx(before, rel=0.01)
    assert ad.steady_amplitude == pytest.approx(0.2796, rel=0.01)
    assert np.hypot(*ad.u_final) == pytest.approx(1.0, abs=1e-12)
    # the batch T from the small-input sequence is close to the exact Jacobian (start-up transient
    # in the first 6-cycle step pollutes it by a few per cent)
    T_exact = offline_tmatrix(P).T
    assert np.abs(ad.info["batch"].T - T_exact).max() < 0.1 * np.abs(T_exact).max()
    assert np.nanmin(ad.forgetting) == pytest.approx(0.15)  # the phase change triggers forgetting
    # the fixed-T closed loop does not recover (Fig. 9.14)
    assert closed_loop(P, np.radians(90)).steady_amplitude > 1.3 * ad.steady_amplitude


def test_loop_argument_checks(ident):
    with pytest.raises(ValueError, match="whole number of periods"):
        closed_loop(P, 0.5, t_change=1.0, ident=ident)
    with pytest.raises(ValueError, match="after t_change"):
        open_loop(P, 0.5, t_change=10 * np.pi, t_end=10 * np.pi, ident=ident)
    with pytest.raises(ValueError, match="after the phase change"):
        adaptive_loop(P, 0.5, t_change=12 * np.pi)
    with pytest.raises(ValueError, match="exceeds the limit"):
        adaptive_loop(P, 0.5, batch_inputs=[(0, 0), (1.5, 0), (0, 0.2)])
    with pytest.raises(ValueError, match="model"):
        adaptive_loop(P, 0.5, model="origin")
