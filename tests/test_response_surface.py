"""Response surfaces, CCD, Pareto filter and the placement rule, against independent references.

References: closed forms (exact quadratic recovery, stationary point −H⁻¹b, box minimum on an edge,
the centre leverage of the rotatable CCD derived by hand), brute-force dominance, and the published
numbers of seed 001 (Eq. 17, Tables 2–4, Sec. VI.A–C), transcribed in
``problems/data/flap_placement_paper.toml``.  Rounding tolerances are stated where they are used:
printed coefficients carry ±5e-5, table values ±5e-5, text values ±5e-4 (three decimals).
"""
from __future__ import annotations

import itertools
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from periodic_ocp.core.response_surface import (
    KNEE_RULE, MoveLimits, QuadraticSurface, analyse_placement, central_composite, classify_hessian,
    coefficient_names, design_grid, dominated_by, finite_difference_hessian,
    fit_quadratic, minimize_in_region, pareto_mask, prediction_variance, quadratic_basis,
    rotatable_alpha)
from periodic_ocp.core.epsilon_front import epsilon_constraint_front, surface_epsilon_solver, swept_front

PAPER = tomllib.loads((Path(__file__).parents[1] / "problems/data/flap_placement_paper.toml").read_text())
SQRT2 = math.sqrt(2.0)
COEF_ROUND = 5e-5  # Eq. 17 prints four decimals
TABLE_ROUND = 5e-5  # Tables 3-4 print four decimals


def paper_limits(alpha=SQRT2) -> MoveLimits:
    m = PAPER["move_limits"]
    return MoveLimits(tuple(m["lower"]), tuple(m["upper"]), alpha)


def eq17(name) -> QuadraticSurface:
    return QuadraticSurface.from_dict(PAPER["eq17"][name])


def rounding_envelope(X) -> np.ndarray:
    """Half-width of f(X) over all coefficient vectors within ±COEF_ROUND of the printed ones
    (f is linear in the coefficients, so the bound is exact)."""
    return COEF_ROUND * np.abs(quadratic_basis(X)).sum(axis=1)


# -- design variables and the design ---------------------------------------------------------------
def test_scaling_reproduces_table2_table3_and_text_stations():
    lim = paper_limits(1.414)
    np.testing.assert_allclose(lim.to_physical([[-1.414, -1.414], [0, 0], [1.414, 1.414]]),
                               [[0.59, 0.77], [0.65, 0.83], [0.71, 0.89]], atol=1e-12)  # Table 2
    t3 = PAPER["table3"]
    st = lim.to_physical(np.column_stack([t3["x1"], t3["x2"]]))
    np.testing.assert_allclose(st, np.column_stack([t3["inboard"], t3["outboard"]]), atol=0.005)  # printed to 0.01 R
    # Sec. VI.B–C text: x printed to 0.001 (±5e-4 · 0.0424 R) and stations to 0.001 R
    for key in ("F_v", "F_p"):
        s = PAPER["stationary"][key]
        np.testing.assert_allclose(lim.to_physical(s["x"]), s["stations"], atol=5e-4 + 5e-4 * 0.043)
    c = PAPER["configurations"]["C"]
    np.testing.assert_allclose(lim.to_physical(c["x"]), c["stations"], atol=5e-4 + 5e-4 * 0.043)
    # the alternative reading, 0.04 R per unit, misses B's printed 81.5 %R
    assert abs(0.83 - 0.352 * 0.04 - 0.815) > 5e-4
    np.testing.assert_allclose(lim.to_scaled(lim.to_physical([0.3, -1.1])), [0.3, -1.1])


def test_ccd_is_tables_3_4_design():
    X = central_composite(2, 1.414, n_centre=1)
    t3 = PAPER["table3"]
    np.testing.assert_array_equal(X, np.column_stack([t3["x1"], t3["x2"]]))
    assert central_composite(3, rotatable_alpha(3), n_centre=2).shape == (2 + 6 + 8, 3)
    assert rotatable_alpha(2) == pytest.approx(SQRT2)


