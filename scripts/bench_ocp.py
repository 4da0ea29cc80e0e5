"""Benchmark: the joint OCP against the seed's T-matrix controller and a non-gradient search on the
Ch. 8 flap + lag damper case (issue 5, issue 15), in one run on the same model.

Case: ``problems/ch8_dampers.toml`` — 4F/4L/2T (10 modes), trim re-solved, Drees inflow (the seed's
Ch. 8 uses free wake), 2,3/rev flap and lag damping, ±80 % limits (§2.3.1), μ = 0.35.  Seed Table
8.8: Jz = 52.87 (free wake, its own optimiser).

One table, every wall time and this process's CPU time also as a ratio to the cold OCP (CPU time:
single-threaded with OMP_NUM_THREADS=1, so other processes on the shared cores do not inflate it):

* ``ocp`` — the joint OCP after the trimmed baseline, solved as ``--method`` says (default ``auto``:
  the reduced-space SQP of :mod:`periodic_ocp.core.reduced_sqp`; its functions on the full NLP are
  built here); ``ocp again`` — the same solve with everything built; ``ocp by IPOPT`` (and
  ``again``) — the same NLP by IPOPT, beside it (unless ``--method ipopt``);
* ``ocp warm (limit ±79 %)`` — a 0.01 change of the limit: the same NLP with new path bounds
  (``SemiActiveRotor.solve_ocp(bounds=...)``), warm-started from the ±80 % optimum with its
  multipliers; ``ocp cold (limit ±79 %)`` — the same from the baseline;
* ``tmatrix_scaled``, ``tmatrix`` — the seed's controller (Eq. 3.3–3.5, §9.2.2);
* ``response solve`` — one trimmed periodic response with the inputs fixed (what the controllers
  and the search repeat): a square system, solved by Broyden steps on a kept LU factorisation
  (:mod:`periodic_ocp.core.newton`); ``response solve (IPOPT)`` — the same by IPOPT, as before issue
  15's fourth round (``--square ipopt`` makes every square solve, the baseline and the controllers'
  included, use IPOPT);
* ``non-gradient, per generation`` — the search's wall time over its generations + 1 (the initial
  population is one more generation of response solves); ``--workers 2`` evaluates each generation
  on two forked processes (deferred updating: another, equally seeded search; their CPU time is not
  in this process's).

``--derivatives`` picks how the NLP's Jacobian and Hessian are evaluated (``graph``: CasADi's AD of
the whole NLP graph, the code before issue 15; ``nodes``: explicit per-node SX blocks; ``compiled``:
those blocks compiled to C, cached on disk — the compile time and whether the cache was hit are
printed).  ``--reference ocp.json`` compares every method's Jz with an earlier run (relative
difference; issue 15 asks for 1e-6).  ``--profile`` re-solves the OCP with IPOPT's timing
statistics (``ipopt_timing.log`` beside the table).  ``--lift-derivatives`` transcribes the state
derivatives as lifted variables (the NLP before the fourth round; ``PeriodicOCP.lift_derivatives``).

Measured (issue 15, fourth round; this script before and after the round, back to back in one
session, compiled node functions from the cache, 2 shared cores at load average 7–8; CPU seconds of
this process):

=============================  ======  =====  =====
row                            before  after  ratio
=============================  ======  =====  =====
ocp (cold, builds its solver)  2.78    1.82   1.5
ocp again                      2.28    1.68   1.4
ocp warm (limit ±79 %)         0.92    0.85   1.1
tmatrix_scaled (10 solves)     4.01    0.62   6.5
response solve                 0.41    0.07   5.9
non-gradient, per generation   9.62    3.88   2.5
=============================  ======  =====  =====

IPOPT iterations of the cold OCP 12 → 10 (bound multipliers μ-based, ``OCP_COLD_START``); NLP 8751 →
5871 variables (x' not lifted); the square solves by Broyden steps on a kept LU.  Every Jz within
2.3e-7 of the earlier run (the baseline's normalising amplitudes are now the root to 1e-12 instead
of IPOPT's 1e-9 tolerance).  Scaled T-matrix / OCP CPU time 1.44 → 0.34: the plant evaluations got
cheaper than the OCP's interior-point iterations (MUMPS factorisations of the KKT system, ~0.06 s
each, and the node Hessian, ~0.035 s, per iteration).

Writes ``results/bench/ocp.md`` and ``ocp.json``.  Run::

    OMP_NUM_THREADS=1 python scripts/bench_ocp.py [--generations 1] [--derivatives graph] [--profile]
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

from periodic_ocp.core import compiled  # noqa: E402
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


def with_derivatives(sa, mode: str, flags: str, newton: bool = True, lift: bool = False, method: str = "auto"):
    sa.cr.options = replace(sa.cr.options, derivatives=mode, compile_flags=flags, newton=newton, method=method)
    sa.cr.response_options = replace(sa.cr.response_options, derivatives=mode, compile_flags=flags, newton=newton)
    sa.cr.ocp.lift_derivatives = lift
    return sa


CPU = [0.0]  # this process's CPU time of the last timed call (robust to the load of a shared machine)


def timed(fn):
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn()
    CPU[0] = time.process_time() - c0
    return out, time.perf_counter() - t0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--problem", default=str(ROOT / "problems" / "ch8_dampers.toml"))
    ap.add_argument("--elements", type=int, default=None, help="collocation elements (default: the problem file's)")
    ap.add_argument("--generations", type=int, default=1, help="non-gradient generations (seed: 50-200)")
    ap.add_argument("--population", type=int, default=20)
    ap.add_argument("--workers", type=int, default=1,
                    help="processes evaluating each non-gradient generation (>1: deferred updating, another search)")
    ap.add_argument("--derivatives", default="compiled", choices=("graph", "nodes", "compiled"))
    ap.add_argument("--compile-flags", default="-O1")
    ap.add_argument("--square", default="newton", choices=("newton", "ipopt"),
                    help="how square (periodic-response) solves are solved")
    ap.add_argument("--lift-derivatives", action="store_true", help="lift the state derivatives as NLP variables")
    ap.add_argument("--method", default="auto", choices=("auto", "reduced", "ipopt"),
                    help="how the OCP is solved (IpoptOptions.method); an 'ocp by IPOPT' row is added unless ipopt")
    ap.add_argument("--profile", action="store_true", help="re-solve the OCP with IPOPT timing statistics")
    ap.add_argument("--ipopt", nargs="*", default=[], metavar="KEY=VALUE",
                    help="extra IPOPT options for an additional OCP row, e.g. mu_strategy=adaptive")
    ap.add_argument("--reference", default=None, help="ocp.json of an earlier run: compare Jz per method")
    ap.add_argument("--out", default=str(ROOT / "results" / "bench"))
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    cfg = RotorProblem.load(args.problem, {"grid.n_elements": args.elements} if args.elements else None).config
    case = next(c for c in cfg["cases"] if c.method == "ocp")
    sa, t_setup = timed(lambda: with_derivatives(make_rotor(cfg, case), args.derivatives, args.compile_flags,
                                                 args.square == "newton", args.lift_derivatives, args.method))
    base, t_base = timed(sa.baseline)
    c_base = CPU[0]
    comp = compiled.history()
    grid = cfg["grid"]
    built = sa.cr.ocp._built
    kkt = dict(variables=int(built.lbx.size), constraints=int(built.lbg.size))
    print(f"Ch. 8 flap+lag dampers, {cfg['model']['mode_set']}, {grid.n_elements} elements x {grid.degree}, "
          f"mu = {cfg['mu']}, limit ±{100 * case.limit:.0f} %, derivatives {args.derivatives}, square solves "
          f"{args.square}; NLP {kkt['variables']} variables, {kkt['constraints']} constraints; setup "
          f"{t_setup:.1f} s, baseline trim {t_base:.1f} s ({c_base:.1f} s CPU)", flush=True)

    rows = []

    def add(method, r, wall, iterations=None, solves=0, note=""):
        rows.append(dict(method=method, Jz=r.Jz, Ju=r.Ju, wall_s=wall, cpu_s=CPU[0], iterations=iterations,
                         response_solves=solves, violation=sa.peak_violation(r.inputs), note=note))
        it = f"{iterations} iterations" if iterations is not None else f"{solves} response solves"
        print(f"  {method}: Jz = {r.Jz:.6f} in {wall:.2f} s ({it}) {note}", flush=True)

    def how(r):
        return r.result.solution.stats.linear_solver

    oc, t = timed(sa.solve_ocp)
    add("ocp", oc, t, oc.info["iterations"], note=f"{how(oc)}; {oc.result.solution.stats.wall_time_s:.2f} s in the solver")
    oc2, t = timed(sa.solve_ocp)
    add("ocp again", oc2, t, oc2.info["iterations"], note=how(oc2))
    if args.method != "ipopt":
        by_ipopt = replace(sa.cr.options, method="ipopt")
        oci, t = timed(lambda: sa.solve_ocp(options=by_ipopt))
        add("ocp by IPOPT", oci, t, oci.info["iterations"],
            note=f"{how(oci)}; the same NLP solved by IPOPT (builds its solver)")
        oci2, t = timed(lambda: sa.solve_ocp(options=by_ipopt))
        add("ocp by IPOPT again", oci2, t, oci2.info["iterations"], note=how(oci2))

    # a 0.01 change of the limit: the same NLP with other path bounds, warm start with multipliers
    lim2 = case.limit - 0.01
    b2 = sa.damping_bounds(lim2)
    ow, t = timed(lambda: sa.solve_ocp(initial=oc.result.solution, warm_multipliers=True, bounds=b2))
    rows.append(dict(method=f"ocp warm (limit ±{100 * lim2:.0f} %)", Jz=ow.Jz, Ju=ow.Ju, wall_s=t, cpu_s=CPU[0],
                     iterations=ow.info["iterations"], response_solves=0, violation=sa.peak_violation(ow.inputs, bounds=b2),
                     note=f"{how(ow)}; same NLP, new path bounds, warm with multipliers"))
    print(f"  warm: Jz = {ow.Jz:.6f} in {t:.2f} s ({ow.info['iterations']} iterations, {how(ow)})", flush=True)
    cold2, t = timed(lambda: sa.solve_ocp(initial=base.solution, bounds=b2))
    rows.append(dict(method=f"ocp cold (limit ±{100 * lim2:.0f} %)", Jz=cold2.Jz, Ju=cold2.Ju,
                     wall_s=t, cpu_s=CPU[0], iterations=cold2.info["iterations"], response_solves=0,
                     violation=sa.peak_violation(cold2.inputs, bounds=b2),
                     note=f"{how(cold2)}; same NLP as the warm row, from the baseline"))
    print(f"  same limit from the baseline: Jz = {cold2.Jz:.6f} in {t:.2f} s ({cold2.info['iterations']} iterations)",
          flush=True)

    if args.ipopt:
        extra = dict(kv.split("=", 1) for kv in args.ipopt)
        opts = replace(sa.cr.options, extra={**sa.cr.options.extra, **extra})
        oc3, t = timed(lambda: sa.solve_ocp(options=opts))
        add("ocp (" + ", ".join(args.ipopt) + ")", oc3, t, oc3.info["iterations"], note="(builds a solver)")

    tms = {}
    for scaled in (True, False):
        tm, t = timed(lambda: sa.tmatrix(delta=case.delta, scaled=scaled))
        tms[tm.method] = tm
        add(tm.method, tm, t, solves=tm.response_solves)

    r, t = timed(lambda: sa.evaluate(tms["tmatrix_scaled"].inputs))
    rows.append(dict(method="response solve", Jz=sa.Jz(r), Ju=sa.Ju(tms["tmatrix_scaled"].inputs), wall_s=t, cpu_s=CPU[0],
                     iterations=r.extra.get("iterations"), response_solves=1,
                     violation=sa.peak_violation(tms["tmatrix_scaled"].inputs),
                     note=f"the scaled T-matrix input; {r.solution.stats.linear_solver}"))
    print(f"  one response solve: {t:.2f} s ({r.solution.stats.linear_solver})", flush=True)
    if args.square == "newton":
        ipo = replace(sa.cr.response_options, newton=False)
        r2, t = timed(lambda: sa.cr.solve_trim(initial=base.solution, fix_controls=tms["tmatrix_scaled"].inputs,
                                               options=ipo))
        rows.append(dict(method="response solve (IPOPT)", Jz=sa.Jz(r2), Ju=sa.Ju(tms["tmatrix_scaled"].inputs),
                         wall_s=t, cpu_s=CPU[0], iterations=r2.solution.stats.iterations, response_solves=1,
                         violation=sa.peak_violation(tms["tmatrix_scaled"].inputs),
                         note="the same solve by IPOPT (the code before the Newton solves)"))
        print(f"  the same by IPOPT: {t:.2f} s", flush=True)

    ga, t = timed(lambda: sa.nongradient(population=args.population, generations=args.generations, seed=0,
                                         progress=lambda m: print("    " + m, flush=True),
                                         workers=args.workers if args.workers > 1 else None))
    add("ga", ga, t, solves=ga.response_solves)
    rows.append(dict(method="non-gradient, per generation", Jz=float("nan"), Ju=float("nan"),
                     wall_s=t / (args.generations + 1), cpu_s=CPU[0] / (args.generations + 1), iterations=None,
                     response_solves=round(ga.response_solves / (args.generations + 1)), violation=float("nan"),
                     note=f"population {ga.info['population']}"
                          + (f", {args.workers} worker processes (deferred updating)" if args.workers > 1 else "")))

    timing = {}
    if args.profile:
        opts = replace(sa.cr.options, method="ipopt", print_level=5,
                       extra={**sa.cr.options.extra, "print_timing_statistics": "yes"})
        log = out / "ipopt_timing.log"
        with stdout_to(log):
            _, t_prof = timed(lambda: sa.solve_ocp(options=opts))
        timing = parse_timing(log.read_text())
        timing["python_total"] = t_prof
        print(f"  profile: {log} ({t_prof:.1f} s): " + ", ".join(f"{k} {v:.2f}" for k, v in timing.items()), flush=True)

    ref = None
    if args.reference:
        ref = {r["method"]: r["Jz"] for r in json.loads(Path(args.reference).read_text())["rows"]}
    write(out, cfg, case, grid, rows, dict(setup=t_setup, baseline=t_base, baseline_cpu=c_base, **kkt), timing,
          comp, ref, args)
    return 0


def write(out: Path, cfg, case, grid, rows, times, timing, comp, ref, args):
    t_ocp = next(r for r in rows if r["method"] == "ocp")["wall_s"]
    c_ocp = next(r for r in rows if r["method"] == "ocp")["cpu_s"]
    t_again = next(r for r in rows if r["method"] == "ocp again")["wall_s"]
    c_again = next(r for r in rows if r["method"] == "ocp again")["cpu_s"]
    tm = next(r for r in rows if r["method"] == "tmatrix_scaled")
    load = os.getloadavg()[0]
    lines = ["# OCP vs T-matrix vs non-gradient search: Ch. 8 flap + lag dampers (seed Table 8.8)", "",
             f"{cfg['model']['mode_set']} (10 modes), trim re-solved, Drees inflow (seed: free wake), "
             f"2,3/rev flap and lag damping within ±{100 * case.limit:.0f} % (§2.3.1), μ = {cfg['mu']}; "
             f"{grid.n_elements} Legendre elements of degree {grid.degree}; derivatives: {args.derivatives}; "
             f"OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS', 'unset')}, 2 shared cores (load average "
             f"{load:.1f} at the end).  Seed Table 8.8: Jz = {SEED_JZ} (free wake).", "",
             "| method | Jz | Ju | wall time [s] | / OCP | CPU time [s] | / OCP | iterations | response solves | max limit violation | note |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        it = "" if r["iterations"] is None else str(r["iterations"])
        jz = "" if r["Jz"] != r["Jz"] else f"{r['Jz']:.4f}"
        ju = "" if r["Ju"] != r["Ju"] else f"{r['Ju']:.2f}"
        vi = "" if r["violation"] != r["violation"] else f"{r['violation']:.1e}"
        lines.append(f"| {r['method']} | {jz} | {ju} | {r['wall_s']:.2f} | {r['wall_s'] / t_ocp:.2f} | "
                     f"{r['cpu_s']:.2f} | {r['cpu_s'] / c_ocp:.2f} | {it} | "
                     f"{r['response_solves']} | {vi} | {r['note']} |")
    lines += ["", f"Shared: rotor setup {times['setup']:.1f} s, trimmed baseline {times['baseline']:.1f} s "
              f"({times['baseline_cpu']:.1f} s CPU; not in the rows; it builds the NLP).  NLP: {times['variables']} "
              f"variables, {times['constraints']} constraints; square solves: {args.square}"
              f"{'; state derivatives lifted' if args.lift_derivatives else ''}.  The non-gradient search ran "
              f"{args.generations} generation(s) of population {args.population} (seed: 50–200).", "",
              f"Scaled T-matrix / OCP wall time: {tm['wall_s'] / t_ocp:.2f}, CPU time {tm['cpu_s'] / c_ocp:.2f}; "
              f"against the OCP solved again: {tm['wall_s'] / t_again:.2f}, {tm['cpu_s'] / c_again:.2f} (issue 15 "
              "asks for ≥ 5).  Iterations: the reduced SQP's or IPOPT's (the note says which solver).  CPU time is this process's (single-threaded: OMP_NUM_THREADS=1), the measure "
              "that the load of other processes on the shared cores does not inflate; worker processes of the "
              "search are not in it."]
    for c in comp:
        lines.append(f"Compiled node functions ({c.flags}): {'cache hit' if c.cache_hit else 'compiled'}"
                     f"{'' if c.cache_hit else f' in {c.compile_time_s:.1f} s'}, C source {c.source_bytes / 1e6:.1f} MB "
                     f"generated in {c.generate_time_s:.1f} s{'' if c.compiled else ' — NOT used: ' + c.reason}.")
    if ref:
        diffs = {r["method"]: abs(r["Jz"] - ref[r["method"]]) / abs(ref[r["method"]])
                 for r in rows if r["method"] in ref and r["Jz"] == r["Jz"]}
        lines.append("Jz against the reference run: " + ", ".join(f"{k} {v:.1e}" for k, v in diffs.items())
                     + f" (largest relative difference {max(diffs.values()):.1e}).")
    if timing:
        lines += ["", "IPOPT timing statistics of a re-solve (wall s): " +
                  ", ".join(f"{k} {v:.2f}" for k, v in timing.items())]
    (out / "ocp.md").write_text("\n".join(lines) + "\n")
    (out / "ocp.json").write_text(json.dumps(dict(rows=rows, times=times, ipopt_timing=timing,
                                                  compile=[c.to_dict() for c in comp]), indent=2))
    print("\n".join(lines))
    print(f"wrote {out / 'ocp.md'}")


if __name__ == "__main__":
    sys.exit(run_main(main))
