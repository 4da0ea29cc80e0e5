"""Propulsive trim of the helicopter in steady level flight (seed §2.1.1, Eq. 2.1, Appendices A and F).

The fuselage is a rigid body in level, unaccelerated flight; the rotor hub loads, the weight, the
fuselage drag (and, as assumptions, side force and moments), the horizontal-tail lift (Eq. A.2) and
the tail-rotor thrust (Eq. A.3–A.4) must be in equilibrium about the centre of gravity.  Eq. 2.1
itself is lost in the text extraction; it is rebuilt here in vector form with rotation matrices
(rotor_anchors §3.10), so no small-angle sign bookkeeping is involved.

Conventions (DESIGN.md; nondimensional: lengths by R, forces by m0Ω²R², moments by m0Ω²R³, velocity
by ΩR):

* **Inertial (flight-path) axes** I: x_I aft along the flight path (the air moves along +x_I
  relative to the helicopter), y_I to starboard, z_I vertically up.
* **Hub (= body) axes** H: x_H aft, y_H to starboard (the advancing side), z_H up the shaft.  The
  shaft is fixed in the fuselage without built-in tilt (assumption), so the fuselage attitude is the
  shaft attitude.  H is obtained from I by two rotations taken in this order:

  1. the lateral tilt φ_s about the flight direction x_I; φ_s > 0 tilts the shaft top toward
     starboard (the advancing side), i.e. rolls the fuselage starboard side down;
  2. the longitudinal tilt α_s about the (rolled) lateral axis; α_s > 0 tilts the shaft forward,
     nose down.

  The matrix whose columns are the hub unit vectors in inertial components is

      C_IH = R_x(−φ_s) R_y(−α_s)      (R_x, R_y the usual right-hand rotation matrices),

  a vector's hub components are v_H = C_IHᵀ v_I.  Because the roll is about the flight path, the free
  stream in hub axes is exactly μ(cos α_s, 0, −sin α_s) (μ_x = μ cos α_s, λ_∞ = μ sin α_s, no
  lateral component; :func:`periodic_ocp.rotor.inflow.free_stream`) and the gravity direction is
  (−cos φ_s sin α_s, sin φ_s, −cos φ_s cos α_s).
* **Loads** (all in hub axes, applied *to the airframe*):

  - rotor: the steady hub force ``hub_F`` and moment ``hub_M`` applied by the rotor on the airframe
    at the hub centre (Fz ≈ thrust > 0, Mz < 0 in powered flight; shaft torque Q = −Mz);
  - weight W̄ along gravity, at the CG;
  - fuselage drag q̄ (f/A) along the free stream, at the CG (assumption: no drag moment arm);
    side force q̄ C_yf along y_H and moments q̄ (C_mxf, C_myf, C_mzf) (assumptions, 0 by default;
    Appendix A.1's formulas are lost, the seed names the coefficients only);
  - horizontal-tail lift (Eq. A.2) L = q̄ (S_ht/πR²) a_ht α_ht with α_ht = i_ht − α_s − ε (the free
    stream meets the tail at −α_s in body axes; incidence i_ht and downwash ε are assumptions, 0),
    along ê_V × ŷ_H (normal to the free stream and to the tail span), at (x_ht, 0, z_ht);
  - tail-rotor thrust T_tr along +y_H at (x_tr, 0, z_tr): T_tr > 0 pushes the tail to starboard,
    which balances the main-rotor torque of a counter-clockwise rotor.

  q̄ = ½ρV²πR²/(m0Ω²R²) = ½μ²ρ̄ (:meth:`.RotorData.dynamic_pressure`).  Positions: x aft of the
  shaft, z up from the CG, the CG at (x_cg, y_cg) from the shaft, the hub at height h above it.

Residuals: the six components of (ΣF)/W̄ and (ΣM_CG)/W̄ (moments per unit R), in hub axes.
Trim unknowns on the vehicle side: α_s, φ_s and the tail-rotor thrust T_tr (the tail-rotor collective
follows from :func:`tail_rotor_collective`); θ0, θ1c, θ1s enter through the rotor hub loads.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ._backend import backend, component
from .inflow import momentum_inflow
from .rotor_data import RotorData

__all__ = ["rotation_x", "rotation_y", "inertial_from_hub", "hub_from_inertial", "VehicleLoads",
           "vehicle_loads", "trim_residuals", "tail_rotor_inflow", "tail_rotor_collective",
           "PowerBreakdown", "energy_method_power", "energy_method_torque"]


def rotation_x(a):
    """Right-hand rotation by ``a`` about x: maps e_z to (0, −sin a, cos a)."""
    bk = backend(a)
    c, s = bk.cos(a), bk.sin(a)
    return bk.mat([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rotation_y(a):
    """Right-hand rotation by ``a`` about y: maps e_z to (sin a, 0, cos a)."""
    bk = backend(a)
    c, s = bk.cos(a), bk.sin(a)
    return bk.mat([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def inertial_from_hub(alpha_s, phi_s):
    """C_IH = R_x(−φ_s) R_y(−α_s): columns are x_H, y_H, z_H in inertial components."""
    bk = backend(alpha_s, phi_s)
    A, B = rotation_x(-phi_s), rotation_y(-alpha_s)
    return bk.matvec(A, B) if bk.name == "casadi" else A @ B


def hub_from_inertial(alpha_s, phi_s):
    """C_HI = C_IHᵀ: maps inertial components to hub components."""
    C = inertial_from_hub(alpha_s, phi_s)
    return C.T


class VehicleLoads(NamedTuple):
    """Forces and moments about the CG on the airframe, in hub axes (nondimensional 3-vectors)."""

    rotor_F: object
    rotor_M: object
    weight: object
    fuselage_F: object
    fuselage_M: object
    tail_F: object
    tail_M: object
    tail_rotor_F: object
    tail_rotor_M: object
    tail_lift: object        #: horizontal-tail lift, signed (negative = download)
    tail_aoa: object         #: horizontal-tail angle of attack α_ht, rad
    fuselage_drag: object    #: fuselage drag, ≥ 0

    @property
    def force(self):
        return self.rotor_F + self.weight + self.fuselage_F + self.tail_F + self.tail_rotor_F

    @property
    def moment(self):
        return self.rotor_M + self.fuselage_M + self.tail_M + self.tail_rotor_M


def _vector(v, bk):
    return bk.vec(component(v, 0), component(v, 1), component(v, 2))


def vehicle_loads(hub_F, hub_M, alpha_s, phi_s, T_tr, mu, data: RotorData) -> VehicleLoads:
    """Every load on the airframe and its moment about the CG, in hub axes (module docstring).

    Parameters are those of :func:`trim_residuals`.
    """
    bk = backend(hub_F, hub_M, alpha_s, phi_s, T_tr, mu)
    C_HI = hub_from_inertial(alpha_s, phi_s)
    mv = bk.matvec
    F_R, M_R = _vector(hub_F, bk), _vector(hub_M, bk)
    e_V = mv(C_HI, bk.vec(1.0, 0.0, 0.0))           # free-stream direction (air relative to aircraft)
    e_y = bk.vec(0.0, 1.0, 0.0)
    W = data.weight * mv(C_HI, bk.vec(0.0, 0.0, -1.0))
    q = data.dynamic_pressure(mu)
    drag = q * data.f_over_A
    F_fus = drag * e_V + q * data.fus_C_yf * e_y
    M_fus = q * bk.vec(data.fus_C_mxf, data.fus_C_myf, data.fus_C_mzf)
    aoa = math.radians(data.ht_incidence_deg - data.ht_downwash_deg) - alpha_s
    lift = q * data.ht_area_ratio * data.ht_lift_slope * aoa
    F_ht = lift * bk.cross(e_V, e_y)
    F_tr = T_tr * e_y
    r_hub = bk.vec(-data.x_cg, -data.y_cg, data.hub_height)
    r_ht = bk.vec(data.ht_x - data.x_cg, -data.y_cg, data.ht_z)
    r_tr = bk.vec(data.tr_x - data.x_cg, -data.y_cg, data.tr_z)
    return VehicleLoads(
        rotor_F=F_R, rotor_M=M_R + bk.cross(r_hub, F_R), weight=W,
        fuselage_F=F_fus, fuselage_M=M_fus,
        tail_F=F_ht, tail_M=bk.cross(r_ht, F_ht),
        tail_rotor_F=F_tr, tail_rotor_M=bk.cross(r_tr, F_tr),
        tail_lift=lift, tail_aoa=aoa, fuselage_drag=drag)


def trim_residuals(hub_F, hub_M, alpha_s, phi_s, T_tr, mu, data: RotorData):
    """The six equilibrium residuals of the helicopter in steady level flight (Eq. 2.1, App. A, F).

    Parameters
    ----------
    hub_F, hub_M : 3-vectors (NumPy or CasADi)
        Steady hub force (Fx, Fy, Fz) and moment (Mx, My, Mz), hub axes, applied by the rotor on the
        airframe at the hub centre (nondimensional by m0Ω²R², m0Ω²R³).
    alpha_s : forward shaft tilt, rad (nose down > 0).
    phi_s : lateral shaft tilt, rad (> 0: shaft top toward the advancing side, starboard down),
        a rotation about the flight direction applied before α_s (module docstring).
    T_tr : tail-rotor thrust on the airframe along +y_H (/m0Ω²R²).
    mu : advance ratio V/(ΩR).
    data : RotorData

    Returns
    -------
    6-vector (NumPy array or CasADi column): ΣF/W̄ (x, y, z) and ΣM_CG/(W̄R) (x, y, z), hub axes.
    """
    loads = vehicle_loads(hub_F, hub_M, alpha_s, phi_s, T_tr, mu, data)
    bk = backend(hub_F, hub_M, alpha_s, phi_s, T_tr, mu)
    F, M = loads.force / data.weight, loads.moment / data.weight
    if bk.name == "casadi":
        return bk.vec(F, M)
    return np.concatenate([np.asarray(F, float).reshape(3), np.asarray(M, float).reshape(3)])


def tail_rotor_inflow(C_T, mu_tr):
    """Uniform inflow of an edgewise rotor with no axial free stream (Eq. A.4), exactly.

    ``λ = C_T/(2√(μ² + λ²))`` is a quadratic in λ²; its real root, in the cancellation-free form
    ``λ = C_T/√(2(√(μ⁴ + C_T²) + μ²))``, replaces the seed's Newton iteration (same solution, smooth,
    valid for either sign of C_T).  NumPy or CasADi.
    """
    bk = backend(C_T, mu_tr)
    m2 = mu_tr * mu_tr
    return C_T / bk.sqrt(2.0 * (bk.sqrt(m2 * m2 + C_T * C_T) + m2))


def tail_rotor_collective(T_tr, mu, data: RotorData):
    """Tail-rotor collective θ_tr (rad) that produces the thrust ``T_tr`` (Appendix A.3–A.4).

    Uniform-inflow blade-element/momentum tail rotor, untwisted and rigid (assumptions; the printed
    A.3 is lost): C_T,tr = (σ_tr a_tr/2)[θ_tr(1/3 + μ_tr²/2) − λ_tr/2] (Johnson 1980, §5.3), with the
    inflow λ_tr of :func:`tail_rotor_inflow` and μ_tr = V/(Ω_tr R_tr).  The tail-rotor disk is the
    body x–z plane, which contains the free stream (module docstring), so there is no axial flow.

    Parameters
    ----------
    T_tr : tail-rotor thrust (/m0Ω²R²), NumPy or CasADi.
    mu : main-rotor advance ratio V/(ΩR).
    data : RotorData

    Returns
    -------
    θ_tr, rad (the same sign as T_tr).
    """
    mu_tr = data.tr_advance_ratio(mu)
    C_T = T_tr * data.tr_ct_per_force
    lam = tail_rotor_inflow(C_T, mu_tr)
    return (2.0 * C_T / (data.tr_solidity * data.tr_lift_slope) + 0.5 * lam) / (1.0 / 3.0 + 0.5 * mu_tr * mu_tr)


class PowerBreakdown(NamedTuple):
    """Power coefficients C_P = P/(ρπR²(ΩR)³) of the energy method."""

    induced: float
    profile: float
    parasite: float

    @property
    def total(self) -> float:
        return self.induced + self.profile + self.parasite


def energy_method_power(C_T, mu, data: RotorData, *, kappa: float = 1.0, alpha_s: float = 0.0) -> PowerBreakdown:
    """Main-rotor power by the energy method (Johnson 1980 §5.12; Leishman 2006 §5.4).

    C_P = κ C_T λ_i + (σ Cd0/8)(1 + 4.65 μ²) + ½ (f/A) μ³, with λ_i the Glauert induced inflow
    (:func:`.inflow.momentum_inflow` at shaft tilt ``alpha_s``) and κ the induced-power factor
    (1 = ideal; 1.1–1.2 typical).  NumPy only (a reference estimate, not an NLP kernel).
    """
    if not kappa > 0:
        raise ValueError(f"energy_method_power: kappa must be > 0, got {kappa}")
    lam_i = momentum_inflow(C_T, mu, alpha_s) - mu * math.sin(alpha_s)
    return PowerBreakdown(induced=float(kappa * C_T * lam_i),
                          profile=float(data.solidity * data.cd0 / 8.0 * (1.0 + 4.65 * mu * mu)),
                          parasite=float(0.5 * data.f_over_A * mu**3))


def energy_method_torque(C_T, mu, data: RotorData, *, kappa: float = 1.0, alpha_s: float = 0.0) -> float:
    """Shaft torque estimate Q̄ = C_P ρ̄ (/m0Ω²R³, > 0) from :func:`energy_method_power`.

    Compare with the rotor's steady hub moment: Q = −Mz.  Dimensional: ``Q̄ * data.moment_unit_ftlb``.
    """
    return energy_method_power(C_T, mu, data, kappa=kappa, alpha_s=alpha_s).total * data.rho_bar
