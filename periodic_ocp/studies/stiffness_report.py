"""Tables and figures of the discrete controllable stiffness studies (seed Ch. 6, Ch. 7, Appendix I):
our OCP, T-matrix and non-gradient answers beside the seed's numbers.

An input set (:class:`InputSet`) groups the cases ``<set>_<label>`` of a problem file, one per method
label of :data:`METHODS`.  Units: hub loads % of Fz0 (forces) and Mz0 (moments), the seed's; device
inputs ΔK_n sin(nψ + φ_n), amplitude % of the nominal stiffness, phase deg (Eq. 2.15); Jz, Ju as
:mod:`periodic_ocp.rotor.semi_active` (baseline Jz = 100, Ju = 100 Wu uᵀu).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .report import HUB, save_figure
from .report import pyplot as _pyplot

__all__ = ["METHODS", "HUB", "ROOT", "InputSet", "set_records", "inputs_table", "methods_table", "hub_table",
           "root_change_table", "summary_rows", "summary_table", "bar_figure", "sweep_figure",
           "stiffness_figure", "seed_jz"]

#: case-name suffix -> label in the tables
METHODS = {"ocp": "OCP", "ocp_tm": "OCP, T-matrix start", "tm": "T-matrix (1 step, scaled)",
           "tm3": "T-matrix (3 steps, scaled)", "ga": "non-gradient (DE)"}
ROOT = ("Sr", "Sx", "Sz", "Mφ", "Mβ", "Mζ")


@dataclass
class InputSet:
    """One input set of a study and the seed's numbers for it (each with its table/figure).

    Attributes
    ----------
    name : case-name prefix in the problem file (cases ``<name>_<label>``)
    title : caption text
    source : the seed table(s)/figure(s)
    seed_inputs : [(device, harmonic, amplitude %, phase deg)] of the seed's optimum
    seed_jz : the seed's Jz (None if not printed)
    seed_hub : 4/rev hub loads of the seed's optimum, % Fz0/Mz0 (Table I.2), or None
    seed_baseline_hub : the seed's baseline 4/rev loads, same units, or None
    seed_remaining : {component: (lo, hi)} % of baseline that the seed's text states for the figure
    note : extra caption text
    """

    name: str
    title: str
    source: str
    seed_inputs: list = field(default_factory=list)
    seed_jz: float | None = None
    seed_hub: dict | None = None
    seed_baseline_hub: dict | None = None
    seed_remaining: dict = field(default_factory=dict)
    note: str = ""

    @classmethod
    def from_seed(cls, name: str, title: str, entry: dict, *, source: str | None = None, numbers: bool = True,
                  note: str = "", **kw) -> "InputSet":
        """An input set from an entry of ``problems/data/ch*_seed_tables.toml`` (``inputs`` as
        {device, harmonic, amplitude_percent, phase_deg}, optional ``Jz``, ``remaining_percent``);
        ``numbers=False``: the seed's inputs for orientation only (no Jz, no stated reductions)."""
        inputs = [(i["device"], i["harmonic"], i["amplitude_percent"], i["phase_deg"]) for i in entry["inputs"]]
        rem = {k: tuple(v) for k, v in entry.get("remaining_percent", {}).items()} if numbers else {}
        return cls(name, title, source or entry["source"], inputs, entry.get("Jz") if numbers else None,
                   seed_remaining=rem, note=note, **kw)


def seed_jz(hub: dict, base: dict) -> float:
    """(100/6) Σ (h/h0)² of two sets of 4/rev loads (e.g. the seed's Table I.2 columns)."""
    return float(100.0 / 6.0 * sum((hub[k] / base[k]) ** 2 for k in HUB))


def set_records(s: InputSet, records: dict) -> dict:
    """{label: record} of the cases of ``s`` that have finished."""
    return {lab: records[f"{s.name}_{lab}"] for lab in METHODS if f"{s.name}_{lab}" in records}


def _f(v, d=2):
    return "—" if v is None else f"{v:.{d}f}"


