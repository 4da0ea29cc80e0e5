#!/usr/bin/env python
"""Seed Chapter 7 (discrete controllable stiffness devices, single-spring model, 10 modes): Tables
7.3–7.7 and Figs. 7.1–7.10, and Appendix I Tables I.1/I.2 (the Ch. 7 blade with Drees inflow, μ = 0.35,
2F/2L/2T — the seed's like-for-like Drees reference), ours beside the seed's.

The seed's Ch. 7 results use a FREE-WAKE inflow; ours use Drees inflow (the inflow is pluggable, no
free wake yet), so Ch. 7's numbers are for orientation and Appendix I is the like-for-like check.

Runs ``problems/ch7_single_spring.toml`` (flap, lag, torsion with Wu = 0.02 / 0.015, flap + lag),
``problems/ch7_torsion_2k.toml`` (Table 7.5c) and ``problems/appI_single_spring_drees.toml`` (Tables
I.1, I.2), then the sweeps of Figs. 7.7–7.9 (root-element flap, lag, torsion stiffness ±25 %) and
Fig. 7.10 (μ = 0.25–0.35), each point re-optimised (OCP and scaled T-matrix, 2,3/rev flap + lag,
Wu = 1).  Writes to ``--out`` (default ``results/ch7_single_spring``): ``tables.md``, ``summary.csv``,
``fig7_1.png`` … ``fig7_10.png``, ``figI_flap.png`` …, ``<problem>/cases/*.json``, ``sweep_*.csv``.
Progress on stdout; Ctrl-C keeps what finished and a second run continues.

Usage:  OMP_NUM_THREADS=1 python scripts/ch7_single_spring.py [--n-elements 24 --generations 3 --out DIR]
        [--only flap torsion_a] [--no-sweeps] [--skip ch7 appI torsion2k] [--workers 2]
"""
from __future__ import annotations

import argparse
import sys
import textwrap
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from periodic_ocp.studies.stiffness_driver import (Report, add_arguments, prepare,  # noqa: E402
                                                   run_param_sweep, run_report, sweep_section)
from periodic_ocp.core.interrupt import run_main  # noqa: E402
from periodic_ocp.studies.stiffness_report import (InputSet, root_change_table, seed_jz, set_records,  # noqa: E402
                                                   stiffness_figure)
from periodic_ocp.studies.stiffness_study import records_of  # noqa: E402
from periodic_ocp.studies.report import HUB, save_figure, seed_tables  # noqa: E402

PROBLEMS = {"ch7": ROOT / "problems" / "ch7_single_spring.toml",
            "torsion2k": ROOT / "problems" / "ch7_torsion_2k.toml",
            "appI": ROOT / "problems" / "appI_single_spring_drees.toml"}
FREE_WAKE = "seed: FREE-WAKE inflow; ours: Drees inflow, μ = 0.30, 4F/4L/2T"

_SEED = seed_tables("ch7")    # problems/data/ch7_seed_tables.toml: Tables 7.2a, 7.3-7.7, I.1, I.2
#: Table 7.2a: baseline 4/rev hub loads (free wake, μ = 0.30), % Fz0 (5914 lb) / % Mz0 (4878 ft·lb)
SEED_BASELINE = {k: _SEED["baseline"][k] for k in HUB}
_S = _SEED["sets"]
_FW = "Free-wake inflow in the seed."
SETS_CH7 = [
    InputSet.from_seed("flap", "2,3/rev flap device stiffness variation (Wu = I)", _S["flap"], note=_FW),
    InputSet.from_seed("lag", "2,3/rev lag device stiffness variation (Wu = I)", _S["lag"],
                       note="Free-wake inflow in the seed; §7.3: K between 53 % and 150 % of K̄."),
    InputSet.from_seed("torsion_a", "3,4/rev torsion device stiffness variation, Wu = 0.02 I", _S["torsion_a"],
                       note="Free-wake inflow in the seed; no Jz printed."),
    InputSet.from_seed("torsion_b", "3,4/rev torsion device stiffness variation, Wu = 0.015 I", _S["torsion_b"],
                       note="Free-wake inflow in the seed; no Jz printed."),
    InputSet.from_seed("flaplag", "2,3/rev flap and lag device stiffness variations (Wu = I)", _S["flaplag"], note=_FW),
    InputSet.from_seed("flaplag_wu0", "2,3/rev flap and lag, no input penalty (Wu = 0; not a seed case)", _S["flaplag"],
                       source="— (Table 7.6 inputs for orientation)", numbers=False),
]
SETS_2K = [InputSet.from_seed("torsion_c", "3,4/rev torsion device at 2 Kφ, Wu = 0.015 I (amplitudes ΔKφ / 2Kφ)",
                              _S["torsion_c"], note="Free-wake inflow in the seed; our baseline here is the 2 Kφ rotor.")]
