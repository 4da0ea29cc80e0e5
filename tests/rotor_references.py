"""Closed-form reference solutions for rotor tests (a test helper, not product code).

Rigid flapping blade (Johnson, *Helicopter Theory*, 1980, §5.4–5.7 and §9.2; Padfield §3.2):
a uniform blade flapping about the hub centre with a root spring, so that its rotating flap
frequency is ν_β (ν_β² = 1 + K_β/(I_bΩ²); the "hingeless equivalent" of a cantilevered blade), linear
aerodynamics without stall, compressibility, reverse flow, tip loss or root cut-out, uniform inflow λ
(positive down), linear twist θ = θ0 + θ_tw x + θ1c cos ψ + θ1s sin ψ.  Nondimensional (R, Ω):

    U_T = x + μ sin ψ,   U_P = λ + x β' + μ β cos ψ,
    β'' + ν_β² β = γ M,   M = ½ ∫₀¹ x (θ U_T² − U_P U_T) dx,

with μ the in-plane advance ratio, γ the Lock number and β = β0 + β1c cos ψ + β1s sin ψ (the
first-harmonic truncation).  The harmonics of M, evaluated in closed form (hand derivation, checked
against numerical quadrature in ``test_rotor_references.py``):

    M0  = θ0(1 + μ²)/8 + θ_tw(1/10 + μ²/12) + μ θ1s/6 − λ/6
    M1c = (θ1c − β1s)(1 + μ²/2)/8 − μ β0/6
    M1s = μθ0/3 + μθ_tw/4 + θ1s(1 + 3μ²/2)/8 − μλ/4 + β1c(1 − μ²/2)/8

so the harmonic balance gives β0 = γM0/ν_β² and a 2×2 linear system for (β1c, β1s):

    (ν_β² − 1) β1c + (γ/8)(1 + μ²/2) β1s = γ [θ1c (1 + μ²/2)/8 − μ β0/6]
    −(γ/8)(1 − μ²/2) β1c + (ν_β² − 1) β1s = γ [μθ0/3 + μθ_tw/4 + θ1s(1 + 3μ²/2)/8 − μλ/4]

For ν_β = 1 this is Johnson's articulated-rotor result
β1c + θ1s = −[(8/3)μ(θ0 − ¾λ + ¾θ_tw) + 2μ²θ1s]/(1 − μ²/2) and β1s − θ1c = −(4/3)μβ0/(1 + μ²/2)
(this sign of β1s: with ψ = 0 downstream and the rotor turning counter-clockwise, coning makes the
blade meet an up-flow over the nose, ψ = 180°, and flap up 90° later, over the retreating side).

Thrust (same assumptions): C_T/(σa) = ½[θ0(1/3 + μ²/2) + θ_tw(1 + μ²)/4 + μθ1s/2 − λ/2].
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Flapping:
    beta0: float
    beta1c: float
    beta1s: float


def rigid_flapping(mu, lam, theta0, theta_tw=0.0, theta1c=0.0, theta1s=0.0, *, gamma, nu_beta=1.0):
    """β0, β1c, β1s of the rigid spring-restrained blade (module docstring), angles in rad."""
    m2 = mu * mu
    M0 = theta0 * (1 + m2) / 8 + theta_tw * (0.1 + m2 / 12) + mu * theta1s / 6 - lam / 6
    beta0 = gamma * M0 / nu_beta**2
    k = nu_beta**2 - 1.0
    A = np.array([[k, gamma / 8 * (1 + m2 / 2)],
                  [-gamma / 8 * (1 - m2 / 2), k]])
    b = gamma * np.array([theta1c * (1 + m2 / 2) / 8 - mu * beta0 / 6,
                          mu * theta0 / 3 + mu * theta_tw / 4 + theta1s * (1 + 1.5 * m2) / 8 - mu * lam / 4])
    beta1c, beta1s = np.linalg.solve(A, b)
    return Flapping(float(beta0), float(beta1c), float(beta1s))


def hover_flapping(lam, theta0, theta_tw=0.0, theta1c=0.0, theta1s=0.0, *, gamma, nu_beta=1.0):
    """Quasi-static hover limit (μ = 0) in explicit form.

    β0 = (γ/ν_β²)(θ0/8 + θ_tw/10 − λ/6); with p = 8(ν_β² − 1)/γ (Johnson's "flap frequency
    parameter" for the cyclic response), β1c = (p θ1c − θ1s)/(1 + p²), β1s = (θ1c + p θ1s)/(1 + p²):
    the tip-path plane follows the cyclic pitch with a phase lag of 90° − atan(p).
    """
    beta0 = gamma / nu_beta**2 * (theta0 / 8 + theta_tw / 10 - lam / 6)
    p = 8 * (nu_beta**2 - 1) / gamma
    return Flapping(beta0, (p * theta1c - theta1s) / (1 + p * p), (theta1c + p * theta1s) / (1 + p * p))


def rigid_thrust_coefficient(mu, lam, theta0, theta_tw=0.0, theta1s=0.0, *, sigma, a):
    """C_T of the rigid rotor with uniform inflow (module docstring; independent of the flapping)."""
    return sigma * a / 2 * (theta0 * (1 / 3 + mu * mu / 2) + theta_tw * (1 + mu * mu) / 4
                            + mu * theta1s / 2 - lam / 2)
