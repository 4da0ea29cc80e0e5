"""The problem-file reference is generated from the readers (config.recording): it lists every key
of every shipped problem file, a key added to a reader appears in it, and recording does not change
what the readers accept."""
import re

import pytest

from periodic_ocp import config
from periodic_ocp.config import ConfigError, KeySpec, Table, load_problem, recording
from periodic_ocp.reference import problem_files, problem_keys, reference_rst


@pytest.fixture(scope="module")
def keys():
    return problem_keys()


def _leaves(data, prefix=""):
    """Every dotted key with a value (not a table) of a problem file's data (arrays of tables as key[i])."""
    for k, v in data.items():
        path = f"{prefix}.{k}" if prefix else k
        if not isinstance(v, dict) and not (isinstance(v, list) and v and all(isinstance(x, dict) for x in v)):
            yield path
        if isinstance(v, dict):
            yield from _leaves(v, path)
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            for i, x in enumerate(v):
                yield from _leaves(x, f"{path}[{i}]")


def _pattern(path: str) -> re.Pattern:
    p = re.escape(path).replace(re.escape("[]"), r"\[\d+\]").replace(re.escape("<name>"), r"[^.\[\]]+")
    return re.compile(p)


def test_every_key_of_every_shipped_file_is_in_the_reference(keys):
    files = problem_files()
    assert len(files) >= 15
    for f in files:
        data = load_problem(f).to_dict()
        kind = data["kind"]
        pats = [_pattern(p) for p in keys[kind]]
        missing = [k for k in _leaves(data) if not any(p.fullmatch(k) for p in pats)]
        assert not missing, f"{f.name}: {missing}"


def test_reference_renders_every_key_with_its_type_default_and_range(keys):
    text = reference_rst(keys)
    for kind, ks in keys.items():
        assert f'``kind = "{kind}"``' in text
        for path in ks:
            assert f"``{path}``" in text, path
    # spot checks against the readers' source (studies/semi_active.py: mu ge 0, lt 0.5, required)
    mu = keys["semi_active"]["flight.mu"]
    assert mu["type"] == "float" and mu["required"] and mu["constraints"] == {"ge": 0.0, "lt": 0.5}
    lim = keys["semi_active"]["limits.damping"]
    assert lim["defaults"] == {"0.8"} and lim["constraints"] == {"gt": 0.0, "le": 1.0}
    method = keys["semi_active"]["cases.<name>.method"]
    assert set(method["constraints"]["choices"]) == {"ocp", "ocp_free", "tmatrix", "tmatrix_scaled", "ga", "fixed"}


def test_a_key_added_to_a_reader_appears_in_the_reference(monkeypatch):
    from periodic_ocp.studies import isolator

    original = isolator.read_grid

    def read_grid(t: Table, period: float):
        t.float("brand_new_key", 2.5, gt=1.0)
        return original(t, period)

    monkeypatch.setattr(isolator, "read_grid", read_grid)
    text = reference_rst(problem_keys([problem_files()[0].parent / "ch9_isolator.toml"]))
    row = text.split("``grid.brand_new_key``", 1)[1].splitlines()[:5]
    assert row[1:4] == ["     - float", "     - ``2.5``", "     - > 1"]


def test_notes_come_from_the_shipped_files_comments():
    text = reference_rst()
    # problems/data/rotor_table_h1.toml: "n_blades = 4   # Table H.1: number of blades"
    sa = text.split('``kind = "semi_active"``', 1)[1].split("``kind = ", 1)[0]
    row = sa.split("``rotor.n_blades``", 1)[1].splitlines()[:5]
    assert row[4] == "     - Table H.1: number of blades (``rotor_table_h1.toml``)"


def test_recording_keeps_validation_and_stops_at_the_top_level_done():
    t = Table({"a": 1.5, "sub": {"n": 3}, "bad": 1}, "", "x.toml")
    with recording() as keys:
        assert t.float("a", ge=0.0) == 1.5
        sub = t.table("sub")
        assert sub.int("n", 2, ge=1) == 3
        sub.done()                                  # not the top level: no stop
        with pytest.raises(ConfigError, match="^x.toml: bad: unknown key$"):
            t.done()
        t.int("bad")
        with pytest.raises(config.ReadComplete):
            t.done()
    assert keys[:3] == [KeySpec("a", "float", None, True, (("ge", 0.0),)), KeySpec("sub", "table", None, True, ()),
                        KeySpec("sub.n", "int", 2, False, (("ge", 1),))]
    t.done()                                        # outside recording: the normal behaviour
    with pytest.raises(ConfigError, match="must be >= 0"):
        Table({"a": -1.0}).float("a", ge=0.0)