FIG_CH7 = {"flap": ("fig7_1", "Fig. 7.1"), "lag": ("fig7_3", "Fig. 7.3"), "torsion_a": ("fig7_4", "Fig. 7.4"),
           "flaplag": ("fig7_6", "Fig. 7.6")}

#: Tables I.1 (inputs) and I.2 (4/rev hub loads, % Fz0 = 6042 lb / % Mz0 = 6556 ft·lb): Drees, μ = 0.35, 2F/2L/2T
SEED_I2_BASE = {k: _SEED["appendix_i_baseline"][k] for k in HUB}
SEED_I2 = {d: e["hub_4p_percent"] for d, e in _SEED["appendix_i"].items()}
SETS_I = []
for _d, _h in (("flap", "2,3/rev flap"), ("lag", "2,3/rev lag"), ("torsion", "3,4/rev torsion")):
    for _suffix, _wu in (("", "Wu = I"), ("_wu0", "Wu = 0")):
        _s = InputSet.from_seed(f"{_d}{_suffix}", f"Appendix I: {_h} device, {_wu} (Drees, μ = 0.35, 2F/2L/2T)",
                                _SEED["appendix_i"][_d], seed_hub=SEED_I2[_d], seed_baseline_hub=SEED_I2_BASE,
                                note="Seed Jz computed from Table I.2 as (100/6) Σ (h/h0)² (two-digit table values). "
                                     "Wu is not stated in Appendix I.")
        _s.seed_jz = seed_jz(SEED_I2[_d], SEED_I2_BASE)
        SETS_I.append(_s)
FIG_I = {"flap": ("figI_flap", "Table I.2 (flap)"), "lag": ("figI_lag", "Table I.2 (lag)"),
         "torsion": ("figI_torsion", "Table I.2 (torsion)")}

#: Table 7.7: change in root-load harmonics (% of baseline) with the Table 7.6 inputs (free wake)
SEED_TABLE_7_7 = {k: v for k, v in _SEED["table_7_7"].items() if k != "source"}

FACTORS = [0.75, 0.875, 1.0, 1.125, 1.25]       # §7.6: flexure stiffness varied by up to ±25 %
_S76 = "§7.6: 25-35 % reduction in Jz over the range (free wake); Ju rises slightly as the flap or lag flexure softens"
SWEEPS = [
    ("flexure_flap", "EIy", FACTORS, 1.0, "Fig. 7.7", "root-element (flexure) flap stiffness EIβ,root / nominal", _S76),
    ("flexure_lag", "EIz", FACTORS, 1.0, "Fig. 7.8", "root-element (flexure) lag stiffness EIζ,root / nominal", _S76),
    ("flexure_torsion", "GJ", FACTORS, 1.0, "Fig. 7.9", "root-element (flexure) torsion stiffness GJroot / nominal", _S76),
    ("advance_ratio", "mu", [0.25, 0.275, 0.30, 0.325, 0.35], 0.30, "Fig. 7.10", "advance ratio μ",
     "§7.7 (free wake): uncontrolled Jz 400 / 100 / 320 at μ = 0.25 / 0.30 / 0.35; controlled 55 % below the "
     "uncontrolled at 0.25, about 33 % below at 0.30-0.35.  The low-speed rise is a wake effect (§7.7) that "
     "Drees inflow does not model"),
]
SEED_MARKS = {"Fig. 7.10": {"seed text: uncontrolled (free wake)": ([0.25, 0.30, 0.35], [400, 100, 320]),
                            "seed text: controlled (free wake)": ([0.25, 0.30, 0.35], [180, 67.23, 214])}}
