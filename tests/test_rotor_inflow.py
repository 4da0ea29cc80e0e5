"""Inflow models: Glauert momentum theory and Drees linear inflow against the rotor_anchors §4.5
test vectors, textbook limits, and the CasADi expressions against NumPy and finite differences."""
import math

import casadi as ca
import numpy as np
import pytest
import scipy.integrate

from periodic_ocp.rotor.inflow import (DreesInflow, UniformInflow, drees_coefficients, free_stream,
                                       inflow_model, momentum_inflow, wake_skew_angle)

# rotor_anchors §4.5: (μ, λ) → Drees k_x (both forms), k_y, wake skew χ in degrees
DREES_VECTORS = [(0.1, 0.04, 68.199, 0.87686, -0.2), (0.2, 0.03, 81.469, 1.05118, -0.4),
                 (0.3, 0.03, 84.289, 0.98957, -0.6), (0.4, 0.04, 84.289, 0.82073, -0.8)]
# rotor_anchors §4.5: Glauert, C_T = 0.0049, disk tilted 3° forward; μ there is the in-plane μ
# (λ = μ tan α + λ_i), i.e. μ cos α_s here.  (μ_x, λ, λ_i or None)
GLAUERT_VECTORS = [(0.0, 0.049497, None), (0.1, 0.028785, 0.023544), (0.2, 0.022654, 0.012172),
                   (0.3, 0.023863, 0.008141)]


@pytest.mark.parametrize("mu, lam, chi_deg, kx, ky", DREES_VECTORS)
def test_drees_coefficients_match_anchor_vectors(mu, lam, chi_deg, kx, ky):
    k_x, k_y = drees_coefficients(mu, lam)
    assert k_x == pytest.approx(kx, abs=6e-6)
    assert k_y == pytest.approx(ky, abs=1e-12)
    assert math.degrees(wake_skew_angle(mu, lam)) == pytest.approx(chi_deg, abs=6e-4)
    # the textbook form (4/3)(1 − cos χ − 1.8μ²)/sin χ (Leishman 2006; Johnson 1980)
    chi = math.atan(mu / lam)
    assert k_x == pytest.approx(4 / 3 * (1 - math.cos(chi) - 1.8 * mu**2) / math.sin(chi), rel=1e-12)


def test_drees_hover_limit_is_uniform():
    k_x, k_y = drees_coefficients(0.0, 0.05)
    assert k_x == 0.0 and k_y == 0.0
    # smooth through μ → 0: k_x ≈ (4/3) μ (1/(2λ) − 1.8λ) to first order in μ
    k_x, _ = drees_coefficients(1e-6, 0.05)
    assert k_x == pytest.approx(4 / 3 * 1e-6 * (1 / 0.1 - 1.8 * 0.05), rel=1e-9)


@pytest.mark.parametrize("mu_x, lam, lam_i", GLAUERT_VECTORS)
def test_momentum_inflow_matches_anchor_vectors(mu_x, lam, lam_i):
    a = math.radians(3.0)
    got = momentum_inflow(0.0049, mu_x / math.cos(a), a)
    assert got == pytest.approx(lam, abs=6e-7)
    if lam_i is not None:
        assert got - mu_x * math.tan(a) == pytest.approx(lam_i, abs=6e-7)


def test_momentum_inflow_limits():
    # hover: λ = √(C_T/2); axial climb: λ_i = −λ_c/2 + √(λ_c²/4 + C_T/2)
    assert momentum_inflow(0.008, 0.0) == pytest.approx(math.sqrt(0.004), rel=1e-14)
    lam_c = 0.03
    lam = momentum_inflow(0.008, lam_c, math.pi / 2)  # μ sin(90°) = climb ratio
    assert lam - lam_c == pytest.approx(-lam_c / 2 + math.sqrt(lam_c**2 / 4 + 0.004), rel=1e-12)
    # Glauert high-speed limit λ_i → C_T/(2μ)
    lam = momentum_inflow(0.007, 2.0, 0.0)
    assert lam == pytest.approx(0.007 / 4.0, rel=1e-5)
    assert momentum_inflow(0.0, 0.3, 0.1) == pytest.approx(0.3 * math.sin(0.1))
    # arrays broadcast; the residual vanishes
    mus = np.linspace(0.0, 0.4, 5)
    lam = momentum_inflow(0.007, mus, 0.05)
    mux, lam_inf = mus * np.cos(0.05), mus * np.sin(0.05)
    assert np.allclose(lam - lam_inf - 0.007 / (2 * np.sqrt(mux**2 + lam**2)), 0, atol=1e-15)


