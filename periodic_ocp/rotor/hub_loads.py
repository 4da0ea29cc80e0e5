"""Fixed-frame hub loads from the rotating blade root loads: the N-blade summation (seed §2.1.4,
Fig. 2.9; rotor_anchors §3.8).

Conventions (DESIGN.md): nondimensional, forces by m0Ω²R², moments by m0Ω²R³.  Hub axes x_H aft
(ψ = 0 over the tail), y_H to starboard (the advancing side, ψ = 90°), z_H up the shaft; the rotor
turns counter-clockwise seen from above.  The blade frame at azimuth ψ is

    e_x (radial)  = ( cos ψ, sin ψ, 0)
    e_y (lead, the direction of rotation) = (−sin ψ, cos ψ, 0)
    e_z (up)      = (0, 0, 1)

A blade's root loads ``F_rot = (F_r, F_lead, F_z)`` and ``M_rot = (M_r, M_lead, M_z)`` are the
components, on (e_x, e_y, e_z), of the force and moment **the blade applies to the hub** (so the
hub loads are those the rotor applies to the airframe: F_z ≈ thrust > 0; M_z < 0 in powered flight,
the shaft torque being Q = −M_z).  A moment component is about the axis named (right-hand rule):
M_lead about e_y, so a flap-up bending moment of the blade on the hub is a *negative* M_lead.  The
seed's root loads (Fig. 2.8: S_r, S_x, S_z, M_φ, M_β, M_ζ) map onto these with the signs of the
aeroelastic model that produces them.

Blade m (m = 0…N−1) is at ψ_m = ψ + 2πm/N and, all blades being identical and in periodic steady
state, carries the reference blade's loads at its own azimuth.  The hub load is

    F_H(ψ) = Σ_m R(ψ_m) F_rot(ψ_m),     R(ψ) = [e_x e_y e_z],

so only harmonics 0, N, 2N, … survive (Σ_m cos kψ_m = N cos kψ if N divides k, else 0): the steady
hub load comes from the rotating 0/rev (vertical, torque) and 1/rev (in-plane) loads, and the N/rev
hub load from the rotating N/rev (vertical) and (N±1)/rev (in-plane) loads.  For a planar pair
(a, b) = (F_r, F_lead) with harmonics a(ψ) = a0 + Σ (a_nc cos nψ + a_ns sin nψ):

    X = a cos ψ − b sin ψ:  X_0  = (N/2)(a_1c − b_1s)
                            X_Nc = (N/2)(a_(N−1)c + a_(N+1)c + b_(N−1)s − b_(N+1)s)
                            X_Ns = (N/2)(a_(N−1)s + a_(N+1)s − b_(N−1)c + b_(N+1)c)
    Y = a sin ψ + b cos ψ:  Y_0  = (N/2)(a_1s + b_1c)
                            Y_Nc = (N/2)(−a_(N−1)s + a_(N+1)s + b_(N−1)c + b_(N+1)c)
                            Y_Ns = (N/2)(a_(N−1)c − a_(N+1)c + b_(N−1)s + b_(N+1)s)
    Z = c:                  Z_0 = N c_0,   Z_Nc = N c_Nc,   Z_Ns = N c_Ns

(with b = −S_x for a drag-positive in-plane shear these are rotor_anchors §3.8's N = 4 formulas).
The moments follow from the same map applied to (M_r, M_lead, M_z).

Root loads given about the blade root station at radius e (the hub offset) rather than about the hub
centre are transferred with ``root_offset = e``: M_hub-centre = M_root + e e_x × F, i.e.
M_lead −= e F_z and M_z += e F_lead.

Harmonic vectors follow :mod:`periodic_ocp.core.fourier`: ``[f0, f1c, f1s, f2c, f2s, …]``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._backend import backend, component, is_casadi

__all__ = ["HUB_COMPONENTS", "blade_loads_to_hub", "HubHarmonics", "hub_harmonics", "hub_4p_percent",
           "hub_np_percent"]

HUB_COMPONENTS = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")


def _transfer_offset(F, M, root_offset):
    """Moments about the hub centre from moments about the root station at radius ``root_offset``."""
    Fl, Fz = component(F, 1), component(F, 2)
    return (component(M, 0), component(M, 1) - root_offset * Fz, component(M, 2) + root_offset * Fl)


def blade_loads_to_hub(F_rot, M_rot, psi, root_offset=0.0):
    """One blade's root loads in hub axes (its contribution to the hub load).

    Parameters
    ----------
    F_rot : 3-vector (list, NumPy array with the components on the first axis, or CasADi column)
        (F_r, F_lead, F_z): root force the blade applies to the hub, on (e_x, e_y, e_z) of the blade
        frame at azimuth ``psi`` (module docstring).
    M_rot : 3-vector
        (M_r, M_lead, M_z): root moment the blade applies to the hub, about e_x, e_y, e_z.
    psi : float, array or CasADi
        Azimuth of the blade, rad.
    root_offset : float
        Radius e (/R) of the station the moments are taken about (0: the hub centre).

    Returns
    -------
    (F_hub, M_hub) : two 3-vectors (Fx, Fy, Fz), (Mx, My, Mz) in hub axes, of the backend type
        (NumPy arrays of shape (3, ...) or CasADi columns).

    The hub load of an N-bladed rotor is Σ_m blade_loads_to_hub(loads(ψ_m), ψ_m) over
    ψ_m = ψ + 2πm/N, i.e. N × the 0 and N/rev harmonics of this contribution (:func:`hub_harmonics`).
    """
    bk = backend(F_rot, M_rot, psi, root_offset)
    c, s = bk.cos(psi), bk.sin(psi)
    Mr, Ml, Mz = _transfer_offset(F_rot, M_rot, root_offset)
    Fr, Fl, Fz = component(F_rot, 0), component(F_rot, 1), component(F_rot, 2)
    F = bk.vec(Fr * c - Fl * s, Fr * s + Fl * c, Fz + 0.0 * c)
    M = bk.vec(Mr * c - Ml * s, Mr * s + Ml * c, Mz + 0.0 * c)
    return F, M


@dataclass(frozen=True)
class HubHarmonics:
    """Steady and N/rev hub loads (hub axes, nondimensional), each a 6-vector in the order
    :data:`HUB_COMPONENTS` = (Fx, Fy, Fz, Mx, My, Mz): ``f(ψ) = steady + cos·cos Nψ + sin·sin Nψ``."""

    N: int
    steady: object
    cos: object
    sin: object

    @property
    def amplitude(self):
        """√(cos² + sin²) of each N/rev component (NumPy or CasADi)."""
        return backend(self.cos, self.sin).sqrt(self.cos * self.cos + self.sin * self.sin)

    def as_dict(self) -> dict:
        """Plain-float dictionary (NumPy values only): ``{"steady": {...}, "cos": {...}, ...}``."""
        out = {}
        for name, vec in (("steady", self.steady), ("cos", self.cos), ("sin", self.sin),
                          ("amplitude", self.amplitude)):
            v = np.asarray(vec, float).ravel()
            out[name] = {k: float(x) for k, x in zip(HUB_COMPONENTS, v)}
        return out


def _coef(row, n: int, kind: str, C, K: int):
    """cos ('c') or sin ('s') coefficient of harmonic n of row ``row`` in the layout [f0, f1c, f1s, …]."""
    if n == 0:
        return C[row, 0] if kind == "c" else 0.0
    if n > K:
        return 0.0
    return C[row, 2 * n - 1] if kind == "c" else C[row, 2 * n]


def _planar(C, ia, ib, N, K):
    """Steady, N/rev cos, N/rev sin of X = a cosψ − b sinψ and Y = a sinψ + b cosψ (one blade × N)."""
    a = lambda n, k: _coef(ia, n, k, C, K)  # noqa: E731
    b = lambda n, k: _coef(ib, n, k, C, K)  # noqa: E731
    h = 0.5 * N
    lo, hi = N - 1, N + 1
    X0 = h * (a(1, "c") - b(1, "s"))
    Xc = h * (a(lo, "c") + a(hi, "c") + b(lo, "s") - b(hi, "s"))
    Xs = h * (a(lo, "s") + a(hi, "s") - b(lo, "c") + b(hi, "c"))
    Y0 = h * (a(1, "s") + b(1, "c"))
    Yc = h * (-a(lo, "s") + a(hi, "s") + b(lo, "c") + b(hi, "c"))
    Ys = h * (a(lo, "c") - a(hi, "c") + b(lo, "s") + b(hi, "s"))
    return (X0, Xc, Xs), (Y0, Yc, Ys)


def hub_harmonics(rotating_coefficients, N: int, root_offset=0.0) -> HubHarmonics:
    """Steady and N/rev hub loads from the rotating root-load harmonics, in closed form.

    Parameters
    ----------
    rotating_coefficients : array (6, 2K+1), K ≥ N+1 (NumPy or CasADi)
        Rows (F_r, F_lead, F_z, M_r, M_lead, M_z) of the reference blade's root loads on the hub
        (module docstring), columns the harmonics ``[f0, f1c, f1s, …, fKc, fKs]``.  Only harmonics
        0, 1, N−1, N, N+1 enter; higher ones feed 2N/rev and are ignored.
    N : int
        Number of blades (≥ 2).
    root_offset : float
        Radius e of the station the root moments are taken about (0: the hub centre).

    Returns
    -------
    HubHarmonics
        ``steady``, ``cos``, ``sin`` 6-vectors in the order (Fx, Fy, Fz, Mx, My, Mz).
    """
    if isinstance(N, bool) or not isinstance(N, (int, np.integer)) or N < 2:
        raise ValueError(f"hub_harmonics: N must be an integer >= 2, got {N!r}")
    N = int(N)
    symbolic = is_casadi(rotating_coefficients)
    C = rotating_coefficients if symbolic else np.asarray(rotating_coefficients, float)
    rows, cols = (C.shape[0], C.shape[1])
    if rows != 6 or cols % 2 != 1:
        raise ValueError(f"hub_harmonics: expected a (6, 2K+1) coefficient array, got shape {C.shape}")
    K = (cols - 1) // 2
    if K < N + 1:
        raise ValueError(f"hub_harmonics: need harmonics up to N+1 = {N + 1}, got up to {K}")
    if not symbolic and not np.all(np.isfinite(C)):
        raise ValueError("hub_harmonics: coefficients must be finite")
    if root_offset != 0.0:  # M_lead -= e F_z, M_z += e F_lead, harmonic by harmonic (linear)
        if symbolic:
            C = C[:, :]
            C[4, :] = C[4, :] - root_offset * C[2, :]
            C[5, :] = C[5, :] + root_offset * C[1, :]
        else:
            C = C.copy()
            C[4] -= root_offset * C[2]
            C[5] += root_offset * C[1]
    (Fx, Fy) = _planar(C, 0, 1, N, K)
    (Mx, My) = _planar(C, 3, 4, N, K)
    Fz = (N * _coef(2, 0, "c", C, K), N * _coef(2, N, "c", C, K), N * _coef(2, N, "s", C, K))
    Mz = (N * _coef(5, 0, "c", C, K), N * _coef(5, N, "c", C, K), N * _coef(5, N, "s", C, K))
    comps = (Fx, Fy, Fz, Mx, My, Mz)
    bk = backend(C) if symbolic else None
    if symbolic:
        pack = lambda j: bk.vec(*[c[j] for c in comps])  # noqa: E731
    else:
        pack = lambda j: np.array([float(c[j]) for c in comps])  # noqa: E731
    return HubHarmonics(N, pack(0), pack(1), pack(2))


def hub_np_percent(h: HubHarmonics, Fz0=None, Mz0=None) -> dict:
    """N/rev hub-load amplitudes in % of the steady thrust Fz0 (forces) and torque Mz0 (moments).

    Parameters
    ----------
    h : HubHarmonics (NumPy values)
    Fz0, Mz0 : float, optional
        Normalising thrust and torque (nondimensional); default ``h.steady`` Fz and |Mz| (the seed's
        Table 4.1a footnote: forces in % of Fz0, moments in % of Mz0).

    Returns
    -------
    dict with keys ``Fx``, ``Fy``, ``Fz``, ``Mx``, ``My``, ``Mz``.
    """
    steady = np.asarray(h.steady, float).ravel()
    amp = np.asarray(h.amplitude, float).ravel()
    Fz0 = float(steady[2]) if Fz0 is None else float(Fz0)
    Mz0 = abs(float(steady[5])) if Mz0 is None else abs(float(Mz0))
    if not Fz0 > 0:
        raise ValueError(f"hub_np_percent: the steady thrust Fz0 must be > 0, got {Fz0:g}")
    if not Mz0 > 0:
        raise ValueError(f"hub_np_percent: the steady torque |Mz0| must be > 0, got {Mz0:g}")
    return {k: float(100.0 * amp[i] / (Fz0 if i < 3 else Mz0)) for i, k in enumerate(HUB_COMPONENTS)}


def hub_4p_percent(h: HubHarmonics, Fz0=None, Mz0=None) -> dict:
    """:func:`hub_np_percent` for a four-bladed rotor (the issue's ``hub_4p_percent`` keys)."""
    if h.N != 4:
        raise ValueError(f"hub_4p_percent: the harmonics are {h.N}/rev (N = {h.N}), not 4/rev")
    return hub_np_percent(h, Fz0, Mz0)
