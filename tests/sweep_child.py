"""A small isolator sweep run as a child process by ``test_interrupts.py`` (each point the same OCP of
problems/ch9_isolator.toml solved REPEATS times — the stiffness device, free u(t), total-force
objective — so a point lasts ~0.5–1 s: one OCP became ~0.15 s, shorter than the tests' wait
before their signal).

``python tests/sweep_child.py CSV WORKERS LOG [KILL_AT]``: every point appends ``start <limit> <pid>``
and ``finish <limit> <pid>`` to LOG; a point whose limit equals KILL_AT SIGKILLs its own worker
0.2 s into its solve (a native crash)."""
import os
import signal
import sys
import threading
from functools import lru_cache
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from periodic_ocp.core import interrupt  # noqa: E402
from periodic_ocp.studies.sweep import run_sweep  # noqa: E402

PROBLEM = str(ROOT / "problems" / "ch9_isolator.toml")
LIMITS = (0.4, 0.45, 0.5, 0.55, 0.6, 0.65)
REPEATS = 5


@lru_cache(maxsize=1)
def _model():
    from periodic_ocp.config import load_problem
    from periodic_ocp.studies.isolator import read_problem

    cfg = read_problem(load_problem(PROBLEM))
    return cfg, cfg["system"].with_device("stiffness")


def _note(log: str, what: str, limit: float) -> None:
    with open(log, "a") as f:
        f.write(f"{what} {limit} {os.getpid()}\n")


def evaluate(point: dict) -> dict:
    from periodic_ocp.studies.isolator import run_ocp

    cfg, p = _model()
    _note(point["log"], "start", point["limit"])
    if point["limit"] == point["kill_at"]:
        threading.Timer(0.2, os.kill, (os.getpid(), signal.SIGKILL)).start()
    case = dict(name="x", device="stiffness", method="ocp_free", objective="total_force",
                limit=point["limit"], free_degree=1, zero_mean=False)
    for _ in range(REPEATS):   # deterministic: the same answer each time
        r = run_ocp(case, p, cfg["grid"], cfg["solver"], 256)
    _note(point["log"], "finish", point["limit"])
    return dict(support_rms=r["support_rms"], objective=r["objective_value"], iterations=r["solver"]["iterations"])


def points(log: str, kill_at: float = -1.0) -> list:
    return [dict(problem=PROBLEM, limit=lim, log=log, kill_at=kill_at) for lim in LIMITS]


def main(argv):
    csv_path, workers, log = argv[0], int(argv[1]), argv[2]
    kill_at = float(argv[3]) if len(argv) > 3 else -1.0
    run_sweep(points(log, kill_at), evaluate, Path(csv_path), workers=workers, log=lambda m: print(m, flush=True))
    return 0


if __name__ == "__main__":
    sys.exit(interrupt.run_main(main, sys.argv[1:]))
