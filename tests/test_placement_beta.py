"""The β rule of the placement study (studies.placement_beta) and the unbounded Eq. 9 controller.

Independent references:
* Eq. 13 in closed form against numpy's least squares of the stacked system
  [√w T; √β I] u = [−√w z0; 0] (the same minimiser, a different algorithm);
* the peak of one harmonic c cos nψ + s sin nψ is √(c² + s²) (closed form);
* the unbounded OCP's answer is a stationary point of Eq. 9 on the true plant: the Gauss–Newton step of
  Eq. 13 about it, with T identified there by central differences (a second method), is zero, and the
  closed form about zero input gives the same answer to within the plant's nonlinearity (slow).
"""
import numpy as np
import pytest

from periodic_ocp.studies.placement_beta import BETA_LADDER, eq13_input, flap_peaks_deg, smallest_beta


def test_eq13_is_the_least_squares_minimiser():
    rng = np.random.default_rng(3)
    T, z0 = rng.normal(size=(12, 16)), rng.normal(size=12)
    for beta in (1e-6, 5e-5, 1e-2):
        w = 1.0 - 2 * beta
        A = np.vstack([np.sqrt(w) * T, np.sqrt(beta) * np.eye(16)])
        b = np.concatenate([-np.sqrt(w) * z0, np.zeros(16)])
        ref = np.linalg.lstsq(A, b, rcond=None)[0]
        np.testing.assert_allclose(eq13_input(T, z0, beta, 2), ref, rtol=1e-8, atol=1e-12)


def test_peaks_of_single_harmonics_are_their_amplitudes():
    u = np.zeros(16)
    u[[2, 3]] = np.radians([3.0, 4.0])      # flap 1: 3/rev, amplitude 5 deg
    u[8 + 6] = np.radians(-1.5)             # flap 2: 5/rev cosine, 1.5 deg
    np.testing.assert_allclose(flap_peaks_deg(u, [2, 3, 4, 5], 2), [5.0, 1.5], rtol=1e-9)


def test_smallest_beta_is_the_first_rung_within_the_authority():
    # a 1/rev input per flap (cos, sin), T diagonal: u*_i(β) = −t_i z_i w/(t_i² w + β), w = 1 − 2β,
    # and a flap's peak is the hypotenuse of its two coefficients
    t, z0 = np.array([1.0, 0.5, 2.0, 1.5]), np.array([-0.1, 0.05, 0.1, 0.02])
    T = np.diag(t)

    def peak(beta):
        w = 1 - 2 * beta
        u = -t * z0 * w / (t ** 2 * w + beta)
        return np.degrees(max(np.hypot(u[0], u[1]), np.hypot(u[2], u[3])))

    ladder = [1e-3, 1e-2, 1e-1, 2e-1]
    limit = 0.5 * (peak(1e-2) + peak(1e-1))
    got = smallest_beta([(T, z0)], [1], 2, limit, ladder)
    assert got["beta"] == 1e-1
    np.testing.assert_allclose([r["max_peak_deg"] for r in got["rows"]], [peak(b) for b in ladder], rtol=1e-9)
    with pytest.raises(ValueError, match="no beta"):
        smallest_beta([(T, z0)], [1], 2, 0.01 * peak(2e-1), ladder)
    assert BETA_LADDER[0] == 1e-8 and 5e-5 in BETA_LADDER


def test_delta_bound_is_read_and_a_bad_value_names_the_key():
    from periodic_ocp.config import ConfigError
    from periodic_ocp.rotor.flap_config import delta_limit_of
    from periodic_ocp.studies.problem import RotorProblem

    p = RotorProblem.load("problems/flap_placement.toml")
    c = p.config["control"]
    assert c["delta_bound"] is False and delta_limit_of(c) is None and c["delta_limit_deg"] == 4.0
    assert delta_limit_of(p.with_overrides({"control.delta_bound": True}).config["control"]) == 4.0
    with pytest.raises(ConfigError, match="control.delta_bound"):
        p.with_overrides({"control.delta_bound": "no"})


