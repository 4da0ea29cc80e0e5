"""Parameter sweeps: ``run_sweep(points, evaluate, csv_path)`` — the CSV front end of the one study
runner (:func:`~.execute.run_tasks`: this process, a local pool or any executor; interrupts,
crashed workers and time limits handled there, as for :func:`~.runner.run_cases`).

``evaluate(point) -> dict`` runs for every point (a dict of parameters); each finished point is
appended at once as one CSV row (the point's keys, the result's, ``error`` and ``fingerprint``).
Resume is exact:

* points are de-duplicated before they run (values compared to 12 significant digits), so a
  refinement stage that revisits a grid point reads it instead of solving it again;
* a row is reused only if its ``fingerprint`` matches: the SHA-1 of the merged data of the point's
  ``problem`` file (the same as :attr:`~.problem.RotorProblem.fingerprint`), so an edited problem
  file recomputes its rows (the stale ones are dropped from the file, with a warning) instead of
  mixing old and new;
* a torn last line (a process killed mid-write) is dropped from the file with a warning, and that
  point is computed again.

``workers > 1`` runs the points on a local process pool (``evaluate`` must then be a picklable
top-level function; build expensive models once per process, e.g. with :func:`functools.lru_cache`);
``executor`` takes any ``concurrent.futures`` executor (``dask.distributed.Client().get_executor()``);
``timeout`` (s) records a point that runs longer as timed out.  On Ctrl-C/SIGTERM the sweep stops,
says how many points finished and in which file, and re-raises the interrupt.
"""
from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import time
import warnings
from concurrent.futures import Executor
from functools import lru_cache
from pathlib import Path
from typing import Callable, Iterable

from .execute import run_tasks

__all__ = ["run_sweep", "read_rows", "point_fingerprint"]


def _value_key(v) -> str:
    return f"{v:.12g}" if isinstance(v, float) else str(v)


def _key(point: dict, fields) -> tuple:
    return tuple(_value_key(_number(point.get(f, ""))) for f in fields)


def _number(v):
    if v is None:
        return ""      # written as an empty cell
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, (int, float)):
        return float(v)
    try:
        return float(v)
    except (TypeError, ValueError):
        return v


@lru_cache(maxsize=64)
def _file_fingerprint(path: str, mtime_ns: int) -> str:
    from ..config import load_problem

    return hashlib.sha1(json.dumps(load_problem(path).to_dict(), sort_keys=True).encode()).hexdigest()


def point_fingerprint(point: dict) -> str:
    """The fingerprint of the point's ``problem`` file (its merged data, includes resolved), or ``""``
    when the point names no problem file."""
    p = point.get("problem")
    if not isinstance(p, (str, Path)) or not Path(p).is_file():
        return ""
    return _file_fingerprint(str(Path(p).resolve()), Path(p).stat().st_mtime_ns)


def _convert(row: dict) -> dict:
    conv = {}
    for k, v in row.items():
        try:
            conv[k] = float(v)
        except (TypeError, ValueError):
            conv[k] = v
    return conv


def _load(path: Path, log) -> tuple[list | None, list[dict]]:
    """Header and rows of a sweep CSV; a torn last line is dropped from the file with a warning."""
    if not path.exists() or not path.stat().st_size:
        return None, []
    text = path.read_text()
    lines = text.splitlines(keepends=True)
    table = list(csv.reader(io.StringIO(text)))
    header, body = table[0], table[1:]
    torn = (not text.endswith("\n")) or (body and len(body[-1]) != len(header))
    if torn:
        msg = f"{path}: dropped a torn last line (a run stopped mid-write); that point is computed again"
        warnings.warn(msg, RuntimeWarning, stacklevel=3)
        log(f"warning: {msg}")
        path.write_text("".join(lines[:-1]))
        if len(lines) <= 1:          # the header itself was torn
            return None, []
        body = body[:-1]
    return header, [_convert(dict(zip(header, r))) for r in body]


def read_rows(path: Path) -> list[dict]:
    """The rows of a sweep CSV (values converted to float where they parse)."""
    return _load(Path(path), lambda m: None)[1]


def _line(values) -> str:
    buf = io.StringIO()
    csv.writer(buf).writerow(values)
    return buf.getvalue()


