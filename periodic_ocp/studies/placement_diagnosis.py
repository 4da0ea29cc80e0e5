"""Why a second-order response surface misses its own design points (the placement issue's ±5 %).

The flap paper (seed 001, Sec. VI.A, Tables 3–4) fits Eq. 15–16 to the nine CCD points and reports
errors with a 2.4 % standard deviation.  On the true flap rotor the quadratic misses by up to 24.5 %.
This module measures the candidate causes on evaluated placement points, never a model tuned to pass:

* **resolution**: :func:`fit_polynomial` of total degree 2 (Eq. 15), 3 or 4 on a full n×n grid of
  true points inside the move limits, with R², adjusted R² and leave-one-out (LOO, hat-matrix form
  ``e_i/(1 − h_ii)``) errors; the grid's quadratic predicting the CCD's factorial points
  (:func:`prediction_errors_percent`).  If the grid's quadratic misses as badly, the surface is not
  quadratic (under-resolution is not the cause); if a cubic/quartic's LOO is small, it is smooth.
* **active bounds**: :func:`active_limits` flags the points whose answer touches its limit (|δ| at
  ``delta_limit_deg`` or the voltage at u_min/u_max); a change of active set between neighbours is a
  kink of J_v*(x).
* **small residual**: F_v = J_v*(x)/J_v*(initial) is a ratio of residuals of a near-cancellation
  (the OCP leaves ~1 % of the uncontrolled J_v); :func:`absolute_errors` restates each error as a
  fraction of the point's uncontrolled J_v (what a % of F_v is in vibration terms).
"""
from __future__ import annotations

import itertools
from typing import Sequence

import numpy as np

from ..core.response_surface import MoveLimits

__all__ = ["full_grid", "monomial_exponents", "polynomial_basis", "fit_polynomial", "prediction_errors_percent",
           "active_limits", "absolute_errors"]


def full_grid(limits: MoveLimits, n: int = 5) -> np.ndarray:
    """The n×…×n grid of scaled points on ``[-alpha, alpha]^k`` (the move limits' box, corners included)."""
    if n < 2:
        raise ValueError(f"full_grid: n must be >= 2, got {n}")
    g = np.linspace(-limits.alpha, limits.alpha, n)
    return np.array(list(itertools.product(g, repeat=limits.k)))


def monomial_exponents(k: int, degree: int) -> list[tuple[int, ...]]:
    """Exponents of the monomials of total degree ≤ ``degree`` in k variables, by degree, x1 first
    within a degree (degree 2, k = 2: 1, x1, x2, x1², x1x2, x2² — the order of Eq. 15's A0…A22)."""
    if degree < 0:
        raise ValueError(f"degree must be >= 0, got {degree}")
    return [e for d in range(degree + 1)
            for e in sorted((e for e in itertools.product(range(d + 1), repeat=k) if sum(e) == d), reverse=True)]


def polynomial_basis(X, degree: int) -> np.ndarray:
    """Rows ``∏ x_i^{e_i}`` over :func:`monomial_exponents` (degree 2: the span of Eq. 15)."""
    X = np.atleast_2d(np.asarray(X, float))
    E = np.array(monomial_exponents(X.shape[1], degree))
    return np.prod(X[:, None, :] ** E[None, :, :], axis=2)


def fit_polynomial(X, y, degree: int = 2) -> dict:
    """Least-squares polynomial of total ``degree`` through ``(X, y)`` with its quality measures.

    Returns ``coefficients``, ``predicted``, ``errors_percent`` = 100 (f − y)/y (seed 001 Tables 3–4
    sign), ``r2``, ``r2_adj``, ``loo_errors_percent`` (the leave-one-out prediction's error, NaN
    where the leverage is one: that point cannot be left out) and the max |·| of both."""
    X = np.atleast_2d(np.asarray(X, float))
    y = np.asarray(y, float).ravel()
    M = polynomial_basis(X, degree)
    n, p = M.shape
    if n < p:
        raise ValueError(f"fit_polynomial: {n} points cannot determine {p} coefficients of degree {degree}")
    coef, _, rank, _ = np.linalg.lstsq(M, y, rcond=None)
    if rank < p:
        raise ValueError(f"fit_polynomial: rank {rank} < {p}: degree {degree} is not identifiable on these points")
    pred = M @ coef
    e = y - pred
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - float(e @ e) / ss_tot if ss_tot > 0 else 1.0
    Q, _ = np.linalg.qr(M)
    h = np.sum(Q ** 2, axis=1)
    loo = np.full(n, np.nan)
    free = h < 1 - 1e-8
    loo[free] = 100.0 * (-(e[free] / (1 - h[free]))) / y[free]   # (f_(-i)(x_i) − y_i)/y_i
    err = 100.0 * (pred - y) / y
    return dict(degree=degree, n_points=n, n_coefficients=p, coefficients=coef.tolist(), predicted=pred.tolist(),
                errors_percent=err.tolist(), max_abs_error_percent=float(np.max(np.abs(err))),
                r2=r2, r2_adj=1.0 - (1.0 - r2) * (n - 1) / (n - p) if n > p else float("nan"),
                loo_errors_percent=loo.tolist(),
                max_abs_loo_error_percent=float(np.nanmax(np.abs(loo))) if free.any() else float("nan"))


def prediction_errors_percent(fit: dict, X, y) -> list[float]:
    """100 (f(x) − y)/y of a :func:`fit_polynomial` result at other points."""
    f = polynomial_basis(X, fit["degree"]) @ np.asarray(fit["coefficients"])
    y = np.asarray(y, float).ravel()
    return (100.0 * (f - y) / y).tolist()


def active_limits(delta_peak_deg: Sequence[Sequence[float]], delta_limit_deg: float | None,
                  voltage_V: Sequence[Sequence[Sequence[float]]] | None = None,
                  voltage_limits_V: tuple[float, float] | None = None, *,
                  tol_deg: float = 0.01, tol_V: float = 1.0) -> list[list[str]]:
    """Per point the flaps whose answer is at a limit: ``"delta"`` (peak within ``tol_deg`` of the
    deflection limit), ``"u_min"``/``"u_max"`` (voltage within ``tol_V``; the OCP keeps a 0.5 V margin)."""
    out = []
    for i, peaks in enumerate(delta_peak_deg):
        tags = []
        for j, pk in enumerate(peaks):
            if delta_limit_deg is not None and pk >= delta_limit_deg - tol_deg:
                tags.append(f"flap{j + 1}:delta")
            if voltage_V is not None and voltage_limits_V is not None:
                lo, hi = voltage_V[i][j]
                if lo <= voltage_limits_V[0] + tol_V:
                    tags.append(f"flap{j + 1}:u_min")
                if hi >= voltage_limits_V[1] - tol_V:
                    tags.append(f"flap{j + 1}:u_max")
        out.append(tags)
    return out


def absolute_errors(errors_percent, F, Jv_ref: float, Jv_uncontrolled) -> list[float]:
    """Each % error of F = J_v/J_v,ref restated in % of the point's uncontrolled J_v:
    e·F·J_v,ref/J_v,0(x) (the error of the fitted J_v as a fraction of the vibration it controls)."""
    e, F, J0 = (np.asarray(a, float).ravel() for a in (errors_percent, F, Jv_uncontrolled))
    return (e * F * Jv_ref / J0).tolist()
