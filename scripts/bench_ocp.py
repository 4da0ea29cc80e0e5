"""Benchmark: the joint OCP against the seed's T-matrix controller and a non-gradient search on the
Ch. 8 flap + lag damper case (issue 5), in one run on the same model.

Case: ``problems/ch8_dampers.toml`` — 4F/4L/2T (10 modes), trim re-solved, Drees inflow (the seed's
Ch. 8 uses free wake), 2,3/rev flap and lag damping, ±80 % limits (§2.3.1), μ = 0.35.  Seed Table
8.8: Jz = 52.87 (free wake, its own optimiser).

For each method: Jz, Ju, wall time, IPOPT iterations (OCP) or periodic-response solves (controllers),
and the OCP's time inside IPOPT.  ``--ipopt KEY=VALUE`` adds an OCP row with extra IPOPT options
(e.g. ``mu_strategy=adaptive``).  The trimmed baseline (Jz = 100 by definition) is shared and timed on its own.
``--profile`` solves the OCP once more with IPOPT's timing statistics (``print_timing_statistics``)
written to ``ipopt_timing.log`` beside the table.

Writes ``results/bench/ocp.md`` and ``ocp.json``.  Run::

    OMP_NUM_THREADS=1 python scripts/bench_ocp.py [--generations 5] [--profile]
"""
from __future__ import annotations

import argparse
import json
import os
import re
import sys
import time
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from periodic_ocp.studies.problem import RotorProblem  # noqa: E402
from periodic_ocp.core.interrupt import run_main  # noqa: E402
from periodic_ocp.studies.semi_active import make_rotor  # noqa: E402

SEED_JZ = 52.87          # Table 8.8 (free wake)


@contextmanager
def stdout_to(path: Path):
    """Redirect the process's file descriptor 1 (IPOPT prints from C) into ``path``."""
    sys.stdout.flush()
    fd = os.dup(1)
    with open(path, "w") as f:
        os.dup2(f.fileno(), 1)
        try:
            yield
        finally:
            sys.stdout.flush()
            os.dup2(fd, 1)
            os.close(fd)


def parse_timing(log: str) -> dict:
    """IPOPT's timing statistics (seconds) from a print_level 5 log."""
    out = {}
    for line in log.splitlines():
        m = re.match(r"\s*([A-Za-z][A-Za-z ().\-/]+?)\.{2,}:?\s*([0-9.]+)\s*\(sys:\s*([0-9.]+)\s*wall:\s*([0-9.]+)\)", line)
        if m:
            out[m.group(1).strip()] = float(m.group(4))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--problem", default=str(ROOT / "problems" / "ch8_dampers.toml"))
    ap.add_argument("--elements", type=int, default=None, help="collocation elements (default: the problem file's)")
    ap.add_argument("--generations", type=int, default=5, help="non-gradient generations (seed: 50-200)")
    ap.add_argument("--population", type=int, default=20)
    ap.add_argument("--profile", action="store_true", help="re-solve the OCP with IPOPT timing statistics")
    ap.add_argument("--ipopt", nargs="*", default=[], metavar="KEY=VALUE",
                    help="extra IPOPT options for an additional OCP row, e.g. mu_strategy=adaptive")
    ap.add_argument("--out", default=str(ROOT / "results" / "bench"))
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    cfg = RotorProblem.load(args.problem, {"grid.n_elements": args.elements} if args.elements else None).config
    case = next(c for c in cfg["cases"] if c.method == "ocp")
    t0 = time.perf_counter()
    sa = make_rotor(cfg, case)
    t_setup = time.perf_counter() - t0
    t0 = time.perf_counter()
    base = sa.baseline()
    t_base = time.perf_counter() - t0
    grid = cfg["grid"]
    print(f"Ch. 8 flap+lag dampers, {cfg['model']['mode_set']}, {grid.n_elements} elements x {grid.degree}, "
          f"mu = {cfg['mu']}, limit ±{100 * case.limit:.0f} %; setup {t_setup:.1f} s, baseline trim {t_base:.1f} s",
          flush=True)

    rows = []
    # the OCP
    t0 = time.perf_counter()
    oc = sa.solve_ocp()
    t_ocp = time.perf_counter() - t0
    st = oc.result.solution.stats
    ocp_split = dict(total=t_ocp, ipopt=st.wall_time_s)
    rows.append(dict(method="ocp", Jz=oc.Jz, Ju=oc.Ju, wall_s=t_ocp, iterations=oc.info["iterations"],
                     response_solves=0, violation=sa.peak_violation(oc.inputs)))
    print(f"  OCP: Jz = {oc.Jz:.2f} in {t_ocp:.1f} s ({oc.info['iterations']} IPOPT iterations, "
          f"{st.wall_time_s:.1f} s inside IPOPT)", flush=True)
    t0 = time.perf_counter()
    oc2 = sa.solve_ocp()
    t_ocp2 = time.perf_counter() - t0
    print(f"  OCP again (NLP and solver built): Jz = {oc2.Jz:.2f} in {t_ocp2:.1f} s", flush=True)

    if args.ipopt:
        extra = dict(kv.split("=", 1) for kv in args.ipopt)
        opts = replace(sa.cr.options, extra={**sa.cr.options.extra, **extra})
        t0 = time.perf_counter()
        oc3 = sa.solve_ocp(options=opts)
        t3 = time.perf_counter() - t0
        st3 = oc3.result.solution.stats
        label = "ocp (" + ", ".join(args.ipopt) + ")"
        rows.append(dict(method=label, Jz=oc3.Jz, Ju=oc3.Ju, wall_s=t3, iterations=oc3.info["iterations"],
                         response_solves=0, violation=sa.peak_violation(oc3.inputs)))
        print(f"  {label}: Jz = {oc3.Jz:.2f} in {t3:.1f} s ({oc3.info['iterations']} iterations, IPOPT "
              f"{st3.wall_time_s:.1f} s; the rest builds the solver for the new option set)", flush=True)

    for scaled in (True, False):
        t0 = time.perf_counter()
        tm = sa.tmatrix(delta=case.delta, scaled=scaled)
        wall = time.perf_counter() - t0
        rows.append(dict(method=tm.method, Jz=tm.Jz, Ju=tm.Ju, wall_s=wall, iterations=None,
                         response_solves=tm.response_solves, violation=sa.peak_violation(tm.inputs)))
        print(f"  {tm.method}: Jz = {tm.Jz:.2f} in {wall:.1f} s ({tm.response_solves} response solves)", flush=True)

    t0 = time.perf_counter()
    ga = sa.nongradient(population=args.population, generations=args.generations, seed=0,
                        progress=lambda m: print("    " + m, flush=True))
    wall = time.perf_counter() - t0
    rows.append(dict(method="ga", Jz=ga.Jz, Ju=ga.Ju, wall_s=wall, iterations=None,
                     response_solves=ga.response_solves, violation=sa.peak_violation(ga.inputs)))
    print(f"  non-gradient ({args.generations} generations): Jz = {ga.Jz:.2f} in {wall:.1f} s "
          f"({ga.response_solves} response solves)", flush=True)

    timing = {}
    if args.profile:
        opts = replace(sa.cr.options, print_level=5, extra={**sa.cr.options.extra, "print_timing_statistics": "yes"})
        log = out / "ipopt_timing.log"
        t0 = time.perf_counter()
        with stdout_to(log):
            sa.solve_ocp(options=opts)
        t_prof = time.perf_counter() - t0
        timing = parse_timing(log.read_text())
        timing["python_total"] = t_prof
        print(f"  profile: {log} ({t_prof:.1f} s): " + ", ".join(f"{k} {v:.2f}" for k, v in timing.items()), flush=True)

    write(out, cfg, case, grid, rows, dict(setup=t_setup, baseline=t_base, ocp=ocp_split, ocp_again=t_ocp2),
          timing, args)
    return 0


