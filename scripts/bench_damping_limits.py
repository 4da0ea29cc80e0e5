"""Before/after of the damping-limit study in one process: one rotor per limit, each OCP from the
baseline (before) vs one rotor per input set with every limit a per-solve bound on the same NLP, each
OCP warm-started from the previous limit's optimum (after).  Prints wall and CPU time of both and the
largest relative Jz difference per case (the same optimum to IPOPT's tolerance is the check).

    OMP_NUM_THREADS=1 python scripts/bench_damping_limits.py [--elements 24 --modes 2F/2L/2T --limits 0.4 0.6 0.8]
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from periodic_ocp.studies import semi_active  # noqa: E402
from periodic_ocp.studies.dampers import load_config  # noqa: E402
from periodic_ocp.studies.runner import run_cases  # noqa: E402


def timed(problem, cases):
    semi_active.ADAPTER.identifications.clear()
    w, c = time.perf_counter(), time.process_time()
    recs = run_cases(problem, cases, log=lambda m: None, errors="raise")
    return recs, time.perf_counter() - w, time.process_time() - c


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--problem", default=str(ROOT / "problems" / "ch8_damping_limits.toml"))
    ap.add_argument("--elements", type=int, default=None)
    ap.add_argument("--modes", default=None)
    ap.add_argument("--limits", type=float, nargs="*", default=None, help="limits to keep (default: all)")
    args = ap.parse_args(argv)
    problem = load_config(args.problem, args.elements, args.modes)
    cases = [c for c in problem.cases if args.limits is None or c.unconstrained
             or any(abs(c.limit - L) < 1e-9 for L in args.limits)]
    cases = [c.replace(verify=False) for c in cases]
    after, wa, ca = timed(problem, cases)
    orig = semi_active.limit_by_bounds
    semi_active.limit_by_bounds = lambda case: False     # the code before: one rotor per limit, cold
    try:
        before, wb, cb = timed(problem, cases)
    finally:
        semi_active.limit_by_bounds = orig
    print(f"{'case':22s} {'Jz before':>12s} {'Jz after':>12s} {'rel diff':>9s} {'it b/a':>7s}")
    worst = 0.0
    for c in cases:
        b, a = before[c.name], after[c.name]
        d = abs(a.Jz - b.Jz) / abs(b.Jz)
        worst = max(worst, d)
        print(f"{c.name:22s} {b.Jz:12.6f} {a.Jz:12.6f} {d:9.1e} "
              f"{b.solver.get('iterations') or '-'}/{a.solver.get('iterations') or '-'}")
    print(f"before: wall {wb:.1f} s, CPU {cb:.1f} s;  after: wall {wa:.1f} s, CPU {ca:.1f} s;  "
          f"ratio wall {wb / wa:.2f}, CPU {cb / ca:.2f};  max rel Jz diff {worst:.1e}")
    return 0


if __name__ == "__main__":
    import sys as _sys

    from periodic_ocp.core.interrupt import run_main

    _sys.exit(run_main(main))  # Ctrl-C / SIGTERM: one line, exit 130 / 143
