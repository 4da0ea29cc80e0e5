"""Thin-airfoil aerodynamics of a plain trailing-edge flap (flap paper, Sec. III.B; Theodorsen).

Notation (Theodorsen, NACA Rep. 496): semichord b, flap-chord ratio E = c_f/c, hinge at
e = 1 − 2E semichords aft of mid-chord, elastic axis (pitch axis) at a = −½ (the quarter chord,
where the blade section of :mod:`.airloads` has its aerodynamic centre).  δ is positive trailing
edge down, lift up, pitching moment nose-up, hinge moment positive in the sense of δ (TE down).

Flap-only loads per unit span, V the local air speed, d/dt of the deflection δ:

    C_l  = 2T10 δ_c·C + (−T4 (b/V) δ̇ − T1 (b/V)² δ̈)                 circulatory + apparent mass
    C_m  = −½[(T4 + T10) δ + (T1 − T8 − (e + ½)T4 + ½T11)(b/V) δ̇ − (T7 + (e + ½)T1)(b/V)² δ̈]
    C_H  = −½[(T5 − T4T10) δ/π − T4T11 (b/V) δ̇/(2π) − T3 (b/V)² δ̈/π] − ½ T12 w_c

with the circulatory input ``w_qs = T10 δ/π + T11 (b/V) δ̇/(2π)`` and ``w_c = w_qs`` (quasi-steady,
C(k) = 1) or its lagged value (unsteady).  C_l, C_m are on ½ρV²c, ½ρV²c² (moment about c/4); C_H is
on ½ρV²c² (:func:`hinge_coefficient_cf` renormalises on c_f²).  The circulatory lift is
2π·w_c.  At a = −½ the circulatory lift acts at the pitch axis: no circulatory C_m.

Unsteady form (the paper's Hariharan–Leishman indicial model, attached flow): the circulatory input
w_qs passes through the indicial (Wagner) function φ(s) = 1 − A1 e^(−b1 s) − A2 e^(−b2 s), s = Vt/b, as
two lag states (:class:`IndicialLag`)

    dx_i/dt = (V/b)(−b_i x_i + A_i b_i w_qs),   w_c = (1 − A1 − A2) w_qs + x1 + x2,

which is R. T. Jones' approximation of Theodorsen's C(k) ≈ 1 − Σ A_i ik/(ik + b_i) (A1 = 0.165,
b1 = 0.0455, A2 = 0.335, b2 = 0.3).  Compressibility: Prandtl–Glauert 1/√(1 − M²) on the
circulatory terms (as :mod:`.airloads`); the paper's indicial functions include it implicitly.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["t_functions", "QuasiSteadyFlap", "quasi_steady", "hinge_coefficient_cf", "IndicialLag",
           "JONES", "theodorsen_C", "flap_coefficients"]

#: R. T. Jones' two-term approximation of the Wagner function (A1, b1, A2, b2), s in semichords.
JONES = (0.165, 0.0455, 0.335, 0.3)


def t_functions(E: float, a: float = -0.5) -> dict:
    """Theodorsen's T-functions T1 … T13 (NACA Rep. 496) for flap-chord ratio E = c_f/c.

    ``a`` is the pitch-axis position in semichords aft of mid-chord (−½: quarter chord).
    """
    if not 0.0 < E < 1.0:
        raise ValueError(f"flap chord ratio cf/c must be in (0, 1), got {E}")
    e = 1.0 - 2.0 * E
    s = math.sqrt(1.0 - e * e)
    ac = math.acos(e)
    T = {}
    T[1] = -s * (2 + e * e) / 3 + e * ac
    T[3] = -(1 / 8 + e * e) * ac**2 + 0.25 * e * s * ac * (7 + 2 * e * e) - 0.125 * (1 - e * e) * (5 * e * e + 4)
    T[4] = -ac + e * s
    T[5] = -(1 - e * e) - ac**2 + 2 * e * s * ac
    T[7] = -(1 / 8 + e * e) * ac + 0.125 * e * s * (7 + 2 * e * e)
    T[8] = -s * (2 * e * e + 1) / 3 + e * ac
    T[9] = 0.5 * ((1 - e * e) ** 1.5 / 3 + a * T[4])
    T[10] = s + ac
    T[11] = ac * (1 - 2 * e) + s * (2 - e)
    T[12] = s * (2 + e) - ac * (2 * e + 1)
    T[13] = -0.5 * (T[7] + (e - a) * T[1])
    T["e"] = e
    return T


@dataclass(frozen=True)
class QuasiSteadyFlap:
    """Flap-only section coefficients of :func:`quasi_steady` (per rad, per rad·(b/V), per rad·(b/V)²).

    ``cl`` = (δ, δ̇, δ̈) of C_l (on ½ρV²c) with C(k) = 1; ``cm`` likewise (about c/4, on ½ρV²c²);
    ``ch`` the hinge moment (on ½ρV²c²).  ``w`` = (δ, δ̇) factors of the circulatory input w_qs;
    ``cl_nc``, ``ch_nc`` the non-circulatory parts (δ, δ̇, δ̈) and ``ch_w`` the factor of w_c in C_H,
    so that C_l = 2π w_c + cl_nc·(δ, δ̇, δ̈) and C_H = ch_w w_c + ch_nc·(δ, δ̇, δ̈).
    """

    E: float
    cl: tuple
    cm: tuple
    ch: tuple
    w: tuple
    cl_nc: tuple
    ch_nc: tuple
    ch_w: float


def quasi_steady(E: float) -> QuasiSteadyFlap:
    """The flap coefficients of the module docstring for c_f/c = E (pitch axis at c/4)."""
    T = t_functions(E, -0.5)
    e = T["e"]
    pi = math.pi
    w = (T[10] / pi, T[11] / (2 * pi))
    cl_nc = (0.0, -T[4], -T[1])
    cl = (2 * pi * w[0] + cl_nc[0], 2 * pi * w[1] + cl_nc[1], cl_nc[2])
    cm = (-0.5 * (T[4] + T[10]), -0.5 * (T[1] - T[8] - (e + 0.5) * T[4] + 0.5 * T[11]),
          0.5 * (T[7] + (e + 0.5) * T[1]))
    ch_nc = (-0.5 * (T[5] - T[4] * T[10]) / pi, 0.5 * T[4] * T[11] / (2 * pi), 0.5 * T[3] / pi)
    ch_w = -0.5 * T[12]
    ch = (ch_nc[0] + ch_w * w[0], ch_nc[1] + ch_w * w[1], ch_nc[2])
    return QuasiSteadyFlap(E, cl, cm, ch, w, cl_nc, ch_nc, ch_w)


def hinge_coefficient_cf(E: float) -> float:
    """Steady hinge-moment derivative C_h,δ on ½ρV²c_f² (per rad): −(T5 − T4T10 + T10T12)/(2πE²)."""
    return quasi_steady(E).ch[0] / E**2


def flap_coefficients(E: float) -> dict:
    """Steady derivatives per rad: ΔC_l/δ, ΔC_m,c/4/δ (on c), C_h,δ (on c_f²)."""
    q = quasi_steady(E)
    return dict(cl_delta=q.cl[0], cm_delta=q.cm[0], ch_delta=q.ch[0] / E**2)


@dataclass(frozen=True)
class IndicialLag:
    """Two-state indicial (Wagner/Jones) lag of the circulatory input (module docstring).

    ``derivative(x, w_qs, V_over_b)`` gives dx/dt; ``output(x, w_qs)`` the lagged w_c.  Works on
    NumPy values and CasADi symbols (no branches).
    """

    A1: float = JONES[0]
    b1: float = JONES[1]
    A2: float = JONES[2]
    b2: float = JONES[3]

    n_states = 2

    def derivative(self, x1, x2, w_qs, V_over_b):
        return (V_over_b * (-self.b1 * x1 + self.A1 * self.b1 * w_qs),
                V_over_b * (-self.b2 * x2 + self.A2 * self.b2 * w_qs))

    def output(self, x1, x2, w_qs):
        return (1.0 - self.A1 - self.A2) * w_qs + x1 + x2

    def frequency_response(self, k) -> np.ndarray:
        """w_c/w_qs at reduced frequency k = ωb/V of the state model (steady V)."""
        k = np.asarray(k, float)
        ik = 1j * k
        return (1.0 - self.A1 - self.A2) + self.A1 * self.b1 / (ik + self.b1) + self.A2 * self.b2 / (ik + self.b2)


def theodorsen_C(k) -> np.ndarray:
    """Theodorsen's function C(k) = H1⁽²⁾(k)/(H1⁽²⁾(k) + i H0⁽²⁾(k)) (scipy Hankel functions)."""
    from scipy.special import hankel2

    k = np.asarray(k, float)
    H1, H0 = hankel2(1, k), hankel2(0, k)
    return H1 / (H1 + 1j * H0)
