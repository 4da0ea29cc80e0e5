"""``periodic-ocp modes PROBLEM --out DIR`` (issue 3)."""
import json
from pathlib import Path

import pytest

from periodic_ocp.config import load_problem
from periodic_ocp.studies.modes import run

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
ALL = ["blade_uniform.toml", "blade_dual_spring.toml", "blade_single_spring.toml", "blade_dampers.toml"]


def cli():
    from periodic_ocp.cli import main

    return main


def _png(path: Path) -> bool:
    return path.exists() and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 5000


def test_cli_dampers_writes_summary_and_figures(tmp_path, capsys):
    out = tmp_path / "dampers"
    assert cli()(["modes", str(PROBLEMS / "blade_dampers.toml"), "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    f = s["frequencies_per_rev"]
    assert set(f) == {"flap", "lag", "torsion"}
    assert [len(f[k]) for k in ("flap", "lag", "torsion")] == [4, 4, 2]
    for k in f:
        assert f[k] == sorted(f[k])
    # Table 8.1 (seed): 1.147 flap, 0.750 lag, 4.590 torsion; dampers 8 % flap, 11 % lag
    assert f["flap"][0] == pytest.approx(1.147, rel=5e-4)
    assert f["lag"][0] == pytest.approx(0.750, rel=5e-4)
    assert f["torsion"][0] == pytest.approx(4.590, rel=5e-4)
    assert s["damping_ratio"]["flap"] == pytest.approx(0.08, rel=1e-6)
    assert s["damping_ratio"]["lag"] == pytest.approx(0.11, rel=1e-6)
    assert "damping_ratio_complex" in s and s["kind"] == "modes"
    for name in s["figures"]:
        assert _png(out / name), name
    assert {"mode_shapes.png", "fan_plot.png"} <= set(s["figures"])
    assert "wrote" in capsys.readouterr().out


@pytest.mark.parametrize("name", ALL)
def test_run_every_problem_file(tmp_path, name):
    s = run(load_problem(PROBLEMS / name), tmp_path, lambda *_: None)
    assert ("damping_ratio" in s) == (name == "blade_dampers.toml")
    assert s["reference"]["source"].startswith("Table")
    assert _png(tmp_path / "fan_plot.png") and _png(tmp_path / "mode_shapes.png")
    fan = s["fan"]
    assert fan["rotor_speed"][0] == 0.0 and fan["rotor_speed"][-1] == pytest.approx(1.2)


BAD = {
    "negative stiffness": ('kind = "modes"\n[blade]\nEIy = -0.008\nEIz = 0.02\nGJ = 0.004\nkm1 = 0.01\nkm2 = 0.02\n',
                           "blade.EIy"),
    "missing node": ('kind = "modes"\n[blade]\nhub_offset = 0.04\nEIy = 0.008\nEIz = 0.02\nGJ = 0.004\n'
                     'km1 = 0.01\nkm2 = 0.02\n[devices.d]\ntype = "torsion_spring"\nradius = 0.25\nstiffness = 1.0\n',
                     "devices.d.radius"),
    "zero damping with modulation": (
        'kind = "modes"\n[blade]\nEIy = 0.008\nEIz = 0.02\nGJ = 0.004\nkm1 = 0.01\nkm2 = 0.02\n'
        '[devices.d]\ntype = "damper"\ndirection = "lag"\nnode = 1\ndamping = 0.0\nalpha_deg = 20\noffset = 0.08\n'
        '[devices.d.modulation]\nharmonics = [2]\namplitude_percent = [40.0]\n', "devices.d.damping"),
    "bad mode set": ('kind = "modes"\n[blade]\nEIy = 0.008\nEIz = 0.02\nGJ = 0.004\nkm1 = 0.01\nkm2 = 0.02\n'
                     '[modes]\nmode_set = "4Q"\n', "modes.mode_set"),
    "unknown top-level key": ('kind = "modes"\nspeed = 3\n[blade]\nEIy = 0.008\nEIz = 0.02\nGJ = 0.004\n'
                              'km1 = 0.01\nkm2 = 0.02\n', "speed"),
    "bad toml": ('kind = "modes"\n[blade\n', "invalid TOML"),
    "no blade": ('kind = "modes"\n', "blade"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_problem_file_exit_2_one_line(tmp_path, capsys, case):
    text, key = BAD[case]
    path = tmp_path / "bad.toml"
    path.write_text(text)
    rc = cli()(["modes", str(path), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count("\n") == 1 and err.startswith("error: ")
    assert key in err, err
    assert not (tmp_path / "out" / "summary.json").exists()


def test_missing_file_exit_2(tmp_path, capsys):
    assert cli()(["modes", str(tmp_path / "nope.toml"), "--out", str(tmp_path)]) == 2
    assert "file not found" in capsys.readouterr().err
