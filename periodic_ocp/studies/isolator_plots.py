"""Figures of the isolator study: support force, input and spectrum per device (PNG)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .report import pyplot as _pyplot, save_figure


def _label(name: str, rec: dict) -> str:
    return name


def plot_cases(cases: dict, system, out: Path) -> list[str]:
    """One set of three figures per device; returns the file names written."""
    plt = _pyplot()
    files = []
    for device in ("stiffness", "damper"):
        recs = {n: r for n, r in cases.items() if r["device"] == device}
        if not recs:
            continue
        T = system.period
        # support force over one period
        fig, ax = plt.subplots(figsize=(7, 4))
        t = np.linspace(0, T, 400)
        ax.plot(t, system.F0 * np.sin(system.omega * t) / system.F0, "k:", lw=1, label="disturbance F/Fo")
        for n, r in recs.items():
            ax.plot(r["t"], np.asarray(r["Fs"]) / system.F0, label=_label(n, r))
        ax.set_xlabel("time t [s] (one disturbance period 2π/Ω)")
        ax.set_ylabel("support force Fs/Fo [-]")
        ax.set_title(f"Periodic steady state, controllable {device} (cf. seed Figs. 9.6-9.8, 9.10)")
        ax.legend(fontsize=7, loc="upper right")
        ax.grid(alpha=0.3)
        f = out / f"isolator_{device}_support_force.png"
        save_figure(fig, f, 120)
        files.append(f.name)
        # input
        fig, ax = plt.subplots(figsize=(7, 3.5))
        for n, r in recs.items():
            if r["method"] != "passive":
                ax.plot(r["t"], r["u"], label=_label(n, r))
        ax.axhline(1, color="k", lw=0.8, ls="--"); ax.axhline(-1, color="k", lw=0.8, ls="--")
        ax.set_ylim(-3.2, 3.2)
        ax.set_xlabel("time t [s]")
        ax.set_ylabel("semi-active input u [-]")
        ax.set_title(f"Input u(t); |u| ≤ 1 is the device limit (Eq. 9.9), controllable {device}")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        f = out / f"isolator_{device}_input.png"
        save_figure(fig, f, 120)
        files.append(f.name)
        # spectrum
        fig, ax = plt.subplots(figsize=(7, 3.8))
        harm = [1, 2, 3, 4, 5]
        width = 0.8 / max(len(recs), 1)
        for i, (n, r) in enumerate(recs.items()):
            ax.bar(np.array(harm) + (i - len(recs) / 2) * width, [r["support_amplitude"][str(h)] for h in harm],
                   width, label=_label(n, r))
        ax.set_xticks(harm, [f"{h}Ω" for h in harm])
        ax.set_xlabel("frequency")
        ax.set_ylabel("|Fs| / Fo [-]")
        ax.set_title(f"Support-force spectrum, controllable {device} (cf. Figs. 9.6b, 9.7, 9.8)")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3, axis="y")
        f = out / f"isolator_{device}_spectrum.png"
        save_figure(fig, f, 120)
        files.append(f.name)
    return files
