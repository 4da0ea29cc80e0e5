"""Chapter 8 of the seed — controllable orifice dampers at μ = 0.35 — with our model (Drees inflow;
the seed's Ch. 8 uses free wake).

Parts (``--only`` picks some):

* ``tables``  lag only (Tables 8.3–8.7) and flap + lag (Tables 8.8–8.12): the OCP, the scaled
  T-matrix controller and the non-gradient search side by side (Jz, wall time, iterations or
  response solves, inputs) with the seed's numbers; for the OCP optimum the changes in damper
  forces, blade root loads, flexbeam root loads and tip response (Eq. 2.38–2.40), and the baseline
  loads beside Tables 8.2b–e.  Figures: C(ψ)/C̄ and damper forces over a revolution (Figs. 8.1, 8.3,
  8.11, 8.13, 8.14), 4/rev hub-load reductions (Figs. 8.2, 8.12).
* ``sweeps``  lag damper geometry and size (§8.2.2, lag-only OCP at every point): mounting angle
  (Fig. 8.7), offset (Fig. 8.8), attachment station (Fig. 8.9), damper size C̄/C̄_nominal (Fig. 8.10,
  with the resulting % critical damping of the first lag mode).
* ``mu``      advance-ratio sweep of the flap + lag OCP, μ = 0.30–0.375 (Fig. 8.16).

Jz of every sweep point is normalised by the uncontrolled 4/rev hub loads of the nominal
configuration (μ = 0.35, Table 8.1 dampers), as in the seed.  "Effort" is 100 Σ (ΔC/C̄)² over the
cos/sin coefficients, i.e. our Ju with Wu = I (the seed's Ju normalisation is garbled; Wu = 0 here,
the ±80 % limit bounds the inputs).

Seed numbers: ``problems/data/ch8_seed_tables.toml`` (each with its table).  Results in
``results/ch8_dampers/``: ``ch8_dampers.md`` and PNGs; the method cases through the one runner
(``methods/cases/*.json``, fingerprinted, and the flat ``methods.csv``), the sweeps' points in
resumable CSVs (the grid and mode set are part of each row); an interrupted run keeps what finished.

Default run ≈ 15 min at 48 elements, 4F/4L/2T on 2 shared cores (non-gradient search 5 generations;
``--full``: 50, the low end of the seed's 50–200).  Development::

    OMP_NUM_THREADS=1 python scripts/ch8_dampers.py --elements 24 --modes 2F/2L/2T --generations 1
"""
from __future__ import annotations

import argparse
import sys
import time
from functools import lru_cache
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from periodic_ocp.rotor.device_loads import load_paths  # noqa: E402
from periodic_ocp.core.interrupt import run_main  # noqa: E402
from periodic_ocp.rotor.hub_loads import HUB_COMPONENTS  # noqa: E402
from periodic_ocp.rotor.semi_active import jz_vector  # noqa: E402
from periodic_ocp.studies.dampers import (FLAP_LAG, LAG, case, damping_of, load_changes, load_config,  # noqa: E402
                                          rotor, with_damper, with_mu)
from periodic_ocp.studies.report import inputs_text, md_table, seed_tables, save_figure  # noqa: E402
from periodic_ocp.studies.record import write_csv  # noqa: E402
from periodic_ocp.studies.runner import run_cases  # noqa: E402
from periodic_ocp.studies.sweep import run_sweep  # noqa: E402

SEED = seed_tables("ch8")
CONFIGS = {"lag": LAG, "flap_lag": FLAP_LAG}
SWEEPS = {"alpha_deg": [0.0, 5.0, 10.0, 15.0, 20.0, 30.0, 40.0],        # Fig. 8.7: 0-40 deg
          "offset_chords": [0.2, 0.4, 0.7, 1.0, 1.4],                     # Fig. 8.8: 0.2c-1.4c
          "radius": [0.15, 0.175, 0.2, 0.225, 0.25],                       # Fig. 8.9: 0.15R-0.25R
          "size": [0.7, 0.85, 1.0, 1.25, 1.5]}                             # Fig. 8.10: 70-150 %
