"""Rigid-blade propulsive trim: the initial guess of the coupled trim/response solve (seed §2.1.3,
Appendix F: the seed iterates trim and response from "an initial guess value of vehicle trim").

Model (Johnson, *Helicopter Theory* §5.4–5.7, 9.2): each blade is rigid, flaps about the hub centre
against a root spring chosen so that its rotating flap frequency is ν_β (ν_β² = 1 + 3K_β for a
uniform blade, I_b = 1/3 — the "hingeless equivalent" of the cantilevered blade), with linear
quasi-steady aerodynamics (lift (γ/6)(θU_T² − U_PU_T), profile drag (γ/6)(Cd0/a)U_T² per unit span,
small inflow angles, no stall, compressibility, reverse-flow, tip-loss or root-cut-out corrections)
and uniform inflow λ = λ_∞ + λ_i0 from Glauert momentum theory.  Nondimensional (R, Ω, m0):

    U_T = x + μ_x sin ψ,   U_P = λ + x β' + μ_x β cos ψ,
    β'' + ν_β² β = γ · ½∫₀¹ x (θU_T² − U_PU_T) dx,   θ = θ0 + θ_tw x + θ1c cos ψ + θ1s sin ψ.

The flapping β = β0 + β1c cos ψ + β1s sin ψ comes from the harmonic balance of that equation, with
the 0/1c/1s projections evaluated by quadrature (exact for the trigonometric polynomials involved).
The root loads the blade applies to the hub are the force summation ∫(f_aero − m a) dx and
∫ r × (f_aero − m a) dx with the exact rigid-body kinematics of the flapped blade
(r = x(cos β, 0, sin β) in the blade frame, a = r̈ + 2Ω×ṙ + Ω×(Ω×r)); their N-blade sum
(:mod:`.hub_loads`) gives the steady hub loads, which enter :func:`.vehicle.trim_residuals` together
with the momentum equation for λ_i0.  The seven equations in θ0, θ1c, θ1s, α_s, φ_s, T_tr, λ_i0 are
solved with scipy's MINPACK hybrid Newton method (``scipy.optimize.root``).

This is a guess, not a result: the elastic blade, Drees inflow and nonlinear aerodynamics of the
coupled problem move the trim by a few tenths of a degree.  Conventions as in :mod:`.vehicle`.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
import scipy.optimize

from .hub_loads import blade_loads_to_hub
from .inflow import free_stream, momentum_inflow
from .rotor_data import RotorData
from .vehicle import energy_method_torque, tail_rotor_collective, trim_residuals

__all__ = ["RigidTrim", "RigidTrimError", "rigid_flapping", "rigid_hub_loads", "rigid_trim"]


class RigidTrimError(RuntimeError):
    """The rigid-blade trim did not converge."""


@dataclass(frozen=True)
class RigidTrim:
    """Rigid-blade trim of steady level flight (angles in rad, loads nondimensional, hub axes)."""

    mu: float
    theta0: float
    theta1c: float
    theta1s: float
    alpha_s: float
    phi_s: float
    T_tr: float            #: tail-rotor thrust on the airframe along +y_H (/m0Ω²R²)
    lambda_i: float        #: mean induced inflow λ_i0 (positive down)
    lam: float             #: total mean inflow λ_∞ + λ_i0
    beta0: float
    beta1c: float
    beta1s: float
    theta_tr: float        #: tail-rotor collective, rad
    C_T: float             #: thrust coefficient of the steady hub Fz
    hub_F: tuple           #: steady hub force (Fx, Fy, Fz) on the airframe
    hub_M: tuple           #: steady hub moment (Mx, My, Mz) on the airframe
    nu_beta: float
    twist: float           #: linear twist θ_tw, rad per R
    residual: float        #: max |residual| of the 7 equations at the solution

    def as_dict(self) -> dict:
        d = asdict(self)
        d["hub_F"], d["hub_M"] = list(self.hub_F), list(self.hub_M)
        return d


def _quadrature(n_x: int, n_psi: int):
    xg, wg = np.polynomial.legendre.leggauss(n_x)
    x, wx = 0.5 * (xg + 1.0), 0.5 * wg
    psi = 2.0 * np.pi * np.arange(n_psi) / n_psi
    return x, wx, psi


def _flap_moment(mu_x, lam, controls, twist, beta, dbeta, x, wx, psi):
    """½∫ x (θU_T² − U_PU_T) dx at each ψ (linear aerodynamics, small angles)."""
    th0, th1c, th1s = controls
    X, P = x[None, :], psi[:, None]
    theta = th0 + twist * X + th1c * np.cos(P) + th1s * np.sin(P)
    UT = X + mu_x * np.sin(P)
    UP = lam + X * dbeta[:, None] + mu_x * beta[:, None] * np.cos(P)
    return 0.5 * ((X * (theta * UT**2 - UP * UT)) @ wx)


def rigid_flapping(mu_x, lam, theta0, theta1c, theta1s, *, gamma, nu_beta, twist=0.0,
                   n_x: int = 8, n_psi: int = 32):
    """Flapping harmonics (β0, β1c, β1s) by harmonic balance of the rigid-blade flap equation.

    Parameters
    ----------
    mu_x : in-plane advance ratio μ cos α_s.
    lam : total uniform inflow (positive down).
    theta0, theta1c, theta1s : collective and cyclic pitch, rad.
    gamma : Lock number; nu_beta : rotating flap frequency, /rev; twist : θ_tw, rad per R.
    """
    x, wx, psi = _quadrature(n_x, n_psi)
    c, s = np.cos(psi), np.sin(psi)
    basis = [(np.ones_like(psi), np.zeros_like(psi), np.zeros_like(psi)),   # β, β', β''
             (c, -s, -c), (s, c, -s)]
    proj = np.stack([np.ones_like(psi), 2 * c, 2 * s]) / psi.size
    ctl = (theta0, theta1c, theta1s)

    def residual(b, db, ddb, with_controls):
        M = _flap_moment(mu_x, lam if with_controls else 0.0, ctl if with_controls else (0.0, 0.0, 0.0),
                         twist if with_controls else 0.0, b, db, x, wx, psi)
        return ddb + nu_beta**2 * b - gamma * M

    zero = np.zeros_like(psi)
    r0 = proj @ residual(zero, zero, zero, True)
    A = np.column_stack([proj @ residual(*bf, False) for bf in basis])
    return tuple(float(v) for v in np.linalg.solve(A, -r0))


def rigid_hub_loads(mu_x, lam, controls, flapping, data: RotorData, *, nu_beta, twist=0.0,
                    n_x: int = 8, n_psi: int = 32):
    """Steady hub force and moment (hub axes, on the airframe) of N rigid flapping blades.

    ``controls`` = (θ0, θ1c, θ1s), ``flapping`` = (β0, β1c, β1s); force summation with the exact rigid
    kinematics (module docstring).  Returns two 3-vectors (NumPy).
    """
    del nu_beta  # the spring moment is the flap component of the summed moment (flap equation)
    x, wx, psi = _quadrature(n_x, n_psi)
    th0, th1c, th1s = controls
    b0, b1c, b1s = flapping
    c, s = np.cos(psi)[:, None], np.sin(psi)[:, None]
    X = x[None, :]
    beta = b0 + b1c * c + b1s * s
    db = -b1c * s + b1s * c
    ddb = -b1c * c - b1s * s
    theta = th0 + twist * X + th1c * c + th1s * s
    UT = X + mu_x * s
    UP = lam + X * db + mu_x * beta * c
    g6 = data.lock_number / 6.0
    f_n = g6 * (theta * UT**2 - UP * UT)
    f_lead = -g6 * (theta * UP * UT - UP**2 + data.cd0 / data.lift_slope * UT**2)
    cb, sb = np.cos(beta), np.sin(beta)
    a = (-X * ddb * sb - X * db**2 * cb - X * cb, -2.0 * X * db * sb, X * ddb * cb - X * db**2 * sb)
    f = (-f_n * sb - a[0], f_lead - a[1], f_n * cb - a[2])          # f_aero − m a, m = m0
    r = (X * cb, 0.0 * X, X * sb)
    mom = (r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0])
    F_rot = np.stack([fi @ wx for fi in f])
    M_rot = np.stack([mi @ wx for mi in mom])
    F_hub, M_hub = blade_loads_to_hub(F_rot, M_rot, psi)
    N = data.n_blades
    return N * F_hub.mean(axis=1), N * M_hub.mean(axis=1)


def _initial_point(mu, data: RotorData, twist):
    C_W = data.c_w
    alpha = math.atan2(data.dynamic_pressure(mu) * data.f_over_A, data.weight)
    lam = momentum_inflow(C_W, mu, alpha)
    mu_x = mu * math.cos(alpha)
    theta0 = (2 * C_W / (data.solidity * data.lift_slope) + lam / 2 - twist * (1 + mu_x**2) / 4) / (1 / 3 + mu_x**2 / 2)
    theta1s = -(8 / 3) * mu_x * (theta0 - 0.75 * lam + 0.75 * twist) / (1 + 1.5 * mu_x**2)
    T_tr = energy_method_torque(C_W, mu, data, alpha_s=alpha) / (data.tr_x - data.x_cg)
    return np.array([theta0, 0.0, theta1s, alpha, -T_tr / data.weight, T_tr, lam - mu * math.sin(alpha)])


def rigid_trim(mu: float, data: RotorData, *, nu_beta: float | None = None, twist: float = 0.0,
               tol: float = 1e-12, n_x: int = 8, n_psi: int = 32) -> RigidTrim:
    """Propulsive trim of the rigid-blade helicopter in level flight at advance ratio ``mu``.

    Parameters
    ----------
    mu : advance ratio V/(ΩR), 0 ≤ μ < 0.5.
    data : RotorData (Table H.1).
    nu_beta : rotating flap frequency, /rev; default the first Table H.1 flap frequency.
    twist : linear pretwist θ_tw, rad per R (blade-model data; default 0).

    Returns
    -------
    RigidTrim

    Raises
    ------
    ValueError for μ outside [0, 0.5) or ν_β ≤ 0; RigidTrimError if the solver does not converge.
    """
    if not (isinstance(mu, (int, float)) and math.isfinite(mu) and 0.0 <= mu < 0.5):
        raise ValueError(f"rigid_trim: mu must be in [0, 0.5), got {mu!r}")
    nu = float(data.flap_frequencies[0] if nu_beta is None else nu_beta)
    if not nu > 0:
        raise ValueError(f"rigid_trim: nu_beta must be > 0, got {nu_beta!r}")
    kw = dict(n_x=n_x, n_psi=n_psi)

    def state(z):
        th0, th1c, th1s, alpha, phi, T_tr, lam_i = z
        mu_x, lam_inf = free_stream(mu, alpha)
        lam = lam_inf + lam_i
        flap = rigid_flapping(mu_x, lam, th0, th1c, th1s, gamma=data.lock_number, nu_beta=nu, twist=twist, **kw)
        F, M = rigid_hub_loads(mu_x, lam, (th0, th1c, th1s), flap, data, nu_beta=nu, twist=twist, **kw)
        return mu_x, lam, flap, F, M

    def equations(z):
        th0, th1c, th1s, alpha, phi, T_tr, lam_i = z
        mu_x, lam, flap, F, M = state(z)
        C_T = F[2] * data.ct_per_force
        r_inflow = lam_i - C_T / (2.0 * math.sqrt(mu_x**2 + lam**2))
        return np.append(trim_residuals(F, M, alpha, phi, T_tr, mu, data), r_inflow)

    sol = scipy.optimize.root(equations, _initial_point(mu, data, twist), method="hybr", tol=tol)
    res = float(np.max(np.abs(equations(sol.x))))
    if not sol.success and res > 1e-9:
        raise RigidTrimError(f"rigid_trim: no convergence at mu = {mu}: {sol.message} (max residual {res:.2e})")
    th0, th1c, th1s, alpha, phi, T_tr, lam_i = (float(v) for v in sol.x)
    mu_x, lam, flap, F, M = state(sol.x)
    return RigidTrim(mu=float(mu), theta0=th0, theta1c=th1c, theta1s=th1s, alpha_s=alpha, phi_s=phi,
                     T_tr=T_tr, lambda_i=lam_i, lam=float(lam), beta0=flap[0], beta1c=flap[1],
                     beta1s=flap[2], theta_tr=float(tail_rotor_collective(T_tr, mu, data)),
                     C_T=float(F[2] * data.ct_per_force), hub_F=tuple(float(v) for v in F),
                     hub_M=tuple(float(v) for v in M), nu_beta=nu, twist=float(twist), residual=res)