def test_ls_fit_recovers_a_known_quadratic_exactly_from_the_ccd():
    rng = np.random.default_rng(3)
    c = rng.normal(size=6)
    X = central_composite(2, 1.414)
    fit = fit_quadratic(X, quadratic_basis(X) @ c)
    np.testing.assert_allclose(fit.surface.coefficients, c, rtol=0, atol=1e-12)
    assert fit.r2 == pytest.approx(1.0)
    np.testing.assert_allclose(fit.residuals, 0, atol=1e-12)
    assert coefficient_names(2) == ["A0", "A1", "A2", "A11", "A12", "A22"]


def test_ccd_is_rotatable_at_sqrt2_and_not_face_centred():
    theta = np.linspace(0, 2 * np.pi, 37)
    for r in (0.5, 1.0, 1.414):
        ring = np.column_stack([r * np.cos(theta), r * np.sin(theta)])
        v = prediction_variance(central_composite(2, SQRT2), ring)
        assert np.ptp(v) <= 1e-12 * v.mean()
        v = prediction_variance(central_composite(2, 1.414), ring)  # the paper's rounded alpha
        assert np.ptp(v) <= 1e-3 * v.mean()
        v = prediction_variance(central_composite(2, 1.0), ring)  # face-centred: not rotatable
        assert np.ptp(v) >= 1e-2 * v.mean()


def test_centre_leverage_is_one_closed_form():
    """Hand derivation: with α² = 2 the constant, x1², x2² columns have moments n = 9, Σx² = 4 + 2α²
    = 8, Σx⁴ = 4 + 2α⁴ = 12, Σx1²x2² = 4 (the other columns are orthogonal to them), so
    (MᵀM)⁻¹₀₀ = (12² − 4²)/det[[9,8,8],[8,12,4],[8,4,12]] = 128/128 = 1: the centre is fitted exactly,
    which is why Tables 3–4 show 0.00 % error in row 1."""
    fit = fit_quadratic(central_composite(2, SQRT2), np.random.default_rng(0).normal(size=9))
    assert fit.leverage[0] == pytest.approx(1.0, abs=1e-12)
    assert fit.residuals[0] == pytest.approx(0.0, abs=1e-12)
    assert np.sum(fit.leverage) == pytest.approx(6.0)  # trace of the hat matrix = p


def test_stationary_point_and_verdict_closed_form():
    x_star = np.array([0.3, -0.7])
    for H, kind in (([[2.0, 0.5], [0.5, 1.0]], "minimum"), ([[-2.0, 0.5], [0.5, -1.0]], "maximum"),
                    ([[2.0, 0.5], [0.5, -1.0]], "saddle")):
        H = np.array(H)
        b = -H @ x_star                                   # ∇f = b + H x = 0 at x*
        a0 = 2.0 - b @ x_star - 0.5 * x_star @ H @ x_star  # so that f(x*) = 2
        s = QuadraticSurface([a0, b[0], b[1], H[0, 0] / 2, H[0, 1], H[1, 1] / 2]).stationary_point(1.414)
        np.testing.assert_allclose(s.x, x_star, atol=1e-12)
        assert s.value == pytest.approx(2.0)
        np.testing.assert_allclose(s.eigenvalues, np.linalg.eigvalsh(H))
        assert s.kind == kind and s.inside
    assert classify_hessian([0.0, 1.0]) == "degenerate"


def test_box_minimum_on_an_edge_closed_form():
    # f = (x1 − 0.2)² + 0.5 x1 x2 − 3 x2: on the box [−1.414, 1.414]² the minimum is on x2 = 1.414,
    # at x1 = 0.2 − 0.25·1.414 (df/dx1 = 0 there; df/dx2 = 0.5 x1 − 3 < 0 everywhere inside).
    s = QuadraticSurface([0.04, -0.4, -3.0, 1.0, 0.5, 0.0])
    x, v = minimize_in_region(s, design_grid(2, 1.414, 51), 1.414)
    np.testing.assert_allclose(x, [0.2 - 0.25 * 1.414, 1.414], atol=1e-7)
    assert v == pytest.approx(s(np.array([0.2 - 0.25 * 1.414, 1.414])), abs=1e-12)
    assert design_grid(2, 1.0, 11, "circle").shape[0] < 121