def inputs_table(s: InputSet, recs: dict) -> list[str]:
    """Markdown: each input's amplitude [% K̄] / phase [deg], the seed's beside every method's."""
    labs = list(recs)
    out = ["| input | seed (" + s.source + ") | " + " | ".join(METHODS[lab] for lab in labs) + " |",
           "|---|---|" + "---|" * len(labs)]
    seed = {(d, n): (a, p) for d, n, a, p in s.seed_inputs}
    keys = [(i["device"], i["harmonic"]) for i in next(iter(recs.values()))["inputs"]] if recs else list(seed)
    for key in keys:
        cells = []
        for lab in labs:
            i = next(i for i in recs[lab]["inputs"] if (i["device"], i["harmonic"]) == key)
            cells.append(f"{i['amplitude_percent']:.1f} % / {i['phase_deg']:.1f}°")
        sd = seed.get(key)
        sc = f"{sd[0]:.1f} % / {sd[1]:.1f}°" if sd else "—"
        out.append(f"| ΔK {key[0]} {key[1]}/rev | {sc} | " + " | ".join(cells) + " |")
    return out


def methods_table(s: InputSet, recs: dict) -> list[str]:
    """Markdown: Jz, Ju, J, wall time, response solves, status, dense-grid stiffness range."""
    out = ["| method | Jz | Ju | J = Jz + Ju | wall time [s] | response solves | solver / check | K(ψ)/K̄ range |",
           "|---|---|---|---|---|---|---|---|"]
    if s.seed_jz is not None:
        out.append(f"| seed ({s.source}) | {s.seed_jz:.2f} | — | — | — | — | — | — |")
    for lab, r in recs.items():
        v = r.get("verification")
        chk = r["solver"]["status"]
        if v:
            chk += f"; re-solve {v['resolve_rel_diff']:.1e}, shooting {v.get('shooting_rel_diff', float('nan')):.1e}, " \
                   f"limit viol. {v['max_limit_violation']:.1e}"
        if r.get("scale") is not None:
            chk += f"; scale {r['scale']:.3f}"
        rng = ", ".join(f"{d} {100 * r['min_property_fraction'][d]:.0f}–{100 * r['max_property_fraction'][d]:.0f} %"
                        for d in r["min_property_fraction"])
        solves = r["response_solves"] if lab not in ("ocp", "ocp_tm") else f"0 (+{'T-matrix' if lab == 'ocp_tm' else 'baseline'})"
        out.append(f"| {METHODS[lab]} | {r['Jz']:.2f} | {r['Ju']:.2f} | {r['J']:.2f} | {r['case_wall_time_s']:.1f} | "
                   f"{solves} | {chk} | {rng} |")
    return out


def hub_table(s: InputSet, recs: dict) -> list[str]:
    """Markdown: 4/rev hub loads [% Fz0, % Mz0] of the baseline and every method, and the seed's."""
    labs = list(recs)
    r0 = next(iter(recs.values()))
    head = "| component | ours: baseline | " + " | ".join(f"ours: {METHODS[lab]}" for lab in labs)
    sep = "|---|---|" + "---|" * len(labs)
    if s.seed_hub:
        head += " | seed: baseline | seed: optimum"
        sep += "---|---|"
    if s.seed_remaining:
        head += " | seed text: % of baseline"
        sep += "---|"
    out = [head + " |", sep]
    for k in HUB:
        row = f"| {k}4p | {r0['baseline_hub_Np_percent'][k]:.4f} | " + " | ".join(
            f"{recs[lab]['hub_Np_percent'][k]:.4f} ({100 * recs[lab]['hub_Np_amp'][HUB.index(k)] / r0['baseline_hub_Np_amp'][HUB.index(k)]:.0f} %)"
            for lab in labs)
        if s.seed_hub:
            b, h = s.seed_baseline_hub[k], s.seed_hub[k]
            row += f" | {b:.4g} | {h:.4g} ({100 * h / b:.0f} %)"
        if s.seed_remaining:
            lo_hi = s.seed_remaining.get(k)
            row += " | " + ("—" if lo_hi is None else (f"{lo_hi[0]:.0f}" if lo_hi[0] == lo_hi[1] else f"{lo_hi[0]:.0f}–{lo_hi[1]:.0f}"))
        out.append(row + " |")
    return out


