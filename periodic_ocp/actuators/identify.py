"""Identification of the dynamic Preisach model (flap paper Sec. II).

* μ0 from quasi-static measurements (Mayergoyz's geometric method): the major loop plus the
  first-order reversal curves (FORCs) y_{αβ} — rise from negative saturation to α, descend to β.
  With {0,1} relays the Everett function is E(α, β) = y_α − y_{αβ}; on the plane's levels the cell
  masses are its mixed second differences, exact for a piecewise-constant density.
* μ1, μ2 by linear least squares (equation error): on loops measured at higher frequencies, with
  δ̇, δ̈ of the measured periodic output, Eq. 4 reads
  ``δ − δ_r − Γ0[u] = diag(δ̇) A1(u) ρ1 + diag(δ̈) A2(u) ρ2`` — linear in (ρ1, ρ2).
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from .dynamic import DynamicPreisach, spectral_derivative
from .preisach import PreisachModel, PreisachPlane

__all__ = ["forc_inputs", "forc_table", "static_from_forcs", "fit_rate_measures", "loop_error"]


def forc_inputs(levels, i: int) -> np.ndarray:
    """Input of the FORC with reversal at level i: x_0, x_i, x_{i-1}, …, x_0."""
    x = np.asarray(levels, float)
    return np.concatenate([[x[0], x[i]], x[i - 1::-1]]) if i > 0 else np.array([x[0]])


def forc_table(measure: Callable[[np.ndarray], np.ndarray], levels) -> np.ndarray:
    """Y[i, j] (j ≤ i): output at level x_j on the FORC reversing at x_i (Y[i, i] the ascending
    branch).  ``measure(u)`` returns the quasi-static output after each sample, from negative
    saturation."""
    x = np.asarray(levels, float)
    n = x.size
    Y = np.full((n, n), np.nan)
    for i in range(n):
        y = np.asarray(measure(forc_inputs(x, i)), float)
        if i == 0:
            Y[0, 0] = y[0]
        else:
            Y[i, i] = y[1]
            Y[i, :i] = y[2:][::-1]
    return Y


def static_from_forcs(Y: np.ndarray, plane: PreisachPlane, major_ascending=None,
                      major_descending=None) -> tuple[PreisachModel, int]:
    """Static model from a FORC table on ``plane.levels``.

    ``major_ascending`` / ``major_descending`` (values at the levels), if given, replace the
    table's ascending branch Y[i, i] and its last FORC (reversal at the top), i.e. the major loop
    is taken from the major-loop measurement.  Negative cell masses (measurement noise) are set to
    zero; their number is returned."""
    Y = np.array(Y, float)
    n = plane.levels.size
    if Y.shape != (n, n):
        raise ValueError(f"FORC table must be {n}x{n}")
    if major_ascending is not None:
        Y[np.arange(n), np.arange(n)] = major_ascending
    if major_descending is not None:
        Y[n - 1, :] = major_descending
    E = np.zeros((n, n))
    for i in range(n):
        E[i, :i + 1] = Y[i, i] - Y[i, :i + 1]
    i, j = plane.I, plane.J
    m = np.where(i == j, E[i + 1, j],
                 E[i + 1, j] - E[i, j] - E[i + 1, np.minimum(j + 1, n - 1)] + E[i, np.minimum(j + 1, i)])
    m = np.where(i == j, E[i + 1, i], m)
    negative = int(np.sum(m < 0))
    m = np.clip(m, 0.0, None)
    return PreisachModel(plane, m / plane.areas, offset=float(Y[0, 0])), negative


def fit_rate_measures(static: PreisachModel, plane1: PreisachPlane, plane2: PreisachPlane,
                      loops, omega: float) -> tuple[DynamicPreisach, dict]:
    """Least-squares μ1 [s], μ2 [s²] from measured periodic loops ``[(u, δ), ...]`` (one period
    each on a uniform ψ grid) at rotor speed ``omega``; returns the model and the fit summary."""
    rows, rhs = [], []
    for u, d in loops:
        u = np.asarray(u, float); d = np.asarray(d, float)
        d1 = omega * spectral_derivative(d, 1)
        d2 = omega ** 2 * spectral_derivative(d, 2)
        A1 = plane1.periodic_regressor(u)
        A2 = plane2.periodic_regressor(u)
        rows.append(np.hstack([d1[:, None] * A1, d2[:, None] * A2]))
        rhs.append(d - static.periodic_output(u))
    A, b = np.vstack(rows), np.concatenate(rhs)
    x, *_ = np.linalg.lstsq(A, b, rcond=None)
    n1 = plane1.n_cells
    model = DynamicPreisach(static, plane1, x[:n1], plane2, x[n1:], omega)
    info = {"equation_error_rms_deg": float(np.sqrt(np.mean((A @ x - b) ** 2))),
            "rank": int(np.linalg.matrix_rank(A)), "unknowns": int(A.shape[1])}
    return model, info


def loop_error(delta, reference, stroke: float) -> float:
    """Largest deviation between two periodic loops, in fractions of the stroke."""
    return float(np.max(np.abs(np.asarray(delta) - np.asarray(reference))) / stroke)