def _brute_force_nondominated(F):
    n = len(F)
    return np.array([not any(np.all(F[j] <= F[i]) and np.any(F[j] < F[i]) for j in range(n) if j != i)
                     for i in range(n)])


@pytest.mark.parametrize("m", [2, 3])
def test_pareto_filter_matches_brute_force(m):
    rng = np.random.default_rng(m)
    F = np.round(rng.random((400, m)), 2)  # rounding creates ties and exact duplicates
    F[10] = F[11]
    np.testing.assert_array_equal(pareto_mask(F), _brute_force_nondominated(F))
    G = F[:50]
    np.testing.assert_array_equal(dominated_by(F, G), [any(np.all(g <= f) and np.any(g < f) for g in G) for f in F])


def test_finite_difference_hessian_is_exact_for_a_quadratic():
    s = QuadraticSurface([1.0, 0.2, -0.3, 0.7, -0.4, -1.1])
    g, H, lam, kind = finite_difference_hessian(s, [0.1, 0.2], 0.3)
    np.testing.assert_allclose(H, s.hessian(), atol=1e-10)
    np.testing.assert_allclose(g, s.gradient([0.1, 0.2]), atol=1e-10)
    assert kind == "saddle"


def test_epsilon_constraint_driver_warm_starts_verifies_resumes_and_records():
    # min (x − 2)² s.t. x² <= ε  →  x = min(2, √ε) (closed form)
    seen, checked, lines = [], [], []

    def solve(eps, warm):
        seen.append(warm)
        if eps < 0:
            raise RuntimeError("status Infeasible_Problem_Detected after 7 iterations")
        return {"x": min(2.0, math.sqrt(eps)), "eps": eps}

    def verify(eps, res):
        checked.append(eps)
        assert res["x"] ** 2 <= eps + 1e-12
        return "ok"

    pts = epsilon_constraint_front(solve, [9.0, 4.0, 1.0, 0.25], warm_start="start", verify=verify,
                                   describe=lambda r: f"x={r['x']:.3f}", log=lines.append)
    assert [p.result["x"] for p in pts] == [2.0, 2.0, 1.0, 0.5]
    assert seen == ["start", pts[0].result, pts[1].result, pts[2].result]  # neighbour warm starts
    assert checked == [9.0, 4.0, 1.0, 0.25] and all(p.verification == "ok" for p in pts)
    assert len(lines) == 4 and "x=0.500" in lines[-1]
    seen.clear()
    again = epsilon_constraint_front(solve, [9.0, 4.0, 1.0], finished={9.0: pts[0].result},
                                     verify=verify, log=lines.append)
    assert again[0].reused and seen == [pts[0].result, again[1].result]
    with pytest.raises(RuntimeError, match="Infeasible"):
        epsilon_constraint_front(solve, [1.0, -1.0], log=lines.append)
    rec = epsilon_constraint_front(solve, [1.0, -1.0, 0.25], on_failure="record", log=lines.append)
    assert rec[1].result is None and "Infeasible" in rec[1].error
    assert seen[-1] == rec[0].result  # the point after a failure starts from the last good one


def test_bad_input_is_a_one_line_error_naming_what():
    with pytest.raises(ValueError, match=r"upper\[1\]"):
        MoveLimits((0.59, 0.89), (0.71, 0.77))
    with pytest.raises(ValueError, match="5 points cannot determine 6"):
        fit_quadratic(central_composite(2)[:5], np.ones(5))
    with pytest.raises(ValueError, match="A12 is missing"):
        QuadraticSurface.from_dict({"A0": 1, "A1": 0, "A2": 0, "A11": 0, "A13": 0, "A22": 0})
    with pytest.raises(ValueError, match="rank"):
        fit_quadratic([[0, 0], [1, 0], [2, 0], [3, 0], [4, 0], [5, 0], [6, 0]], np.arange(7.0))