MUS = [0.30, 0.325, 0.35, 0.375]                                            # Fig. 8.16
FIG = {"alpha_deg": "Fig. 8.7", "offset_chords": "Fig. 8.8", "radius": "Fig. 8.9", "size": "Fig. 8.10"}


# -- models (built from the point's own fields, cached per process: spawn-safe) ---------------------
@lru_cache(maxsize=1)
def _problem(problem: str, elements, modes):
    return load_config(problem, elements, modes)


@lru_cache(maxsize=2)
def _table_rotor(problem: str, elements, modes, config: str):
    return rotor(_problem(problem, elements, modes), case("ocp", CONFIGS[config], 0.8))


def _model(point: dict):
    return point["problem"], point.get("elements") or None, point.get("modes") or None


def _nominal_amp(point: dict):
    """4/rev hub-load amplitudes of the uncontrolled nominal rotor (the sweeps' Jz = 100)."""
    return _table_rotor(*_model(point), "flap_lag").baseline_amp


def _history(sa, res, n=180) -> dict:
    lp = load_paths(sa.cr, res, n=n)
    return {k: dict(m=np.round(h.modulation, 5).tolist(), F=np.round(h.force, 7).tolist()) for k, h in lp.dampers.items()}


# -- part 1: the method comparison and load tables -------------------------------------------------
def method_rows(problem, generations: int, out: Path, executor=None, workers: int = 1) -> list:
    """The methods of Tables 8.3–8.12 for both configurations through the one runner (records in
    ``out/methods/cases``, resumable; ``out/methods.csv`` flat), and for the report the baseline and
    every answer's response re-evaluated on the model for its load paths and damper histories."""
    cases = [case(m, CONFIGS[c], 0.8, name=f"{c}_{m}", generations=generations, population=20)
             for c in CONFIGS for m in ("ocp", "tmatrix_scaled", "ga")]
    recs = run_cases(problem, cases, out=out / "methods", executor=executor, workers=workers)
    write_csv(recs, out / "methods.csv")
    rows = []
    for config in CONFIGS:
        sa = rotor(problem, case("ocp", CONFIGS[config], 0.8))
        base = sa.baseline()
        rows.append(_row(sa, config, "baseline", base, sa.zero(), Jz=sa.Jz(base), wall_s=0.0, response_solves=1,
                         iterations=base.extra.get("iterations", "")))
        for m in ("ocp", "tmatrix_scaled", "ga"):
            r = recs[f"{config}_{m}"]
            if not r.ok:
                rows.append(dict(config=config, method=m, error=r.error))
                continue
            inputs = {k: np.asarray(v) for k, v in r.coefficients.items()}
            v = r.verification or {}
            rows.append(_row(sa, config, m, sa.evaluate(inputs), inputs, Jz=r.Jz, wall_s=r.wall_time_s,
                             response_solves=r.response_solves, iterations=r.solver["iterations"] if m == "ocp" else "",
                             verified=str(v.get("verified", "")), shooting_rel_diff=v.get("shooting_rel_diff", float("nan"))))
    return rows


def _row(sa, config: str, method: str, res, inputs: dict, **fields) -> dict:
    fields.setdefault("verified", "")
    fields.setdefault("shooting_rel_diff", float("nan"))
    return dict(config=config, method=method, **fields, effort=100.0 * float(np.sum(sa.flat(inputs) ** 2)),
                limit_violation=sa.peak_violation(inputs), inputs=inputs_text(sa.inputs_report(inputs)),
                hub=res.hub_np_percent(), loads=load_paths(sa.cr, res).amplitudes(), history=_history(sa, res))


