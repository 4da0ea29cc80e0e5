"""The controllers of control/ on plant callables, against independent answers (least squares by
numpy/scipy, closed-form scale factors, a known quadratic minimum)."""
import numpy as np
import pytest
from scipy.optimize import least_squares

from periodic_ocp.control.search import nongradient_search
from periodic_ocp.control.tmatrix import scale_to_bounds, tmatrix_control
from periodic_ocp.control.verify import verify

RNG = np.random.default_rng(3)
T = RNG.normal(size=(6, 3))
Z0 = RNG.normal(size=6)


def test_one_step_on_a_linear_plant_is_the_least_squares_input():
    r = tmatrix_control(lambda u: Z0 + T @ u, np.zeros(3), 1e-3)
    u_ls = np.linalg.lstsq(T, -Z0, rcond=None)[0]
    np.testing.assert_allclose(r.x, u_ls, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(r.z_achieved, Z0 + T @ u_ls, rtol=1e-9, atol=1e-12)
    assert r.success and r.status == 0 and r.nfev == 3 + 1 + 1 and r.scale == 1.0


def test_iterated_tmatrix_reaches_the_nonlinear_least_squares_optimum():
    def plant(u):
        return Z0 + T @ u + 0.2 * np.array([u @ u, u[0] * u[1], 0, 0, u[2] ** 2, 0])

    it = tmatrix_control(plant, np.zeros(3), 1e-6, iterations=25, central=True, verify=False)
    ref = least_squares(plant, np.zeros(3), xtol=1e-14, ftol=1e-14, gtol=1e-14)
    np.testing.assert_allclose(it.x, ref.x, atol=1e-6)
    one = tmatrix_control(plant, np.zeros(3), 1e-6, central=True, verify=False)
    assert np.sum(plant(it.x) ** 2) < np.sum(plant(one.x) ** 2)
    assert len(it.history) == 25


def test_scale_to_bounds_two_sided_and_one_sided():
    # m(ψ) = a cos ψ + b sin ψ has extremes ±√(a² + b²): bounds [-0.3, 0.5] bind on the lower side
    ev = lambda c, t: c[0] * np.cos(t) + c[1] * np.sin(t)  # noqa: E731
    u = np.array([0.6, 0.8])
    us, s = scale_to_bounds(u, [(2, ev, -0.3, 0.5)])
    assert s == pytest.approx(0.3, rel=1e-10) and np.allclose(us, 0.3 * u)
    _, s1 = scale_to_bounds(u, [(2, ev, -np.inf, 0.5)])          # one-sided: the upper bound binds
    assert s1 == pytest.approx(0.5, rel=1e-10)
    _, s2 = scale_to_bounds(0.1 * u, [(2, ev, -0.3, 0.5)])       # inside: unchanged
    assert s2 == 1.0
    with pytest.raises(ValueError, match="coefficients"):
        scale_to_bounds(np.ones(3), [(2, ev, -1, 1)])
    # through the controller: z = [1, 0] + u gives u* = [-1, 0], m = −cos ψ ∈ [−1, 1] → factor 0.3
    r = tmatrix_control(lambda x: np.array([1.0, 0.0]) + x, np.zeros(2), 1e-3,
                        scale=lambda x: scale_to_bounds(x, [(2, ev, -0.3, 0.5)]), verify=False)
    np.testing.assert_allclose(r.u_unscaled, [-1.0, 0.0], atol=1e-12)
    assert r.scale == pytest.approx(0.3, rel=1e-9) and np.allclose(r.x, [-0.3, 0.0])


def test_nongradient_search_finds_a_quadratic_minimum_and_penalises_failures():
    target = np.array([0.3, -0.2])

    def J(u):
        if u[0] > 0.9:
            raise RuntimeError("no convergence")
        return float(np.sum((u - target) ** 2))

    r = nongradient_search(J, 2, 1.0, population=20, generations=60, seed=1, failures=(RuntimeError,))
    assert r.success and r.fun < 1e-4 and np.allclose(r.x, target, atol=2e-2) and r.nfev > 0
    assert r.fun <= J(np.zeros(2))                      # never above the uncontrolled start
    clip = nongradient_search(J, 2, 1.0, population=8, generations=5, transform=lambda u: 0.5 * u)
    assert np.all(np.abs(clip.x) <= 0.5)


def test_verify_agreement_and_failure():
    z = np.array([1.0, 2.0, 4.0])
    v = verify(z, {"resolve": lambda: (z * (1 + 1e-3), {}), "shooting": lambda: (z + 0.02, {"n": 3})})
    assert v["resolve_rel_diff"] == pytest.approx(1e-3) and v["shooting_rel_diff"] == pytest.approx(0.005)
    assert v["verified"] and v["n"] == 3
    bad = verify(z, {"shooting": lambda: (None, {"shooting_error": "diverged"})})
    assert not bad["verified"] and bad["shooting_error"] == "diverged"
    assert not verify(z, {}, violation=1e-3)["verified"]


def _quadratic_failing_above(u):
    """(u − (0.3, −0.2))², failing for u₀ > 0.9 (module level: sent to worker processes)."""
    if u[0] > 0.9:
        raise RuntimeError("no convergence")
    return float(np.sum((u - np.array([0.3, -0.2])) ** 2))


def test_nongradient_search_on_a_process_pool_equals_the_same_search_in_process():
    """A generation evaluated on two processes is the same deferred-update search as the one mapped
    in this process (same seed → the same best point and count), and it finds the known minimum."""
    from concurrent.futures import ProcessPoolExecutor

    kw = dict(population=20, generations=40, seed=1, failures=(RuntimeError,))
    here = nongradient_search(_quadratic_failing_above, 2, 1.0, workers=map, **kw)
    with ProcessPoolExecutor(2) as ex:
        pool = nongradient_search(_quadratic_failing_above, 2, 1.0, workers=ex.map, **kw)
    assert pool.fun == here.fun and np.array_equal(pool.x, here.x) and pool.nfev == here.nfev
    assert pool.success and pool.fun < 1e-4 and np.allclose(pool.x, [0.3, -0.2], atol=2e-2)
    assert pool.nfev < 20 * 41  # the failures (u₀ > 0.9) are not counted
