"""Classical Preisach model on a discretised Preisach plane (flap paper Eq. 1; Mayergoyz 1991).

Convention: relay hysterons γ̂_αβ ∈ {0, 1} (switched up when u ≥ α, down when u ≤ β, α ≥ β), so

    δ(ψ) = δ_r + ∬_{α≥β} μ(α, β) γ̂_αβ[u](ψ) dα dβ,

with δ_r the output at negative saturation.  (Eq. 1 with ±1 relays is the same model with μ/2 and
δ_r the mid-stroke value.)  The input range ``[x_0, x_N]`` is split by ``levels`` x_k; the measure
is a piecewise-constant density ρ_ij on the cells α ∈ [x_i, x_{i+1}], β ∈ [x_j, x_{j+1}], j ≤ i
(triangles on the diagonal).

Everett function E(α, β) = ∬_{β ≤ b ≤ a ≤ α} μ: with L_k = |[x_k, x_{k+1}] ∩ [β, α]| it is exactly
``Σ_{j<i} ρ_ij L_i L_j + Σ_i ρ_ii L_i²/2`` — linear in ρ, so every output is ``δ = δ_r + A(u) ρ``
with a regressor matrix A built once per input (:meth:`PreisachPlane.regressor`).

Memory: the staircase interface is the list of alternating dominant extrema s_0 = x_0 < s_2 < … and
s_1 > s_3 > …, the current input last; wiping-out deletes every pair of extrema overtaken by the
input.  The up-switched mass is Σ_{odd k} [E(s_k, s_{k−1}) − E(s_k, s_{k+1})] (last term absent
when s_k is the current input).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["PreisachPlane", "PreisachModel", "brute_force_output"]


@dataclass(frozen=True)
class PreisachPlane:
    """The discretised Preisach triangle on ``levels`` (increasing input values, ≥ 2)."""

    levels: np.ndarray
    I: np.ndarray = field(init=False, repr=False)  # α-interval of each cell
    J: np.ndarray = field(init=False, repr=False)  # β-interval of each cell

    def __post_init__(self):
        x = np.asarray(self.levels, float)
        if x.ndim != 1 or x.size < 2 or np.any(np.diff(x) <= 0):
            raise ValueError("Preisach levels must be at least two strictly increasing values")
        object.__setattr__(self, "levels", x)
        i, j = np.tril_indices(x.size - 1)
        object.__setattr__(self, "I", i)
        object.__setattr__(self, "J", j)

    @classmethod
    def uniform(cls, lo: float, hi: float, n_intervals: int) -> "PreisachPlane":
        return cls(np.linspace(lo, hi, int(n_intervals) + 1))

    @property
    def lo(self) -> float:
        return float(self.levels[0])

    @property
    def hi(self) -> float:
        return float(self.levels[-1])

    @property
    def n_cells(self) -> int:
        return self.I.size

    @property
    def areas(self) -> np.ndarray:
        """Area of each cell (rectangles off the diagonal, half squares on it)."""
        h = np.diff(self.levels)
        return np.where(self.I == self.J, 0.5, 1.0) * h[self.I] * h[self.J]

    def cell_centres(self) -> tuple[np.ndarray, np.ndarray]:
        """(α, β) of each cell's centroid-ish midpoint (interval midpoints)."""
        m = 0.5 * (self.levels[1:] + self.levels[:-1])
        return m[self.I], m[self.J]

    # -- Everett function ------------------------------------------------------------------
    def everett_basis(self, alpha, beta) -> np.ndarray:
        """Rows ``c`` with ``E(α, β) = c @ ρ`` (zero for α ≤ β), shape (n, n_cells)."""
        a = np.atleast_1d(np.asarray(alpha, float))[:, None]
        b = np.atleast_1d(np.asarray(beta, float))[:, None]
        x = self.levels
        L = np.clip(np.minimum(a, x[1:]) - np.maximum(b, x[:-1]), 0.0, None)
        w = np.where(self.I == self.J, 0.5, 1.0)
        return L[:, self.I] * L[:, self.J] * w

    # -- memory and regressor --------------------------------------------------------------
    def regressor(self, u, state=None) -> tuple[np.ndarray, list]:
        """Matrix A (len(u), n_cells) with up-switched mass ``A @ ρ`` after each sample, and the
        final memory (the staircase list, current input last).

        ``state`` is a previous final memory; default negative saturation ``[x_0]``.  Inputs are
        clipped to the plane.  A Python loop over samples keeps the staircase (a few entries); the
        Everett rows are evaluated in one vectorised call."""
        u = np.clip(np.asarray(u, float).ravel(), self.lo, self.hi)
        T = [self.lo] if state is None else [float(v) for v in state]
        C = [np.zeros(self.n_cells)]  # C[j]: complete odd-k terms using T[0..j]
        prefix_rows = []
        prefix_idx = np.empty(u.size, int)
        a1 = np.zeros(u.size); b1 = np.zeros(u.size)
        a2 = np.zeros(u.size); b2 = np.zeros(u.size); s2 = np.zeros(u.size)
        cache = {}

        def fixed_prefix(j):
            # C[j] for the fixed entries T[0..j]; C grows lazily
            while len(C) <= j:
                k = len(C) - 1  # extend C[k] -> C[k+1]
                add = np.zeros(self.n_cells)
                if k % 2 == 1:
                    add = (self.everett_basis(T[k], T[k - 1]) - self.everett_basis(T[k], T[k + 1]))[0]
                C.append(C[-1] + add)
            return j

        for n, v in enumerate(u):
            if len(T) == 1:
                if v != T[0]:
                    T.append(v)
            elif (T[-1] - T[-2]) * (v - T[-1]) >= 0:
                T[-1] = v
            else:
                T.append(v)
            while len(T) >= 3 and (T[-1] - T[-3]) * (T[-1] - T[-2]) >= 0:
                del T[-3:-1]
            del C[max(len(T) - 1, 1):]  # entries beyond the fixed part are stale
            K = len(T) - 1
            if K % 2 == 1:  # increasing: E(s_K, s_{K-1})
                j = fixed_prefix(K - 1)
                a1[n], b1[n] = T[K], T[K - 1]
            else:
                j = fixed_prefix(max(K - 2, 0))
                if K >= 2:  # E(s_{K-1}, s_{K-2}) - E(s_{K-1}, s_K)
                    a1[n], b1[n] = T[K - 1], T[K - 2]
                    a2[n], b2[n], s2[n] = T[K - 1], T[K], 1.0
                else:
                    a1[n] = b1[n] = self.lo
            key = (j, id(C[j]))
            if key not in cache:
                cache[key] = len(prefix_rows)
                prefix_rows.append(C[j])
            prefix_idx[n] = cache[key]
        A = np.asarray(prefix_rows)[prefix_idx] + self.everett_basis(a1, b1) \
            - s2[:, None] * self.everett_basis(a2, b2)
        return A, list(T)

    def periodic_regressor(self, u) -> np.ndarray:
        """Regressor of the periodic steady state for one period of samples ``u``.

        After the period's global maximum M every earlier maximum is wiped and the memory is
        ``[x_0, M]`` (all relays with α ≤ M up, whatever came before); starting there, one period
        returns to the same memory, so the output is exactly periodic."""
        u = np.clip(np.asarray(u, float).ravel(), self.lo, self.hi)
        k = int(np.argmax(u))
        M = float(u[k])
        A, _ = self.regressor(np.roll(u, -k), state=[self.lo, M] if M > self.lo else [self.lo])
        return np.roll(A, k, axis=0)


