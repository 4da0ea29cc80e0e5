"""The CLI kinds ``isolator`` and ``rotor`` run through the one runner: records in ``out/cases``, a
second run resumes (computes nothing) and writes the same summary."""
import json
from pathlib import Path

import pytest

from periodic_ocp import cli

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"

ISOLATOR = '''kind = "isolator"
[grid]
n_elements = 20
[output]
figures = false
[cases.passive]
device = "stiffness"
method = "passive"
[cases.tm]
device = "stiffness"
method = "tmatrix_scaled"
limit = 1.0
[cases.ocp]
device = "stiffness"
method = "ocp_harmonic"
harmonics = [2]
limit = 1.0
'''


def _numbers(summary: dict) -> dict:
    return {k: {q: v for q, v in rec.items() if "time" not in q} for k, rec in summary["cases"].items()}


def test_isolator_cli_runs_through_the_runner_and_resumes(tmp_path, capsys):
    f = tmp_path / "iso.toml"
    f.write_text(ISOLATOR)
    out = tmp_path / "o"
    assert cli.main(["run", str(f), "--out", str(out)]) == 0
    first = json.loads((out / "summary.json").read_text())
    assert sorted(p.stem for p in (out / "cases").glob("*.json")) == ["ocp", "passive", "tm"]
    p = first["cases"]["passive"]
    # the exact periodic orbit of the passive isolator against its closed-form transmissibility
    assert p["support_amplitude"]["1"] == pytest.approx(p["closed_form_transmissibility"], rel=1e-8)
    # the T-matrix input seeded the OCP, which does at least as well at the same limit
    assert first["cases"]["ocp"]["support_amplitude"]["1"] <= first["cases"]["tm"]["support_amplitude"]["1"] + 1e-9
    capsys.readouterr()
    assert cli.main(["run", str(f), "--out", str(out)]) == 0
    assert "3 of 3 cases already done" in capsys.readouterr().out
    assert _numbers(json.loads((out / "summary.json").read_text())) == _numbers(first)


def test_rotor_cli_runs_through_the_runner_and_resumes(tmp_path, capsys):
    f = tmp_path / "rotor.toml"
    f.write_text(f'include = ["{PROBLEMS}/ch8_baseline.toml"]\n[model]\nmode_set = "2F/2L/1T"\n'
                 '[grid]\nn_elements = 12\n[output]\nfigures = false\n')
    out = tmp_path / "o"
    assert cli.main(["run", str(f), "--out", str(out)]) == 0
    first = json.loads((out / "summary.json").read_text())
    assert (out / "cases" / "mu035.json").exists()
    assert first["n_blades"] == 4 == first["harmonic"] and set(first["hub_Np_percent"]) == {
        "Fx", "Fy", "Fz", "Mx", "My", "Mz"}
    capsys.readouterr()
    assert cli.main(["run", str(f), "--out", str(out)]) == 0
    assert "1 of 1 cases already done" in capsys.readouterr().out
    assert _numbers(json.loads((out / "summary.json").read_text())) == _numbers(first)


def test_cases_that_are_the_same_computation_run_once(monkeypatch):
    from periodic_ocp.studies import isolator
    from periodic_ocp.studies.problem import RotorProblem
    from periodic_ocp.studies.runner import run_cases
    import tomllib

    calls = []
    real = isolator.run_case
    monkeypatch.setattr(isolator, "run_case", lambda case, cfg, cache, *shared: calls.append(case["name"]) or real(case, cfg, cache, *shared))
    p = RotorProblem.from_dict(tomllib.loads(ISOLATOR))
    a = isolator.as_case(next(c for c in p.cases if c["name"] == "passive"))
    recs = run_cases(p, [a, a.replace(name="again")], log=lambda m: None)
    assert calls == ["passive"]
    assert recs["again"].details == recs["passive"].details and recs["again"].name == "again"
