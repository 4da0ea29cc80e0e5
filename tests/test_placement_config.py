"""The [placement] table reader: defaults, the rotatable alpha, one-line errors naming the key."""
import math

import pytest

from periodic_ocp.config import ConfigError, problem_from_dict
from periodic_ocp.studies.placement_config import read_placement


def _read(**kw):
    return read_placement(problem_from_dict({"placement": {"lower": [0.59, 0.77], "upper": [0.71, 0.89], **kw}},
                                            "p.toml").table("placement"))


def test_defaults_reproduce_table2_scaling():
    s = _read()
    assert s.limits.alpha == pytest.approx(math.sqrt(2.0))  # (2^2)^(1/4)
    assert s.limits.to_physical([-s.limits.alpha, s.limits.alpha]).tolist() == pytest.approx([0.59, 0.89])
    assert (s.centre_points, s.grid, s.region) == (1, 401, "box")
    assert _read(alpha=1.414).limits.alpha == 1.414


@pytest.mark.parametrize("kw, msg", [
    ({"upper": [0.71, 0.70]}, r"p.toml: placement.upper\[1\]: must exceed lower\[1\]"),
    ({"upper": [0.71]}, "placement.upper: expected 2 values"),
    ({"alpha": "face"}, "placement.alpha: must be one of 'rotatable'"),
    ({"alpha": -1}, "placement.alpha: must be > 0"),
    ({"region": "disc"}, "placement.region: must be one of"),
    ({"grid": 5}, "placement.grid: must be >= 11"),
    ({"gird": 401}, "placement.gird: unknown key"),
])
def test_bad_input_names_the_key(kw, msg):
    with pytest.raises(ConfigError, match=msg):
        _read(**kw)


def test_the_included_table2_file_is_table2():
    import tomllib
    from pathlib import Path

    path = Path(__file__).parents[1] / "problems/data/placement_table2.toml"
    s = read_placement(problem_from_dict(tomllib.loads(path.read_text()), path.name).table("placement"))
    lim = s.limits
    assert lim.to_physical([0.0, 0.0]).tolist() == pytest.approx([0.65, 0.83])  # Table 2 initial
    assert lim.to_physical([-1.414, 1.414]).tolist() == pytest.approx([0.59, 0.89], abs=1e-4)  # Table 2 ±1.414
    assert (s.centre_points, s.region) == (1, "box")
