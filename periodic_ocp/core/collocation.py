"""Periodic direct-collocation grid on one period.

The period ``[0, T]`` is split into ``N`` equal finite elements of length ``h = T/N``.  On element
``k`` the state is the Lagrange polynomial through the element-start value ``x_k`` (τ = 0) and the
``d`` collocation values ``x_kj`` (τ_j ∈ (0, 1]); Gauss–Legendre or Radau IIA points.  With the
coefficient arrays of :func:`casadi.collocation_coeff`:

* derivative at collocation point j:  ``x'(t_kj) = (1/h) Σ_r Z_k[:, r] C[r, j]``,
  ``Z_k = [x_k, x_k1, …, x_kd]``;
* element-end value (continuity):      ``x_{k+1} = Z_k D``; periodicity is folded into the last
  element, ``x_N ≡ x_0`` (never imposed twice);
* quadrature:                          ``∫_element f dt ≈ h Σ_j B_j f(t_kj)``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

__all__ = ["CollocationGrid", "lagrange_basis", "lagrange_derivative"]

SCHEMES = ("legendre", "radau")


def lagrange_basis(nodes: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Values ``L[i, r] = l_r(tau_i)`` of the Lagrange basis on ``nodes`` at points ``tau``."""
    nodes = np.asarray(nodes, float)
    tau = np.atleast_1d(np.asarray(tau, float))
    L = np.ones((tau.size, nodes.size))
    for r in range(nodes.size):
        for s in range(nodes.size):
            if s != r:
                L[:, r] *= (tau - nodes[s]) / (nodes[r] - nodes[s])
    return L


def lagrange_derivative(nodes: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Derivatives ``L'[i, r] = l_r'(tau_i)`` of the Lagrange basis on ``nodes``."""
    nodes = np.asarray(nodes, float)
    tau = np.atleast_1d(np.asarray(tau, float))
    n = nodes.size
    D = np.zeros((tau.size, n))
    for r in range(n):
        for m in range(n):
            if m == r:
                continue
            term = np.full(tau.size, 1.0 / (nodes[r] - nodes[m]))
            for s in range(n):
                if s != r and s != m:
                    term *= (tau - nodes[s]) / (nodes[r] - nodes[s])
            D[:, r] += term
    return D


@dataclass(frozen=True)
class CollocationGrid:
    """Finite elements with ``degree`` collocation points each over one period.

    Parameters
    ----------
    n_elements : int
        Number of finite elements ``N`` (≥ 2).
    degree : int
        Collocation points per element ``d`` (1–9).
    scheme : {"legendre", "radau"}
        Gauss–Legendre (order 2d, no numerical damping) or Radau IIA (order 2d−1).
    period : float
        Length ``T`` of the period (2π for ψ in rad, 2π/Ω for time in s).
    """

    n_elements: int
    degree: int = 3
    scheme: str = "legendre"
    period: float = 2.0 * np.pi
    tau: np.ndarray = field(init=False, repr=False, compare=False)
    C: np.ndarray = field(init=False, repr=False, compare=False)
    D: np.ndarray = field(init=False, repr=False, compare=False)
    B: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        if int(self.n_elements) != self.n_elements or self.n_elements < 2:
            raise ValueError(f"n_elements must be an integer >= 2, got {self.n_elements}")
        if int(self.degree) != self.degree or not 1 <= self.degree <= 9:
            raise ValueError(f"degree must be an integer in 1..9, got {self.degree}")
        if self.scheme not in SCHEMES:
            raise ValueError(f"scheme must be one of {SCHEMES}, got {self.scheme!r}")
        if not self.period > 0:
            raise ValueError(f"period must be > 0, got {self.period}")
        tau = np.array(ca.collocation_points(int(self.degree), self.scheme))
        C, D, B = ca.collocation_coeff(tau.tolist())
        object.__setattr__(self, "tau", tau)
        object.__setattr__(self, "C", np.array(C))
        object.__setattr__(self, "D", np.array(D).ravel())
        object.__setattr__(self, "B", np.array(B).ravel())

    # -- geometry --------------------------------------------------------------------------
    @property
    def h(self) -> float:
        """Element length."""
        return self.period / self.n_elements

    @property
    def n_nodes(self) -> int:
        """Number of collocation points ``N d``."""
        return self.n_elements * self.degree

    @property
    def t_start(self) -> np.ndarray:
        """Element start times, shape (N,)."""
        return self.h * np.arange(self.n_elements)

    @property
    def t_nodes(self) -> np.ndarray:
        """Collocation times, element-major, shape (N d,)."""
        return (self.t_start[:, None] + self.h * self.tau[None, :]).ravel()

    @property
    def weights(self) -> np.ndarray:
        """Quadrature weights on the collocation times, shape (N d,): ∫_0^T f ≈ Σ w_i f(t_i)."""
        return np.tile(self.h * self.B, self.n_elements)

    def refined(self, factor: int = 2) -> "CollocationGrid":
        """The same scheme with ``factor`` times as many elements."""
        return CollocationGrid(self.n_elements * factor, self.degree, self.scheme, self.period)

    # -- evaluation of a collocated trajectory -----------------------------------------------
    def element_of(self, t) -> tuple[np.ndarray, np.ndarray]:
        """Element index and local coordinate τ ∈ [0, 1) of times ``t`` (wrapped to one period)."""
        t = np.mod(np.atleast_1d(np.asarray(t, float)), self.period)
        k = np.minimum((t / self.h).astype(int), self.n_elements - 1)
        return k, t / self.h - k

    def interpolate(self, X0: np.ndarray, Xc: np.ndarray, t, derivative: bool = False) -> np.ndarray:
        """Evaluate the collocation polynomial of a state trajectory (or its time derivative) at ``t``.

        ``X0`` has shape (nx, N) (element-start values) and ``Xc`` (nx, N d).  Returns (nx, len(t)).
        """
        X0 = np.atleast_2d(X0)
        Xc = np.atleast_2d(Xc)
        nx = X0.shape[0]
        k, tau = self.element_of(t)
        nodes = np.concatenate([[0.0], self.tau])
        L = lagrange_derivative(nodes, tau) / self.h if derivative else lagrange_basis(nodes, tau)
        Z = np.concatenate([X0[:, :, None], Xc.reshape(nx, self.n_elements, self.degree)], axis=2)
        return np.einsum("xkr,kr->xk", Z[:, k, :], L).reshape(nx, -1)

    def interpolate_nodes(self, Yc: np.ndarray, t) -> np.ndarray:
        """Evaluate the degree d−1 interpolant of node values ``Yc`` (ny, N d) at times ``t``.

        This is the polynomial representation of an algebraic signal (an output or a free control)
        that is only known at the collocation points.
        """
        Yc = np.atleast_2d(Yc)
        ny = Yc.shape[0]
        k, tau = self.element_of(t)
        L = lagrange_basis(self.tau, tau)
        Z = Yc.reshape(ny, self.n_elements, self.degree)
        return np.einsum("ykr,kr->yk", Z[:, k, :], L).reshape(ny, -1)
