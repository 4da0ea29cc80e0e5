"""Fourier projection of collocated signals.

Harmonic convention (DESIGN.md): ``f(t) = a0 + Σ_n (a_n cos nωt + b_n sin nωt)``, ω = 2π/T.
A coefficient vector for a harmonic set ``H`` (which may contain 0) is ordered
``[a0]`` for n = 0 and ``[a_n, b_n]`` for each n ≥ 1, in the order of ``H``.

:class:`FourierProjection` gives matrices that map node values of a collocated signal to these
coefficients, **exactly** for the polynomial that represents the signal on each element:

* an algebraic signal known at the ``d`` collocation points (an output, a free control) is the
  degree d−1 Lagrange interpolant through them (:meth:`FourierProjection.node_weights`);
* a state is the degree-d polynomial through the element start and the collocation points
  (:meth:`FourierProjection.state_weights`).

The moments ``∫ l_r(τ) cos(nω(t_k + hτ)) h dτ`` are integrated with a Gauss rule of enough points to
be exact to rounding.  With ``exact=False`` the projection is the collocation quadrature
``h Σ_j B_j y_kj cos(nω t_kj)`` (exact for degree 2d−1 integrands with Legendre points).
"""
from __future__ import annotations

import numpy as np

from .collocation import CollocationGrid, lagrange_basis

__all__ = [
    "coefficient_labels",
    "n_coefficients",
    "harmonic_basis",
    "FourierProjection",
    "harmonics_from_samples",
    "amplitude",
    "harmonic_amplitudes",
]


def _check_harmonics(harmonics) -> list[int]:
    hs = [int(n) for n in harmonics]
    if any(n < 0 for n in hs) or len(set(hs)) != len(hs) or any(int(n) != n for n in harmonics):
        raise ValueError(f"harmonics must be distinct non-negative integers, got {list(harmonics)}")
    return hs


def n_coefficients(harmonics) -> int:
    """Length of the coefficient vector of a harmonic set."""
    return sum(1 if n == 0 else 2 for n in _check_harmonics(harmonics))


def coefficient_labels(harmonics) -> list[tuple[int, str]]:
    """``[(0, "c"), (n, "c"), (n, "s"), ...]`` naming each coefficient (0/rev is a cosine term)."""
    out = []
    for n in _check_harmonics(harmonics):
        out.extend([(0, "c")] if n == 0 else [(n, "c"), (n, "s")])
    return out


def harmonic_basis(harmonics, t, period: float = 2 * np.pi) -> np.ndarray:
    """Matrix ``E`` (len(t), n_coef) with ``f(t) = E @ coef``."""
    t = np.atleast_1d(np.asarray(t, float))
    w = 2 * np.pi / period
    cols = []
    for n in _check_harmonics(harmonics):
        if n == 0:
            cols.append(np.ones_like(t))
        else:
            cols.extend([np.cos(n * w * t), np.sin(n * w * t)])
    return np.stack(cols, axis=1) if cols else np.zeros((t.size, 0))


def _projection_scale(harmonics) -> np.ndarray:
    """1/T for the mean, 2/T for cos/sin coefficients (times T later)."""
    return np.array([1.0 if n == 0 else 2.0 for n, _ in coefficient_labels(harmonics)])


