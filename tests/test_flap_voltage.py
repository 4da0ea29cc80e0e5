"""The voltage-driven flap (rotor.flap_voltage, issue 9 items 5–6) on a small model (2F/1L/1T, 8
Legendre elements, quasi-steady flap aerodynamics).

Fast, with the hysteresis-free actuator δ = k (u − u₀) built directly: its Eq. 8 bias is u₀ in closed
form; the OCP (δ from the actuator inside the NLP) and its re-evaluation through the exact-actuator
path (δ samples → harmonics → deflection-input rotor, a second code path) agree; the OCP's J (Eq. 9)
is at or below the T-matrix controller's; the voltage stays in [−20, 150] V on a dense grid.
Slow: the same with the dynamic Preisach actuator of problems/data/actuator_apa.toml through
run_cases — the OCP through the smooth surrogate, re-evaluated with the exact model, at or below the
T-matrix's exact Jv.
"""
from pathlib import Path

import numpy as np
import pytest

from periodic_ocp.actuators import LinearActuator
from periodic_ocp.rotor.flap_voltage import VoltageStudy
from periodic_ocp.studies.problem import RotorProblem
from periodic_ocp.studies.runner import run_cases

ROOT = Path(__file__).resolve().parents[1]
SMALL = {"model.mode_set": "2F/1L/1T", "grid.n_elements": 8, "flaps.aerodynamics": "quasi_steady",
         "control.iterations": 2}
K, U0 = 8.0 / 170.0, 65.0     # deg/V and V: the reference actuator's stroke over its range, mid-voltage


@pytest.fixture(scope="module")
def linear_study():
    p = RotorProblem.load(ROOT / "problems" / "flap_hysteresis.toml",
                          {**SMALL, "cases": {"t": {"method": "tmatrix", "actuator": "linear"}}})
    vs = VoltageStudy(p.config, "linear", actuator=LinearActuator(K, U0))
    return vs, vs.tmatrix(), vs.ocp()


def test_linear_bias_is_closed_form_and_ocp_matches_exact_path(linear_study):
    vs, tm, oc = linear_study
    for ans in (tm, oc):
        assert [a["steady_V"] for a in ans["actuation"]] == pytest.approx([U0, U0], abs=1e-7)
        assert max(a["truncation"] for a in ans["actuation"]) < 1e-10   # δ has only 2–5/rev
    # the surrogate of a linear actuator is exact: its OCP's Jv is the exact path's
    assert oc["Jv_surrogate"] == pytest.approx(oc["exact"].Jv, rel=1e-4)
    assert oc["surrogate_steady_V"] == pytest.approx([U0, U0], abs=1e-4)


def test_linear_ocp_below_tmatrix_and_voltage_within_limits(linear_study):
    vs, tm, oc = linear_study
    b = vs.plant.rotor.baseline()
    assert tm["exact"].Jv < b.Jv
    # Eq. 9's J, which both minimise (the OCP may trade a little Jv for smaller inputs), on the exact path
    assert vs.J(oc) <= vs.J(tm) * (1 + 1e-6)
    assert oc["exact"].Jv <= tm["exact"].Jv * 1.01
    psi = np.linspace(0, 2 * np.pi, 50001)
    from periodic_ocp.core.fourier import harmonic_basis

    E = harmonic_basis([2, 3, 4, 5], psi)
    for ans in (tm, oc):
        for j, a in enumerate(ans["actuation"]):
            v = a["steady_V"] + E @ ans["harmonics_V"][8 * j:8 * (j + 1)]
            assert v.min() >= -20.0 - 1e-9 and v.max() <= 150.0 + 1e-9


@pytest.mark.slow
def test_dynamic_preisach_ocp_reevaluated_exactly_below_tmatrix(tmp_path):
    cases = {f"{m}_dyn": {"method": m, "actuator": "preisach_dynamic"} for m in ("tmatrix", "ocp")}
    p = RotorProblem.load(ROOT / "problems" / "flap_hysteresis.toml", {**SMALL, "cases": cases})
    recs = run_cases(p, out=tmp_path, log=lambda m: None, errors="raise")
    tm, oc = recs["tmatrix_dyn"], recs["ocp_dyn"]
    assert tm.Jv < tm.Jv_baseline
    assert oc.Jv <= tm.Jv                      # both the exact dynamic Preisach model's
    assert oc.Jv_surrogate is not None and oc.actuator == "preisach_dynamic"
    for rec in (tm, oc):
        assert rec.verification["voltage_excess_V"] == 0.0
        for v in rec.voltage:
            assert -20.0 <= v["min_V"] and v["max_V"] <= 150.0


def test_tmatrix_control_scales_every_iterate_the_plant_sees():
    """scale_iterates: a plant that refuses inputs beyond its limit only ever sees scaled iterates; on a
    linear plant with the optimum inside the limit the answer is the closed-form least-squares one."""
    from periodic_ocp.control.tmatrix import tmatrix_control

    rng = np.random.default_rng(0)
    T, z0 = rng.normal(size=(6, 4)), rng.normal(size=6)
    u_star = np.linalg.lstsq(T, -z0, rcond=None)[0]
    lim = 0.5 * np.abs(u_star).max()

    def plant(u):
        assert np.abs(u).max() <= lim * (1 + 1e-12) or np.allclose(u, 0) or np.count_nonzero(u) == 1
        return z0 + T @ u

    def scale(u):
        s = min(1.0, lim / np.abs(u).max())
        return u * s, s

    r = tmatrix_control(plant, np.zeros(4), 1e-3, scale=scale, iterations=3, relinearise=False, scale_iterates=True)
    assert all(np.abs(h).max() <= lim * (1 + 1e-12) for h in r.history[:-1])
    assert np.abs(r.u).max() == pytest.approx(lim)
    big = tmatrix_control(lambda u: z0 + T @ u, np.zeros(4), 1e-3, iterations=2, relinearise=False,
                          scale=lambda u: (u, 1.0), scale_iterates=True)
    assert np.allclose(big.u, u_star, rtol=1e-8, atol=1e-10)


@pytest.mark.parametrize("changes, key", [
    ({"cases": {"a": {"method": "ocp", "actuator": "piezo"}}}, "cases.a.actuator"),
    ({"cases": {"a": {"method": "ocp_free", "actuator": "linear"}}}, "cases.a.method"),
    ({"actuator.data": "no_such_actuator.toml"}, "actuator.data"),
    ({"actuator.perturbation_V": -1.0}, "actuator.perturbation_V"),
])
def test_bad_actuator_input_names_the_key(changes, key):
    from periodic_ocp.config import ConfigError

    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        RotorProblem.load(ROOT / "problems" / "flap_hysteresis.toml", changes)