# -- part 2 and 3: sweeps ---------------------------------------------------------------------------
def evaluate_sweep(point: dict) -> dict:
    """Uncontrolled and optimal Jz (normalised by the nominal rotor) of one variant."""
    nominal, p, v = _problem(*_model(point)), point["parameter"], point["value"]
    spec = LAG if p != "mu" else FLAP_LAG
    var = with_mu(nominal, v) if p == "mu" else with_damper(nominal, "lag_damper", **{p: v})
    t0 = time.perf_counter()
    sa = rotor(var, case("ocp", spec, 0.8))
    oc = sa.solve_ocp()
    ref = _nominal_amp(point)
    jz = lambda res: float(np.sum(jz_vector(res.hub_np, ref) ** 2))  # noqa: E731
    zeta = damping_of(var)
    return dict(Jz_uncontrolled=jz(sa.baseline()), Jz_optimal=jz(oc.result), Jz_own=oc.Jz,
                effort=100.0 * float(np.sum(sa.flat(oc.inputs) ** 2)), limit_violation=sa.peak_violation(oc.inputs),
                zeta_lag=zeta["lag"], zeta_flap=zeta["flap"], iterations=oc.info["iterations"],
                wall_s=time.perf_counter() - t0, inputs=inputs_text(sa.inputs_report(oc.inputs)))


# -- report -----------------------------------------------------------------------------------------
def _f(x, nd=2):
    return "" if x is None or (isinstance(x, float) and not np.isfinite(x)) else f"{x:.{nd}f}"


def _pair(ours, seed, fmt="{:+.0f}"):
    return f"{fmt.format(ours)} ({fmt.format(seed)})" if seed is not None else fmt.format(ours)


def tables_report(rows: list, caption: str, out: Path, generations: int, force_unit_lb: float) -> list:
    by = {(r["config"], r["method"]): r for r in rows}
    text = []
    base = by.get(("flap_lag", "baseline")) or by.get(("lag", "baseline"))
    if base and "loads" in base:
        L = base["loads"]
        text += ["## Baseline rotor loads (Tables 8.2b–e)", "",
                 f"1–5/rev amplitudes, ours / seed (ratio); shears and damper forces in m0Ω²R², moments in m0Ω²R³, "
                 f"tip w, v in R, φ in rad.  {caption}.", ""]
        for grp, key, title in (("total", "root", "Table 8.2b: blade root loads"),
                                ("flexbeam", "flexbeam", "Table 8.2c: flexbeam root loads"),
                                ("damper_force", "damper_force", "Table 8.2d: damper forces"),
                                ("tip", "tip", "Table 8.2e: tip response")):
            body = []
            for k, ours in L[grp].items():
                seed = SEED["baseline"][key].get(k)
                body.append([k] + [f"{o:.2e} / {s:.2e} ({o / s:.2f})" if seed else f"{o:.2e}"
                                   for o, s in zip(ours, seed or [None] * 5)])
            text += [f"**{title}**", "", md_table(["", "1/rev", "2/rev", "3/rev", "4/rev", "5/rev"], body), ""]
        hub = base["hub"]
        text += ["**Table 8.2a: 4/rev hub loads, % of Fz0 / Mz0 (ours / seed)**", "",
                 md_table(list(HUB_COMPONENTS), [[f"{hub[k]:.3f} / {SEED['baseline']['hub_4p_percent'][k]:.3f}"
                                                   for k in HUB_COMPONENTS]]), ""]
    for config, title, tabs in (("lag", "Lag damper only, 2,3/rev (Tables 8.3–8.7)", ("8.3", "8.4", "8.5", "8.6", "8.7")),
                                ("flap_lag", "Flap and lag dampers, 2,3/rev (Tables 8.8–8.12)",
                                 ("8.8", "8.9", "8.10", "8.11", "8.12"))):
        s = SEED[config]
        body = []
        for m, label in (("ocp", "OCP (joint trim + response + modulation)"), ("tmatrix_scaled", "T-matrix, scaled to ±80 %"),
                         ("ga", f"non-gradient (DE), {generations} generations")):
            r = by.get((config, m))
            if not r or not isinstance(r.get("Jz"), float):
                body.append([label, "error: " + str((r or {}).get("error", "not run")), "", "", "", "", ""])
                continue
            cost = f"{r['iterations']:.0f} IPOPT it." if m == "ocp" else f"{r['response_solves']:.0f}"
            ver = f"{r['verified']} (shooting {100 * r['shooting_rel_diff']:.2g} %)" if m == "ocp" else ""
            body.append([label, f"{r['Jz']:.2f}", f"{r['wall_s']:.1f}", cost, f"{r['effort']:.0f}", r["inputs"], ver])
        body.append([f"seed Table {tabs[0]} (free wake)", f"{s['Jz']:.2f}", "", "", "",
                     inputs_text(s["inputs"]), ""])
        text += [f"## {title}", "", caption + ".  Limits ±80 % (§2.3.1), Wu = 0; effort = 100 Σ(ΔC/C̄)².", "",
                 md_table(["method", "Jz", "wall [s]", "iterations / response solves", "effort", "inputs ΔC sin(nψ+φ)",
                           "verified"], body), ""]
        oc, b = by.get((config, "ocp")), by.get((config, "baseline"))
        if oc and b and "loads" in oc and "loads" in b:
            ch = load_changes(oc["loads"], b["loads"])
            hub, hub0 = oc["hub"], b["hub"]
            text += [f"4/rev hub loads with the OCP optimum, % change from baseline: " +
                     ", ".join(f"{k} {100 * (hub[k] / hub0[k] - 1):+.0f}" for k in HUB_COMPONENTS) +
                     f".  Seed: {s['hub_note']}.  Below, harmonics that are small at baseline (most 4–5/rev ones "
                     "with Drees inflow, Tables 8.2b–e) give large percentages of small numbers.", ""]
            for grp, key, t in (("damper_force", "damper_force", tabs[1]), ("total", "root", tabs[2]),
                                ("flexbeam", "flexbeam", tabs[3]), ("tip", "tip", tabs[4])):
                rows_ = []
                for k, v in ch[grp].items():
                    sd = s["change"][key].get(k)
                    if grp == "tip" and sd is None:
                        continue
                    rows_.append([k] + [_pair(o, None if sd is None else sd[i]) for i, o in enumerate(v)])
                text += [f"**Table {t}: change in harmonics, % of baseline — ours (seed)**", "",
                         md_table(["", "1/rev", "2/rev", "3/rev", "4/rev", "5/rev"], rows_), ""]
            text += [f"![{config}](ch8_{config}.png)", ""]
            method_figure(by, config, out / f"ch8_{config}.png", caption, force_unit_lb)
    return text


