"""Bad input and unexpected failures at the command line: IPOPT options checked against IPOPT's own
list (exit 2 naming the key), any other exception one line and exit 1 (``--debug``: the traceback)."""
from pathlib import Path

import pytest

from periodic_ocp import cli
from periodic_ocp.core.ipopt_options import check_ipopt_option, ipopt_options

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"


def test_ipopt_option_list_is_ipopts_own():
    o = ipopt_options()
    # IPOPT's documented defaults and ranges (IPOPT options reference: tol 1e-8 > 0, max_iter 3000 >= 0,
    # mu_strategy monotone | adaptive)
    assert o["tol"].default == 1e-8 and o["tol"].lower == 0 and o["tol"].lower_strict
    assert o["max_iter"].default == 3000 and not o["max_iter"].lower_strict
    assert set(o["mu_strategy"].values) == {"monotone", "adaptive"}
    check_ipopt_option("max_cpu_time", 600)
    for key, value, msg in (("max_cpu_tim", 1, "not an IPOPT option"), ("tol", 0.0, "0 < tol"),
                            ("mu_strategy", "fast", "one of monotone, adaptive"), ("max_iter", "10", "a number")):
        with pytest.raises(ValueError, match=msg):
            check_ipopt_option(key, value)


@pytest.mark.parametrize("key,value,fragment", [("max_cpu_tim", "600", "not an IPOPT option"),
                                                 ("mu_strategy", '"fast"', "must be one of monotone, adaptive")])
def test_bad_ipopt_option_in_a_problem_file_exits_2_naming_the_key(tmp_path, capsys, key, value, fragment):
    f = tmp_path / "p.toml"
    f.write_text(f'include = ["{PROBLEMS}/ch4_baseline.toml"]\n[solver.ipopt]\n{key} = {value}\n')
    assert cli.main(["run", str(f), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"solver.ipopt.{key}" in err and fragment in err


def test_unexpected_error_is_one_line_and_exit_1(tmp_path, capsys, monkeypatch):
    def boom(problem, out, log):
        raise RuntimeError("something broke\nsecond line")

    monkeypatch.setattr(cli, "_runner", lambda kind: boom)
    assert cli.main(["run", "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "RuntimeError: something broke" in err and "--debug" in err
    with pytest.raises(RuntimeError, match="something broke"):
        cli.main(["--debug", "run", "--out", str(tmp_path)])


def _isolator(tmp_path, system: str, case: str) -> Path:
    f = tmp_path / "iso.toml"
    f.write_text(f'kind = "isolator"\n[system]\n{system}\n[cases.c]\n{case}\n')
    return f


@pytest.mark.parametrize("system,case,fragment", [
    ("K1_ratio = 1.2", 'device = "stiffness"\nmethod = "tmatrix_scaled"', "system.K1_ratio: 1.2: the spring"),
    ("K1_ratio = 0.0", 'device = "stiffness"\nmethod = "tmatrix"\nunconstrained = true', "system.K1_ratio: the stiffness device"),
    ("C0 = 0.0", 'device = "damper"\nmethod = "ocp_harmonic"', "system.C0: the damper device"),
    ("C0 = 0.0\nK0 = 4.0", 'device = "stiffness"\nmethod = "passive"', "system.C0: 0 with Ω = √(K0/m) = 2"),
])
def test_degenerate_isolator_is_one_line_exit_2(tmp_path, capsys, system, case, fragment):
    assert cli.main(["run", str(_isolator(tmp_path, system, case)), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and fragment in err, err


def test_absurd_device_stiffness_is_refused(tmp_path, capsys):
    f = tmp_path / "m.toml"
    f.write_text(f'include = ["{PROBLEMS}/blade_single_spring.toml"]\n[devices.flap]\nstiffness = 1e12\n')
    assert cli.main(["modes", str(f), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "devices.flap.stiffness" in err and "ill-conditioned" in err


def test_workers_for_a_kind_without_a_case_pool_exits_2(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["run", str(PROBLEMS / "ch8_dampers.toml"), "--out", str(tmp_path / "o"), "--workers", "2"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "--workers" in err and "semi_active" in err


def test_solver_method_key_is_checked(tmp_path, capsys):
    f = tmp_path / "p.toml"
    f.write_text(f'include = ["{PROBLEMS}/ch4_baseline.toml"]\n[solver]\nmethod = "newton"\n')
    assert cli.main(["run", str(f), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "solver.method" in err
