"""Batch least squares (Eq. 9.13) and variable-forgetting-factor RLS (Eq. 9.14)."""
import numpy as np
import pytest

from periodic_ocp.control.least_squares import (RecursiveLeastSquares, batch_least_squares)

RNG = np.random.default_rng(11)
A = np.array([[0.3, -1.2], [0.8, 0.5]])
Z0 = np.array([-0.33, -0.24])


def _data(n, T=A, z0=Z0, rng=RNG, noise=0.0):
    U = rng.normal(scale=0.5, size=(n, T.shape[1]))
    return U, z0 + U @ T.T + noise * rng.normal(size=(n, T.shape[0]))


# -- batch ----------------------------------------------------------------------------------------
def test_origin_model_is_the_seed_formula():
    U = RNG.normal(size=(5, 2))
    Z = U @ A.T
    est = batch_least_squares(U, Z, model="origin")
    Phi, Zc = U.T, Z.T  # the seed's column convention: Φ = [u(k) … u(k−m)]
    np.testing.assert_allclose(est.T, Zc @ Phi.T @ np.linalg.inv(Phi @ Phi.T), atol=1e-12)
    np.testing.assert_allclose(est.T, A, atol=1e-12)
    assert est.residual < 1e-12


@pytest.mark.parametrize("model", ["incremental", "intercept"])
def test_batch_recovers_T_exactly_from_noise_free_data_with_a_baseline(model):
    U, Z = _data(5)
    est = batch_least_squares(U, Z, model=model)
    np.testing.assert_allclose(est.T, A, atol=1e-12)
    if model == "intercept":
        np.testing.assert_allclose(est.z0, Z0, atol=1e-12)
    else:
        assert est.z0 is None
    assert est.residual < 1e-12
    # the through-origin fit of the literal Eq. 9.13 is biased by z0 ≠ 0
    assert np.abs(batch_least_squares(U, Z, model="origin").T - A).max() > 1e-3


def test_batch_with_noise_satisfies_the_normal_equations():
    U, Z = _data(40, noise=0.01)
    est = batch_least_squares(U, Z, model="intercept")
    Phi = np.hstack([np.ones((40, 1)), U])
    np.testing.assert_allclose(Phi.T @ (Z - Phi @ est.theta.T), 0.0, atol=1e-12)
    np.testing.assert_allclose(est.P, np.linalg.inv(Phi.T @ Phi), rtol=1e-10)
    assert 0.005 < est.residual < 0.02


def test_batch_rejects_too_few_steps_and_unexciting_inputs():
    with pytest.raises(ValueError, match="at least 3 time steps"):
        batch_least_squares(*_data(2), model="incremental")
    with pytest.raises(ValueError, match="at least 3 time steps"):
        batch_least_squares(*_data(2), model="intercept")
    U = np.outer(np.arange(5.0), [1.0, 2.0])  # collinear
    with pytest.raises(ValueError, match="persistently exciting"):
        batch_least_squares(U, Z0 + U @ A.T)
    with pytest.raises(ValueError, match="same number"):
        batch_least_squares(np.zeros((4, 2)), np.zeros((5, 2)))
    with pytest.raises(ValueError, match="model"):
        batch_least_squares(*_data(5), model="affine")


# -- recursive ------------------------------------------------------------------------------------
@pytest.mark.parametrize("model", ["incremental", "intercept", "origin"])
def test_rls_without_forgetting_equals_the_batch_fit_of_all_data(model):
    z0 = np.zeros(2) if model == "origin" else Z0
    U, Z = _data(30, z0=z0, noise=0.05)
    first = batch_least_squares(U[:6], Z[:6], model=model)
    rls = RecursiveLeastSquares.from_batch(first, sigma0=1e30)  # λ ≡ 1: plain recursive LS
    for u, z in zip(U[6:], Z[6:]):
        step = rls.update(u, z)
        assert step.forgetting == 1.0 and step.updated
    full = batch_least_squares(U, Z, model=model)
    np.testing.assert_allclose(rls.theta, full.theta, atol=1e-10)
    np.testing.assert_allclose(rls.P, full.P, atol=1e-10)


