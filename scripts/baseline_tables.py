"""Regenerate the seed's baseline tables beside ours: Tables 4.1a/b, 6.2a-d, 7.2, 8.2, I.2.

Runs the baseline problem files (problems/ch4_baseline.toml, ch6_baseline.toml, ch7_baseline.toml,
ch7_baseline_drees.toml, ch8_baseline.toml) and writes, to ``--out`` (default results/baseline):
``tables.md`` (Markdown: seed, ours and ours/seed for every component), ``tables.csv`` and each
study's ``summary.json`` with its figures.  One line per flight condition; Ctrl-C keeps what is done.
Usage: python scripts/baseline_tables.py [--out results/baseline] [--only ch4_baseline ...]
"""
from __future__ import annotations

import argparse
import csv
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from periodic_ocp.config import load_problem  # noqa: E402
from periodic_ocp.core.interrupt import exit_status, run_main  # noqa: E402
from periodic_ocp.studies.rotor import run as run_rotor  # noqa: E402
from periodic_ocp.studies.report import HUB, ROOT_LOADS  # noqa: E402

FILES = {
    "ch4_baseline": "Table 4.1 (Drees, 2F/2L/2T, μ = 0.30)",
    "ch6_baseline": "Table 6.2 (Drees, 2F/2L/2T, μ = 0.30 and 0.35)",
    "ch7_baseline_drees": "Table I.2 (Drees, 2F/2L/2T, μ = 0.35, Ch. 7 blade)",
    "ch7_baseline": "Table 7.2 (seed: free wake; ours: Drees; 4F/4L/2T, μ = 0.30)",
    "ch8_baseline": "Table 8.2 (seed: free wake; ours: Drees; 4F/4L/2T, μ = 0.35)",
}


def fmt(v, digits=4):
    return "—" if v is None else f"{v:.{digits}g}"


def tables_for(name: str, caption: str, summary: dict, rows: list) -> list[str]:
    out = [f"## {name}: {caption}", ""]
    for case, rec in summary["cases"].items():
        ref = rec.get("reference") or {}
        out += [f"### {case}: μ = {rec['mu']:.2f}", "",
                f"Trim: " + ", ".join(f"{k[:-4]} {v:.2f}°" for k, v in rec["trim"].items() if k.endswith("_deg")),
                ""]
        out += ["| quantity | seed | ours | ours/seed |", "|---|---|---|---|"]
        for k in ("Fz0_lb", "Mz0_ftlb"):
            r = ref.get(k)
            out.append(f"| {k} | {fmt(r['seed']) if r else '—'} | {rec[k]:.0f} | {fmt(r['ratio'], 3) if r else '—'} |")
            rows.append(dict(study=name, case=case, quantity=k, harmonic="", seed=r["seed"] if r else "",
                             ours=rec[k], ratio=r["ratio"] if r else ""))
        out.append(f"| energy-method torque [ft·lb] | — | {rec['energy_method_torque_ftlb']:.0f} | — |")
        out += ["", f"4/rev vibratory hub loads [% Fz0, % Mz0] ({ref.get('source', 'no seed values')})", "",
                "| component | seed | ours | ours/seed |", "|---|---|---|---|"]
        hub = ref.get("hub_4p_percent", {})
        for k in HUB:
            r = hub.get(k)
            out.append(f"| {k}4p | {fmt(r['seed']) if r else '—'} | {rec['hub_Np_percent'][k]:.4f} | "
                       f"{fmt(r['ratio'], 3) if r else '—'} |")
            rows.append(dict(study=name, case=case, quantity=f"{k}4p", harmonic=4, seed=r["seed"] if r else "",
                             ours=rec["hub_Np_percent"][k], ratio=r["ratio"] if r else ""))
        rl = ref.get("root_load_harmonics")
        units = ref.get("root_load_units", "fraction")
        key = "root_load_harmonics" if units == "fraction" else "root_load_harmonics_nondim"
        unit_text = ("fractions of Fz0 (shears) and Mz0 (moments)" if units == "fraction"
                     else "m0Ω²R² (shears), m0Ω²R³ (moments)")
        out += ["", f"Blade root loads, amplitudes at 1…5/rev, {unit_text}; each cell seed / ours (ratio)", "",
                "| load | 1/rev | 2/rev | 3/rev | 4/rev | 5/rev |", "|---|---|---|---|---|---|"]
        for k in ROOT_LOADS:
            ours = rec[key][k]
            if rl and k in rl:
                cells = [f"{s:.4g} / {o:.4g} ({r:.2f})" for s, o, r in zip(rl[k]["seed"], ours, rl[k]["ratio"])]
                for n, (s, o, r) in enumerate(zip(rl[k]["seed"], ours, rl[k]["ratio"]), 1):
                    rows.append(dict(study=name, case=case, quantity=k, harmonic=n, seed=s, ours=o, ratio=r))
            else:
                cells = [f"— / {o:.4g}" for o in ours]
            out.append(f"| {k} | " + " | ".join(cells) + " |")
        out.append("")
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("results/baseline"))
    ap.add_argument("--only", nargs="*", choices=list(FILES), help="run only these studies")
    a = ap.parse_args(argv)
    a.out.mkdir(parents=True, exist_ok=True)
    lines = ["# Baseline rotor tables: ours beside the seed's", "",
             "Ours: coupled propulsive trim and periodic response, one IPOPT solve each; Drees inflow throughout "
             "(the seed's Ch. 7 and 8 tables use free-wake inflow and are shown for orientation). "
             "Ratios are ours/seed of amplitudes.", ""]
    rows: list = []
    t0 = time.perf_counter()
    status = 0
    try:
        for name in a.only or FILES:
            print(f"[{name}] {FILES[name]}", flush=True)
            summary = run_rotor(load_problem(ROOT / "problems" / f"{name}.toml"), a.out / name,
                                lambda m: print("   " + m, flush=True))
            (a.out / name / "summary.json").write_text(json.dumps(summary, indent=2, default=float))
            lines += tables_for(name, FILES[name], summary, rows)
            (a.out / "tables.md").write_text("\n".join(lines) + "\n")
    except KeyboardInterrupt as exc:
        lines += ["", "**Interrupted — the tables above are the finished studies.**"]
        print("interrupted", file=sys.stderr)
        status = exit_status(exc)
    (a.out / "tables.md").write_text("\n".join(lines) + "\n")
    with open(a.out / "tables.csv", "w", newline="") as f:
        w = csv.DictWriter(f, ["study", "case", "quantity", "harmonic", "seed", "ours", "ratio"])
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {a.out / 'tables.md'} and tables.csv ({time.perf_counter() - t0:.0f} s)")
    return status


if __name__ == "__main__":
    sys.exit(run_main(main))
