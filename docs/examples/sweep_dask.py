"""The same kind of sweep on a dask.distributed cluster (here a LocalCluster of 2 single-threaded
worker processes; point the Client at a scheduler address for a real cluster): Jz against μ."""
import matplotlib.pyplot as plt
from dask.distributed import Client, LocalCluster

import periodic_ocp as po

p = po.load("problems/ch8_dampers.toml", {"grid.n_elements": 12, "model.mode_set": "2F/2L/2T"})
mus = [0.25, 0.35]
points = [(p.with_overrides({"flight.mu": mu}), "ocp") for mu in mus]
if __name__ == "__main__":     # worker processes may re-import this file (spawn start method)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        recs = po.sweep(points, executor=client.get_executor(), log=None)
    fig, ax = plt.subplots(figsize=(5, 3))
    ax.plot(mus, [r.Jz for r in recs], "o-")
    ax.set_xlabel("advance ratio μ")
    ax.set_ylabel("OCP Jz (uncontrolled = 100)")
    fig.tight_layout()
