#!/usr/bin/env python
"""Seed Chapter 6 (discrete controllable stiffness devices, dual-spring model): Tables 6.3–6.7 and
Figs. 6.1–6.8, ours beside the seed's.

Runs ``problems/ch6_dual_spring.toml`` (2,3/rev flap, 2,3/rev lag, 3,4/rev torsion, 2,3/rev flap +
lag; OCP, T-matrix and non-gradient search on the same model, μ = 0.30, Drees, 2F/2L/2T) and the
sweeps of Figs. 6.5–6.7 (root-element flap, lag, torsion stiffness ±25 %) and Fig. 6.8 (μ = 0.25–0.35),
each point re-optimised (OCP and scaled T-matrix, Wu = 1).  Writes to ``--out`` (default
``results/ch6_dual_spring``): ``tables.md``, ``summary.csv``, ``fig6_1.png`` … ``fig6_8.png``,
``ch6_dual_spring/cases/*.json``, ``sweep_*.csv``.  Progress on stdout; Ctrl-C keeps what finished
and a second run continues.

Usage:  OMP_NUM_THREADS=1 python scripts/ch6_dual_spring.py [--n-elements 24 --generations 3 --out DIR]
        [--only flap lag] [--no-sweeps] [--workers 2]
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from periodic_ocp.studies.stiffness_driver import (Report, add_arguments, prepare,  # noqa: E402
                                                   run_param_sweep, run_report, sweep_section)
from periodic_ocp.core.interrupt import run_main  # noqa: E402
from periodic_ocp.studies.stiffness_report import InputSet, root_change_table, set_records  # noqa: E402
from periodic_ocp.studies.stiffness_study import records_of  # noqa: E402
from periodic_ocp.studies.report import HUB, seed_tables  # noqa: E402

PROBLEM = ROOT / "problems" / "ch6_dual_spring.toml"

_SEED = seed_tables("ch6")    # problems/data/ch6_seed_tables.toml: Tables 6.2a, 6.3-6.7
#: Table 6.2a: baseline 4/rev hub loads, % Fz0 (5943 lb) / % Mz0 (5222 ft·lb), Drees, μ = 0.30
SEED_BASELINE = {k: _SEED["baseline"][k] for k in HUB}
_S = _SEED["sets"]
SETS = [
    InputSet.from_seed("flap", "2,3/rev flap device stiffness variation", _S["flap"]),
    InputSet.from_seed("lag", "2,3/rev lag device stiffness variation", _S["lag"]),
    InputSet.from_seed("torsion", "3,4/rev torsion device stiffness variation", _S["torsion"],
                       note="Table 6.5's title says '2, 3/rev'; its rows, Fig. 6.3 and §6.4 say 3,4/rev.  The Ch. 6 "
                            "torsion frequencies (Table 6.1) are not reproduced by the torsion-spring model "
                            "(RECONSTRUCTED_DATA.md)."),
    InputSet.from_seed("flaplag", "2,3/rev flap and lag device stiffness variations", _S["flaplag"]),
    InputSet.from_seed("flaplag_wu0", "2,3/rev flap and lag, no input penalty (Wu = 0; not a seed case)", _S["flaplag"],
                       source="— (Table 6.6 inputs for orientation)", numbers=False),
]
FIGURES = {"flap": ("fig6_1", "Fig. 6.1"), "lag": ("fig6_2", "Fig. 6.2"), "torsion": ("fig6_3", "Fig. 6.3"),
           "flaplag": ("fig6_4", "Fig. 6.4")}

#: Table 6.7: change in the root-load harmonics (% of baseline) with the Table 6.6 inputs
SEED_TABLE_6_7 = {k: v for k, v in _SEED["table_6_7"].items() if k != "source"}

#: Figs. 6.5-6.8: the swept parameter, its values, and the seed's text about the figure
FACTORS = [0.75, 0.875, 1.0, 1.125, 1.25]       # §6.6: flexure stiffness varied by ±25 %
SWEEPS = [
    ("flexure_flap", "EIy", FACTORS, 1.0, "Fig. 6.5", "root-element (flexure) flap stiffness EIβ,root / nominal",
     "§6.6: over 80 % reduction in Jz over the ±25 % range; Ju little sensitive"),
    ("flexure_lag", "EIz", FACTORS, 1.0, "Fig. 6.6", "root-element (flexure) lag stiffness EIζ,root / nominal",
     "§6.6: over 80 % reduction in Jz over the ±25 % range; Ju little sensitive"),
    ("flexure_torsion", "GJ", FACTORS, 1.0, "Fig. 6.7", "root-element (flexure) torsion stiffness GJroot / nominal",
     "§6.6: over 80 % reduction in Jz over the ±25 % range; Ju little sensitive"),
    ("advance_ratio", "mu", [0.25, 0.275, 0.30, 0.325, 0.35], 0.30, "Fig. 6.8", "advance ratio μ",
     "§6.7: uncontrolled Jz 30 % → 275 % of the μ = 0.30 value from μ = 0.25 to 0.35, controlled 6 % → 40 %"),
]
SEED_MARKS = {
    "Fig. 6.8": {"seed text: uncontrolled": ([0.25, 0.30, 0.35], [30, 100, 275]),
                 "seed text: controlled (Table 6.6 at μ = 0.30)": ([0.25, 0.30, 0.35], [6, 14.28, 40])},
}
for _f in ("Fig. 6.5", "Fig. 6.6", "Fig. 6.7"):
    SEED_MARKS[_f] = {"seed at nominal (Tables 6.2a, 6.6)": ([1.0, 1.0], [100, 14.28])}

CAPTION = "Drees inflow, μ = 0.30, 2F/2L/2T, as the seed"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_arguments(ap, "results/ch6_dual_spring")
    a = ap.parse_args(argv)
    out = a.out
    out.mkdir(parents=True, exist_ok=True)
    dev = f" DEVELOPMENT RUN: n_elements = {a.n_elements}, GA generations = {a.generations}." if (
        a.n_elements or a.generations) else ""
    report = Report(out, "Ch. 6 discrete controllable stiffness devices (dual-spring model): ours beside the seed's", [
        "Seed 000, Chapter 6 (Tables 6.1-6.7, Figs. 6.1-6.8).  Ours: problems/ch6_dual_spring.toml — the same "
        "Drees inflow, μ = 0.30 and 2F/2L/2T modes as the seed; blade data problems/data/blade_dual_spring.toml "
        "(RECONSTRUCTED_DATA.md).  Every method sees the same model, inputs, limits (0.05 K̄ ≤ K(ψ) ≤ 2 K̄) and "
        "objective J = Jz + Ju with Wu = 1 (Ju = 100 Wu uᵀu, our reading of Eq. 3.4; see the problem file)." + dev,
        f"Seed baseline (Table 6.2a, % Fz0 / % Mz0): " + ", ".join(f"{k} {v}" for k, v in SEED_BASELINE.items()) +
        ".  Our baseline is in each hub-load table ('ours: baseline')."])

    def steps():
        cfg = prepare(PROBLEM, a, out / "ch6_dual_spring")
        only = None if a.only is None else {c.name for c in cfg.cases
                                            if any(c.name.startswith(p + "_") for p in a.only)}
        records = records_of(cfg, out / "ch6_dual_spring", only=only, run=not a.no_cases)
        report.add_sets(SETS, records, FIGURES, out, CAPTION)
        fl = set_records(SETS[3], records)
        best = min((fl[lab] for lab in ("ocp", "ocp_tm") if lab in fl), key=lambda r: r["J"], default=None)
        if best is not None:
            report.add(["### Table 6.7: change in the harmonics of the blade root loads, 2,3/rev flap + lag "
                        f"(ours: the OCP, J = {best['J']:.2f})", ""] + root_change_table(best, SEED_TABLE_6_7, "Table 6.7"))
        for name, param, values, nominal, fig_id, xlabel, seed_text in SWEEPS:
            rows = run_param_sweep(PROBLEM, param, values, a, out / f"sweep_{name}.csv")
            n = fig_id.split()[-1].replace(".", "_")
            report.add(sweep_section(rows, nominal, xlabel, out / f"fig{n}.png", fig_id,
                                     "2,3/rev flap + lag, re-optimised at every point, Wu = 1 (Drees, 2F/2L/2T)",
                                     SEED_MARKS.get(fig_id), seed_text))

    return run_report(report, steps, a, out)


if __name__ == "__main__":
    sys.exit(run_main(main))
