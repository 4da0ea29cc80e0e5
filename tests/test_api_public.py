"""The public API: every name in ``periodic_ocp.__all__`` resolves and carries a numpydoc docstring
with its parameters and returns (classes: Parameters or Attributes), and ``import periodic_ocp``
stays cheap (names load on first use)."""
import inspect
import subprocess
import sys

import pytest
from numpydoc.docscrape import ClassDoc, FunctionDoc

import periodic_ocp as po

METHODS = {"RotorProblem": ["load", "with_overrides"]}


def docstring_problems(obj, name: str) -> list[str]:
    """What a public object's docstring lacks (empty: complete)."""
    doc = inspect.getdoc(obj)
    if not doc:
        return [f"{name}: no docstring"]
    if inspect.isclass(obj):
        if issubclass(obj, BaseException):
            return []
        d = ClassDoc(obj)
        return [] if d["Parameters"] or d["Attributes"] else [f"{name}: no Parameters or Attributes section"]
    d = FunctionDoc(obj)
    out = []
    documented = set()
    for p in d["Parameters"]:
        documented |= {n.strip().lstrip("*") for n in p.name.split(",")}
    for pname, par in inspect.signature(obj).parameters.items():
        if pname in ("self", "cls"):
            continue
        if pname not in documented:
            out.append(f"{name}: parameter {pname!r} not documented")
    if not (d["Returns"] or d["Yields"]):
        out.append(f"{name}: no Returns section")
    return out


def public_objects():
    for name in po.__all__:
        obj = getattr(po, name)
        yield name, obj
        for m in METHODS.get(name, []):
            yield f"{name}.{m}", getattr(obj, m)


def test_every_public_name_resolves_and_is_documented():
    problems = []
    for name, obj in public_objects():
        problems += docstring_problems(obj, name)
    assert not problems, "\n".join(problems)


def test_the_walker_catches_a_missing_section():
    def f(a, b=1):
        """Does something.

        Parameters
        ----------
        a : int
            A.
        """

    assert docstring_problems(f, "f") == ["f: parameter 'b' not documented", "f: no Returns section"]

    class C:
        """No sections."""

    assert docstring_problems(C, "C") == ["C: no Parameters or Attributes section"]


def test_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        po.nothing  # noqa: B018


def test_import_is_lazy():
    code = "import sys, periodic_ocp; print('casadi' in sys.modules, 'scipy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]
