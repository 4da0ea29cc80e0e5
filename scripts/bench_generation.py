"""CPU time of one generation of the non-gradient search on a problem file's ``ga`` case: the
members' trimmed response solves (population 20 = 20 solves per generation) timed one by one on the
case's rotor, so the full-length run (``--generations``) can be estimated for ``--workers`` cores:
generations × population × CPU per solve / workers (the search's own arithmetic is negligible).

    OMP_NUM_THREADS=1 python scripts/bench_generation.py [--problem problems/ch8_dampers.toml] [--solves 6]
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from periodic_ocp.studies.dampers import load_config  # noqa: E402
from periodic_ocp.studies.semi_active import make_rotor  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--problem", default=str(ROOT / "problems" / "ch8_dampers.toml"))
    ap.add_argument("--elements", type=int, default=None)
    ap.add_argument("--modes", default=None)
    ap.add_argument("--solves", type=int, default=6, help="response solves timed (random members)")
    ap.add_argument("--generations", type=int, default=50)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args(argv)
    problem = load_config(a.problem, a.elements, a.modes)
    case = next(c for c in problem.cases if c.method == "ga")
    w, c = time.perf_counter(), time.process_time()
    sa = make_rotor(problem.config, case)
    sa.baseline()
    sa.evaluate(sa.zero())              # the response NLP built (as the search does before forking)
    print(f"build + baseline: wall {time.perf_counter() - w:.1f} s, CPU {time.process_time() - c:.1f} s")
    rng = np.random.default_rng(0)
    lim = max(abs(v) for i in sa.inputs for v in (i.lower, i.upper) if np.isfinite(v))
    cpu, wall = [], []
    for _ in range(a.solves):
        u, _ = sa.scale_to_limits(rng.uniform(-lim, lim, sa.n_params))
        w, c = time.perf_counter(), time.process_time()
        sa.evaluate(sa.split(u))
        wall.append(time.perf_counter() - w)
        cpu.append(time.process_time() - c)
    per = float(np.median(cpu))
    total = a.generations * case.population * per / a.workers
    print(f"response solve: CPU median {per:.2f} s (min {min(cpu):.2f}, max {max(cpu):.2f}), wall median "
          f"{np.median(wall):.2f} s over {a.solves} random members")
    print(f"one generation ({case.population} members): {case.population * per:.0f} s CPU; "
          f"{a.generations} generations on {a.workers} workers ≈ {total / 60:.1f} min")
    return 0


if __name__ == "__main__":
    import sys as _sys

    from periodic_ocp.core.interrupt import run_main

    _sys.exit(run_main(main))  # Ctrl-C / SIGTERM: one line, exit 130 / 143
