"""T-matrix identification, gain and scaling (seed 000, Eq. 9.7, 9.10, 9.12, Eq. 3.3–3.5)."""
import numpy as np
import pytest
from scipy.linalg import lstsq, sqrtm

from periodic_ocp.control.isolator_loops import steady_state_plant
from periodic_ocp.control.tmatrix import (grid_peak, identify_by_perturbation, objective,
                                          optimal_gain, optimal_input, scale_to_limit,
                                          single_harmonic_peak, tmatrix_control)
from periodic_ocp.core.fourier import harmonic_basis
from periodic_ocp.isolator import TABLE_9_1, harmonic_input, periodic_steady_state

RNG = np.random.default_rng(7)


def _spd(n, rng):
    A = rng.normal(size=(n, n))
    return A @ A.T + 0.1 * np.eye(n)


# -- identification -------------------------------------------------------------------------------
def test_perturbation_of_linear_plant_returns_the_plant_matrix():
    A, b = RNG.normal(size=(5, 3)), RNG.normal(size=5)
    u0 = np.array([0.3, -1.0, 2.0])
    r = identify_by_perturbation(lambda u: b + A @ u, u0, [0.7, -0.2, 1.5])
    np.testing.assert_allclose(r.T, A, atol=1e-12)
    np.testing.assert_allclose(r.z0, b + A @ u0, atol=1e-14)
    assert r.n_evaluations == 4
    assert identify_by_perturbation(lambda u: b + A @ u, u0, 0.1, central=True).n_evaluations == 7


def test_forward_and_central_differences_on_a_quadratic_plant():
    # z_i = a_i·u + ½ uᵀ H_i u: exact Jacobian a_i + H_i u0; central differences are exact for a
    # quadratic, forward ones are off by ½ δ H_i e_j (Eq. 9.12 on a bilinear-like plant).
    a = RNG.normal(size=(2, 2))
    H = np.stack([_spd(2, RNG), -_spd(2, RNG)])
    z = lambda u: a @ u + 0.5 * np.einsum("i,kij,j->k", u, H, u)
    u0, d = np.array([0.4, -0.8]), 0.3
    J = a + np.einsum("kij,j->ki", H, u0)
    np.testing.assert_allclose(identify_by_perturbation(z, u0, d, central=True).T, J, atol=1e-12)
    np.testing.assert_allclose(identify_by_perturbation(z, u0, d).T, J + 0.5 * d * H.diagonal(axis1=1, axis2=2),
                               atol=1e-12)


@pytest.mark.parametrize("delta", [0.0, np.nan, [0.1, 0.0], [0.1, 0.2, 0.3]])
def test_identification_rejects_bad_perturbations(delta):
    with pytest.raises(ValueError):
        identify_by_perturbation(lambda u: u, np.zeros(2), delta)


def test_identification_rejects_bad_plant_output():
    with pytest.raises(ValueError, match="finite 1-D"):
        identify_by_perturbation(lambda u: np.full(2, np.nan), np.zeros(2), 0.1)


# -- gain and optimal input -----------------------------------------------------------------------
def test_optimal_input_is_the_least_squares_minimiser_and_the_gradient_vanishes():
    T, z0, u0 = RNG.normal(size=(6, 3)), RNG.normal(size=6), RNG.normal(size=3)
    W1, W2 = _spd(6, RNG), _spd(3, RNG)
    u = optimal_input(T, z0, W1, W2, u0=u0)
    # independent: stacked least squares  min ‖W1^½ (z0 + T(u−u0))‖² + ‖W2^½ u‖²
    L1, L2 = np.real(sqrtm(W1)), np.real(sqrtm(W2))
    A = np.vstack([L1 @ T, L2])
    rhs = np.concatenate([-L1 @ (z0 - T @ u0), np.zeros(3)])
    np.testing.assert_allclose(u, lstsq(A, rhs)[0], rtol=1e-9, atol=1e-12)
    z = z0 + T @ (u - u0)
    np.testing.assert_allclose(2 * T.T @ W1 @ z + 2 * W2 @ u, 0.0, atol=1e-10)
    for du in np.eye(3) * 1e-3:  # a minimum, not only a stationary point
        assert objective(u + du, T, z0, W1, W2, u0) > objective(u, T, z0, W1, W2, u0)


