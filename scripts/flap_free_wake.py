"""The flap rotor with Drees and with free-wake inflow side by side (issue 11, items 3–4).

Runs problems/flap_control_fw.toml (T-matrix and OCP with the free wake) and the same problem with
``[model] inflow = "drees"`` (its ``[inflow]`` table dropped) through the study pipeline, then writes
``OUT/summary.json`` and ``OUT/summary.md``: the baseline 4/rev hub loads, T-matrix Jv/Jv0, OCP
Jv/Jv0 of both inflows, the free wake's outer iterations per method and the T-matrix answer's Jv on
the baseline's frozen wake beside its own wake.  Case records resume from ``OUT/{drees,free_wake}``.
Usage: python scripts/flap_free_wake.py [--out results/flap_free_wake] [--problem FILE]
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
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "results" / "flap_free_wake"))
    ap.add_argument("--problem", default=str(ROOT / "problems" / "flap_control_fw.toml"))
    a = ap.parse_args(argv)
    out = Path(a.out)
    fw = load_problem(a.problem)
    res = {}
    for name, pr in (("drees", drees_variant(fw)), ("free_wake", fw)):
        print(f"== {name}")
        _, records = run_problem(pr, out / name, print)
        res[name] = closing_numbers(records)
    (out / "summary.json").write_text(json.dumps(res, indent=2, default=json_default))
    md = markdown(res)
    (out / "summary.md").write_text(md)
    print(md)
    return 0


if __name__ == "__main__":
    from periodic_ocp.core.interrupt import run_main

    sys.exit(run_main(main))
