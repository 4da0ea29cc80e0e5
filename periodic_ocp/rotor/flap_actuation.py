"""The flap input interface: what drives δ_j(ψ) (flap paper Eq. 8; the actuator sits in between).

The rotor (:class:`~.flap_rotor.FlapRotor`) never sees a voltage or a hysteresis model.  It asks its
actuator, per flap, for the deflection and its first two ψ-derivatives as CasADi expressions of

* ``psi`` (SX scalar),
* ``coef`` — the actuator's decision variables for that flap (``n_params``; a global NLP
  parameter, e.g. the cos/sin voltage harmonics of Eq. 8), and
* ``x``, ``xd`` — the actuator's own periodic states and their ψ-derivatives (``n_states``; e.g. the
  internal states of a dynamic hysteresis surrogate), which the rotor appends to its collocation
  states and closes with the actuator's ``residual``.

An actuator object offers::

    n_params: int                   decision variables per flap
    n_states: int                   extra periodic states per flap (0 for a static map)
    harmonics: tuple                the input harmonics (reports, T-matrix labels)
    deflection(psi, coef, x, xd) -> (δ, δ', δ'', residual)   CasADi (residual: n_states rows)
    delta_samples(coef, psi) -> δ(ψ) (numpy; for dense-grid limit checks and reports; may raise
        NotImplementedError for a model with states, whose δ then comes from the solved outputs)
    limit_constraint(grid, lower, upper) -> (G, lb, ub) or None: linear limits G coef ∈ [lb, ub]
        that keep δ within [lower, upper] everywhere (None: the rotor imposes δ at the nodes)
    input_bounds() -> (lb, ub) per coefficient

optional (honoured by the rotor when present):

    zero_mean_delta: bool           add mean δ_j = 0 as an NLP constraint (Eq. 8: a DC bias among
                                    the inputs is fixed by it); dropped when the inputs are fixed
    penalty_mask: tuple             per-input multiplier of β in Eq. 9 (0: not a control effort)

:class:`~.flap_voltage.VoltageFlapActuator` is the voltage actuator (issue 9) with both.

:class:`LinearFlapActuator` is the identity "linear" actuator: the decision variables are δ's own
cos/sin harmonics (zero mean — the paper's DC bias, Eq. 8), so δ(ψ) is linear in them and the
±δ_max limit is the Bernstein-tightened sample constraint of
:class:`periodic_ocp.core.HarmonicControl`.  The hysteresis issue replaces it by a voltage→δ model
with the same attributes, without touching the rotor code.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..core import HarmonicControl
from ..core.fourier import harmonic_basis

__all__ = ["LinearFlapActuator"]


@dataclass(frozen=True)
class LinearFlapActuator:
    """δ(ψ) = Σ_n (δ_nc cos nψ + δ_ns sin nψ) [rad], n ∈ ``harmonics`` (default 2–5/rev, Eq. 8)."""

    harmonics: tuple = (2, 3, 4, 5)
    coef_bound: float = 0.5   # |coefficient| ≤ 0.5 rad: keeps IPOPT's iterates physical
    #: relative Bernstein tightening of the ±δ_max sample constraint (HarmonicControl.margin):
    #: 1e-3 (0.004° of a 4° limit) needs ~350 samples per flap at 5/rev where the core's 1e-5 needs
    #: ~3500; measured on problems/flap_control.toml: baseline 24 → 12 s, cold OCP 37 → 21 s, same Jv
    limit_margin: float = 1e-3

    def __post_init__(self):
        hs = tuple(int(n) for n in self.harmonics)
        if not hs or any(n <= 0 for n in hs) or len(set(hs)) != len(hs):
            raise ValueError(f"harmonics: distinct integers >= 1 needed (zero mean), got {list(self.harmonics)}")
        object.__setattr__(self, "harmonics", hs)

    n_states = 0

    @property
    def n_params(self) -> int:
        return 2 * len(self.harmonics)

    def deflection(self, psi, coef, x=None, xd=None):
        d = dd = ddd = 0
        for i, n in enumerate(self.harmonics):
            a, b = coef[2 * i], coef[2 * i + 1]
            c, s = ca.cos(n * psi), ca.sin(n * psi)
            d += a * c + b * s
            dd += n * (-a * s + b * c)
            ddd += -n * n * (a * c + b * s)
        return d, dd, ddd, ca.SX(0, 1)

    def delta_samples(self, coef, psi) -> np.ndarray:
        return harmonic_basis(list(self.harmonics), psi) @ np.asarray(coef, float).ravel()

    def rate_samples(self, coef, psi) -> np.ndarray:
        psi = np.asarray(psi, float)
        c = np.asarray(coef, float).ravel()
        out = np.zeros_like(psi)
        for i, n in enumerate(self.harmonics):
            out += n * (-c[2 * i] * np.sin(n * psi) + c[2 * i + 1] * np.cos(n * psi))
        return out

    def limit_constraint(self, grid, lower: float, upper: float):
        return HarmonicControl("delta", list(self.harmonics), lower, upper,
                               margin=self.limit_margin).path_constraint(grid)

    def input_bounds(self):
        b = np.full(self.n_params, self.coef_bound)
        return -b, b