def root_change_table(rec: dict, seed: dict | None, source: str) -> list[str]:
    """Markdown: % change of the 1…5/rev root-load amplitudes from the baseline; each cell seed / ours."""
    A, B = np.array(rec["root_amp"]), np.array(rec["baseline_root_amp"])
    ch = 100.0 * (A - B) / B
    out = ["| root load | " + " | ".join(f"{n}/rev: seed / ours" for n in range(1, 6)) + " |", "|---|" + "---|" * 5]
    for i, k in enumerate(ROOT):
        s = seed[k] if seed else [None] * 5
        out.append(f"| {k} | " + " | ".join(f"{_f(a)} / {b:.2f}" for a, b in zip(s, ch[i])) + " |")
    out += ["", f"Seed: {source}.  Ours: % change of the harmonic amplitude √(aₙ² + bₙ²) at the root station "
                 "(unit-free; the baseline amplitudes are in the records, m0Ω²R² / m0Ω²R³)."]
    return out


def summary_rows(sets, records: dict) -> list[dict]:
    """One row per input set: J and Jz of every method, times, solves, and whether the OCP (best of its
    starts) has J ≤ every controller's J."""
    rows = []
    for s in sets:
        recs = set_records(s, records)
        if not recs:
            continue
        row = dict(set=s.name, source=s.source, seed_Jz=s.seed_jz)
        for lab, r in recs.items():
            row.update({f"{lab}_Jz": r["Jz"], f"{lab}_Ju": r["Ju"], f"{lab}_J": r["J"],
                        f"{lab}_s": r["case_wall_time_s"], f"{lab}_solves": r["response_solves"]})
        ocps = [recs[lab]["J"] for lab in ("ocp", "ocp_tm") if lab in recs]
        others = [recs[lab]["J"] for lab in ("tm", "tm3", "ga") if lab in recs]
        if ocps and others:
            row["ocp_best_J"] = min(ocps)
            row["ocp_le_all"] = bool(min(ocps) <= min(others) * (1 + 1e-6))
            row["single_ocp_le_all"] = bool(recs["ocp"]["J"] <= min(others) * (1 + 1e-6)) if "ocp" in recs else None
        rows.append(row)
    return rows


