"""The flap-placement study on the true model (studies.flap_placement*, rotor.flaps.SpanwiseShapes).

Independent references:
* the smooth spanwise modal basis against the FE interpolation of the same modes
  (``rotor.fem.shape_matrices``) at stations off the fit nodes, and its CasADi form against numpy;
* the stations-as-variables rotor, stations held at the initial layout, against the FE-model rotor
  (same trimmed baseline Jv within the fit error);
* the optimal-value gradient from IPOPT's multipliers against central differences of re-solves (slow);
* the direct optimum against the best CCD point of the fixed-placement OCP (slow).
"""
import casadi as ca
import numpy as np
import pytest

from periodic_ocp.config import ConfigError
from periodic_ocp.rotor.fem import shape_matrices
from periodic_ocp.rotor.flaps import SpanwiseShapes
from periodic_ocp.studies.flap_placement import placement_cases, points_problem, round_stations
from periodic_ocp.studies.problem import RotorProblem

PROBLEM = "problems/flap_placement.toml"
SMALL = {"grid.n_elements": 12, "model.mode_set": "2F/1L/1T"}
BOUNDS = [(0.59, 0.71), (0.77, 0.89)]   # Table 2


@pytest.fixture(scope="module")
def small():
    return RotorProblem.load(PROBLEM, SMALL)


def test_problem_file_reads_and_rejects_bad_keys(small):
    cfg = small.config
    assert [f.station for f in cfg["flaps"]] == [0.65, 0.83]          # Table 2 initial layout
    assert cfg["placement"].limits.alpha == pytest.approx(2 ** 0.5)
    with pytest.raises(ConfigError, match="study.actuator"):       # hysteresis needs [actuator]
        small.with_overrides({"study.actuator": "hysteresis"})
    with pytest.raises(ConfigError, match="flaps.inboard.station"):
        small.with_overrides({"flaps.inboard.station": 0.66})
    with pytest.raises(ConfigError, match="study.workers"):
        small.with_overrides({"study.workers": 0})
    with pytest.raises(ConfigError, match="study.hessian_check"):  # the free wake runs the paper's CCD only
        small.with_overrides({"model.inflow": "free_wake"})


def test_placement_cases_share_one_rotor_and_fingerprint_by_stations():
    a = placement_cases([0.65, 0.83], 0.3)
    b = placement_cases([0.65, 0.8300000000001], 0.3)
    c = placement_cases([0.65, 0.84], 0.3)
    assert [x.method for x in a] == ["tmatrix", "ocp"]
    assert [x.fingerprint for x in a] == [x.fingerprint for x in b]
    assert a[0].fingerprint != c[0].fingerprint


def test_hysteresis_problem_reads_and_refuses_the_free_station_nlp():
    h = RotorProblem.load("problems/flap_placement_hysteresis.toml")
    assert h.config["study"]["actuator"] == "hysteresis" and h.config["actuator"]["perturbation_V"] == 10.0
    assert not h.config["study"]["direct"] and not h.config["study"]["epsilon_front"]
    with pytest.raises(ConfigError, match="study.direct"):
        h.with_overrides({"study.direct": True})
    a, b = placement_cases([0.65, 0.83], 0.3), placement_cases([0.65, 0.83], 0.3, "hysteresis")
    assert a[0].name != b[0].name and a[0].fingerprint != b[0].fingerprint


def test_stations_rounded_once_so_a_recomputed_point_keeps_its_fingerprint():
    # an RSM configuration recomputed on resume differs by < 1e-10; 0.7 + 5e-11 rounds to the same
    # 10-digit value only by chance, the 7-digit stations always (away from a rounding boundary)
    x = 0.64999999995
    assert round_stations([x, 0.83]) == round_stations([x + 9e-11, 0.83]) == (0.65, 0.83)
    assert placement_cases([x, 0.83], 0.3)[1].fingerprint == placement_cases([x + 9e-11, 0.83], 0.3)[1].fingerprint


def test_points_fingerprint_ignores_how_the_study_is_run(small):
    from periodic_ocp.studies.runner import case_fingerprint

    c = placement_cases([0.65, 0.83], 0.3)[1]
    other = small.with_overrides({"study.speeds": [0.2, 0.3], "study.hessian_check": False})
    assert case_fingerprint(points_problem(small), c) == case_fingerprint(points_problem(other), c)
    physics = small.with_overrides({"flight.mu": 0.25})
    assert case_fingerprint(points_problem(small), c) != case_fingerprint(points_problem(physics), c)


