"""Objectives declared with the rotor problem (DESIGN.md, our reading of the garbled Eq. 3.4).

An objective is part of the problem a :class:`~.coupled.CoupledRotor` declares (``objective=``), not
something a controller adds to its NLP afterwards.  Interface: ``declare(ocp, control_names)`` adds
the objective and its data to the periodic OCP at build time; ``data(...)`` gives the values of that
data for a solve (normalisations that change between rotors without a new NLP).  The trailing-edge
flap rotor's Jv + flap-power objective (second seed, Eq. 9–11) is another class with this interface.

:class:`VibrationObjective`:

    J  = Jz + Ju,   Jz = (100/6) Σ_{k∈Fx…Mz} |h_k^{N/rev}|² / |h_k,0^{N/rev}|²,   Ju = 100 uᵀ W_u u

with h_0 the N/rev hub loads of the normalising rotor (the uncontrolled baseline: Jz = 100 there) and
u the cos/sin coefficients in fractions of the nominal property.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

__all__ = ["VibrationObjective"]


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
