"""The isolator NLP shared by devices and objectives (one build, many solves) against the per-case NLP,
the exact monodromy orbit of its answer, and the verification's scalar u(t) against the control's basis."""
import numpy as np
import pytest

from periodic_ocp.core import CollocationGrid, FreeControl, HarmonicControl, IpoptOptions
from periodic_ocp.isolator import TABLE_9_1, SharedIsolatorOCP, build_isolator_ocp, periodic_steady_state
from periodic_ocp.studies.isolator import input_function

P = TABLE_9_1
OPTS = IpoptOptions(tol=1e-10, extra={"mumps_pivot_order": 0})


def test_shared_nlp_matches_the_per_case_nlp_and_the_exact_orbit():
    grid = CollocationGrid(30, 3, "legendre", P.period)
    shared = SharedIsolatorOCP(P, grid, HarmonicControl("u", [2], -1, 1, coef_bound=50.0))
    for device, objective in (("damper", "first_harmonic"), ("stiffness", "total_force"), ("damper", "total_force")):
        p = P.with_device(device)
        own = build_isolator_ocp(p, grid, HarmonicControl("u", [2], -1, 1, coef_bound=50.0), objective).solve(options=OPTS)
        got = shared.solve(device, objective, options=OPTS)
        # a second NLP (the device and objective as constants, built for this case)
        assert got.objective == pytest.approx(own.objective, rel=1e-8)
        np.testing.assert_allclose(got.controls["u"], own.controls["u"], rtol=1e-6, atol=1e-8)
        # an independent method: the exact periodic orbit of the optimal u(t) by monodromy
        u = got.controls["u"]
        exact = periodic_steady_state(p, input_function(shared.control, u, p.period)).support_harmonics([0, 1])
        np.testing.assert_allclose(got.coef["Fs"][0][:3], exact, rtol=1e-6, atol=1e-8)


def test_zero_mean_row_is_switched_per_solve():
    grid = CollocationGrid(20, 3, "legendre", P.period)
    shared = SharedIsolatorOCP(P, grid, FreeControl("u", -1, 1, degree=1), zero_mean=True)
    free = shared.solve("stiffness", options=OPTS)
    held = shared.solve("stiffness", zero_mean=True, options=OPTS)
    assert abs(np.mean(held.controls["u"])) < 1e-9
    assert abs(np.mean(free.controls["u"])) > 1e-3       # without the row the mean shifts (softer spring)
    assert free.objective < held.objective                # fewer constraints, lower optimum
    with pytest.raises(ValueError, match="zero_mean"):
        SharedIsolatorOCP(P, grid, FreeControl("u", -1, 1)).solve("stiffness", zero_mean=True)


@pytest.mark.parametrize("ctrl", [FreeControl("u", degree=1), FreeControl("u", degree=0),
                                  HarmonicControl("u", [0, 2, 3])], ids=["linear", "constant", "harmonic"])
def test_scalar_input_function_equals_the_basis(ctrl):
    grid = CollocationGrid(12, 3, "legendre", P.period)
    if isinstance(ctrl, FreeControl):
        ctrl.bind(grid)
    rng = np.random.default_rng(1)
    coef = rng.normal(size=ctrl.n_params)
    t = np.concatenate([rng.uniform(0, P.period, 200), grid.t_start, [P.period]])
    f = input_function(ctrl, coef, P.period)
    np.testing.assert_allclose([f(s) for s in t], ctrl.evaluate(coef, t, P.period), rtol=0, atol=1e-14)
