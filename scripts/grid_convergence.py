"""Grid convergence of the 4/rev hub loads and of the OCP's Jz: how many collocation elements the
Ch. 8 flap + lag damper case needs.

For each number of Legendre elements (degree of the problem file): the trimmed uncontrolled rotor's
six 4/rev hub-load amplitudes (% of Fz0 / Mz0) and the joint OCP's Jz, normalised on each grid by its
own baseline (as every study does) and also by the finest grid's baseline.  Reference: the finest
grid (Gauss–Legendre collocation of degree d converges as h^2d, research/ocp_anchors.md §0.6, so the
differences between successive grids estimate the error of the coarser one).

Writes ``results/bench/grid_convergence.md``.  Run::

    OMP_NUM_THREADS=1 python scripts/grid_convergence.py [--elements 12 24 36 48 72]
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from periodic_ocp.config import load_problem  # noqa: E402
from periodic_ocp.core import CollocationGrid  # noqa: E402
from periodic_ocp.rotor.hub_loads import HUB_COMPONENTS  # noqa: E402
from periodic_ocp.studies.semi_active import make_rotor, read_problem  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--problem", default=str(ROOT / "problems" / "ch8_dampers.toml"))
    ap.add_argument("--elements", type=int, nargs="+", default=[12, 18, 24, 36, 48, 72])
    ap.add_argument("--out", default=str(ROOT / "results" / "bench"))
    args = ap.parse_args(argv)
    cfg0 = read_problem(load_problem(args.problem))
    case = next(c for c in cfg0["cases"] if c["method"] == "ocp")
    rows = []
    for n in sorted(args.elements):
        cfg = dict(cfg0, grid=CollocationGrid(n, cfg0["grid"].degree, cfg0["grid"].scheme))
        t0 = time.perf_counter()
        sa = make_rotor(cfg, case)
        base = sa.baseline()
        oc = sa.solve_ocp()
        rows.append(dict(n=n, nodes=cfg["grid"].n_nodes, pct=base.hub_np_percent(), amp=base.hub_np_amplitude(),
                         Jz=oc.Jz, hub_np=oc.result.hub_np, iterations=oc.info["iterations"],
                         wall=time.perf_counter() - t0))
        print(f"N = {n}: Jz = {oc.Jz:.6f} ({oc.info['iterations']} iterations), {rows[-1]['wall']:.1f} s", flush=True)
    ref = rows[-1]
    w = (100.0 / 6.0) / ref["amp"] ** 2  # the Jz weights of the finest baseline (hub_np holds the N-blade sum)

    def jz_ref(r):
        return float(np.sum(w * (r["hub_np"][:, 0] ** 2 + r["hub_np"][:, 1] ** 2)))

    lines = ["# Grid convergence: Ch. 8 flap + lag dampers, 4/rev hub loads and the OCP's Jz", "",
             f"{cfg0['model']['mode_set']}, μ = {cfg0['mu']}, Legendre degree {cfg0['grid'].degree}; reference: the "
             f"finest grid (N = {ref['n']}).  Baseline columns: 4/rev amplitude (% of Fz0 or Mz0); "
             "max rel. diff: the largest relative difference of the six amplitudes from the reference.", "",
             "| N | nodes | " + " | ".join(f"{c} 4P [%]" for c in HUB_COMPONENTS)
             + " | max rel. diff | OCP Jz (own baseline) | OCP Jz (finest baseline) | rel. diff | iterations | wall [s] |",
             "|" + "---|" * (13)]
    for r in rows:
        d = float(np.max(np.abs(r["amp"] - ref["amp"]) / ref["amp"]))
        jr = jz_ref(r)
        lines.append(f"| {r['n']} | {r['nodes']} | " + " | ".join(f"{r['pct'][c]:.4f}" for c in HUB_COMPONENTS)
                     + f" | {d:.1e} | {r['Jz']:.4f} | {jr:.4f} | {abs(jr - jz_ref(ref)) / jz_ref(ref):.1e} | "
                     f"{r['iterations']} | {r['wall']:.1f} |")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "grid_convergence.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    import sys as _sys

    from periodic_ocp.core.interrupt import run_main

    _sys.exit(run_main(main))  # Ctrl-C / SIGTERM: one line, exit 130 / 143