for _f in ("Fig. 7.7", "Fig. 7.8", "Fig. 7.9"):
    SEED_MARKS[_f] = {"seed at nominal (free wake; Tables 7.2a, 7.6)": ([1.0, 1.0], [100, 67.23])}


def fig7_2(out: Path, records: dict) -> list[str]:
    """Fig. 7.2: the flap device stiffness over one revolution, ours (OCP, T-matrix) and the seed's."""
    s = SETS_CH7[0]
    recs = set_records(s, records)
    if not recs:
        return []
    ours = {}
    for lab, name in (("ocp", "ours: OCP"), ("tm", "ours: T-matrix")):
        if lab in recs:
            r = recs[lab]
            terms = [(i["harmonic"], i["amplitude_percent"], i["phase_deg"]) for i in r["inputs"]]
            ours[f"{name} ({100 * r['min_property_fraction']['flap']:.0f}–{100 * r['max_property_fraction']['flap']:.0f} %)"] = terms
    p = stiffness_figure(out / "fig7_2.png", ours, s.seed_inputs,
                         f"Fig. 7.2: optimal 2,3/rev flap device stiffness over one revolution (Table 7.3 inputs); {FREE_WAKE}")
    return ["### Fig. 7.2: flap device stiffness over one revolution", "", f"![Fig. 7.2]({p.name})", "",
            f"*{p.name}*: K(ψ)/K̄ with the seed's Table 7.3 inputs (§7.2: bounded between 35 % and 160 % of K̄) and "
            f"ours; {FREE_WAKE}.", ""]


