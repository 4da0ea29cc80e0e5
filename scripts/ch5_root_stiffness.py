#!/usr/bin/env python
"""Seed 000, Chapter 5: optimal multi-cyclic root-element stiffness variation — the joint OCP beside the
seed's gradient-based (T-matrix) and non-gradient (genetic) optimisations, on the same model.

Runs ``problems/ch5_root_stiffness.toml`` (μ = 0.30, 2F/2L/2T, Drees) and writes into ``--out``
(default ``results/ch5_root_stiffness``):

* ``tables.md`` — the inputs of Table 5.2 and Tables 5.3a–c (seed's amplitude/phase beside ours for
  each method), the methods compared on the same inputs and limits (Jz, Ju, wall time, response
  solves, verification), the seed's inputs evaluated on our model, Tables 5.1 and 5.4 (root loads),
  and the sweeps of Figs. 5.6–5.9; every seed number with its table;
* ``fig5_1.png`` — contour of Jz over the 3/rev flap cos/sin components with the OCP, T-matrix,
  non-gradient and seed optima marked; ``fig5_2.png`` … ``fig5_5.png`` — 4/rev hub loads of the
  optima (% of baseline); ``fig5_6.png`` … ``fig5_9.png`` — Jz (uncontrolled, OCP, T-matrix) and Ju vs
  flap, lag, torsion frequency and advance ratio (Wu = I, §5.4–5.5);
* ``cases/NAME.json`` (one per problem-file case, reused on a re-run), ``contour.csv`` and
  ``sweeps.csv`` (resumable :func:`~periodic_ocp.studies.sweep.run_sweep` files).

Ctrl-C keeps every finished case and sweep point.  Development: ``--elements 24 --generations 5
--contour-step 0.05``.  ``--workers 2`` runs the sweep points on a process pool; each point is
warm-started from the nearest point its process solved
(:func:`~periodic_ocp.studies.root_stiffness.control_sweep_point`).

Usage: OMP_NUM_THREADS=1 python scripts/ch5_root_stiffness.py [--out DIR] [--elements N]
       [--generations N] [--contour-step F] [--workers N] [--only cases contour sweeps]
"""
from __future__ import annotations

import argparse
import json
import sys
import textwrap
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from periodic_ocp.rotor.semi_active import from_seed_form  # noqa: E402
from periodic_ocp.core.interrupt import run_main  # noqa: E402
from periodic_ocp.studies.root_stiffness import (ROOT_LOADS, contour_point, control_sweep_point,  # noqa: E402
                                                 fixed_input_rotor, load_config, multistart_point,
                                                 response_record, wrap_phase)
from periodic_ocp.studies.problem import RotorProblem  # noqa: E402
from periodic_ocp.studies.stiffness_study import records_of  # noqa: E402
from periodic_ocp.studies.sweep import read_rows, run_sweep  # noqa: E402
from periodic_ocp.studies.report import HUB, ROOT_LABEL, seed_tables, save_figure  # noqa: E402

DEV = {"flap_root": "flap", "lag_root": "lag"}
METHOD = {"ocp": "OCP", "tmatrix_scaled": "T-matrix", "tmatrix": "T-matrix (unscaled)", "ga": "non-gradient (DE)",
          "ocp_free": "OCP free-form"}

# -- the seed's numbers (problems/data/ch5_seed_tables.toml, each entry with its table) --------------
_SEED = seed_tables("ch5")
#: the seed's optima: {(device, harmonic): (ΔEI [% of baseline], φ [deg])}, Jz (None: not printed)
SEED = {k: dict(source=o["source"], Jz=o.get("Jz"), **({"note": o["note"]} if "note" in o else {}),
                inputs={(i["device"], i["harmonic"]): (i["amplitude_percent"], i["phase_deg"]) for i in o["inputs"]})
        for k, o in _SEED["optima"].items()}
