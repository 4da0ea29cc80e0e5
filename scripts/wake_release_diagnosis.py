"""Why the low-μ wake ↔ response iteration cycled: the release of the far-wake vortices.

On the sweep's rotor (problems/ch8_baseline_fw_sweep.toml) at μ = 0.20 (default), the outer iteration
is run with the model's hard arg-max release for ``--outer`` updates, recording the bound circulation
Γ handed to each wake relaxation.  Printed per update: the azimuths where the peak panel changed, the
largest jump of the tip-vortex and root-vortex release radii, and the wake's inflow change; then,
with the last Γ *fixed*, the relaxation from a cold start and from the last two wakes (does the wake
of one Γ depend on where it starts?), and the same with the soft release of ``--band``.

Measured (μ = 0.20, 20 updates): the peak panel flips between the tip panel and mid-span at ψ = 0°,
30°, 70° on every third update, the root release jumping by 0.45 R and the tip release by 0.14 R for a
1–2 % change of Γ; the wake's inflow spikes by 2× the mean at x = 0.66, ψ = 55° on those updates.
For the last Γ fixed, the relaxation reaches the same wake from all three starts (60–90 steps; λ within
0.1 % of its mean, 0.8 % with the soft release) — the wake of one Γ is unique, the map Γ → release
radius is what jumps (at ψ = 70° the soft rule puts the root vortex at 0.52 R between the hard 0.65 / 0.23 R).
Usage: python scripts/wake_release_diagnosis.py [--mu 0.2] [--outer 20] [--band 0.02]
"""
from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None):
    from periodic_ocp.config import load_problem
    from periodic_ocp.rotor.wake import coupling, model
    from periodic_ocp.rotor.wake.release import soft_peak_and_centroid, soft_root_centroid
    from periodic_ocp.studies.rotor import build_rotor, read_problem

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mu", type=float, default=0.20)
    ap.add_argument("--outer", type=int, default=20)
    ap.add_argument("--band", type=float, default=0.02)
    a = ap.parse_args(argv)
    cr = build_rotor(read_problem(load_problem(ROOT / "problems/ch8_baseline_fw_sweep.toml")), a.mu)
    calls = []
    relax = model.FreeWake.relax

    def recording(self, gamma, mu, alpha_s=0.0, **kw):       # the Γ and wake of every update
        w = relax(self, gamma, mu, alpha_s, **kw)
        calls.append((np.array(gamma), (mu, alpha_s), w))
        return w

    model.FreeWake.relax = recording
    try:
        coupling.couple_free_wake(cr, max_outer=a.outer, raise_on_failure=False)
    finally:
        model.FreeWake.relax = relax
    fw = model.FreeWake(cr.N, cr.inflow.settings)
    e, step = fw.edges, cr.inflow.settings.step_deg
    print("update | peak panel changed at psi [deg] | max jump x_tip, x_root [R] | max wake inflow change / mean")
    for k in range(1, len(calls)):
        (g0, _, w0), (g1, _, w1) = calls[k - 1], calls[k]
        flips = np.nonzero(np.argmax(g0, axis=0) != np.argmax(g1, axis=0))[0] * step
        dxv = np.abs(model._peak_and_centroid(g1, e)[1] - model._peak_and_centroid(g0, e)[1]).max()
        dxr = np.abs(model._root_centroid(g1, e) - model._root_centroid(g0, e)).max()
        dl = np.abs(w1.field_samples() - w0.field_samples()).max() / np.abs(w1.field_samples()).mean()
        print(f"{k + 1:6d} | {flips.tolist()} | {dxv:.3f}, {dxr:.3f} | {dl:.3f}")
    gam, args, _ = calls[-1]
    for label, band in (("hard release", None), (f"soft release, band {a.band}", a.band)):
        fwb = model.FreeWake(fw.N, replace(fw.s, release_band=band))
        sols = [fwb.relax(gam, *args, initial=w, raise_on_failure=False) for w in (None, calls[-2][2], calls[-3][2])]
        lam = [s.field_samples() for s in sols]
        spread = max(np.abs(x - lam[0]).max() for x in lam[1:]) / np.abs(lam[0]).mean()
        print(f"fixed Γ, {label}: relaxations {[s.iterations for s in sols]} steps, converged "
              f"{[s.converged for s in sols]}; inflow spread over the 3 starts {spread:.4f} of the mean")
    g = calls[-1][0]
    print(f"release radii at the last Γ: hard x_tip {np.round(model._peak_and_centroid(g, e)[1], 3).tolist()}\n"
          f"  soft x_tip {np.round(soft_peak_and_centroid(g, e, a.band)[1], 3).tolist()}\n"
          f"  hard x_root {np.round(model._root_centroid(g, e), 3).tolist()}\n"
          f"  soft x_root {np.round(soft_root_centroid(g, e, a.band), 3).tolist()}")


if __name__ == "__main__":
    import sys as _sys

    from periodic_ocp.core.interrupt import run_main

    _sys.exit(run_main(main))
