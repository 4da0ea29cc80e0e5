"""The uncontrolled Ch. 8 rotor (Table H.1 rotor, dampers at 0.2R), trimmed at three advance ratios
on a coarse model (2F/2L/2T, 12 elements): the 4/rev hub loads in % of the steady thrust/torque."""
import matplotlib.pyplot as plt
import numpy as np
import periodic_ocp as po
from periodic_ocp.studies.rotor import build_rotor, case_record

p = po.load("problems/ch8_baseline.toml", {"grid.n_elements": 12, "model.mode_set": "2F/2L/2T"})
cfg = p.config
mus = [0.15, 0.25, 0.35]
hub = []
for mu in mus:
    cr = build_rotor(cfg, mu)
    hub.append(case_record(cfg, cr, cr.solve_trim(), mu)["hub_Np_percent"])
names = list(hub[0])
fig, ax = plt.subplots(figsize=(6, 3.2))
for i, mu in enumerate(mus):
    ax.bar(np.arange(len(names)) + 0.27 * (i - 1), [hub[i][k] for k in names], 0.27, label=f"μ = {mu}")
ax.set_xticks(range(len(names)), names)
ax.set_ylabel("4/rev hub load [% Fz0, % Mz0]")
ax.legend(fontsize=8)
fig.tight_layout()
