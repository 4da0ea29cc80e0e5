"""Biot–Savart induction of straight vortex segments with a Vatistas (n = 2) core (seed App. C.2).

Induced velocity of a straight segment A→B of circulation Γ at P (r1 = P − A, r2 = P − B,
r0 = B − A; Katz & Plotkin, *Low-Speed Aerodynamics* Eq. 10.115):

    v = Γ/(4π) · (r1 × r2)/|r1 × r2|² · r0·(r1/|r1| − r2/|r2|).

Desingularised with the Vatistas n = 2 core (Vatistas, Kozel & Mih 1991), which multiplies the
potential swirl Γ/(2πh) at distance h from the filament by K = h²/√(r_c⁴ + h⁴).  Since
|r1 × r2|² = h²|r0|², the product is regular on the filament itself:

    v = Γ/(4π) · (r1 × r2) · r0·(ê1 − ê2) / (|r0|² √(r_c⁴ + h⁴)),   h² = |r1 × r2|²/|r0|².

Viscous core growth (Squire 1965 with the Bhagwat & Leishman 2002 turbulent factor δ), wake age ζ in
rad, lengths /R:

    r_c(ζ) = √(r_c0² + 4 α δ ν̂ ζ),   α = 1.25643,   ν̂ = ν/(ΩR²).
"""
from __future__ import annotations

import numpy as np

__all__ = ["OSEEN_ALPHA", "vatistas_swirl", "core_radius", "segment_velocity"]

#: Lamb–Oseen constant α of the Squire core-growth law
OSEEN_ALPHA = 1.25643

#: points × segments per vectorised block (keeps the work arrays at a few MB)
_BLOCK = 200_000


def vatistas_swirl(h, gamma, rc):
    """Swirl velocity of a Vatistas n = 2 line vortex: Γ h / (2π √(r_c⁴ + h⁴))."""
    h = np.asarray(h, float)
    return gamma * h / (2.0 * np.pi * np.sqrt(rc**4 + h**4))


def core_radius(age, rc0: float, delta: float, nu_hat: float):
    """Squire / Bhagwat–Leishman core radius r_c(ζ) = √(r_c0² + 4αδν̂ζ) (/R; ζ ≥ 0 in rad)."""
    if not rc0 > 0:
        raise ValueError(f"core_radius: rc0 must be > 0, got {rc0}")
    age = np.maximum(np.asarray(age, float), 0.0)
    return np.sqrt(rc0 * rc0 + 4.0 * OSEEN_ALPHA * delta * nu_hat * age)


def segment_velocity(points, a, b, gamma, rc):
    """Velocity induced at ``points`` (P, 3) by the segments ``a → b`` (S, 3) of circulation
    ``gamma`` (S,) and core radius ``rc`` (S,) — the sum over segments, shape (P, 3).

    Vectorised over points and segments (in blocks of points), no Python loop over pairs."""
    points = np.atleast_2d(np.asarray(points, float))
    a, b = np.atleast_2d(np.asarray(a, float)), np.atleast_2d(np.asarray(b, float))
    S = a.shape[0]
    gamma = np.broadcast_to(np.asarray(gamma, float), (S,))
    rc = np.broadcast_to(np.asarray(rc, float), (S,))
    keep = gamma != 0.0
    a, b, gamma, rc = a[keep], b[keep], gamma[keep], rc[keep]
    out = np.zeros_like(points)
    if a.shape[0] == 0:
        return out
    r0 = b - a
    l2 = np.einsum("ij,ij->i", r0, r0)
    l2 = np.where(l2 > 0, l2, np.inf)  # a zero-length segment induces nothing
    rc4 = rc**4
    coef = gamma / (4.0 * np.pi)
    step = max(1, _BLOCK // a.shape[0])
    for i in range(0, points.shape[0], step):
        p = points[i:i + step, None, :]
        r1, r2 = p - a, p - b
        n1 = np.sqrt(np.einsum("pij,pij->pi", r1, r1))
        n2 = np.sqrt(np.einsum("pij,pij->pi", r2, r2))
        cr = np.cross(r1, r2)
        h2 = np.einsum("pij,pij->pi", cr, cr) / l2
        tiny = 1e-300
        dot = (np.einsum("pij,ij->pi", r1, r0) / np.maximum(n1, tiny)
               - np.einsum("pij,ij->pi", r2, r0) / np.maximum(n2, tiny))
        f = coef * dot / (l2 * np.sqrt(rc4 + h2 * h2))
        out[i:i + step] = np.einsum("pij,pi->pj", cr, f)
    return out