# -- the paper's own surfaces (seed 001 Eq. 17, Tables 3–4, Sec. VI) --------------------------------
def test_ls_fit_of_tables_3_4_analysis_columns_gives_eq17():
    """Our least squares on the paper's nine analysis values returns the printed Eq. 17, within the
    printed rounding plus the effect of the data's four-decimal rounding (Σ|pinv| · 5e-5 per
    coefficient); the fitted errors reproduce the tables' error column and Sec. VI.A's statistics."""
    X = central_composite(2, SQRT2)
    data_tol = TABLE_ROUND * np.abs(np.linalg.pinv(quadratic_basis(X))).sum(axis=1)
    for name, table in (("F_v", "table3"), ("F_p", "table4")):
        fit = fit_quadratic(X, PAPER[table][f"{name}_analysis"])
        np.testing.assert_array_less(np.abs(fit.surface.coefficients - eq17(name).coefficients),
                                     data_tol + COEF_ROUND)
        np.testing.assert_allclose(fit.errors_percent, PAPER[table]["error_percent"], atol=0.01)
        assert fit.error_mean_percent == pytest.approx(PAPER["fit_errors"][f"{name}_mean"], abs=0.01)
        assert fit.error_std_percent == pytest.approx(PAPER["fit_errors"][f"{name}_std"], abs=0.01)
        assert np.all(np.abs(fit.errors_percent) <= 5.0)  # the paper's 0-4 % band


def test_eq17_reproduces_tables_3_4_rsm_columns():
    """Within the coefficient-rounding envelope plus the table's own rounding, at α = √2.  (With the
    printed α = 1.414 the row-3 F_v prediction, 0.73751, misses the table's 0.7372 by 1.1× that
    bound: the paper evaluated at √2.)"""
    X = central_composite(2, SQRT2)
    for name, table in (("F_v", "table3"), ("F_p", "table4")):
        err = np.abs(eq17(name)(X) - np.array(PAPER[table][f"{name}_rsm"]))
        np.testing.assert_array_less(err, rounding_envelope(X) + TABLE_ROUND)


def test_eq17_stationary_points_match_sec_vi_b():
    lim = paper_limits()
    for name in ("F_v", "F_p"):
        s, ref = eq17(name).stationary_point(lim.alpha), PAPER["stationary"][name]
        np.testing.assert_allclose(s.x, ref["x"], atol=5e-4 + 1e-3)  # print ± coefficient rounding (≤ 1e-3 by corners)
        np.testing.assert_allclose(s.eigenvalues, sorted(ref["eigenvalues"]), atol=5e-4 + 2 * COEF_ROUND)
        np.testing.assert_allclose(lim.to_physical(s.x), ref["stations"], atol=5e-4)
        assert s.kind == ref["kind"] and s.inside


def _boundary_x1_envelope(A1, A12, A11, x2):
    """Range of the edge minimiser x1 = −(A1 + A12 x2)/(2 A11) over the coefficient rounding box."""
    vals = [-(a1 + a12 * x2) / (2 * a11) for a1, a12, a11 in itertools.product(
        *[(c - COEF_ROUND, c + COEF_ROUND) for c in (A1, A12, A11)])]
    return min(vals), max(vals)


