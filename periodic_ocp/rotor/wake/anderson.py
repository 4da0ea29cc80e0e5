"""Anderson mixing for a fixed-point iteration x = G(x) (Anderson 1965; type II as in Walker & Ni 2011).

With the residuals f_i = G(x_i) − x_i of the last m + 1 iterates, γ minimises |W (f_k − ΔF γ)|₂ over
the differences ΔF (columns f_i+1 − f_i) and the next iterate is

    x_k+1 = G(x_k) − ΔG γ − (1 − β)(f_k − ΔF γ),

β the mixing (β = 1: undamped; m = 0 reduces it to x ← x + β f).  W is a diagonal weight that puts
components of different units on one scale (the wake coupling mixes marker positions /R with inflow
coefficients).  The history is dropped when the residual grows by more than ``restart_growth`` over
the smallest one seen (a safeguard for a map that is only locally contractive).

The map G is evaluated by the caller (it is a trimmed solve and a wake relaxation, with state);
scipy's ``root(method="anderson")`` owns the loop and adds line-search evaluations, so it is not used.
"""
from __future__ import annotations

import numpy as np

__all__ = ["AndersonMixer"]


class AndersonMixer:
    """The next iterate of x = G(x) from the current pair (x_k, G(x_k)): ``x_next = mixer.step(x, g)``."""

    def __init__(self, depth: int = 5, beta: float = 1.0, weights=None, restart_growth: float = 10.0):
        if depth < 0:
            raise ValueError(f"depth: must be >= 0, got {depth}")
        if not 0 < beta <= 1:
            raise ValueError(f"beta: must be in (0, 1], got {beta}")
        self.depth, self.beta, self.restart_growth = int(depth), float(beta), float(restart_growth)
        self.weights = None if weights is None else np.asarray(weights, float)
        self.reset()

    def reset(self) -> None:
        self._f, self._g, self._best = [], [], np.inf
        self.restarts = getattr(self, "restarts", -1) + 1

    def step(self, x, g) -> np.ndarray:
        x, g = np.asarray(x, float), np.asarray(g, float)
        w = 1.0 if self.weights is None else self.weights
        f = w * (g - x)                                  # weighted residual
        nf = float(np.linalg.norm(f))
        if nf > self.restart_growth * self._best and self._f:
            self.reset()
        self._best = min(self._best, nf)
        self._f.append(f)
        self._g.append(g)
        if len(self._f) > self.depth + 1:
            self._f.pop(0)
            self._g.pop(0)
        if len(self._f) == 1:
            return x + self.beta * (g - x)
        dF = np.diff(np.array(self._f), axis=0).T        # (n, m) weighted
        dG = np.diff(np.array(self._g), axis=0).T
        gamma = np.linalg.lstsq(dF, f, rcond=1e-10)[0]
        f_bar = (f - dF @ gamma) / w                     # unweighted mixed residual
        return g - dG @ gamma - (1.0 - self.beta) * f_bar
