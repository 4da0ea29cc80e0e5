"""The soft release of the far-wake vortices (rotor/wake/release.py): hand-computed centroids for a
tip-peaked and an exactly two-peaked loading, agreement with the model's hard arg-max rule when one
peak is clearly the highest, and continuity where the hard rule jumps."""
import numpy as np
import pytest

from periodic_ocp.rotor.wake import model
from periodic_ocp.rotor.wake.release import soft_peak_and_centroid, soft_root_centroid

EDGES = np.linspace(0.2, 1.0, 6)          # 5 panels, edges 0.2 0.36 0.52 0.68 0.84 1.0


def test_tip_peaked_loading_releases_the_tip_vortex_at_the_tip():
    # Γ rising to the tip panel: the only trailed circulation outboard of the peak leaves at the tip edge
    g = np.array([[0.1], [0.2], [0.3], [0.4], [0.6]])
    gv, xv = soft_peak_and_centroid(g, EDGES, band=0.02)
    assert gv[0] == 0.6 and xv[0] == pytest.approx(1.0, abs=1e-15)
    # root: drops 0.1 at every inner edge (0.2, 0.36, 0.52, 0.68) and 0.2 at 0.84, all inboard of the
    # peak (the next-highest panel, 0.4, is 33 % of the peak = 17 bands below: weight e^-16.7)
    xr = soft_root_centroid(g, EDGES, band=0.02)
    hand = (0.1 * (0.2 + 0.36 + 0.52 + 0.68) + 0.2 * 0.84) / 0.6
    assert xr[0] == pytest.approx(hand, abs=1e-6)


def test_two_equal_peaks_share_the_release():
    # peaks 1.0 at panels 1 and 3, dips 0.5 between: each carries weight 1/2 (others e^-25)
    g = np.array([[0.5], [1.0], [0.5], [1.0], [0.5]])
    _, xv = soft_peak_and_centroid(g, EDGES, band=0.02)
    # outboard drops: 0.5 at edge 0.52 (outboard of peak 1 only: weight 1/2), 0.5 at 0.84 and 0.5 at
    # the tip 1.0 (outboard of both: weight 1)
    hand = (0.25 * 0.52 + 0.5 * 0.84 + 0.5 * 1.0) / (0.25 + 0.5 + 0.5)
    assert xv[0] == pytest.approx(hand, abs=1e-9)
    # inboard rises: 0.5 at the root edge 0.2 (inboard of both), 0.5 at 0.36 (both), 0.5 at 0.68 (peak 3 only)
    xr = soft_root_centroid(g, EDGES, band=0.02)
    hand_r = (0.5 * 0.2 + 0.5 * 0.36 + 0.25 * 0.68) / 1.25
    assert xr[0] == pytest.approx(hand_r, abs=1e-9)


def test_a_clearly_highest_peak_gives_the_hard_rule():
    rng = np.random.default_rng(3)
    # a mid-span peak ~30 % above everything else (15 bands: weight e^-15) plus an outboard shoulder,
    # 8 azimuths; the hard rule's neighbours are far enough below for 1e-6
    g = np.array([[0.5, 1.0, 0.6, 0.7, 0.3]]).T * (1 + 0.02 * rng.standard_normal((5, 8)))
    gv_h, xv_h = model._peak_and_centroid(g, EDGES)
    gv_s, xv_s = soft_peak_and_centroid(g, EDGES, band=0.02)
    assert np.array_equal(gv_s, gv_h)
    assert np.allclose(xv_s, xv_h, atol=1e-6)
    assert np.allclose(soft_root_centroid(g, EDGES, 0.02), model._root_centroid(g, EDGES), atol=1e-6)


def test_release_is_continuous_where_the_hard_rule_jumps():
    # the inner peak rises through the tip peak: the hard release radius jumps, the soft one moves
    # by no more than (its total change) x (a fraction of the band's width per step)
    t = np.linspace(0.9, 1.1, 401)
    g = np.stack([np.array([0.3, 1.0 * s, 0.5, 0.6, 1.0]) for s in t], axis=1)
    _, hard = model._peak_and_centroid(g, EDGES)
    _, soft = soft_peak_and_centroid(g, EDGES, band=0.02)
    assert np.max(np.abs(np.diff(hard))) > 0.1                      # the hard rule's jump
    assert np.max(np.abs(np.diff(soft))) < 0.01                     # 400 steps across 5 band widths
    # at the ends the lower peak is 10 % = 5 bands down: weight ≈ e^-5, moving x_v by at most that
    # weight times the span it could pull the centroid over (0.8 R)
    bound = np.exp(-5.0) * 0.8
    assert abs(soft[0] - hard[0]) < bound and abs(soft[-1] - hard[-1]) < bound


def test_the_setting_selects_the_soft_rule_in_the_model():
    """WakeSettings.release_band: the model's release equals the soft rule's (tip and root); None keeps
    the arg-max rule; a band outside (0, 1] names the key."""
    t = np.linspace(0.0, 1.0, 7)
    g = np.stack([np.array([0.3, 1.0 * (0.95 + 0.1 * s), 0.5, 0.6, 1.0]) for s in t], axis=1)
    x_hard = model._peak_and_centroid(g, EDGES)[1]
    np.testing.assert_array_equal(model._peak_and_centroid(g, EDGES, None)[1], x_hard)
    np.testing.assert_allclose(model._peak_and_centroid(g, EDGES, 0.05)[1], soft_peak_and_centroid(g, EDGES, 0.05)[1],
                               rtol=0, atol=1e-15)
    np.testing.assert_allclose(model._inboard_centroids(g, EDGES, 1, 0.05)[0], soft_root_centroid(g, EDGES, 0.05),
                               rtol=0, atol=1e-15)
    assert model.WakeSettings(release_band=0.02).release_band == 0.02
    with pytest.raises(model.WakeError, match="release_band"):
        model.WakeSettings(release_band=0.0)
