"""Far-wake treatments against the step-halving check (issue 11): the coupled free-wake Ch. 8 baseline
(problems/ch8_baseline_fw.toml, μ = 0.35) with wake settings overridden, at its step and at half the
step (warm started), and the relative change of the 4/rev hub loads (target < 5 %).

Usage: python scripts/wake_smoothing.py far_smoothing=2 [delta=5000 ...] [--out results]

Measured (10° → 5°, 2 rev; forces / moments change; round one without any: 11–12 %):
far_smoothing=2 12.3 % / 12.7 %; delta=10000 15.3 % / 14.4 %; core_radius=0.1 28.5 % / 22.2 %.  None
gets below 5 %: the step sensitivity is not the far wake's raggedness (smoothing it leaves the 10°
loads unchanged to 0.1 %) — the next suspect is the lifting-line sampling of blade–vortex passages at
the wake's azimuths (36 samples fitted by 6 harmonics at 10°).
These numbers predate the fix of the warm-started root vortex (it kept the first start's geometry, and
each step-halved run started cold: 11–13 % of every change above was that, not the step); the
decomposition after the fix is in scripts/wake_convergence.py.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path

from bench_wake import ROOT, hub_change
from periodic_ocp.config import load_problem
from periodic_ocp.rotor.hub_loads import HUB_COMPONENTS
from periodic_ocp.rotor.wake.coupling import couple_free_wake
from periodic_ocp.studies.rotor import build_rotor, read_problem


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("settings", nargs="*", help="WakeSettings overrides key=value")
    ap.add_argument("--out", type=Path, default=ROOT / "results")
    a = ap.parse_args(argv)
    cfg = read_problem(load_problem(ROOT / "problems" / "ch8_baseline_fw.toml"))
    case = next(iter(cfg["cases"].values()))
    cr = build_rotor(cfg, case["mu"])
    types = {f.name: f.type for f in dataclasses.fields(cr.inflow.settings)}
    kw = {}
    for item in a.settings:
        k, _, v = item.partition("=")
        if k not in types:
            raise SystemExit(f"unknown wake setting {k!r}")
        kw[k] = int(v) if types[k] in (int, "int") else float(v)
    base = dataclasses.replace(cr.inflow.settings, **kw)
    out = {"settings": kw}
    res = None
    for label, s in (("step", base), ("half_step", dataclasses.replace(base, step_deg=base.step_deg / 2))):
        cr.inflow.settings = s
        t0 = time.perf_counter()
        c = couple_free_wake(cr, initial=res, log=print, **cr.inflow.coupling)
        out[label] = dict(outer_iterations=c.outer_iterations, wall_time_s=time.perf_counter() - t0,
                          hub_np=c.result.hub_np.tolist(), hub_Np_percent=c.result.hub_np_percent())
        if res is not None:
            out["change"] = hub_change(res, c.result)
        res = c.result
    ch = out["change"]
    print(f"{kw}: step halving changes the 4/rev hub loads by "
          + ", ".join(f"{k} {100 * ch[k]:.1f} %" for k in (*HUB_COMPONENTS, "forces", "moments")))
    d = a.out / "wake"
    d.mkdir(parents=True, exist_ok=True)
    name = "smoothing_" + ("_".join(f"{k}{v:g}" for k, v in kw.items()) or "none") + ".json"
    (d / name).write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    import sys as _sys

    from periodic_ocp.core.interrupt import run_main

    _sys.exit(run_main(main))  # Ctrl-C / SIGTERM: one line, exit 130 / 143
