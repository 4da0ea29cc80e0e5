"""The wake relaxation's fixed point does not depend on where it starts (a warm start from another
circulation's wake reaches the cold start's wake: the second method for the same fixed point), and
the rigid far-wake tail continues each vortex element in a straight line at one velocity (its
closed form), leaving the free part's settings checks in place."""
import numpy as np
import pytest

from periodic_ocp.rotor.wake.model import FreeWake, WakeError, WakeSettings

N = 4


def _gamma(fw, CT, shape, mu, one_per_rev=0.2):
    g = {"uniform": np.ones_like(fw.stations), "linear": fw.stations}[shape]
    gam = np.tile(g[:, None], (1, fw.s.n_psi)) * (1 + one_per_rev * np.sin(fw.psi))[None, :]
    return gam * CT / fw.thrust_coefficient(gam, mu)


def test_warm_start_from_another_circulation_reaches_the_cold_fixed_point():
    s = WakeSettings(step_deg=15.0, length_revs=1.0, tol_geometry=1e-8, tol_inflow=1e-8, max_iter=400)
    fw = FreeWake(N, s)
    a = fw.relax(_gamma(fw, 0.004, "uniform", 0.3), 0.3, 0.05)      # another thrust, another root radius
    g2 = _gamma(fw, 0.006, "linear", 0.3)
    cold = fw.relax(g2, 0.3, 0.05)
    warm = fw.relax(g2, 0.3, 0.05, initial=a)
    scale = np.abs(cold.inflow).mean()
    assert np.abs(warm.inflow - cold.inflow).max() < 1e-5 * scale
    np.testing.assert_allclose(warm.chains, cold.chains, atol=1e-6)


def test_rigid_tail_continues_each_element_straight_at_one_velocity():
    s = WakeSettings(step_deg=15.0, length_revs=2.0, tail_revs=2.0)
    fw = FreeWake(N, s)
    sol = fw.relax(_gamma(fw, 0.005, "linear", 0.0, one_per_rev=0.0), 0.0, 0.0)
    nf, npsi = s.n_free, s.n_psi
    assert sol.tip.shape[1] == s.n_age + 1 == nf + 2 * npsi + 1
    # the element released at ψ_c sits at time ψ_i at age j = i − c (mod n_psi): follow it into the tail
    i = np.arange(npsi)
    steps = []
    for j in range(nf, s.n_age):
        steps.append(sol.tip[(i + j + 1) % npsi, j + 1] - sol.tip[(i + j) % npsi, j])
    steps = np.array(steps)                                          # (ages, releases, 3)
    np.testing.assert_allclose(steps, np.broadcast_to(steps[:1, :1], steps.shape), atol=1e-12)
    # hover: one axial velocity, the tail keeps the last free radius and descends
    assert abs(steps[0, 0, 0]) < 1e-12 and abs(steps[0, 0, 1]) < 1e-12 and steps[0, 0, 2] < 0
    r = np.hypot(sol.tip[..., 0], sol.tip[..., 1])
    np.testing.assert_allclose(r[:, nf:], np.broadcast_to(r[:, nf:nf + 1], r[:, nf:].shape), atol=1e-9)


def test_bad_tail_names_its_key():
    with pytest.raises(WakeError, match="tail_revs"):
        WakeSettings(tail_revs=-1.0)


def test_periodic_interpolant_is_exact_for_a_band_limited_signal():
    from periodic_ocp.rotor.wake.model import periodic_interpolant

    p = 2 * np.pi * np.arange(12) / 12
    f = lambda t: 1 + np.cos(t) - 0.3 * np.sin(2 * t) + 0.1 * np.cos(5 * t)   # noqa: E731
    q = np.array([0.1, 2.3, 5.9])
    np.testing.assert_allclose(periodic_interpolant(f(p)[None], q)[0], f(q), atol=1e-13)


def test_oversampled_inflow_holds_the_wake_azimuths_and_smooth_interpolation_between():
    s = WakeSettings(step_deg=15.0, length_revs=1.0, inflow_substeps=3, near_wake_step_deg=5.0)
    fw = FreeWake(N, s)
    sol = fw.relax(_gamma(fw, 0.005, "linear", 0.3), 0.3, 0.05)
    assert sol.inflow_fine.shape == (s.n_panels, 3 * s.n_psi)
    np.testing.assert_allclose(sol.inflow_fine[:, ::3], sol.inflow, atol=1e-12)   # q = 0: the same wake
    # between the wake azimuths the samples stay within the range of their neighbours' order
    assert np.abs(sol.inflow_fine).max() < 3 * np.abs(sol.inflow).max()
    assert sol.field_samples() is sol.inflow_fine


@pytest.mark.parametrize("kw,key", [(dict(step_deg=10.0, near_wake_step_deg=4.0), "near_wake_step_deg"),
                                    (dict(inflow_substeps=0), "inflow_substeps")])
def test_bad_resolution_settings_name_their_key(kw, key):
    with pytest.raises(WakeError, match=key):
        WakeSettings(**kw)