def test_eq17_configurations_a_b_c_match_sec_vi():
    """A, B, C from the grid search/Pareto rule on Eq. 17 beside Sec. VI.B–C.  Stations and objective
    values agree within the printed digits (±5e-4, plus the rounding envelope for F).  The printed
    x1 of A (−0.007) and C (−0.334) lie 3e-4 and 1.2e-3 outside the coefficient-rounding range of the
    edge minimiser (A: x1 is a near-cancelling 0.0140 − 0.0096·√2 over 0.0818): ours must lie in that
    range, the paper's within 2e-3 (= 1e-4 R) of it — the paper's own grid or unrounded coefficients."""
    lim = paper_limits()
    rsm = analyse_placement({"F_v": eq17("F_v"), "F_p": eq17("F_p")}, limits=lim, n_grid=201)
    cv = PAPER["eq17"]["F_v"]
    np.testing.assert_allclose(rsm.configurations["B"].x, PAPER["configurations"]["B"]["x"], atol=5e-4 + 1e-3)
    for label in ("A", "B", "C"):
        got, ref = rsm.configurations[label], PAPER["configurations"][label]
        np.testing.assert_allclose(got.x[1], ref["x"][1], atol=5e-4 + 5e-4)  # x2 = ±1.414 vs ±√2
        np.testing.assert_allclose(got.stations, ref["stations"], atol=5e-4 if label != "A" else 5e-3)
        env = rounding_envelope(got.x[None, :])[0]
        assert got.predicted["F_v"] == pytest.approx(ref["F_v_rsm"], abs=5e-4 + env)
        assert got.predicted["F_p"] == pytest.approx(ref["F_p_rsm"], abs=5e-4 + env)
    for label, x2 in (("A", SQRT2), ("C", -SQRT2)):
        lo, hi = _boundary_x1_envelope(cv["A1"], cv["A12"], cv["A11"], x2)
        assert lo <= rsm.configurations[label].x[0] <= hi
        assert lo - 2e-3 <= PAPER["configurations"][label]["x"][0] <= hi + 2e-3
        assert rsm.configurations[label].x[1] == pytest.approx(x2)
    # B is the F_p stationary point (interior minimum), C the end of B's branch at the front's gap
    np.testing.assert_allclose(rsm.configurations["B"].x, rsm.stationary["F_p"].x, atol=1e-6)
    assert rsm.gap.size > 100 * rsm.gap.median_step
    before = rsm.grid_values[rsm.front[rsm.gap.before]]
    assert before[0] < rsm.configurations["C"].predicted["F_v"] < before[0] + 0.01  # a jump in F_p at ~equal F_v
    assert before[1] - rsm.configurations["C"].predicted["F_p"] > 0.15


def test_the_papers_region_is_the_box_not_the_circle():
    """On the rotatable circle the trade-off rule lands at (0, −√2), F = (0.7375, 1.2485), not the
    paper's C (−0.334, −1.414), F = (0.733, 1.269), which lies outside the circle."""
    lim = paper_limits()
    circ = analyse_placement({"F_v": eq17("F_v"), "F_p": eq17("F_p")}, limits=lim, n_grid=201,
                             region="circle")
    c_ref = PAPER["configurations"]["C"]
    assert np.hypot(*c_ref["x"]) > lim.alpha
    assert abs(circ.configurations["C"].predicted["F_v"] - c_ref["F_v_rsm"]) > 3e-3


def test_analyse_placement_from_the_ccd_data_is_the_thin_caller_path():
    lim = paper_limits()
    X = central_composite(2, lim.alpha)
    rsm = analyse_placement(limits=lim, design=X, n_grid=101,
                            responses={"F_v": PAPER["table3"]["F_v_analysis"],
                                       "F_p": PAPER["table4"]["F_p_analysis"]})
    d = rsm.to_dict()
    assert set(d["rsm"]["F_v"]) >= set(coefficient_names(2)) | {"r2", "stationary"}
    assert set(d["configurations"]) == {"A", "B", "C"}
    assert set(d["configurations"]["C"]) >= {"stations", "F_v_rsm", "F_p_rsm"}
    for label in ("A", "B", "C"):  # the refit equals Eq. 17 to rounding: same configurations
        np.testing.assert_allclose(rsm.configurations[label].stations,
                                   PAPER["configurations"][label]["stations"], atol=5e-3)


