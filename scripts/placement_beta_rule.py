"""The β of problems/flap_placement.toml by its two stated rules (module periodic_ocp.studies.placement_beta).

At each of the nine CCD points the paper's T-matrix (Eq. 12: T0 by 16 perturbations of 0.5 deg about
zero input, 17 response solves, no deflection bound), then for each β of the 1-2-5 ladder the Eq. 13
optimum, its peak |δ| per flap and the fraction Jv*/Jv(0) it leaves at the initial configuration.
The reduction rule's β (the shipped one) leaves the paper's 0.387 there (Sec. VI.B–C); the authority
rule's β is the smallest of the ladder whose peaks stay within the authority at every point.  Writes OUT/beta_rule.json (the T-matrices are kept in OUT/beta_plants.npz: a rerun
recomputes nothing).

    OMP_NUM_THREADS=1 python scripts/placement_beta_rule.py [--problem P] [--out DIR] [--workers 2]
        [--authority 4.0] [--centre-only]

``--centre-only``: T0 at the initial layout alone (the reduction rule needs no more; the authority rule
then checks that layout only) — for a free-wake problem, where each T0 needs its own converged
baseline wake (T0 is identified on that frozen wake: FlapRotor.evaluate).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from periodic_ocp.control.tmatrix import identify_by_perturbation  # noqa: E402
from periodic_ocp.core.response_surface import central_composite  # noqa: E402
from periodic_ocp.rotor.flap_cases import build_flap_rotor  # noqa: E402
from periodic_ocp.studies.placement_beta import (PAPER_INITIAL_RATIO, beta_for_reduction,  # noqa: E402
                                                 eq13_input, flap_peaks_deg, remaining_fraction, smallest_beta)
from periodic_ocp.studies.problem import RotorProblem  # noqa: E402


def plant_at(args):
    """(T0, z0, wall s, CPU s) of the unbounded flap rotor with the flaps at ``stations``."""
    problem_path, stations = args
    t0, c0 = time.perf_counter(), time.process_time()
    cfg = RotorProblem.load(problem_path, {"control.delta_bound": False}).config
    placed = [dataclasses.replace(f, station=float(s)) for f, s in zip(cfg["flaps"], stations)]
    fr = build_flap_rotor(cfg["model"], placed, cfg["control"], cfg["mu"])
    fr.baseline()
    ident = identify_by_perturbation(fr.z, np.zeros(fr.n_inputs), cfg["control"]["perturbation"])
    return ident.T, ident.z0, time.perf_counter() - t0, time.process_time() - c0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", type=Path, default=ROOT / "problems" / "flap_placement.toml")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "flap_placement")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--authority", type=float, default=4.0, help="peak |delta| allowed [deg]")
    ap.add_argument("--centre-only", action="store_true", help="T0 at the initial layout only")
    a = ap.parse_args(argv)
    cfg = RotorProblem.load(a.problem).config
    lim = cfg["placement"].limits
    X = central_composite(lim.k, lim.alpha, 1)
    if a.centre_only:
        X = X[:1]                                    # the design's centre point: the initial layout
    stations = [[float(v) for v in lim.to_physical(x)] for x in X]
    a.out.mkdir(parents=True, exist_ok=True)
    cache = a.out / "beta_plants.npz"
    if cache.exists() and np.shape(np.load(cache)["stations"]) == np.shape(stations) \
            and np.allclose(np.load(cache)["stations"], stations):
        d = np.load(cache)
        plants, walls, cpus = list(zip(d["T"], d["z0"])), d["wall"], d["cpu"]
    else:
        jobs = [(str(a.problem), s) for s in stations]
        if a.workers > 1:
            with ProcessPoolExecutor(a.workers) as pool:
                got = list(pool.map(plant_at, jobs))
        else:
            got = [plant_at(j) for j in jobs]
        plants = [(g[0], g[1]) for g in got]
        walls, cpus = np.array([g[2] for g in got]), np.array([g[3] for g in got])
        np.savez(cache, stations=stations, T=[p[0] for p in plants], z0=[p[1] for p in plants], wall=walls, cpu=cpus)
    nf = len(cfg["flaps"])
    hs = cfg["control"]["harmonics"]
    try:
        rule = smallest_beta(plants, hs, nf, a.authority)
    except ValueError as exc:   # no beta of the ladder within the authority (the free wake's centre point)
        rule = dict(smallest_beta(plants, hs, nf, np.inf), beta=None, authority_deg=a.authority,
                    authority_rule_error=str(exc))
    T_init, z_init = plants[0]                      # the centre point of the design: the initial layout
    for r in rule["rows"]:
        r["initial_fraction"] = remaining_fraction(T_init, z_init, r["beta"], nf)
    b_red = beta_for_reduction(T_init, z_init, nf, PAPER_INITIAL_RATIO)
    rule["reduction_rule"] = dict(ratio=PAPER_INITIAL_RATIO, beta=b_red,
                                  initial_peaks_deg=flap_peaks_deg(eq13_input(T_init, z_init, b_red, nf), hs, nf))
    rule.update(design=X.tolist(), stations=stations, point_wall_s=list(map(float, walls)),
                point_cpu_s=list(map(float, cpus)))
    (a.out / "beta_rule.json").write_text(json.dumps(rule, indent=1) + "\n")
    print("| beta | Jv*/Jv(0) at the initial layout | worst peak |delta| deg | per point (inboard/outboard) |")
    for r in rule["rows"]:
        print(f"| {r['beta']:.0e} | {r['initial_fraction']:.3f} | {r['max_peak_deg']:.3f} | "
              + " ".join(f"{p[0]:.2f}/{p[1]:.2f}" for p in r["peaks_deg"]) + " |")
    print(f"reduction rule: beta leaving Jv*/Jv(0) = {PAPER_INITIAL_RATIO} at the initial layout: "
          f"{rule['reduction_rule']['beta']:.4g}")
    print("  its Eq. 13 peaks at the initial layout (deg): "
          + " / ".join(f"{v:.2f}" for v in rule["reduction_rule"]["initial_peaks_deg"]))
    print(f"authority rule: smallest beta with every peak <= {a.authority} deg: {rule['beta']}; "
          f"T0 per point {np.mean(walls):.0f} s wall, {np.mean(cpus):.0f} s CPU")
    return 0


if __name__ == "__main__":
    sys.exit(main())
