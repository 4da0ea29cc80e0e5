"""The input weight β of the placement study by a physical rule (flap paper, seed 001, Eq. 9–13).

The paper's controller is unconstrained: J = Zᵀ W_Z Z + Σ_j β_j u_jᵀu_j with W_Z = (1 − Σβ) I
(Eq. 9, 11) and the optimum of the linear model Z = Z0 + T u (Eq. 12) in closed form (Eq. 13),

    u*(β) = −(Tᵀ W_Z T + β I)⁻¹ Tᵀ W_Z Z0.

β sets how far the flaps move; the paper gives no value and reports that its optimum uses about
the complete actuator authority (Sec. VI.C).  Rule (ours, stated in the problem file): the smallest β
of a fixed 1-2-5 ladder for which u*(β) keeps every flap's peak |δ(ψ)| within the authority at every
design point — no hard bound is then needed at the design points, and J*(x) has no active-set kinks.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from ..control.tmatrix import grid_peak, optimal_input

__all__ = ["BETA_LADDER", "eq13_input", "flap_peaks_deg", "smallest_beta"]

#: the β candidates of the rule: 1, 2, 5 × 10^n, 1e-8 … 5e-3 (Σβ < 1 for two flaps)
BETA_LADDER = tuple(float(f"{m}e{e}") for e in range(-8, -2) for m in (1, 2, 5))


def eq13_input(T, z0, beta: float, n_flaps: int) -> np.ndarray:
    """Eq. 13 with W_Z = (1 − n_flaps β) I (Eq. 11) and equal β_j = β: u* of the linear model."""
    T = np.asarray(T, float)
    return optimal_input(T, np.asarray(z0, float), (1.0 - n_flaps * beta) * np.eye(T.shape[0]),
                         beta * np.eye(T.shape[1]))


def flap_peaks_deg(u, harmonics: Sequence[int], n_flaps: int) -> list[float]:
    """max_ψ |δ_j(ψ)| [deg] per flap of the cos/sin inputs ``u`` (flap-major, rad)."""
    pk = grid_peak(list(harmonics), n_inputs=1)
    return [float(np.degrees(pk(c))) for c in np.asarray(u, float).reshape(n_flaps, -1)]


def smallest_beta(plants, harmonics: Sequence[int], n_flaps: int, authority_deg: float,
                  ladder: Sequence[float] = BETA_LADDER) -> dict:
    """The smallest β of ``ladder`` whose Eq. 13 input keeps every flap within ``authority_deg`` at
    every ``(T, z0)`` of ``plants``; with the table of the worst peak per β (``rows``).

    Raises ValueError if no β of the ladder does (the rule then has no answer on these points)."""
    rows = []
    for b in sorted(ladder):
        peaks = [flap_peaks_deg(eq13_input(T, z0, b, n_flaps), harmonics, n_flaps) for T, z0 in plants]
        rows.append(dict(beta=b, max_peak_deg=float(np.max(peaks)), peaks_deg=peaks))
    ok = [r for r in rows if r["max_peak_deg"] <= authority_deg]
    if not ok:
        raise ValueError(f"no beta of the ladder (up to {max(ladder):g}) keeps every flap within "
                         f"{authority_deg} deg (worst {rows[-1]['max_peak_deg']:.3f} deg)")
    return dict(beta=ok[0]["beta"], authority_deg=float(authority_deg), rows=rows)