GROUPS = [
    dict(key="f3", title="§5.1: optimal 3/rev flap stiffness variation, Wu = 0 (Fig. 5.1, 5.2)",
         cases=["f3_ocp", "f3_tmatrix", "f3_ga"], seeds=["f3"], fig="fig5_2",
         seed_text="§5.1 / Fig. 5.2: Fx, Fy, Mx, My −40 to −60 %; Fz, Mz −25 to −30 %"),
    dict(key="f23l3", title="Table 5.2: optimal 2,3/rev flap + 3/rev lag stiffness variation, Wu = 0 (Fig. 5.3)",
         cases=["f23l3_ocp", "f23l3_ocp_tm", "f23l3_tmatrix", "f23l3_ga"], seeds=["f23l3"], fig="fig5_3",
         seed_text="§5.2 / Fig. 5.3: Fx, Fy −55 to −65 %; Fz −70 %; Mx, My −75 to −80 %; Mz −90 %"),
    dict(key="fl23", title="Tables 5.3a, 5.3b: optimal 2,3/rev flap and lag stiffness variation, Wu = 0 (Fig. 5.4)",
         cases=["fl23_ocp", "fl23_ocp_tm", "fl23_tmatrix", "fl23_tmatrix_it", "fl23_ga", "fl23_ocp_unlimited"],
         seeds=["fl23_G", "fl23_NG"], fig="fig5_4",
         seed_text="§5.3: gradient Jz = 7.34 (Table 5.3a), non-gradient Jz = 3.55 (Table 5.3b)"),
    dict(key="fl23w", title="Table 5.3c: optimal 2,3/rev flap and lag stiffness variation with input penalty Wu = I "
                            "(Fig. 5.5)",
         cases=["fl23w_ocp", "fl23w_ocp_tm", "fl23w_tmatrix", "fl23w_ga"], seeds=["fl23w_G"], fig="fig5_5",
         seed_text="§5.3: the penalty halves the 2/rev lag input (31 → 15 %), Jz virtually unchanged"),
]
# Tables 5.1 and 5.4 (seed): change of the 1…5/rev root-load amplitudes [% of baseline]
ROOT_TABLES = {k: (t["source"], {r: t[r] for r in ROOT_LOADS}) for k, t in _SEED["root_tables"].items()}
# Figs. 5.6–5.9 (§5.4–5.5): blade stiffness factors (uniform over the span) and advance ratios (ours)
SWEEP_SPEC = "flap_root:2,3;lag_root:2,3"
SWEEPS = {
    "flap": ([0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.2, 1.5], "fig5_6", "nu_flap", "first flap frequency [/rev]",
             "Fig. 5.6: uncontrolled Jz +30 % then lower once ν_β1 < 1.125/rev (2nd flap mode through 3/rev); "
             "controlled Jz < 8 throughout, Ju about constant"),
    "lag": ([0.5, 0.6, 0.7, 0.75, 0.8, 0.85, 0.9, 1.0, 1.2, 1.5], "fig5_7", "nu_lag", "first lag frequency [/rev]",
            "Fig. 5.7: sharp uncontrolled peak near ν_ζ1 ≈ 0.7/rev (2nd lag mode through 4/rev); controlled Jz low "
            "throughout, Ju about uniform"),
    "torsion": ([0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2], "fig5_8", "nu_torsion", "first torsion frequency [/rev]",
                "Fig. 5.8: ν_φ1 3–5/rev: uncontrolled Jz about unchanged; controlled > 90 % lower, Ju uniform"),
    "mu": ([0.25, 0.275, 0.30, 0.325, 0.35], "fig5_9", "mu", "advance ratio μ",
           "Fig. 5.9: uncontrolled Jz from 30 to 275 (μ = 0.25 → 0.35, 100 at 0.30); controlled well below 20; "
           "Ju mildly increasing"),
}

