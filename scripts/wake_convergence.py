"""Discretisation convergence of the coupled free-wake Ch. 8 baseline (issue 11; μ = 0.35,
problems/ch8_baseline_fw.toml): the 4/rev hub loads with the azimuthal step halved, the wake length
doubled, a three-level step sequence (15°, 10°, 5°, with its observed order) and the inflow field's
harmonics doubled, each a full wake ↔ trim coupling warm started from the shipped case's solution but
with its wake relaxed from the prescribed (rigid) start — so the change is the discretisation's, not
the relaxation's path.  Target (issue 11): halving the step and doubling the length each change the
4/rev hub loads < 5 %.

Usage: python scripts/wake_convergence.py [--problem problems/ch8_baseline_fw.toml] [--mu 0.35]
       [--variants step length coarse harmonics] [--out results]
Writes results/wake/convergence_mu<μ>.md and .json.

Measured (μ = 0.35; "fixed Γ": the wake relaxed for the circulation of the coupled solution and one
frozen-wake trim solve, the loads' force / moment vector change):

* relaxation converged? yes: 600 more relaxations of the shipped wake move the loads 0.016 / 0.009 %
  (first revolution of age 2e-4 R, second 6e-3 R).
* length (2 vs 4 rev from one start): the tip vortices differ 1e-4–4.5e-3 R over the first revolution
  of age, 0.01–0.08 R over the second, the loads 0.04 %; but both differed 10.7 / 13.5 % from the
  coupled wake — the warm-started relaxation kept the rigid root vortex of its first start (fixed in
  FreeWake.relax; after it, cold vs coupled 0.06 / 0.03 %).  The old 10.6 % length change was that.
* sampling: the 5° wake's inflow taken at 36 instead of 72 azimuths: 3.0 / 2.1 % of the 7.3 / 5.6 %
  fixed-Γ step change; 12 field harmonics did not converge the outer iteration in 15 (inflow change
  1.2).  Both runs use the problem's collocation grid.
* decomposition of the fixed-Γ step change: the 5° geometry induced with the 10° discretisation is
  0.6 % from the 10° wake — the geometry is converged, the induction is not.  Without the near wake's
  shed filaments it falls to 5.8 / 3.2 % (their sum grows like log(1/Δψ) until x Δψ < the core);
  near_wake_step_deg = 2.5: 7.0 / 4.1 %; with inflow_substeps = 4 too: 6.0 / 3.6 %; a 0.1 R tip core
  alone 6.7 / 5.9 %; a 60° near wake 11 / 6.5 %; far-wake strengths at the segment mid-release 8.6 / 6.1.
* coupled, before (core 0.05, no near-wake step or substeps): 15°: 14.4 / 8.2 %, 5°: 10.8 / 6.8 %,
  length 4 rev 0.11 / 0.07 %.  After (the shipped file: core 0.075 R, near wake and inflow sampling at
  2.5°; 11 outer iterations, 36 s CPU): length 4 rev 0.05 / 0.06 %; step 5° (near wake and sampling
  held) 6.18 / 3.18 %; near-wake step 1.25° 0.74 / 0.62 %; inflow sampling 1.25° 0.15 / 0.08 %;
  step 15° 11.6 / 5.9 %: change ratio 1.88 / 1.86, observed order 2.25 / 2.22 (second order, as the
  trapezoidal transport and straight segments are).  Forces still miss 5 % at 10°; with order 2.25 a
  7.5° step should pass, and does: 7.5° with the near wake and sampling at 1.25° (72 s CPU) → 3.75°:
  3.95 / 1.95 % (Fx 4.57, Fy 3.76, Fz 3.95, Mx 2.41, My 1.14, Mz 4.40 %) — the shipped setting now.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import scipy.optimize

import periodic_ocp as po
from periodic_ocp.core.solver import SolveError
from periodic_ocp.rotor.hub_loads import HUB_COMPONENTS
from periodic_ocp.rotor.wake.coupling import couple_free_wake
from periodic_ocp.studies.rotor import build_rotor

ROOT = Path(__file__).resolve().parents[1]
KEY = "inflow.free_wake."


def hub_change(a, b) -> dict:
    """Relative change of each 4/rev hub-load phasor (b against a) and of the force / moment vectors."""
    A, B = np.asarray(a, float), np.asarray(b, float)
    per = {k: float(np.linalg.norm(B[i] - A[i]) / np.linalg.norm(A[i])) for i, k in enumerate(HUB_COMPONENTS)}
    per["forces"] = float(np.linalg.norm(B[:3] - A[:3]) / np.linalg.norm(A[:3]))
    per["moments"] = float(np.linalg.norm(B[3:] - A[3:]) / np.linalg.norm(A[3:]))
    return per


def observed_order(h, loads) -> dict:
    """Observed order p of L(h) = L* + C h^p from three steps h0 > h1 > h2 (not necessarily in a
    constant ratio): |L0 − L1| / |L1 − L2| = (h0^p − h1^p) / (h1^p − h2^p), solved for p, for the
    force and the moment vectors; None when the changes do not shrink."""
    out = {}
    for name, sl in (("forces", slice(0, 3)), ("moments", slice(3, 6))):
        L = [np.asarray(x, float)[sl] for x in loads]
        r = np.linalg.norm(L[0] - L[1]) / max(np.linalg.norm(L[1] - L[2]), 1e-300)
        f = lambda p: (h[0] ** p - h[1] ** p) / (h[1] ** p - h[2] ** p) - r  # noqa: E731
        lo = 1e-3
        out[name] = float(scipy.optimize.brentq(f, lo, 20.0)) if f(lo) < 0 < f(20.0) else None
        out[f"{name}_ratio"] = float(r)
    return out


def coupled(cr, initial=None):
    t0, c0 = time.perf_counter(), time.process_time()
    c = couple_free_wake(cr, initial=initial, **cr.inflow.coupling)
    return c, dict(outer_iterations=c.outer_iterations, wake_iterations=[h["wake_iterations"] for h in c.history],
                   wall_s=time.perf_counter() - t0, cpu_s=time.process_time() - c0,
                   hub_np=np.asarray(c.result.hub_np).tolist(), hub_4p_percent=c.result.hub_np_percent())


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", default="problems/ch8_baseline_fw.toml")
    ap.add_argument("--mu", type=float, default=None, help="advance ratio (default: the problem's)")
    ap.add_argument("--variants", nargs="+", default=["step", "length", "coarse", "harmonics"],
                    choices=["step", "step_all", "near", "sampling", "length", "coarse", "harmonics"])
    ap.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE",
                    help="[inflow.free_wake] overrides of the base case, e.g. step_deg=7.5 inflow_substeps=6")
    ap.add_argument("--out", type=Path, default=ROOT / "results")
    a = ap.parse_args(argv)
    sets = {}
    for item in a.set:
        k, _, v = item.partition("=")
        sets[KEY + k] = int(v) if v.isdigit() else float(v)
    prob = po.load(ROOT / a.problem, sets or None)
    cfg = prob.config
    mu = float(a.mu if a.mu is not None else next(iter(cfg["cases"].values()))["mu"])
    cr = build_rotor(cfg, mu)
    s0 = cr.inflow.settings
    H0 = cr.inflow.H
    print(f"shipped: step {s0.step_deg:g} deg, length {s0.length_revs:g} rev, {H0} harmonics, mu = {mu}")
    base, rec = coupled(cr)
    rows = {"shipped": dict(label=f"shipped ({s0.step_deg:g}°, {s0.length_revs:g} rev, H = {H0})", **rec)}
    print(rows["shipped"])
    # the step halved with the near-wake and lifting-line sampling steps held (their own halvings:
    # "near", "sampling"); "step_all" halves all three
    m0 = s0.inflow_substeps
    hold = {KEY + "inflow_substeps": m0 // 2} if m0 % 2 == 0 else {}
    variants = {"step": (f"step {s0.step_deg / 2:g}°" + (f", inflow_substeps {m0 // 2}" if hold else ""),
                         {KEY + "step_deg": s0.step_deg / 2, **hold}),
                "step_all": (f"step {s0.step_deg / 2:g}°, near wake and sampling halved too",
                             {KEY + "step_deg": s0.step_deg / 2,
                              **({KEY + "near_wake_step_deg": s0.near_wake_step_deg / 2} if s0.near_wake_step_deg else {})}),
                "near": (f"near-wake step {(s0.near_wake_step_deg or s0.step_deg) / 2:g}°",
                         {KEY + "near_wake_step_deg": (s0.near_wake_step_deg or s0.step_deg) / 2}),
                "sampling": (f"inflow_substeps {2 * m0}", {KEY + "inflow_substeps": 2 * m0}),
                "length": (f"length {2 * s0.length_revs:g} rev", {KEY + "length_revs": 2 * s0.length_revs}),
                "coarse": (f"step {1.5 * s0.step_deg:g}°" + (f", inflow_substeps {3 * m0 // 2}" if m0 % 2 == 0 else ""),
                           {KEY + "step_deg": 1.5 * s0.step_deg, **({KEY + "inflow_substeps": 3 * m0 // 2} if m0 % 2 == 0 else {})}),
                "harmonics": (f"H = {2 * H0}", {KEY + "n_harmonics": 2 * H0})}
    for key in a.variants:
        label, ch = variants[key]
        cfg_v = prob.with_overrides(ch).config
        if key == "harmonics":            # a different field size: a new NLP
            crv = build_rotor(cfg_v, mu)
        else:                             # same field: the wake settings change, the NLP does not
            crv = cr
            crv.inflow.settings = cfg_v["model"]["inflow"].settings
        try:
            _, r = coupled(crv, initial=base.result if crv is cr else None)
        except SolveError as exc:        # a non-converged variant is a row with its error, not a number
            rows[key] = dict(label=label, error=str(exc), outer_iterations=exc.stats.iterations,
                             wall_s=float("nan"), cpu_s=float("nan"))
            print(label, "FAILED:", exc, flush=True)
            continue
        finally:
            crv.inflow.settings = s0 if crv is cr else crv.inflow.settings
        r["change"] = hub_change(rows["shipped"]["hub_np"], r["hub_np"])
        rows[key] = dict(label=label, **r)
        print(label, {k: round(100 * v, 2) for k, v in r["change"].items()}, f"{r['wall_s']:.0f} s", flush=True)
    md = [f"# Free-wake discretisation convergence, {a.problem}" + (f" with {a.set}" if a.set else "") + f", μ = {mu}", "",
          "4/rev hub-load phasor change against the shipped setting (target < 5 % for the step halved and the "
          "length doubled); every variant's wake relaxed from the rigid start.", "",
          "| variant | outer it. | wall s | CPU s | " + " | ".join(HUB_COMPONENTS) + " | forces | moments |",
          "|---|---|---|---|" + "---|" * (len(HUB_COMPONENTS) + 2)]
    for key, r in rows.items():
        ch = r.get("change")
        cells = [f"{100 * ch[k]:.2f} %" for k in (*HUB_COMPONENTS, "forces", "moments")] if ch else ["—"] * 8
        if r.get("error"):
            cells = [f"not converged: {r['error']}"] + [""] * 7
        md.append(f"| {r['label']} | {r['outer_iterations']} | {r['wall_s']:.0f} | {r['cpu_s']:.0f} | " + " | ".join(cells) + " |")
    if all(k in rows and "change" in rows[k] for k in ("coarse", "step")):
        h = [1.5 * s0.step_deg, s0.step_deg, s0.step_deg / 2]
        p = observed_order(h, [rows["coarse"]["hub_np"], rows["shipped"]["hub_np"], rows["step"]["hub_np"]])
        rows["observed_order"] = p
        md += ["", f"Three-level sequence {h[0]:g}°, {h[1]:g}°, {h[2]:g}°: change ratio |L15−L10|/|L10−L5| "
                   f"{p['forces_ratio']:.2f} (forces), {p['moments_ratio']:.2f} (moments); observed order "
                   f"{p['forces'] if p['forces'] is None else round(p['forces'], 2)} / "
                   f"{p['moments'] if p['moments'] is None else round(p['moments'], 2)}."]
    out = a.out / "wake"
    out.mkdir(parents=True, exist_ok=True)
    tag = f"convergence_mu{mu:.2f}" + "".join(f"_{k[len(KEY):]}{v:g}" for k, v in sets.items())
    (out / f"{tag}.md").write_text("\n".join(md) + "\n")
    (out / f"{tag}.json").write_text(json.dumps(rows, indent=1))
    print("\n".join(md))


if __name__ == "__main__":
    import sys as _sys

    from periodic_ocp.core.interrupt import run_main

    _sys.exit(run_main(main))  # Ctrl-C / SIGTERM: one line, exit 130 / 143