def run_sweep(points: Iterable[dict], evaluate: Callable[[dict], dict], csv_path: Path, *, workers: int = 1,
              log: Callable[[str], None] = print, executor: Executor | None = None,
              timeout: float | None = None) -> list[dict]:
    """Evaluate every point not yet in ``csv_path``; return all rows (old and new) in point order.

    A point whose evaluation raises (or whose worker died, or that timed out) is logged and recorded
    with an ``error`` column — never silently dropped, never a number.
    """
    points = list(points)
    if not points:
        return []
    fields = list(points[0].keys())
    csv_path = Path(csv_path)
    csv_path.parent.mkdir(parents=True, exist_ok=True)
    header, old = _load(csv_path, log)
    unique: dict = {}
    for p in points:
        unique.setdefault(_key(p, fields), p)
    fps = {k: point_fingerprint(p) for k, p in unique.items()}
    done, stale = {}, 0
    keep = []
    for row in old:
        k = _key(row, fields) if all(f in row for f in fields) else None
        if k in fps and str(row.get("fingerprint") or "") != fps[k]:
            stale += 1
            continue
        keep.append(row)
        if k is not None:
            done[k] = row
    if stale:
        msg = f"{csv_path}: {stale} row(s) of a changed problem file dropped; they are computed again"
        warnings.warn(msg, RuntimeWarning, stacklevel=2)
        log(f"warning: {msg}")
        with open(csv_path, "w", newline="") as f:
            w = csv.DictWriter(f, header)
            w.writeheader()
            w.writerows({h: r.get(h, "") for h in header} for r in keep)
    todo = [(k, p) for k, p in unique.items() if k not in done]
    n_dup = len(points) - len(unique)
    log(f"sweep {csv_path.name}: {len(unique)} points{f' ({n_dup} duplicates merged)' if n_dup else ''}, "
        f"{len(unique) - len(todo)} already done, {len(todo)} to run on {workers} worker(s)")
    new_rows: list = []

    def write(i: int, result, error: str | None):
        nonlocal header
        k, p = todo[i]
        row = {**p, **(result or {}), "error": error or (result or {}).get("error", ""), "fingerprint": fps[k]}
        if header is None:
            header = list(row.keys())
            csv_path.write_text(_line(header))
        extra = [c for c in row if c not in header]
        if extra:  # a result with new keys: widen the file rather than drop them
            rows = read_rows(csv_path)
            header = header + extra
            with open(csv_path, "w", newline="") as f:
                w = csv.DictWriter(f, header)
                w.writeheader()
                w.writerows({h: r.get(h, "") for h in header} for r in rows)
        with open(csv_path, "a", newline="") as f:
            f.write(_line([row.get(h, "") for h in header]))   # one write per row
        new_rows.append(row)
        done[k] = row
        log(f"  [{len(new_rows)}/{len(todo)}] {_fmt(p)} -> " + (f"error: {error}" if error else _fmt(result)))

    t0 = time.perf_counter()
    try:
        run_tasks(evaluate, [(p,) for _, p in todo], write, executor=executor, workers=workers, timeout=timeout)
    except KeyboardInterrupt:
        log(f"interrupted: {len(unique) - len(todo) + len(new_rows)} of {len(unique)} points finished "
            f"({len(new_rows)} in this run); their rows are in {csv_path}")
        raise
    rows = {_key(r, fields): r for r in read_rows(csv_path) if all(f in r for f in fields)}
    out = [rows.get(_key(p, fields), {**p, "error": "missing"}) for p in points]
    n_err = sum(1 for r in out if r.get("error"))
    log(f"sweep {csv_path.name}: done in {time.perf_counter() - t0:.0f} s"
        + (f"; {n_err} of {len(out)} points FAILED (their rows carry the error)" if n_err else ""))
    return out


def _fmt(d: dict) -> str:
    parts = []
    for k, v in d.items():
        if isinstance(v, float):
            parts.append(f"{k}={v:.4g}" if math.isfinite(v) else f"{k}={v}")
        elif isinstance(v, (int, str)):
            parts.append(f"{k}={v}")
    return ", ".join(parts[:8])
