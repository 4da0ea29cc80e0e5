"""The flap-placement CCD on the free wake beside Drees on the same model (seed 001, Sec. V-VI; issue 10/11).

Runs problems/flap_placement_fw.toml (the paper's part of the placement study: the nine-point CCD with
the T-matrix controller, each point's Jv and P_t on its own converged wake) and its Drees twin — the same
file with ``[model] inflow = "drees"``, no ``[inflow]`` table and the Drees file's β (problems/
flap_placement.toml: the same β rule, Jv*/Jv(0) = 0.387 at the initial layout, measured on Drees) —
through the one placement pipeline (kind = "flap_placement"; records resume from OUT/{free_wake,drees}).
Writes OUT/comparison.json and OUT/comparison.md: the quadratic's misses at the nine points (largest,
std) beside the paper's (Tables 3-4, Sec. VI.A), the coefficients beside Eq. 17 with the sign
agreement, A/B/C re-evaluated, and the free wake's outer iterations per point.

    OMP_NUM_THREADS=1 python scripts/flap_placement_fw.py [--out results/flap_placement_fw] [--workers 2]
        [--only free_wake|drees]
"""
from __future__ import annotations

import argparse
import json
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from periodic_ocp.core.response_surface import coefficient_names  # noqa: E402
from periodic_ocp.studies.flap_placement import run  # noqa: E402
from periodic_ocp.studies.flap_placement_report import PAPER_FILE, coefficient_discussion  # noqa: E402
from periodic_ocp.studies.output import json_default  # noqa: E402
from periodic_ocp.studies.problem import RotorProblem  # noqa: E402

FW = ROOT / "problems" / "flap_placement_fw.toml"
DREES = ROOT / "problems" / "flap_placement.toml"
NAMES = ("F_v", "F_p")


def drees_twin(fw: RotorProblem) -> RotorProblem:
    """The free-wake placement problem with Drees inflow and the Drees file's β (same model otherwise)."""
    beta = RotorProblem.load(DREES).config["control"]["beta"]
    return fw.with_overrides({"model.inflow": "drees", "inflow": None, "control.beta": list(beta)})


def misses(s: dict) -> dict:
    """Largest |error| and std of the quadratic at the CCD points, % (the summary's own fit)."""
    return {nm: dict(max_abs_percent=float(max(abs(c["error_percent"][nm]) for c in s["ccd"])),
                     std_percent=float(s["rsm"][nm]["error_std_percent"]),
                     worst_point=[round(v, 3) for v in max(s["ccd"], key=lambda c: abs(c["error_percent"][nm]))[
                         "stations"]]) for nm in NAMES}


def paper_misses(paper: dict) -> dict:
    fe = paper["fit_errors"]
    return {nm: dict(max_abs_percent=float(np.max(np.abs(paper[t]["error_percent"]))), std_percent=fe[f"{nm}_std"])
            for nm, t in (("F_v", "table3"), ("F_p", "table4"))}


def sign_agreement(rsm: dict, eq17: dict) -> dict:
    out = {}
    for nm in NAMES:
        keys = [k for k in coefficient_names(2) if k != "A0"]
        out[nm] = [k for k in keys if np.sign(rsm[nm][k]) == np.sign(eq17[nm][k])]
    return out


def comparison(runs: dict, paper: dict) -> dict:
    out = dict(paper=paper_misses(paper))
    for lab, s in runs.items():
        out[lab] = dict(misses=misses(s), beta=s["control"]["beta"],
                        rsm={nm: {k: s["rsm"][nm][k] for k in coefficient_names(2)} for nm in NAMES},
                        signs_agree=sign_agreement(s["rsm"], paper["eq17"]),
                        discussion=coefficient_discussion(s["rsm"], paper["eq17"]),
                        configurations={k: {q: c.get(q) for q in ("stations", "F_v_rsm", "F_v", "F_v_error_percent",
                                                                  "F_p_rsm", "F_p", "F_p_error_percent")}
                                        for k, c in s["configurations"].items()},
                        ccd_wall_time_s=s.get("ccd_wall_time_s"), study_wall_time_s=s.get("study_wall_time_s"),
                        ccd_point_time_s=s.get("ccd_point_time_s"),
                        ccd_free_wake=s.get("ccd_free_wake"),
                        peaks_deg=[a["tmatrix"]["delta_peak_deg"] for a in s["ccd_actuation"]])
    return out


