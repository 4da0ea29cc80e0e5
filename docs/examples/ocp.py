"""The Ch. 8 damper OCP on a coarse model (2F/2L/2T, 12 elements): the optimal damping modulation
C(ψ)/C̄ of both dampers within ±80 %, next to the scaled T-matrix answer."""
import matplotlib.pyplot as plt
import numpy as np
import periodic_ocp as po

p = po.load("problems/ch8_dampers.toml", {"grid.n_elements": 12, "model.mode_set": "2F/2L/2T"})
psi = np.linspace(0.0, 2 * np.pi, 361)
fig, ax = plt.subplots(figsize=(6, 3.2))
ocp, tm = po.sweep([(p, "ocp"), (p, "tmatrix_scaled")], log=None)    # one model, built once
for rec, style in ((ocp, "-"), (tm, "--")):
    name = rec.method
    for dev in rec.spec:
        ratio = 1 + sum(d["amplitude_percent"] / 100 * np.sin(d["harmonic"] * psi + np.radians(d["phase_deg"]))
                        for d in rec.inputs if d["device"] == dev)
        ax.plot(np.degrees(psi), ratio, style, label=f"{name} {dev} (Jz = {rec.Jz:.1f})")
ax.axhline(1.8, color="k", lw=0.5)
ax.axhline(0.2, color="k", lw=0.5)
ax.set_xlabel("ψ [deg]")
ax.set_ylabel("C(ψ) / C̄")
ax.set_ylim(0.0, 2.4)
ax.legend(fontsize=6, ncol=2, loc="upper center")
fig.tight_layout()