def test_gain_is_minus_inverse_for_square_T_and_no_input_weight():
    T = RNG.normal(size=(2, 2))
    np.testing.assert_allclose(optimal_gain(T, 1.0, 0.0), -np.linalg.inv(T), atol=1e-12)
    np.testing.assert_allclose(optimal_gain(T, [2.0, 2.0], [0.0, 0.0]), -np.linalg.inv(T), atol=1e-12)


@pytest.mark.parametrize("W1, W2, match", [
    (0.0, 0.0, "W1 must not be zero"),
    (-1.0, 0.0, "positive semi-definite"),
    (1.0, -0.5, "positive semi-definite"),
    (np.array([[1.0, 2.0], [0.0, 1.0]]), 0.0, "symmetric"),
    (np.eye(3), 0.0, "W1 must be"),
    (1.0, np.eye(3), "W2 must be"),
])
def test_gain_rejects_bad_weights(W1, W2, match):
    with pytest.raises(ValueError, match=match):
        optimal_gain(np.eye(2), W1, W2)


def test_gain_rejects_rank_deficient_T_without_input_weight_but_accepts_it_with_one():
    T = np.array([[1.0, 2.0], [2.0, 4.0], [0.5, 1.0]])
    with pytest.raises(ValueError, match="singular|ill-conditioned"):
        optimal_gain(T, 1.0, 0.0)
    assert np.all(np.isfinite(optimal_gain(T, 1.0, 0.1)))


def test_optimal_input_rejects_mismatched_shapes():
    with pytest.raises(ValueError, match="z0 has length"):
        optimal_input(np.eye(2), np.zeros(3))
    with pytest.raises(ValueError, match="u0 has length"):
        optimal_input(np.eye(2), np.zeros(2), u0=np.zeros(3))
    with pytest.raises(ValueError, match="2-D"):
        optimal_input(np.ones(2), np.zeros(2))


# -- scaling (Eq. 9.10) ---------------------------------------------------------------------------
def test_scaling_down_single_harmonic():
    u = np.array([1.6857, -2.2857])
    s = scale_to_limit(u, single_harmonic_peak, 1.0)
    assert np.hypot(*s) == pytest.approx(1.0, abs=1e-15)
    assert u[0] * s[1] - u[1] * s[0] == pytest.approx(0.0, abs=1e-15) and u @ s > 0
    inside = np.array([0.3, -0.4])
    np.testing.assert_array_equal(scale_to_limit(inside, single_harmonic_peak, 1.0), inside)
    with pytest.raises(ValueError, match="limit"):
        scale_to_limit(u, single_harmonic_peak, 0.0)


def test_grid_peak_matches_a_dense_evaluation_and_scales_multi_harmonic_inputs_to_the_limit():
    harm = [0, 1, 3, 4]
    peak = grid_peak(harm, n_inputs=2)
    u = RNG.normal(size=14)
    tt = np.linspace(0, 2 * np.pi, 400_001)
    E = harmonic_basis(harm, tt)
    dense = np.abs(u.reshape(2, 7) @ E.T).max()
    assert peak(u) == pytest.approx(dense, rel=1e-9)
    assert peak(u) >= dense - 1e-12  # the refined value is not below the true maximum
    s = scale_to_limit(u, peak, 0.8)
    assert np.abs(s.reshape(2, 7) @ E.T).max() == pytest.approx(0.8, rel=1e-9)
    assert grid_peak([2])(np.array([0.6, -0.8])) == pytest.approx(1.0, rel=1e-12)
    with pytest.raises(ValueError, match="coefficients"):
        peak(np.zeros(3))


