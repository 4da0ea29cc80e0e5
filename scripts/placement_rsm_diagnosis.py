"""Why the quadratic surfaces miss the nine CCD points on the true flap rotor (placement issue, ±5 %).

Evaluates the nine-point CCD and a full n×n grid of true points inside the move limits through the
study pipeline (resumable records in OUT/cases, shared with ``periodic-ocp run``), then reports per
controller (OCP, the paper's T-matrix) and per response (F_v, F_p): the CCD quadratic's errors per
point; the grid's quadratic, cubic and quartic (R², adjusted R², leave-one-out); the grid
quadratic's errors at the CCD's factorial points; the points whose answer is at a limit (|δ| or
voltage); each F_v error restated in % of the point's uncontrolled J_v (module
periodic_ocp.studies.placement_diagnosis).  Writes OUT/diagnosis.json and OUT/diagnosis.md.

    OMP_NUM_THREADS=1 python scripts/placement_rsm_diagnosis.py [--problem P] [--out DIR]
        [--grid 5 | --grid 0 (CCD only)] [--workers 2] [--set control.delta_limit_deg=20]

Measured with the shipped beta = 6.86e-4 (the reduction rule; --grid 5, --workers 2):

* No answer at a limit (0 of 25 grid points).  The CCD quadratic misses F_v by 4.20 % and F_p by 5.43 %
  (OCP; T-matrix 4.20 / 5.45 %).  On the 5x5 grid even the best quadratic misses F_p by 6.32 %
  (F_v 3.63 %), a cubic fits F_p within 0.75 % (R^2 0.9992; F_v 0.58 %): F_p's miss is the surface's
  cubic content along x2, not noise; F_J is quadratic to 0.93 %.

Measured with the former authority-rule beta = 5e-5 (problems/flap_placement.toml otherwise as shipped:
4F/4L/2T, 24x3, linear actuator, mu = 0.30, the unconstrained Eq. 9 controller, delta_bound = false;
the shipped beta is now the reduction rule's 6.86e-4, see that file's header):

* No answer reaches the 4 deg authority (0 of 9 CCD, 0 of 25 grid points; CCD peaks 1.10-3.30 deg).
* The CCD quadratic misses F_v by up to 11.13 % (at (+1, +1)) and F_p by up to 5.47 % (at (0, +1.414))
  (OCP; the T-matrix 11.15 % / 5.49 %).  F_v spans 0.54-2.46 over the nine points (the paper's
  0.56-1.12, Table 3).
* Both surfaces are smooth but not quadratic over the move limits: on the 5x5 grid a quartic
  reproduces F_v within 4.27 % (R^2 0.9996) and F_p within 1.49 % (R^2 0.9995), F_J within 0.85 %
  (LOO 3.1 %); the grid's own quadratic misses F_v by 66.9 % and F_p by 7.34 %.  So with no active
  bound the CCD quadratic's miss is the surfaces' cubic/quartic content, not a kink or noise.
* Nor the collocation grid: with 36 instead of 24 elements the same nine points give 11.16 % (F_v)
  and 5.49 % (F_p) (--set grid.n_elements=36).
* Eq. 7's max(., 0) is not the cause for F_p: the CCD points' P_t is the exact Eq. 7 of the OCP
  answer (4096 samples); the OCP's objective holds no P_t, so the NLP's smooth max never enters F_p
  there (it is only the epsilon-front's budget constraint, re-checked with the exact Eq. 7).  The
  smooth max over-estimates P_t by 0.46-2.30 % at the nine points; fitted instead, F_p misses by 5.70 %.

Measured earlier with the former |delta| <= 4 deg bound (delta_bound = true, beta = 1e-6):

* The CCD quadratic misses F_v by up to 24.5 % (std 14.6 %) and F_p by 10.1 % (OCP); 7 of the 9
  OCP answers (20 of 25 on the 5x5 grid) have a flap at |delta| = 4 deg.
* The 5x5 grid (step 0.707 = 0.03 R) does not rescue the quadratic: on 25 true points R^2 0.705,
  max |error| 143 %, max |LOO| 272 % (F_v; F_p: 0.893, 22 %, 29 %); a quartic, R^2 0.983 but LOO
  273 % (F_v) / R^2 0.995, error 3.1 %, LOO 13 % (F_p).  The grid's quadratic misses the CCD's four
  factorial points by 69 % (F_v).  F_v spans 0.65-7.83 on the grid (corner x = (+1.414, -1.414)).
* The smooth free-station model (stations fixed, chained warm starts) along x1 = 0.65 R, x2 =
  0.77...0.89 R by 0.01 reproduces the FE model at the grid points (0.80: 0.9444 vs 0.9443) and
  shows the kink: F_v 0.944, 0.946, 1.001, 1.000, 0.866 at 0.80-0.84 R where the outboard flap's
  |delta| leaves the 4 deg bound (peak 3.998 -> 3.284 deg between 0.82 and 0.83 R): the initial
  layout sits on an active-set change.  So the surface is piecewise smooth in the model, not noise.
* Cause, measured: with the deflection bound lifted (--set control.delta_limit_deg=20: no point
  at a limit, peaks 2.8-6.5 deg) the same nine-point quadratic reproduces F_v within 2.00 % (std
  1.33 %; paper 2.44 %) and F_p within 5.75 % (std 3.31 %; paper 2.18 %), the T-matrix's F_v within
  2.05 % — with an even smaller controlled residual (J_v/J_v0 0.0072-0.0083 against 0.0072-0.0206),
  so the small denominator is not the cause: the active |delta| <= 4 deg bound is (J_v*(x) has
  kinks where a flap's bound switches).  In J_v0 terms the F_v errors are <= 0.26 % of the
  uncontrolled vibration (bounded) and <= 0.015 % (unbounded).
* The paper's controller (T-matrix, Eq. 9-12, scaled into the limits) is rougher, not smoother:
  up to 352 % (F_v) at the bound, 2.05 % without it.  F_J (Eq. 9 value, the OCP's objective) is
  smoother than F_v (13.4 %) but still misses: the beta = 1e-6 input penalty is 44-75 % of J_v.
"""
from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from periodic_ocp.core.response_surface import central_composite  # noqa: E402
from periodic_ocp.studies.flap_placement import PlacementPoints  # noqa: E402
from periodic_ocp.studies.output import json_default  # noqa: E402
from periodic_ocp.studies.placement_diagnosis import (absolute_errors, active_limits, fit_polynomial,  # noqa: E402
                                                     full_grid, prediction_errors_percent)
