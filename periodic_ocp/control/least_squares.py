"""On-line T-matrix identification: batch least squares (Eq. 9.13) and recursive least squares with
a variable forgetting factor (Eq. 9.14) — seed 000, §9.2.4.

Model forms (the seed's Eq. 9.13, ``T = Z Φᵀ (Φ Φᵀ)⁻¹`` with ``Φ = [u(k) … u(k−m)]``, ``Z = [z(k) …
z(k−m)]``, is literally a fit of ``z = T u`` through the origin, which cannot hold for a plant with a
non-zero baseline z0; it counts 4 unknowns for the 2×2 T, so no intercept is identified).  We offer

* ``"incremental"`` (default): ``Δz(k) = T Δu(k)`` with ``Δ`` the change between consecutive time
  steps.  It has exactly the seed's unknowns (T only), needs no z0, and z0 — which *changes* with the
  disturbance (Eq. 9.17) — cancels; RLS on increments is then a Broyden-like secant update of the
  local T, which is what the closed-loop update Δu = T̄ z (Eq. 9.15) uses.  With m + 1 = 5 time steps
  (the seed's count) it yields 4 increments, i.e. "number of time steps ≥ number of parameters".
* ``"intercept"``: ``z(k) = z0 + T u(k)``; regressor ``[1, uᵀ]ᵀ``, unknowns ``[z0, T]``.
* ``"origin"``: ``z(k) = T u(k)``, the literal Eq. 9.13 (for plants with z0 = 0 only).

Variable forgetting factor (Fortescue, Kershenbaum & Ydstie, Automatica 17(6), 1981, the standard
form that uses the constant Σo of the seed): with regressor φ, prediction error ε = y − Θ φ,

    K(k) = P(k−1) φ / (1 + φᵀ P(k−1) φ)
    Θ(k) = Θ(k−1) + ε Kᵀ                                                    (Eq. 9.14a)
    λ(k) = max(λmin, 1 − (1 − φᵀK) εᵀε / Σo) = max(λmin, 1 − εᵀε / (Σo (1 + φᵀPφ)))
    P(k) = (I − K φᵀ) P(k−1) / λ(k)

i.e. the information lost per step is held at Σo (the "expected prediction-error sum"), so the memory
shortens automatically when the prediction error grows and λ → 1 when the model predicts well.  For
several outputs the scalar ε² is the squared norm εᵀε (one λ for all outputs, one shared P because
every output row sees the same regressor).  Seed values: Σo = 0.0025, λmin = 0.15 (§9.2.4).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import lstsq

__all__ = ["MODELS", "BatchEstimate", "batch_least_squares", "RLSStep", "RecursiveLeastSquares"]

MODELS = ("incremental", "intercept", "origin")


def _check_model(model: str) -> str:
    if model not in MODELS:
        raise ValueError(f"model must be one of {MODELS}, got {model!r}")
    return model


def _as_rows(A, name: str) -> np.ndarray:
    M = np.asarray(A, dtype=float)
    if M.ndim == 1:
        M = M[:, None]
    if M.ndim != 2 or 0 in M.shape:
        raise ValueError(f"{name} must be 2-D (n_steps, n), got shape {np.shape(A)}")
    if not np.all(np.isfinite(M)):
        raise ValueError(f"{name} contains non-finite values")
    return M


def _regressors(U: np.ndarray, Z: np.ndarray, model: str) -> tuple[np.ndarray, np.ndarray]:
    """Rows of regressors φᵀ and targets yᵀ for the chosen model."""
    if model == "incremental":
        return np.diff(U, axis=0), np.diff(Z, axis=0)
    if model == "intercept":
        return np.hstack([np.ones((U.shape[0], 1)), U]), Z
    return U, Z


def _split(theta: np.ndarray, model: str) -> tuple[np.ndarray, np.ndarray | None]:
    return (theta[:, 1:], theta[:, 0].copy()) if model == "intercept" else (theta, None)


@dataclass
class BatchEstimate:
    """Result of :func:`batch_least_squares`.

    Attributes
    ----------
    T : (n_z, n_u) ndarray
    z0 : (n_z,) ndarray or None
        Identified baseline (``"intercept"`` model only).
    theta : (n_z, n_φ) ndarray
        All parameters, ``y = theta @ φ`` (``[z0, T]`` for the intercept model).
    P : (n_φ, n_φ) ndarray
        ``(Φ Φᵀ)⁻¹``, the covariance that continues the fit recursively (RLS start value).
    residual : float
        Root-mean-square fit residual over all equations (0 for consistent noise-free data).
    model : str
    n_equations : int
    last_u, last_z : ndarray
        Last data point (what an incremental RLS differences against next).
    """

    T: np.ndarray
    z0: np.ndarray | None
    theta: np.ndarray
    P: np.ndarray
    residual: float
    model: str
    n_equations: int
    last_u: np.ndarray
    last_z: np.ndarray


def batch_least_squares(U, Z, model: str = "incremental", rcond: float = 1e-10) -> BatchEstimate:
    """Batch least-squares T-matrix (Eq. 9.13).

    Parameters
    ----------
    U : (n_steps, n_u) array_like
        Inputs u(k), one row per time step (the columns of the seed's Φ).
    Z : (n_steps, n_z) array_like
        Measured outputs z(k), one row per time step.
    model : {"incremental", "intercept", "origin"}
        See the module docstring.
    rcond : float
        Relative singular-value threshold below which the regressors count as not exciting.

    Solved with an SVD-based least-squares solver (numerically equivalent to Eq. 9.13 whenever
    Φ Φᵀ is invertible; raises instead when it is not, i.e. when the inputs are not persistently
    exciting).
    """
    model = _check_model(model)
    U = _as_rows(U, "U")
    Z = _as_rows(Z, "Z")
    if U.shape[0] != Z.shape[0]:
        raise ValueError(f"U and Z need the same number of time steps, got {U.shape[0]} and {Z.shape[0]}")
    Phi, Y = _regressors(U, Z, model)
    n_par = Phi.shape[1]
    if Phi.shape[0] < n_par:
        need = n_par + (1 if model == "incremental" else 0)
        raise ValueError(f"model {model!r} needs at least {need} time steps for {U.shape[1]} inputs, "
                         f"got {U.shape[0]}")
    sol, _, rank, sv = lstsq(Phi, Y, cond=rcond)
    if rank < n_par:
        raise ValueError(f"inputs are not persistently exciting: regressor rank {rank} < {n_par} "
                         f"(singular values {np.array2string(sv, precision=3)})")
    theta = sol.T
    res = Y - Phi @ sol
    P = np.linalg.inv(Phi.T @ Phi)
    T, z0 = _split(theta, model)
    return BatchEstimate(T=T, z0=z0, theta=theta, P=0.5 * (P + P.T),
                         residual=float(np.sqrt(np.mean(res**2))), model=model,
                         n_equations=int(Y.size), last_u=U[-1].copy(), last_z=Z[-1].copy())


@dataclass
class RLSStep:
    """One recursive update: error before the update, forgetting factor used, whether it ran."""

    T: np.ndarray
    z0: np.ndarray | None
    error: np.ndarray
    forgetting: float
    updated: bool


class RecursiveLeastSquares:
    """Recursive least squares with the variable forgetting factor of Fortescue et al. (Eq. 9.14).

    Parameters
    ----------
    theta0 : (n_z, n_φ) array_like
        Initial parameters (T, or ``[z0, T]`` for the intercept model).
    P0 : (n_φ, n_φ) array_like
        Initial covariance, symmetric positive definite (``BatchEstimate.P`` continues a batch fit).
    model : {"incremental", "intercept", "origin"}
    sigma0 : float
        Σo > 0, the information held per step (seed: 0.0025, in units of the squared output).
    lambda_min : float
        Lower bound on λ in (0, 1] (seed: 0.15).
    last : tuple (u, z), optional
        Previous data point; required for the incremental model (the first update differences
        against it).
    min_excitation : float
        Updates whose regressor norm ‖φ‖ is at most this are skipped: with no new excitation the
        error carries no information about T, and forgetting would only inflate P ("blow-up").
    """

    def __init__(self, theta0, P0, *, model: str = "incremental", sigma0: float = 0.0025,
                 lambda_min: float = 0.15, last=None, min_excitation: float = 1e-12):
        self.model = _check_model(model)
        self.theta = _as_rows(theta0, "theta0").copy()
        P0 = np.asarray(P0, dtype=float)
        n_phi = self.theta.shape[1]
        if P0.shape != (n_phi, n_phi):
            raise ValueError(f"P0 must be {n_phi}x{n_phi}, got shape {P0.shape}")
        if not np.allclose(P0, P0.T, rtol=1e-10, atol=1e-14) or np.linalg.eigvalsh(P0).min() <= 0:
            raise ValueError("P0 must be symmetric positive definite")
        if not (np.isfinite(sigma0) and sigma0 > 0):
            raise ValueError(f"sigma0 must be positive, got {sigma0}")
        if not (0 < lambda_min <= 1):
            raise ValueError(f"lambda_min must be in (0, 1], got {lambda_min}")
        if min_excitation < 0:
            raise ValueError("min_excitation must be >= 0")
        self.P = P0.copy()
        self.sigma0 = float(sigma0)
        self.lambda_min = float(lambda_min)
        self.min_excitation = float(min_excitation)
        self._n_u = n_phi - (1 if self.model == "intercept" else 0)
        if self.model == "incremental":
            if last is None:
                raise ValueError("the incremental model needs the previous data point `last=(u, z)`")
            self._last = tuple(np.asarray(a, float).copy() for a in last)
        else:
            self._last = None

    @classmethod
    def from_batch(cls, est: BatchEstimate, **kw) -> "RecursiveLeastSquares":
        """Continue a batch fit recursively (same model, P = (ΦΦᵀ)⁻¹, last point of the batch)."""
        return cls(est.theta, est.P, model=est.model, last=(est.last_u, est.last_z), **kw)

    @property
    def T(self) -> np.ndarray:
        return _split(self.theta, self.model)[0].copy()

    @property
    def z0(self) -> np.ndarray | None:
        return _split(self.theta, self.model)[1]

    def update(self, u, z) -> RLSStep:
        """Add the data point (u(k), z(k)) and return the updated estimate (Eq. 9.14)."""
        u = np.asarray(u, dtype=float).ravel()
        z = np.asarray(z, dtype=float).ravel()
        if u.size != self._n_u or z.size != self.theta.shape[0]:
            raise ValueError(f"expected u of length {self._n_u} and z of length {self.theta.shape[0]}, "
                             f"got {u.size} and {z.size}")
        if self.model == "incremental":
            phi, y = u - self._last[0], z - self._last[1]
            self._last = (u.copy(), z.copy())
        elif self.model == "intercept":
            phi, y = np.concatenate([[1.0], u]), z
        else:
            phi, y = u, z
        eps = y - self.theta @ phi
        if np.linalg.norm(phi) <= self.min_excitation:
            return RLSStep(self.T, self.z0, eps, 1.0, False)
        Pphi = self.P @ phi
        denom = 1.0 + phi @ Pphi
        K = Pphi / denom
        self.theta = self.theta + np.outer(eps, K)
        lam = max(self.lambda_min, 1.0 - float(eps @ eps) / (self.sigma0 * denom))
        P = (self.P - np.outer(K, Pphi)) / lam
        self.P = 0.5 * (P + P.T)
        return RLSStep(self.T, self.z0, eps, lam, True)
