"""Quasi-steady sectional airloads (seed Appendix D, Eq. D.1–D.3), smooth for IPOPT.

Velocities are nondimensional by ΩR, forces per unit span by m0Ω²R, moments per span by m0Ω²R².
In the section plane (lead axis y′, up axis z′ of the deflected blade) the air moves relative to the
section with (−U_T, −U_P): U_T toward the trailing edge in forward flow, U_P downward (inflow).

Circulatory loads (D.2) — a flat-plate normal force, which is smooth through reverse flow:

    v_n = U_T sin θ − U_P cos θ + (c/2) θ̇        (normal air velocity at the 3/4-chord point)
    N   = k a_M U v_n,  U = √(U_T² + U_P²),  k = ½ρcR/m0 = γ/(6a)
    S   = N v_n/U · s_f(U_T)                      leading-edge suction (forward flow only)
    D   = k c_d U²,  c_d = Cd0 + Cd2 α²,  α = v_n/U   (drag along the relative wind)

In forward flow this is the familiar ``F_z ≈ (γ/6)(U_T²θ − U_P U_T)`` and ``F_y ≈ −F_z U_P/U_T − D``;
with U_T < 0 the lift from pitch reverses sign as it should.  ``s_f = ½(1 + U_T/√(U_T² + ε²))``
switches the suction off (and the aerodynamic centre to 3/4 chord, the seed's reverse-flow rule)
inside the reverse-flow region; ε (``reverse_flow_width``) is an assumption that keeps it smooth.
Compressibility (Prandtl–Glauert): ``a_M = a/√(1 − M²)`` with M = M_tip U, smoothly capped at
``mach_cap`` (assumption: quasi-steady linear aerodynamics are not meant beyond it).

Non-circulatory loads (D.3), Theodorsen's apparent-mass terms with C(k) = 1 for the pivot at the
quarter chord (elastic axis = aerodynamic centre, the seed's Cm = 0 section):

    N_nc = (π/4)(ρc²/m0) [U_T θ̇ − U̇_P + (c/4) θ̈]   acting at mid-chord,
    M_nc = −(c/4) N_nc − (π/8)(ρc³/m0) U_T θ̇ − (π/128)(ρc⁴/m0) θ̈.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

__all__ = ["SectionAero", "section_loads"]


def _sym(*xs) -> bool:
    return any(isinstance(x, (ca.SX, ca.MX, ca.DM)) for x in xs)


@dataclass(frozen=True)
class SectionAero:
    """Airfoil and flow data of the blade section (Table H.1 unless marked).

    Attributes
    ----------
    lock_number : γ = 6.34 (Table H.1)
    lift_slope : a = 5.73 (Table H.1)
    cd0, cd2 : 0.0095, 0.2 (Table H.1: c_d = Cd0 + Cd2 α², the "induced drag coefficient" read as
        the α² term — assumption on the garbled Eq. D.2)
    cm0 : 0.0 (Table H.1)
    chord : c/R = 0.08 (Table H.1)
    tip_mach : ΩR/a∞ = 650.0/1116.4 = 0.582 (assumption: sea-level speed of sound)
    root_cutout : x below which no airloads act (assumption: 0.2R, the BO-105-type cut-out of
        research/rotor_anchors §4.3; the seed gives none)
    reverse_flow_width : ε of the smooth reverse-flow switch (assumption)
    mach_cap : smooth cap of the Mach number in Prandtl–Glauert (assumption)
    compressibility, non_circulatory : switches
    pitch_rate : keep the (c/2)θ̇ term of the 3/4-chord normal velocity (the classical closed-form
        rigid flapping solutions omit it; at 5 % of the cyclic-pitch forcing it shifts the lateral
        flapping by about 3°)
    """

    lock_number: float = 6.34
    lift_slope: float = 5.73
    cd0: float = 0.0095
    cd2: float = 0.2
    cm0: float = 0.0
    chord: float = 0.08
    tip_mach: float = 650.0 / 1116.4
    root_cutout: float = 0.2
    reverse_flow_width: float = 0.01
    mach_cap: float = 0.9
    compressibility: bool = True
    non_circulatory: bool = True
    pitch_rate: bool = True

    def __post_init__(self):
        for name in ("lock_number", "lift_slope", "chord", "reverse_flow_width", "mach_cap"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        if not 0 <= self.root_cutout < 1:
            raise ValueError(f"root_cutout must be in [0, 1), got {self.root_cutout}")

    @property
    def k(self) -> float:
        """½ρcR/m0 = γ/(6a)."""
        return self.lock_number / (6.0 * self.lift_slope)

    @property
    def rho_c_over_m0(self) -> float:
        """ρcR/m0 = γ/(3a) (the Lock number with I_b = m0R³/3)."""
        return self.lock_number / (3.0 * self.lift_slope)


def section_loads(aero: SectionAero, UT, UP, theta, theta_dot=0.0, theta_ddot=0.0, UP_dot=0.0, UR=0.0):
    """Sectional loads in the deflected section frame.

    Returns ``(f_y, f_z, m_x, f_r)``: in-plane force (lead-positive), out-of-plane force (up),
    pitching moment about the elastic axis (nose-up) and radial drag of the radial flow ``UR``.
    Works on numpy values and CasADi symbols.
    """
    sym = _sym(UT, UP, theta, theta_dot, theta_ddot, UP_dot, UR)
    sqrt, sin, cos = (ca.sqrt, ca.sin, ca.cos) if sym else (np.sqrt, np.sin, np.cos)
    c = aero.chord
    eps2 = aero.reverse_flow_width**2
    U2 = UT**2 + UP**2
    U = sqrt(U2 + 1e-12)
    st, ct = sin(theta), cos(theta)
    vn = UT * st - UP * ct + (0.5 * c * theta_dot if aero.pitch_rate else 0.0)
    a = aero.lift_slope
    if aero.compressibility:
        M2 = aero.tip_mach**2 * U2
        cap2 = aero.mach_cap**2
        M2 = 0.5 * (M2 + cap2 - sqrt((M2 - cap2) ** 2 + 1e-4))  # smooth min(M², cap²)
        a = a / sqrt(1.0 - M2)
    k = aero.k
    N = k * a * U * vn
    fwd = 0.5 * (1.0 + UT / sqrt(UT**2 + eps2))
    S = N * vn / U * fwd
    alpha = vn / U
    D = k * (aero.cd0 + aero.cd2 * alpha**2) * U2
    f_y = -N * st + S * ct - D * UT / U
    f_z = N * ct + S * st - D * UP / U
    m_x = -0.5 * c * N * (1.0 - fwd) + k * c * aero.cm0 * U2
    f_r = k * aero.cd0 * U * UR
    if aero.non_circulatory:
        rc = aero.rho_c_over_m0
        N_nc = 0.25 * np.pi * rc * c * (UT * theta_dot - UP_dot + 0.25 * c * theta_ddot)
        f_z = f_z + N_nc * ct
        f_y = f_y - N_nc * st
        m_x = m_x - 0.25 * c * N_nc - np.pi / 8 * rc * c**2 * UT * theta_dot - np.pi / 128 * rc * c**3 * theta_ddot
    return f_y, f_z, m_x, f_r
