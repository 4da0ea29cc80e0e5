"""The closed-form rigid flapping reference (tests/rotor_references.py) against textbook limits,
a numerical harmonic balance and a time-marching integration of the untruncated flap equation."""
import math

import numpy as np
import pytest
import scipy.integrate

from rotor_references import hover_flapping, rigid_flapping, rigid_thrust_coefficient

GAMMA = 6.34
XG, WG = np.polynomial.legendre.leggauss(8)
X, WX = 0.5 * (XG + 1), 0.5 * WG


def flap_moment(psi, beta, dbeta, mu, lam, th0, tw, th1c, th1s):
    """½∫ x(θU_T² − U_PU_T) dx by Gauss quadrature (the flap equation's aerodynamic moment)."""
    theta = th0 + tw * X + th1c * math.cos(psi) + th1s * math.sin(psi)
    UT = X + mu * math.sin(psi)
    UP = lam + X * dbeta + mu * beta * math.cos(psi)
    return 0.5 * np.dot(WX, X * (theta * UT**2 - UP * UT))


@pytest.mark.parametrize("theta0, lam", [(0.12, 0.05), (0.08, 0.0), (0.2, 0.07)])
def test_hover_coning_textbook(theta0, lam):
    # Johnson 1980 §5.x: β0 = (γ/8)(θ0 − 4λ/3) for ν_β = 1, no twist; divided by ν_β² with a spring
    assert rigid_flapping(0.0, lam, theta0, gamma=GAMMA).beta0 == pytest.approx(GAMMA / 8 * (theta0 - 4 * lam / 3))
    assert rigid_flapping(0.0, lam, theta0, gamma=GAMMA, nu_beta=1.15).beta0 == pytest.approx(
        GAMMA / 8 * (theta0 - 4 * lam / 3) / 1.15**2)


def test_hover_cyclic_textbook():
    # articulated (ν_β = 1) hover: the tip-path plane follows the cyclic, 90° later
    f = rigid_flapping(0.0, 0.05, 0.1, theta1c=0.02, theta1s=-0.03, gamma=GAMMA)
    assert (f.beta1c, f.beta1s) == pytest.approx((0.03, 0.02), abs=1e-15)
    # with a spring the lag is 90° − atan(p), p = 8(ν² − 1)/γ, and the response magnitude 1/√(1+p²)
    nu = 1.15
    f = rigid_flapping(0.0, 0.05, 0.1, theta1c=0.02, gamma=GAMMA, nu_beta=nu)
    p = 8 * (nu**2 - 1) / GAMMA
    assert math.hypot(f.beta1c, f.beta1s) == pytest.approx(0.02 / math.sqrt(1 + p * p))
    assert math.atan2(f.beta1s, f.beta1c) == pytest.approx(math.pi / 2 - math.atan(p))


@pytest.mark.parametrize("nu", [1.0, 1.08, 1.15])
def test_quasistatic_hover_limit_matches_general_solution(nu):
    args = (0.06, 0.15, -0.12, 0.01, -0.02)
    h, g = hover_flapping(*args, gamma=GAMMA, nu_beta=nu), rigid_flapping(0.0, *args, gamma=GAMMA, nu_beta=nu)
    assert (h.beta0, h.beta1c, h.beta1s) == pytest.approx((g.beta0, g.beta1c, g.beta1s), rel=1e-13, abs=1e-16)


@pytest.mark.parametrize("mu", [0.1, 0.25, 0.4])
def test_articulated_forward_flight_textbook(mu):
    """Johnson 1980 (hinged blade, ν_β = 1, uniform inflow, linear twist)."""
    lam, th0, tw, th1c, th1s = 0.03, 0.14, -0.1, 0.02, -0.05
    f = rigid_flapping(mu, lam, th0, tw, th1c, th1s, gamma=GAMMA)
    beta0 = GAMMA * (th0 / 8 * (1 + mu**2) + tw / 10 * (1 + 5 * mu**2 / 6) + mu * th1s / 6 - lam / 6)
    assert f.beta0 == pytest.approx(beta0, rel=1e-13)
    assert f.beta1c + th1s == pytest.approx(
        -(8 / 3 * mu * (th0 - 0.75 * lam + 0.75 * tw) + 2 * mu**2 * th1s) / (1 - mu**2 / 2), rel=1e-12)
    assert f.beta1s - th1c == pytest.approx(-4 / 3 * mu * beta0 / (1 + mu**2 / 2), rel=1e-12)


