"""The damping-limit study (issue 5): scaled T-matrix inputs vs the OCP with the limit as a path
constraint vs the unconstrained optimum, as the limit L on C(ψ) ∈ [(1 − L) C̄, (1 + L) C̄] goes from
20 % to 100 % (seed §2.3.1: ±80 % for orifice dampers).  Ch. 8 flap + lag dampers, 2,3/rev, μ = 0.35.

Cases come from ``problems/ch8_damping_limits.toml`` (one per method and limit).  Each OCP answer is
verified (re-solve with its inputs fixed, scipy time-marching shooting, limit on a dense grid).
Resumable: finished cases are kept in ``cases/*.json`` with the fingerprint of the problem (grid and mode
set included) and are re-run only when it changes.

Writes ``results/ch8_damping_limits/``: ``cases/*.json``, ``limits.md`` (table), ``jz_vs_limit.png``.
Run (development: ``--elements 24 --modes 2F/2L/2T``)::

    OMP_NUM_THREADS=1 python scripts/ch8_damping_limits.py [--workers 2]
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from periodic_ocp.studies.dampers import load_config  # noqa: E402
from periodic_ocp.core.interrupt import run_main  # noqa: E402
from periodic_ocp.studies.report import inputs_text, md_table, save_figure  # noqa: E402
from periodic_ocp.studies.runner import run_cases  # noqa: E402

SEED = dict(limit=0.8, Jz=52.87)      # Table 8.8 (free wake; its optimum reaches 64 %/60 %, inside ±80 %)


def row_of(case, rec) -> dict:
    """The table row of one case's record."""
    row = dict(case=case.name, method=case.method, limit_percent=-1 if case.limit is None else round(100 * case.limit))
    if not rec.ok:
        return dict(row, error=rec.error)
    peak = max(max(abs(v - 1.0) for v in rec.max_property_fraction.values()),
               max(abs(1.0 - v) for v in rec.min_property_fraction.values()))
    v = rec.verification or {}
    return dict(row, Jz=rec.Jz, Ju=rec.Ju, wall_s=rec.wall_time_s, response_solves=rec.response_solves,
                iterations=rec.solver.get("iterations") or 0, peak_modulation=peak, limit_violation=rec.peak_violation,
                inputs=inputs_text(rec.inputs), resolve_rel_diff=v.get("resolve_rel_diff", float("nan")),
                shooting_rel_diff=v.get("shooting_rel_diff", float("nan")), verified=str(v.get("verified", "")))


