"""A sweep over the damping limit ±L on a local process pool (2 workers): the OCP's Jz against the
scaled T-matrix controller's (2F/2L/2T, 12 elements, 2/rev and 3/rev flap and lag damping)."""
from concurrent.futures import ProcessPoolExecutor

import matplotlib.pyplot as plt
import periodic_ocp as po

p = po.load("problems/ch8_dampers.toml", {"grid.n_elements": 12, "model.mode_set": "2F/2L/2T"})
spec = {"flap_damper": [2, 3], "lag_damper": [2, 3]}
limits = [0.3, 0.8]
points = [(p, po.Case.make(m, spec, L, name=f"{m}_{L}")) for L in limits for m in ("ocp", "tmatrix_scaled")]
if __name__ == "__main__":     # worker processes may re-import this file (spawn start method)
    with ProcessPoolExecutor(2) as pool:
        recs = po.sweep(points, executor=pool, log=None)   # one worker per limit (model group)
    fig, ax = plt.subplots(figsize=(5, 3))
    for m, mark in (("ocp", "o-"), ("tmatrix_scaled", "s--")):
        ax.plot(limits, [r.Jz for r in recs if r.method == m], mark, label=m)
    ax.set_xlabel("damping limit ±L (fraction of C̄)")
    ax.set_ylabel("Jz (uncontrolled = 100)")
    ax.legend()
    fig.tight_layout()
