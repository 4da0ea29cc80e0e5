"""The closed-form hover references (rotor.wake.hover_references) against a second method: the vortex
cylinder's sheet velocity against a Biot–Savart stack of rings, BEMT's κ against its integrals in
closed form, Landgrebe's geometry against its defining numbers; and the inboard-trailer release radii
against a hand count."""
import numpy as np
import pytest

from periodic_ocp.rotor.wake.biot_savart import segment_velocity
from periodic_ocp.rotor.wake.hover_references import bemt_kappa, cylinder_descent, cylinder_sheet_factor, landgrebe_tip
from periodic_ocp.rotor.wake.model import _inboard_centroids, _root_centroid


def test_cylinder_sheet_velocity_vs_stack_of_rings():
    # rings of radius a, Γ each, pitch p, from z = 0 down to −L (γ = Γ/p), turning clockwise seen from
    # above (downwash inside, as a hover tip vortex): the axial velocity on the surface half-way
    # between two rings, d1 below the top, against γ F
    a, p, L, G = 0.8, 0.01, 3.0, 1.0
    th = np.linspace(0, -2 * np.pi, 361)
    ring = np.stack([a * np.cos(th), a * np.sin(th), 0 * th], -1)
    zs = -np.arange(0, L + 1e-9, p)
    A = np.concatenate([ring[:-1] + [0, 0, z] for z in zs])
    B = np.concatenate([ring[1:] + [0, 0, z] for z in zs])
    for d1 in (0.505, 1.005, 1.505):
        P = np.array([[a, 0.0, -d1]])
        w = -segment_velocity(P, A, B, np.full(len(A), G), np.full(len(A), 1e-4))[0, 2]
        assert w == pytest.approx(G / p * cylinder_sheet_factor(d1, L - d1, a), rel=0.01)
    assert cylinder_sheet_factor(1e3, 1e3, a) == pytest.approx(0.5, rel=1e-3)   # infinite: mean of γ and 0
    # the self-consistent rate: k² = NΓ F/(2π) ⇔ k = γ F with γ = NΓ/(2πk)
    k = cylinder_descent(4 * G, 1.0, 2.0, a)
    assert k == pytest.approx(4 * G / (2 * np.pi * k) * cylinder_sheet_factor(1.0, 2.0, a), rel=1e-12)


def test_bemt_kappa_closed_forms():
    # uniform Γ on x0 … 1: uniform λ, κ = 1/√(1 − x0²); Γ ∝ x from 0: λ ∝ √x, κ = (8/7)/((4/3)^{3/2}/√2)
    assert bemt_kappa(lambda x: 1.0, 0.2, 4, 0.005) == pytest.approx(1 / np.sqrt(1 - 0.04), rel=1e-8)
    assert bemt_kappa(lambda x: x, 0.0, 4, 0.005) == pytest.approx((8 / 7) / ((4 / 3) ** 1.5 / np.sqrt(2)), rel=1e-8)


def test_landgrebe_tip_numbers():
    CT, sigma, N = 0.005, 0.1, 4
    r, z = landgrebe_tip(np.array([0.0, np.pi / 2, 2 * np.pi]), CT, sigma, N)
    assert r[0] == 1.0 and r[2] == pytest.approx(0.78 + 0.22 * np.exp(-(0.145 + 0.135) * 2 * np.pi))
    assert z[1] == pytest.approx(-0.0125 * np.pi / 2)
    assert z[2] - z[1] == pytest.approx(-np.sqrt(CT) * 1.5 * np.pi, rel=3e-3)   # 1.41 √(C_T/2) ≈ √C_T


def test_inboard_trailer_release_radii_by_hand():
    edges = np.array([0.2, 0.4, 0.6, 0.8, 1.0])
    gamma = np.array([[1.0], [2.0], [3.0], [4.0]])         # a unit step at edges 0 … 3, peak in the last panel
    assert _root_centroid(gamma, edges)[0] == pytest.approx(0.5)                  # mean of 0.2 … 0.8
    x2 = _inboard_centroids(gamma, edges, 2)[:, 0]
    assert x2 == pytest.approx([0.3, 0.7])                 # two edges each
    x3 = _inboard_centroids(gamma, edges, 3)[:, 0]         # 4/3 of a unit each
    assert x3 == pytest.approx([(0.2 + 0.4 / 3) * 0.75, (0.4 * 2 / 3 + 0.6 * 2 / 3) * 0.75,
                                (0.6 / 3 + 0.8) * 0.75])


def test_untwisted_bemt_loading_balances_blade_element_and_momentum():
    # the returned λ satisfies 4Fλ² = (σa/2)(θx − λ) (a residual, not the formula), and the loading
    # integrates to C_T by quadrature; Γ_max/C_T exceeds Γ ∝ x's 3π/N
    from scipy.integrate import quad

    from periodic_ocp.rotor.wake.hover_references import untwisted_bemt_loading

    CT, sigma, N, a = 0.005, 0.1, 4, 5.73
    for tip in (False, True):
        th, shape, lam = untwisted_bemt_loading(CT, sigma, N, a, tip_loss=tip)
        x = np.linspace(0.05, 0.98, 40)
        F = 2 / np.pi * np.arccos(np.exp(-N * (1 - x) / (2 * lam(x) / x))) if tip else 1.0
        np.testing.assert_allclose(4 * F * lam(x) ** 2, 0.5 * sigma * a * (th * x - lam(x)), rtol=2e-4, atol=1e-9)
        assert quad(lambda s: 0.5 * sigma * a * shape(s) * s, 0, 1, limit=200)[0] == pytest.approx(CT, rel=1e-4)
    # θ0 against the uniform-inflow closed form 3(2C_T/σa + λ_h/2) (Leishman Eq. 3.76 for θ_tw = 0):
    # within 3 % (the exact inflow is not uniform); tip loss needs more pitch for the same thrust
    th0, shape, _ = untwisted_bemt_loading(CT, sigma, N, a)
    assert th0 == pytest.approx(3 * (2 * CT / (sigma * a) + np.sqrt(CT / 2) / 2), rel=0.03)
    assert untwisted_bemt_loading(CT, sigma, N, a, tip_loss=True)[0] > th0
    assert shape(1.0) / quad(lambda s: shape(s) * s, 0, 1, limit=200)[0] > 3.0    # Γ ∝ x gives exactly 3