from periodic_ocp.studies.problem import RotorProblem  # noqa: E402


def _value(text: str):
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def diagnose(pts: PlacementPoints, limits, n_grid: int, delta_limit, u_limits, objective=None) -> dict:
    """``objective(record)``: J of Eq. 9 of a record (F_J = J/J(initial), the OCP's optimal value)."""
    X = central_composite(limits.k, limits.alpha, 1)
    recs_X = pts.batch([limits.to_physical(x) for x in X])
    if not n_grid:   # the nine points only
        G, recs_G = X, recs_X
    else:
        G = full_grid(limits, n_grid)
        recs_G = pts.batch([limits.to_physical(x) for x in G])
    fact = np.all(np.isclose(np.abs(X), 1.0), axis=1)   # the factorial points: not on the grid
    out = {"design": X.tolist(), "grid": G.tolist(), "factorial": fact.tolist(), "grid_size": n_grid}
    for m in ("ocp", "tmatrix"):
        d = {}
        ref = recs_X[0][m]
        resp = [("F_v", lambda r: r.Jv), ("F_p", lambda r: r.flap_power)]
        if objective is not None:
            resp.append(("F_J", objective))
        for name, get in resp:
            FX = np.array([get(g[m]) for g in recs_X]) / get(ref)
            FG = np.array([get(g[m]) for g in recs_G]) / get(ref)
            ccd = fit_polynomial(X, FX, 2)
            row = dict(ccd_values=FX.tolist(), grid_values=FG.tolist(), ccd_quadratic=ccd,
                       grid_fits={str(p): fit_polynomial(G, FG, p) for p in ((2, 3, 4) if n_grid else (2,))})
            row["grid_quadratic_at_factorial_percent"] = [
                e for e, f in zip(prediction_errors_percent(row["grid_fits"]["2"], X, FX), fact) if f]
            row["ccd_quadratic_on_grid_percent"] = prediction_errors_percent(ccd, G, FG)
            if name == "F_v":
                row["ccd_errors_percent_of_uncontrolled"] = absolute_errors(
                    ccd["errors_percent"], FX, ref.Jv, [g[m].Jv_baseline for g in recs_X])
                row["controlled_fraction"] = [g[m].Jv / g[m].Jv_baseline for g in recs_X]
            d[name] = row
        peaks = [[f["delta_peak_deg"] for f in g[m].flaps] for g in recs_X]
        volts = [[[v["min_V"], v["max_V"]] for v in g[m].voltage] for g in recs_X] if recs_X[0][m].voltage else None
        d["active_limits"] = active_limits(peaks, delta_limit if volts is None else None, volts, u_limits)
        d["delta_peak_deg"] = peaks
        peaks_G = [[f["delta_peak_deg"] for f in g[m].flaps] for g in recs_G]
        volts_G = [[[v["min_V"], v["max_V"]] for v in g[m].voltage] for g in recs_G] if recs_G[0][m].voltage else None
        d["grid_active_limits"] = active_limits(peaks_G, delta_limit if volts_G is None else None, volts_G, u_limits)
        out[m] = d
    return out


