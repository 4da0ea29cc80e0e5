"""Benchmark: one flap layout's optimal control — the paper's 17-call T-matrix (48 min CPU there)
against the joint OCP on the same model (problems/flap_control.toml: 4F/4L/2T, flaps at 0.65/0.83 R).

Times, per repeat, from a fresh model: the trimmed baseline, the T-matrix controller (16
perturbations + the Eq. 13 input + the Eq. 12 steps) and the OCP (warm-started from the baseline
only, and from the T-matrix answer); reports Jv/Jv0 and IPOPT iterations; writes results/bench/flap.md.
Target (issue 8): OCP under 20 s on this machine.
Usage: python scripts/bench_flap.py [--repeat 1] [--out results/bench]
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from periodic_ocp.config import load_problem  # noqa: E402
from periodic_ocp.rotor.flap_cases import build_flap_rotor  # noqa: E402
from periodic_ocp.rotor.flap_config import read_control, read_flaps  # noqa: E402
from periodic_ocp.studies.rotor import read_rotor_model  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "bench")
    a = ap.parse_args(argv)
    pr = load_problem(ROOT / "problems" / "flap_control.toml")
    model = read_rotor_model(pr)
    flaps = read_flaps(pr.table("flaps"))
    control = read_control(pr.table("control", {}), len(flaps))
    rows = {k: [] for k in ("setup", "baseline", "tmatrix", "ocp (cold: from baseline)", "ocp (seeded by T-matrix)")}
    info = {}
    for _ in range(a.repeat):
        t0 = time.perf_counter()
        fr = build_flap_rotor(model, flaps, control, 0.30)
        rows["setup"].append(time.perf_counter() - t0)
        b = fr.baseline()
        rows["baseline"].append(b.wall_time_s)
        tm = fr.tmatrix(delta=control["perturbation"], iterations=control["iterations"])
        rows["tmatrix"].append(tm.wall_time_s)
        info["tmatrix"] = f"Jv/Jv0 = {tm.Jv / b.Jv:.4f}, {tm.response_solves} response solves"
        cold = fr.solve_ocp()
        rows["ocp (cold: from baseline)"].append(cold.wall_time_s)
        info["ocp (cold: from baseline)"] = f"Jv/Jv0 = {cold.Jv / b.Jv:.4f}, {cold.info['iterations']} iterations"
        warm = fr.solve_ocp(seed=tm.inputs)
        rows["ocp (seeded by T-matrix)"].append(warm.wall_time_s)
        info["ocp (seeded by T-matrix)"] = (f"Jv/Jv0 = {warm.Jv / b.Jv:.4f}, {warm.info['iterations']} iterations "
                                            f"(+ the T-matrix's time if counted)")
    lines = ["# Flap-control benchmark: one layout's optimal control (paper: 17 calls, 48 min CPU)", "",
             f"problems/flap_control.toml, {fr.basis.n_modes} modes, {fr.grid.n_elements}x{fr.grid.degree} "
             f"Legendre points, median of {a.repeat} run(s), OMP_NUM_THREADS=1", "",
             "| step | wall time [s] | result |", "|---|---|---|"]
    for k, v in rows.items():
        lines.append(f"| {k} | {statistics.median(v):.1f} | {info.get(k, '')} |")
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "flap.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    import sys as _sys

    from periodic_ocp.core.interrupt import run_main

    _sys.exit(run_main(main))  # Ctrl-C / SIGTERM: one line, exit 130 / 143
