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

import threading

import numpy as np

__all__ = ["OSEEN_ALPHA", "vatistas_swirl", "core_radius", "segment_velocity", "HAVE_NUMBA"]

#: Lamb–Oseen constant α of the Squire core-growth law
OSEEN_ALPHA = 1.25643

#: points × segments per vectorised block (keeps the work arrays at a few MB)
_BLOCK = 20_000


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


try:  # optional: the compiled loop is ~10x the NumPy blocks (measured in scripts/bench_wake.py)
    import numba

    # numba's own thread pool, not GNU OpenMP: a process pool forked after an OpenMP parallel region
    # is killed by libgomp ("fork() called from a process already using GNU OpenMP"; measured)
    if numba.config.THREADING_LAYER == "default":
        numba.config.THREADING_LAYER = "workqueue"

    def _kernel(points, a, b, gamma, rc, out):  # pragma: no cover - compiled
        # the batches (one per rotor azimuth) on numba's threads: each writes only out[t], and the
        # sums inside a batch keep their order, so the result does not depend on the thread count
        nb, P, S = points.shape[0], points.shape[1], a.shape[1]
        for t in numba.prange(nb):
            for s in range(S):
                g = gamma[t, s]
                if g == 0.0:
                    continue
                ax, ay, az = a[t, s, 0], a[t, s, 1], a[t, s, 2]
                r0x, r0y, r0z = b[t, s, 0] - ax, b[t, s, 1] - ay, b[t, s, 2] - az
                l2 = r0x * r0x + r0y * r0y + r0z * r0z
                if l2 == 0.0:
                    continue
                c = g / (4.0 * np.pi * l2)
                rc4 = rc[t, s] ** 4
                for p in range(P):
                    x1, y1, z1 = points[t, p, 0] - ax, points[t, p, 1] - ay, points[t, p, 2] - az
                    x2, y2, z2 = x1 - r0x, y1 - r0y, z1 - r0z
                    cx, cy, cz = y1 * z2 - z1 * y2, z1 * x2 - x1 * z2, x1 * y2 - y1 * x2
                    n1 = np.sqrt(x1 * x1 + y1 * y1 + z1 * z1)
                    n2 = np.sqrt(x2 * x2 + y2 * y2 + z2 * z2)
                    if n1 == 0.0 or n2 == 0.0:
                        continue
                    h2 = (cx * cx + cy * cy + cz * cz) / l2
                    d = (x1 * r0x + y1 * r0y + z1 * r0z) / n1 - (x2 * r0x + y2 * r0y + z2 * r0z) / n2
                    f = c * d / np.sqrt(rc4 + h2 * h2)
                    out[t, p, 0] += cx * f
                    out[t, p, 1] += cy * f
                    out[t, p, 2] += cz * f

    _kernel_parallel = numba.njit(cache=True, parallel=True)(_kernel)
    _kernel_serial = numba.njit(cache=False)(_kernel)   # prange is range here; for threads other than main

    def _kernel_numba(points, a, b, gamma, rc, out):
        """The compiled sum: on numba's thread pool from the main thread (the workqueue layer takes one
        caller at a time), serial from any other thread (e.g. a thread-based executor)."""
        main = threading.current_thread() is threading.main_thread()
        (_kernel_parallel if main else _kernel_serial)(points, a, b, gamma, rc, out)

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover
    HAVE_NUMBA = False


def segment_velocity(points, a, b, gamma, rc, *, compiled: bool | None = None):
    """Velocity induced at ``points`` (…, P, 3) by the segments ``a → b`` (…, S, 3) of circulation
    ``gamma`` (…, S) and core radius ``rc`` (…, S) — summed over segments, shape (…, P, 3).

    Leading batch dimensions (e.g. one per rotor azimuth) broadcast between points and segments.
    Vectorised componentwise in NumPy blocks (no Python loop over filament pairs), or, with
    ``compiled`` (default: when numba is installed), the same sum as a compiled loop."""
    points = np.asarray(points, float)
    a, b = np.asarray(a, float), np.asarray(b, float)
    single = points.ndim == 2 and a.ndim == 2
    if single:
        points, a, b = points[None], a[None], b[None]
    batch = np.broadcast_shapes(points.shape[:-2], a.shape[:-2], b.shape[:-2])
    points = np.broadcast_to(points, batch + points.shape[-2:]).reshape((-1,) + points.shape[-2:])
    S = a.shape[-2]
    a = np.broadcast_to(a, batch + (S, 3)).reshape(-1, S, 3)
    b = np.broadcast_to(b, batch + (S, 3)).reshape(-1, S, 3)
    nb = a.shape[0]
    gamma = np.broadcast_to(np.asarray(gamma, float), batch + (S,)).reshape(nb, S)
    rc = np.broadcast_to(np.asarray(rc, float), batch + (S,)).reshape(nb, S)
    out = np.zeros(points.shape)
    if HAVE_NUMBA if compiled is None else compiled:
        _kernel_numba(np.ascontiguousarray(points), np.ascontiguousarray(a), np.ascontiguousarray(b),
                      np.ascontiguousarray(gamma), np.ascontiguousarray(rc), out)
        out = out.reshape(batch + out.shape[1:])
        return out[0] if single else out
    r0 = b - a
    l2 = np.sum(r0 * r0, axis=-1)
    inv_l2 = np.where(l2 > 0, 1.0 / np.where(l2 > 0, l2, 1.0), 0.0)   # zero-length segments: nothing
    coef = (gamma / (4.0 * np.pi) * inv_l2)[:, None, :]
    rc4 = (rc**4)[:, None, :]
    ax, ay, az = (a[:, None, :, k] for k in range(3))
    bx, by, bz = (b[:, None, :, k] for k in range(3))
    r0x, r0y, r0z = (r0[:, None, :, k] for k in range(3))
    il2 = inv_l2[:, None, :]
    P = points.shape[1]
    step = max(1, _BLOCK // max(1, S * nb))
    for i in range(0, P, step):
        p = points[:, i:i + step, None, :]
        px, py, pz = p[..., 0], p[..., 1], p[..., 2]
        x1, y1, z1 = px - ax, py - ay, pz - az
        x2, y2, z2 = px - bx, py - by, pz - bz
        cx, cy, cz = y1 * z2 - z1 * y2, z1 * x2 - x1 * z2, x1 * y2 - y1 * x2
        n1 = np.sqrt(x1 * x1 + y1 * y1 + z1 * z1)
        n2 = np.sqrt(x2 * x2 + y2 * y2 + z2 * z2)
        h2 = (cx * cx + cy * cy + cz * cz) * il2
        with np.errstate(divide="ignore", invalid="ignore"):
            dot = (x1 * r0x + y1 * r0y + z1 * r0z) / n1 - (x2 * r0x + y2 * r0y + z2 * r0z) / n2
        dot = np.nan_to_num(dot, nan=0.0, posinf=0.0, neginf=0.0)   # a point on a segment end
        f = coef * dot / np.sqrt(rc4 + h2 * h2)
        out[:, i:i + step, 0] = np.sum(cx * f, axis=-1)
        out[:, i:i + step, 1] = np.sum(cy * f, axis=-1)
        out[:, i:i + step, 2] = np.sum(cz * f, axis=-1)
    out = out.reshape(batch + out.shape[1:])
    return out[0] if single else out