@pytest.mark.slow
def test_unbounded_ocp_is_a_stationary_point_of_eq9():
    """delta_bound = false: no flap_limits constraint, and the OCP answer u satisfies Eq. 13 about
    itself (T identified about u by central differences): the Gauss–Newton step is ~0."""
    from periodic_ocp.control.tmatrix import identify_by_perturbation, optimal_input
    from periodic_ocp.rotor.flap_cases import build_flap_rotor
    from periodic_ocp.studies.problem import RotorProblem

    cfg = RotorProblem.load("problems/flap_placement.toml",
                            {"grid.n_elements": 12, "model.mode_set": "2F/1L/1T"}).config
    assert cfg["control"]["delta_bound"] is False
    fr = build_flap_rotor(cfg["model"], cfg["flaps"], cfg["control"], cfg["mu"])
    assert fr.delta_limit is None and "flap_limits" not in fr._limit_groups()
    r = fr.solve_ocp()
    assert r.info["status"] == "Solve_Succeeded"
    beta = fr.beta[0]
    ident = identify_by_perturbation(fr.z, r.inputs, np.radians(0.05), central=True)
    step = optimal_input(ident.T, r.Z, (1 - 2 * beta) * np.eye(12), beta * np.eye(fr.n_inputs), u0=r.inputs) - r.inputs
    assert np.linalg.norm(step) < 1e-5 * np.linalg.norm(r.inputs)          # measured 1.3e-8
    # the paper's closed form about zero input (T0 by 0.5 deg forward steps) is the same answer to
    # within the plant's nonlinearity (measured 0.21 %)
    i0 = identify_by_perturbation(fr.z, np.zeros(fr.n_inputs), np.radians(0.5))
    u13 = eq13_input(i0.T, i0.z0, beta, fr.n_flaps)
    assert np.linalg.norm(u13 - r.inputs) < 0.01 * np.linalg.norm(r.inputs)
    # the bound stays available (delta_bound = true): at half the unbounded peak it holds, and is active
    lim = 0.5 * max(r.delta_peak_deg)
    fb = build_flap_rotor(cfg["model"], cfg["flaps"], dict(cfg["control"], delta_bound=True, delta_limit_deg=lim),
                          cfg["mu"])
    np.testing.assert_allclose(max(fb.solve_ocp().delta_peak_deg), lim, rtol=2e-3)   # bound on sampled rows, peak on a fine grid


def test_beta_for_reduction_against_the_scalar_closed_form():
    # one input, one output: z* = z0 β/(w t² + β), w = 1 − nβ, so Jv*/Jv0 = r gives
    # √r (w t² + β) = β, i.e. β = √r t² / (1 − √r + n √r t²)
    from periodic_ocp.studies.placement_beta import beta_for_reduction, remaining_fraction

    for t, r, n in ((0.8, 0.387, 2), (3.0, 0.05, 2), (0.1, 0.9, 1)):
        ref = np.sqrt(r) * t ** 2 / (1 - np.sqrt(r) + n * np.sqrt(r) * t ** 2)
        got = beta_for_reduction(np.array([[t]]), np.array([0.7]), n, r)
        np.testing.assert_allclose(got, ref, rtol=1e-8)
        np.testing.assert_allclose(remaining_fraction(np.array([[t]]), np.array([0.7]), got, n), r, rtol=1e-8)
    # the seed's three statements (Sec. VI.B-C) bracket the shipped ratio
    from periodic_ocp.studies.placement_beta import PAPER_INITIAL_RATIO
    for fv, red in ((0.560, 78), (0.986, 62), (0.773, 70)):
        assert (1 - (red + 0.5) / 100) / fv <= PAPER_INITIAL_RATIO <= (1 - (red - 0.5) / 100) / fv
    with pytest.raises(ValueError, match="not reached"):
        beta_for_reduction(np.array([[1.0]]), np.array([1.0]), 2, 0.5, bracket=(1e-9, 1e-6))
    with pytest.raises(ValueError, match="ratio must"):
        beta_for_reduction(np.array([[1.0]]), np.array([1.0]), 2, 1.2)