def write(out: Path, cfg, case, grid, rows, times, timing, args):
    tm = next(r for r in rows if r["method"] == "tmatrix_scaled")
    oc = next(r for r in rows if r["method"] == "ocp")
    load = os.getloadavg()[0]
    lines = [f"# OCP vs T-matrix vs non-gradient search: Ch. 8 flap + lag dampers (seed Table 8.8)", "",
             f"{cfg['model']['mode_set']} (10 modes), trim re-solved, Drees inflow (seed: free wake), "
             f"2,3/rev flap and lag damping within ±{100 * case.limit:.0f} % (§2.3.1), μ = {cfg['mu']}; "
             f"{grid.n_elements} Legendre elements of degree {grid.degree}; OMP_NUM_THREADS="
             f"{os.environ.get('OMP_NUM_THREADS', 'unset')}, 2 shared cores (load average {load:.1f} at the end).  Seed Table 8.8: Jz = {SEED_JZ} "
             "(free wake).", "",
             "| method | Jz | Ju | wall time [s] | IPOPT iterations | response solves | max limit violation |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        it = "" if r["iterations"] is None else str(r["iterations"])
        lines.append(f"| {r['method']} | {r['Jz']:.2f} | {r['Ju']:.2f} | {r['wall_s']:.1f} | {it} | "
                     f"{r['response_solves']} | {r['violation']:.1e} |")
    o = times["ocp"]
    lines += ["", f"Shared: rotor setup {times['setup']:.1f} s, trimmed baseline {times['baseline']:.1f} s (not in the "
              "rows).  The non-gradient search ran " f"{args.generations} generations of population {args.population} "
              "(seed: 50–200).", "",
              f"OCP: {o['ipopt']:.1f} s of its {o['total']:.1f} s inside IPOPT (the NLP and its solver are "
              f"built by the baseline trim, which shares them); solved again: {times['ocp_again']:.1f} s.", "",
              f"OCP / scaled T-matrix wall time: {oc['wall_s'] / tm['wall_s']:.2f}; "
              f"Jz OCP {oc['Jz']:.2f} vs scaled T-matrix {tm['Jz']:.2f}.  Target (issue 5): OCP < 10 s and "
              f"faster than the T-matrix: {'met' if oc['wall_s'] < 10 and oc['wall_s'] < tm['wall_s'] else 'NOT met'}."]
    if timing:
        lines += ["", "IPOPT timing statistics of a re-solve (wall s): " +
                  ", ".join(f"{k} {v:.2f}" for k, v in timing.items())]
    (out / "ocp.md").write_text("\n".join(lines) + "\n")
    (out / "ocp.json").write_text(json.dumps(dict(rows=rows, times=times, ipopt_timing=timing), indent=2))
    print("\n".join(lines))
    print(f"wrote {out / 'ocp.md'}")


if __name__ == "__main__":
    sys.exit(run_main(main))
