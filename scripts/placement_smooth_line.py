"""F_v, F_p, F_J along x1 = const (argv[1], default 0.65 R), x2 = 0.77...0.89 R by 0.01 on the smooth free-station
model (stations fixed, chained warm starts): whether the response surface has kinks (scripts/placement_rsm_diagnosis.py)."""
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from periodic_ocp.studies.problem import RotorProblem
from periodic_ocp.studies.flap_placement import PlacementPoints, FreePlacement
rp = RotorProblem.load("problems/flap_placement.toml")
cfg = rp.config
pts = PlacementPoints(rp, "results/flap_placement", None, print)
free = FreePlacement(cfg, pts, cfg["placement"].limits, print, "results/flap_placement")
fr = free.rotor
x1 = float(sys.argv[1]) if len(sys.argv) > 1 else 0.65
rows = []
init = None
for x2 in np.round(np.arange(0.77, 0.8901, 0.01), 4):
    t = time.perf_counter()
    r = fr.solve_ocp(seed=free.ref["inputs"] if init is None else None, stations=[x1, x2], initial=init)
    init = r.rotor.solution
    row = dict(x2=float(x2), F_v=r.Jv / free.ref["Jv"], F_p=r.flap_power["P_t"] / free.ref["P_t"],
               F_J=fr.J(r.Z, r.inputs) / free.ref["J"], status=r.info.get("status"), peak=[float(v) for v in r.delta_peak_deg])
    rows.append(row); print(row, f"{time.perf_counter() - t:.1f} s", flush=True)
json.dump(rows, open(f"results/flap_placement/smooth_line_x1_{x1:.2f}.json", "w"), indent=1)
