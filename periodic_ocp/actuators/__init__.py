"""Actuators between the piezo-stack voltage u(ψ) and the flap angle δ(ψ) (flap paper Sec. II).

Models
------
* :class:`PreisachModel` — classical Preisach model (Eq. 1) on a discretised plane, Everett output.
* :class:`DynamicPreisach` — the dynamic extension (Eq. 2–4), periodic output by a linear solve.
* :class:`BoucWenSurrogate` — smooth model (3 periodic states) for the collocation NLP.
* :class:`LinearActuator` — no hysteresis, δ = gain·(u − u_bias).

The interface the flap rotor calls (``act = build_actuator("problems/data/actuator_apa.toml",
kind)``, kind ∈ {"linear", "preisach", "preisach_dynamic"}; the identification runs once per file):

* exact, numpy: ``act.delta_of_voltage(u_samples, psi) -> δ`` [deg] — periodic steady state on a
  uniform grid ψ_k = ψ_0 + 2πk/n over one revolution (after wiping-out, only this period matters);
  ``act.bias_for_zero_mean(u_harmonic, psi) -> u_st`` [V], the Eq. 8 DC bias for a zero steady
  flap angle; ``act.u_min, act.u_max`` = −20, 150 V (Sec. VI.C).
* surrogate, CasADi: ``act.n_states`` (3 dynamic, 1 static, 0 linear) extra periodic states h;
  ``act.residual()`` — SX Function ``(h, hdot, u, udot) -> r`` with ``r = 0`` along the orbit, all
  derivatives with respect to ψ (so the voltage derivative u' must be supplied, e.g. from the
  harmonic coefficients); ``act.delta()`` — SX Function ``(h, u) -> δ``; ``act.bounds()`` — (lower,
  upper) box bounds on h; ``act.initial_guess(u_samples, psi) -> h`` (n_states, n) on the grid.
* the surrogate's error against the exact model is in ``identify(...).measures`` (reported by
  ``periodic-ocp actuator``): re-evaluate every NLP answer with ``delta_of_voltage``.
"""
from .data import KINDS, ActuatorData, Identified, build_actuator, identify, load_actuator_data, sine_loop
from .dynamic import DynamicPreisach, fourier_derivative_matrix, grid_convergence, spectral_derivative
from .identify import fit_rate_measures, forc_table, loop_error, static_from_forcs
from .model import HystereticActuator, LinearActuator
from .preisach import PreisachModel, PreisachPlane, brute_force_output
from .reference import ReferenceActuator
from .surrogate import BoucWenSurrogate, fit_surrogate

__all__ = [
    "KINDS", "ActuatorData", "BoucWenSurrogate", "DynamicPreisach", "HystereticActuator", "Identified",
    "LinearActuator", "PreisachModel", "PreisachPlane", "ReferenceActuator", "brute_force_output",
    "build_actuator", "fit_rate_measures", "fit_surrogate", "forc_table", "fourier_derivative_matrix",
    "grid_convergence", "identify", "load_actuator_data", "loop_error", "sine_loop", "spectral_derivative",
    "static_from_forcs",
]
