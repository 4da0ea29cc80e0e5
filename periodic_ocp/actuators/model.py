"""Actuators between the stack voltage u(ψ) and the flap angle δ(ψ): one interface for all.

Every actuator offers

* ``delta_of_voltage(u_samples, psi)`` — exact periodic steady-state δ [deg] (numpy) on a uniform
  periodic grid ψ_k = ψ_0 + 2πk/n;
* ``bias_for_zero_mean(u_harmonic, psi)`` — the DC voltage u_st that makes the steady flap angle
  zero (flap paper Eq. 8);
* the smooth model for collocation: ``n_states``, ``residual()`` (SX ``(h, hdot, u, udot) -> r``,
  derivatives in ψ), ``delta()`` (SX ``(h, u) -> δ``), ``bounds()``, ``initial_guess(u, psi)``;
* ``u_min``, ``u_max`` [V] (flap paper Sec. VI.C: −20 to +150 V).
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
from scipy.optimize import brentq

from .dynamic import DynamicPreisach
from .surrogate import BoucWenSurrogate

__all__ = ["LinearActuator", "HystereticActuator", "check_periodic_grid"]


def check_periodic_grid(u, psi) -> tuple[np.ndarray, np.ndarray]:
    """``u`` and ``psi`` as 1-D arrays; ψ must be uniform over exactly one period (2π)."""
    u = np.asarray(u, float).ravel()
    psi = np.asarray(psi, float).ravel()
    if u.shape != psi.shape or u.size < 8:
        raise ValueError("u_samples and psi must have the same length (at least 8)")
    step = 2 * np.pi / psi.size
    if not np.allclose(np.diff(psi), step, rtol=0, atol=1e-9 * (1 + abs(psi[0]))):
        raise ValueError("psi must be a uniform grid over one period: psi_k = psi_0 + 2*pi*k/n")
    return u, psi


def _bias(delta_mean, u_h, lo, hi) -> float:
    """u_st in the admissible window [lo − min u_h, hi − max u_h] with mean δ(u_st + u_h) = 0."""
    a, b = lo - float(np.min(u_h)), hi - float(np.max(u_h))
    if a > b:
        raise ValueError(f"voltage harmonics span {np.ptp(u_h):.1f} V, more than the limits [{lo}, {hi}] V allow")
    fa, fb = delta_mean(a), delta_mean(b)
    if fa > 0 or fb < 0:
        raise ValueError(f"no DC bias in [{a:.1f}, {b:.1f}] V gives a zero mean flap angle "
                         f"(mean {fa:.3f} to {fb:.3f} deg)")
    if fa == 0:
        return a
    if fb == 0:
        return b
    return float(brentq(delta_mean, a, b, xtol=1e-10))


@dataclass
class LinearActuator:
    """No hysteresis: δ = gain·(u − u_bias) [deg]; no extra states.

    Attributes
    ----------
    gain : float
        Flap angle per volt [deg/V].
    u_bias : float
        Voltage of zero flap angle [V].
    u_min, u_max : float
        Voltage range [V] (Sec. VI.C: −20, 150).
    n_states : int
        Extra periodic states in the NLP (0).
    """

    gain: float            # deg/V
    u_bias: float          # V, the voltage of zero flap angle
    u_min: float = -20.0
    u_max: float = 150.0
    n_states: int = 0

    def delta_of_voltage(self, u_samples, psi=None) -> np.ndarray:
        return self.gain * (np.asarray(u_samples, float) - self.u_bias)

    def bias_for_zero_mean(self, u_harmonic, psi=None) -> float:
        u_h = np.asarray(u_harmonic, float)
        return _bias(lambda b: float(np.mean(self.delta_of_voltage(b + u_h))), u_h, self.u_min, self.u_max)

    def residual(self) -> ca.Function:
        h, hd, u, ud = ca.SX.sym("h", 0), ca.SX.sym("hdot", 0), ca.SX.sym("u"), ca.SX.sym("udot")
        return ca.Function("actuator_residual", [h, hd, u, ud], [ca.SX(0, 1)], ["h", "hdot", "u", "udot"], ["r"])

    def delta(self) -> ca.Function:
        h, u = ca.SX.sym("h", 0), ca.SX.sym("u")
        return ca.Function("actuator_delta", [h, u], [self.gain * (u - self.u_bias)], ["h", "u"], ["delta"])

    def bounds(self):
        return np.zeros(0), np.zeros(0)

    def initial_guess(self, u_samples, psi=None) -> np.ndarray:
        return np.zeros((0, np.asarray(u_samples).size))


@dataclass
class HystereticActuator:
    """Exact model: the dynamic Preisach model (Eq. 4) or, with ``dynamic=False``, its static part
    (Eq. 1); ``surrogate`` is the smooth Bouc–Wen model identified against it."""

    exact: DynamicPreisach
    surrogate: BoucWenSurrogate
    dynamic: bool = True
    u_min: float = -20.0
    u_max: float = 150.0

    @property
    def n_states(self) -> int:
        return self.surrogate.n_states

    @property
    def stroke(self) -> float:
        return self.exact.static.stroke

    def delta_of_voltage(self, u_samples, psi) -> np.ndarray:
        """Periodic steady-state δ(ψ_k) [deg] for one period of voltage samples (after wiping-out:
        the output depends on this period only)."""
        u, psi = check_periodic_grid(u_samples, psi)
        if np.any(u < self.u_min - 1e-9) or np.any(u > self.u_max + 1e-9):
            raise ValueError(f"voltage outside [{self.u_min}, {self.u_max}] V: {u.min():.2f} to {u.max():.2f}")
        if self.dynamic:
            return self.exact.periodic_output(u)
        return self.exact.static.periodic_output(u)

    def bias_for_zero_mean(self, u_harmonic, psi) -> float:
        """DC bias u_st with zero mean δ for ``u_st + u_harmonic(ψ)`` (Eq. 8)."""
        u_h, psi = check_periodic_grid(u_harmonic, psi)
        return _bias(lambda b: float(np.mean(self.delta_of_voltage(b + u_h, psi))), u_h, self.u_min, self.u_max)

    def residual(self) -> ca.Function:
        return self.surrogate.residual_function()

    def delta(self) -> ca.Function:
        return self.surrogate.delta_function()

    def bounds(self):
        return self.surrogate.bounds(self.stroke)

    def initial_guess(self, u_samples, psi) -> np.ndarray:
        """Surrogate states (n_states, n) on the grid: z from the surrogate's hysteresis state, δ
        and δ' from the exact model."""
        from .dynamic import spectral_derivative

        d = self.delta_of_voltage(u_samples, psi)
        z = self.surrogate.hysteresis_state(np.asarray(u_samples, float))[0]
        return np.vstack([z, d, spectral_derivative(d, 1)])[: self.n_states]
