"""``[inflow.free_wake]`` validation (one line naming the key, CLI exit 2) and the inflow-field model
(:class:`InflowField`) against closed forms and the Drees model it must reproduce."""
import subprocess
import sys
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from periodic_ocp.rotor.inflow import DreesInflow, InflowField

ROOT = Path(__file__).resolve().parents[1]


def _run(tmp_path, body):
    p = tmp_path / "bad.toml"
    p.write_text(f'include = ["{ROOT / "problems" / "ch8_baseline_fw.toml"}"]\n' + body)
    return subprocess.run([sys.executable, "-m", "periodic_ocp.cli", "run", str(p), "--out", str(tmp_path / "o")],
                          capture_output=True, text=True, cwd=ROOT, timeout=120)


@pytest.mark.parametrize("key,value", [("core_radius", "0.0"), ("length_revs", "0.5"), ("step_deg", "7.0"),
                                       ("inboard_trailers", "0"), ("release_band", "0.0"),
                                       ("coupling_relaxation", "0.0"), ("coupling_aitken", "2")])
def test_bad_wake_input_is_one_line_naming_the_key(tmp_path, key, value):
    r = _run(tmp_path, f"[inflow.free_wake]\n{key} = {value}\n")
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and f"inflow.free_wake.{key}" in lines[0]


def test_wake_table_without_the_switch_is_refused(tmp_path):
    r = _run(tmp_path, '[model]\ninflow = "drees"\n')
    assert r.returncode == 2 and "inflow" in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_field_recovers_and_evaluates_a_known_field():
    st = np.linspace(0.2, 1.0, 5)
    f = InflowField(st, n_harmonics=3)
    psi = 2 * np.pi * np.arange(24) / 24
    lam = 0.01 + 0.02 * st[:, None] * np.cos(psi) - 0.005 * np.sin(3 * psi) * st[:, None] ** 2
    z = f.coefficients(lam)
    x = np.array([0.3, 0.55, 0.9])                     # between stations: linear interpolation
    ps = np.array([0.1, 1.7, 4.0])
    lin = np.stack([np.interp(x, st, lam_i) for lam_i in
                    (0.01 + 0.02 * st[:, None] * np.cos(ps) - 0.005 * np.sin(3 * ps) * st[:, None] ** 2).T])
    got = f.local_inflow(z, x, ps, 0.3, 0.05) - 0.3 * np.sin(0.05)
    assert np.allclose(got, np.diag(lin.T), atol=1e-12)
    # the CasADi expression (as the NLP sees it) is the same number
    zs, p = ca.SX.sym("z", f.n_states), ca.SX.sym("psi")
    F = ca.Function("f", [zs, p], [f.local_inflow(zs, ca.DM(st[:, None]), p, 0.3, 0.05)])
    assert np.allclose(np.asarray(F(z, 1.7)).ravel(), f.local_inflow(z, st, 1.7, 0.3, 0.05), atol=1e-14)


def test_drees_field_is_the_drees_model():
    st = np.linspace(0.2, 1.0, 9)
    f = InflowField(st, n_harmonics=2)
    z = f.drees_field(0.006, 0.3, 0.07)
    d = DreesInflow()
    zd = d.initial_guess(0.006, 0.3, 0.07)
    psi = np.linspace(0, 2 * np.pi, 13)
    assert np.allclose(f.local_inflow(z, st[:, None], psi[None, :], 0.3, 0.07),
                       d.local_inflow(zd, st[:, None], psi[None, :], 0.3, 0.07), atol=1e-12)
    assert f.mean_inflow(z, 0.3, 0.07) == pytest.approx(
        0.3 * np.sin(0.07) + np.trapezoid(zd[0] * 2 * st, st) / (1 - 0.04), rel=1e-9)


def test_residual_holds_the_field_at_its_datum():
    f = InflowField([0.2, 1.0], n_harmonics=1)
    with pytest.raises(ValueError, match="data"):
        f.residuals(np.zeros(6), 0.005, 0.3, 0.0)
    assert f.residuals(np.ones(6), 0.005, 0.3, 0.0, data=np.full(6, 0.5)) == [0.5] * 6


def test_coupling_keys_reach_the_outer_iteration():
    from periodic_ocp.config import load_problem, problem_from_dict
    from periodic_ocp.studies.rotor import build_rotor, read_problem

    d = load_problem(ROOT / "problems" / "ch8_baseline_fw_sweep.toml").to_dict()
    d["inflow"]["free_wake"].update(coupling_relaxation=0.15, coupling_aitken=False)
    cr = build_rotor(read_problem(problem_from_dict(d, "x")), 0.3)
    c = cr.inflow.coupling
    assert (c["relaxation"], c["aitken"], c["max_outer"]) == (0.15, False, 30)