def markdown(c: dict, paper: dict) -> str:
    labs = [k for k in c if k != "paper"]
    rows = ["| surface | paper max / std % | " + " | ".join(f"{k} max / std % (worst point)" for k in labs) + " |",
            "|---|---|" + "---|" * len(labs)]
    for nm in NAMES:
        p = c["paper"][nm]
        rows.append(f"| {nm} | {p['max_abs_percent']:.2f} / {p['std_percent']:.2f} | " + " | ".join(
            f"{c[k]['misses'][nm]['max_abs_percent']:.2f} / {c[k]['misses'][nm]['std_percent']:.2f} "
            f"({c[k]['misses'][nm]['worst_point'][0]:.3f}, {c[k]['misses'][nm]['worst_point'][1]:.3f})" for k in labs)
                    + " |")
    lines = ["# Flap placement: free wake beside Drees (T-matrix controller, the paper's)", "",
             "β by the same rule on each inflow (Jv*/Jv(0) = 0.387 of the Eq. 13 optimum at the initial layout): "
             + ", ".join(f"{k} {c[k]['beta'][0]:.4g}" for k in labs) + ".", "",
             "## Misses of the quadratic at the nine CCD points (|RSM − analysis|/analysis)", "", *rows, ""]
    coef = ["| surface | coefficient | Eq. 17 | " + " | ".join(labs) + " |", "|---|---|---|" + "---|" * len(labs)]
    for nm in NAMES:
        for k in coefficient_names(2):
            coef.append(f"| {nm} | {k} | {paper['eq17'][nm][k]:+.4f} | "
                        + " | ".join(f"{c[l]['rsm'][nm][k]:+.4f}" for l in labs) + " |")
    lines += ["## Coefficients beside Eq. 17", "", *coef, ""]
    for k in labs:
        lines += [f"{k}:", "", *c[k]["discussion"], ""]
    lines += ["## Configurations A, B, C re-evaluated (RSM → analysis, error %)", ""]
    cfg = ["| config | " + " | ".join(f"{k}: stations, F_v RSM→analysis (err %), F_p RSM→analysis (err %)" for k in labs)
           + " |", "|---|" + "---|" * len(labs)]
    for lab in ("A", "B", "C"):
        cells = []
        for k in labs:
            q = c[k]["configurations"].get(lab)
            cells.append("—" if not q or q.get("F_v") is None else
                         f"({q['stations'][0]:.4f}, {q['stations'][1]:.4f}), {q['F_v_rsm']:.4f}→{q['F_v']:.4f} "
                         f"({q['F_v_error_percent']:+.2f}), {q['F_p_rsm']:.4f}→{q['F_p']:.4f} ({q['F_p_error_percent']:+.2f})")
        cfg.append(f"| {lab} | " + " | ".join(cells) + " |")
    lines += cfg + [""]
    fw = c.get("free_wake", {}).get("ccd_free_wake")
    if fw:
        lines += ["## Free wake: outer iterations per CCD point (baseline / T-matrix answer on its own wake)", "",
                  "| # | baseline | answer | Jv/Jv0 frozen baseline wake | Jv/Jv0 own wake |", "|---|---|---|---|---|"]
        for i, p in enumerate(fw):
            d = p["tmatrix"]
            lines.append(f"| {i + 1} | {d['baseline_outer_iterations']} | {d['outer_iterations']} | "
                         f"{d['Jv_ratio_frozen_wake']:.4f} | {d['Jv_ratio_own_wake']:.4f} |")
        lines.append("")
    lines += ["Timing, per CCD point as recorded when computed (setup + controller, s wall; summed / largest): "
              + ", ".join(f"{k} {sum(c[k]['ccd_point_time_s']):.0f} / {max(c[k]['ccd_point_time_s']):.0f}" for k in labs)
              + "; this run's nine-point design (resumed points count 0): "
              + ", ".join(f"{k} {c[k]['ccd_wall_time_s']:.0f} s" for k in labs) + "."]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "flap_placement_fw")
    ap.add_argument("--problem", type=Path, default=FW)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--only", choices=("free_wake", "drees"), default=None)
    a = ap.parse_args(argv)
    fw = RotorProblem.load(a.problem)
    problems = dict(free_wake=fw, drees=drees_twin(fw))
    runs = {}
    for lab, rp in problems.items():
        if a.only and lab != a.only:
            continue
        t0 = time.perf_counter()
        out = a.out / lab
        s = run(rp, out, lambda m, lab=lab: print(f"[{lab}] {m}", flush=True), workers=a.workers)
        (out / "summary.json").write_text(json.dumps(s, indent=2, default=json_default) + "\n")
        print(f"[{lab}] done in {time.perf_counter() - t0:.0f} s: {out / 'report.md'}", flush=True)
        runs[lab] = s
    paper = tomllib.loads(PAPER_FILE.read_text())
    c = comparison(runs, paper)
    (a.out / "comparison.json").write_text(json.dumps(c, indent=1, default=json_default) + "\n")
    (a.out / "comparison.md").write_text(markdown(c, paper))
    print((a.out / "comparison.md").read_text())
    return 0


if __name__ == "__main__":
    from periodic_ocp.core.interrupt import run_main

    sys.exit(run_main(main))
