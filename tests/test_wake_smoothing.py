"""The far-wake smoothing option of the free wake: a 5-point moving average leaves a straight vortex
(and a uniformly spaced one) unchanged — the filter's closed form — and the markers younger than
``smoothing_age_revs`` untouched; a helix's ragged far end is smoothed; a bad value names its key."""
import numpy as np
import pytest

from periodic_ocp.rotor.wake.model import FreeWake, WakeError, WakeSettings


def _fw(**kw):
    return FreeWake(4, WakeSettings(step_deg=30.0, length_revs=2.0, **kw))


def test_straight_vortex_is_unchanged_and_young_markers_untouched():
    fw = _fw(far_smoothing=3, smoothing_age_revs=1.0)
    n_psi, n_m = fw.s.n_psi, fw.s.n_age + 1
    age = fw.age
    line = np.stack([0.3 * age, 0.1 * age - 1.0, -0.05 * age], axis=-1)       # straight, uniform markers
    chain = np.broadcast_to(line, (n_psi, n_m, 3)).copy()
    np.testing.assert_allclose(fw._smooth_far(chain), chain, atol=1e-12)
    rng = np.random.default_rng(0)
    noisy = chain + 0.01 * rng.standard_normal(chain.shape)
    out = fw._smooth_far(noisy)
    young = age / (2 * np.pi) <= 1.0
    np.testing.assert_array_equal(out[:, young], noisy[:, young])
    # fully blended ages (> 1.75 rev) short of the free end (which point reflection keeps where it is):
    # the noise is reduced (a 5-point average divides the variance of white noise by 5 per pass)
    old = (age / (2 * np.pi) >= 1.75) & (np.arange(age.size) < age.size - 1)
    assert np.std(out[:, old] - chain[:, old]) < 0.6 * np.std(noisy[:, old] - chain[:, old])


def test_off_by_default_and_bad_value_names_key():
    fw = _fw()
    c = np.random.default_rng(1).standard_normal((fw.s.n_psi, fw.s.n_age + 1, 3))
    assert fw._smooth_far(c) is c
    with pytest.raises(WakeError, match="far_smoothing"):
        WakeSettings(far_smoothing=-1)