# OCP multistart (ours): random initial inputs, to test the seed's §5.3 reading that the gradient-based
# answer is a local minimum; {group: (spec, Wu, starts, radius [fraction of baseline])}
MULTISTART = {"f23l3": ("flap_root:2,3;lag_root:3", 0.0, 12, 0.25),
              "fl23": ("flap_root:2,3;lag_root:2,3", 0.0, 12, 0.25),
              "fl23w": ("flap_root:2,3;lag_root:2,3", 1.0, 12, 0.25)}


def log(msg):
    print(msg, flush=True)


# -- the problem-file cases -----------------------------------------------------------------------
def run_cases(problem: str, out: Path, n_elements: int, generations: int | None, workers: int = 1) -> dict:
    """Every case of the problem file through the one runner (records in ``out/cases``, fingerprinted:
    a change of grid or generations re-runs them)."""
    changes = {"grid.n_elements": n_elements} if n_elements else {}
    if generations:
        for c in load_config(problem).cases:
            if c.method == "ga":
                changes[f"cases.{c.name}.generations"] = generations
    rp = RotorProblem.load(problem, changes or None)
    return records_of(rp, out, log=log, workers=workers)


def seed_inputs_on_our_model(problem: str, n_elements: int) -> dict:
    """Jz of the seed's optimal inputs (§5.1, Tables 5.2, 5.3a–c) evaluated on our model."""
    sa = fixed_input_rotor(problem, n_elements or None, None)
    out = {}
    for key, s in SEED.items():
        inputs = sa.zero()
        for (dev, n), (amp, ph) in s["inputs"].items():
            c = {c.name: c for c in sa.cr.controls}[dev]
            k = c.harmonics.index(n)
            inputs[dev][2 * k:2 * k + 2] = from_seed_form([amp], [ph])
        rec = response_record(sa, sa.evaluate(inputs))
        rec["Ju_Wu1"] = 100.0 * sum((a / 100.0) ** 2 for a, _ in s["inputs"].values())
        out[key] = rec
    return out


# -- Fig. 5.1 -------------------------------------------------------------------------------------
def contour_points(problem: str, n_elements: int, step: float, span: float) -> list[dict]:
    v = np.round(np.arange(-span, span + step / 2, step), 10)
    return [dict(problem=problem, n_elements=n_elements, mu=0.30, family="flap", harmonic=3, cos=float(a), sin=float(b))
            for a in v for b in v]


def sweep_or_read(run: bool, title: str, points, evaluate, path: Path, a) -> list[dict]:
    """Run the sweep (resumable) or, when this part is not computed, read its finished rows of this grid."""
    if run:
        log(title)
        return run_sweep(points(), evaluate, path, workers=a.workers, log=log)
    return [r for r in read_rows(path) if r.get("n_elements") == a.elements]


def fig5_1(rows, recs, out: Path):
    rows = [r for r in rows if not r.get("error")]
    if not rows:
        return
    a = np.array(sorted({r["cos"] for r in rows}))
    b = np.array(sorted({r["sin"] for r in rows}))
    Z = np.full((b.size, a.size), np.nan)
    for r in rows:
        Z[np.searchsorted(b, r["sin"]), np.searchsorted(a, r["cos"])] = r["Jz"]
    fig, ax = plt.subplots(figsize=(6.8, 5.8))
    levels = [5, 10, 20, 30, 40, 45, 50, 60, 80, 100, 125, 150, 200, 300]
    cs = ax.contour(100 * a, 100 * b, Z, levels=levels, cmap="viridis")
    ax.clabel(cs, fmt="%g", fontsize=7)
    marks = [("f3_ocp", "r*", 14, "OCP"), ("f3_tmatrix", "bs", 7, "T-matrix"), ("f3_ga", "g^", 8, "non-gradient")]
    for name, style, ms, label in marks:
        r = recs.get(name)
        if r:
            c = r["coefficients"]["flap_root"]
            ax.plot(100 * c[0], 100 * c[1], style, ms=ms, label=f"{label}: Jz = {r['Jz']:.1f}")
    sc = from_seed_form([SEED["f3"]["inputs"][("flap_root", 3)][0]], [SEED["f3"]["inputs"][("flap_root", 3)][1]])
    ax.plot(100 * sc[0], 100 * sc[1], "kx", ms=9, mew=2, label="seed's optimum (§5.1: 10.75 %, 22.5°)")
    ax.set(xlabel="cos 3ψ component ΔEIβ,3c [% of baseline]", ylabel="sin 3ψ component ΔEIβ,3s [% of baseline]",
           title="Fig. 5.1 (ours): Jz [% baseline] over the 3/rev flap stiffness variation\n"
                 "ΔEIβ sin(3ψ + φ) = ΔEIβ,3c cos 3ψ + ΔEIβ,3s sin 3ψ; μ = 0.30")
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    save_figure(fig, out / "fig5_1.png", 110)