def figure(rows: list, path: Path, caption: str):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for method, style, label in (("ocp", "o-", "OCP, limit as a path constraint"),
                                 ("tmatrix_scaled", "s--", "T-matrix, scaled down to the limit")):
        pts = sorted([(0.0, 100.0)] + [(r["limit_percent"], r["Jz"]) for r in rows if r["method"] == method
                                       and r["limit_percent"] > 0 and isinstance(r.get("Jz"), float)])
        if pts:
            ax.plot(*zip(*pts), style, label=label)
    for method, style, label in (("ocp_unconstrained", "-.", "unconstrained optimum"),
                                 ("tmatrix_raw", ":", "T-matrix, unscaled")):
        r = next((r for r in rows if r["case"] == method and isinstance(r.get("Jz"), float)), None)
        if r:
            ax.axhline(r["Jz"], ls=style, color="k" if method == "ocp_unconstrained" else "grey",
                       label=f"{label} (Jz {r['Jz']:.1f}, peak |ΔC/C̄| {100 * r['peak_modulation']:.0f} %)")
    ax.plot([100 * SEED["limit"]], [SEED["Jz"]], "r*", ms=12, label="seed Table 8.8 (±80 %, free wake)")
    ax.annotate("L = 0: no modulation, Jz = 100", (0, 100), (4, 92), fontsize=7)
    ax.set_xlabel("damping limit L [% of C̄]:  C(ψ) ∈ [(1−L)C̄, (1+L)C̄]")
    ax.set_ylabel("vibration index Jz (baseline = 100)")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7.5)
    ax.set_title(caption, fontsize=8)
    save_figure(fig, path, 130)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--problem", default=str(ROOT / "problems" / "ch8_damping_limits.toml"))
    ap.add_argument("--elements", type=int, default=None, help="collocation elements (default: the file's)")
    ap.add_argument("--modes", default=None, help="mode set (default: the file's, 4F/4L/2T)")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--out", default=str(ROOT / "results" / "ch8_damping_limits"))
    args = ap.parse_args(argv)
    problem = load_config(args.problem, args.elements, args.modes)
    cfg = problem.config
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    grid, modes = cfg["grid"], cfg["model"]["mode_set"]
    t0 = time.perf_counter()
    records = run_cases(problem, out=out, workers=args.workers)
    rows = [row_of(c, records[c.name]) for c in problem.cases]
    caption = (f"Ch. 8 flap + lag dampers 2,3/rev, μ = {cfg['mu']}, {modes}, {grid.n_elements} elements, "
               "Drees inflow (seed: free wake), Wu = 0")
    figure(rows, out / "jz_vs_limit.png", caption)
    table = []
    for r in rows:
        lim = "none" if r["limit_percent"] == -1 else f"±{r['limit_percent']:.0f} %"
        if "Jz" not in r or not isinstance(r["Jz"], float):
            table.append([r["case"], r["method"], lim, f"error: {r.get('error', '')}", "", "", "", "", ""])
            continue
        ver = "" if r.get("verified", "") in ("", None) else (f"{r['verified']} (re-solve {100 * r['resolve_rel_diff']:.2g} %, "
                                                      f"shooting {100 * r['shooting_rel_diff']:.2g} %)")
        solves = f"{r['response_solves']:.0f}" if r["response_solves"] else f"{r['iterations']:.0f} IPOPT it."
        table.append([r["case"], r["method"], lim, f"{r['Jz']:.2f}", f"{100 * r['peak_modulation']:.0f} %",
                      f"{r['wall_s']:.1f}", solves, ver, r["inputs"]])
    ok = []
    for L in sorted({r["limit_percent"] for r in rows if r["limit_percent"] > 0}):
        o = next((r for r in rows if r["method"] == "ocp" and r["limit_percent"] == L and isinstance(r.get("Jz"), float)), None)
        t = next((r for r in rows if r["method"] == "tmatrix_scaled" and r["limit_percent"] == L
                  and isinstance(r.get("Jz"), float)), None)
        if o and t:
            ok.append(f"±{L:.0f} %: OCP {o['Jz']:.2f} vs T-matrix {t['Jz']:.2f} "
                      f"({'OCP ≤ T-matrix' if o['Jz'] <= t['Jz'] * (1 + 1e-9) else 'OCP WORSE'}), "
                      f"wall time ratio {o['wall_s'] / t['wall_s']:.2f}")
    text = [f"# Damping-limit study ({caption})", "",
            "Jz: 4/rev vibration index (uncontrolled = 100).  Seed Table 8.8: Jz = 52.87 at ±80 % (free wake; "
            "the seed gives no limit sweep).  Peak |ΔC/C̄|: the largest modulation over ψ on 8192 points.  "
            "OCP rows verified by re-solving with the inputs fixed and by time-marching shooting (hub loads, "
            "max relative difference).", "",
            md_table(["case", "method", "limit", "Jz", "peak |ΔC/C̄|", "wall [s]", "response solves", "verified",
                      "inputs ΔC sin(nψ+φ)"], table), "", *[f"- {s}" for s in ok], "",
            f"![Jz vs limit](jz_vs_limit.png)", "", f"Total wall time of this run: {time.perf_counter() - t0:.0f} s."]
    (out / "limits.md").write_text("\n".join(text) + "\n")
    print("\n".join(text))
    return 0


if __name__ == "__main__":
    sys.exit(run_main(main))
