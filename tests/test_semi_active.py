"""The semi-active rotor OCP against the seed's T-matrix controller on the same model (issue 5)."""
import numpy as np
import pytest

from periodic_ocp.rotor.semi_active import from_seed_form, jz_vector, seed_form
from periodic_ocp.studies.semi_active import verify



def test_seed_form_round_trip_and_convention():
    # ΔP sin(nψ + φ) = ΔP sin φ cos nψ + ΔP cos φ sin nψ
    c = from_seed_form([15.0, 40.0], [240.0, -30.0])
    psi = np.linspace(0, 2 * np.pi, 7)
    m = c[0] * np.cos(2 * psi) + c[1] * np.sin(2 * psi)
    np.testing.assert_allclose(m, 0.15 * np.sin(2 * psi + np.radians(240.0)), atol=1e-15)
    back = seed_form(c, [2, 3])
    assert back[0]["amplitude_percent"] == pytest.approx(15.0) and back[1]["amplitude_percent"] == pytest.approx(40.0)
    assert back[0]["phase_deg"] % 360 == pytest.approx(240.0) and back[1]["phase_deg"] == pytest.approx(-30.0)


def test_baseline_jz_is_100(lag_damper_rotor):
    sa = lag_damper_rotor
    assert sa.Jz(sa.baseline()) == pytest.approx(100.0, rel=1e-12)
    assert np.sum(jz_vector(sa.baseline().hub_np, sa.baseline_amp) ** 2) == pytest.approx(100.0)


def test_tmatrix_by_perturbation_matches_casadi_sensitivity(lag_damper_rotor):
    sa = lag_damper_rotor
    cr = sa.cr
    base = sa.baseline()
    # exact: implicit-function sensitivity of the lifted hub harmonics, trim and inflow re-solved
    S = cr.ocp.sensitivity(base.solution, "hub", ["lag_damper"], implicit_params=("trim", "inflow"),
                           constraints=("trim", "inflow"))  # (6, 3, 4): rows Fx..Mz, [a0, a4, b4]
    exact = sa.cr.N * S[:, 1:3, :].reshape(12, 4)
    # perturbation (central differences of trimmed response solves), as the T-matrix controller does
    d = 1e-4
    cols = []
    for e in np.eye(4):
        hp = sa.evaluate({"lag_damper": d * e}).hub_np.reshape(12)
        hm = sa.evaluate({"lag_damper": -d * e}).hub_np.reshape(12)
        cols.append((hp - hm) / (2 * d))
    fd = np.column_stack(cols)
    np.testing.assert_allclose(fd, exact, rtol=2e-4, atol=1e-5 * np.max(np.abs(exact)))


def test_ocp_beats_tmatrix_and_is_verified_independently(lag_damper_rotor):
    sa = lag_damper_rotor
    tm = sa.tmatrix(delta=0.05, scaled=True)
    oc = sa.solve_ocp()
    assert oc.Jz <= tm.Jz * (1 + 1e-6)
    assert tm.response_solves >= 5  # identification (4 inputs) + baseline + the final evaluation
    v = verify(sa, oc)
    assert v["resolve_rel_diff"] < 0.01          # re-solved with the inputs fixed, trim re-solved
    assert v["shooting_rel_diff"] < 0.01         # scipy time marching (Newton shooting)
    assert v["max_limit_violation"] <= 1e-6      # C(ψ) within ±80 % on a dense grid
    assert v["floquet_max_abs"] < 1.0            # the controlled orbit is stable
    # the scaled T-matrix input sits on the limit; the OCP's may too, but never beyond
    psi = np.linspace(0, 2 * np.pi, 20001)
    m = sa.cr.controls[0].evaluate(oc.inputs["lag_damper"], psi, 2 * np.pi)
    assert np.max(np.abs(m)) <= 0.8 + 1e-7
    # a narrower limit per solve (same NLP, warm from this optimum): held on the dense grid, active
    # (the ±80 % optimum exceeds it), and no better than the wider limit's optimum
    narrow = sa.solve_ocp(initial=oc.result.solution, warm_multipliers=True, bounds=sa.damping_bounds(0.3))
    m3 = sa.cr.controls[0].evaluate(narrow.inputs["lag_damper"], psi, 2 * np.pi)
    assert np.max(np.abs(m)) > 0.3 + 1e-3 and abs(np.max(np.abs(m3)) - 0.3) < 1e-3
    assert sa.peak_violation(narrow.inputs, bounds=sa.damping_bounds(0.3)) <= 1e-7
    assert narrow.J >= oc.J * (1 - 1e-9)


def test_nongradient_generations_on_two_processes_equal_the_same_search_here(lag_damper_rotor):
    """workers=2 (forked copies of the rotor) runs the same deferred-update search as mapping the
    generation in this process: the same best input, J and number of response solves."""
    sa = lag_damper_rotor
    kw = dict(population=4, generations=1, seed=0)
    here = sa.nongradient(workers=map, **kw)
    pool = sa.nongradient(workers=2, **kw)
    assert pool.response_solves == here.response_solves >= 2 * 4 + 1
    np.testing.assert_array_equal(sa.flat(pool.inputs), sa.flat(here.inputs))
    assert pool.J == pytest.approx(here.J, rel=1e-9)
