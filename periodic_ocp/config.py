"""Loading and validating problem files (TOML).

A problem file is a TOML document whose top-level ``kind`` names the study type
(``"isolator"``, ``"modes"``, ...).  Each study reads its own keys through a
:class:`Table`, which checks types and ranges as it goes and, at :meth:`Table.done`,
refuses any key it did not read.  Every failure raises :class:`ConfigError` whose
message is a single line naming the offending key, e.g.::

    ch9.toml: isolator.C0_over_m: must be > 0, got -0.4

The CLI turns a :class:`ConfigError` into that line on stderr and exit status 2.

Recording mode: inside ``with recording() as keys:`` every reader call (``Table.float(key, default,
ge=...)`` …) also appends a :class:`KeySpec` (dotted key, type, default, range, choices) to ``keys``,
and the top-level :meth:`Table.done` raises :class:`ReadComplete` once the whole file has been
validated, so a study's ``run`` stops before it computes anything.  The problem-file reference of the
documentation is generated this way from the readers themselves (:mod:`periodic_ocp.reference`).
"""
from __future__ import annotations

import contextvars
import math
import tomllib
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Iterator

__all__ = ["ConfigError", "Table", "load_problem", "problem_from_dict", "KeySpec", "ReadComplete", "recording"]


class _Missing:
    def __repr__(self) -> str:
        return "<required>"


_MISSING = _Missing()

_RECORDER: contextvars.ContextVar = contextvars.ContextVar("periodic_ocp_config_recorder", default=None)


@dataclass(frozen=True)
class KeySpec:
    """One key a reader read: ``path`` (dotted; ``<name>`` for a named table's entries, ``[]`` for an
    array of tables), the reader's ``type``, its ``default`` (``required`` if none) and constraints."""

    path: str
    type: str
    default: Any
    required: bool
    constraints: tuple = ()

    @property
    def table(self) -> str:
        """The dotted path of the table holding the key (``""`` for the top level)."""
        return self.path.rpartition(".")[0]


class ReadComplete(Exception):
    """Raised by the top-level :meth:`Table.done` in :func:`recording` mode with ``stop=True``."""


@contextmanager
def recording(stop: bool = True) -> Iterator[list]:
    """Collect a :class:`KeySpec` for every key read inside the block.

    Parameters
    ----------
    stop : bool
        Raise :class:`ReadComplete` at the top-level :meth:`Table.done` (the file is validated; the
        study's computation must not start).

    Yields
    ------
    list of KeySpec
        Filled as the readers run.
    """
    keys: list = []
    token = _RECORDER.set((keys, stop))
    try:
        yield keys
    finally:
        _RECORDER.reset(token)


class ConfigError(ValueError):
    """A bad problem file.  ``str(err)`` is one line that names the key."""


def _type_name(value: Any) -> str:
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "a table"
    return type(value).__name__