def method_figure(by, config, path, caption, force_unit_lb: float):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    oc, b = by[(config, "ocp")], by[(config, "baseline")]
    h, h0 = oc["history"], b["history"]
    unit = force_unit_lb            # m0Ω²R² in lb
    fl = "Figs. 8.1" if config == "lag" else "Fig. 8.11"
    for name, d in h.items():
        psi = np.linspace(0, 360, len(d["m"]), endpoint=False)
        if any(abs(x) > 0 for x in d["m"]):
            axes[0].plot(psi, 1 + np.array(d["m"]), label=name)
        line, = axes[1].plot(psi, unit * np.array(d["F"]), label=f"{name}, OCP")
        axes[1].plot(psi, unit * np.array(h0[name]["F"]), ":", color=line.get_color(), label=f"{name}, baseline")
    axes[0].axhline(0.2, color="k", lw=0.6)
    axes[0].axhline(1.8, color="k", lw=0.6)
    axes[0].set(xlabel="ψ [deg]", ylabel="C(ψ)/C̄", title=f"optimal damping variation ({fl})")
    axes[1].set(xlabel="ψ [deg]", ylabel="damper force [lb]",
                title="damper forces (" + ("Fig. 8.3" if config == "lag" else "Figs. 8.13, 8.14") + ")")
    x = np.arange(6)
    hub0 = b["hub"]
    for i, (m, lab) in enumerate((("ocp", "OCP"), ("tmatrix_scaled", "T-matrix scaled"), ("ga", "non-gradient"))):
        r = by.get((config, m))
        if r and "hub" in r:
            hub = r["hub"]
            axes[2].bar(x + (i - 1) * 0.27, [100 * (1 - hub[k] / hub0[k]) for k in HUB_COMPONENTS], 0.27, label=lab)
    axes[2].set_xticks(x, HUB_COMPONENTS)
    axes[2].set(ylabel="reduction in 4/rev hub load [% baseline]",
                title="hub vibration reduction (" + ("Fig. 8.2" if config == "lag" else "Fig. 8.12") + ")")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(caption, fontsize=9)
    save_figure(fig, path, 120)