@pytest.mark.parametrize("mu, nu", [(0.0, 1.15), (0.2, 1.0), (0.35, 1.147)])
def test_closed_form_satisfies_numerical_harmonic_balance(mu, nu):
    lam, th0, tw, th1c, th1s = 0.035, 0.15, -0.14, 0.015, -0.07
    f = rigid_flapping(mu, lam, th0, tw, th1c, th1s, gamma=GAMMA, nu_beta=nu)
    psi = 2 * np.pi * np.arange(64) / 64
    b = f.beta0 + f.beta1c * np.cos(psi) + f.beta1s * np.sin(psi)
    db = -f.beta1c * np.sin(psi) + f.beta1s * np.cos(psi)
    ddb = -f.beta1c * np.cos(psi) - f.beta1s * np.sin(psi)
    M = np.array([flap_moment(p, bi, dbi, mu, lam, th0, tw, th1c, th1s) for p, bi, dbi in zip(psi, b, db)])
    r = ddb + nu**2 * b - GAMMA * M
    assert [r.mean(), 2 * np.mean(r * np.cos(psi)), 2 * np.mean(r * np.sin(psi))] == pytest.approx([0, 0, 0], abs=1e-14)


def test_closed_form_against_time_marching_of_the_flap_equation():
    """The untruncated flap equation integrated to periodic steady state (scipy): the first
    harmonics agree with the first-harmonic closed form to O(μ²) (here < 1 %)."""
    mu, lam, th0, tw, th1c, th1s, nu = 0.2, 0.03, 0.14, -0.1, 0.02, -0.06, 1.147

    def rhs(psi, y):
        return [y[1], GAMMA * flap_moment(psi, y[0], y[1], mu, lam, th0, tw, th1c, th1s) - nu**2 * y[0]]

    sol = scipy.integrate.solve_ivp(rhs, (0, 24 * np.pi), [0.0, 0.0], rtol=1e-10, atol=1e-12, dense_output=True)
    psi = np.linspace(22 * np.pi, 24 * np.pi, 257)[:-1]
    b = sol.sol(psi)[0]
    f = rigid_flapping(mu, lam, th0, tw, th1c, th1s, gamma=GAMMA, nu_beta=nu)
    cyc = np.array([2 * np.mean(b * np.cos(psi)), 2 * np.mean(b * np.sin(psi))])
    assert b.mean() == pytest.approx(f.beta0, rel=0.01)
    assert np.linalg.norm(cyc - [f.beta1c, f.beta1s]) < 0.01 * math.hypot(f.beta1c, f.beta1s)
    assert np.linalg.norm(sol.sol(psi[0])[:] - sol.sol(psi[0] - 2 * np.pi)[:]) < 1e-8   # periodic


def test_thrust_coefficient_against_quadrature():
    mu, lam, th0, tw, th1s, sigma, a = 0.3, 0.04, 0.13, -0.12, -0.06, 0.1, 5.73
    integrand = lambda x, p: ((x + mu * math.sin(p)) ** 2 * (th0 + tw * x + th1s * math.sin(p))  # noqa: E731
                              - lam * (x + mu * math.sin(p)))
    ct = sigma * a / 2 * scipy.integrate.dblquad(integrand, 0, 2 * math.pi, 0, 1)[0] / (2 * math.pi)
    assert rigid_thrust_coefficient(mu, lam, th0, tw, th1s, sigma=sigma, a=a) == pytest.approx(ct, rel=1e-10)