class Table:
    """A validated view of one TOML table.

    Parameters
    ----------
    data : dict
        The raw table.
    where : str
        Dotted path of this table in the file (``""`` for the top level), used in messages.
    source : str
        Name of the file, used as the message prefix.
    """

    def __init__(self, data: dict, where: str = "", source: str = "<problem>"):
        if not isinstance(data, dict):
            raise ConfigError(f"{source}: {where or '<top>'}: expected a table, got {_type_name(data)}")
        self._data = data
        self._where = where
        self._source = source
        self._read: set[str] = set()
        self._schema = where   # the generalised path used by recording mode

    # -- helpers ---------------------------------------------------------------------------
    def _key(self, key: str) -> str:
        return f"{self._where}.{key}" if self._where else key

    def error(self, key: str, message: str) -> ConfigError:
        """A :class:`ConfigError` for ``key`` of this table."""
        return ConfigError(f"{self._source}: {self._key(key)}: {message}")

    def __contains__(self, key: str) -> bool:
        return key in self._data

    def keys(self) -> list[str]:
        return list(self._data)

    def to_dict(self) -> dict:
        """A deep copy of the table's raw data (after ``include`` merging), e.g. for provenance."""
        import copy

        return copy.deepcopy(self._data)

    @property
    def path(self) -> str:
        return self._where

    @property
    def source(self) -> str:
        return self._source

    def _note(self, kind: str, key: str, default: Any, **constraints) -> None:
        rec = _RECORDER.get()
        if rec is None:
            return
        path = f"{self._schema}.{key}" if self._schema else key
        cons = tuple((k, list(v) if k == "choices" else v) for k, v in constraints.items() if v not in (None, 0, False)
                     or (k in ("gt", "ge", "lt", "le") and v is not None))
        rec[0].append(KeySpec(path, kind, None if default is _MISSING else default, default is _MISSING, cons))

    def _sub(self, value: dict, where: str, schema: str) -> "Table":
        t = Table(value, where, self._source)
        t._schema = schema
        return t

    def _get(self, key: str, default: Any) -> Any:
        self._read.add(key)
        if key in self._data:
            return self._data[key]
        if default is _MISSING:
            raise self.error(key, "required key is missing")
        return default

    def _check_range(self, key, value, gt, ge, lt, le):
        if gt is not None and not value > gt:
            raise self.error(key, f"must be > {gt}, got {value}")
        if ge is not None and not value >= ge:
            raise self.error(key, f"must be >= {ge}, got {value}")
        if lt is not None and not value < lt:
            raise self.error(key, f"must be < {lt}, got {value}")
        if le is not None and not value <= le:
            raise self.error(key, f"must be <= {le}, got {value}")

    def _as_float(self, key: str, value: Any) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(key, f"expected a number, got {_type_name(value)} ({value!r})")
        value = float(value)
        if not math.isfinite(value):
            raise self.error(key, f"must be finite, got {value}")
        return value

    # -- scalar readers --------------------------------------------------------------------
    def float(self, key: str, default: Any = _MISSING, *, gt=None, ge=None, lt=None, le=None) -> float:
        """A real number, optionally range-checked."""
        self._note("float", key, default, gt=gt, ge=ge, lt=lt, le=le)
        value = self._get(key, default)
        if value is None and default is None:
            return None
        value = self._as_float(key, value)
        self._check_range(key, value, gt, ge, lt, le)
        return value

    def int(self, key: str, default: Any = _MISSING, *, ge=None, le=None, gt=None, lt=None) -> int:
        """An integer, optionally range-checked."""
        self._note("int", key, default, gt=gt, ge=ge, lt=lt, le=le)
        value = self._get(key, default)
        if value is None and default is None:
            return None
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(key, f"expected an integer, got {_type_name(value)} ({value!r})")
        self._check_range(key, value, gt, ge, lt, le)
        return int(value)

    def str(self, key: str, default: Any = _MISSING, *, choices: Iterable[str] | None = None) -> str:
        """A string, optionally one of ``choices``."""
        choices = None if choices is None else list(choices)
        self._note("str", key, default, choices=choices)
        value = self._get(key, default)
        if value is None and default is None:
            return None
        if not isinstance(value, str):
            raise self.error(key, f"expected a string, got {_type_name(value)} ({value!r})")
        if choices is not None:
            choices = list(choices)
            if value not in choices:
                raise self.error(key, f"must be one of {', '.join(map(repr, choices))}; got {value!r}")
        return value

    def bool(self, key: str, default: Any = _MISSING) -> bool:
        """``true`` or ``false``."""
        self._note("bool", key, default)
        value = self._get(key, default)
        if not isinstance(value, bool):
            raise self.error(key, f"expected true or false, got {_type_name(value)} ({value!r})")
        return value

    # -- list readers ----------------------------------------------------------------------
    def floats(self, key: str, default: Any = _MISSING, *, length: int | None = None,
               min_length: int = 0, gt=None, ge=None, lt=None, le=None) -> list[float]:
        """A list of real numbers, each range-checked."""
        self._note("list of floats", key, default, length=length, min_length=min_length, gt=gt, ge=ge, lt=lt, le=le)
        value = self._get(key, default)
        if not isinstance(value, list):
            raise self.error(key, f"expected a list of numbers, got {_type_name(value)} ({value!r})")
        if length is not None and len(value) != length:
            raise self.error(key, f"expected {length} values, got {len(value)}")
        if len(value) < min_length:
            raise self.error(key, f"expected at least {min_length} values, got {len(value)}")
        out = []
        for i, v in enumerate(value):
            sub = f"{key}[{i}]"
            out.append(self._as_float(sub, v))
            self._check_range(sub, out[-1], gt, ge, lt, le)
        return out

    def ints(self, key: str, default: Any = _MISSING, *, min_length: int = 0, ge=None, le=None,
             unique: bool = False) -> list[int]:
        """A list of integers, each range-checked."""
        self._note("list of ints", key, default, min_length=min_length, ge=ge, le=le, unique=unique)
        value = self._get(key, default)
        if not isinstance(value, list):
            raise self.error(key, f"expected a list of integers, got {_type_name(value)} ({value!r})")
        if len(value) < min_length:
            raise self.error(key, f"expected at least {min_length} values, got {len(value)}")
        out = []
        for i, v in enumerate(value):
            if isinstance(v, bool) or not isinstance(v, int):
                raise self.error(f"{key}[{i}]", f"expected an integer, got {_type_name(v)} ({v!r})")
            self._check_range(f"{key}[{i}]", v, None, ge, None, le)
            out.append(int(v))
        if unique and len(set(out)) != len(out):
            raise self.error(key, f"values must be distinct, got {out}")
        return out

    def strs(self, key: str, default: Any = _MISSING, *, choices: Iterable[str] | None = None) -> list[str]:
        """A list of strings, each optionally one of ``choices``."""
        choices = None if choices is None else list(choices)
        self._note("list of strs", key, default, choices=choices)
        value = self._get(key, default)
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise self.error(key, f"expected a list of strings, got {value!r}")
        if choices is not None:
            choices = list(choices)
            for v in value:
                if v not in choices:
                    raise self.error(key, f"each entry must be one of {', '.join(map(repr, choices))}; got {v!r}")
        return list(value)

    # -- nested tables ---------------------------------------------------------------------
    def table(self, key: str, default: Any = _MISSING) -> "Table":
        """A sub-table; with ``default={}`` a missing table reads as empty."""
        self._note("table", key, default)
        value = self._get(key, default)
        if not isinstance(value, dict):
            raise self.error(key, f"expected a table, got {_type_name(value)}")
        return self._sub(value, self._key(key), self._skey(key))

    def tables(self, key: str, default: Any = _MISSING) -> list["Table"]:
        """An array of tables (``[[key]]`` in TOML)."""
        self._note("array of tables", key, default)
        value = self._get(key, default)
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            raise self.error(key, "expected an array of tables ([[...]])")
        return [self._sub(v, f"{self._key(key)}[{i}]", f"{self._skey(key)}[]") for i, v in enumerate(value)]

    def named_tables(self, key: str, default: Any = _MISSING) -> dict[str, "Table"]:
        """A table whose every entry is itself a table, e.g. ``[cases.name]``."""
        self._note("table of tables", key, default)
        value = self._get(key, default)
        if not isinstance(value, dict):
            raise self.error(key, f"expected a table, got {_type_name(value)}")
        out = {}
        for name, sub in value.items():
            if not isinstance(sub, dict):
                raise ConfigError(f"{self._source}: {self._key(key)}.{name}: expected a table, got {_type_name(sub)}")
            out[name] = self._sub(sub, f"{self._key(key)}.{name}", f"{self._skey(key)}.<name>")
        return out

    def _skey(self, key: str) -> str:
        return f"{self._schema}.{key}" if self._schema else key

    def done(self) -> None:
        """Refuse every key that was not read (in :func:`recording` mode the top level then raises
        :class:`ReadComplete`)."""
        unknown = [k for k in self._data if k not in self._read]
        if unknown:
            k = unknown[0]
            raise self.error(k, "unknown key" + (f" (also unknown: {', '.join(unknown[1:])})" if len(unknown) > 1 else ""))
        rec = _RECORDER.get()
        if rec is not None and rec[1] and self._where == "":
            raise ReadComplete(self._source)


