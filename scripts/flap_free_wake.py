"""The flap rotor with Drees and with free-wake inflow side by side (issue 11, items 3–4).

Runs problems/flap_control_fw.toml (T-matrix and OCP with the free wake) and the same problem with
``[model] inflow = "drees"`` (its ``[inflow]`` table dropped) through the study pipeline, then writes
``OUT/summary.json`` and ``OUT/summary.md``: the baseline 4/rev hub loads, T-matrix Jv/Jv0, OCP
Jv/Jv0 of both inflows, the free wake's outer iterations per method and the T-matrix answer's Jv on
the baseline's frozen wake beside its own wake.  Case records resume from ``OUT/{drees,free_wake}``.
``--flap-lift-check`` also re-evaluates the free-wake T-matrix and OCP inputs on their own wake with
the flaps' lift left out of the wake's bound circulation (the coupling hook switched off).
Usage: python scripts/flap_free_wake.py [--out results/flap_free_wake] [--problem FILE] [--flap-lift-check] [--tmatrix-own-wake]

Measured (problems/flap_control_fw.toml: 2F/2L/2T, 16 elements, the 7.5° / 2-revolution wake of
ch8_baseline_fw.toml), Drees | free wake: baseline Jv0 7.38e-7 | 8.96e-5 (13 outer iterations); T-matrix
Jv/Jv0 0.051 | 0.804 (own wake, 7 outer; 0.723 on the baseline's frozen wake); OCP 0.011 | 0.255 (13 outer).
With the earlier 10° / core 0.05 R wake (before the warm-start root-vortex fix), the numbers below:
baseline 2.19e-4 (4/rev Fz 0.6 | 16 % of thrust), T-matrix 0.724, OCP 0.454.
Flap lift left out of the wake: T-matrix inputs 0.673, OCP inputs 0.339 (instead of 0.724, 0.454).
``--tmatrix-own-wake``: the T-matrix with every plant call on its own converged wake gives 0.765 (scale
0.042 to the 4° limit; 20 plant calls, 74 outer iterations, 194 s) against 0.724 for the default
(identified on the baseline's frozen wake: scale 0.118, 35 s) — the default is kept.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from periodic_ocp.config import load_problem, problem_from_dict  # noqa: E402
from periodic_ocp.rotor.hub_loads import HUB_COMPONENTS  # noqa: E402
from periodic_ocp.studies.output import json_default  # noqa: E402
from periodic_ocp.studies.runner import run_problem  # noqa: E402


def drees_variant(problem):
    """The same flap problem with Drees inflow."""
    d = problem.to_dict()
    d.pop("inflow", None)
    d["model"]["inflow"] = "drees"
    t = problem_from_dict(d, problem.source + " (drees)")
    t.base_dir = getattr(problem, "base_dir", ROOT / "problems")
    return t


def closing_numbers(records: dict) -> dict:
    any_rec = next(iter(records.values()))
    out = dict(baseline_hub_4p=dict(zip(HUB_COMPONENTS, any_rec.baseline_hub_Np_amp)),
               Jv_baseline=any_rec.Jv_baseline)
    for name, r in records.items():
        fw = (r.details or {}).get("free_wake") or {}
        m = fw.get("method") or {}
        out[name] = dict(Jv=r.Jv, Jv_ratio=r.Jv / r.Jv_baseline, outer_iterations=fw.get("outer_iterations"),
                         baseline_outer_iterations=fw.get("baseline_outer_iterations"),
                         Jv_ratio_baseline_wake=(m["Jv_baseline_wake"] / r.Jv_baseline
                                                 if "Jv_baseline_wake" in m else None),
                         ipopt_iterations=m.get("ipopt_iterations"), wall_time_s=r.wall_time_s,
                         verified=(r.verification or {}).get("verified"))
    return out


def flap_lift_check(problem, cases: Path) -> dict:
    """Jv/Jv0 of each case's inputs on their own wake with and without the flaps' lift in the wake."""
    import numpy as np

    from periodic_ocp.rotor.flap_cases import build_flap_rotor
    from periodic_ocp.rotor.flap_wake import evaluate_own_wake
    from periodic_ocp.studies.flap import read_problem

    cfg = read_problem(problem)
    fr = build_flap_rotor(cfg, cfg["flaps"], cfg["control"], cfg["mu"])
    b = fr.baseline()
    out = {}
    for f in sorted((cases / "cases").glob("*.json")):
        rec = json.loads(f.read_text())
        rec = rec.get("record", rec)
        u = np.radians([v for fl in rec["flaps"] for cs in fl["delta_harmonics"].values() for v in cs])
        with_lift = evaluate_own_wake(fr, u)
        fr.extra_circulation = lambda sol, edges, psi: 0.0   # the coupling hook off
        try:
            without = evaluate_own_wake(fr, u)
        finally:
            del fr.extra_circulation
        out[f.stem] = dict(Jv_ratio_with_flap_lift=with_lift.Jv / b.Jv, Jv_ratio_without_flap_lift=without.Jv / b.Jv)
        print(f"{f.stem}: Jv/Jv0 on its own wake {out[f.stem]['Jv_ratio_with_flap_lift']:.4f} with the flaps' lift "
              f"in the wake, {out[f.stem]['Jv_ratio_without_flap_lift']:.4f} without")
    return out


def tmatrix_identified_on_own_wakes(problem) -> dict:
    """The T-matrix controller with every plant call on its own converged wake (flap_wake.tmatrix_own_wake)."""
    from periodic_ocp.rotor.flap_cases import build_flap_rotor
    from periodic_ocp.rotor.flap_wake import tmatrix_own_wake
    from periodic_ocp.studies.flap import read_problem

    cfg = read_problem(problem)
    fr = build_flap_rotor(cfg, cfg["flaps"], cfg["control"], cfg["mu"])
    b = fr.baseline()
    r = tmatrix_own_wake(fr, delta=cfg["control"]["perturbation"], iterations=cfg["control"]["iterations"])
    out = dict(Jv_ratio=r.Jv / b.Jv, scale=r.info["scale"], response_solves=r.response_solves,
               outer_iterations_total=r.info["outer_iterations_total"],
               answer_outer_iterations=r.info["free_wake"]["outer_iterations"], wall_time_s=r.wall_time_s)
    print(f"T-matrix identified on own wakes: Jv/Jv0 {out['Jv_ratio']:.4f} (scale {out['scale']:.3f}, "
          f"{out['outer_iterations_total']} outer iterations over {out['response_solves']} plant calls)")
    return out


def markdown(res: dict) -> str:
    d, f = res["drees"], res["free_wake"]
    lines = ["| quantity | Drees | free wake |", "|---|---|---|"]
    for k in HUB_COMPONENTS:
        lines.append(f"| baseline 4/rev {k} | {d['baseline_hub_4p'][k]:.4e} | {f['baseline_hub_4p'][k]:.4e} |")
    lines.append(f"| baseline Jv0 | {d['Jv_baseline']:.4e} | {f['Jv_baseline']:.4e} |")
    for m in ("tmatrix", "ocp"):
        if m in d and m in f:
            lines.append(f"| {m} Jv/Jv0 | {d[m]['Jv_ratio']:.4f} | {f[m]['Jv_ratio']:.4f} |")
    for m in ("tmatrix", "ocp"):
        if m in f:
            lines.append(f"| {m} outer iterations (baseline) | – | {f[m]['outer_iterations']} "
                         f"({f[m]['baseline_outer_iterations']}) |")
    if f.get("tmatrix", {}).get("Jv_ratio_baseline_wake") is not None:
        lines.append(f"| tmatrix Jv/Jv0 on the baseline's frozen wake | – | "
                     f"{f['tmatrix']['Jv_ratio_baseline_wake']:.4f} |")
    if res.get("tmatrix_own_wake"):
        lines.append(f"| tmatrix Jv/Jv0, every plant call on its own wake | – | {res['tmatrix_own_wake']['Jv_ratio']:.4f} |")
    for m, v in (res.get("flap_lift_check") or {}).items():
        lines.append(f"| {m} Jv/Jv0 own wake, flaps' lift left out of the wake | – | "
                     f"{v['Jv_ratio_without_flap_lift']:.4f} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "results" / "flap_free_wake"))
    ap.add_argument("--problem", default=str(ROOT / "problems" / "flap_control_fw.toml"))
    ap.add_argument("--flap-lift-check", action="store_true")
    ap.add_argument("--tmatrix-own-wake", action="store_true")
    a = ap.parse_args(argv)
    out = Path(a.out)
    fw = load_problem(a.problem)
    res = {}
    for name, pr in (("drees", drees_variant(fw)), ("free_wake", fw)):
        print(f"== {name}")
        _, records = run_problem(pr, out / name, print)
        res[name] = closing_numbers(records)
    if a.flap_lift_check:
        res["flap_lift_check"] = flap_lift_check(fw, out / "free_wake")
    if a.tmatrix_own_wake:
        res["tmatrix_own_wake"] = tmatrix_identified_on_own_wakes(fw)
    (out / "summary.json").write_text(json.dumps(res, indent=2, default=json_default))
    md = markdown(res)
    (out / "summary.md").write_text(md)
    print(md)
    return 0


if __name__ == "__main__":
    from periodic_ocp.core.interrupt import run_main

    sys.exit(run_main(main))
