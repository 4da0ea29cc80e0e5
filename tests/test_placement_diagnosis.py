"""The response-surface diagnosis (studies.placement_diagnosis).

Independent references: an exact polynomial is reproduced to round-off by a fit of its own degree;
the hat-matrix leave-one-out errors against refitting without each point (a second method); the grid
against its closed-form size and corners; the absolute error against the hand formula.
"""
import numpy as np
import pytest

from periodic_ocp.core.response_surface import MoveLimits, central_composite, fit_quadratic
from periodic_ocp.studies.placement_diagnosis import (absolute_errors, active_limits, fit_polynomial, full_grid,
                                                      monomial_exponents, polynomial_basis,
                                                      prediction_errors_percent)

LIM = MoveLimits((0.59, 0.77), (0.71, 0.89), 2 ** 0.5)   # Table 2 move limits


def test_grid_and_monomials():
    G = full_grid(LIM, 5)
    assert G.shape == (25, 2)
    assert np.allclose(G.min(0), -2 ** 0.5) and np.allclose(G.max(0), 2 ** 0.5)
    assert len(monomial_exponents(2, 2)) == 6 and len(monomial_exponents(2, 3)) == 10   # (d+1)(d+2)/2
    with pytest.raises(ValueError, match="n must be"):
        full_grid(LIM, 1)


def test_exact_polynomials_are_reproduced_by_their_degree():
    G = full_grid(LIM, 5)
    quad = lambda x: 1.0 + 0.3 * x[:, 0] - 0.2 * x[:, 1] + 0.1 * x[:, 0] ** 2 - 0.05 * x[:, 0] * x[:, 1]  # noqa: E731
    cubic = lambda x: quad(x) + 0.04 * x[:, 1] ** 3  # noqa: E731
    f2 = fit_polynomial(G, quad(G), 2)
    assert f2["max_abs_error_percent"] < 1e-10 and f2["max_abs_loo_error_percent"] < 1e-10
    assert np.allclose(f2["coefficients"], [1.0, 0.3, -0.2, 0.1, -0.05, 0.0], atol=1e-12)  # 1, x1, x2, x1², x1x2, x2²
    f3 = fit_polynomial(G, cubic(G), 3)
    assert f3["max_abs_loo_error_percent"] < 1e-9
    assert fit_polynomial(G, cubic(G), 2)["max_abs_loo_error_percent"] > 1.0
    X = central_composite(2, LIM.alpha, 1)
    assert np.allclose(prediction_errors_percent(f3, X, cubic(X)), 0.0, atol=1e-9)


def test_leave_one_out_equals_refitting_without_the_point():
    rng = np.random.default_rng(3)
    G = full_grid(LIM, 4)
    y = 1.0 + 0.2 * G[:, 0] + 0.1 * G[:, 1] ** 2 + 0.05 * rng.standard_normal(len(G))
    f = fit_polynomial(G, y, 2)
    for i in (0, 5, 10):
        keep = np.arange(len(G)) != i
        c, *_ = np.linalg.lstsq(polynomial_basis(G[keep], 2), y[keep], rcond=None)
        pred = float((polynomial_basis(G[i:i + 1], 2) @ c)[0])
        assert f["loo_errors_percent"][i] == pytest.approx(100 * (pred - y[i]) / y[i], rel=1e-9)
    # degree 2 on the CCD agrees with the Eq. 15 fit of core.response_surface
    X = central_composite(2, LIM.alpha, 1)
    yx = 1.0 + 0.2 * X[:, 0] + 0.3 * X[:, 0] * X[:, 1] ** 2
    assert np.allclose(fit_polynomial(X, yx, 2)["errors_percent"], fit_quadratic(X, yx).errors_percent)
    assert np.isnan(fit_polynomial(X, yx, 2)["loo_errors_percent"][0])   # the centre: leverage one


def test_active_limits_and_absolute_errors():
    tags = active_limits([[3.995, 2.0], [1.0, 1.0]], 4.0)
    assert tags == [["flap1:delta"], []]
    v = active_limits([[1.0, 1.0]], None, [[[-19.5, 100.0], [0.0, 149.6]]], (-20.0, 150.0))
    assert v == [["flap1:u_min", "flap2:u_max"]]
    # 10 % of F = 2 with J_ref = 0.01 J0: 10 * 2 * 0.01 = 0.2 % of the uncontrolled J_v
    assert absolute_errors([10.0], [2.0], 0.01, [1.0]) == pytest.approx([0.2])
