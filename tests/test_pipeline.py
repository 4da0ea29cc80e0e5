"""The study pipeline: RotorProblem, Case, CaseRecord, run_cases (every method through the runner the
CLI and the scripts use; resume by fingerprint; a spawn process pool; a dask LocalCluster)."""
import csv
import json
import multiprocessing as mp
import pickle
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

from periodic_ocp.config import ConfigError
from periodic_ocp.rotor.semi_active import from_seed_form
from periodic_ocp.studies.case import Case
from periodic_ocp.studies.problem import RotorProblem
from periodic_ocp.studies.record import CaseRecord, write_csv
from periodic_ocp.studies.runner import run_cases


@pytest.fixture(scope="module")
def all_methods(tiny_damper_problem, tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    lines = []
    recs = run_cases(tiny_damper_problem, out=out, log=lines.append)
    return recs, out, lines


def test_problem_is_frozen_pickles_as_data_and_overrides_revalidate(tiny_damper_problem):
    p = tiny_damper_problem
    with pytest.raises(AttributeError):
        p.x = 1
    q = pickle.loads(pickle.dumps(p))
    assert q == p and q.fingerprint == p.fingerprint and q.config["grid"].n_elements == 12
    assert [c.name for c in p.cases] == ["tmatrix", "tmatrix_scaled", "ocp", "ocp_free", "ga", "fixed"]  # file order
    with pytest.raises(ConfigError, match=r"devices\.lag_damper\.alpha_deg"):
        p.with_overrides({"devices.lag_damper.alpha_deg": "steep"})
    with pytest.raises(ConfigError, match=r"cases\.ocp\.method"):
        p.with_overrides({"cases.ocp.method": "newton"})
    # a new case changes the file's fingerprint but not the physics the finished cases depend on
    r = p.with_overrides({"cases.more": dict(method="ocp", inputs={"lag_damper": [2]})})
    assert r.fingerprint != p.fingerprint and r.physics_fingerprint() == p.physics_fingerprint()


def test_case_from_table_equals_case_in_code(tiny_damper_problem):
    c = next(c for c in tiny_damper_problem.cases if c.name == "tmatrix")
    assert c == Case.make("tmatrix", {"lag_damper": [2, 3]}, None, name="tmatrix")
    assert c.unconstrained and not c.verify and c.search_bound is None
    assert Case.make("ocp", {"lag_damper": [2]}).verify
    with pytest.raises(ValueError, match="method"):
        Case.make("newton", {"lag_damper": [2]})


def test_every_method_runs_through_the_runner(all_methods, tiny_damper_problem):
    recs, out, lines = all_methods
    assert list(recs) == [c.name for c in tiny_damper_problem.cases]
    assert all(r.ok for r in recs.values()), {k: r.error for k, r in recs.items()}
    assert [ln.split(":")[0] for ln in lines if ln.startswith("[")] == [f"[{i}/6] {c.name}" for i, c in enumerate(tiny_damper_problem.cases, 1)]
    # the same keys for every method (one schema)
    keys = {tuple(r.to_dict()) for r in recs.values()}
    assert len(keys) == 1
    # like for like: the OCP is not worse than the scaled T-matrix nor the (short) search, and is verified
    J = {k: r.J for k, r in recs.items()}
    assert J["ocp"] <= J["tmatrix_scaled"] * (1 + 1e-6) and J["ocp"] <= J["ga"] * (1 + 1e-6)
    assert recs["ocp"].verification["verified"]
    # the scaled T-matrix answer is the unscaled one times its scale factor (Eq. 9.10), on the limit
    s = recs["tmatrix_scaled"]
    raw = np.array([[i["amplitude_percent"], i["phase_deg"]] for i in s.unscaled_inputs])
    np.testing.assert_allclose([i["amplitude_percent"] for i in s.inputs], s.scale * raw[:, 0], rtol=1e-10)
    assert max(s.max_property_fraction["lag_damper"] - 1, 1 - s.min_property_fraction["lag_damper"]) == \
        pytest.approx(0.8, abs=1e-6)
    # the fixed case's coefficients are the seed form ΔP sin(nψ + φ) of its table (Eq. 2.30)
    np.testing.assert_allclose(recs["fixed"].coefficients["lag_damper"], from_seed_form([30.0], [45.0]), rtol=1e-14)
    assert recs["ga"].response_solves > 1 and recs["ocp"].n_blades == 4 == recs["ocp"].harmonic


def test_records_resume_by_fingerprint(all_methods, tiny_damper_problem):
    recs, out, _ = all_methods
    lines = []
    again = run_cases(tiny_damper_problem, out=out, log=lines.append)
    assert lines == [f"6 of 6 cases already done (resumed from {out / 'cases'})"]
    assert again["ocp"].Jz == recs["ocp"].Jz and again["ocp"].wall_time_s == recs["ocp"].wall_time_s
    # a changed case is recomputed, never mixed in
    changed = tiny_damper_problem.with_overrides({"cases.fixed.phases_deg": [135.0]})
    fixed = [c for c in changed.cases if c.name == "fixed"]
    lines = []
    new = run_cases(changed, fixed, out=out, log=lines.append)
    assert lines[-1].startswith("[1/1] fixed:") and new["fixed"].Jz != recs["fixed"].Jz


def test_csv_is_flat_with_the_same_columns(all_methods, tmp_path):
    recs, _, _ = all_methods
    path = write_csv(recs, tmp_path / "records.csv")
    rows = list(csv.DictReader(open(path)))
    assert len(rows) == 6
    for row in rows:
        assert not any(v.startswith(("{", "[")) for v in row.values())    # no JSON in a cell
    assert float(rows[2]["Jz"]) == recs["ocp"].Jz
    assert float(rows[2]["hub_Np_percent_Fz"]) == recs["ocp"].hub_Np_percent["Fz"]
    assert "lag_damper 2/rev" in rows[2]["inputs"]
    assert CaseRecord.from_dict(json.loads(json.dumps(recs["ocp"].to_dict()))) == recs["ocp"]


def test_a_failing_case_is_recorded_not_hidden(tiny_damper_problem):
    bad = Case.make("ocp", {"flap_damper": [2]}, 0.8, name="no_such_device")
    p = tiny_damper_problem.with_overrides({"devices.flap_damper": None, "cases": {
        "x": dict(method="fixed", inputs={"lag_damper": [2]}, amplitudes_percent=[1.0], phases_deg=[0.0])}})
    rec = run_cases(p, [bad], log=lambda m: None)["no_such_device"]
    assert not rec.ok and "flap_damper" in rec.error and rec.Jz is None
    with pytest.raises(ValueError, match="flap_damper"):
        run_cases(p, [bad], log=lambda m: None, errors="raise")


def _fixed_cases():
    return [Case.make("fixed", {"lag_damper": [2]}, 0.8, name=f"p{ph:.0f}", amplitudes=[20.0], phases=[ph])
            for ph in (0.0, 90.0)]


def test_spawned_workers_give_the_serial_numbers(tiny_damper_problem):
    cases = _fixed_cases()
    serial = run_cases(tiny_damper_problem, cases, log=lambda m: None)
    with ProcessPoolExecutor(1, mp_context=mp.get_context("spawn")) as pool:
        par = run_cases(tiny_damper_problem, cases, executor=pool, log=lambda m: None)
    for k in serial:
        assert par[k].hub_Np_amp == pytest.approx(serial[k].hub_Np_amp, rel=1e-9, abs=1e-14)


def test_runs_on_a_dask_local_cluster(tiny_damper_problem):
    distributed = pytest.importorskip("dask.distributed")
    cases = _fixed_cases()
    serial = run_cases(tiny_damper_problem, cases[:1], log=lambda m: None)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        recs = run_cases(tiny_damper_problem, cases, executor=client.get_executor(), log=lambda m: None)
    assert all(r.ok for r in recs.values()), {k: r.error for k, r in recs.items()}
    assert recs["p0"].hub_Np_amp == pytest.approx(serial["p0"].hub_Np_amp, rel=1e-9, abs=1e-14)


def test_one_tmatrix_identification_serves_every_limit(tiny_damper_problem):
    from periodic_ocp.studies.semi_active import ADAPTER

    lag = {"lag_damper": [2, 3]}
    cases = [Case.make("tmatrix", lag, None, name="raw"), Case.make("tmatrix_scaled", lag, 0.8, name="L80"),
             Case.make("tmatrix_scaled", lag, 0.3, name="L30")]
    p = tiny_damper_problem.with_overrides({"flight.mu": 0.3})          # a physics no other test has run
    recs = run_cases(p, cases, log=lambda m: None)
    assert recs["raw"].response_solves == 4 + 1 + 1                     # baseline + 4 perturbations + answer
    assert recs["L80"].response_solves == 1 == recs["L30"].response_solves   # identification reused
    # the same answer as a rotor of that limit identifying its own T (no reuse)
    fresh = ADAPTER.build(p, cases[2]).tmatrix(delta=0.05, scaled=True)
    assert fresh.response_solves == 6 and recs["L30"].Jz == pytest.approx(fresh.Jz, rel=1e-10)
    assert recs["L30"].scale < recs["L80"].scale < 1.0


def test_reports_build_from_runner_records(all_methods, tmp_path):
    """The study scripts' report functions on the records the runner writes (small fixture records of
    the tiny problem): every table has the methods' numbers, formatted from the same records."""
    import importlib.util
    from pathlib import Path

    from periodic_ocp.studies.stiffness_report import (InputSet, bar_figure, hub_table, inputs_table,
                                                       methods_table, set_records, summary_rows, summary_table)

    recs, _, _ = all_methods
    d = {f"lag_{lab}": recs[name].to_dict() for lab, name in (("ocp", "ocp"), ("tm", "tmatrix_scaled"), ("ga", "ga"))}
    s = InputSet("lag", "2,3/rev lag damper", "Table 8.3", [("lag_damper", 2, 29.0, 80.0)], 52.87)
    sr = set_records(s, d)
    rows = methods_table(s, sr)
    assert rows[2] == "| seed (Table 8.3) | 52.87 | — | — | — | — | — | — |"
    assert rows[3].startswith(f"| OCP | {recs['ocp'].Jz:.2f} | 0.00 | {recs['ocp'].J:.2f} |")
    assert f"scale {recs['tmatrix_scaled'].scale:.3f}" in rows[4]
    inp = inputs_table(s, sr)
    a = recs["ocp"].inputs[0]
    assert f"{a['amplitude_percent']:.1f} % / {a['phase_deg']:.1f}°" in inp[2] and "29.0 % / 80.0°" in inp[2]
    hub = hub_table(s, sr)
    assert hub[2].startswith(f"| Fx4p | {recs['ocp'].baseline_hub_Np_percent['Fx']:.4f} |")
    summary = summary_rows([s], d)
    assert summary[0]["ocp_le_all"] is True and summary_table(summary)
    assert bar_figure(tmp_path / "bars.png", s, sr, "tiny").stat().st_size > 0
    # scripts/ch8_damping_limits.py: one table row per record
    spec = importlib.util.spec_from_file_location("limits", Path(__file__).resolve().parents[1] / "scripts" /
                                                  "ch8_damping_limits.py")
    limits = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(limits)
    row = limits.row_of(Case.make("ocp", {"lag_damper": [2, 3]}, 0.8, name="ocp"), recs["ocp"])
    assert row["limit_percent"] == 80 and row["Jz"] == recs["ocp"].Jz
    assert row["peak_modulation"] <= 0.8 + 1e-6
    assert row["verified"] == "True" and "lag 2/rev" in row["inputs"]


def test_an_interrupt_stops_the_runner_and_resume_completes(tiny_damper_problem, tmp_path, monkeypatch):
    from periodic_ocp.studies import semi_active

    cases = [Case.make("fixed", {"lag_damper": [2]}, 0.8, name=f"i{k}", amplitudes=[10.0 * k], phases=[0.0])
             for k in range(1, 4)]
    real = semi_active.run_case
    calls = []

    def interrupt_on_second(sa, case, log, ids=None):
        calls.append(case.name)
        if case.name == "i2" and calls.count("i2") == 1:
            raise KeyboardInterrupt
        return real(sa, case, log, ids)

    monkeypatch.setattr(semi_active, "run_case", interrupt_on_second)
    lines = []
    with pytest.raises(KeyboardInterrupt):
        run_cases(tiny_damper_problem, cases, out=tmp_path, log=lines.append)
    assert lines[-1] == f"interrupted: 1 of 3 cases finished; their records are in {tmp_path / 'cases'}"
    assert sorted(p.stem for p in (tmp_path / "cases").glob("*.json")) == ["i1"]
    recs = run_cases(tiny_damper_problem, cases, out=tmp_path, log=lines.append)
    assert calls == ["i1", "i2", "i2", "i3"]             # each finished point solved once
    assert all(r.ok for r in recs.values())
