"""Control parametrisations on a periodic grid.

Every control is *linear* in its decision variables ``p``: ``u(t) = E(t) p``.  The NLP therefore sees
the node values ``u_nodes = H p`` (``H = E(t_kj)``), and path bounds ``lower ≤ u(t) ≤ upper`` are
linear constraints.

* :class:`HarmonicControl` — ``u(t) = Σ_n (a_n cos nωt + b_n sin nωt)`` (+ a0 if 0 ∈ harmonics),
  ω = 2π/T: the semi-active modulation of the seeds (2Ω on the isolator, 2/rev and 3/rev on the
  rotor).  A two-sided bound is imposed on ``M`` uniform points per period, tightened so that it
  provably holds everywhere: with ``v = u − (upper+lower)/2`` a trigonometric polynomial of degree
  n, at its extremum t* (v' = 0) Bernstein's inequality |v''| ≤ n²‖v‖ gives
  ``‖v‖ (1 − n²δ²/2) ≤ max_i |v(t_i)|`` for the nearest sample at phase distance δ ≤ π/M; so
  ``|v(t_i)| ≤ R (1 − n²δ²/2)`` on the samples implies ``‖v‖ ≤ R`` (R the half range).  ``M`` is
  chosen so the tightening is ``margin`` (default 1e-5) of the half range.
* :class:`FreeControl` — a free periodic piecewise polynomial: ``degree=0`` piecewise constant on
  each element, ``degree=1`` continuous piecewise linear through knots at the element starts.  The
  bounds on the knot values bound the whole signal (convex combinations), so a path bound at the
  knots holds at every collocation point and between them.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .collocation import CollocationGrid
from .fourier import coefficient_labels, harmonic_basis, n_coefficients

__all__ = ["HarmonicControl", "FreeControl"]


def _max_violation(control, p, period: float, n_dense: int) -> float:
    """Largest excess of a control over its path bounds on a uniform dense grid (0 if none)."""
    t = period * np.arange(n_dense) / n_dense
    u = control.evaluate(p, t, period)
    return float(max(np.max(u - control.upper), np.max(control.lower - u), 0.0))


@dataclass
class HarmonicControl:
    """A control made of chosen harmonics of the base frequency 2π/T.

    Parameters
    ----------
    name : str
    harmonics : list of int
        Harmonic numbers (0 allowed for a mean).
    lower, upper : float
        Path bounds on u(t) (``-inf``/``inf`` for none).
    coef_bound : float
        Box bound on each coefficient (keeps IPOPT away from wild iterates).
    initial : array or None
        Initial coefficients (default zero).
    margin : float
        Relative tightening of a two-sided bound that guarantees it between the samples.
    """

    name: str
    harmonics: list
    lower: float = -np.inf
    upper: float = np.inf
    coef_bound: float = 1e3
    initial: np.ndarray | None = None
    margin: float = 1e-5

    def __post_init__(self):
        self.harmonics = [int(n) for n in self.harmonics]
        n_coefficients(self.harmonics)  # validates
        if not self.lower <= self.upper:
            raise ValueError(f"control {self.name!r}: lower bound {self.lower} > upper {self.upper}")
        if self.initial is None:
            self.initial = np.zeros(self.n_params)
        self.initial = np.asarray(self.initial, float).ravel()
        if self.initial.size != self.n_params:
            raise ValueError(f"control {self.name!r}: {self.n_params} initial coefficients needed")

    @property
    def n_params(self) -> int:
        return n_coefficients(self.harmonics)

    @property
    def labels(self):
        return coefficient_labels(self.harmonics)

    @property
    def bounded(self) -> bool:
        return np.isfinite(self.lower) or np.isfinite(self.upper)

    def basis(self, t, period: float) -> np.ndarray:
        """``E(t)`` (len(t), n_params)."""
        return harmonic_basis(self.harmonics, t, period)

    def node_matrix(self, grid: CollocationGrid) -> np.ndarray:
        return self.basis(grid.t_nodes, grid.period)

    def param_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        b = np.full(self.n_params, self.coef_bound)
        return -b, b

    @property
    def two_sided(self) -> bool:
        return bool(np.isfinite(self.lower) and np.isfinite(self.upper))

    def n_samples(self) -> int:
        """Samples per period that make the tightening ``n²δ²/2`` equal to ``margin``."""
        n = max(self.harmonics + [1])
        return int(max(64, np.ceil(np.pi * n / np.sqrt(2.0 * self.margin))))

    def path_constraint(self, grid: CollocationGrid):
        """``(G, lb, ub)`` with ``lb ≤ G p ≤ ub`` on the samples (or ``None`` if unbounded).

        A one-sided bound has no half range to scale the Bernstein tightening with; it is tightened
        by the same relative amount times ``2 max(1, |bound|)``, which covers modulations whose
        excursion from their mean stays within twice that (the post-solve dense check still
        refuses any remaining violation).
        """
        if not self.bounded:
            return None
        M = self.n_samples()
        t = grid.period * np.arange(M) / M
        G = self.basis(t, grid.period)
        n = max(self.harmonics + [1])
        tight = 0.5 * (n * np.pi / M) ** 2
        if self.two_sided:
            mid, half = 0.5 * (self.upper + self.lower), 0.5 * (self.upper - self.lower)
            return G, np.full(M, mid - half * (1 - tight)), np.full(M, mid + half * (1 - tight))
        lo = self.lower + tight * 2 * max(1.0, abs(self.lower)) if np.isfinite(self.lower) else -np.inf
        hi = self.upper - tight * 2 * max(1.0, abs(self.upper)) if np.isfinite(self.upper) else np.inf
        return G, np.full(M, lo), np.full(M, hi)

    def evaluate(self, p, t, period: float) -> np.ndarray:
        return self.basis(t, period) @ np.asarray(p, float).ravel()

    def max_violation(self, p, period: float, n_dense: int = 8192) -> float:
        return _max_violation(self, p, period, n_dense)


@dataclass
class FreeControl:
    """A free periodic piecewise polynomial control (degree 0 or 1), one knot per element.

    Parameters
    ----------
    name : str
    lower, upper : float
        Path bounds, imposed on the knot values (which bound the whole signal).
    degree : {0, 1}
        0: constant on each element; 1: continuous, linear between element starts.
    initial : float or array
        Initial knot values.
    """

    name: str
    lower: float = -np.inf
    upper: float = np.inf
    degree: int = 1
    initial: float | np.ndarray = 0.0
    n_knots: int = field(default=0, init=False)

    def __post_init__(self):
        if self.degree not in (0, 1):
            raise ValueError(f"control {self.name!r}: degree must be 0 or 1, got {self.degree}")
        if not self.lower <= self.upper:
            raise ValueError(f"control {self.name!r}: lower bound {self.lower} > upper {self.upper}")

    def bind(self, grid: CollocationGrid) -> "FreeControl":
        self.n_knots = grid.n_elements
        init = np.asarray(self.initial, float).ravel()
        if init.size == 1:
            init = np.full(self.n_knots, init.item())
        if init.size != self.n_knots:
            raise ValueError(f"control {self.name!r}: {self.n_knots} initial knot values needed")
        self.initial = init
        return self

    @property
    def n_params(self) -> int:
        return self.n_knots

    @property
    def bounded(self) -> bool:
        return np.isfinite(self.lower) or np.isfinite(self.upper)

    def param_bounds(self):
        return np.full(self.n_params, self.lower), np.full(self.n_params, self.upper)

    def _basis(self, t, period: float) -> np.ndarray:
        N = self.n_knots
        h = period / N
        t = np.mod(np.atleast_1d(np.asarray(t, float)), period)
        k = np.minimum((t / h).astype(int), N - 1)
        E = np.zeros((t.size, N))
        if self.degree == 0:
            E[np.arange(t.size), k] = 1.0
        else:
            tau = t / h - k
            E[np.arange(t.size), k] = 1.0 - tau
            E[np.arange(t.size), (k + 1) % N] += tau
        return E

    def basis(self, t, period: float) -> np.ndarray:
        return self._basis(t, period)

    def node_matrix(self, grid: CollocationGrid) -> np.ndarray:
        """Node values; for degree 0 a node exactly at an element end belongs to its element."""
        if self.degree == 0:
            return np.kron(np.eye(grid.n_elements), np.ones((grid.degree, 1)))
        E = np.zeros((grid.n_nodes, grid.n_elements))
        N = grid.n_elements
        for k in range(N):
            for j, tau in enumerate(grid.tau):
                E[k * grid.degree + j, k] += 1.0 - tau
                E[k * grid.degree + j, (k + 1) % N] += tau
        return E

    def path_constraint(self, grid: CollocationGrid):
        return None  # bounds are on the knots themselves

    def evaluate(self, p, t, period: float) -> np.ndarray:
        return self.basis(t, period) @ np.asarray(p, float).ravel()

    def max_violation(self, p, period: float, n_dense: int = 8192) -> float:
        return _max_violation(self, p, period, n_dense)