def summary_table(rows: list[dict]) -> list[str]:
    out = ["| set | seed | seed Jz | OCP Jz (J) | OCP, T-start Jz (J) | T-matrix Jz (J) | T-matrix ×3 Jz (J) | "
           "DE Jz (J) | OCP s | T-matrix s / solves | T×3 s / solves | DE s / solves | OCP J ≤ all? |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]

    def c(row, lab):
        return f"{row[lab + '_Jz']:.2f} ({row[lab + '_J']:.2f})" if lab + "_J" in row else "—"

    def t(row, lab):
        return f"{row[lab + '_s']:.0f} / {row[lab + '_solves']}" if lab + "_s" in row else "—"

    for r in rows:
        ok = r.get("ocp_le_all")
        verdict = "—" if ok is None else ("yes" if ok else "**no**")
        if ok and r.get("single_ocp_le_all") is False:
            verdict += " (only from the T-matrix start)"
        out.append(f"| {r['set']} | {r['source']} | {_f(r['seed_Jz'])} | {c(r, 'ocp')} | {c(r, 'ocp_tm')} | {c(r, 'tm')} | "
                   f"{c(r, 'tm3')} | {c(r, 'ga')} | {r.get('ocp_s', float('nan')):.1f} | {t(r, 'tm')} | {t(r, 'tm3')} | "
                   f"{t(r, 'ga')} | {verdict} |")
    return out


# -- figures ----------------------------------------------------------------------------------------
def _wrap(text: str, width: int = 95) -> str:
    import textwrap

    return textwrap.fill(text, width)


def bar_figure(path: Path, s: InputSet, recs: dict, caption: str) -> Path:
    """4/rev hub loads of each method as % of the uncontrolled rotor, with the seed's values (Table I.2)
    or the ranges its text states for the figure."""
    plt = _pyplot()
    labs = [lab for lab in ("ocp", "tm", "ga") if lab in recs]
    if "ocp_tm" in recs and "ocp" in recs and recs["ocp_tm"]["J"] < recs["ocp"]["J"] * (1 - 1e-6):
        labs[0] = "ocp_tm"
    x = np.arange(6)
    w = 0.8 / (len(labs) + 1)
    fig, ax = plt.subplots(figsize=(8, 4.2))
    r0 = next(iter(recs.values()))
    base = np.array(r0["baseline_hub_Np_amp"])
    for j, lab in enumerate(labs):
        pct = 100 * np.array(recs[lab]["hub_Np_amp"]) / base
        ax.bar(x + (j - len(labs) / 2) * w, pct, w, label=f"ours: {METHODS[lab]} (Jz = {recs[lab]['Jz']:.1f})")
    j = len(labs)
    if s.seed_hub:
        pct = [100 * s.seed_hub[k] / s.seed_baseline_hub[k] for k in HUB]
        ax.bar(x + (j - len(labs) / 2) * w, pct, w, color="0.6", label=f"seed ({s.source})")
    elif s.seed_remaining:
        for i, k in enumerate(HUB):
            if k in s.seed_remaining:
                lo, hi = s.seed_remaining[k]
                ax.errorbar(x[i] + (j - len(labs) / 2) * w, 0.5 * (lo + hi), yerr=[[0.5 * (hi - lo) + 0.5]], fmt="ks",
                            ms=4, capsize=3, label="seed text (range)" if i == min(
                                HUB.index(c) for c in s.seed_remaining) else None)
    ax.axhline(100, color="k", lw=0.8, ls=":")
    ax.set_xticks(x - 0.5 * w, [f"{k}4p" for k in HUB])
    ax.set_ylabel("4/rev hub load [% of uncontrolled]")
    ax.set_title(_wrap(caption), fontsize=8)
    ax.legend(fontsize=7)
    ax.grid(axis="y", alpha=0.3)
    save_figure(fig, path, 110)
    return path


def sweep_figure(path: Path, xs, curves: dict, xlabel: str, caption: str, seed_marks: dict | None = None) -> Path:
    """Jz (uncontrolled, OCP, T-matrix) and Ju against a swept parameter; ``curves`` {label: ys}."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.2))
    styles = {"uncontrolled": "k-o", "OCP": "C0-s", "T-matrix": "C1--^", "Ju (OCP)": "C2:d"}
    for lab, ys in curves.items():
        ax.plot(xs, ys, styles.get(lab.split(",")[0], "-o"), label=lab, ms=4)
    for (lab, (mx, my)), mk in zip((seed_marks or {}).items(), ("x", "P", "*", "D")):
        ax.plot(mx, my, mk, color="0.3", ms=8, mew=2, ls="none", label=lab)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("performance index [% of the nominal baseline Jz]")
    ax.set_title(_wrap(caption), fontsize=8)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    save_figure(fig, path, 110)
    return path


def stiffness_figure(path: Path, ours: dict, seed_inputs: list, caption: str) -> Path:
    """K(ψ)/K̄ = 1 + Σ ΔK_n sin(nψ + φ_n) over one revolution: ours {label: [(n, amp %, phase deg)]} and
    the seed's (Fig. 7.2 from Table 7.3)."""
    plt = _pyplot()
    psi = np.linspace(0, 2 * np.pi, 721)

    def k_of(terms):
        return 100 * (1 + sum(a / 100 * np.sin(n * psi + np.radians(p)) for n, a, p in terms))

    fig, ax = plt.subplots(figsize=(7, 4))
    for lab, terms in ours.items():
        ax.plot(np.degrees(psi), k_of(terms), label=lab)
    ks = k_of([(n, a, p) for _, n, a, p in seed_inputs])
    ax.plot(np.degrees(psi), ks, "k--", label=f"seed inputs ({ks.min():.0f}–{ks.max():.0f} %)")
    ax.axhline(100, color="0.5", lw=0.8)
    ax.set_xlabel("azimuth ψ [deg]")
    ax.set_ylabel("device stiffness K(ψ) [% of nominal K̄]")
    ax.set_xlim(0, 360)
    ax.set_title(_wrap(caption), fontsize=8)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    save_figure(fig, path, 110)
    return path