@pytest.mark.parametrize("args, fragment", [((-0.001, 0.2, 0.0), "C_T must be >= 0"),
                                            ((0.005, -0.1, 0.0), "mu must be >= 0"),
                                            ((0.005, float("nan"), 0.0), "finite"),
                                            ((0.005, 0.1, -math.pi / 2), "axial descent")])
def test_momentum_inflow_rejects_bad_input(args, fragment):
    with pytest.raises(ValueError, match=fragment):
        momentum_inflow(*args)


def test_free_stream_components():
    mu_x, lam_inf = free_stream(0.3, math.radians(5))
    assert (mu_x, lam_inf) == pytest.approx((0.3 * math.cos(math.radians(5)), 0.3 * math.sin(math.radians(5))))


@pytest.mark.parametrize("model", [UniformInflow(), DreesInflow()])
def test_initial_guess_satisfies_residual(model):
    C_T, mu, a = 0.0071, 0.3, math.radians(4)
    z = model.initial_guess(C_T, mu, a)
    assert model.n_states == len(z) == len(model.state_names) == 1
    r = model.residuals(z, C_T, mu, a)
    assert len(r) == model.n_states and abs(float(r[0])) < 1e-15
    assert model.mean_inflow(z, mu, a) == pytest.approx(momentum_inflow(C_T, mu, a), rel=1e-14)


def test_drees_local_inflow_distribution():
    model = DreesInflow()
    C_T, mu, a = 0.0071, 0.3, math.radians(4)
    z = model.initial_guess(C_T, mu, a)
    lam_inf = mu * math.sin(a)
    lam0 = lam_inf + z[0]
    k_x, k_y = drees_coefficients(mu * math.cos(a), lam0)
    # the induced part only is distributed: at the centre, and ψ = 0 / 90° at the tip
    assert model.local_inflow(z, 0.0, 1.234, mu, a) == pytest.approx(lam0)
    assert model.local_inflow(z, 1.0, 0.0, mu, a) == pytest.approx(lam_inf + z[0] * (1 + k_x))
    assert model.local_inflow(z, 1.0, math.pi / 2, mu, a) == pytest.approx(lam_inf + z[0] * (1 + k_y))
    # more inflow over the tail, less on the advancing side
    assert model.local_inflow(z, 1.0, 0.0, mu, a) > model.local_inflow(z, 1.0, math.pi, mu, a)
    assert model.local_inflow(z, 1.0, math.pi / 2, mu, a) < model.local_inflow(z, 1.0, 3 * math.pi / 2, mu, a)
    # disk average (area-weighted) of the linear inflow is the mean inflow
    avg = scipy.integrate.dblquad(lambda x, p: model.local_inflow(z, x, p, mu, a) * x, 0, 2 * math.pi, 0, 1)[0] / math.pi
    assert avg == pytest.approx(lam0, rel=1e-9)
    # uniform inflow broadcasts over (x, ψ) grids
    grid = UniformInflow().local_inflow(z, np.linspace(0, 1, 4)[:, None], np.linspace(0, 6, 3), mu, a)
    assert grid.shape == (4, 3) and np.allclose(grid, lam0)


def test_casadi_expressions_match_numpy_and_finite_differences():
    model = DreesInflow()
    z, x, p, mu, a, ct = (ca.SX.sym(n) for n in ("z", "x", "p", "mu", "a", "ct"))
    lam = model.local_inflow(z, x, p, mu, a)
    res = model.residuals(z, ct, mu, a)[0]
    args = [z, x, p, mu, a, ct]
    f = ca.Function("f", args, [lam, res, ca.jacobian(ca.vertcat(lam, res), ca.vertcat(*args))])
    v = np.array([0.012, 0.8, 0.7, 0.3, 0.07, 0.0071])

    def num(v):
        return np.array([model.local_inflow(np.array([v[0]]), v[1], v[2], v[3], v[4]),
                         model.residuals(np.array([v[0]]), v[5], v[3], v[4])[0]])

    lam_c, res_c, J = f(*v)
    assert float(lam_c) == pytest.approx(num(v)[0], rel=1e-14)
    assert float(res_c) == pytest.approx(num(v)[1], abs=1e-16)
    h = 1e-6
    J_fd = np.column_stack([(num(v + h * e) - num(v - h * e)) / (2 * h) for e in np.eye(len(v))])
    assert np.allclose(np.array(J), J_fd, rtol=1e-6, atol=1e-9)


def test_inflow_model_by_name():
    assert isinstance(inflow_model("drees"), DreesInflow)
    assert type(inflow_model("uniform")) is UniformInflow
    with pytest.raises(ValueError, match="unknown inflow model 'wake'"):
        inflow_model("wake")
