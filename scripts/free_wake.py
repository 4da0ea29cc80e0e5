"""Figures of the free-vortex wake of the Ch. 8 baseline (μ = 0.35, problems/ch8_baseline_fw.toml):
tip- and root-vortex trajectories of all blades at ψ = 0 (top and side views), and the induced-inflow
map λ_i(r, ψ) over the disk beside Drees's at the same thrust and shaft tilt.

Reads results/wake/ch8_fw_wake.npz written by scripts/bench_wake.py (run that first).
Usage: python scripts/free_wake.py [--results results]

``--sweep``: the baseline 4/rev hub loads over μ = 0.10–0.35 with Drees and with free-wake inflow
(the analogue of the seed's Figs. 7.10 / 8.16) on the Ch. 8 baseline rotor (problems/ch8_baseline.toml
and ch8_baseline_fw.toml), one trimmed (Drees) or wake-coupled (free wake) solve per point, resumable:
each point is one row of results/wake/mu_sweep.csv (:func:`periodic_ocp.studies.sweep.run_sweep`), a
re-run computes only the missing ones; then results/wake/mu_sweep.png; the outer and wake residual
histories of every free-wake point go to results/wake/mu_sweep_history/mu<μ>[_<low-speed file>].json.

Per-μ setting (:func:`sweep_problem`): the free-wake points below LOW_MU_THRESHOLD = 0.125 run
problems/ch8_baseline_fw_sweep_lowmu.toml (*: the sweep file plus far_smoothing = 3 from 0.5 rev of
age and a plain field update ω = 0.15), the others problems/ch8_baseline_fw_sweep.toml; every row
records its ``problem`` (the rows are fingerprinted by it: an edited file recomputes its rows).  One
cross-check row runs μ = 0.15 with the low-speed file, started (``warm_from``) from that μ's converged
sweep-setting coupling; the figure draws the * points as diamonds with that difference as error bar.

Measured (10° step, tip core 0.075 R, near wake and inflow sampling at 2.5°; coupling SWEEP_COUPLING),
4/rev hub loads [% Fz0 | % Mz0], Drees || free wake (outer iterations):

    mu   |  Fx    Fy    Fz  |  Mx     My    Mz  ||  Fx    Fy    Fz  |  Mx     My     Mz
    0.10 | 0.02  0.02  0.02 |  0.49  0.50  0.01 || 0.63  1.98  3.57 |  94.1  117.4  4.09  (73*)
    0.15 | 0.06  0.06  0.07 |  1.47  1.49  0.09 || 0.52  2.13 10.55 |  95.2  101.4  4.54  (19)
    0.20 | 0.12  0.11  0.14 |  3.00  3.06  0.23 || 0.62  1.67 15.46 |  88.1   83.2  9.31  (23)
    0.25 | 0.23  0.22  0.28 |  4.90  5.02  0.49 || 0.36  1.26 11.87 |  57.4   53.4  6.01  (13)
    0.30 | 0.44  0.41  0.49 |  6.82  6.98  0.78 || 0.58  1.04  9.76 |  45.7   43.2  5.54  (14)
    0.35 | 0.84  0.74  0.80 |  8.52  8.67  1.14 || 0.67  0.80 11.01 |  40.0   35.9  3.34  (12)
    0.15*| low-speed setting, warm from the row above (19 + 45 outer):  0.42  2.01  9.30 | 90.6  102.6  3.68
          vs the sweep setting [%]:                                   −18.1 −5.5 −11.8 | −4.8  +1.2 −19.0

The last line is the error bar of the μ = 0.10 point on the trend (what the low-speed setting changes
in the model, measured one step up; at μ = 0.10 itself the sweep setting has no converged answer to
compare).  Against it: My's low-speed rise (101 → 117 %, +16 %) stands beyond its ±1.2 %; Mx is flat
(95.2 → 94.1, inside ±4.8 %); Fz falls (10.6 → 3.6 %, beyond ±12 %); Fx (+21 % vs ±18) and Fy
(−7 % vs ±5.5) at the edge of their bars; Mz (−10 %) within its ±19 %.
Besides, the plain ω = 0.15 iteration stops on a small step, not at the fixed point: its 4/rev hub-load
change fell 6.2e-3 → 7.4e-4 over updates 40–73 (rate 0.94 per update), so the μ = 0.10 loads are an
estimated ~1 % (7.4e-4 · 0.94/0.06) from it.  At μ = 0.10 itself, 2 smoothing passes instead of 3
also converge (67 outer iterations) and move Fx −6.0, Fy 0.0, Fz +4.9, Mx +0.1, My +0.1, Mz −12.2 %
(the moments insensitive to the filter, the forces and Mz as sensitive as the bar says), but with 2
the μ = 0.15 cross-check does not converge (hub-load change 2.3e-3 after 120), so 3 is shipped; no
smoothing (plain ω = 0.15 only: 1.3e-2 after 120) or 3 passes from 1.0 rev (first relaxation 2.8e-3 R
per step after 300) do not converge at μ = 0.10.  The low-speed setting is not the one for every μ: from a
cold start its smoothed first relaxation stagnates at μ = 0.15 (7.3e-3 R per step after 300; the sweep
setting's converges in 72), it fails at μ = 0.20 (final relaxation 7.4e-4 R vs 5e-4 after 300 steps)
and moves the μ = 0.35 Fx by −8 % (last session).  With the sweep setting μ = 0.10 does not converge
(the plain wake relaxation of a trimmed wake stagnates at ~2e-2 R per step; the outer iteration, also
with a fixed ω = 0.3 for 40 updates, levels off at 0.5–1.5 % hub-load change).

Drees falls monotonically toward low speed; the free wake shows the seed's low-speed rise (Figs. 7.10 /
8.16: "due to the dominant effect of the rotor wake at the lower speeds") in My, Mx levelling off
below μ = 0.15.  μ = 0.15–0.35 are the last session's values (unchanged to the printed digits).  Full
sweep from scratch (13 points): 494 s wall, 438 s CPU, on a shared machine; the μ = 0.10 point 133–153 s.
A point's error row is kept on resume: delete it to recompute.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from periodic_ocp.rotor.hub_loads import HUB_COMPONENTS  # noqa: E402
from periodic_ocp.rotor.inflow import DreesInflow  # noqa: E402
from periodic_ocp.studies.report import save_figure  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def blades(arr, N):
    """Markers of blade m at ψ = 0: blade 0's at ψ = 2πm/N (the wake's periodicity)."""
    n = arr.shape[0]
    return [arr[(m * n // N) % n] for m in range(N)]


SWEEP_PROBLEMS = {"drees": "problems/ch8_baseline.toml", "free_wake": "problems/ch8_baseline_fw_sweep.toml"}
#: the coupling of every free-wake point (assumptions, see periodic_ocp/rotor/wake/release.py and
#: coupling.relax_anderson): the far-wake vortices released by the soft peak rule of band 0.02 (the
#: hard arg-max made the mu <= 0.20 iterations cycle), the final wake relaxation Anderson-accelerated
#: (the plain one stagnated at 1e-3 R per step at mu = 0.15).  The same for every mu (the low-speed
#: file below changes the old wake's smoothing and the field update, and its effect is measured).
SWEEP_COUPLING = dict(release_band=0.02, wake_anderson=5)
#: the free-wake points below LOW_MU_THRESHOLD use this file (smoothed old wake, plain ω = 0.15 field
#: update): with the sweep's own setting μ = 0.10 does not converge, and this one is not used above the
#: threshold (it fails at μ = 0.20 and moves the μ = 0.35 loads; see the file's header).
LOW_MU_PROBLEM = "problems/ch8_baseline_fw_sweep_lowmu.toml"
#: assumption: between the sweep's 0.10 (does not converge with the sweep's setting) and 0.15 (does).
LOW_MU_THRESHOLD = 0.125


def sweep_problem(inflow: str, mu: float, threshold: float = LOW_MU_THRESHOLD, low_mu_problem: str = LOW_MU_PROBLEM) -> str:
    """The problem file of one sweep point: SWEEP_PROBLEMS[inflow], or ``low_mu_problem`` for a free-wake
    point with μ < ``threshold``.  Bad input: a ValueError naming it."""
    if inflow not in SWEEP_PROBLEMS:
        raise ValueError(f"inflow: {inflow!r} is not one of {sorted(SWEEP_PROBLEMS)}")
    if not (isinstance(threshold, (int, float)) and 0.0 <= threshold < 1.0):
        raise ValueError(f"low-mu threshold: must be a number in [0, 1), got {threshold!r}")
    if not 0.0 <= mu < 1.0:
        raise ValueError(f"mu: must be in [0, 1), got {mu!r}")
    if inflow != "free_wake" or mu >= threshold:
        return SWEEP_PROBLEMS[inflow]
    if not (ROOT / low_mu_problem).is_file():
        raise ValueError(f"low-mu problem: no such file {ROOT / low_mu_problem}")
    return low_mu_problem


def sweep_points(mus, threshold: float = LOW_MU_THRESHOLD, low_mu_problem: str = LOW_MU_PROBLEM) -> list[dict]:
    """The sweep's points: every μ with each inflow (its problem file by :func:`sweep_problem`), and, when a
    μ uses the low-speed file, one cross-check point: the smallest swept μ ≥ ``threshold`` again with that
    file, started from that μ's converged sweep-setting coupling (``warm_from``; the difference between the
    two settings there is the error bar of the low-speed points)."""
    pts = [dict(inflow=k, problem=sweep_problem(k, float(m), threshold, low_mu_problem), mu=float(m),
                release_band=SWEEP_COUPLING["release_band"] if k == "free_wake" else 0.0, warm_from="")
           for k in SWEEP_PROBLEMS for m in mus]
    above = sorted(float(m) for m in mus if float(m) >= threshold)
    if above and any(p["problem"] == low_mu_problem for p in pts):
        pts.append(dict(inflow="free_wake", problem=low_mu_problem, mu=above[0],
                        release_band=SWEEP_COUPLING["release_band"], warm_from=SWEEP_PROBLEMS["free_wake"]))
    return pts


def sweep_point(point: dict) -> dict:
    """One μ point of the sweep: the baseline's 4/rev hub loads [% Fz0 / % Mz0] (and the coupling's
    outer iterations with the free wake).  ``warm_from`` (a problem file, or empty): first the coupling
    of that file at the same μ, then this file's coupling started from its trimmed solution, inflow
    field and wake (the low-speed cross-check: from a cold start its first wake relaxation, smoothed,
    stagnates at μ = 0.15 — 7.3e-3 R per step after 300 — where the sweep setting's converges in 72)."""
    import json
    import time

    from periodic_ocp.config import load_problem
    from periodic_ocp.core.solver import SolveError
    from periodic_ocp.rotor.wake.coupling import couple_free_wake
    from periodic_ocp.studies.rotor import build_rotor, read_problem

    t0 = time.perf_counter()
    mu = float(point["mu"])
    cr = build_rotor(read_problem(load_problem(ROOT / point["problem"])), mu)
    if cr.inflow.name != "free_wake":
        res = cr.solve_trim()
        return {**{f"{k}_pct": v for k, v in res.hub_np_percent().items()}, "wall_time_s": time.perf_counter() - t0}

    def couple(rotor, **start):
        return couple_free_wake(rotor, log=lambda m: print("   ", m.strip()), **rotor.inflow.coupling, **start,
                                release_band=float(point["release_band"]), wake_anderson=SWEEP_COUPLING["wake_anderson"])

    hist = ROOT / "results" / "wake" / "mu_sweep_history"
    hist.mkdir(parents=True, exist_ok=True)
    # one file per point: the low-speed cross-check shares its μ with a sweep-setting point
    tag = "" if point["problem"] == SWEEP_PROBLEMS["free_wake"] else "_" + Path(point["problem"]).stem
    name = f"mu{mu:.2f}{tag}.json"
    out, start = {}, {}
    try:
        if point.get("warm_from"):
            cr0 = build_rotor(read_problem(load_problem(ROOT / point["warm_from"])), mu)
            c0 = couple(cr0)
            cr.set_inflow_field(np.array(cr0.inflow.data))
            start = dict(initial=c0.result, initial_wake=c0.wake)
            out["warm_outer_iterations"] = c0.outer_iterations
        c = couple(cr, **start)
    except SolveError as exc:   # the residual histories of a failed point, beside its error row
        rec = dict(error=str(exc))
        if getattr(exc, "coupling", None) is not None:
            rec["outer"] = exc.coupling.history
            rec["wake_geometry_change"] = [h[0] for h in exc.coupling.wake.history]
        if getattr(exc, "solution", None) is not None:
            rec["wake_geometry_change"] = [h[0] for h in exc.solution.history]
        (hist / name).write_text(json.dumps(rec, indent=1, default=float))
        raise
    (hist / name).write_text(json.dumps(dict(outer=c.history), indent=1, default=float))
    out["outer_iterations"] = c.outer_iterations
    out.update({f"{k}_pct": v for k, v in c.result.hub_np_percent().items()})
    out["wall_time_s"] = time.perf_counter() - t0
    return out


def trend_rows(rows, inflow: str, threshold: float = LOW_MU_THRESHOLD) -> list[dict]:
    """The rows of one inflow's trend in μ order: each μ's row from its own problem file
    (:func:`sweep_problem`), i.e. without the cross-check point."""
    rr = [r for r in rows if r["inflow"] == inflow and r["problem"] == sweep_problem(inflow, float(r["mu"]), threshold)]
    return sorted(rr, key=lambda r: float(r["mu"]))


def setting_difference(rows, threshold: float = LOW_MU_THRESHOLD) -> tuple[float, dict] | None:
    """(μ, {component: (low-speed − sweep setting) / sweep setting [%]}) of the cross-check point, or None
    when it or its sweep-setting twin is missing or failed."""
    low = [r for r in rows if r["problem"] == LOW_MU_PROBLEM and float(r["mu"]) >= threshold and not r.get("error")]
    for r in low:
        ref = [q for q in trend_rows(rows, "free_wake", threshold) if float(q["mu"]) == float(r["mu"]) and not q.get("error")]
        if ref:
            return float(r["mu"]), {c: 100.0 * (float(r[f"{c}_pct"]) / float(ref[0][f"{c}_pct"]) - 1.0) for c in HUB_COMPONENTS}
    return None


def print_table(rows, threshold: float = LOW_MU_THRESHOLD) -> None:
    """The 4/rev hub loads per μ, Drees beside the free wake (its outer iterations; * the low-speed
    setting), then the two settings' difference at the cross-check μ."""
    by = {(inflow, round(float(r["mu"]), 3)): r for inflow in ("drees", "free_wake") for r in trend_rows(rows, inflow, threshold)}
    print("mu    | " + " ".join(f"{c:>6}" for c in HUB_COMPONENTS) + " | Drees [% Fz0, % Mz0]  || free wake, outer it. "
          "(* low-speed setting)")
    for mu in sorted({k[1] for k in by}):
        cells = []
        for inflow in ("drees", "free_wake"):
            r = by.get((inflow, mu))
            if r is None or r.get("error"):
                cells.append("error: " + str(r.get("error"))[:60] if r else "missing")
            else:
                it = f" ({int(float(r['outer_iterations']))})" if r.get("outer_iterations") not in (None, "") else ""
                star = "*" if r["problem"] == LOW_MU_PROBLEM else ""
                cells.append(" ".join(f"{float(r[c + '_pct']):6.2f}" for c in HUB_COMPONENTS) + it + star)
        print(f"{mu:.2f}  | {cells[0]} || {cells[1]}")
    d = setting_difference(rows, threshold)
    if d is not None:
        print(f"low-speed setting vs the sweep's at mu = {d[0]:.2f} [%]: "
              + " ".join(f"{c} {v:+.1f}" for c, v in d[1].items()) + "  (the error bar of the * points)")
    else:
        print("no low-speed cross-check (its point is missing or failed)")


def sweep(results: Path, mus, threshold: float = LOW_MU_THRESHOLD) -> None:
    import contextlib

    from periodic_ocp.studies.sweep import run_sweep

    out = results / "wake"
    points = sweep_points(mus, threshold)
    with contextlib.chdir(ROOT):   # the rows' fingerprints read the (ROOT-relative) problem files
        rows = run_sweep(points, sweep_point, out / "mu_sweep.csv")
    print_table(rows, threshold)
    ok = [r for r in rows if not r.get("error")]
    if not ok:
        print("no finished points to plot")
        return
    diff = setting_difference(rows, threshold)
    fig, ax = plt.subplots(2, 3, figsize=(12, 6.5), sharex=True)
    for a_, c in zip(ax.ravel(), HUB_COMPONENTS):
        for inflow, style in (("drees", "s--"), ("free_wake", "o-")):
            rr = trend_rows(ok, inflow, threshold)
            a_.plot([float(r["mu"]) for r in rr], [float(r[f"{c}_pct"]) for r in rr], style, label=inflow)
        low = [r for r in trend_rows(ok, "free_wake", threshold) if r["problem"] == LOW_MU_PROBLEM]
        if low:   # the low-speed setting's points, error bar = the settings' difference at the cross-check μ
            y = np.array([float(r[f"{c}_pct"]) for r in low])
            err = np.abs(y * diff[1][c] / 100.0) if diff else None
            a_.errorbar([float(r["mu"]) for r in low], y, yerr=err, fmt="D", color="tab:red", ms=6, capsize=3,
                        label="free wake, low-speed setting" + (f" (bar: setting change at μ = {diff[0]:.2f})" if diff else ""))
        a_.set(title=f"4/rev {c}", xlabel="μ", ylabel="% Fz0" if c.startswith("F") else "% Mz0")
    failed = sorted(float(r["mu"]) for r in trend_rows(rows, "free_wake", threshold) if r.get("error"))
    for a_ in ax.ravel():
        for m in failed:        # a free-wake point without a converged coupling: no number, a marker
            a_.axvline(m, color="gray", ls=":", lw=0.8)
    if failed:
        ax[1, 0].plot([], [], color="gray", ls=":", label="free wake not converged")   # (the legend's entry)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    fig.legend(*ax[1, 0].get_legend_handles_labels(), loc="lower center", ncol=4, fontsize=8, frameon=False)
    save_figure(fig, out / "mu_sweep.png", dpi=130, tight=False)
    print(f"wrote {out / 'mu_sweep.csv'} and {out / 'mu_sweep.png'}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", type=Path, default=ROOT / "results")
    ap.add_argument("--sweep", action="store_true", help="mu = 0.10-0.35 baseline 4/rev loads, Drees and free wake")
    ap.add_argument("--mu", type=float, nargs="+", default=[0.10, 0.15, 0.20, 0.25, 0.30, 0.35],
                    help="advance ratios of --sweep")
    ap.add_argument("--low-mu-threshold", type=float, default=LOW_MU_THRESHOLD,
                    help=f"free-wake points of --sweep below this mu use {LOW_MU_PROBLEM}")
    a = ap.parse_args(argv)
    if a.sweep:
        try:
            sweep_points(a.mu, a.low_mu_threshold)
        except ValueError as exc:    # bad mu / threshold / missing file: one line naming it, exit 2
            ap.error(str(exc))
        return sweep(a.results, a.mu, a.low_mu_threshold)
    d = np.load(a.results / "wake" / "ch8_fw_wake.npz")
    N, mu, alpha_s = int(d["n_blades"]), float(d["mu"]), float(d["alpha_s"])
    out = a.results / "wake"
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.8))
    t = np.linspace(0, 2 * np.pi, 200)
    ax[0].plot(np.cos(t), np.sin(t), "k:", lw=0.8)
    for m, tip in enumerate(blades(d["tip"], N)):
        ax[0].plot(tip[:, 0], tip[:, 1], lw=1.0, label=f"tip vortex, blade {m}")
        ax[1].plot(tip[:, 0], tip[:, 2], lw=1.0)
    if d["root"].size:
        for root in blades(d["root"], N):
            ax[0].plot(root[:, 0], root[:, 1], "--", lw=0.6, color="gray")
            ax[1].plot(root[:, 0], root[:, 2], "--", lw=0.6, color="gray")
    for m in range(N):
        p = 2 * np.pi * m / N
        ax[0].plot([0, np.cos(p)], [0, np.sin(p)], "k-", lw=2)
    ax[0].set(xlabel="x/R (aft)", ylabel="y/R (advancing side)", title=f"Top view at ψ = 0, μ = {mu:.2f}", aspect="equal")
    ax[0].legend(fontsize=7, loc="upper left")
    ax[1].plot([-1, 1], [0, 0], "k-", lw=2)
    ax[1].set(xlabel="x/R (aft)", ylabel="z/R (up the shaft)", title="Side view (root vortices dashed)")
    save_figure(fig, out / "ch8_fw_geometry.png", dpi=130)
    # inflow maps over the disk
    x, psi, lam = d["stations"], d["psi"], d["inflow"]
    P = np.append(psi, 2 * np.pi)
    L = np.concatenate([lam, lam[:, :1]], axis=1)
    drees = DreesInflow().local_inflow(d["drees_z"], x[:, None], P[None, :], mu, alpha_s) - mu * np.sin(alpha_s)
    vmin, vmax = min(L.min(), drees.min()), max(L.max(), drees.max())
    fig, ax = plt.subplots(1, 2, figsize=(11, 5), subplot_kw=dict(projection="polar"))
    for axi, field, title in ((ax[0], L, "free wake λ_i(r, ψ)"), (ax[1], drees, "Drees λ_i(r, ψ)")):
        m = axi.pcolormesh(P, x, field, shading="gouraud", vmin=vmin, vmax=vmax, cmap="RdBu_r")
        axi.set_title(title)
        axi.set_theta_zero_location("S")   # ψ = 0 over the tail (aft, drawn down), counter-clockwise
    fig.colorbar(m, ax=ax, shrink=0.8, label="induced inflow λ_i (positive down)")
    save_figure(fig, out / "ch8_fw_inflow_map.png", dpi=130, tight=False)
    print(f"wrote {out / 'ch8_fw_geometry.png'} and {out / 'ch8_fw_inflow_map.png'}")


if __name__ == "__main__":
    import sys as _sys

    from periodic_ocp.core.interrupt import run_main

    _sys.exit(run_main(main))  # Ctrl-C / SIGTERM: one line, exit 130 / 143
