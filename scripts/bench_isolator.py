"""Benchmark: periodic OCP against the seed's T-matrix controller on the Ch. 9 isolator (Table 9.1).

Times, on the same case (stiffness device, |u| ≤ 1, objective |Fs(Ω)|):
  * the T-matrix controller — off-line identification by perturbation (Eq. 9.12, exact periodic
    orbits by monodromy), gain (Eq. 9.7) and scaling (Eq. 9.10);
  * the OCP restricted to the 2Ω harmonics, and the free-form OCP (build + IPOPT solve).
Prints the median of ``--repeat`` runs and the resulting |Fs(Ω)|; then every case of the default job
(``periodic-ocp run``) through the study's own ``run_case`` — wall and CPU time per case, each OCP once
on its own NLP (built for that case, as the CLI did before the NLPs were shared) and once on the NLPs
the cases share (:func:`~periodic_ocp.studies.isolator.shared_ocp`, what the CLI does) — beside the
T-matrix cases.  Writes results/bench/isolator.md.
Usage: python scripts/bench_isolator.py [--repeat 5] [--out results/bench]
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from periodic_ocp.core import CollocationGrid, FreeControl, HarmonicControl, IpoptOptions
from periodic_ocp.core.interrupt import run_main  # noqa: E402
from periodic_ocp.isolator import TABLE_9_1, build_isolator_ocp, harmonic_input, periodic_steady_state
from periodic_ocp.config import Table
from periodic_ocp.studies import isolator as study
from periodic_ocp.studies.isolator import tmatrix_input


def time_it(fn, repeat):
    """(median wall, median CPU, last result) of ``repeat`` calls."""
    times, cpus, out = [], [], None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        times.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return statistics.median(times), statistics.median(cpus), out


def default_job_cases(repeat: int) -> list[str]:
    """Per-case wall/CPU time of the default job's cases through ``run_case`` (median of ``repeat``):
    every OCP on its own NLP and on the shared NLPs (solved in file order, the first of each NLP pays
    its build)."""
    cfg = study.read_problem(Table(study.default_problem_dict(), "ch9_isolator"))
    seeds = study.seed_cache(cfg)
    cases = study.run_order(cfg["cases"])
    rows = {c["name"]: {} for c in cases}
    for _ in range(repeat):
        shared: dict = {}
        for case in cases:
            for mode, ocps in (("own", None), ("shared", shared)):
                if mode == "shared" and not case["method"].startswith("ocp"):
                    continue
                c0, t0 = time.process_time(), time.perf_counter()
                rec = study.run_case(case, cfg, seeds, ocps)
                rows[case["name"]].setdefault(mode, []).append(
                    (time.perf_counter() - t0, time.process_time() - c0, rec["support_amplitude"]["1"]))
    med = lambda v, i: statistics.median(x[i] for x in v)  # noqa: E731
    lines = [f"Default job (`periodic-ocp run`), every case through run_case, median of {repeat}: wall / CPU [s]", "",
             "| case | method | own NLP: wall / CPU | shared NLPs: wall / CPU | |Fs(Ω)|/Fo |", "|---|---|---|---|---|"]
    tot = {"own": 0.0, "shared": 0.0}
    for case in cases:
        r = rows[case["name"]]
        own = f"{med(r['own'], 0):.3f} / {med(r['own'], 1):.3f}"
        sh = f"{med(r['shared'], 0):.3f} / {med(r['shared'], 1):.3f}" if "shared" in r else "—"
        tot["own"] += med(r["own"], 1)
        tot["shared"] += med(r.get("shared", r["own"]), 1)
        lines.append(f"| {case['name']} | {case['method']} | {own} | {sh} | {r['own'][-1][2]:.6f} |")
    lines.append(f"| all cases (CPU) | | {tot['own']:.2f} | {tot['shared']:.2f} | |")
    print("\n".join(lines))
    return lines


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--out", type=Path, default=Path("results/bench"))
    a = ap.parse_args(argv)
    p = TABLE_9_1
    grid = CollocationGrid(60, 3, "legendre", p.period)
    opts = IpoptOptions(tol=1e-10, extra={"mumps_pivot_order": study.ISOLATOR_PIVOT_ORDER})  # as the study
    rows = []

    def tmatrix():
        u, info = tmatrix_input(p, 1e-4, 1.0)
        return periodic_steady_state(p, harmonic_input(u[0], u[1], p.omega)).support_amplitudes([1])[1], info

    t, c, (amp, info) = time_it(tmatrix, a.repeat)
    rows.append(("T-matrix (identify + gain + scale)", t, c, amp, f"{info['response_solves']} response solves"))

    for label, make in (("OCP, 2Ω harmonics (build + solve)", lambda: HarmonicControl("u", [2], -1, 1)),
                        ("OCP, free-form (build + solve)", lambda: FreeControl("u", -1, 1, degree=1))):
        def ocp(make=make):
            sol = build_isolator_ocp(p, grid, make(), "first_harmonic").solve(options=opts)
            c = sol.coef["Fs"][0]
            return float(np.hypot(c[1], c[2])), sol
        t, c, (amp, sol) = time_it(ocp, a.repeat)
        rows.append((label, t, c, amp, f"{sol.stats.iterations} IPOPT iterations, "
                     f"solve {sol.stats.wall_time_s:.3f} s, build {sol.stats.build_time_s:.3f} s"))

    lines = ["# Isolator benchmark (Table 9.1, stiffness device, |u| ≤ 1)", "",
             f"median of {a.repeat} runs; one process, OMP_NUM_THREADS as set in the environment", "",
             "| method | wall / CPU [s] | |Fs(Ω)|/Fo | note |", "|---|---|---|---|"]
    for label, t, c, amp, note in rows:
        lines.append(f"| {label} | {t:.3f} / {c:.3f} | {amp:.4f} | {note} |")
        print(f"{label:40s} {t:8.3f} s wall {c:8.3f} s CPU   |Fs(Ω)| = {amp:.4f} Fo   {note}")
    lines += ["", *default_job_cases(a.repeat)]
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "isolator.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {a.out / 'isolator.md'}")


if __name__ == "__main__":
    sys.exit(run_main(main))