def fig7_5(out: Path, records: dict, records_2k: dict) -> list[str]:
    """Fig. 7.5: Fz4p with the three torsion cases (Wu = 0.02, 0.015 at Kφ; 0.015 at 2Kφ)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    bars, labels = [], []
    for name, recs_all, lab in (("torsion_a", records, "Kφ, Wu = 0.02"), ("torsion_b", records, "Kφ, Wu = 0.015"),
                                ("torsion_c", records_2k, "2Kφ, Wu = 0.015")):
        r = recs_all.get(f"{name}_ocp")
        if r is None:
            continue
        bars.append((r["baseline_hub_Np_percent"]["Fz"], r["hub_Np_percent"]["Fz"]))
        labels.append(lab)
    if not bars:
        return []
    fig, ax = plt.subplots(figsize=(7, 4))
    x = np.arange(len(bars))
    ax.bar(x - 0.2, [b[0] for b in bars], 0.4, label="uncontrolled", color="0.6")
    ax.bar(x + 0.2, [b[1] for b in bars], 0.4, label="ours: OCP, 3,4/rev torsion")
    ax.set_xticks(x, labels)
    ax.set_ylabel("Fz4p [% Fz0]")
    ax.set_title(textwrap.fill(f"Fig. 7.5: Fz4p with optimal 3,4/rev torsion stiffness variation; {FREE_WAKE}", 95),
                 fontsize=8)
    ax.legend(fontsize=8)
    ax.grid(axis="y", alpha=0.3)
    save_figure(fig, out / "fig7_5.png", 110)
    lines = ["### Fig. 7.5: Fz4p with the three torsion cases (Tables 7.5a-c)", "", "![Fig. 7.5](fig7_5.png)", "",
             f"*fig7_5.png*: §7.4: 'only small improvements are possible'; {FREE_WAKE}.", "",
             "| case | Fz4p uncontrolled [% Fz0] | Fz4p OCP [% Fz0] | reduction [%] |", "|---|---|---|---|"]
    for lab, (b, h) in zip(labels, bars):
        lines.append(f"| {lab} | {b:.4f} | {h:.4f} | {100 * (1 - h / b):.1f} |")
    return lines + [""]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_arguments(ap, "results/ch7_single_spring")
    ap.add_argument("--skip", nargs="*", default=[], choices=list(PROBLEMS), help="problem files not to run")
    a = ap.parse_args(argv)
    out = a.out
    out.mkdir(parents=True, exist_ok=True)
    dev = f" DEVELOPMENT RUN: n_elements = {a.n_elements}, GA generations = {a.generations}." if (
        a.n_elements or a.generations) else ""
    report = Report(out, "Ch. 7 discrete controllable stiffness devices (single-spring model) and Appendix I: "
                         "ours beside the seed's", [
        "Seed 000, Chapter 7 (Tables 7.1-7.7, Figs. 7.1-7.10) and Appendix I (Tables I.1, I.2).  **The seed's Ch. 7 "
        "results use a free-wake inflow; ours use Drees inflow** (no free wake yet), so the Ch. 7 tables compare "
        "unlike inflow models; Appendix I (Drees, μ = 0.35, 2F/2L/2T) is the like-for-like check of this blade.  "
        "Blade data problems/data/blade_single_spring.toml (Table 7.1; RECONSTRUCTED_DATA.md).  Every method sees the "
        "same model, inputs, limits (0.05 K̄ ≤ K(ψ) ≤ 2 K̄) and objective J = Jz + Ju (Ju = 100 Wu uᵀu, our reading of "
        "Eq. 3.4; the weights are in each problem file)." + dev,
        "Seed baseline (Table 7.2a, free wake, % Fz0 / % Mz0): " + ", ".join(f"{k} {v}" for k, v in SEED_BASELINE.items()) +
        ".  Our Drees baseline is in each hub-load table ('ours: baseline')."])

    def steps():
        records = records_2k = {}
        for key, sets, figs, caption, group in (
                ("ch7", SETS_CH7, FIG_CH7, f"Drees inflow, μ = 0.30, 4F/4L/2T ({FREE_WAKE.split(';')[0]})", "Ch. 7"),
                ("torsion2k", SETS_2K, {}, "Drees, μ = 0.30, 4F/4L/2T, 2Kφ", "Ch. 7"),
                ("appI", SETS_I, FIG_I, "Drees inflow, μ = 0.35, 2F/2L/2T, as the seed", "App. I")):
            if key in a.skip:
                continue
            cfg = prepare(PROBLEMS[key], a, out / PROBLEMS[key].stem)
            only = None if a.only is None else {c.name for c in cfg.cases
                                                if any(c.name.startswith(p + "_") for p in a.only)}
            recs = records_of(cfg, out / PROBLEMS[key].stem, only=only, run=not a.no_cases)
            if key == "appI":
                report.add(["## Appendix I: the Ch. 7 blade with Drees inflow, μ = 0.35, 2F/2L/2T (Tables I.1, I.2)", ""])
            elif key == "ch7":
                records = recs
                report.add(["## Chapter 7 (μ = 0.30, 4F/4L/2T; seed free wake, ours Drees)", ""])
            else:
                records_2k = recs
            report.add_sets(sets, recs, figs, out, caption, group)
            if key == "ch7":
                report.add(fig7_2(out, recs))
                fl = set_records(SETS_CH7[4], recs)
                best = min((fl[lab] for lab in ("ocp", "ocp_tm") if lab in fl), key=lambda r: r["J"], default=None)
                if best is not None:
                    report.add(["### Table 7.7: change in the harmonics of the blade root loads, 2,3/rev flap + lag "
                                f"(ours: the OCP, J = {best['J']:.2f}; seed free wake, ours Drees)", ""]
                               + root_change_table(best, SEED_TABLE_7_7, "Table 7.7 (free wake)"))
            if key == "torsion2k":
                report.add(fig7_5(out, records, records_2k))
        for name, param, values, nominal, fig_id, xlabel, seed_text in SWEEPS:
            rows = run_param_sweep(PROBLEMS["ch7"], param, values, a, out / f"sweep_{name}.csv")
            n = fig_id.split()[-1].replace(".", "_")
            report.add(sweep_section(rows, nominal, xlabel, out / f"fig{n}.png", fig_id,
                                     "2,3/rev flap + lag, re-optimised at every point, Wu = 1 (ours Drees, 4F/4L/2T; "
                                     "seed free wake)", SEED_MARKS.get(fig_id), seed_text))

    return run_report(report, steps, a, out)


if __name__ == "__main__":
    sys.exit(run_main(main))
