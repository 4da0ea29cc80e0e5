"""Objectives declared with the rotor problem (DESIGN.md, our reading of the garbled Eq. 3.4).

An objective is part of the problem a :class:`~.coupled.CoupledRotor` declares (``objective=``), not
something a controller adds to its NLP afterwards.  Interface: ``declare(ocp, control_names)`` adds
the objective and its data to the periodic OCP at build time; ``data(...)`` gives the values of that
data for a solve (normalisations that change between rotors without a new NLP).  The trailing-edge
flap rotor's Jv + flap-power objective (second seed, Eq. 9–11) is another class with this interface (:class:`FlapVibrationObjective`).

:class:`VibrationObjective`:

    J  = Jz + Ju,   Jz = (100/6) Σ_{k∈Fx…Mz} |h_k^{N/rev}|² / |h_k,0^{N/rev}|²,   Ju = 100 uᵀ W_u u

with h_0 the N/rev hub loads of the normalising rotor (the uncontrolled baseline: Jz = 100 there) and
u the cos/sin coefficients in fractions of the nominal property.

:class:`FlapVibrationObjective` (flap paper Eq. 9–11):

    J = (1 − Σ_j β_j) ZᵀZ + Σ_j β_j u_jᵀu_j

with Z the 12 N/rev cos/sin hub loads (m0Ω²R², m0Ω²R³; Eq. 10) and u_j the inputs of flap j (the
global NLP parameter ``flap``, flap-major).  The NLP minimises J / Jv₀ (data ``jv_scale``, Jv₀ the
baseline's ZᵀZ) so that IPOPT's tolerances act on a number of order 1.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

__all__ = ["VibrationObjective", "FlapVibrationObjective"]


@dataclass(frozen=True)
class VibrationObjective:
    """J = Jz + Ju on the lifted N/rev hub-load harmonics ``coef["hub"]`` (rows Fx…Mz, [a0, aN, bN])."""

    Wu: tuple  # one weight per input coefficient

    def declare(self, ocp, control_names) -> None:
        ocp.add_data("jz_weight", 6, 1.0)   # (100/6) N² / |h0|² per component
        ocp.add_data("wu", len(self.Wu), np.asarray(self.Wu, float))
        names = list(control_names)

        def J(s):
            c = s.coef["hub"]
            jz = ca.dot(s.q["jz_weight"], c[:, 1] ** 2 + c[:, 2] ** 2)
            u = ca.vertcat(*[s.c[n] for n in names])
            return jz + 100.0 * ca.dot(s.q["wu"], u**2)

        ocp.set_objective(J)

    def data(self, n_blades: int, reference_amp) -> dict:
        """The solve's data: the Jz normalisation by the reference N/rev amplitudes (6,)."""
        return {"jz_weight": (100.0 / 6.0) * n_blades**2 / np.asarray(reference_amp, float) ** 2,
                "wu": np.asarray(self.Wu, float)}


@dataclass(frozen=True)
class FlapVibrationObjective:
    """J = (1 − Σβ_j) ZᵀZ + Σβ_j u_jᵀu_j (flap paper Eq. 9, W_Z = (1 − Σβ) I of Eq. 11) on the lifted
    N/rev hub harmonics ``coef["hub"]`` and the flap inputs ``p[param]`` (``n_params`` per flap)."""

    beta: tuple        # β_j, one per flap (Σβ < 1)
    n_params: int      # inputs per flap
    n_blades: int      # N: Z = N·(cos, sin) coefficients of the blade-summed hub loads
    param: str = "flap"
    #: per-flap multiplier of β on each input (default all 1; 0 leaves an input unpenalised, e.g. the
    #: DC bias of a voltage actuator, which Eq. 8 fixes)
    input_mask: tuple | None = None

    def __post_init__(self):
        b = np.asarray(self.beta, float)
        if b.ndim != 1 or b.size == 0 or np.any(b < 0) or b.sum() >= 1.0:
            raise ValueError(f"beta: one value >= 0 per flap with sum < 1, got {list(np.ravel(b))}")
        object.__setattr__(self, "beta", tuple(float(x) for x in b))

    @property
    def w_z(self) -> float:
        return 1.0 - float(sum(self.beta))

    @property
    def input_weights(self) -> np.ndarray:
        """β_j repeated over the ``n_params`` inputs of flap j (the diagonal of W_u)."""
        m = np.ones(self.n_params) if self.input_mask is None else np.asarray(self.input_mask, float)
        return np.concatenate([b * m for b in self.beta])

    def declare(self, ocp, control_names=()) -> None:
        ocp.add_data("jv_scale", 1, 1.0)
        N, wz, wu = self.n_blades, self.w_z, ca.DM(self.input_weights)

        def J(s):
            jv = N * N * ca.sumsqr(s.coef["hub"][:, 1:3])
            u = s.p[self.param]
            return s.q["jv_scale"][0] * (wz * jv + ca.dot(wu, u * u))

        ocp.set_objective(J)

    def value(self, Z, u) -> float:
        """J of a solved response (Z: the 12 N/rev cos/sin hub loads, u: the flap inputs)."""
        Z, u = np.asarray(Z, float).ravel(), np.asarray(u, float).ravel()
        return float(self.w_z * Z @ Z + np.sum(self.input_weights * u * u))

    def data(self, jv_baseline: float) -> dict:
        """The solve's data: J normalised by the baseline Jv₀."""
        return {"jv_scale": 1.0 / float(jv_baseline)}
