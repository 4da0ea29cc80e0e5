"""Warm starts of the free-wake placement points (studies.placement_warm).

Independent references:
* the fingerprints: a warm and a cold case of the same point never share a record (runner.case_fingerprint);
* the answer: a point whose baseline coupling starts from the centre's converged baseline against the
  same point from the cold (Drees) start — the same fixed point, so equal within the coupling
  tolerance (inflow and 4/rev hub loads to < tol = 5e-3 relative; Jv, quadratic in the hub loads,
  to 2 tol) — on a coarse wake and a small blade model;
* the fallback: a missing, unreadable or non-converging warm start ends in the cold start (a stand-in rotor).
"""
from pathlib import Path

import pytest

from periodic_ocp.studies.flap_placement import ADAPTER, placement_cases, points_problem
from periodic_ocp.studies.placement_warm import load_start, start_file, start_key
from periodic_ocp.studies.problem import RotorProblem
from periodic_ocp.studies.runner import case_fingerprint, run_cases

ROOT = Path(__file__).resolve().parents[1]
FW = ROOT / "problems" / "flap_placement_fw.toml"
#: as tests/test_flap_placement_fw.py: a coarse free wake and a small blade model (speed, not accuracy)
SMALL_FW = {"model.mode_set": "2F/2L/2T", "grid.n_elements": 12, "inflow.free_wake.step_deg": 30.0,
            "inflow.free_wake.length_revs": 1.0, "inflow.free_wake.n_harmonics": 4,
            "inflow.free_wake.near_wake_step_deg": None, "inflow.free_wake.inflow_substeps": None,
            "inflow.free_wake.max_outer": 15}
CENTRE, POINT = (0.65, 0.83), (0.62, 0.86)


def test_warm_and_cold_cases_differ_in_name_and_fingerprint(tmp_path):
    pp = points_problem(RotorProblem.load(FW))
    key = start_key(pp.physics_fingerprint(), CENTRE, 0.3)
    f = start_file(tmp_path, key)
    cold = placement_cases(POINT, 0.3, controllers=("tmatrix",))[0]
    warm = placement_cases(POINT, 0.3, controllers=("tmatrix",), warm={"from": key, "file": f})[0]
    store = placement_cases(CENTRE, 0.3, controllers=("tmatrix",), warm={"store": f})[0]
    assert warm.name != cold.name and warm.name.endswith("_warm")
    assert case_fingerprint(pp, warm) != case_fingerprint(pp, cold)
    assert case_fingerprint(pp, store) != case_fingerprint(pp, placement_cases(CENTRE, 0.3, controllers=("tmatrix",))[0])
    # the key follows the physics: another wake, another start
    other = points_problem(RotorProblem.load(FW, {"inflow.free_wake.step_deg": 15.0}))
    assert start_key(other.physics_fingerprint(), CENTRE, 0.3) != key


def test_warm_start_is_refused_without_the_free_wake(tmp_path, capsys):
    from periodic_ocp.cli import main

    text = FW.read_text().replace('inflow = "free_wake"', 'inflow = "drees"')
    text = text.replace("\nworkers = 2", "\nwarm_start = true\nworkers = 2")
    text = text.replace('"data/', f'"{FW.parent}/data/')
    text = text[:text.index("[inflow.free_wake]")] + text[text.index("[grid]"):]
    p = tmp_path / "drees_warm.toml"
    p.write_text(text)
    rc = main(["run", str(p), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and "study.warm_start" in err, err


def test_warm_point_equals_the_cold_point_within_the_coupling_tolerance(tmp_path):
    """12 s wall on the 2-core machine (30 deg / 1-revolution wake, 2F/2L/2T, 12 elements)."""
    rp = RotorProblem.load(FW, SMALL_FW)
    pp = points_problem(rp)
    tol = rp.config["model"]["model"]["inflow"].coupling.get("tol", 5e-3)
    key = start_key(pp.physics_fingerprint(), CENTRE, 0.3)
    f = start_file(tmp_path, key)
    centre = placement_cases(CENTRE, 0.3, controllers=("tmatrix",), warm={"store": f})[0]
    ADAPTER.build(pp, centre)                                    # the centre's baseline, stored
    st = load_start(f)
    assert st.source["stations"] == list(CENTRE) and st.source["baseline_outer_iterations"] >= 1

    warm = placement_cases(POINT, 0.3, controllers=("tmatrix",), warm={"from": key, "file": f})[0]
    cold = placement_cases(POINT, 0.3, controllers=("tmatrix",))[0]
    recs = run_cases(pp, [warm, cold], errors="raise", log=lambda m: None)
    w, c = recs[warm.name], recs[cold.name]
    assert w.details["warm_start"]["warm"] and w.details["warm_start"]["key"] == key
    assert not c.details["warm_start"]["warm"]
    fw_w, fw_c = w.details["free_wake"], c.details["free_wake"]
    assert fw_w["baseline"]["converged"] and fw_c["baseline"]["converged"]
    assert fw_w["baseline_outer_iterations"] < fw_c["baseline_outer_iterations"]
    assert w.Jv_baseline == pytest.approx(c.Jv_baseline, rel=2 * tol)
    assert w.Jv == pytest.approx(c.Jv, rel=2 * tol)
    assert w.flap_power == pytest.approx(c.flap_power, rel=2 * tol)


class _Rotor:
    """A stand-in for the FlapRotor's baseline: records how it was called; ``fail_warm`` raises the
    coupling's SolveError when started warm."""

    def __init__(self, fail_warm=False):
        self.calls, self.fail_warm, self._baseline, self.wake_info = [], fail_warm, None, {}

    def baseline(self, warm=None):
        from periodic_ocp.core.solver import SolveError, SolverStats

        self.calls.append("warm" if warm is not None else "cold")
        if warm is not None and self.fail_warm:
            raise SolveError("coupling", SolverStats(status="Free_Wake_Coupling_Not_Converged", success=False,
                                                     iterations=30, objective=float("nan"), primal_infeasibility=0.1,
                                                     dual_infeasibility=0.1, wall_time_s=1.0, linear_solver="free wake"))
        self._baseline = "done"


def test_a_missing_or_failing_warm_start_falls_back_to_the_cold_start(tmp_path):
    import pickle

    import numpy as np

    from periodic_ocp.studies.placement_warm import BaselineStart, warm_baseline

    fr = _Rotor()
    got = warm_baseline(fr, tmp_path / "missing.pkl", "k")
    assert fr.calls == ["cold"] and not got["warm"] and "missing" in got["fallback"]
    f = tmp_path / "start.pkl"
    f.write_bytes(pickle.dumps(BaselineStart(field=np.zeros(3), wake=None, solution=None, source=dict(stations=[0.65, 0.83]))))
    fr = _Rotor()
    assert warm_baseline(fr, f, "k") == dict(warm=True, key="k", source=dict(stations=[0.65, 0.83]))
    assert fr.calls == ["warm"]
    fr = _Rotor(fail_warm=True)
    got = warm_baseline(fr, f, "k")
    assert fr.calls == ["warm", "cold"] and not got["warm"] and "SolveError" in got["fallback"]
    f.write_bytes(b"truncated")
    fr = _Rotor()
    assert not warm_baseline(fr, f, "k")["warm"] and fr.calls == ["cold"]