@dataclass
class PreisachModel:
    """A classical Preisach model: plane, cell densities ρ ≥ 0 (output per input², e.g. deg/V²) and
    the output ``offset`` δ_r at negative saturation."""

    plane: PreisachPlane
    density: np.ndarray
    offset: float = 0.0

    def __post_init__(self):
        self.density = np.asarray(self.density, float).ravel()
        if self.density.size != self.plane.n_cells:
            raise ValueError(f"density needs {self.plane.n_cells} cells, got {self.density.size}")

    @property
    def masses(self) -> np.ndarray:
        return self.density * self.plane.areas

    @property
    def stroke(self) -> float:
        """Output range between negative and positive saturation (total mass)."""
        return float(self.masses.sum())

    def everett(self, alpha, beta) -> np.ndarray:
        return self.plane.everett_basis(alpha, beta) @ self.density

    def output(self, u, state=None) -> tuple[np.ndarray, list]:
        """Output after each sample of ``u`` (from negative saturation unless ``state``) and the
        final memory."""
        A, T = self.plane.regressor(u, state)
        return self.offset + A @ self.density, T

    def periodic_output(self, u) -> np.ndarray:
        """Periodic steady-state output for one period of input samples."""
        return self.offset + self.plane.periodic_regressor(u) @ self.density


def brute_force_output(model: PreisachModel, u) -> np.ndarray:
    """Output by switching every relay one sample at a time (a check of the Everett formulas).

    The plane is refined so that every input value is a level: the density is piecewise constant,
    so each refined cell then switches as one relay (up when u ≥ its top α edge, down when
    u ≤ its bottom β edge); the output is the sum of the up cells' masses.  Exact, but
    O(samples × cells): for tests."""
    plane = model.plane
    u = np.clip(np.asarray(u, float).ravel(), plane.lo, plane.hi)
    x = np.unique(np.concatenate([plane.levels, u]))
    fine = PreisachPlane(x)
    # density of the coarse cell containing each fine cell
    ci = np.searchsorted(plane.levels, 0.5 * (x[1:] + x[:-1])) - 1
    coarse = {(i, j): n for n, (i, j) in enumerate(zip(plane.I, plane.J))}
    rho = np.array([model.density[coarse[(ci[i], ci[j])]] for i, j in zip(fine.I, fine.J)])
    mass = rho * fine.areas
    a_top, b_bot = x[fine.I + 1], x[fine.J]
    state = np.zeros(fine.n_cells, bool)
    out = np.empty(u.size)
    for n, v in enumerate(u):
        state |= v >= a_top
        state &= ~(v <= b_bot)
        out[n] = model.offset + mass[state].sum()
    return out