def hub_bars(group, recs, out: Path):
    names = [n for n in group["cases"] if n in recs and not n.endswith("_tm") and not n.endswith("_it")]
    if not names:
        return
    fig, ax = plt.subplots(figsize=(8, 4.2))
    w = 0.8 / len(names)
    x = np.arange(6)
    for i, n in enumerate(names):
        r = recs[n]
        y = [100.0 * r["hub_Np_percent"][k] / r["baseline_hub_Np_percent"][k] for k in HUB]
        lab = METHOD.get(r["method"], r["method"]) + (" (no limit)" if "unlimited" in n else "") + \
            f": Jz = {r['Jz']:.1f}" + (f", Ju = {r['Ju']:.1f}" if r["Ju"] else "")
        ax.bar(x + (i - (len(names) - 1) / 2) * w, y, w, label=lab)
    ax.set_xticks(x, [f"{k}4p" for k in HUB])
    ax.set_ylabel("4/rev hub load [% of baseline]")
    ax.axhline(100, color="k", lw=0.8)
    ax.set_title(f"{group['fig'].replace('fig5_', 'Fig. 5.')} (ours): {group['title'].split(':')[0]}, μ = 0.30\n"
                 + textwrap.fill(f"seed {group['seed_text']}", 100), fontsize=8)
    ax.legend(fontsize=7)
    save_figure(fig, out / f"{group['fig']}.png", 110)


# -- Figs. 5.6–5.9 --------------------------------------------------------------------------------
def sweep_points(problem: str, n_elements: int) -> list[dict]:
    pts, seen = [], set()
    for fam, (values, *_rest) in SWEEPS.items():
        for v in values:
            if fam == "mu":
                p = dict(family="none", factor=1.0, mu=float(v))
            else:
                p = dict(family=fam if v != 1.0 else "none", factor=float(v), mu=0.30)
            p = dict(problem=problem, n_elements=n_elements, spec=SWEEP_SPEC, Wu=1.0, **p)
            key = tuple(p.values())
            if key not in seen:
                seen.add(key)
                pts.append(p)
    return pts


def sweep_rows(rows, fam):
    ok = [r for r in rows if not r.get("error")]
    if fam == "mu":
        sel = [r for r in ok if r["family"] == "none"]
        return sorted(sel, key=lambda r: r["mu"])
    sel = [r for r in ok if (r["family"] == fam or r["family"] == "none") and abs(r["mu"] - 0.30) < 1e-9]
    return sorted(sel, key=lambda r: r["factor"])