def markdown(d: dict) -> str:
    L = ["# Why the quadratic misses: per-point errors (%)", ""]
    for m in ("ocp", "tmatrix"):
        v = d[m]
        L += [f"## {m}", "", "| x1 | x2 | F_v | err F_v | LOO-free? | err in % of J_v0 | F_p | err F_p | at limit |",
              "|---|---|---|---|---|---|---|---|---|"]
        fv, fp = v["F_v"], v["F_p"]
        for i, x in enumerate(d["design"]):
            L.append(f"| {x[0]:+.3f} | {x[1]:+.3f} | {fv['ccd_values'][i]:.4f} | {fv['ccd_quadratic']['errors_percent'][i]:+.2f} "
                     f"| {fv['ccd_quadratic']['loo_errors_percent'][i]:+.1f} | {fv['ccd_errors_percent_of_uncontrolled'][i]:+.4f} "
                     f"| {fp['ccd_values'][i]:.4f} | {fp['ccd_quadratic']['errors_percent'][i]:+.2f} "
                     f"| {' '.join(v['active_limits'][i]) or '-'} |")
        L += ["", "| response | fit | points | R² | R²adj | max abs err % | max abs LOO % |", "|---|---|---|---|---|---|---|"]
        for nm in [k for k in ("F_v", "F_p", "F_J") if k in v]:
            r = v[nm]
            fits = [("CCD quadratic", r["ccd_quadratic"])] + [(f"grid deg {p}", r["grid_fits"][p]) for p in ("2", "3", "4")
                                                               if p in r["grid_fits"] and d["grid_size"]]
            for lab, f in fits:
                L.append(f"| {nm} | {lab} | {f['n_points']} | {f['r2']:.4f} | {f['r2_adj']:.4f} | "
                         f"{f['max_abs_error_percent']:.2f} | {f['max_abs_loo_error_percent']:.2f} |")
            if d["grid_size"]:
                L.append(f"| {nm} | grid quadratic at the 4 factorial points | | | | "
                         f"{max(abs(e) for e in r['grid_quadratic_at_factorial_percent']):.2f} | |")
                L.append(f"| {nm} | CCD quadratic on the grid | {len(d['grid'])} | | | "
                         f"{max(abs(e) for e in r['ccd_quadratic_on_grid_percent']):.2f} | |")
        n_act = sum(bool(a) for a in v["grid_active_limits"])
        L += ["", f"grid points with an answer at a limit: {n_act} of {len(v['grid_active_limits'])}", ""]
    return "\n".join(L) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", type=Path, default=ROOT / "problems" / "flap_placement.toml")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "flap_placement")
    ap.add_argument("--grid", type=int, default=5)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    a = ap.parse_args(argv)
    if a.workers < 1 or (a.grid and a.grid < 3):
        ap.error("--workers must be >= 1 and --grid >= 3 (or 0: the nine CCD points only)")
    over = {}
    for s in a.set:
        if "=" not in s:
            ap.error(f"--set {s!r}: KEY=VALUE expected")
        k, v = s.split("=", 1)
        over[k] = _value(v)
    rp = RotorProblem.load(a.problem, over or None)
    cfg = rp.config
    a.out.mkdir(parents=True, exist_ok=True)
    pool = ProcessPoolExecutor(a.workers) if a.workers > 1 else None
    try:
        pts = PlacementPoints(rp, a.out, pool, lambda m: print(m, flush=True))
        u_lim = None
        if cfg["actuator"] is not None:
            from periodic_ocp.actuators.data import load_actuator_data

            ad = load_actuator_data(cfg["actuator"]["data"])
            u_lim = (ad.u_min, ad.u_max)
        obj = None
        if cfg["study"]["actuator"] == "linear":
            from periodic_ocp.studies.flap_placement import _objective

            obj = lambda rec: _objective(cfg, rec)  # noqa: E731
        d = diagnose(pts, cfg["placement"].limits, a.grid, cfg["control"]["delta_limit_deg"], u_lim, obj)
    finally:
        if pool is not None:
            pool.shutdown(cancel_futures=True)
    d.update(problem=str(a.problem), overrides=over, actuator=cfg["study"]["actuator"])
    (a.out / "diagnosis.json").write_text(json.dumps(d, indent=1, default=json_default) + "\n")
    (a.out / "diagnosis.md").write_text(markdown(d))
    print(markdown(d))
    return 0


if __name__ == "__main__":
    from periodic_ocp.core.interrupt import run_main

    sys.exit(run_main(main))
