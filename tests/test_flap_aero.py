"""Flap aerodynamics (rotor.flap_aero) against independent references.

* steady lift, moment and hinge moment per radian: a numerical Glauert thin-airfoil integration
  (Fourier coefficients of the camber slope by Gauss quadrature, hinge moment by integrating the
  series pressure over the flap), to 1e-3 for c_f/c = 0.1, 0.2, 0.3;
* the unsteady (indicial-state) lift and hinge moment: time marching of the lag states under a
  harmonic flap motion against Theodorsen's closed form with C(k) from scipy's Hankel functions,
  k = 0.05 … 0.5.
"""
import math

import numpy as np
import pytest
from numpy.polynomial.legendre import leggauss
from scipy.integrate import solve_ivp

from periodic_ocp.rotor.flap_aero import IndicialLag, quasi_steady, t_functions, theodorsen_C


def glauert(E: float, N: int = 1500):
    """Thin-airfoil theory by Glauert's series, numerically: (C_l, C_m,c/4, C_H on ½ρV²c²) per rad."""
    th_h = math.acos(2 * E - 1)            # hinge at x/c = 1 − E, x/c = (1 − cos θ)/2
    g, w = leggauss(2 * N)
    t = th_h + (math.pi - th_h) * (g + 1) / 2
    w = w * (math.pi - th_h) / 2
    slope = -1.0                            # dz/dx = −δ on the flap (TE down), 0 ahead of it
    A0 = -slope * w.sum() / math.pi
    n = np.arange(1, N + 1)
    An = (2 / math.pi) * (np.cos(np.outer(n, t)) @ (slope * w))
    cl = math.pi * (2 * A0 + An[0])
    cm = math.pi / 4 * (An[1] - An[0])
    dcp = 4 * (A0 * (1 + np.cos(t)) / np.sin(t) + np.sin(np.outer(t, n)) @ An)
    ch = -np.sum(w * dcp * (math.cos(th_h) - np.cos(t)) / 2 * np.sin(t) / 2)
    return cl, cm, ch


@pytest.mark.parametrize("E", [0.1, 0.2, 0.3])
def test_quasi_steady_matches_glauert(E):
    q = quasi_steady(E)
    cl, cm, ch = glauert(E)
    assert q.cl[0] == pytest.approx(cl, abs=1e-3)
    assert q.cm[0] == pytest.approx(cm, abs=1e-3)
    assert q.ch[0] / E**2 == pytest.approx(ch / E**2, abs=1e-3)   # on ½ρV²c_f²


def test_t_functions_reject_bad_chord():
    with pytest.raises(ValueError, match="cf/c"):
        t_functions(1.0)


def _theodorsen_lift_hinge(E, k, C=None):
    """Theodorsen's flap-only C_l and C_H (on ½ρV²c, ½ρV²c²) per unit δ at reduced frequency k
    (with the lift-deficiency function ``C``, default Theodorsen's own)."""
    T = t_functions(E)
    C = theodorsen_C(k) if C is None else C
    ik = 1j * k
    w = T[10] / math.pi + T[11] * ik / (2 * math.pi)
    cl = 2 * math.pi * C * w - T[4] * ik + T[1] * k**2
    ch = (-0.5 * ((T[5] - T[4] * T[10]) / math.pi - T[4] * T[11] * ik / (2 * math.pi) + T[3] * k**2 / math.pi)
          - 0.5 * T[12] * C * w)
    return cl, ch


@pytest.mark.parametrize("k", [0.05, 0.1, 0.2, 0.35, 0.5])
def test_indicial_states_reproduce_theodorsen(k):
    E = 0.2
    q = quasi_steady(E)
    lag = IndicialLag()
    # time in semichords/V (V = b = 1): δ = cos(k t)
    d = lambda t: (math.cos(k * t), -k * math.sin(k * t), -k * k * math.cos(k * t))  # noqa: E731

    def rhs(t, x):
        dd = d(t)
        wqs = q.w[0] * dd[0] + q.w[1] * dd[1]
        return lag.derivative(x[0], x[1], wqs, 1.0)

    period = 2 * math.pi / k
    n_per = 12
    ts = np.linspace((n_per - 1) * period, n_per * period, 801)[:-1]
    sol = solve_ivp(rhs, (0, n_per * period), [0.0, 0.0], t_eval=ts, rtol=1e-10, atol=1e-12)
    cl, ch = [], []
    for t, x1, x2 in zip(ts, *sol.y):
        dd = d(t)
        wqs = q.w[0] * dd[0] + q.w[1] * dd[1]
        wc = lag.output(x1, x2, wqs)
        cl.append(2 * math.pi * wc + sum(c * v for c, v in zip(q.cl_nc, dd)))
        ch.append(q.ch_w * wc + sum(c * v for c, v in zip(q.ch_nc, dd)))
    ph = np.exp(-1j * k * ts)
    cl_h, ch_h = 2 * np.mean(np.array(cl) * ph), 2 * np.mean(np.array(ch) * ph)  # complex amplitude
    # the time-marched states are Theodorsen's loads with Jones' C(k) (checks every term) …
    cl_j, ch_j = _theodorsen_lift_hinge(E, k, lag.frequency_response(k))
    assert abs(cl_h - cl_j) < 1e-4 * abs(cl_j)
    assert abs(ch_h - ch_j) < 1e-4 * abs(ch_j)
    # … and Jones' C(k) is within 0.015 of Theodorsen's for k ≤ 0.5, so the circulatory parts are too
    assert abs(lag.frequency_response(k) - theodorsen_C(k)) < 0.015
    cl_t, ch_t = _theodorsen_lift_hinge(E, k)
    w = abs(q.w[0] + 1j * k * q.w[1])
    assert abs(cl_h - cl_t) < 0.015 * 2 * math.pi * w
    assert abs(ch_h - ch_t) < 0.015 * abs(q.ch_w) * w