# -- on the isolator: an independent closed form for T ---------------------------------------------
def _analytic_T(p):
    """Jacobian of z = [Fs_c(Ω), Fs_s(Ω)] w.r.t. [u_2c, u_2s] at u = 0, by first-order harmonic
    balance.  Phasors f = Re(f̂ e^{iΩt}); x̂0 = −iF0/D, D = K0 − mΩ² + iΩC0; U = u_2c − i u_2s.
    The Ω part of u·y is ½ U conj(ŷ); it forces δx̂ = −½ K1 U conj(ŷ)/D (ŷ = x̂0, stiffness) or
    −½ C1 U conj(ŷ)/D (ŷ = iΩ x̂0, damper), so δF̂s = ½ k U conj(ŷ) (−mΩ²)/D =: G U, and
    z = [Re, −Im] gives T = [[Re G, Im G], [−Im G, Re G]] (a rotation-scaling)."""
    w = p.omega
    D = p.K0 - p.m * w**2 + 1j * w * p.C0
    X0 = -1j * p.F0 / D
    k, y = (p.K1, X0) if p.device == "stiffness" else (p.C1, 1j * w * X0)
    G = 0.5 * k * np.conj(y) * (-p.m * w**2) / D
    Z0 = (p.K0 + 1j * w * p.C0) * X0
    return np.array([[G.real, G.imag], [-G.imag, G.real]]), np.array([Z0.real, -Z0.imag])


@pytest.mark.parametrize("device", ["stiffness", "damper"])
def test_isolator_T_by_perturbation_equals_the_harmonic_balance_jacobian(device):
    p = TABLE_9_1.with_device(device)
    T_ref, z0_ref = _analytic_T(p)
    r = identify_by_perturbation(steady_state_plant(p), np.zeros(2), 1e-4, central=True)
    np.testing.assert_allclose(r.z0, z0_ref, atol=1e-9)
    np.testing.assert_allclose(r.T, T_ref, atol=1e-7)


def test_isolator_open_loop_against_the_seed():
    """§9.4.2: seed unscaled (1.8186, −2.1271), |u| = 2.80; scaled (0.6498, −0.7601) giving 28 % at
    Ω and 10 % at 3Ω (Fig. 9.8).  Ours: |u| = 2.840 = 2|Ko+iΩCo||D|/(K1 mΩ²) exactly; the seed's T is
    ≈ 4° rotated (a transient-polluted time-domain identification, see the figure script), so its
    input is compared within 2 % in |u| and 5° in angle.  The scaled Ω/3Ω amplitudes the seed
    quotes to whole percent: within 1 percentage point."""
    p = TABLE_9_1
    w, D = p.omega, p.K0 - p.m * p.omega**2 + 1j * p.omega * p.C0
    r = tmatrix_control(steady_state_plant(p), np.zeros(2), 1e-4, peak=single_harmonic_peak, limit=1.0)
    assert np.linalg.norm(r.u_unscaled) == pytest.approx(
        2 * abs(p.K0 + 1j * w * p.C0) * abs(D) / (p.K1 * p.m * w**2), rel=1e-5)
    seed = np.array([1.8186, -2.1271])
    assert np.linalg.norm(r.u_unscaled) == pytest.approx(np.linalg.norm(seed), rel=0.02)
    cosang = r.u_unscaled @ seed / np.linalg.norm(r.u_unscaled) / np.linalg.norm(seed)
    assert np.degrees(np.arccos(cosang)) < 5.0
    assert np.hypot(*r.u) == pytest.approx(1.0, abs=1e-12) and r.scale < 1
    ss = periodic_steady_state(p, harmonic_input(*r.u, p.omega))
    a = ss.support_amplitudes()
    assert abs(a[1] - 0.28) < 0.01 and abs(a[3] - 0.10) < 0.01
    np.testing.assert_allclose(r.z_achieved, ss.z, atol=1e-9)
    assert r.n_evaluations == 4
