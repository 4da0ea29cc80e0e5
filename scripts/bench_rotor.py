"""Benchmark: the trimmed baseline solve (10 modes) and a periodic response solve with the trim fixed.

The response solve starts from the trimmed solution with the collective raised by 0.5° (as a
T-matrix perturbation would).  Case: the Ch. 8 blade with dampers (4F/4L/2T, 48 Legendre elements of degree 3, Drees inflow,
mu = 0.35) and the Ch. 4 blade (2F/2L/2T, 36 elements, mu = 0.30).  Reports build, solve and total
wall times and IPOPT iterations (median of --repeat runs) and writes results/bench/rotor.md.
``--derivatives`` picks how the NLP's Jacobian and Hessian are evaluated (``graph``: CasADi's AD of
the NLP graph, the code before issue 15; ``nodes``/``compiled``: explicit per-node blocks, in the SX
virtual machine or compiled to C and cached on disk; default ``compiled``).  ``--square`` picks how
the square solves (the response, and the trim with nothing to optimise) are solved: ``newton``
(Broyden steps on a kept LU, :mod:`periodic_ocp.core.newton`; the default) or ``ipopt`` (before).
Usage: python scripts/bench_rotor.py [--repeat 3] [--derivatives graph] [--square ipopt] [--out results/bench]
"""
from __future__ import annotations

import argparse
import statistics
from dataclasses import replace
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from periodic_ocp.config import load_problem  # noqa: E402
from periodic_ocp.core.interrupt import run_main  # noqa: E402
from periodic_ocp.studies.rotor import build_rotor, read_problem  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--derivatives", default="compiled", choices=("graph", "nodes", "compiled"))
    ap.add_argument("--square", default="newton", choices=("newton", "ipopt"))
    ap.add_argument("--out", type=Path, default=Path("results/bench"))
    a = ap.parse_args(argv)
    lines = ["# Rotor benchmark: trimmed baseline and periodic response (trim fixed)", "",
             f"median of {a.repeat} runs on this machine; derivatives: {a.derivatives}; square solves: {a.square}", "",
             "| case | solve | modes | nodes | setup [s] | NLP build [s] | solver [s] | total [s] | CPU [s] | iterations |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for name in ("ch8_baseline", "ch4_baseline"):
        cfg = read_problem(load_problem(ROOT / "problems" / f"{name}.toml"))
        mu = next(iter(cfg["cases"].values()))["mu"]
        runs = {"trimmed baseline": [], "response, trim fixed": []}
        for _ in range(a.repeat):
            t0, c0 = time.perf_counter(), time.process_time()
            cr = build_rotor(cfg, mu)
            newton = a.square == "newton"
            cr.options = replace(cr.options, derivatives=a.derivatives, newton=newton)
            cr.response_options = replace(cr.response_options, derivatives=a.derivatives, newton=newton)
            setup = time.perf_counter() - t0
            res = cr.solve_trim()
            total = time.perf_counter() - t0
            st = res.solution.stats
            runs["trimmed baseline"].append((setup, st.build_time_s, st.wall_time_s, total, time.process_time() - c0,
                                             f"{res.extra.get('response_iterations')} + {st.iterations}"))
            t1, c1 = time.perf_counter(), time.process_time()
            trim = res.solution.params["trim"].copy()
            trim[0] += 0.5 * 3.141592653589793 / 180  # a perturbation like the T-matrix controller's
            resp = cr.solve_response(trim, res.solution.params["inflow"], retrim_inflow=False,
                                     initial=res.solution)
            st2 = resp.solution.stats
            runs["response, trim fixed"].append((0.0, 0.0, st2.wall_time_s, time.perf_counter() - t1,
                                                 time.process_time() - c1, f"{st2.iterations} ({st2.linear_solver})"))
        for label, rs in runs.items():
            med = [statistics.median(r[i] for r in rs) for i in range(5)]
            row = (f"| {name} | {label} | {cr.basis.n_modes} | {cr.grid.n_nodes} | {med[0]:.2f} | {med[1]:.2f} | "
                   f"{med[2]:.2f} | {med[3]:.2f} | {med[4]:.2f} | {rs[-1][5]} |")
            lines.append(row)
            print(row, flush=True)
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "rotor.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {a.out / 'rotor.md'}")


if __name__ == "__main__":
    sys.exit(run_main(main))
