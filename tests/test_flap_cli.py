"""Bad flap_control input: one line naming the key, exit 2 (before any solve)."""
import re
from pathlib import Path

import pytest

from periodic_ocp.cli import main

from flap_helpers import problem_variant

PROBLEM = Path(__file__).resolve().parents[1] / "problems" / "flap_control.toml"


def _variant(tmp_path, old, new):
    return problem_variant(PROBLEM, tmp_path, old, new)


@pytest.mark.parametrize("old, new, key", [
    ("station = 0.83 ", "station = 0.985 ", "flaps.outboard.station"),     # outside the blade
    ("station = 0.83 ", "station = 0.68 ", "flaps.outboard.station"),      # overlaps the inboard flap
    ("chord_ratio = 0.20 ", "chord_ratio = 1.0 ", "flaps.chord_ratio"),    # cf/c >= 1
    ("harmonics = [2, 3, 4, 5]", "harmonics = [0, 3, 4, 5]", "control.harmonics"),  # a harmonic <= 0
])
def test_bad_flap_input_exits_2_naming_the_key(tmp_path, capsys, old, new, key):
    rc = main(["run", str(_variant(tmp_path, old, new)), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip()
    assert rc == 2
    assert len(err.splitlines()) == 1
    assert re.search(re.escape(key), err), err
