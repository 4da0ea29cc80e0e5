"""The discrete controllable stiffness studies (seed Ch. 6, Ch. 7, Appendix I): problem files, the
OCP against the T-matrix controller on a tiny case, and the stiffness limit on a dense grid."""
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from periodic_ocp.config import ConfigError

from periodic_ocp.studies.stiffness_driver import prepare
from periodic_ocp.studies.stiffness_report import HUB, seed_jz
from periodic_ocp.studies.stiffness_study import load_config, problem_dict, records_of, root_amplitudes

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
FILES = ["ch6_dual_spring", "ch7_single_spring", "ch7_torsion_2k", "appI_single_spring_drees"]
LABELS = {"ocp", "ocp_tm", "tm", "tm3", "ga"}
TINY = {"grid.n_elements": 12}   # coarse development grids (the files use 36 / 48 elements); at 12
SMALL = {"grid.n_elements": 24}  # the flap + lag optimum's time-marching check misses 1 % (1.0e-2)


def _sets(cfg):
    out = {}
    for c in cfg["cases"]:
        prefix, _, label = next((c.name[: len(c.name) - len(lab) - 1], "_", lab)
                                for lab in sorted(LABELS, key=len, reverse=True) if c.name.endswith("_" + lab))
        out.setdefault(prefix, {})[label] = c
    return out


@pytest.mark.parametrize("name", FILES)
def test_problem_files_parse_and_compare_like_for_like(name):
    cfg = load_config(PROBLEMS / f"{name}.toml").config
    assert {d.name for d in cfg["devices"]} == {"flap", "lag", "torsion"}
    assert all(d.kind == "stiffness" for d in cfg["devices"])
    assert cfg["limits"]["stiffness_floor"] == pytest.approx(0.05)
    sets = _sets(cfg)
    assert sets
    for prefix, cases in sets.items():
        # every method of a set sees the same inputs, weight and limits (the like-for-like comparison)
        assert set(cases) == LABELS, prefix
        specs = {c.inputs for c in cases.values()}
        assert len(specs) == 1 and len({c.Wu for c in cases.values()}) == 1, prefix
        assert not any(c.unconstrained for c in cases.values()), prefix
        assert cases["ocp_tm"].seed_with == "tmatrix_scaled" and cases["tm3"].iterations == 3
        assert cases["ocp"].verify and cases["ga"].population == 20


def test_torsion_2k_doubles_only_the_torsion_spring():
    a = {d.name: d for d in load_config(PROBLEMS / "ch7_single_spring.toml").config["devices"]}
    b = {d.name: d for d in load_config(PROBLEMS / "ch7_torsion_2k.toml").config["devices"]}
    assert b["torsion"].stiffness == pytest.approx(2 * a["torsion"].stiffness, rel=1e-12)
    for k in ("flap", "lag"):
        assert b[k].value == pytest.approx(a[k].value, rel=1e-12)


def test_with_overrides_revalidates_and_keeps_the_original():
    p = load_config(PROBLEMS / "ch6_dual_spring.toml")
    eiy = p.data["blade"]["root_element"]["EIy"]
    q = p.with_overrides({"blade.root_element.EIy": lambda v: 1.25 * v, "flight.mu": 0.25, "grid.n_elements": 12})
    assert q.data["blade"]["root_element"]["EIy"] == pytest.approx(1.25 * eiy) and q.config["mu"] == 0.25
    assert q.config["grid"].n_elements == 12 and p.config["mu"] == pytest.approx(0.30)   # the original untouched
    assert q.fingerprint != p.fingerprint and q.physics_fingerprint() != p.physics_fingerprint()
    with pytest.raises(ConfigError, match=r"flight\.mu: must be < 0\.5"):
        p.with_overrides({"flight.mu": 0.7})
    with pytest.raises(ConfigError, match=r"grid\.n_elemnts: unknown key"):
        p.with_overrides({"grid.n_elemnts": 12})
    base = dict(zip(HUB, [2.0, 1.0, 3.0, 4.0, 5.0, 6.0]))
    assert seed_jz(base, base) == pytest.approx(100.0)
    half = {k: v / 2 for k, v in base.items()}
    assert seed_jz(half, base) == pytest.approx(25.0)
    # [a0, a1, b1, a2, b2]: amplitudes √(a² + b²) per harmonic
    R = np.array([[9.0, 3.0, 4.0, 0.0, -2.0]])
    np.testing.assert_allclose(root_amplitudes(R, 2), [[5.0, 2.0]])


