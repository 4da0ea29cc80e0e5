"""Ch. 9 semi-active isolator: support force Fs(t) of the passive spring, the scaled T-matrix
controller (Eq. 9.7, 9.10) and the 2Ω-harmonic and the free-form OCP, all within |u(t)| ≤ 1 (Table 9.1 data)."""
import matplotlib.pyplot as plt
import periodic_ocp as po
from periodic_ocp.studies.isolator import run_case

p = po.load("problems/ch9_isolator.toml", {"grid.n_elements": 40})
cfg = p.config
names = ["stiffness_passive", "stiffness_tmatrix_scaled", "stiffness_ocp_2omega_first", "stiffness_ocp_free_first"]
fig, ax = plt.subplots(figsize=(6, 3.2))
cache = {}
for case in sorted((c for c in cfg["cases"] if c["name"] in names), key=lambda c: names.index(c["name"])):
    rec = run_case(case, cfg, cache)
    ax.plot(rec["t"], rec["Fs"], label=f"{case['method']}: |Fs(Ω)| = {rec['support_amplitude']['1']:.3f} Fo")
ax.set_xlabel("t [s]")
ax.set_ylabel("Fs / Fo")
ax.legend(fontsize=7)
fig.tight_layout()
