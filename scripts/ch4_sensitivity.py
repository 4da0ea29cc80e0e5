#!/usr/bin/env python
"""Seed 000, Chapter 4: sensitivity of the 4/rev hub loads to single-harmonic cyclic variation of the
root element's flap, lag and torsion stiffness, EI(ψ) = EI_root [1 + ΔEI_n sin(nψ + φ)] (Eq. 2.12),
at μ = 0.30 (2F/2L/2T, Drees inflow; the model of ``problems/ch4_sensitivity.toml``).

Writes into ``--out`` (default ``results/ch4_sensitivity``):

* ``fig4_1.png`` … ``fig4_9.png`` — hub forces (a) and moments (b) in % of baseline vs phase φ
  (Figs. 4.1–4.5, 4.7–4.9); ``sens_<family><n>.png`` for the variations §4.1 describes without a
  figure (flap 4, 5/rev; lag 1, 4/rev; torsion 1, 2, 5/rev);
* ``fig4_6a.png`` (Mz4p vs φ for 2, 5, 10, 15 % 3/rev lag), ``fig4_6b.png`` (largest Mz4p reduction
  vs amplitude, 2/rev and 3/rev lag), ``fig4_15.png`` (3/rev lag 5 % at μ = 0.25, 0.30, 0.35);
* ``tables.md`` — Table 4.1a, Table 4.2 (seed's phase and changes beside ours at the seed's phase and
  at our own best phase), a summary of every sweep beside the §4.1 statements, and Tables 4.3a–4.5b
  (root-load harmonics at the Table 4.2 points), each seed number with its table;
* ``sweep.csv`` (every point, resumable), ``table_points.csv`` (the Table 4.2 points, verified by
  time marching).

Every sweep goes through :func:`periodic_ocp.studies.sweep.run_sweep`: a progress line per point,
Ctrl-C keeps the finished points and a second run continues.  Development runs: ``--elements 24``.

Usage: OMP_NUM_THREADS=1 python scripts/ch4_sensitivity.py [--out DIR] [--elements N] [--step DEG]
       [--workers N] [--only phase amplitude mu tables]
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from periodic_ocp.studies.root_stiffness import (ROOT_LOADS, load_config, sensitivity_point,  # noqa: E402
                                                 verified_sensitivity_point)
from periodic_ocp.core.interrupt import run_main  # noqa: E402
from periodic_ocp.studies.sweep import run_sweep  # noqa: E402
from periodic_ocp.studies.report import HUB, ROOT_LABEL, seed_tables, save_figure  # noqa: E402

MU = 0.30                                     # Ch. 4 intro
NAMES = {"flap": "flap", "lag": "lag", "torsion": "torsion"}
SYMBOL = {"flap": "ΔEIβ", "lag": "ΔEIζ", "torsion": "ΔGJ"}

# -- the seed's numbers (problems/data/ch4_seed_tables.toml, each entry with its table) --------------
_SEED = seed_tables("ch4")
#: §4.1 sweeps: (family, harmonic, amplitude [% of baseline], figure, quoted optimal phases)
SWEEPS = [(s["family"], s["harmonic"], s["amplitude"], s["figure"], s["optima"]) for s in _SEED["sweeps"]]
FIGURE_FILE = {"Fig. 4.1": "fig4_1", "Fig. 4.2": "fig4_2", "Fig. 4.3": "fig4_3", "Fig. 4.4": "fig4_4",
               "Fig. 4.5": "fig4_5", "Fig. 4.7": "fig4_7", "Fig. 4.8": "fig4_8", "Fig. 4.9": "fig4_9"}
# the seed's §4.1 statements, one per sweep (Figs. 4.1–4.9 and the text of §4.1.1–4.1.3)
STATEMENTS = {(s["family"], s["harmonic"]): s["statement"] for s in _SEED["sweeps"]}
# Fig. 4.6: 3/rev lag at 2, 5, 10, 15 % (Fig. 4.6a, §4.1.2); Fig. 4.6b adds 2/rev lag (amplitudes ours)
AMPLITUDES = {("lag", 3): [1.0, 2.0, 3.0, 5.0, 7.5, 10.0, 15.0], ("lag", 2): [2.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0]}
FIG46A = [2.0, 5.0, 10.0, 15.0]              # Fig. 4.6a / §4.1.2
MUS = [0.25, 0.30, 0.35]                     # Fig. 4.15 / §4.4 (3/rev lag, 5 %)

TABLE_4_2 = _SEED["table_4_2"]          # Table 4.2: variation, optimal phase, decreases / increases [%]
TABLE_4_1A = {k: _SEED["table_4_1a"][k] for k in HUB}   # Table 4.1a: % Fz0 (5940 lb), % Mz0 (5244 ft·lb)
#: Tables 4.3a–4.5b: change of the 1…5/rev root-load amplitudes [% of baseline] at the points
ROOT_TABLES = {k: (t["source"], {r: t[r] for r in ROOT_LOADS}) for k, t in _SEED["root_tables"].items()}


# -- points ---------------------------------------------------------------------------------------
class Study:
    """The sweep points of one run (problem file, grid, phase step) and their CSV files."""

    def __init__(self, problem: Path, n_elements: int, step: float, out: Path, workers: int):
        self.problem, self.n_elements, self.step, self.out, self.workers = str(problem), n_elements, step, out, workers

    def point(self, family, n, amp, phase, mu=MU) -> dict:
        return dict(problem=self.problem, n_elements=self.n_elements, mu=float(mu), family=family, harmonic=int(n),
                    amplitude=float(amp), phase=float(round(phase % 360.0, 6)))

    def phases(self) -> np.ndarray:
        return np.arange(0.0, 360.0 - 1e-9, self.step)

    def grid(self, family, n, amp, mu=MU) -> list[dict]:
        return [self.point(family, n, amp, p, mu) for p in self.phases()]

    def run(self, points, name="sweep.csv", fn=sensitivity_point) -> list[dict]:
        return run_sweep(points, fn, self.out / name, workers=self.workers, log=lambda m: print(m, flush=True))

    def refine(self, rows: list[dict], metric, family, n, amp, mu=MU, fine=2.5) -> list[dict]:
        """Points every ``fine`` degrees within one grid step of the grid row minimising ``metric``."""
        best = min((r for r in rows if "error" not in r or not r["error"]), key=metric)
        offs = np.arange(-self.step + fine, self.step - 1e-9, fine)
        return [self.point(family, n, amp, best["phase"] + o, mu) for o in offs if abs(o) > 1e-9]


def ok(rows):
    return [r for r in rows if not r.get("error")]


def select(rows, family, n, amp, mu=MU):
    return sorted((r for r in ok(rows) if r["family"] == family and int(r["harmonic"]) == n
                   and abs(r["amplitude"] - amp) < 1e-9 and abs(r["mu"] - mu) < 1e-9), key=lambda r: r["phase"])


def target_metric(targets):
    return lambda r: float(np.mean([r[k] for k in targets]))


# -- figures --------------------------------------------------------------------------------------
def phase_figure(rows, family, n, amp, label, seed_phases, path, mu=MU):
    sel = [r for r in select(rows, family, n, amp, mu)]
    if not sel:
        return
    ph = np.array([r["phase"] for r in sel] + [sel[0]["phase"] + 360.0])
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=False)
    for ax, comps, what in ((axes[0], HUB[:3], "forces"), (axes[1], HUB[3:], "moments")):
        for k in comps:
            y = [r[k] for r in sel] + [sel[0][k]]
            ax.plot(ph, y, "o-", ms=3, label=f"{k}4p")
        ax.axhline(100.0, color="k", lw=0.8)
        for i, p in enumerate(seed_phases):
            ax.axvline(p, color="grey", ls="--", lw=1, label="seed's optimum (§4.1)" if i == 0 else None)
        ax.set_xlim(0, 360)
        ax.set_xticks(np.arange(0, 361, 45))
        ax.set_xlabel("phase φ [deg]")
        ax.set_ylabel(f"4/rev hub {what} [% of baseline]")
        ax.set_title(f"({'a' if what == 'forces' else 'b'}) hub {what}")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"{label} (ours): {n}/rev {NAMES[family]} stiffness, {SYMBOL[family]} = {amp:g} % of baseline, "
                 f"EI(ψ) = EI[1 + ΔEI sin({n}ψ + φ)], μ = {mu:.2f}, 2F/2L/2T, Drees", fontsize=9)
    save_figure(fig, path, 110)


def fig4_6(rows, best_amp, out):
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for amp in FIG46A:
        sel = select(rows, "lag", 3, amp)
        if sel:
            ph = [r["phase"] for r in sel] + [360.0]
            ax.plot(ph, [r["Mz"] for r in sel] + [sel[0]["Mz"]], "o-", ms=3, label=f"ΔEIζ = {amp:g} %")
    ax.axhline(100.0, color="k", lw=0.8)
    ax.axvline(135, color="grey", ls="--", lw=1, label="seed's optimum 135° (§4.1.2)")
    ax.set(xlim=(0, 360), xticks=np.arange(0, 361, 45), xlabel="phase φ [deg]", ylabel="Mz4p [% of baseline]",
           title="Fig. 4.6a (ours): 3/rev lag stiffness, μ = 0.30")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save_figure(fig, out / "fig4_6a.png", 110)

    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for n in (2, 3):
        pts = sorted((a, r) for (fam, nn, a), r in best_amp.items() if nn == n)
        if pts:
            ax.plot([0] + [a for a, _ in pts], [0] + [100 - r["Mz"] for _, r in pts], "o-", label=f"{n}/rev lag")
    ax.set(xlabel="ΔEIζ [% of baseline]", ylabel="largest Mz4p reduction over φ [% of baseline]",
           title="Fig. 4.6b (ours): lag stiffness, μ = 0.30\n(negative = an increase at every phase)")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.grid(alpha=0.3)
    ax.legend()
    save_figure(fig, out / "fig4_6b.png", 110)


def fig4_15(rows, best_mu, out):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    ax = axes[0]
    for mu in MUS:
        sel = select(rows, "lag", 3, 5.0, mu)
        if sel:
            ax.plot([r["phase"] for r in sel] + [360.0], [r["Mz"] for r in sel] + [sel[0]["Mz"]], "o-", ms=3,
                    label=f"μ = {mu:.2f}")
    for p, txt in ((135, "seed 135° (μ = 0.30)"), (100, "seed 100° (μ = 0.25)")):
        ax.axvline(p, ls="--", lw=1, color="grey" if p == 135 else "tab:brown", label=txt)
    ax.axhline(100.0, color="k", lw=0.8)
    ax.set(xlim=(0, 360), xticks=np.arange(0, 361, 45), xlabel="phase φ [deg]",
           ylabel="Mz4p [% of the baseline at that μ]", title="(a) 3/rev lag, ΔEIζ = 5 %")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax = axes[1]
    x = np.arange(len(MUS))
    base, at135, best = [], [], []
    for mu in MUS:
        sel = {round(r["phase"], 6): r for r in select(rows, "lag", 3, 5.0, mu)}
        r135 = sel.get(135.0)
        b = best_mu.get(mu)
        base.append(r135["Mz_pF0"] * 100.0 / r135["Mz"] if r135 else np.nan)
        at135.append(r135["Mz_pF0"] if r135 else np.nan)
        best.append(b["Mz_pF0"] if b else np.nan)
    ax.bar(x - 0.27, base, 0.27, label="baseline")
    ax.bar(x, at135, 0.27, label="φ = 135°")
    ax.bar(x + 0.27, best, 0.27, label="our best φ")
    ax.set_xticks(x, [f"μ = {m:.2f}" for m in MUS])
    ax.set(ylabel="Mz4p [% Mz0 at that μ]", title="(b) hub torque with 3/rev lag, 5 %")
    ax.legend(fontsize=8)
    fig.suptitle("Fig. 4.15 (ours): vibration reduction at different advance ratios", fontsize=9)
    save_figure(fig, out / "fig4_15.png", 110)


# -- tables ---------------------------------------------------------------------------------------
def changes(r, keys=HUB):
    return ", ".join(f"{k} {r[k] - 100:+.0f}" for k in keys)


def seed_changes(entry):
    dec = ", ".join(f"{k} −{v}" for k, v in entry["dec"].items())
    inc = ", ".join(f"{k} +{v}" if k != "others" else f"others {v}" for k, v in entry["inc"].items())
    return f"{dec}; {inc}"


def table_4_1a(base):
    lines = ["## Table 4.1a: baseline 4/rev hub loads [% Fz0, % Mz0]", "",
             "| load | seed (Table 4.1a) | ours | ours/seed |", "|---|---|---|---|"]
    for k in HUB:
        lines.append(f"| {k}4p | {TABLE_4_1A[k]:.4f} | {base[k + '_pF0']:.4f} | {base[k + '_pF0'] / TABLE_4_1A[k]:.2f} |")
    return lines + ["", "Our in-plane forces and moments are smaller than the seed's (not UMARC; see "
                    "results/baseline), so the same % change is a smaller absolute change.", ""]


def table_4_2(tpoints, best42):
    lines = ["## Table 4.2: beneficial root-element stiffness variations (change of the 4/rev hub loads, % of "
             "baseline)", "",
             "Seed: Table 4.2 (\"***\": up to 10 % increases in the other loads); ours: trimmed response with the "
             "modulation fixed, verified by time marching. \"Our best φ\" minimises the mean of the seed's "
             f"decreased loads (grid of the phase sweep refined to 2.5°).", "",
             "| variation | seed φ | seed: decreases; increases (Table 4.2) | ours at the seed's φ | Jz | "
             "verified | our best φ | ours at our best φ | Jz |", "|---|---|---|---|---|---|---|---|---|"]
    for e in TABLE_4_2:
        r = tpoints.get(e["case"])
        b = best42.get(e["case"])
        var = f"{e['n']}/rev {e['family']} ({e['amp']:g} %)"
        at = f"{changes(r)}" if r else "—"
        ver = ("yes" if str(r.get("verified")) in ("True", "1.0") else "NO") + \
              f" ({100 * r['shooting_rel_diff']:.2f} %)" if r else "—"
        lines.append(f"| {var} | {e['phase']:.0f}° | {seed_changes(e)} | {at} | {r['Jz']:.1f} | {ver} | "
                     f"{b['phase']:.1f}° | {changes(b)} | {b['Jz']:.1f} |" if r and b else
                     f"| {var} | {e['phase']:.0f}° | {seed_changes(e)} | {at} | — | — | — | — | — |")
    return lines + ["", "verified: re-solved periodic response and Newton shooting by scipy time marching agree "
                    "(largest 4/rev hub-load difference in brackets, % of the largest load).", ""]


def summary_table(rows, step):
    lines = ["## Every sweep: extreme changes of the 4/rev hub loads over the phase (ours) beside §4.1", "",
             f"Each cell: lowest change [% of baseline] @ its phase / highest change; phase grid {step:g}° (plus the "
             "2.5° refinement near the Table 4.2 optima).", "",
             "| variation | seed | seed statement (§4.1) | " + " | ".join(HUB) + " |", "|---|---|---|" + "---|" * 6]
    for fam, n, amp, fig, _ in SWEEPS:
        sel = select(rows, fam, n, amp)
        if not sel:
            continue
        cells = []
        for k in HUB:
            lo = min(sel, key=lambda r: r[k])
            hi = max(sel, key=lambda r: r[k])
            cells.append(f"{lo[k] - 100:+.0f} @{lo['phase']:.0f}° / {hi[k] - 100:+.0f}")
        lines.append(f"| {n}/rev {fam} {amp:g} % | {fig} | {STATEMENTS[(fam, n)]} | " + " | ".join(cells) + " |")
    return lines + [""]


def root_tables(tpoints):
    base = tpoints.get("baseline")
    lines = ["## Tables 4.3a–4.5b: change of the blade root-load harmonics [% of baseline] at the Table 4.2 points",
             "", "Each cell: seed / ours.  Root loads at the root station (0.04R), amplitudes of the rotating "
             "n/rev harmonics; the seed's baseline values are Table 4.1b.", ""]
    if base is None:
        return lines + ["(baseline point missing)", ""]
    for case, (label, seed) in ROOT_TABLES.items():
        r = tpoints.get(case)
        e = next(x for x in TABLE_4_2 if x["case"] == case)
        lines += [f"### {label}: {e['n']}/rev {e['family']} stiffness, {e['amp']:g} %, φ = {e['phase']:.0f}°", "",
                  "| load | 1/rev | 2/rev | 3/rev | 4/rev | 5/rev |", "|---|---|---|---|---|---|"]
        for k in ROOT_LOADS:
            cells = []
            for n in range(1, 6):
                ours = 100.0 * (r[f"{k}_{n}"] / base[f"{k}_{n}"] - 1.0) if r else float("nan")
                cells.append(f"{seed[k][n - 1]:+.1f} / {ours:+.1f}")
            lines.append(f"| {ROOT_LABEL[k]} | " + " | ".join(cells) + " |")
        lines.append("")
    return lines


# -- main -----------------------------------------------------------------------------------------
def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "ch4_sensitivity")
    ap.add_argument("--problem", type=Path, default=ROOT / "problems" / "ch4_sensitivity.toml")
    ap.add_argument("--elements", type=int, default=0, help="collocation elements (0 = the problem file's)")
    ap.add_argument("--step", type=float, default=15.0, help="phase step of the sweeps [deg]")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--only", nargs="*", choices=("phase", "amplitude", "mu", "tables"),
                    help="run only these parts (default all)")
    a = ap.parse_args(argv)
    a.out.mkdir(parents=True, exist_ok=True)
    parts = set(a.only or ("phase", "amplitude", "mu", "tables"))
    st = Study(a.problem.resolve(), a.elements, a.step, a.out, a.workers)
    t0 = time.perf_counter()

    # 1. the phase sweeps of §4.1 (and their amplitude and advance-ratio variants)
    grid = []
    if "phase" in parts:
        for fam, n, amp, *_ in SWEEPS:
            grid += st.grid(fam, n, amp)
    if "amplitude" in parts:
        for (fam, n), amps in AMPLITUDES.items():
            for amp in amps:
                grid += st.grid(fam, n, amp)
    if "mu" in parts:
        for mu in MUS:
            grid += st.grid("lag", 3, 5.0, mu)
    # dedupe (Fig. 4.6 and 4.15 share points with the §4.1 sweeps)
    seen, points = set(), []
    for p in grid:
        key = tuple(p.values())
        if key not in seen:
            seen.add(key)
            points.append(p)
    print(f"[1/3] phase sweeps: {len(points)} points", flush=True)
    rows = st.run(points)

    # 2. refinement: our best phase for each Table 4.2 entry, for each Fig. 4.6b amplitude and each μ
    fine, jobs = [], []
    if "phase" in parts:
        for e in TABLE_4_2:
            jobs.append((("t42", e["case"]), target_metric(list(e["dec"])), e["family"], e["n"], e["amp"], MU))
    if "amplitude" in parts:
        for (fam, n), amps in AMPLITUDES.items():
            for amp in amps:
                jobs.append((("amp", (fam, n, amp)), lambda r: r["Mz"], fam, n, amp, MU))
    if "mu" in parts:
        for mu in MUS:
            jobs.append((("mu", mu), lambda r: r["Mz"], "lag", 3, 5.0, mu))
    for _, metric, fam, n, amp, mu in jobs:
        sel = select(rows, fam, n, amp, mu)
        if sel:
            fine += st.refine(sel, metric, fam, n, amp, mu)
    print(f"[2/3] phase refinement: {len(fine)} points", flush=True)
    rows_all = rows + (st.run(fine) if fine else [])
    best = {}
    for key, metric, fam, n, amp, mu in jobs:
        sel = select(rows_all, fam, n, amp, mu)
        if sel:
            best[key] = min(sel, key=metric)

    # 3. the Table 4.2 points at the seed's phases, verified (and the baseline, amplitude 0)
    tpoints = {}
    if "tables" in parts:
        tp = [("baseline", st.point("flap", 2, 0.0, 0.0))] + \
             [(e["case"], st.point(e["family"], e["n"], e["amp"], e["phase"])) for e in TABLE_4_2]
        print(f"[3/3] Table 4.2 points with verification: {len(tp)} points", flush=True)
        trows = st.run([p for _, p in tp], "table_points.csv", verified_sensitivity_point)
        tpoints = {name: r for (name, _), r in zip(tp, trows) if not r.get("error")}

    # figures
    for fam, n, amp, fig, seed_phases in SWEEPS:
        name = FIGURE_FILE.get(fig, f"sens_{fam}{n}")
        phase_figure(rows_all, fam, n, amp, fig if fig in FIGURE_FILE else f"§4.1 text ({fig})", seed_phases,
                     a.out / f"{name}.png")
    fig4_6(rows_all, {k[1]: v for k, v in best.items() if k[0] == "amp"}, a.out)
    fig4_15(rows_all, {k[1]: v for k, v in best.items() if k[0] == "mu"}, a.out)

    # tables
    lines = ["# Ch. 4 sensitivity to root-element stiffness variation: ours beside seed 000", "",
             f"Model: uniform blade (Table H.1), 2F/2L/2T, Drees inflow, propulsive trim, μ = {MU}; "
             f"EI(ψ) = EI_root[1 + ΔEI sin(nψ + φ)] of the root element (Eq. 2.12–2.13); grid "
             f"{a.elements or load_config(a.problem).get('grid').n_elements} collocation elements.  Hub loads in % of their baseline values "
             "(100 = no variation) unless stated.", ""]
    if "baseline" in tpoints:
        lines += table_4_1a(tpoints["baseline"])
    if tpoints:
        lines += table_4_2(tpoints, {k[1]: v for k, v in best.items() if k[0] == "t42"})
    lines += summary_table(rows_all, a.step)
    amp_best = {k[1]: v for k, v in best.items() if k[0] == "amp"}
    if amp_best:
        lines += ["## Fig. 4.6b: largest Mz4p reduction over the phase vs amplitude (ours)", "",
                  "Seed (§4.1.2): 3/rev: reduction grows from 2 % to 5 %, smaller at 10 %, an increase at every "
                  "phase at 15 %; 2/rev: reduction grows with the amplitude.", "",
                  "| variation | amplitude [%] | best φ [deg] | Mz4p [% of baseline] |", "|---|---|---|---|"]
        for (fam, n, amp), r in sorted(amp_best.items()):
            lines.append(f"| {n}/rev {fam} | {amp:g} | {r['phase']:.1f} | {r['Mz']:.1f} |")
        lines.append("")
    mu_best = {k[1]: v for k, v in best.items() if k[0] == "mu"}
    if mu_best:
        lines += ["## Fig. 4.15: 3/rev lag stiffness, 5 %, at other advance ratios (Mz4p, % of the baseline at "
                  "that μ)", "",
                  "Seed (§4.4): at 135°: −85 % at μ = 0.30, −66 % at 0.35, negligible at 0.25 (optimum there 100°, "
                  "overdriven).", "", "| μ | ours at 135° | our best φ | ours at best φ |", "|---|---|---|---|"]
        for mu in MUS:
            sel = {round(r["phase"], 6): r for r in select(rows_all, "lag", 3, 5.0, mu)}
            r135, b = sel.get(135.0), mu_best.get(mu)
            lines.append(f"| {mu:.2f} | {r135['Mz'] - 100 if r135 else float('nan'):+.0f} % | "
                         f"{b['phase']:.1f}° | {b['Mz'] - 100:+.0f} % |")
        lines.append("")
    if tpoints:
        lines += root_tables(tpoints)
    (a.out / "tables.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {a.out / 'tables.md'} and the figures ({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    sys.exit(run_main(main))