def _free_rotor_parts(cfg):
    from periodic_ocp.studies.flap_placement_direct import free_flap_rotor  # noqa: F401 (import check)
    from periodic_ocp.rotor.flap_cases import build_flap_rotor

    fr = build_flap_rotor(cfg["model"], cfg["flaps"], cfg["control"], cfg["mu"])
    return fr.fem.props, fr.basis.modes.shapes


def test_spanwise_shapes_follow_the_fe_interpolation(small):
    props, Phi = _free_rotor_parts(small.config)
    sh = SpanwiseShapes(props, Phi, 0.56, 0.92)
    x = np.array([0.5633, 0.6217, 0.7001, 0.7777, 0.8512, 0.9188])   # off the fit nodes
    fe = shape_matrices(props, x) @ Phi
    fit = sh.numeric(x)
    for i in SpanwiseShapes.ROWS_USED:       # w, w', v, v', phi: the rows the flap loads use
        scale = np.abs(fe[:, i, :]).max()
        assert np.abs(fit[:, i, :] - fe[:, i, :]).max() <= 2e-3 * scale, i
    xs = ca.SX.sym("x", x.size)
    rows = ca.Function("rows", [xs], sh(xs))
    got = rows(x)
    for i in range(8):
        np.testing.assert_allclose(np.array(got[i]), fit[:, i, :], rtol=1e-10, atol=1e-12)


@pytest.mark.slow
def test_free_station_rotor_at_fixed_stations_matches_fe_rotor(small):
    from periodic_ocp.rotor.flap_cases import build_flap_rotor
    from periodic_ocp.studies.flap_placement_direct import free_flap_rotor

    cfg = small.config
    fe = build_flap_rotor(cfg["model"], cfg["flaps"], cfg["control"], cfg["mu"]).baseline()
    fs = free_flap_rotor(cfg, BOUNDS).baseline()
    assert fs.Jv == pytest.approx(fe.Jv, rel=1e-4)


@pytest.mark.slow
def test_optimal_value_gradient_matches_finite_differences(small):
    from periodic_ocp.studies.flap_placement_direct import free_flap_rotor, gradient_check

    fs = free_flap_rotor(small.config, BOUNDS)
    g = gradient_check(fs, [0.65, 0.83], fs.baseline().rotor.solution, h=0.004)
    np.testing.assert_allclose(g["gradient_multiplier"], g["gradient_fd"], rtol=0.05,
                               atol=0.05 * np.max(np.abs(g["gradient_fd"])))


@pytest.mark.slow
def test_direct_optimum_not_above_the_ccd_points(small):
    """min J over the stations <= the fixed-placement OCP at every CCD point (same smooth model)."""
    from periodic_ocp.core.response_surface import central_composite
    from periodic_ocp.studies.flap_placement_direct import free_flap_rotor

    fs = free_flap_rotor(small.config, BOUNDS)
    lim = small.config["placement"].limits
    start = fs.baseline().rotor.solution
    ccd = [fs.solve_ocp(stations=s, initial=start).info["objective"]
           for s in lim.to_physical(central_composite(2, lim.alpha, 1))]
    best = int(np.argmin(ccd))
    st = lim.to_physical(central_composite(2, lim.alpha, 1))[best]
    warm = fs.solve_ocp(stations=st, initial=start).rotor.solution
    direct = fs.solve_ocp(initial=warm)
    assert direct.info["status"] == "Solve_Succeeded"
    assert direct.info["objective"] <= min(ccd) * (1 + 1e-6)
    lo, hi = np.array(BOUNDS).T
    assert np.all(np.array(direct.info["stations"]) >= lo - 1e-6)   # IPOPT relaxes bounds by ~1e-8
    assert np.all(np.array(direct.info["stations"]) <= hi + 1e-6)


class _Sol:   # stands in for core.problem.Solution: its problem object holds closures
    def __init__(self):
        self.problem, self._w = (lambda: None), np.arange(3.0)


