"""The flap paper's response-surface placement study on its own published surfaces (seed 001, Eq. 17).

No rotor model is run: the nine CCD responses of Tables 3–4 and the surfaces of Eq. 17 are the input.
Reproduces Sec. VI.A–C — our least-squares refit of the tables' analysis columns beside Eq. 17, the
RSM columns of Tables 3–4, the stationary points with their Hessian verdicts, configurations A
(min F_v), B (min F_p) and the trade-off C, and the Pareto front — and draws the analogues of
Figs. 6–9.  The full study (the CCD evaluated with the flap rotor) calls the same
``periodic_ocp.core.response_surface.analyse_placement``.

Writes ``results/flap_placement/``: ``rsm_report.md`` (tables beside the paper's), ``rsm_summary.json``,
``fig5_errors.png``, ``fig6_Fv.png``, ``fig7_Fp.png``, ``fig8_criterion_space.png``, ``fig9_pareto.png``.  Run::

    OMP_NUM_THREADS=1 python scripts/flap_placement_rsm.py [--grid 401] [--out results/flap_placement]
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from periodic_ocp.core.response_surface import (  # noqa: E402
    MoveLimits, QuadraticSurface, analyse_placement, central_composite, coefficient_names, fit_quadratic,
    rotatable_alpha)
from periodic_ocp.core.interrupt import run_main  # noqa: E402
from periodic_ocp.studies.report import save_figure  # noqa: E402
from periodic_ocp.core.epsilon_front import (  # noqa: E402
    epsilon_constraint_front, surface_epsilon_solver, swept_front)

PAPER_FILE = ROOT / "problems/data/flap_placement_paper.toml"
NAMES = ("F_v", "F_p")
TABLE = {"F_v": "table3", "F_p": "table4"}


def load_paper() -> dict:
    return tomllib.loads(PAPER_FILE.read_text())


def paper_limits(paper: dict) -> MoveLimits:
    """Table 2 limits with α = √2: Table 2 prints 1.414, but the RSM columns of Tables 3–4 are
    reproduced within rounding only at √2 (see tests/test_response_surface.py)."""
    m = paper["move_limits"]
    return MoveLimits(tuple(m["lower"]), tuple(m["upper"]), rotatable_alpha(2))


def _f(v, nd=4):
    return f"{v:.{nd}f}"


def md_table(header: list[str], rows: list[list]) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def report(paper: dict, rsm, refits: dict, X: np.ndarray, lim: MoveLimits, wall: float) -> str:
    surf = rsm.surfaces
    parts = ["# Flap placement by response surfaces: the paper's surfaces (seed 001, Eq. 17)", "",
             "Design variables scaled linearly so that Table 2's move limits are ±α about 0.65 R / 0.83 R "
             f"(one unit = {lim.unit[0]:.5f} R); α = √2 (printed 1.414).  Exhaustive search on a "
             f"{int(round(math.sqrt(len(rsm.grid))))}² grid over the **box** of Eq. 14 "
             "(C lies outside the rotatable circle), polished by L-BFGS-B.  Analysis time "
             f"{wall:.2f} s.", ""]
    # coefficients
    rows = []
    for nm in NAMES:
        ref = paper["eq17"][nm]
        fit = refits[nm].surface.as_dict()
        for c in coefficient_names(2):
            rows.append([nm, c, _f(ref[c]), _f(fit[c], 5), f"{fit[c] - ref[c]:+.5f}"])
    parts += ["## Surface coefficients: Eq. 17 beside our least-squares fit of the Tables 3–4 analysis "
              "columns", "", md_table(["surface", "coef.", "Eq. 17", "our LS fit", "difference"], rows), "",
              "Every difference is within the printed rounding (±5e-5) plus the effect of the data's "
              "four-decimal rounding on the fit.", ""]
    # Tables 3-4
    for nm in NAMES:
        t = paper[TABLE[nm]]
        pred = surf[nm](X)
        fit = refits[nm]
        rows = []
        for i in range(len(X)):
            st = lim.to_physical(X[i])
            rows.append([i + 1, _f(X[i, 0], 3), _f(X[i, 1], 3), _f(st[0], 3), _f(st[1], 3),
                         _f(t[f"{nm}_rsm"][i]), _f(pred[i]), _f(t[f"{nm}_analysis"][i]),
                         _f(t["error_percent"][i], 2), _f(fit.errors_percent[i], 2)])
        parts += [f"## Table {TABLE[nm][-1]}: {nm} at the CCD points", "",
                  md_table(["No.", "x1", "x2", "inboard, R", "outboard, R", "RSM (paper)", "RSM (Eq. 17, ours)",
                            "analysis (paper)", "error % (paper)", "error % (our fit)"], rows), "",
                  f"Our fit: R² = {fit.r2:.4f}, adjusted R² = {fit.r2_adj:.4f}, leave-one-out RMS "
                  f"{fit.press_rms:.4f} (centre excluded: leverage 1); error mean "
                  f"{fit.error_mean_percent:.3f} % (paper {paper['fit_errors'][nm + '_mean']}), std "
                  f"{fit.error_std_percent:.3f} % (paper {paper['fit_errors'][nm + '_std']}).", ""]
    # stationary points
    rows = []
    for nm in NAMES:
        s, ref = rsm.stationary[nm], paper["stationary"][nm]
        st = lim.to_physical(s.x)
        rows.append([nm, f"({s.x[0]:.4f}, {s.x[1]:.4f})", f"({ref['x'][0]}, {ref['x'][1]})",
                     f"{st[0]:.4f}, {st[1]:.4f}", f"{ref['stations'][0]}, {ref['stations'][1]}",
                     f"{s.eigenvalues[0]:.4f}, {s.eigenvalues[1]:.4f}",
                     ", ".join(str(v) for v in sorted(ref["eigenvalues"])), s.value, f"{s.kind} / {ref['kind']}"])
    parts += ["## Stationary points (Sec. VI.B)", "",
              md_table(["surface", "x (ours)", "x (paper)", "stations (ours)", "stations (paper)",
                        "eigenvalues (ours)", "eigenvalues (paper)", "value (ours)", "verdict ours / paper"],
                       [[*r[:7], _f(r[7]), r[8]] for r in rows]), ""]
    # configurations
    rows = []
    for label, c in rsm.configurations.items():
        ref = paper["configurations"][label]
        rows.append([label, f"({c.x[0]:.4f}, {c.x[1]:.4f})", f"({ref['x'][0]}, {ref['x'][1]})",
                     f"{c.stations[0]:.4f}, {c.stations[1]:.4f}", f"{ref['stations'][0]}, {ref['stations'][1]}",
                     _f(c.predicted["F_v"]), ref["F_v_rsm"], _f(c.predicted["F_p"]), ref["F_p_rsm"],
                     ref["F_v"], ref["F_p"]])
    parts += ["## Configurations (Sec. VI.B–C)", "",
              md_table(["", "x (ours)", "x (paper)", "stations (ours)", "stations (paper)",
                        "F_v RSM (ours)", "F_v RSM (paper)", "F_p RSM (ours)", "F_p RSM (paper)",
                        "F_v analysis (paper)", "F_p analysis (paper)"], rows), "",
              "Rules: A = min F_v and B = min F_p inside the move limits; C = the end, on B's side, of the "
              "largest gap of the Pareto front (our reading of Sec. VI.C: the paper warns that a point "
              "'slightly away from and below C' is more robust, 'as a jump to the left' across the "
              "discontinuity would make it non-optimal).  The 'analysis' columns are the paper's "
              "aeroelastic re-evaluations (A is CCD point 2); ours await the flap rotor.", ""]
    before = rsm.grid_values[rsm.front[rsm.gap.before]]
    xb = rsm.grid[rsm.front[rsm.gap.before]]
    cC = rsm.configurations["C"]
    parts += ["## Pareto front (Figs. 8–9)", "",
              f"{len(rsm.front)} non-dominated grid designs.  The largest gap, {rsm.gap.size:.4f} in "
              f"(F_v, F_p) against a median step of {rsm.gap.median_step:.2e}, runs from "
              f"(F_v, F_p) = ({before[0]:.4f}, {before[1]:.4f}) at x = ({xb[0]:.3f}, {xb[1]:.3f}) on the "
              f"A branch (outboard flap far out) to C = ({cC.predicted['F_v']:.4f}, {cC.predicted['F_p']:.4f}) "
              f"at x = ({cC.x[0]:.3f}, {cC.x[1]:.3f}) on the B branch.  It follows from the shapes of the "
              "surfaces: F_v is a saddle, concave in x2, so its low values lie towards both x2 limits, "
              "while F_p is convex with its minimum near x2 = −0.35.  Designs near the inner x2 limit "
              f"reach at best F_v = {cC.predicted['F_v']:.4f} (at C, a local minimum of F_v in the box); "
              "any lower F_v needs the outer region, where the same F_v costs "
              f"F_p ≥ {before[1]:.3f}.", ""]
    return "\n".join(parts)


def epsilon_fronts(rsm, n_eps: int) -> dict:
    """ε-constraint on the surfaces (min F_v s.t. F_p <= ε, SLSQP): the three-sweep front of
    ``swept_front`` and, for contrast, the single downward sweep from A, each against the grid's
    best feasible F_v (brute force)."""
    fv, fp = rsm.surfaces["F_v"], rsm.surfaces["F_p"]
    c = rsm.configurations
    V = rsm.grid_values
    eps = np.linspace(c["B"].predicted["F_p"] + 1e-3, c["A"].predicted["F_p"], n_eps)
    grid_best = np.array([V[V[:, 1] <= e, 0].min() for e in eps])
    solve = surface_epsilon_solver(fv, fp, rsm.limits.alpha)
    quiet = lambda s: None  # noqa: E731
    sweeps = {"A": ("down", c["A"].x), "B": ("up", c["B"].x)}
    if "C" in c:
        sweeps["C"] = ("down", c["C"].x)
    best = swept_front(solve, eps, objective=lambda x: float(fv(x)), sweeps=sweeps,
                       verify=lambda e, x: bool(float(fp(x)) <= e + 1e-8), log=quiet)
    one = epsilon_constraint_front(solve, eps[::-1], warm_start=c["A"].x, on_failure="record", log=quiet)[::-1]

    def row(p):
        if p.error is not None:
            return {"epsilon": p.epsilon, "error": p.error}
        return {"epsilon": p.epsilon, "x": [float(v) for v in p.result], "F_v": float(fv(p.result)),
                "F_p": float(fp(p.result)), "branch": p.branch, "verified": p.verification}
    return {"eps": eps, "grid_best": grid_best, "swept": [row(p) for p in best], "one_way_from_A": [row(p) for p in one]}


def eps_report(fr: dict) -> str:
    rows = []
    for e, g, sw, ow in zip(fr["eps"], fr["grid_best"], fr["swept"], fr["one_way_from_A"]):
        rows.append([f"{e:.4f}", f"{g:.4f}",
                     f"{sw['F_v']:.4f} ({sw['branch']})" if "F_v" in sw else "failed",
                     f"({sw['x'][0]:.3f}, {sw['x'][1]:.3f})" if "x" in sw else "",
                     f"{ow['F_v']:.4f}" if "F_v" in ow else "failed"])
    return "\n".join(["## ε-constraint front on the surfaces (beyond the paper)", "",
                      "min F_v s.t. F_p ≤ ε in the box (SLSQP), each point warm-started from its neighbour. "
                      "Three sweeps — from A downward, from B upward, from C downward — and the best per ε "
                      "(`swept_front`), beside the grid's best feasible F_v (brute force) and a single "
                      "downward sweep from A, which follows A's local branch past the gap.", "",
                      md_table(["ε (F_p budget)", "grid best F_v", "swept F_v (winning sweep)", "x",
                                "one sweep from A: F_v"], rows), ""])


def _decorate(ax, rsm, lim, X, title):
    st = lim.to_physical(X)
    ax.plot(st[:, 0], st[:, 1], "ks", ms=5, label="CCD points")
    for nm, mk in (("F_v", "x"), ("F_p", "+")):
        s = lim.to_physical(rsm.stationary[nm].x)
        ax.plot(*s, "k" + mk, ms=10, mew=2, label=f"stationary point of {nm} ({rsm.stationary[nm].kind})")
    for label, c in rsm.configurations.items():
        ax.plot(*c.stations, "o", ms=8, mfc="none", mew=2, label=f"configuration {label}")
        ax.annotate(label, c.stations, xytext=(6, 6), textcoords="offset points", fontweight="bold")
    t = np.linspace(0, 2 * np.pi, 200)
    circ = lim.to_physical(np.column_stack([lim.alpha * np.cos(t), lim.alpha * np.sin(t)]))
    ax.plot(circ[:, 0], circ[:, 1], "k:", lw=0.8, label="rotatable circle (not the region)")
    ax.set_xlabel("inboard flap centre, r/R")
    ax.set_ylabel("outboard flap centre, r/R")
    ax.set_title(title)
    pad = 0.006
    ax.plot([lim.lower[0], lim.upper[0], lim.upper[0], lim.lower[0], lim.lower[0]],
            [lim.lower[1], lim.lower[1], lim.upper[1], lim.upper[1], lim.lower[1]], "k-", lw=1.2,
            label="move limits (the search region)")
    ax.set_xlim(lim.lower[0] - pad, lim.upper[0] + pad)
    ax.set_ylim(lim.lower[1] - pad, lim.upper[1] + pad)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.25, 1.0))


def figures(rsm, lim: MoveLimits, X: np.ndarray, out: Path, eps: dict | None = None) -> None:
    g = np.linspace(-lim.alpha, lim.alpha, 201)
    G1, G2 = np.meshgrid(g, g)
    P = np.stack([G1, G2], axis=-1)
    R = lim.to_physical(P)
    for nm, fname, fig_no in (("F_v", "fig6_Fv.png", 6), ("F_p", "fig7_Fp.png", 7)):
        fig, ax = plt.subplots(figsize=(9.5, 5.5))
        cs = ax.contourf(R[..., 0], R[..., 1], rsm.surfaces[nm](P), levels=20, cmap="viridis")
        ax.contour(R[..., 0], R[..., 1], rsm.surfaces[nm](P), levels=20, colors="w", linewidths=0.3)
        fig.colorbar(cs, ax=ax, label=nm)
        _decorate(ax, rsm, lim, X, f"{nm} response surface (Eq. 17), cf. paper Fig. {fig_no}")
        save_figure(fig, out / fname, dpi=130)
    V = rsm.grid_values
    F = V[rsm.front]
    fig, ax = plt.subplots(figsize=(6, 5))
    step = max(1, len(V) // 40000)
    ax.plot(V[::step, 0], V[::step, 1], ".", ms=1, color="0.7", label="designs inside the move limits")
    ax.plot(F[:, 0], F[:, 1], "r.", ms=2, label="Pareto front")
    ax.plot(1, 1, "k*", ms=10, label="initial (0.65, 0.83)")
    ax.set_xlabel("F_v")
    ax.set_ylabel("F_p")
    ax.set_title("Criterion space, cf. paper Fig. 8")
    ax.legend(fontsize=8)
    save_figure(fig, out / "fig8_criterion_space.png", dpi=130)
    fig, ax = plt.subplots(figsize=(6, 5))
    gap = rsm.gap
    ax.plot(F[: gap.after, 0], F[: gap.after, 1], "r.", ms=2, label="Pareto front, A branch")
    ax.plot(F[gap.after:, 0], F[gap.after:, 1], "b.", ms=2, label="Pareto front, B branch")
    ax.plot(1, 1, "k*", ms=10, label="initial")
    if eps is not None:
        sw = [r for r in eps["swept"] if "F_v" in r]
        ow = [r for r in eps["one_way_from_A"] if "F_v" in r]
        ax.plot([r["F_v"] for r in sw], [r["F_p"] for r in sw], "ks", mfc="none", ms=6,
                label="ε-constraint, three sweeps (A↓, B↑, C↓)")
        ax.plot([r["F_v"] for r in ow], [r["F_p"] for r in ow], "g^", mfc="none", ms=5,
                label="ε-constraint, one sweep from A (local branch)")
    for label, c in rsm.configurations.items():
        ax.plot(c.predicted["F_v"], c.predicted["F_p"], "ko", mfc="none", ms=8)
        ax.annotate(label, (c.predicted["F_v"], c.predicted["F_p"]), xytext=(6, 4), textcoords="offset points",
                    fontweight="bold")
    ax.set_xlabel("F_v")
    ax.set_ylabel("F_p")
    ax.set_title("Pareto front of the surfaces (discontinuous), cf. paper Fig. 9")
    ax.legend(fontsize=8)
    save_figure(fig, out / "fig9_pareto.png", dpi=130)


def figure5(refits: dict, out: Path) -> None:
    """Error vs RSM prediction at the nine CCD points (our fit of the tables' analysis columns)."""
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    for nm, mk in (("F_v", "o"), ("F_p", "s")):
        f = refits[nm]
        ax.plot(f.predicted, f.errors_percent, mk, mfc="none", label=nm)
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("RSM prediction")
    ax.set_ylabel("error, % ((RSM − analysis)/analysis)")
    ax.set_title("Error vs RSM prediction, cf. paper Fig. 5")
    ax.legend()
    save_figure(fig, out / "fig5_errors.png", dpi=130)


def dominance_text(paper: dict) -> str:
    """The paper's own analysis values: CCD points and re-evaluated A, B, C, checked for dominance."""
    pts = {f"CCD {i + 1}": (v, p) for i, (v, p) in enumerate(zip(paper["table3"]["F_v_analysis"],
                                                                   paper["table4"]["F_p_analysis"]))}
    pts.update({f"config. {k}": (c["F_v"], c["F_p"]) for k, c in paper["configurations"].items() if k != "A"})
    names = list(pts)
    F = np.array([pts[n] for n in names])
    rows = []
    for i, n in enumerate(names):
        by = [names[j] for j in range(len(F)) if j != i and np.all(F[j] <= F[i]) and np.any(F[j] < F[i])]
        rows.append([n, _f(F[i, 0]), _f(F[i, 1]), ", ".join(by) or "non-dominated"])
    return "\n".join(["## The paper's analysis values: who dominates whom", "",
                      md_table(["design", "F_v (analysis)", "F_p (analysis)", "dominated by"], rows), "",
                      "By the paper's own aeroelastic values, its final configuration C (0.773, 1.208) is "
                      "marginally dominated by CCD point 3 (0.65 R, 0.77 R: 0.7699, 1.2070), the design point "
                      "where the F_v surface errs most (−4.24 %); C's RSM promise (0.733) rests on that error.",
                      ""])


def sensitivity_text(rsm) -> str:
    """Ranges of each surface along each axis through the centre (Conclusion 2: outboard dominates)."""
    a = rsm.limits.alpha
    t = np.linspace(-a, a, 201)
    rows = []
    for nm in NAMES:
        s = rsm.surfaces[nm]
        r1 = np.ptp(s(np.column_stack([t, 0 * t])))
        r2 = np.ptp(s(np.column_stack([0 * t, t])))
        rows.append([nm, f"{r1:.4f}", f"{r2:.4f}", f"{r2 / r1:.1f}"])
    return "\n".join(["## Sensitivity (Conclusion 2)", "",
                      md_table(["surface", "range over x1 (x2 = 0)", "range over x2 (x1 = 0)", "ratio"], rows), "",
                      "Both objectives vary far more with the outboard station, as the paper concludes.", ""])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", type=int, default=401, help="grid points per variable (default 401)")
    ap.add_argument("--out", type=Path, default=ROOT / "results/flap_placement")
    ap.add_argument("--eps", type=int, default=25, help="ε-constraint points (default 25)")
    args = ap.parse_args(argv)
    if args.grid < 11:
        print(f"--grid: must be >= 11, got {args.grid}", file=sys.stderr)
        return 2
    paper = load_paper()
    lim = paper_limits(paper)
    X = central_composite(2, lim.alpha, n_centre=1)
    surfaces = {nm: QuadraticSurface.from_dict(paper["eq17"][nm]) for nm in NAMES}
    t0 = time.perf_counter()
    rsm = analyse_placement(surfaces, limits=lim, n_grid=args.grid)
    wall = time.perf_counter() - t0
    refits = {nm: fit_quadratic(X, paper[TABLE[nm]][f"{nm}_analysis"]) for nm in NAMES}
    fronts = epsilon_fronts(rsm, args.eps)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "rsm_report.md").write_text(report(paper, rsm, refits, X, lim, wall) + dominance_text(paper)
                                            + sensitivity_text(rsm)
                                            + eps_report(fronts))
    summary = {"source": "seed 001 Eq. 17 (surfaces as printed), Tables 2-4", "alpha": lim.alpha,
               "ccd": [{"x1": float(x[0]), "x2": float(x[1]),
                        "stations": [float(v) for v in lim.to_physical(x)],
                        **{nm: float(paper[TABLE[nm]][f"{nm}_analysis"][i]) for nm in NAMES}}
                       for i, x in enumerate(X)],
               "refit_of_tables": {nm: refits[nm].surface.as_dict() for nm in NAMES},
               **rsm.to_dict(),
               "epsilon_front": {"swept": fronts["swept"], "one_way_from_A": fronts["one_way_from_A"],
                                 "grid_best_F_v": [float(v) for v in fronts["grid_best"]]},
               "wall_time_s": wall}
    (args.out / "rsm_summary.json").write_text(json.dumps(summary, indent=1))
    figures(rsm, lim, X, args.out, fronts)
    figure5(refits, args.out)
    for label, c in rsm.configurations.items():
        print(f"{label}: x = ({c.x[0]:+.4f}, {c.x[1]:+.4f})  stations = ({c.stations[0]:.4f}, "
              f"{c.stations[1]:.4f}) R  F_v = {c.predicted['F_v']:.4f}  F_p = {c.predicted['F_p']:.4f}")
    print(f"wrote {args.out}/rsm_report.md, rsm_summary.json and five figures")
    return 0


if __name__ == "__main__":
    sys.exit(run_main(main))
