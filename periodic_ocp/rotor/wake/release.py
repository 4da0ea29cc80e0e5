"""Where the far-wake vortices are released: a release that is continuous in the bound circulation.

App. C.2 releases the tip vortex with strength Γ_v = max_x Γ at the centroid of the trailed
circulation outboard of the peak, x_v = ∫_{x ≥ x_peak} x dΓ / ∫ dΓ (and the model's root vortex at the
centroid inboard of it).  With a hard arg-max, x_v and the root radius *jump* when two local maxima of
Γ(x) trade places — at μ ≤ 0.20 the Ch. 8 rotor's advancing-side loading has a mid-span peak within
1 % of the tip one at ψ ≈ 0°, 30°, 70°, and a 1–2 % change of Γ moved the root release by 0.45 R
(measured, scripts/wake_release_diagnosis.py) — so the wake ↔ response map is discontinuous there and no
fixed-point iteration can converge across the jump.

Here the indicator "outboard of the peak" becomes the soft cumulative weight
H_k = Σ_{j ≤ k} p_j of a soft-max over the panels, p_k ∝ exp((Γ_k − Γ_max)/(ε Γ_max)): a peak more than
a few ε below the highest one carries no weight (the hard rule), two peaks within ε share the release.
ε (``band``) is an assumption (default 0.02: a 2 % band of Γ_max; the seed does not say how a
two-peaked loading is released).  Γ_v = max Γ is kept (already continuous).

The model uses the rule when ``WakeSettings.release_band`` is set (``[inflow.free_wake]
release_band``; ``couple_free_wake(release_band=...)`` for one coupling).
"""
from __future__ import annotations


import numpy as np

__all__ = ["soft_peak_weights", "soft_inboard_weights", "soft_peak_and_centroid", "soft_root_centroid"]


def soft_peak_weights(gamma: np.ndarray, band: float) -> np.ndarray:
    """Soft-max weights p_k (panels × azimuths, each column sums to 1) of the peak's panel."""
    if not band > 0:
        raise ValueError(f"band: must be > 0, got {band}")
    g = np.asarray(gamma, float)
    gmax = g.max(axis=0)
    scale = band * np.maximum(np.abs(gmax), 1e-12)
    e = np.exp((g - gmax) / scale)
    return e / e.sum(axis=0)


def soft_peak_and_centroid(gamma: np.ndarray, edges: np.ndarray, band: float = 0.02):
    """(Γ_v, x_v) per azimuth: peak Γ and the soft centroid of the trailed circulation outboard of the
    peak (the hard rule of :func:`.model._peak_and_centroid` when one peak is clearly the highest)."""
    g = np.asarray(gamma, float)
    H = np.cumsum(soft_peak_weights(g, band), axis=0)             # weight of "panel k is outboard of the peak"
    dG = g - np.vstack([g[1:], np.zeros((1, g.shape[1]))])          # Γ_k − Γ_k+1 at edge k+1
    w = H * np.maximum(dG, 0.0)
    wsum = w.sum(axis=0)
    xv = np.where(wsum > 0, (w * edges[1:, None]).sum(axis=0) / np.where(wsum > 0, wsum, 1.0), edges[-1])
    return g.max(axis=0), xv


def soft_inboard_weights(gamma: np.ndarray, band: float = 0.02) -> np.ndarray:
    """Trailed circulation Γ_k − Γ_k−1 > 0 at the inner edge k of each panel, weighted by the soft
    indicator "panel k is inboard of the peak" (panels × azimuths): the mass the root vortex (or the
    model's inboard trailers) is released from."""
    g = np.asarray(gamma, float)
    H = np.cumsum(soft_peak_weights(g, band)[::-1], axis=0)[::-1]   # weight of "panel k is inboard of the peak"
    dG = g - np.vstack([np.zeros((1, g.shape[1])), g[:-1]])         # Γ_k − Γ_k−1 at edge k
    return H * np.maximum(dG, 0.0)


def soft_root_centroid(gamma: np.ndarray, edges: np.ndarray, band: float = 0.02) -> np.ndarray:
    """Soft centroid of the trailed circulation inboard of the peak (:func:`.model._root_centroid`)."""
    w = soft_inboard_weights(gamma, band)
    wsum = w.sum(axis=0)
    return np.where(wsum > 0, (w * edges[:-1, None]).sum(axis=0) / np.where(wsum > 0, wsum, 1.0), edges[0])