class FourierProjection:
    """Linear maps from collocated node values to Fourier coefficients on a grid.

    Parameters
    ----------
    grid : CollocationGrid
    harmonics : iterable of int
        Harmonic numbers (multiples of 2π/T) to extract.
    exact : bool
        Exact moments of the element polynomials (default) or plain collocation quadrature.
    """

    def __init__(self, grid: CollocationGrid, harmonics, exact: bool = True):
        self.grid = grid
        self.harmonics = _check_harmonics(harmonics)
        self.exact = exact
        self.n_coef = n_coefficients(self.harmonics)
        self._node_W = self._weights(np.asarray(grid.tau), state=False)
        self._state_W = self._weights(np.concatenate([[0.0], grid.tau]), state=True)

    def _weights(self, nodes: np.ndarray, state: bool) -> np.ndarray:
        """Per-element weights, shape (N, n_coef, len(nodes))."""
        g = self.grid
        scale = _projection_scale(self.harmonics) / g.period
        if self.exact:
            nmax = max(self.harmonics + [0])
            q = int(max(g.degree + 12, 8 + 2 * np.ceil(nmax * 2 * np.pi / g.n_elements)))
            xg, wg = np.polynomial.legendre.leggauss(q)
            tq, wq = 0.5 * (xg + 1.0), 0.5 * wg
            L = lagrange_basis(nodes, tq)  # (q, r)
            W = np.empty((g.n_elements, self.n_coef, nodes.size))
            for k, tk in enumerate(g.t_start):
                E = harmonic_basis(self.harmonics, tk + g.h * tq, g.period)  # (q, n_coef)
                W[k] = g.h * (E * wq[:, None]).T @ L
            return W * scale[None, :, None]
        # quadrature on the collocation points (a state's start value gets no weight)
        W = np.zeros((g.n_elements, self.n_coef, nodes.size))
        off = 1 if state else 0
        for k, tk in enumerate(g.t_start):
            E = harmonic_basis(self.harmonics, tk + g.h * g.tau, g.period)  # (d, n_coef)
            W[k, :, off:] = g.h * (E * g.B[:, None]).T
        return W * scale[None, :, None]

    # -- weights ---------------------------------------------------------------------------
    def element_node_weights(self) -> np.ndarray:
        """Per-element weights for node-sampled signals, shape (N, n_coef, d)."""
        return self._node_W

    def element_state_weights(self) -> np.ndarray:
        """Per-element weights on ``[x_k, x_k1..x_kd]``, shape (N, n_coef, d+1)."""
        return self._state_W

    def node_weights(self) -> np.ndarray:
        """``W`` (n_coef, N d) with ``coef = W @ y_nodes`` for a signal known at the nodes."""
        W = self._node_W
        return W.transpose(1, 0, 2).reshape(self.n_coef, -1)

    def state_weights(self) -> tuple[np.ndarray, np.ndarray]:
        """``(W0, Wc)`` with ``coef = W0 @ x_start + Wc @ x_nodes`` for a collocated state."""
        W = self._state_W
        return W[:, :, 0].T.copy(), W[:, :, 1:].transpose(1, 0, 2).reshape(self.n_coef, -1)

    # -- application -----------------------------------------------------------------------
    def of_nodes(self, Y: np.ndarray) -> np.ndarray:
        """Coefficients (ny, n_coef) of node-sampled signals ``Y`` (ny, N d)."""
        return np.atleast_2d(Y) @ self.node_weights().T

    def of_state(self, X0: np.ndarray, Xc: np.ndarray) -> np.ndarray:
        """Coefficients (nx, n_coef) of collocated states."""
        W0, Wc = self.state_weights()
        return np.atleast_2d(X0) @ W0.T + np.atleast_2d(Xc) @ Wc.T


def harmonics_from_samples(y: np.ndarray, harmonics, axis: int = -1) -> np.ndarray:
    """Fourier coefficients from uniform samples of one period (endpoint excluded), by FFT.

    Spectrally accurate for smooth periodic signals; the reference for cross-checks.
    Returns an array with the sample axis replaced by the coefficient axis.
    """
    y = np.moveaxis(np.asarray(y, float), axis, -1)
    M = y.shape[-1]
    F = np.fft.rfft(y, axis=-1) / M
    out = []
    for n in _check_harmonics(harmonics):
        if n >= (M + 1) // 2:
            raise ValueError(f"harmonic {n} needs more than {M} samples")
        if n == 0:
            out.append(F[..., 0].real)
        else:
            out.extend([2 * F[..., n].real, -2 * F[..., n].imag])
    return np.moveaxis(np.stack(out, axis=-1), -1, axis)


def harmonic_amplitudes(C: np.ndarray, n_max: int) -> np.ndarray:
    """Amplitudes √(a_n² + b_n²), n = 1…n_max, of rows of coefficients ``[a0, a1, b1, a2, b2, …]``."""
    C = np.atleast_2d(np.asarray(C, float))
    n = np.arange(1, int(n_max) + 1)
    return np.hypot(C[:, 2 * n - 1], C[:, 2 * n])


def amplitude(coef: np.ndarray, harmonics, n: int) -> np.ndarray:
    """Amplitude √(a_n² + b_n²) (|a0| for n = 0) of harmonic ``n`` from coefficient arrays."""
    labels = coefficient_labels(harmonics)
    coef = np.asarray(coef)
    if n == 0:
        return np.abs(coef[..., labels.index((0, "c"))])
    ic, is_ = labels.index((n, "c")), labels.index((n, "s"))
    return np.hypot(coef[..., ic], coef[..., is_])