def _deep_merge(base: dict, over: dict) -> dict:
    out = dict(base)
    for k, v in over.items():
        out[k] = _deep_merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def _read_toml(path: Path, chain: tuple = ()) -> dict:
    """A TOML file with its ``include = [...]`` files merged underneath (paths relative to it)."""
    if not path.exists():
        where = f" (included from {chain[-1]})" if chain else ""
        raise ConfigError(f"{path}: file not found{where}")
    if path.is_dir():
        raise ConfigError(f"{path}: is a directory, expected a TOML problem file")
    if path.resolve() in chain:
        raise ConfigError(f"{path}: include: circular include")
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: invalid TOML: {exc}".replace("\n", " ")) from None
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not a UTF-8 text file") from None
    inc = data.pop("include", [])
    if isinstance(inc, str):
        inc = [inc]
    if not isinstance(inc, list) or not all(isinstance(i, str) for i in inc):
        raise ConfigError(f"{path}: include: expected a file name or a list of file names")
    merged: dict = {}
    for name in inc:
        merged = _deep_merge(merged, _read_toml(path.parent / name, chain + (path.resolve(),)))
    return _deep_merge(merged, data)


def load_problem(path: str | Path) -> Table:
    """Read a TOML problem file into a top-level :class:`Table`.

    A top-level ``include = ["data/rotor.toml", ...]`` merges shared data files (paths relative to
    the including file) underneath the file's own keys, which override them table by table.
    Missing files and TOML syntax errors raise :class:`ConfigError`.
    """
    path = Path(path)
    table = Table(_read_toml(path), "", str(path))
    table.base_dir = path.parent
    return table


def problem_from_dict(data: dict, source: str = "<built-in>") -> Table:
    """Wrap an in-memory problem (e.g. the built-in default) as a :class:`Table`."""
    table = Table(data, "", source)
    table.base_dir = Path.cwd()
    return table
