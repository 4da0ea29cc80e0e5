"""The input weight β of the placement study by a physical rule (flap paper, seed 001, Eq. 9–13).

The paper's controller is unconstrained: J = Zᵀ W_Z Z + Σ_j β_j u_jᵀu_j with W_Z = (1 − Σβ) I
(Eq. 9, 11) and the optimum of the linear model Z = Z0 + T u (Eq. 12) in closed form (Eq. 13),

    u*(β) = −(Tᵀ W_Z T + β I)⁻¹ Tᵀ W_Z Z0.

β sets how far the flaps move; the paper gives no value and reports that its optimum uses about
the complete actuator authority (Sec. VI.C).  The authority rule (ours, shipped until the reduction
rule below replaced it; :func:`smallest_beta`): the smallest β of a fixed 1-2-5 ladder for which u*(β)
keeps every flap's peak |δ(ψ)| within the authority at every design point — no hard bound is then
needed at the design points, and J*(x) has no active-set kinks.

A second rule, the one the shipped problem file uses (:func:`beta_for_reduction`): the β whose Eq. 13
optimum at the *initial* configuration leaves the fraction of the uncontrolled Jv that the paper's does.
The paper states it three times (Sec. VI.B–C), each as F_v and a reduction from the zero-flap baseline:
A F_v = 0.560 ↔ 78 %, B 0.986 ↔ 62 %, C 0.773 ↔ 70 %, so Jv*(initial)/Jv(0) = 0.22/0.560, 0.38/0.986,
0.30/0.773 = 0.393, 0.385, 0.388; with the percentages' rounding (±0.5) the three intervals overlap in
[0.384, 0.390], midpoint :data:`PAPER_INITIAL_RATIO` = 0.387.  F_v is a ratio of controlled levels, so
this rule makes our F_v(x) the same kind of quantity as the paper's.  The authority rule instead matches
the flap deflection; on our rotor (Drees inflow, linear actuator) that deflection buys a far deeper
cancellation than the paper's (measured Jv*/Jv(0) = 0.062 at β = 5e-5 against the paper's 0.387).
"""
from __future__ import annotations

from typing import Sequence

import numpy as np
from scipy.optimize import brentq

from ..control.tmatrix import grid_peak, optimal_input

__all__ = ["BETA_LADDER", "PAPER_INITIAL_RATIO", "beta_for_reduction", "eq13_input", "flap_peaks_deg",
           "remaining_fraction", "smallest_beta"]

#: Jv*(initial)/Jv(zero flap) of the paper's controller, from Sec. VI.B–C (module docstring)
PAPER_INITIAL_RATIO = 0.387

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


def remaining_fraction(T, z0, beta: float, n_flaps: int) -> float:
    """Jv*/Jv(0) = |Z0 + T u*(β)|² / |Z0|² of the Eq. 13 optimum on the linear model."""
    z0 = np.asarray(z0, float)
    z = z0 + np.asarray(T, float) @ eq13_input(T, z0, beta, n_flaps)
    return float(z @ z / (z0 @ z0))


def beta_for_reduction(T, z0, n_flaps: int, ratio: float = PAPER_INITIAL_RATIO,
                       bracket: tuple[float, float] | None = None) -> float:
    """The β whose Eq. 13 optimum leaves ``ratio`` of the uncontrolled Jv (:func:`remaining_fraction`,
    increasing in β: the effective weight β/(1 − n_flaps β) grows), by Brent's method on log β inside
    ``bracket`` (default 1e-9 … 0.9/n_flaps; Eq. 11's Σβ < 1 needs β < 1/n_flaps).

    Raises ValueError if ``ratio`` is not reached inside the bracket."""
    if not 0.0 < ratio < 1.0:
        raise ValueError(f"ratio must lie in (0, 1), got {ratio}")
    if bracket is None:
        bracket = (1e-9, 0.9 / n_flaps)
    lo, hi = (np.log10(b) for b in bracket)
    f = lambda lb: remaining_fraction(T, z0, 10.0 ** lb, n_flaps) - ratio  # noqa: E731
    flo, fhi = f(lo), f(hi)
    if flo > 0 or fhi < 0:
        raise ValueError(f"Jv*/Jv(0) spans {flo + ratio:.3g}..{fhi + ratio:.3g} for beta in "
                         f"[{bracket[0]:g}, {bracket[1]:g}]: the ratio {ratio} is not reached")
    return float(10.0 ** brentq(f, lo, hi, xtol=1e-10))
