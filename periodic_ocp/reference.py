"""The problem-file reference, generated from the validators themselves.

Every study reads its problem file through :class:`~periodic_ocp.config.Table` readers
(``t.float("mu", 0.3, ge=0.0, lt=0.5)`` …).  :func:`problem_keys` runs each study's own reader on
every shipped problem file in :func:`~periodic_ocp.config.recording` mode, which notes every key read
(type, default, range, choices) and stops at the top-level ``done()`` before anything is computed.
:func:`reference_rst` renders the union as reStructuredText.  One source of truth: a key added to a
reader appears in the reference at the next documentation build.

Keys a reader reads only on some branch (e.g. ``amplitudes_percent`` of ``method = "fixed"``) are
listed if at least one shipped problem file takes that branch.
"""
from __future__ import annotations

import importlib
import re
import tempfile
from pathlib import Path

from .config import KeySpec, ReadComplete, load_problem, recording

__all__ = ["problem_files", "problem_keys", "file_notes", "reference_rst"]

#: the shipped problem files (beside the package in a source checkout)
PROBLEMS = Path(__file__).resolve().parents[1] / "problems"


def problem_files(directory: str | Path | None = None) -> list[Path]:
    """The problem files (``*.toml`` with a top-level ``kind``) in ``directory``.

    Parameters
    ----------
    directory : str or Path, optional
        Default: the repository's ``problems/``.

    Returns
    -------
    list of Path
        Sorted by name; the shared data files (``problems/data/``) are not problem files.
    """
    d = Path(directory) if directory is not None else PROBLEMS
    return sorted(p for p in d.glob("*.toml") if "kind" in load_problem(p))


def _record(table, kind: str) -> list[KeySpec]:
    from .cli import STUDIES

    module, func = STUDIES[kind].split(":")
    run = getattr(importlib.import_module(module), func)
    with recording() as keys, tempfile.TemporaryDirectory() as out:
        try:
            run(table, Path(out), lambda msg: None)
        except ReadComplete:
            return keys
    raise RuntimeError(f"{table.source}: the {kind!r} reader finished without a top-level done()")


def problem_keys(files=None) -> dict[str, dict[str, dict]]:
    """Every key the readers accept, by problem kind.

    Parameters
    ----------
    files : iterable of str or Path, optional
        Problem files to run the readers on (default: :func:`problem_files` and the built-in default
        problem).

    Returns
    -------
    dict
        ``{kind: {dotted key: {"type", "defaults" (set of reprs), "required", "constraints"}}}``, keys
        in the order the readers first read them.
    """
    from .cli import default_problem

    tables = [load_problem(p) for p in (problem_files() if files is None else files)]
    if files is None:
        tables.append(default_problem())
    out: dict[str, dict[str, dict]] = {}
    for t in tables:
        kind = t.to_dict()["kind"]
        keys = out.setdefault(kind, {})
        for k in _record(t, kind):
            e = keys.setdefault(k.path, dict(type=k.type, defaults=set(), required=False, constraints={}))
            if k.required:
                e["required"] = True
            else:
                e["defaults"].add(repr(k.default))
            e["constraints"].update(dict(k.constraints))
    return out


_HEADER = re.compile(r"^\s*\[\[?\s*([^\]]+?)\s*\]\]?\s*(#.*)?$")
_ASSIGN = re.compile(r"^\s*([A-Za-z0-9_\-]+)\s*=\s*[^#]*?#\s*(.+?)\s*$")


def _with_includes(f: Path) -> list[Path]:
    import tomllib

    inc = tomllib.loads(f.read_text(encoding="utf-8")).get("include", [])
    out = [f]
    for name in [inc] if isinstance(inc, str) else inc:
        out += _with_includes(f.parent / name)
    return out


