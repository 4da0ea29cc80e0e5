"""`periodic-ocp run` on the Ch. 9 isolator: summary schema, seed numbers, bad problem files."""
import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from periodic_ocp.config import load_problem

from periodic_ocp.cli import main

ROOT = Path(__file__).resolve().parent.parent
PROBLEM = ROOT / "problems" / "ch9_isolator.toml"


@pytest.fixture(scope="module")
def summary(tmp_path_factory):
    out = tmp_path_factory.mktemp("ch9")
    assert main(["run", "--out", str(out)]) == 0  # the built-in default is the Ch. 9 study
    s = json.loads((out / "summary.json").read_text())
    s["_out"] = out
    return s


def test_default_problem_is_the_ch9_file():
    from periodic_ocp.studies.isolator import DEFAULT_FILE, default_problem_dict

    # one copy of the data: the problem file is the packaged default (a link, not a copy)
    assert PROBLEM.resolve() == DEFAULT_FILE.resolve()
    assert default_problem_dict() == load_problem(PROBLEM).to_dict()


def test_summary_schema(summary):
    assert summary["kind"] == "isolator"
    cases = summary["cases"]
    assert set(load_problem(PROBLEM).to_dict()["cases"]) == set(cases)
    for name, c in cases.items():
        assert c["device"] in ("stiffness", "damper")
        assert c["method"] in ("passive", "tmatrix", "tmatrix_scaled", "ocp_harmonic", "ocp_free")
        if c["method"].startswith("ocp"):
            assert c["objective"] in ("first_harmonic", "total_force")
            assert c["solver"]["status"] == "Solve_Succeeded"
        if c["method"] in ("tmatrix", "tmatrix_scaled") or (c["method"] == "ocp_harmonic"):
            assert math.isfinite(c["u2c"]) and math.isfinite(c["u2s"])
        assert {"1", "3"} <= set(c["support_amplitude"])
        assert len(c["t"]) >= 200 and len(c["t"]) == len(c["u"]) == len(c["x"]) == len(c["Fs"])
        assert c["t"][-1] < 2 * np.pi / 2.0 and c["wall_time_s"] > 0
    for f in summary["figures"]:
        assert (summary["_out"] / f).stat().st_size > 1000


def test_seed_chapter9_numbers(summary):
    c = summary["cases"]
    # Fig. 9.6b: 41 % of Fo transmitted passively
    assert c["stiffness_passive"]["support_amplitude"]["1"] == pytest.approx(0.41, abs=0.005)
    # Fig. 9.8: scaled stiffness T-matrix input, 28 % at Ω and 10 % at 3Ω
    assert c["stiffness_tmatrix_scaled"]["support_amplitude"]["1"] == pytest.approx(0.28, abs=0.005)
    assert c["stiffness_tmatrix_scaled"]["support_amplitude"]["3"] == pytest.approx(0.10, abs=0.01)
    # §9.4.2.2 / Fig. 9.10: damper, ≈ 29 % reduction over passive
    red = 1 - c["damper_tmatrix_scaled"]["support_amplitude"]["1"] / c["damper_passive"]["support_amplitude"]["1"]
    assert red == pytest.approx(0.29, abs=0.01)
    # §9.4.2.1 / 9.4.2.2: unconstrained T-matrix inputs; the bilinear plant makes T depend on the
    # perturbation and the seed's time-domain measurement, so |u| to 3 % and the phase to 5°
    for case, seed in (("stiffness_tmatrix", (1.8186, -2.1271)), ("damper_tmatrix", (-2.4527, -2.1057))):
        u = complex(c[case]["u2c"], c[case]["u2s"])
        s = complex(*seed)
        assert abs(u) == pytest.approx(abs(s), rel=0.03)
        assert abs(np.degrees(np.angle(u / s))) < 5.0


def test_ocp_beats_scaled_tmatrix_under_the_same_limit(summary):
    c, cmp_ = summary["cases"], summary["comparison"]
    for name, rec in c.items():
        if rec["method"].startswith("ocp") and rec["limit"] is not None:
            ref = c[f"{rec['device']}_tmatrix_scaled"]
            key = "1" if rec["objective"] == "first_harmonic" else None
            if key:
                assert rec["support_amplitude"]["1"] <= ref["support_amplitude"]["1"] * (1 + 1e-6)
            else:
                assert rec["support_rms"] <= ref["support_rms"] * (1 + 1e-6)
            v = rec["verification"]
            assert v["rel_diff_harmonics"] < 0.01 and v["rel_diff_rms"] < 0.01
            assert v["max_abs_u_dense"] <= 1 + 1e-7
    # the free-form input is where the gain is
    assert cmp_["stiffness_ocp_free_first"]["first_harmonic_reduction_percent"] > 20
    assert cmp_["damper_ocp_free_first"]["first_harmonic_reduction_percent"] > 10


def _bad(tmp_path, text, capsys):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    code = main(["run", str(f), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip()
    return code, err


BASE = 'kind = "isolator"\n[cases.a]\ndevice = "stiffness"\nmethod = "passive"\n'


@pytest.mark.parametrize("text,key", [
    (BASE + "[system]\nm = -1.0\n", "system.m"),
    (BASE + "[system]\nK0 = \"one\"\n", "system.K0"),
    (BASE + "[system]\nmass = 1.0\n", "system.mass"),
    (BASE + "[grid]\ndegree = 2.5\n", "grid.degree"),
    (BASE.replace('"passive"', '"magic"'), "cases.a.method"),
    (BASE + "[cases.b]\ndevice = \"stiffness\"\nmethod = \"ocp_free\"\nlimit = 1.5\n", "cases.b.limit"),
    (BASE + "[cases.b]\ndevice = \"stiffness\"\nmethod = \"ocp_free\"\nunconstrained = true\n", "cases.b.unconstrained"),
    (BASE.replace('kind = "isolator"', 'kind = "nonsense"'), "kind"),
    ("kind = 'isolator'\n", "cases"),
    ("kind = 'isolator\n", "invalid TOML"),
])
def test_bad_problem_files_give_one_line_and_exit_2(tmp_path, capsys, text, key):
    code, err = _bad(tmp_path, text, capsys)
    assert code == 2
    assert "\n" not in err and key in err and "Traceback" not in err


def test_missing_file(tmp_path, capsys):
    assert main(["run", str(tmp_path / "nope.toml")]) == 2
    assert "file not found" in capsys.readouterr().err


def test_include_merges_shared_data_and_file_overrides(tmp_path):
    from periodic_ocp.config import ConfigError, load_problem

    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "sys.toml").write_text("[system]\nm = 2.0\nC0 = 0.5\n")
    (tmp_path / "p.toml").write_text('include = ["data/sys.toml"]\nkind = "isolator"\n[system]\nC0 = 0.3\n')
    t = load_problem(tmp_path / "p.toml")
    s = t.table("system")
    assert s.float("m") == 2.0 and s.float("C0") == 0.3
    (tmp_path / "q.toml").write_text('include = "data/none.toml"\n')
    with pytest.raises(ConfigError, match="none.toml: file not found"):
        load_problem(tmp_path / "q.toml")
