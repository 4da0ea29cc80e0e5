"""Biot–Savart kernels vs closed forms: straight segment (angle form), a 360-gon vs a ring's centre
velocity Γ/2a, the Vatistas n = 2 swirl profile and the Lamb–Oseen constant of core growth."""
import numpy as np
import pytest
import scipy.optimize

from periodic_ocp.rotor.wake import biot_savart
from periodic_ocp.rotor.wake.biot_savart import OSEEN_ALPHA, core_radius, segment_velocity


def _angle_form(P, A, B, gamma):
    """Γ/(4πh)(cos θ1 − cos θ2) along ê = (B−A) × (P−A)/|…| (Katz & Plotkin §2.13)."""
    e = (B - A) / np.linalg.norm(B - A)
    r1, r2 = P - A, P - B
    foot = A + np.dot(r1, e) * e
    h = np.linalg.norm(P - foot)
    c1 = np.dot(r1, e) / np.linalg.norm(r1)
    c2 = np.dot(r2, e) / np.linalg.norm(r2)
    d = np.cross(e, P - foot)
    return gamma / (4 * np.pi * h) * (c1 - c2) * d / np.linalg.norm(d), h


def test_segment_matches_angle_form_without_and_with_core():
    rng = np.random.default_rng(0)
    A, B = rng.normal(size=(20, 3)), rng.normal(size=(20, 3))
    P = rng.normal(size=(20, 3)) * 2
    for rc in (1e-9, 0.3):
        for a, b, p in zip(A, B, P):
            ref, h = _angle_form(p, a, b, 1.7)
            ref = ref * h**2 / np.sqrt(rc**4 + h**4)      # Vatistas n = 2 factor on the potential swirl
            got = segment_velocity(p[None], a[None], b[None], [1.7], [rc])[0]
            assert np.allclose(got, ref, rtol=1e-6, atol=1e-12)


def test_sum_over_segments_and_blocks():
    rng = np.random.default_rng(1)
    A, B = rng.normal(size=(7, 3)), rng.normal(size=(7, 3))
    P = rng.normal(size=(50_000, 3))  # several blocks
    g = rng.normal(size=7)
    got = segment_velocity(P, A, B, g, 0.1)
    one = sum(segment_velocity(P[:5], A[i:i + 1], B[i:i + 1], g[i:i + 1], 0.1) for i in range(7))
    assert np.allclose(got[:5], one, rtol=1e-12, atol=1e-15)


def test_360_gon_centre_velocity_is_ring_value():
    a, gamma = 0.8, 2.0
    t = 2 * np.pi * np.arange(361) / 360
    pts = np.stack([a * np.cos(t), a * np.sin(t), 0 * t], axis=1)
    v = segment_velocity(np.zeros((1, 3)), pts[:-1], pts[1:], gamma, 1e-6)[0]
    assert v[2] == pytest.approx(gamma / (2 * a), rel=1e-3)   # counter-clockwise ring: up at the centre
    assert abs(v[0]) < 1e-12 and abs(v[1]) < 1e-12


def test_vatistas_profile_of_a_long_filament():
    gamma, rc, L = 1.3, 0.1, 1e4
    h = np.linspace(0.0, 1.0, 41)
    P = np.stack([0 * h, 0 * h, h], axis=1)
    v = segment_velocity(P, np.array([[-L, 0, 0]]), np.array([[L, 0, 0]]), gamma, rc)
    n = 2
    ref = gamma / (2 * np.pi) * h / (rc ** (2 * n) + h ** (2 * n)) ** (1 / n)   # Vatistas et al. 1991
    assert np.allclose(-v[:, 1], ref, rtol=1e-6, atol=1e-12)
    assert np.allclose(v[:, [0, 2]], 0.0, atol=1e-12)
    # peak swirl at h = r_c with Γ/(2√2 π r_c)
    hp = scipy.optimize.minimize_scalar(lambda s: segment_velocity(np.array([[0, 0, s]]), np.array([[-L, 0, 0]]),
                                                                   np.array([[L, 0, 0]]), gamma, rc)[0, 1],
                                        bounds=(0.02, 0.5), method="bounded", options={"xatol": 1e-8}).x
    assert hp == pytest.approx(rc, rel=1e-4)


def test_squire_growth_constant_is_lamb_oseen_peak():
    # the Lamb–Oseen swirl (1 − exp(−r²/r_c²·α))/r peaks at r = r_c iff α solves 1 + 2α = e^α
    alpha = scipy.optimize.brentq(lambda s: np.exp(s) - 1 - 2 * s, 0.5, 2.0)
    assert OSEEN_ALPHA == pytest.approx(alpha, rel=1e-5)
    assert core_radius(0.0, 0.05, 1000.0, 1e-8) == pytest.approx(0.05)
    with pytest.raises(ValueError, match="rc0"):
        core_radius(1.0, 0.0, 1.0, 1e-8)


@pytest.mark.skipif(not __import__("periodic_ocp.rotor.wake.biot_savart", fromlist=["x"]).HAVE_NUMBA,
                    reason="numba not installed")
def test_compiled_and_numpy_kernels_agree():
    rng = np.random.default_rng(3)
    P, A, B = rng.normal(size=(5, 40, 3)), rng.normal(size=(5, 30, 3)), rng.normal(size=(5, 30, 3))
    g, rc = rng.normal(size=(5, 30)), rng.uniform(0.01, 0.2, size=(5, 30))
    A[:, 0] = P[:, 0]                                   # a point on a segment end
    v1 = segment_velocity(P, A, B, g, rc, compiled=True)
    v2 = segment_velocity(P, A, B, g, rc, compiled=False)
    assert np.allclose(v1, v2, rtol=1e-12, atol=1e-14)


@pytest.mark.skipif(not biot_savart.HAVE_NUMBA, reason="numba not installed")
def test_compiled_sum_from_another_thread_equals_the_main_thread_and_numpy():
    # the main thread runs the loop on numba's threads, other threads run it serially; both must give
    # the NumPy blocks' sum (an independent implementation)
    from concurrent.futures import ThreadPoolExecutor

    rng = np.random.default_rng(3)
    pts, a, b = rng.normal(size=(6, 40, 3)), rng.normal(size=(6, 30, 3)), rng.normal(size=(6, 30, 3))
    gam, rc = rng.normal(size=(6, 30)), np.full((6, 30), 0.05)
    main = biot_savart.segment_velocity(pts, a, b, gam, rc, compiled=True)
    with ThreadPoolExecutor(1) as ex:
        other = ex.submit(biot_savart.segment_velocity, pts, a, b, gam, rc, compiled=True).result()
    ref = biot_savart.segment_velocity(pts, a, b, gam, rc, compiled=False)
    np.testing.assert_array_equal(main, other)
    np.testing.assert_allclose(main, ref, rtol=1e-12, atol=1e-14)