def test_prepare_refuses_to_mix_settings(tmp_path):
    args = SimpleNamespace(n_elements=12, generations=0)
    prepare(PROBLEMS / "ch6_dual_spring.toml", args, tmp_path)
    prepare(PROBLEMS / "ch6_dual_spring.toml", args, tmp_path)  # same settings: fine
    with pytest.raises(SystemExit, match="other settings"):
        prepare(PROBLEMS / "ch6_dual_spring.toml", SimpleNamespace(n_elements=24, generations=0), tmp_path)


def test_tiny_flap_lag_ocp_beats_scaled_tmatrix_and_resumes(tmp_path):
    # Ch. 6 blade, 2F/2L/2T, 24 elements, 2,3/rev flap + lag without input penalty: J = Jz
    inputs = {"flap": [2, 3], "lag": [2, 3]}
    cfg = load_config(PROBLEMS / "ch6_dual_spring.toml", SMALL, cases={
        "fl_ocp": dict(method="ocp", inputs=inputs), "fl_tm": dict(method="tmatrix_scaled", inputs=inputs)})
    rec = records_of(cfg, tmp_path, log=lambda m: None)
    oc, tm = rec["fl_ocp"], rec["fl_tm"]
    assert oc["solver"]["status"] == "Solve_Succeeded"
    assert oc["Jz"] <= tm["Jz"], (oc["Jz"], tm["Jz"])
    assert oc["Ju"] == 0.0 and tm["Ju"] == 0.0
    assert tm["response_solves"] >= 10          # baseline + 8 perturbations + the final evaluation
    v = oc["verification"]
    assert v["verified"] and v["resolve_rel_diff"] < 0.01 and v["shooting_rel_diff"] < 0.01
    # the records carry the same inputs on both sides: OCP cos/sin coefficients ↔ the seed form
    for i in oc["inputs"]:
        c = np.array(oc["coefficients"][i["device"]])
        k = [2, 3].index(i["harmonic"])
        assert 100 * np.hypot(c[2 * k], c[2 * k + 1]) == pytest.approx(i["amplitude_percent"])
    # a second run finds the finished cases on disk and solves nothing
    again = records_of(cfg, tmp_path, log=lambda m: None)
    assert again["fl_ocp"]["Jz"] == oc["Jz"] and again["fl_ocp"]["case_wall_time_s"] == oc["case_wall_time_s"]


def test_stiffness_floor_holds_on_a_dense_grid_when_active(tmp_path):
    # unpenalised 3,4/rev torsion device: the optimiser drives K(ψ) onto the floor 0.05 K̄
    cfg = load_config(PROBLEMS / "ch6_dual_spring.toml", TINY, cases={
        "tor_ocp": dict(method="ocp", inputs={"torsion": [3, 4]}, verify=False)})
    rec = records_of(cfg, tmp_path, log=lambda m: None)["tor_ocp"]
    c = np.array(rec["coefficients"]["torsion"])
    psi = 2 * np.pi * np.arange(200_000) / 200_000
    K = 1 + c[0] * np.cos(3 * psi) + c[1] * np.sin(3 * psi) + c[2] * np.cos(4 * psi) + c[3] * np.sin(4 * psi)
    floor, cap = cfg.config["limits"]["stiffness_floor"], cfg.config["limits"]["stiffness_cap"]
    assert K.min() < floor + 1e-3                # the limit is active: the check below is not vacuous
    assert K.min() >= floor - 1e-9
    assert K.max() <= 1 + cap + 1e-9
    assert rec["min_property_fraction"]["torsion"] == pytest.approx(K.min(), abs=1e-6)


@pytest.mark.slow
@pytest.mark.parametrize("name,prefix", [("ch6_dual_spring", "flap"), ("appI_single_spring_drees", "lag")])
def test_ocp_beats_every_controller_on_the_file_grid(tmp_path, name, prefix):
    """A full input set of a study file (its own grid, GA shortened to 3 generations): the OCP's J is
    ≤ the T-matrix's (one step and iterated) and ≤ the non-gradient search's."""
    data = problem_dict(PROBLEMS / f"{name}.toml")
    changes = {f"cases.{prefix}_ga.generations": 3}
    cfg = load_config(PROBLEMS / f"{name}.toml", changes)
    only = {c.name for c in cfg.cases if c.name.startswith(prefix + "_") and c.name[len(prefix) + 1:] in LABELS}
    assert len(only) == 5 and data["cases"]
    rec = records_of(cfg, tmp_path, only=only, log=lambda m: None)
    J = {k[len(prefix) + 1:]: r["J"] for k, r in rec.items()}
    best = min(J["ocp"], J["ocp_tm"])
    for lab in ("tm", "tm3", "ga"):
        assert best <= J[lab] * (1 + 1e-6), (lab, J)
    assert rec[f"{prefix}_ocp"]["verification"]["verified"]
