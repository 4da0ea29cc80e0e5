"""The μ sweep's per-μ problem file (scripts/free_wake.py): the free-wake points below the low-speed
threshold get the low-speed file, the others and every Drees point the sweep's; one cross-check point
repeats the first μ above the threshold with the low-speed file; bad input is a ValueError naming it
(exit 2 in the script); editing the low-speed file recomputes exactly its rows on resume."""
import importlib.util
import os
from pathlib import Path

import pytest

from periodic_ocp.studies.sweep import run_sweep

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("free_wake_script", ROOT / "scripts" / "free_wake.py")
fw = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(fw)
MUS = [0.10, 0.15, 0.20]


def test_low_speed_file_only_below_the_threshold_and_for_the_free_wake():
    assert fw.sweep_problem("free_wake", 0.10) == fw.LOW_MU_PROBLEM
    assert fw.sweep_problem("free_wake", 0.15) == fw.SWEEP_PROBLEMS["free_wake"]
    assert fw.sweep_problem("drees", 0.10) == fw.SWEEP_PROBLEMS["drees"]
    assert fw.sweep_problem("free_wake", 0.15, threshold=0.2) == fw.LOW_MU_PROBLEM
    pts = fw.sweep_points(MUS)
    low = [(p["mu"], p["inflow"]) for p in pts if p["problem"] == fw.LOW_MU_PROBLEM]
    assert low == [(0.10, "free_wake"), (0.15, "free_wake")]          # the point and its cross-check
    assert all(p["problem"] != fw.LOW_MU_PROBLEM for p in fw.sweep_points([0.15, 0.20]))
    rows = [dict(p, error="") for p in pts]                           # the trend leaves the cross-check out
    assert [r["mu"] for r in fw.trend_rows(rows, "free_wake")] == MUS


@pytest.mark.parametrize("kw, key", [(dict(threshold=-0.1), "low-mu threshold"), (dict(threshold=1.5), "low-mu threshold"),
                                     (dict(low_mu_problem="problems/no_such.toml"), "low-mu problem")])
def test_bad_threshold_or_file_is_an_error_naming_it(kw, key):
    with pytest.raises(ValueError, match=f"^{key}: "):
        fw.sweep_problem("free_wake", 0.10, **kw)


def test_bad_threshold_on_the_command_line_exits_2(capsys):
    with pytest.raises(SystemExit) as exc:
        fw.main(["--sweep", "--low-mu-threshold", "2"])
    assert exc.value.code == 2 and "low-mu threshold" in capsys.readouterr().err


def test_editing_the_low_speed_file_recomputes_its_rows(tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)
    low = tmp_path / "lowmu.toml"
    base = (ROOT / fw.LOW_MU_PROBLEM).read_text().replace('"ch8_baseline_fw_sweep.toml"',
                                                            f'"{ROOT / fw.SWEEP_PROBLEMS["free_wake"]}"')
    low.write_text(base)
    pts = fw.sweep_points(MUS, low_mu_problem=str(low))
    ran = []

    def evaluate(p):
        ran.append((p["inflow"], p["mu"]))
        return {"y": p["mu"]}

    csv = tmp_path / "s.csv"
    run_sweep(pts, evaluate, csv, log=lambda m: None)
    assert len(ran) == len(pts) == 7
    ran.clear()
    run_sweep(pts, evaluate, csv, log=lambda m: None)
    assert ran == []
    st = low.stat()
    low.write_text(base.replace("max_outer = 120", "max_outer = 121"))
    os.utime(low, ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))   # a coarse file clock: the edit still shows
    ran.clear()
    with pytest.warns(RuntimeWarning, match="2 row"):
        run_sweep(pts, evaluate, csv, log=lambda m: None)
    assert sorted(ran) == [("free_wake", 0.10), ("free_wake", 0.15)]
