"""Parameter sweeps: a progress line per point, a local process pool, and resumable CSV output.

``run_sweep(points, evaluate, csv_path)`` evaluates ``evaluate(point) -> dict`` for every point (a
dict of parameters), appending one CSV row per finished point at once (the point's keys then the
result's).  Rows already in the file are not recomputed, so an interrupted sweep (Ctrl-C) keeps what
it finished and a second run continues it.  ``workers > 1`` runs points in a
:class:`concurrent.futures.ProcessPoolExecutor` on the local cores (``evaluate`` must then be a
picklable top-level function; build expensive models once per process, e.g. with
:func:`functools.lru_cache`).  A distributed engine can be used instead by passing any executor with
the ``concurrent.futures`` interface (e.g. ``dask.distributed.Client().get_executor()``) as
``executor``.
"""
from __future__ import annotations

import csv
import math
import os
import time
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Callable, Iterable

__all__ = ["run_sweep", "read_rows"]


def _key(point: dict, fields) -> tuple:
    return tuple(str(point[f]) for f in fields)


def read_rows(path: Path) -> list[dict]:
    """The rows of a sweep CSV (values as strings converted to float where they parse)."""
    if not Path(path).exists():
        return []
    out = []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            conv = {}
            for k, v in row.items():
                try:
                    conv[k] = float(v)
                except (TypeError, ValueError):
                    conv[k] = v
            out.append(conv)
    return out


def run_sweep(points: Iterable[dict], evaluate: Callable[[dict], dict], csv_path: Path, *, workers: int = 1,
              log: Callable[[str], None] = print, executor: Executor | None = None) -> list[dict]:
    """Evaluate every point not yet in ``csv_path``; return all rows (old and new) in point order.

    A point whose evaluation raises is logged and recorded with an ``error`` column (never silently
    dropped, never a number).
    """
    points = list(points)
    if not points:
        return []
    fields = list(points[0].keys())
    csv_path = Path(csv_path)
    csv_path.parent.mkdir(parents=True, exist_ok=True)
    done = {}
    for row in read_rows(csv_path):
        try:
            done[_key({f: row[f] for f in fields}, fields)] = row
        except KeyError:
            continue

    def norm(p):  # match a point against rows read back as floats
        return _key({f: (float(p[f]) if isinstance(p[f], (int, float)) else p[f]) for f in fields}, fields)

    todo = [p for p in points if norm(p) not in done]
    log(f"sweep {csv_path.name}: {len(points)} points, {len(points) - len(todo)} already done, "
        f"{len(todo)} to run on {workers} worker(s)")
    header = None
    if csv_path.exists() and csv_path.stat().st_size:
        with open(csv_path, newline="") as f:
            header = next(csv.reader(f), None)
    new_rows = []

    def write(point, result):
        nonlocal header
        row = {**point, **result}
        if header is None:
            header = list(row.keys()) + (["error"] if "error" not in row else [])
            with open(csv_path, "w", newline="") as f:
                csv.writer(f).writerow(header)
        extra = [k for k in row if k not in header]
        if extra:  # a result with new keys: widen the file rather than drop them
            with open(csv_path, newline="") as f:
                old = list(csv.DictReader(f))
            header = header + extra
            with open(csv_path, "w", newline="") as f:
                w = csv.DictWriter(f, header)
                w.writeheader()
                w.writerows(old)
        with open(csv_path, "a", newline="") as f:
            csv.writer(f).writerow([row.get(h, "") for h in header])
        new_rows.append(row)

    t0 = time.perf_counter()
    own = None
    try:
        if workers <= 1 and executor is None:
            for i, p in enumerate(todo, 1):
                ts = time.perf_counter()
                try:
                    r = evaluate(p)
                except Exception as exc:  # recorded, not hidden
                    r = {"error": f"{type(exc).__name__}: {exc}"[:300]}
                write(p, r)
                log(f"  [{i}/{len(todo)}] {_fmt(p)} -> {_fmt(r)} ({time.perf_counter() - ts:.1f} s)")
        else:
            pool = executor or ProcessPoolExecutor(max_workers=min(workers, os.cpu_count() or 1))
            own = pool if executor is None else None
            futures = {pool.submit(evaluate, p): p for p in todo}
            for i, fut in enumerate(as_completed(futures), 1):
                p = futures[fut]
                try:
                    r = fut.result()
                except Exception as exc:
                    r = {"error": f"{type(exc).__name__}: {exc}"[:300]}
                write(p, r)
                log(f"  [{i}/{len(todo)}] {_fmt(p)} -> {_fmt(r)}")
    except KeyboardInterrupt:
        log(f"interrupted: {len(new_rows)} new points written to {csv_path}")
        if own is not None:
            own.shutdown(wait=False, cancel_futures=True)
            own = None
        raise
    finally:
        if own is not None:
            own.shutdown()
    log(f"sweep {csv_path.name}: done in {time.perf_counter() - t0:.0f} s")
    rows = {norm(r): r for r in read_rows(csv_path)}
    return [rows.get(norm(p), {**p, "error": "missing"}) for p in points]


def _fmt(d: dict) -> str:
    parts = []
    for k, v in d.items():
        if isinstance(v, float):
            parts.append(f"{k}={v:.4g}" if math.isfinite(v) else f"{k}={v}")
        elif isinstance(v, (int, str)):
            parts.append(f"{k}={v}")
    return ", ".join(parts[:8])