def sweeps_report(rows: list, caption: str, out: Path) -> list:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    text = ["## Lag damper geometry and size (Figs. 8.7–8.10, lag-only 2,3/rev OCP at every point)", "",
            caption + ".  Jz normalised by the uncontrolled nominal rotor (Jz = 100); C̄ kept at its nominal value "
            "when α, e or L change (assumption), so the first-lag damping ratio ζ changes with them.", ""]
    names = {"alpha_deg": "α_v [deg]", "offset_chords": "e_v [chords]", "radius": "L_v [R]", "size": "C̄_v / C̄_v,nominal"}
    fig, axes = plt.subplots(1, 4, figsize=(16, 3.8))
    for ax, (p, label) in zip(axes, names.items()):
        rs = [r for r in rows if r["parameter"] == p and isinstance(r.get("Jz_optimal"), float)]
        body = [[f"{r['value']:g}", _f(r["Jz_uncontrolled"]), _f(r["Jz_optimal"]),
                 f"{100 * (1 - r['Jz_optimal'] / r['Jz_uncontrolled']):.0f} %", _f(r["effort"], 0),
                 f"{100 * r['zeta_lag']:.1f} %", r["inputs"]] for r in rs]
        body += [[f"{r['value']:g}", "error: " + str(r.get("error")), "", "", "", "", ""]
                 for r in rows if r["parameter"] == p and not isinstance(r.get("Jz_optimal"), float)]
        text += [f"**{FIG[p]}: {label}** — seed: {SEED['sweeps'][p.split('_')[0]]}", "",
                 md_table([label, "Jz uncontrolled", "Jz optimal", "reduction", "effort", "ζ 1st lag", "inputs"], body), ""]
        if rs:
            v = [r["value"] for r in rs]
            ax.plot(v, [r["Jz_uncontrolled"] for r in rs], "s--", label="Jz uncontrolled")
            ax.plot(v, [r["Jz_optimal"] for r in rs], "o-", label="Jz optimal damping variation")
            ax.plot(v, [r["effort"] for r in rs], "^:", label="effort 100Σ(ΔC/C̄)²")
        ax.set(xlabel=label, title=FIG[p])
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle(caption, fontsize=9)
    save_figure(fig, out / "ch8_sweeps.png", 120)
    return text + ["![sweeps](ch8_sweeps.png)", ""]


