"""Benchmark and convergence of the free-vortex wake (issue 11), with the regenerated Table 8.2.

  1. one wake relaxation (prescribed Γ ∝ x, μ = 0.35, C_T = 0.0072, 10°, 2 revolutions), compiled and
     NumPy Biot–Savart;
  2. the coupled free-wake Ch. 8 baseline (problems/ch8_baseline_fw.toml): wall time (target < 60 s),
     outer iterations, and Table 8.2 (4/rev hub loads, root loads, tip response) beside the seed's
     and our Drees baseline (problems/ch8_baseline.toml), ratio per entry;
  3. convergence (--convergence): the same case with the azimuthal step halved and the wake length
     doubled, warm started from (2): change of the 4/rev hub loads (target < 5 %).
(scripts/wake_convergence.py is the fuller study: step, length, near-wake and sampling steps, three-level
order, every variant's wake from the rigid start.)  Writes results/bench/wake.md, results/wake/ch8_table82_fw.json and results/wake/ch8_fw_wake.npz (for
scripts/free_wake.py).  Usage: python scripts/bench_wake.py [--convergence step|length|both] [--out results]
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path

import numpy as np

from periodic_ocp.config import load_problem
from periodic_ocp.rotor.hub_loads import HUB_COMPONENTS
from periodic_ocp.rotor.wake import biot_savart
from periodic_ocp.rotor.wake.coupling import couple_free_wake
from periodic_ocp.rotor.wake.model import FreeWake, WakeSettings
from periodic_ocp.studies.rotor import build_rotor, case_record, compare, read_problem

ROOT = Path(__file__).resolve().parents[1]


def one_relaxation(compiled: bool):
    s = WakeSettings(step_deg=10.0, length_revs=2.0)
    fw = FreeWake(4, s)
    gam = np.tile(fw.stations[:, None], (1, s.n_psi))
    gam *= 0.0072 / fw.thrust_coefficient(gam, 0.35)
    old = biot_savart.HAVE_NUMBA
    biot_savart.HAVE_NUMBA = compiled and old
    try:
        t0 = time.perf_counter()
        sol = fw.relax(gam, 0.35, np.radians(4.4))
        return time.perf_counter() - t0, sol
    finally:
        biot_savart.HAVE_NUMBA = old


def coupled(problem: str, log=print):
    cfg = read_problem(load_problem(ROOT / "problems" / problem))
    name, case = next(iter(cfg["cases"].items()))
    t0 = time.perf_counter()
    cr = build_rotor(cfg, case["mu"])
    if cr.inflow.name == "free_wake":
        c = couple_free_wake(cr, log=log, **cr.inflow.coupling)
        res = c.result
    else:
        c, res = None, cr.solve_trim()
    wall = time.perf_counter() - t0
    rec = case_record(cfg, cr, res, case["mu"])
    rec["reference"] = compare(rec, case["reference"])
    return cfg, cr, c, res, rec, wall


def table_lines(fw_rec, dr_rec):
    ref = fw_rec["reference"]
    out = ["| entry | seed (free wake) | ours, free wake | ratio | ours, Drees | ratio |", "|---|---|---|---|---|---|"]
    for k in HUB_COMPONENTS:
        s, f, d = ref["hub_4p_percent"][k]["seed"], fw_rec["hub_Np_percent"][k], dr_rec["hub_Np_percent"][k]
        out.append(f"| 4/rev {k} % | {s:.4f} | {f:.4f} | {f / s:.3f} | {d:.4f} | {d / s:.3f} |")
    for k, v in ref["root_load_harmonics"].items():
        for n in range(5):
            s = v["seed"][n]
            f, d = fw_rec["root_load_harmonics_nondim"][k][n], dr_rec["root_load_harmonics_nondim"][k][n]
            out.append(f"| root {k} {n + 1}/rev | {s:.3e} | {f:.3e} | {f / s:.3f} | {d:.3e} | {d / s:.3f} |")
    for k, v in ref["tip_response"].items():
        for n in range(5):
            s = v["seed"][n]
            f, d = fw_rec["tip_response_harmonics"][k][n], dr_rec["tip_response_harmonics"][k][n]
            out.append(f"| tip {k} {n + 1}/rev | {s:.3e} | {f:.3e} | {f / s:.3f} | {d:.3e} | {d / s:.3f} |")
    for k in ("Fz0_lb", "Mz0_ftlb"):
        s, f, d = ref[k]["seed"], fw_rec[k], dr_rec[k]
        out.append(f"| {k} | {s:.0f} | {f:.0f} | {f / s:.3f} | {d:.0f} | {d / s:.3f} |")
    return out


def hub_change(a, b) -> dict:
    """Relative change of each 4/rev hub-load amplitude (b against a), and of the force/moment vectors."""
    A, B = np.asarray(a.hub_np), np.asarray(b.hub_np)
    per = {k: float(np.linalg.norm(B[i] - A[i]) / np.linalg.norm(A[i])) for i, k in enumerate(HUB_COMPONENTS)}
    per["forces"] = float(np.linalg.norm(B[:3] - A[:3]) / np.linalg.norm(A[:3]))
    per["moments"] = float(np.linalg.norm(B[3:] - A[3:]) / np.linalg.norm(A[3:]))
    return per


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--convergence", choices=("step", "length", "both"), default=None,
                    help="also rerun with the step halved and/or the wake length doubled")
    ap.add_argument("--out", type=Path, default=ROOT / "results")
    a = ap.parse_args(argv)
    md = ["# Free-vortex wake benchmark (scripts/bench_wake.py)", ""]
    biot_savart.segment_velocity(np.zeros((1, 3)), np.zeros((1, 3)), np.ones((1, 3)), 1.0, 0.1)  # compile
    tc, sol = one_relaxation(True)
    tn, _ = one_relaxation(False)
    md += [f"One relaxation (Γ ∝ x, μ = 0.35, 10°, 2 rev, {sol.iterations} iterations from the rigid wake): "
           f"{tc:.2f} s compiled, {tn:.2f} s NumPy.", ""]
    print(md[-2])
    _, _, _, dres, drec, dwall = coupled("ch8_baseline.toml")
    cfg, cr, c, res, rec, wall = coupled("ch8_baseline_fw.toml")
    md += [f"Coupled free-wake Ch. 8 baseline: {wall:.1f} s wall (Drees baseline {dwall:.1f} s), "
           f"{c.outer_iterations} outer iterations (wake iterations {[h['wake_iterations'] for h in c.history]}), "
           f"mean induced inflow {c.wake.mean_inflow:.5f}.", ""]
    print(md[-2])
    md += ["## Table 8.2 (μ = 0.35): seed (free wake) beside ours with the free wake and with Drees", ""]
    md += table_lines(rec, drec) + [""]
    out = a.out / "wake"
    out.mkdir(parents=True, exist_ok=True)
    (out / "ch8_table82_fw.json").write_text(json.dumps(dict(free_wake=rec, drees=drec, coupling=c.summary()),
                                                         indent=1, default=float))
    w = c.wake
    np.savez(out / "ch8_fw_wake.npz", psi=w.psi, stations=w.stations, inflow=w.inflow, tip=w.tip,
             root=w.root if w.root is not None else np.zeros(0), gamma_v=w.gamma_v, x_v=w.x_v,
             mu=cr.mu, alpha_s=res.trim["alpha_s"], C_T=rec["C_T"], n_blades=cr.N,
             drees_z=np.asarray(dres.inflow), settings=json.dumps(dataclasses.asdict(cr.inflow.settings)))
    if a.convergence:
        md += ["## Convergence (warm started from the case above)", "",
               "| variant | outer it. | wall s | Fx | Fy | Fz | Mx | My | Mz | forces | moments |", "|---|---|---|---|---|---|---|---|---|---|---|"]
        base = cr.inflow.settings
        variants = {"step": (f"step {base.step_deg / 2:g}°", dict(step_deg=base.step_deg / 2)),
                    "length": (f"length {2 * base.length_revs:g} rev", dict(length_revs=2 * base.length_revs))}
        for key in (("step", "length") if a.convergence == "both" else (a.convergence,)):
            label, kw = variants[key]
            cr.inflow.settings = dataclasses.replace(base, **kw)
            t0 = time.perf_counter()
            cv = couple_free_wake(cr, initial=res, log=print, **cr.inflow.coupling)
            ch = hub_change(res, cv.result)
            md.append(f"| {label} | {cv.outer_iterations} | {time.perf_counter() - t0:.0f} | "
                      + " | ".join(f"{100 * ch[k]:.2f} %" for k in (*HUB_COMPONENTS, "forces", "moments")) + " |")
            print(md[-1])
        cr.inflow.settings = base
        md.append("")
    bench = a.out / "bench"
    bench.mkdir(parents=True, exist_ok=True)
    name = "wake.md" if not a.convergence else f"wake_convergence_{a.convergence}.md"
    (bench / name).write_text("\n".join(md) + "\n")
    print("\n".join(md))


if __name__ == "__main__":
    import sys as _sys

    from periodic_ocp.core.interrupt import run_main

    _sys.exit(run_main(main))  # Ctrl-C / SIGTERM: one line, exit 130 / 143