def file_notes(files) -> dict[str, tuple[str, str]]:
    """The end-of-line comments of TOML files (and the files they include), by dotted key.

    Parameters
    ----------
    files : iterable of str or Path
        Problem files; the first comment found for a key wins.

    Returns
    -------
    dict
        ``{"rotor.n_blades": ("Table H.1: number of blades", "rotor_table_h1.toml"), …}`` — the seed
        source, unit or assumption the file states beside that key.
    """
    notes: dict[str, tuple[str, str]] = {}
    for f in [g for f in files for g in _with_includes(Path(f))]:
        table = ""
        for line in f.read_text(encoding="utf-8").splitlines():
            m = _HEADER.match(line)
            if m:
                table = m.group(1).replace('"', "").replace(" ", "")
                continue
            m = _ASSIGN.match(line)
            if m:
                key = f"{table}.{m.group(1)}" if table else m.group(1)
                notes.setdefault(key, (m.group(2), f.name))
    return notes


def _pattern(path: str) -> re.Pattern:
    p = re.escape(path).replace(re.escape("[]"), "").replace(re.escape("<name>"), r"[^.]+")
    return re.compile(p)


def _rst_text(text: str) -> str:
    return re.sub(r"([\\`*|_<>\[\]])", r"\\\1", text)


def _constraint_text(c: dict) -> str:
    parts = []
    ops = {"gt": ">", "ge": "≥", "lt": "<", "le": "≤"}
    for k, sym in ops.items():
        if k in c:
            parts.append(f"{sym} {c[k]:g}")
    if "choices" in c:
        parts.append("one of " + ", ".join(f'``"{x}"``' for x in c["choices"]))
    if "length" in c:
        parts.append(f"{c['length']} values")
    if c.get("min_length"):
        parts.append(f"at least {c['min_length']} values")
    if c.get("unique"):
        parts.append("distinct")
    return "; ".join(parts)


def _default_text(e: dict) -> str:
    if e["required"] and not e["defaults"]:
        return "required"
    d = sorted(e["defaults"])
    if len(d) > 1:
        return "depends on the file (" + ", ".join(f"``{x}``" for x in d[:3]) + (", …" if len(d) > 3 else "") + ")"
    text = d[0]
    text = "none" if text == "None" else f"``{text}``" if text != "{}" else "empty table"
    return text + (" (required in some files)" if e["required"] else "")


def reference_rst(keys: dict | None = None) -> str:
    """The problem-file reference as reStructuredText (one section and table per problem kind).

    Parameters
    ----------
    keys : dict, optional
        The result of :func:`problem_keys` (default: computed now).

    Returns
    -------
    str
        A complete reST document.
    """
    keys = problem_keys() if keys is None else keys
    shipped = problem_files() if PROBLEMS.is_dir() else []
    kinds = {f: load_problem(f).to_dict()["kind"] for f in shipped}
    lines = [".. This file is generated by periodic_ocp.reference at documentation build time. Do not edit.", "",
             "Problem-file reference", "======================", "",
             "Generated from the readers themselves (see :mod:`periodic_ocp.reference`): every key each",
             "study's validator reads, its type, default and allowed range.  A key not listed is refused",
             "with a one-line error naming it.  The *note* column is the comment a shipped problem file",
             "(``problems/``, ``problems/data/``) writes beside the key — its seed source, unit or",
             "assumption; the readers' module docstrings give the rest.  ``<name>`` is any entry name of a",
             "table of tables (``[cases.<name>]``); ``[]`` an array of tables (``[[...]]``).", ""]
    for kind in sorted(keys):
        title = f'``kind = "{kind}"``'
        lines += [title, "-" * len(title), "", ".. list-table::", "   :header-rows: 1", "   :widths: 24 9 17 20 30", "",
                  "   * - key", "     - type", "     - default", "     - allowed", "     - note"]
        notes = file_notes([f for f, k in kinds.items() if k == kind])
        for path, e in keys[kind].items():
            pat = _pattern(path)
            note = next((f"{_rst_text(n)} (``{src}``)" for k, (n, src) in notes.items() if pat.fullmatch(k)), "")
            lines += [f"   * - ``{path}``", f"     - {e['type']}", f"     - {_default_text(e)}",
                      f"     - {_constraint_text(e['constraints']) or '—'}", f"     - {note}"]
        lines.append("")
    return "\n".join(lines) + "\n"