def mu_report(rows: list, caption: str, out: Path) -> list:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = SEED["advance_ratio"]
    rs = [r for r in rows if isinstance(r.get("Jz_optimal"), float)]
    body = []
    for r in rs:
        i = min(range(len(s["mu"])), key=lambda k: abs(s["mu"][k] - r["value"]))
        su = s["uncontrolled_Jz"][i]
        body.append([f"{r['value']:g}", _f(r["Jz_uncontrolled"]), "" if not np.isfinite(su) else f"{su:.0f}",
                     _f(r["Jz_optimal"]), f"{100 * (1 - r['Jz_optimal'] / r['Jz_uncontrolled']):.0f} %",
                     f"{s['reduction_percent'][i]:.0f} %", _f(r["effort"], 0), r["inputs"]])
    text = ["## Advance ratio (Fig. 8.16, flap + lag 2,3/rev OCP, re-optimised at every μ)", "",
            caption + ".  Jz normalised by the uncontrolled rotor at μ = 0.35.", "",
            md_table(["μ", "Jz uncontrolled", "seed", "Jz optimal", "reduction", "seed reduction", "effort", "inputs"], body),
            ""]
    low = min(rs, key=lambda r: r["value"]) if rs else None
    if low and low["value"] < 0.35 and low["Jz_uncontrolled"] < 100.0:
        text += [f"Our uncontrolled Jz falls below 100 at μ = {low['value']:g} ({low['Jz_uncontrolled']:.0f}) where the "
                 "seed's rises to 245: the seed attributes that rise to the rotor wake at the lower speeds, which "
                 "Drees inflow does not model.", ""]
    text += ["![mu](ch8_mu.png)", ""]
    fig, ax = plt.subplots(figsize=(6, 4))
    if rs:
        v = [r["value"] for r in rs]
        ax.plot(v, [r["Jz_uncontrolled"] for r in rs], "s--", label="Jz uncontrolled (ours)")
        ax.plot(v, [r["Jz_optimal"] for r in rs], "o-", label="Jz optimal (ours)")
        ax.plot(v, [r["effort"] for r in rs], "^:", label="effort 100Σ(ΔC/C̄)² (ours)")
    su = np.array(s["uncontrolled_Jz"])
    ax.plot(s["mu"], su, "rs", mfc="none", label="seed uncontrolled (text, free wake)")
    ax.plot(s["mu"], su * (1 - np.array(s["reduction_percent"]) / 100), "ro", mfc="none",
            label="seed optimal (text, free wake)")
    ax.set(xlabel="advance ratio μ", ylabel="performance index", title="Fig. 8.16")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.suptitle(caption, fontsize=8)
    save_figure(fig, out / "ch8_mu.png", 120)
    return text


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--problem", default=str(ROOT / "problems" / "ch8_dampers.toml"))
    ap.add_argument("--elements", type=int, default=None)
    ap.add_argument("--modes", default=None)
    ap.add_argument("--generations", type=int, default=None, help="non-gradient generations (default 5; --full 50)")
    ap.add_argument("--full", action="store_true", help="the seed's search length (50 generations, population 20)")
    ap.add_argument("--only", nargs="+", choices=("tables", "sweeps", "mu"), default=("tables", "sweeps", "mu"))
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--out", default=str(ROOT / "results" / "ch8_dampers"))
    args = ap.parse_args(argv)
    gens = args.generations or (50 if args.full else 5)
    problem = _problem(args.problem, args.elements, args.modes)
    cfg = problem.config
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    g, modes = cfg["grid"], cfg["model"]["mode_set"]
    tag = dict(problem=args.problem, elements=g.n_elements, modes=modes)
    caption = (f"Ours: nominal μ = {cfg['mu']}, {modes}, {g.n_elements} Legendre elements, Drees inflow "
               f"(the seed's Ch. 8: free wake)")
    t0 = time.perf_counter()
    text = [f"# Chapter 8: controllable orifice dampers", "", caption + ".", ""]
    if "tables" in args.only:
        rows = method_rows(problem, gens, out, workers=args.workers)
        text += tables_report(rows, caption, out, gens, cfg["rotor"].force_unit_lb)
    if "sweeps" in args.only:
        pts = [dict(parameter=p, value=v, **tag) for p, vals in SWEEPS.items() for v in vals]
        rows = run_sweep(pts, evaluate_sweep, out / "sweeps.csv", workers=args.workers)
        text += sweeps_report(rows, caption, out)
    if "mu" in args.only:
        pts = [dict(parameter="mu", value=v, **tag) for v in MUS]
        rows = run_sweep(pts, evaluate_sweep, out / "mu.csv", workers=args.workers)
        text += mu_report(rows, caption, out)
    text += [f"Wall time of this run: {time.perf_counter() - t0:.0f} s (points already in the CSVs not re-run)."]
    (out / "ch8_dampers.md").write_text("\n".join(text) + "\n")
    print("\n".join(text))
    print(f"wrote {out / 'ch8_dampers.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(run_main(main))