def test_variable_forgetting_factor_formula_and_lower_bound():
    P0 = np.diag([2.0, 0.5])
    rls = RecursiveLeastSquares(np.zeros((2, 2)), P0, model="origin", sigma0=0.04, lambda_min=0.15)
    u, z = np.array([0.1, 0.2]), np.array([0.01, -0.02])
    step = rls.update(u, z)
    lam = 1 - (z @ z) / (0.04 * (1 + u @ P0 @ u))
    assert step.forgetting == pytest.approx(lam, rel=1e-14) and 0.15 < lam < 1
    K = P0 @ u / (1 + u @ P0 @ u)
    np.testing.assert_allclose(rls.P, (P0 - np.outer(K, u @ P0)) / lam, rtol=1e-13)
    np.testing.assert_allclose(rls.T, np.outer(z, K), rtol=1e-13)
    big = rls.update(u, np.array([5.0, 5.0]))
    assert big.forgetting == 0.15


@pytest.mark.parametrize("model", ["incremental", "intercept"])
def test_rls_converges_to_a_known_T_and_tracks_a_step_change(model):
    """T steps from A to A2 at k = 80 (noise-free).  With the variable forgetting factor the old data
    are discounted (λ → 0.15 for a few steps) and T re-converges; with λ ≡ 1 (Σo → ∞) the estimate
    stays a compromise between the two.  Residual errors come from the finite P0 prior and the
    discounted-but-not-zero old data, hence the 1e-4 / 1e-3 tolerances (the step is 1.5)."""
    rng = np.random.default_rng(3)
    A2 = np.array([[-0.6, 0.4], [0.2, 1.1]])
    U = rng.normal(scale=0.3, size=(160, 2))
    Z = np.array([(Z0 + (A if k < 80 else A2) @ u) for k, u in enumerate(U)])
    n = 3 if model == "intercept" else 2

    def run(sigma0, stop):
        rls = RecursiveLeastSquares(np.zeros((2, n)), 1e4 * np.eye(n), model=model, sigma0=sigma0,
                                    lambda_min=0.15, last=(U[0], Z[0]))
        lam = [rls.update(u, z).forgetting for u, z in zip(U[1:stop], Z[1:stop])]
        return rls, np.array(lam)

    before, _ = run(0.0025, 80)
    assert np.abs(before.T - A).max() < 1e-4
    after, lam = run(0.0025, 160)
    assert np.abs(after.T - A2).max() < 1e-3
    assert lam[78:82].min() < 0.5          # the forgetting factor reacts to the change …
    assert np.all(lam[-20:] > 0.999)       # … and returns to 1 once the model predicts well
    plain, lam1 = run(1e30, 160)
    assert np.all(lam1 == 1.0) and np.abs(plain.T - A2).max() > 0.3


def test_incremental_rls_skips_updates_without_excitation():
    est = batch_least_squares(*_data(5))
    rls = RecursiveLeastSquares.from_batch(est)
    P = rls.P.copy()
    step = rls.update(est.last_u, est.last_z + 0.3)  # a disturbance change with Δu = 0
    assert not step.updated and step.forgetting == 1.0
    np.testing.assert_array_equal(rls.P, P)
    np.testing.assert_allclose(rls.T, A, atol=1e-12)


def test_rls_rejects_bad_settings():
    with pytest.raises(ValueError, match="last"):
        RecursiveLeastSquares(np.eye(2), np.eye(2))
    with pytest.raises(ValueError, match="positive definite"):
        RecursiveLeastSquares(np.eye(2), -np.eye(2), model="origin")
    with pytest.raises(ValueError, match="sigma0"):
        RecursiveLeastSquares(np.eye(2), np.eye(2), model="origin", sigma0=0.0)
    with pytest.raises(ValueError, match="lambda_min"):
        RecursiveLeastSquares(np.eye(2), np.eye(2), model="origin", lambda_min=1.5)
    rls = RecursiveLeastSquares(np.eye(2), np.eye(2), model="origin")
    with pytest.raises(ValueError, match="expected u"):
        rls.update(np.zeros(3), np.zeros(2))
