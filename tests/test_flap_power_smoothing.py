"""Eq. 7's positive part: the exact sampled form and the NLP's smooth max (rotor.flaps).

Independent reference: for p(ψ) = A sin ψ + c (|c| < A) the period mean of max(p, 0) in closed form,
(2A cos θ0 + c(π − 2θ0)) / 2π with θ0 = asin(−c/A).
"""
import numpy as np
import pytest

from periodic_ocp.rotor.flaps import exact_power, smooth_positive


def _closed_form(A, c):
    th = np.arcsin(-c / A)
    return (2 * A * np.cos(th) + c * (np.pi - 2 * th)) / (2 * np.pi)


@pytest.mark.parametrize("A, c", [(1.0, 0.0), (2.0, 0.7), (1.5, -0.9)])
def test_exact_eq7_and_its_smooth_max_converge_to_the_closed_form(A, c):
    psi = 2 * np.pi * np.arange(20000) / 20000
    p = A * np.sin(psi) + c
    Pf, Ppos = exact_power(-p, np.ones_like(psi))   # -Mh * ddelta = p
    assert Pf == pytest.approx(c, abs=1e-12)
    assert Ppos == pytest.approx(_closed_form(A, c), rel=1e-7)
    errs = []
    for eps in (1e-1, 1e-2, 1e-3):
        e = float(np.mean(smooth_positive(p, eps))) - _closed_form(A, c)
        assert 0.0 <= e <= eps / 2 + 1e-9          # above the exact one, by at most ε/2
        errs.append(e)
    assert errs[2] < 0.05 * errs[0]                 # and converging as ε → 0
