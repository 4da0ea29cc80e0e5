"""``periodic-ocp actuator``: bad actuator data gives one line naming the key and exit 2; a run
writes the figures and the identified measures."""
import json
import re
from pathlib import Path

import pytest

from periodic_ocp.cli import main

DATA = Path(__file__).resolve().parents[1] / "problems" / "data" / "actuator_apa.toml"


def _edited(tmp_path, old, new):
    text = DATA.read_text()
    assert re.search(old, text, flags=re.M), old
    path = tmp_path / "bad.toml"
    path.write_text(re.sub(old, new, text, count=1, flags=re.M))
    return path


@pytest.mark.parametrize("old,new,key", [
    (r"^u_max_V = 150.0", "u_max_V = -30.0", "limits.u_max_V"),
    (r"^descending_deg = \[-4.0,", "descending_deg = [-3.5,", "major_loop.descending_deg"),
    (r"^stroke_deg = 8.0", "stroke_deg = 0.0", "reference.stroke_deg"),
    (r"^ascending_deg = \[-4.0, -3.91883", "ascending_deg = [-4.0, -4.1", "major_loop.ascending_deg"),
    (r"^ascending_deg = \[-4.0, (.*), 4.0\]", r"ascending_deg = [4.0, \1, -4.0]", "major_loop.ascending_deg"),
])
def test_bad_actuator_data_is_one_line_naming_the_key(tmp_path, capsys, old, new, key):
    code = main(["actuator", str(_edited(tmp_path, old, new)), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and key in err, err


@pytest.mark.slow
def test_actuator_command_writes_loops_and_measures(tmp_path):
    assert main(["actuator", str(DATA), "--out", str(tmp_path)]) == 0
    for name in ("major_loop.png", "minor_loops.png", "rate_loops.png", "measures.json", "summary.md"):
        assert (tmp_path / name).stat().st_size > 0
    m = json.loads((tmp_path / "measures.json").read_text())
    assert 0.10 <= m["reference_loop_width_of_stroke"] <= 0.15  # issue 9: 10-15 % of the stroke
    assert len(m["mu0"]["density_deg_per_V2"]) == 17 * 18 // 2
