"""Long runs stop when asked and resume exactly (issue 13): real child processes and signals, each
bounded in time, on the ~0.7 s isolator points of ``sweep_child.py``; the runner's bookkeeping
(de-duplication, torn lines, fingerprints, time limits) on pure functions."""
import csv
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from periodic_ocp.core.interrupt import Interrupted
from periodic_ocp.studies.sweep import read_rows, run_sweep

HERE = Path(__file__).resolve().parent
CHILD = HERE / "sweep_child.py"
ENV = {**os.environ, "OMP_NUM_THREADS": "1"}
NUMBERS = ("limit", "support_rms", "objective", "iterations")


def _start(csv_path, workers, log, *extra):
    return subprocess.Popen([sys.executable, str(CHILD), str(csv_path), str(workers), str(log), *map(str, extra)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=ENV)


def _data_rows(path) -> int:
    return max(0, len(Path(path).read_text().splitlines()) - 1) if Path(path).exists() else 0


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def _log(path) -> list:
    return [ln.split() for ln in Path(path).read_text().splitlines()] if Path(path).exists() else []


def _interrupt_after_rows(tmp_path, sig, workers, rows=2):
    """Start the sweep, wait for ``rows`` finished rows, send ``sig``; return (rc, stop time, output)."""
    f, log = tmp_path / "s.csv", tmp_path / "s.log"
    proc = _start(f, workers, log)
    t_end = time.monotonic() + 60
    while _data_rows(f) < rows and proc.poll() is None and time.monotonic() < t_end:
        time.sleep(0.05)
    assert proc.poll() is None, proc.communicate()[0]
    time.sleep(0.3)                      # well inside the next point's solve
    t0 = time.monotonic()
    proc.send_signal(sig)
    out, _ = proc.communicate(timeout=30)
    return proc.returncode, time.monotonic() - t0, out, f, log


@pytest.mark.parametrize("sig, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
@pytest.mark.parametrize("workers", [1, 2])
def test_signal_stops_the_sweep_within_seconds(tmp_path, sig, status, workers):
    rc, stop_s, out, f, log = _interrupt_after_rows(tmp_path, sig, workers)
    print(f"{signal.Signals(sig).name}, {workers} worker(s): stopped {stop_s:.2f} s after the signal")
    assert rc == status, out
    assert stop_s < 5.0, out
    line = [ln for ln in out.splitlines() if ln.startswith("interrupted:")]
    assert len(line) == 1 and str(f) in line[0], out
    rows = read_rows(f)
    finished = {float(x[1]) for x in _log(log) if x[0] == "finish"}
    started = {float(x[1]) for x in _log(log) if x[0] == "start"}
    assert {r["limit"] for r in rows} == finished     # every finished point has its row, nothing else
    assert started - finished                          # ... and a point was interrupted mid-solve
    assert all(r["error"] == "" for r in rows)
    time.sleep(0.2)
    assert not [int(x[2]) for x in _log(log) if _alive(int(x[2]))]   # no orphaned worker


def test_interrupt_then_resume_equals_an_uninterrupted_run(tmp_path):
    ref_dir = tmp_path / "ref"
    ref_dir.mkdir()
    proc = _start(ref_dir / "s.csv", 2, ref_dir / "s.log")
    proc.communicate(timeout=60)
    assert proc.returncode == 0
    rc, _, out, f, log = _interrupt_after_rows(tmp_path, signal.SIGINT, 2, rows=3)
    assert rc == 130, out
    proc = _start(f, 2, log)
    out2, _ = proc.communicate(timeout=60)
    assert proc.returncode == 0 and "already done" in out2, out2
    ref = {r["limit"]: r for r in read_rows(ref_dir / "s.csv")}
    got = {r["limit"]: r for r in read_rows(f)}
    assert sorted(got) == sorted(ref) and len(read_rows(f)) == len(ref)
    for k in ref:
        for c in NUMBERS:
            assert math.isclose(got[k][c], ref[k][c], rel_tol=1e-10, abs_tol=1e-12), (k, c)
    finishes = [float(x[1]) for x in _log(log) if x[0] == "finish"]
    assert sorted(finishes) == sorted(ref)            # each point solved to the end exactly once


def test_a_worker_killed_mid_point_is_an_error_row_and_the_sweep_finishes(tmp_path):
    f, log = tmp_path / "k.csv", tmp_path / "k.log"
    proc = _start(f, 2, log, 0.5)
    out, _ = proc.communicate(timeout=60)
    assert proc.returncode == 0, out
    rows = {r["limit"]: r for r in read_rows(f)}
    assert len(rows) == 6
    assert "worker died" in rows[0.5]["error"]
    assert all(r["error"] == "" and r["support_rms"] > 0 for k, r in rows.items() if k != 0.5)


# -- bookkeeping on pure functions --------------------------------------------------------------
def square(p):
    return {"y": p["x"] ** 2}


def slow_square(p):
    if p["x"] == 2.0:
        time.sleep(30)
    return {"y": p["x"] ** 2}


def test_duplicate_points_run_once(tmp_path):
    calls = []

    def counting(p):
        calls.append(p["x"])
        return square(p)

    pts = [{"x": 1.0}, {"x": 2.0}, {"x": 1.0}, {"x": 0.1 + 0.2}, {"x": 0.3}]   # 0.1 + 0.2 != 0.3 in binary
    rows = run_sweep(pts, counting, tmp_path / "d.csv", log=lambda m: None)
    assert calls == [1.0, 2.0, 0.1 + 0.2]
    assert [r["y"] for r in rows] == [1.0, 4.0, 1.0, pytest.approx(0.09), pytest.approx(0.09)]
    assert len(read_rows(tmp_path / "d.csv")) == 3


def test_a_torn_last_line_is_dropped_with_a_warning_and_recomputed(tmp_path):
    f = tmp_path / "t.csv"
    run_sweep([{"x": 1.0}, {"x": 2.0}], square, f, log=lambda m: None)
    text = f.read_text()
    f.write_text(text[: text.rindex("\n", 0, len(text) - 1) + 6])   # the last row cut mid-write
    calls = []
    with pytest.warns(RuntimeWarning, match="torn last line"):
        rows = run_sweep([{"x": 1.0}, {"x": 2.0}], lambda p: calls.append(p["x"]) or square(p), f, log=lambda m: None)
    assert calls == [2.0]
    assert [r["y"] for r in rows] == [1.0, 4.0] and len(read_rows(f)) == 2


def test_rows_of_a_changed_problem_file_are_recomputed(tmp_path):
    prob = tmp_path / "p.toml"
    prob.write_text('kind = "isolator"\n[system]\nm = 1.0\n')
    pts = [{"problem": str(prob), "x": 3.0}]
    run_sweep(pts, square, tmp_path / "f.csv", log=lambda m: None)
    calls = []
    run_sweep(pts, lambda p: calls.append(1) or square(p), tmp_path / "f.csv", log=lambda m: None)
    assert calls == []                                 # same file: read back
    prob.write_text('kind = "isolator"\n[system]\nm = 2.0\n')
    with pytest.warns(RuntimeWarning, match="changed problem file"):
        run_sweep(pts, lambda p: calls.append(1) or square(p), tmp_path / "f.csv", log=lambda m: None)
    assert calls == [1] and len(read_rows(tmp_path / "f.csv")) == 1


def test_a_point_over_its_time_limit_is_recorded_as_timed_out(tmp_path):
    t0 = time.monotonic()
    rows = run_sweep([{"x": 1.0}, {"x": 2.0}, {"x": 3.0}], slow_square, tmp_path / "o.csv", workers=2,
                     timeout=1.0, log=lambda m: None)
    assert time.monotonic() - t0 < 15
    assert "timed out" in rows[1]["error"]
    assert rows[0]["y"] == 1.0 and rows[2]["y"] == 9.0


def test_interrupt_propagates_through_the_controllers():
    from periodic_ocp.control.search import nongradient_search
    from periodic_ocp.control.tmatrix import identify_by_perturbation
    from periodic_ocp.core.solver import SolveError

    def plant(u):
        raise Interrupted(signal.SIGINT)

    with pytest.raises(Interrupted):
        nongradient_search(plant, 2, 1.0, population=4, generations=1, failures=(SolveError,))
    with pytest.raises(Interrupted):
        identify_by_perturbation(plant, [0.0, 0.0], 0.1)


SOLVER_CHILD = r'''
import os, signal, sys, threading, time
import casadi as ca, numpy as np
from periodic_ocp.core import interrupt
from periodic_ocp.core.solver import IpoptOptions, NlpSolver
interrupt.install()
N = 3000
x = ca.SX.sym("x", N)
nlp = {"x": x, "f": ca.sum1(100 * (x[1:] - x[:-1] ** 2) ** 2 + (1 - x[:-1]) ** 2)}
s = NlpSolver(nlp, IpoptOptions(tol=1e-30, max_iter=100000), "rosenbrock")
s._solver("mumps", False); s._solver("spral", False)
sig = getattr(signal, sys.argv[1])
threading.Timer(1.0, os.kill, (os.getpid(), sig)).start()
t0 = time.monotonic()
try:
    s.solve(np.full(N, -1.2), -np.inf, np.inf, [], [])
except interrupt.Interrupted as exc:
    print(f"Interrupted {exc.signum} after {time.monotonic() - t0:.2f} s")
    sys.exit(interrupt.exit_status(exc))
print("no interrupt")
'''


@pytest.mark.parametrize("sig, status", [("SIGINT", 130), ("SIGTERM", 143)])
def test_an_interrupted_ipopt_solve_raises_at_once_without_the_fallback(sig, status):
    out = subprocess.run([sys.executable, "-c", SOLVER_CHILD, sig], capture_output=True, text=True, timeout=60,
                         env={**ENV, "PYTHONPATH": str(HERE.parent)})
    assert out.returncode == status, out.stdout + out.stderr
    wall = float(out.stdout.split("after")[1].split()[0])
    assert wall < 3.0, out.stdout                      # no second (fallback) solve after the signal


def test_cli_run_stops_on_sigterm(tmp_path):
    proc = subprocess.Popen([sys.executable, "-m", "periodic_ocp.cli", "run", str(HERE.parent / "problems" /
                            "ch9_isolator.toml"), "--out", str(tmp_path)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env={**ENV, "PYTHONPATH": str(HERE.parent)})
    t_end = time.monotonic() + 60
    out = ""
    while "[2/" not in out and time.monotonic() < t_end and proc.poll() is None:
        out += proc.stdout.readline()
    t0 = time.monotonic()
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 143, err
    assert time.monotonic() - t0 < 5.0
    assert err.strip().splitlines()[-1].startswith("interrupted")


def _sleep_and_mark(path: str, i: int) -> int:
    time.sleep(0.3)
    with open(path, "a") as f:
        f.write(f"{i}\n")
    return i


def test_an_interrupt_cancels_the_dask_futures(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    from periodic_ocp.studies.execute import run_tasks

    marks = tmp_path / "marks"

    def on_done(i, res, err):
        raise Interrupted(signal.SIGINT)              # Ctrl-C while the first result is handled

    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        with pytest.raises(Interrupted):
            run_tasks(_sleep_and_mark, [(str(marks), i) for i in range(10)], on_done,
                      executor=client.get_executor())
        time.sleep(1.5)                                # five more tasks would have run by now
        ran = marks.read_text().split()
        assert len(ran) <= 2, ran                     # the first, at most the one already started
        assert not client.processing()[next(iter(client.processing()))]


def test_a_torn_header_starts_the_file_afresh(tmp_path):
    f = tmp_path / "h.csv"
    f.write_text("x,y,err")                           # killed while writing the header
    with pytest.warns(RuntimeWarning, match="torn last line"):
        rows = run_sweep([{"x": 1.0}], square, f, log=lambda m: None)
    assert rows[0]["y"] == 1.0 and f.read_text().splitlines()[0] == "x,y,error,fingerprint"