def test_epsilon_store_resumes_a_chain(tmp_path):
    """An ε point written by one run is read back by the next with the same key (same start, same
    ε), its solution without the unpicklable problem object; another start or ε is a new point."""
    from types import SimpleNamespace

    from periodic_ocp.studies.flap_placement import EpsilonStore

    logs = []
    st = EpsilonStore(tmp_path / "epsilon", "fp", logs.append)
    k = st.key(0.8, "x:0.1,0.2")
    assert k != st.key(0.8, "x:0.1,0.3") and k != st.key(0.7, "x:0.1,0.2")
    assert st.load(k) is None
    r = SimpleNamespace(Jv=1.0, flap_power={"P_t": 2.0}, Z=np.ones(2), inputs=np.zeros(4), info={"stations": [0.6, 0.8]},
                        rotor=SimpleNamespace(solution=_Sol()))
    assert st.save(k, r).cache_key == k
    again = EpsilonStore(tmp_path / "epsilon", "fp", logs.append).load(k)
    assert again.Jv == 1.0 and again.cache_key == k and again.rotor.solution.problem is None
    np.testing.assert_array_equal(again.rotor.solution._w, np.arange(3.0))
    assert EpsilonStore(tmp_path / "epsilon", "other physics").key(0.8, "x:0.1,0.2") != k
    assert st.verified(k, lambda: {"F_v": 0.5}) == {"F_v": 0.5}
    assert st.verified(k, lambda: 1 / 0) == {"F_v": 0.5}          # read back, not recomputed
    (tmp_path / "epsilon" / f"{k}.pkl").write_bytes(b"trunc")     # an interrupted write: solve again
    assert st.load(k) is None


def test_speed_trend_ratios_and_the_papers_a_statement():
    """A, B, C over the initial layout per μ (hand ratios), A 'as the paper' when it has less
    vibration for 33–111 % more power (Sec. VI.D), a failed point never a number."""
    from periodic_ocp.studies.flap_placement import speed_trend

    def row(mu, Jv, P):
        return {"mu": mu, "ocp": {"Jv": Jv, "P_t": P}}

    rows = {"initial": [row(0.2, 2.0, 1.0), row(0.3, 2.0, 1.0)], "A": [row(0.2, 1.0, 1.5), row(0.3, 1.0, 2.5)],
            "B": [row(0.2, 2.0, 1.0), {"mu": 0.3, "ocp": {"error": "x"}}]}
    t = speed_trend(rows)
    assert t[0]["A"] == {"Jv": 0.5, "P_t": 1.5} and t[0]["A_as_paper"] is True
    assert t[1]["A_as_paper"] is False                      # +150 % power: outside 33–111 %
    assert "error" in t[1]["B"] and "Jv" not in t[1]["B"]


def test_acceptance_items_from_a_summary():
    """The issue's acceptance items, measured on a hand-made summary (numbers chosen by hand)."""
    from periodic_ocp.studies.flap_placement import acceptance

    ccd = [dict(error_percent=dict(F_v=e, F_p=-e / 2)) for e in (0.0, 4.0, -6.0)]
    s = dict(ccd=ccd, ccd_objective=[1.0, 0.8, 0.9], ccd_wall_time_s=90.0,
             configurations={"A": dict(F_J=0.85)}, direct=dict(verification=dict(F_J=0.79)),
             pareto=[dict(status="Solve_Succeeded", verification=dict(F_v=1.0), dominated_by_ccd=False)],
             pareto_below_direct=[dict(status="failed", error="x")])
    a = acceptance(s)
    assert a["rsm_max_error_percent_F_v"] == 6.0 and not a["rsm_within_band_F_v"]
    assert a["rsm_max_error_percent_F_p"] == 3.0 and a["rsm_within_band_F_p"]
    assert a["direct_le_best_ccd"] and a["direct_le_A"] and a["best_ccd_F_J"] == 0.8
    assert (a["front_points"], a["front_verified"], a["front_undominated"]) == (2, 1, 1)
    assert a["front_all_verified_undominated"] is False and a["ccd_within_time"] is True      # 90 s < 10 min


def test_coefficient_discussion_by_hand():
    # along x2 at x1 = 0: 0.1 x − 0.05 x² on ±√2 has its vertex at x = 1 (0.05) and ends at
    # −0.1√2 − 0.1 = −0.2414 and 0.1√2 − 0.1 = 0.0414: range 0.2914; along x1: 0.02 x + 0.001 x² on ±√2, 0.0566
    from periodic_ocp.studies.flap_placement_report import axis_ranges, coefficient_discussion

    c = dict(A0=1.0, A1=0.02, A2=0.1, A11=0.001, A12=0.002, A22=-0.05)   # A11's x² cancels in the x1 range
    r1, r2 = axis_ranges(c)
    assert r1 == pytest.approx(0.04 * np.sqrt(2)) and r2 == pytest.approx(0.05 + 0.1 * np.sqrt(2) + 0.1)
    paper = dict(F_v=dict(c, A1=-0.02, A12=0.01), F_p=dict(c))
    lines = coefficient_discussion(dict(F_v=c, F_p=c), paper)
    assert "4 of 5 coefficient signs agree with Eq. 17 (differ: A1)" in lines[0]
    assert "more sensitive to the outboard flap (as in the paper" in lines[1] and "concave along x2" in lines[1]