def test_swept_epsilon_front_on_eq17_matches_the_grid_front():
    """ε-constraint on the paper's surfaces (SLSQP) against brute force on a 201² grid.  Swept from
    the RSM's A (down), B (up) and C (down), every point is at least as good as the grid's best
    feasible design.  Swept one way from A only, the sweep follows A's branch past the gap and the
    grid beats it — the discontinuity of Fig. 9; from B upward alone it stops at C, a local minimum
    of F_v in the box, and never reaches A's branch."""
    lim = paper_limits()
    fv, fp = eq17("F_v"), eq17("F_p")
    rsm = analyse_placement({"F_v": fv, "F_p": fp}, limits=lim, n_grid=201)
    V = rsm.grid_values
    c = rsm.configurations
    eps = np.linspace(c["B"].predicted["F_p"] + 1e-3, c["A"].predicted["F_p"], 15)
    grid_best = np.array([V[V[:, 1] <= e, 0].min() for e in eps])
    solve = surface_epsilon_solver(fv, fp, lim.alpha)
    pts = swept_front(solve, eps, objective=lambda x: float(fv(x)),
                      sweeps={"A": ("down", c["A"].x), "B": ("up", c["B"].x), "C": ("down", c["C"].x)},
                      verify=lambda e, x: float(fp(x)) <= e + 1e-8, log=lambda s: None)
    got = np.array([float(fv(p.result)) for p in pts])
    assert all(p.verification for p in pts)
    np.testing.assert_array_less(got, grid_best + 1e-9)
    assert np.max(grid_best - got) < 1e-2  # grid step 0.014 × |∇F_v| <= 0.6
    assert {p.branch for p in pts} >= {"A", "C"}
    for direction, start in (("down", c["A"].x), ("up", c["B"].x)):
        one = swept_front(solve, eps, objective=lambda x: float(fv(x)), sweeps={"x": (direction, start)},
                          log=lambda s: None)
        vals = np.array([float(fv(p.result)) if p.error is None else np.inf for p in one])
        assert np.max(vals - grid_best) > 0.05


def test_continuous_front_has_no_gap_c_and_falls_back_to_the_knee():
    """Two convex bowls with minima (0, 0) and (1, 0): the front is the segment between them, a
    continuous curve, so the paper's gap rule does not apply: C is omitted without the fallback, and
    the knee with it.  On the segment x = (t, 0): a = t², b = (1 − t)², both ranging over [0, 1], so
    the distance to the utopia point t⁴ + (1 − t)⁴ is least at t = 1/2 (closed form)."""
    lim = paper_limits()
    bowls = {"a": QuadraticSurface([0, 0, 0, 1, 0, 1]), "b": QuadraticSurface([1, -2, 0, 1, 0, 1])}
    for n in (51, 201):
        r = analyse_placement(bowls, limits=lim, n_grid=n, fallback=None)
        assert set(r.configurations) == {"A", "B"}
        k = analyse_placement(bowls, limits=lim, n_grid=n)
        h = 2 * lim.alpha / (n - 1)
        assert k.configurations["C"].rule == KNEE_RULE
        assert abs(k.configurations["C"].x[0] - 0.5) <= h and abs(k.configurations["C"].x[1]) < 1e-12
        np.testing.assert_allclose(r.configurations["B"].x, [1, 0], atol=1e-6)
        x = r.grid[r.front]
        h = 2 * lim.alpha / (n - 1)  # the grid step: the grid's nearest points to the segment's ends
        assert np.all(np.abs(x[:, 1]) < 1e-12) and np.all((x[:, 0] >= -h) & (x[:, 0] <= 1 + h))


def test_papers_final_c_is_dominated_by_its_own_ccd_point_3():
    """By the paper's aeroelastic values, C (0.773, 1.208; Sec. VI.C) is dominated by CCD point 3
    (0.7699, 1.2070; Tables 3–4) and by no other point; B (0.986, 0.982) by none."""
    G = np.column_stack([PAPER["table3"]["F_v_analysis"], PAPER["table4"]["F_p_analysis"]])
    c, b = PAPER["configurations"]["C"], PAPER["configurations"]["B"]
    assert dominated_by([[c["F_v"], c["F_p"]]], G)[0]
    assert dominated_by([[c["F_v"], c["F_p"]]], G[[0, 1, 3, 4, 5, 6, 7, 8]]).tolist() == [False]
    assert not dominated_by([[b["F_v"], b["F_p"]]], G)[0]
