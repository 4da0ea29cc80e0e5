"""The Examples sections of the public API run as doctests (cheap: the isolator, plants of a few
lines, or a two-mode 12-element rotor)."""
import doctest
from pathlib import Path

import pytest

import periodic_ocp as po

ROOT = Path(__file__).resolve().parents[1]


def _targets():
    for name in po.__all__:
        obj = getattr(po, name)
        yield name, obj
    yield "RotorProblem.with_overrides", po.RotorProblem.with_overrides


@pytest.mark.parametrize("name,obj", [t for t in _targets() if t[1].__doc__ and ">>>" in t[1].__doc__],
                         ids=lambda v: v if isinstance(v, str) else "")
def test_examples_run(name, obj, monkeypatch):
    monkeypatch.chdir(ROOT)          # the examples name problems/*.toml
    tests = doctest.DocTestFinder(recurse=False).find(obj, name, globs={})
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    for t in tests:
        runner.run(t)
    res = runner.summarize(verbose=False)
    assert res.attempted > 0 and res.failed == 0, f"{name}: {res.failed} of {res.attempted} examples failed"


def test_the_examples_cover_the_api_functions():
    with_examples = {n for n, o in _targets() if o.__doc__ and ">>>" in o.__doc__}
    assert {"load", "solve", "sweep", "tmatrix_control", "nongradient_search", "verify",
            "passive_transmissibility", "periodic_steady_state"} <= with_examples