def sweep_figures(rows, out: Path):
    for fam, (values, fig, xkey, xlabel, statement) in SWEEPS.items():
        sel = sweep_rows(rows, fam)
        if not sel:
            continue
        x = [r[xkey] for r in sel]
        fig_, ax = plt.subplots(figsize=(7, 4.4))
        ax.plot(x, [r["Jz_uncontrolled"] for r in sel], "ko-", label="Jz uncontrolled")
        ax.plot(x, [r["Jz_ocp"] for r in sel], "ro-", label="Jz, OCP (Wu = I)")
        ax.plot(x, [r["Ju_ocp"] for r in sel], "r^--", label="Ju, OCP (control effort)")
        ax.plot(x, [r["Jz_tmatrix"] for r in sel], "bs:", ms=4, label="Jz, T-matrix one step (Wu = I)")
        ax.set_yscale("log")
        ax.set(xlabel=xlabel, ylabel="performance index [% of nominal baseline Jz]")
        ax.set_title(f"{fig.replace('fig5_', 'Fig. 5.')} (ours): 2,3/rev flap and lag stiffness, Wu = I, μ = "
                     f"{'varied' if fam == 'mu' else '0.30'}\n" + textwrap.fill("seed " + statement, 95), fontsize=7)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
        save_figure(fig_, out / f"{fig}.png", dpi=110)


# -- OCP multistart -------------------------------------------------------------------------------
def multistart_points(problem: str, n_elements: int) -> list[dict]:
    return [dict(problem=problem, n_elements=n_elements, group=g, spec=spec, Wu=Wu, radius=rad, start=k)
            for g, (spec, Wu, n, rad) in MULTISTART.items() for k in range(n)]


def multistart_lines(group_key, rows):
    sel = [r for r in rows if r.get("group") == group_key and not r.get("error")]
    bad = [r for r in rows if r.get("group") == group_key and r.get("error")]
    if not sel and not bad:
        return []
    J = np.array(sorted(r["J"] for r in sel))
    spec, Wu, n, rad = MULTISTART[group_key]
    out = [f"OCP multistart (ours): {len(sel)} of {len(sel) + len(bad)} random starts converged "
           f"(coefficients uniform in ±{100 * rad:g} %, scaled into the limits)"]
    if sel:
        best = min(sel, key=lambda r: r["J"])
        near = int(np.sum(J <= J[0] * 1.01 + 1e-9))
        ins = str(best["optimum"]).replace("_root", "").replace(" deg", "°")
        out[0] += (f": J best {J[0]:.2f}, median {np.median(J):.2f}, worst {J[-1]:.2f}; {near} starts within 1 % "
                   f"of the best (Jz = {best['Jz']:.2f}, Ju = {best['Ju']:.2f}; {ins}); mean wall time "
                   f"{np.mean([r['wall_s'] for r in sel]):.1f} s per start.")
    return out + [""]


# -- tables ---------------------------------------------------------------------------------------
def label(rec, name):
    extra = " from T-matrix" if name.endswith("_tm") else " ×5" if name.endswith("_it") else \
        " no limit" if "unlimited" in name else ""
    return METHOD.get(rec["method"], rec["method"]) + extra


def verified(rec):
    v = rec.get("verification")
    if not v:
        return "—"
    return ("yes" if v.get("verified") else "NO") + f" ({100 * v.get('shooting_rel_diff', float('nan')):.2f} %)"


