"""The one way to load and vary a study problem: a frozen, validated :class:`RotorProblem`.

A problem is its merged TOML data (``include`` files resolved) and a source name.  It is validated
when it is made, by the reader of its ``kind`` (``semi_active``, ``rotor``, ``isolator``, ``flap_control``), and every
variant is made by :meth:`RotorProblem.with_overrides`, which edits the *data* and validates again —
so a variant is exactly what the same problem file with those values would give (bad values give the
same one-line :class:`~periodic_ocp.config.ConfigError` naming the key).  There is no way to change a
validated configuration after the fact.

Overrides are dotted keys, ``{"flight.mu": 0.3, "grid.n_elements": 24}``; a callable value is applied
to the old value (``{"blade.root_element.EIy": lambda v: 0.75 * v}``), ``None`` deletes the key, a dict
value replaces the whole table (``{"cases": {...}}``).

A problem pickles as its data and source only (the validated configuration is rebuilt on the other
side), so it is the one argument a worker process needs — under fork, forkserver and spawn alike.
"""
from __future__ import annotations

import copy
import hashlib
import importlib
import json
from pathlib import Path
from typing import Any, Mapping

from ..config import ConfigError, load_problem, problem_from_dict

__all__ = ["RotorProblem", "READERS"]

#: problem kind -> "module:function" reading a validated configuration from a Table
READERS = {
    "semi_active": "periodic_ocp.studies.semi_active:read_problem",
    "rotor": "periodic_ocp.studies.rotor:read_problem",
    "isolator": "periodic_ocp.studies.isolator:read_problem",
    "flap_control": "periodic_ocp.studies.flap:read_problem",
}
READERS["flap_placement"] = "periodic_ocp.studies.flap_placement:read_problem"


def _reader(kind: str):
    module, func = READERS[kind].split(":")
    return getattr(importlib.import_module(module), func)


def _apply(data: dict, changes: Mapping[str, Any], source: str) -> dict:
    out = copy.deepcopy(data)
    for key, value in changes.items():
        *path, last = key.split(".")
        t = out
        for k in path:
            t = t.setdefault(k, {})
            if not isinstance(t, dict):
                raise ConfigError(f"{source}: {key}: {k} is not a table")
        if value is None:
            t.pop(last, None)
        elif callable(value):
            if last not in t:
                raise ConfigError(f"{source}: {key}: required key is missing")
            t[last] = value(t[last])
        else:
            t[last] = copy.deepcopy(value)
    return out


class RotorProblem:
    """A validated study problem (immutable).

    Build with :meth:`load` (a problem file) or :meth:`from_dict`; vary with :meth:`with_overrides`.
    ``config`` is the validated configuration of the problem's kind (for ``semi_active``: the dict of
    :func:`~periodic_ocp.studies.semi_active.read_problem`, with its list of :class:`~.case.Case`).
    """

    __slots__ = ("_json", "_source", "_config")

    def __init__(self, data: Mapping, source: str = "<built-in>"):
        object.__setattr__(self, "_json", json.dumps(data))   # file order kept (case order)
        object.__setattr__(self, "_source", str(source))
        table = problem_from_dict(self.data, self._source)
        kind = table.str("kind", choices=list(READERS))
        object.__setattr__(self, "_config", _reader(kind)(table))

    def __setattr__(self, name, value):
        raise AttributeError("RotorProblem is immutable; use with_overrides(...)")

    def __reduce__(self):
        return (RotorProblem, (json.loads(self._json), self._source))

    def __eq__(self, other) -> bool:
        return isinstance(other, RotorProblem) and other.fingerprint == self.fingerprint

    def __hash__(self) -> int:
        return hash(self.fingerprint)

    def __repr__(self) -> str:
        return f"RotorProblem({self._source!r}, kind={self.kind!r}, {self.fingerprint[:10]})"

    # -- construction -------------------------------------------------------------------------
    @classmethod
    def load(cls, path: str | Path, overrides: Mapping[str, Any] | None = None) -> "RotorProblem":
        """The problem file ``path`` (its includes merged), validated; optional ``overrides``.

        Parameters
        ----------
        path : str or Path
            A TOML problem file.
        overrides : mapping, optional
            Dotted keys applied to the data before validation (as :meth:`with_overrides`).

        Returns
        -------
        RotorProblem
        """
        data = load_problem(path).to_dict()
        return cls(_apply(data, overrides, str(path)) if overrides else data,
                   f"{path} (modified)" if overrides else str(path))

    @classmethod
    def from_dict(cls, data: Mapping, source: str = "<built-in>") -> "RotorProblem":
        return cls(data, source)

    @classmethod
    def of(cls, problem) -> "RotorProblem":
        """``problem`` itself if it is a RotorProblem, else the RotorProblem of a loaded
        :class:`~periodic_ocp.config.Table` (what the CLI's study runners receive)."""
        return problem if isinstance(problem, cls) else cls.from_dict(problem.to_dict(), problem.source)

    def with_overrides(self, changes: Mapping[str, Any] | None = None, **tables) -> "RotorProblem":
        """A new problem with dotted-key ``changes`` (and whole ``tables``, e.g. ``cases={...}``)
        applied to the data, validated again.

        Parameters
        ----------
        changes : mapping, optional
            ``{"flight.mu": 0.3, "grid.n_elements": 24}``; a callable value is applied to the old
            value, ``None`` deletes the key, a dict replaces the whole table.
        **tables
            Whole top-level tables, e.g. ``cases={...}``.

        Returns
        -------
        RotorProblem
            The variant (``self`` when nothing changes); a bad value raises the same one-line
            :class:`~periodic_ocp.config.ConfigError` as the problem file would.

        Examples
        --------
        >>> import periodic_ocp as po
        >>> p = po.load("problems/ch8_dampers.toml")
        >>> q = p.with_overrides({"flight.mu": 0.3, "grid.n_elements": lambda n: n // 2})
        >>> q.config["mu"], q.config["grid"].n_elements, p.config["grid"].n_elements
        (0.3, 24, 48)
        """
        changes = dict(changes or {})
        changes.update(tables)
        if not changes:
            return self
        src = self._source if self._source.endswith("(modified)") else f"{self._source} (modified)"
        return RotorProblem(_apply(self.data, changes, self._source), src)

    # -- views --------------------------------------------------------------------------------
    @property
    def data(self) -> dict:
        """A deep copy of the merged problem data."""
        return json.loads(self._json)

    @property
    def source(self) -> str:
        return self._source

    @property
    def kind(self) -> str:
        return json.loads(self._json)["kind"]

    @property
    def config(self) -> dict:
        """The validated configuration (a shallow copy; its values are frozen dataclasses)."""
        return dict(self._config)

    @property
    def cases(self) -> list:
        """The problem file's cases, in file order."""
        return list(self._config["cases"])

    @property
    def fingerprint(self) -> str:
        """SHA-1 of the canonical data (comments, layout and include structure do not count)."""
        return hashlib.sha1(json.dumps(self.data, sort_keys=True).encode()).hexdigest()

    def physics_fingerprint(self) -> str:
        """SHA-1 of the data without ``cases`` and ``title``: equal for problems whose cases share a
        model, so a finished case stays valid when other cases are added to the file."""
        d = self.data
        d.pop("cases", None)
        d.pop("title", None)
        return hashlib.sha1(json.dumps(d, sort_keys=True).encode()).hexdigest()