def group_tables(group, recs, seeds_on_ours, mrows=()):
    names = [n for n in group["cases"] if n in recs]
    if not names:
        return []
    keys = []
    for n in names:
        for i in recs[n]["inputs"]:
            k = (i["device"], i["harmonic"])
            if k not in keys:
                keys.append(k)
    lines = [f"## {group['title']}", "", "Inputs ΔEI sin(nψ + φ): amplitude [% of baseline] / phase [deg]. "
             "Seed columns from the table named; ours on the same inputs and limits (EI within ±50 % of "
             "baseline, except \"no limit\").", "",
             "| input | " + " | ".join(SEED[s]["source"] for s in group["seeds"]) + " | "
             + " | ".join(label(recs[n], n) for n in names) + " |",
             "|---|" + "---|" * (len(group["seeds"]) + len(names))]
    for dev, h in keys:
        cells = []
        for s in group["seeds"]:
            a, p = SEED[s]["inputs"][(dev, h)]
            cells.append(f"{a:g} / {p:g}")
        for n in names:
            i = next(i for i in recs[n]["inputs"] if (i["device"], i["harmonic"]) == (dev, h))
            cells.append(f"{i['amplitude_percent']:.1f} / {wrap_phase(i['phase_deg']):.0f}")
        lines.append(f"| {h}/rev {DEV[dev]} | " + " | ".join(cells) + " |")
    seedJz = [f"{SEED[s]['Jz']:g}" if SEED[s]["Jz"] is not None else "—" for s in group["seeds"]]
    lines.append("| **Jz** | " + " | ".join(seedJz) + " | " + " | ".join(f"**{recs[n]['Jz']:.2f}**" for n in names) + " |")
    lines.append("| Ju | " + " | ".join("—" for _ in group["seeds"]) + " | "
                 + " | ".join(f"{recs[n]['Ju']:.2f}" for n in names) + " |")
    lines.append("| seed's inputs on our model: Jz | "
                 + " | ".join(f"{seeds_on_ours[s]['Jz']:.1f}" if s in seeds_on_ours else "—" for s in group["seeds"])
                 + " | " + " | ".join("" for _ in names) + " |")
    lines += ["", "Methods on the same inputs and limits (J = Jz + Ju is what each minimises):", "",
              "| method | Jz | Ju | J | J / J(OCP) | wall time [s] | wall / OCP | response solves | IPOPT iterations "
              "| peak limit violation | verified (shooting diff) |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    ocp = [recs[n] for n in names if recs[n]["method"] == "ocp" and "unlimited" not in n]
    best_ocp = min(ocp, key=lambda r: r["J"]) if ocp else None
    for n in names:
        r = recs[n]
        ratio = f"{r['J'] / best_ocp['J']:.2f}" if best_ocp else "—"
        wr = f"{r['wall_time_s'] / best_ocp['wall_time_s']:.1f}" if best_ocp else "—"
        it = r["solver"].get("iterations") if r["method"] == "ocp" else None
        pv = r.get("peak_violation")
        lines.append(f"| {label(r, n)} | {r['Jz']:.2f} | {r['Ju']:.2f} | {r['J']:.2f} | {ratio} | {r['wall_time_s']:.1f} | "
                     f"{wr} | {r['response_solves'] if r['method'] != 'ocp' else '— (one NLP)'} | "
                     f"{it if it is not None else '—'} | {'—' if pv is None else f'{pv:.1e}'} | {verified(r)} |")
    if best_ocp:
        others = [recs[n] for n in names if recs[n]["method"] in ("tmatrix_scaled", "ga")]
        ok = all(best_ocp["J"] <= o["J"] * (1 + 1e-6) for o in others)
        lines += ["", f"Acceptance (issue 5): best OCP J = {best_ocp['J']:.2f} ≤ every T-matrix and non-gradient J "
                      f"on these inputs and limits: **{'yes' if ok else 'NO'}**."]
    scaled = [f"{label(recs[n], n)} scale {recs[n]['scale']:.3f}" for n in names if "scale" in recs[n]]
    if scaled:
        lines.append("T-matrix scaling to the limits (1 = within them): " + ", ".join(scaled) + ".")
    lines.append("")
    if group["key"] in MULTISTART:
        lines += multistart_lines(group["key"], mrows)
    return lines


def root_tables(recs):
    lines = ["## Tables 5.1 and 5.4: change of the blade root-load harmonics [% of baseline] at the optima", "",
             "Each cell: seed / ours (our OCP optimum of the same inputs).", ""]
    for name, (title, seed) in ROOT_TABLES.items():
        r = recs.get(name)
        if not r:
            continue
        R, R0 = np.array(r["root_amp"]), np.array(r["baseline_root_amp"])
        lines += [f"### {title}", "", "| load | 1/rev | 2/rev | 3/rev | 4/rev | 5/rev |", "|---|---|---|---|---|---|"]
        for i, k in enumerate(ROOT_LOADS):
            cells = [f"{seed[k][n]:+.1f} / {100 * (R[i, n] / R0[i, n] - 1):+.1f}" for n in range(5)]
            lines.append(f"| {ROOT_LABEL[k]} | " + " | ".join(cells) + " |")
        lines.append("")
    return lines


def sweep_tables(rows):
    lines = ["## Figs. 5.6–5.9: 2,3/rev flap and lag stiffness with Wu = I at off-nominal rotors and speeds", "",
             "Jz of every configuration on the nominal rotor's scale (100 = nominal rotor at μ = 0.30, as the seed's "
             "figures).  OCP: best of two starts (the nearest solved configuration's optimum — the baseline for the "
             "first point of a process — and the T-matrix answer); T-matrix: one step about that configuration's "
             "baseline, scaled to the limits.  Each point's baseline trim starts from the nearest solved "
             "configuration's (column warm_start of sweeps.csv).", ""]
    for fam, (values, fig, xkey, xlabel, statement) in SWEEPS.items():
        sel = sweep_rows(rows, fam)
        if not sel:
            continue
        lines += [f"### {fig.replace('fig5_', 'Fig. 5.')}: {xlabel}", "", f"Seed: {statement}.", "",
                  f"| {'blade stiffness ×' if fam != 'mu' else 'μ'} | {xlabel if fam != 'mu' else 'ν_β1, ν_ζ1, ν_φ1'} | "
                  "Jz uncontrolled | Jz T-matrix | Jz OCP | Ju OCP | largest ΔEI(ψ)/EI magnitude (limit 0.5) | "
                  "OCP start spread (J) | OCP wall [s] | T-matrix wall [s] | re-solve diff |",
                  "|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in sel:
            nu = f"{r[xkey]:.3f}" if fam != "mu" else f"{r['nu_flap']:.3f}, {r['nu_lag']:.3f}, {r['nu_torsion']:.2f}"
            peak = f"{r['peak_modulation']:.3f}" if isinstance(r.get("peak_modulation"), float) else "—"
            lines.append(f"| {r['factor'] if fam != 'mu' else r['mu']:g} | {nu} | {r['Jz_uncontrolled']:.1f} | "
                         f"{r['Jz_tmatrix']:.2f} | {r['Jz_ocp']:.2f} | {r['Ju_ocp']:.2f} | {peak} | {r['ocp_J_spread']:.2g} | "
                         f"{r['ocp_s']:.1f} | {r['tmatrix_s']:.1f} | {r['resolve_rel_diff']:.1e} |")
        lines.append("")
    errs = [r for r in rows if r.get("error")]
    if errs:
        lines += ["Failed points: " + "; ".join(f"{r['family']} ×{r['factor']} μ {r['mu']}: {r['error']}" for r in errs), ""]
    return lines


# -- main -----------------------------------------------------------------------------------------
def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "ch5_root_stiffness")
    ap.add_argument("--problem", type=Path, default=ROOT / "problems" / "ch5_root_stiffness.toml")
    ap.add_argument("--elements", type=int, default=0, help="collocation elements (0 = the problem file's)")
    ap.add_argument("--generations", type=int, default=0, help="override the non-gradient generations (0 = file's)")
    ap.add_argument("--contour-step", type=float, default=0.02, help="Fig. 5.1 grid step (fraction of baseline)")
    ap.add_argument("--contour-span", type=float, default=0.20, help="Fig. 5.1 grid half-width")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--only", nargs="*", choices=("cases", "contour", "sweeps", "multistart"),
                    help="compute only these parts (the tables use every result on disk)")
    a = ap.parse_args(argv)
    a.out.mkdir(parents=True, exist_ok=True)
    parts = set(a.only or ("cases", "contour", "sweeps", "multistart"))
    problem = str(a.problem.resolve())
    t0 = time.perf_counter()
    cfg = load_config(problem, a.elements or None)
    if "cases" in parts:
        log("[cases] the problem file's cases (OCP, T-matrix, non-gradient)")
        recs = run_cases(problem, a.out, a.elements, a.generations or None, a.workers)
    else:
        recs = {p.stem: json.loads(p.read_text()) for p in sorted((a.out / "cases").glob("*.json"))}
    seeds_on_ours = seed_inputs_on_our_model(problem, a.elements)
    mrows = sweep_or_read("multistart" in parts, "[multistart] OCP from random starts",
                          lambda: multistart_points(problem, a.elements), multistart_point, a.out / "multistart.csv", a)
    crow = sweep_or_read("contour" in parts, "[contour] Fig. 5.1 grid",
                         lambda: contour_points(problem, a.elements, a.contour_step, a.contour_span), contour_point,
                         a.out / "contour.csv", a)
    fig5_1(crow, recs, a.out)
    srows = sweep_or_read("sweeps" in parts, "[sweeps] Figs. 5.6-5.9", lambda: sweep_points(problem, a.elements),
                          control_sweep_point, a.out / "sweeps.csv", a)
    sweep_figures(srows, a.out)
    for g in GROUPS:
        hub_bars(g, recs, a.out)

    lines = ["# Ch. 5 optimal root-element stiffness variation: ours beside seed 000", "",
             f"Model: uniform blade (Table H.1), 2F/2L/2T, Drees inflow, propulsive trim, μ = 0.30, "
             f"{cfg['grid'].n_elements} collocation elements; EI(ψ) = EI_root[1 + Σ ΔEI_n sin(nψ + φn)] (Eq. 2.12). "
             "Jz = (100/6) Σ |h4p|²/|h4p,0|² (100 = baseline), Ju = 100 Wu uᵀu (DESIGN.md's reading of Eq. 3.4). "
             "OCP: one IPOPT solve of trim + response + modulation; T-matrix: Eq. 3.3–3.5, identified by 5 % "
             "perturbations about the baseline (the seed's gradient-based method); non-gradient: differential "
             "evolution (scipy), population ≈ 20 (§3.1.2), generations as the case says.  All on the same model, "
             "inputs and limits (EI within ±50 % of baseline: our assumption, the seed gives none).", ""]
    for g in GROUPS:
        lines += group_tables(g, recs, seeds_on_ours, mrows)
    if seeds_on_ours:
        lines += ["## The seed's optimal inputs evaluated on our model", "",
                  "| seed optimum | seed Jz | our Jz with those inputs | Ju (Wu = I) | " + " | ".join(HUB) + " |",
                  "|---|---|---|---|" + "---|" * 6]
        for k, s in SEED.items():
            r = seeds_on_ours[k]
            lines.append(f"| {s['source']} | {s['Jz'] if s['Jz'] is not None else '—'} | {r['Jz']:.1f} | "
                         f"{r['Ju_Wu1']:.2f} | " + " | ".join(f"{r[h]:.0f}" for h in HUB) + " |")
        lines += ["", "Hub loads in % of our baseline.", ""]
    if crow:
        ok = [r for r in crow if not r.get("error")]
        if ok:
            m = min(ok, key=lambda r: r["Jz"])
            lines += [f"Fig. 5.1 grid ({len(ok)} points, step {100 * a.contour_step:g} %): lowest Jz = {m['Jz']:.2f} at "
                      f"ΔEIβ,3c = {100 * m['cos']:.0f} %, ΔEIβ,3s = {100 * m['sin']:.0f} %.", ""]
    lines += root_tables(recs)
    if srows:
        lines += sweep_tables(srows)
    (a.out / "tables.md").write_text("\n".join(lines) + "\n")
    log(f"wrote {a.out / 'tables.md'} and the figures ({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    sys.exit(run_main(main))
