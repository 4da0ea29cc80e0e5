"""Figures of the rotor baseline study: root loads and tip response over one revolution, hub loads."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..rotor.coupled import ROOT_LOADS
from ..rotor.hub_loads import HUB_COMPONENTS
from .report import pyplot as _pyplot, save_figure


def plot_case(out: Path, name: str, s: dict, Fz0: float, Mz0: float, rec: dict) -> list[str]:
    """The figures of one case from its samples ``s`` (``psi``, ``root`` (6, n), ``tip`` (3, n) of
    :meth:`~periodic_ocp.rotor.coupled.CoupledRotor.sample`), Fz0 and Mz0 nondimensional."""
    plt = _pyplot()
    s = {k: np.asarray(v) for k, v in s.items()}
    psi = np.degrees(s["psi"])
    files = []
    fig, axes = plt.subplots(3, 2, figsize=(10, 8), sharex=True)
    labels = {"Sr": "radial shear Sr", "Sx": "in-plane shear (lead +)", "Sz": "vertical shear Sz",
              "Mphi": "torsion moment Mφ", "Mbeta": "moment about lead axis (flap-up −)", "Mzeta": "lag moment Mζ"}
    for i, (ax, k) in enumerate(zip(axes.T.ravel(), ROOT_LOADS)):
        scale = Fz0 if i < 3 else Mz0
        ax.plot(psi, s["root"][i] / scale)
        ax.set_ylabel(f"{labels[k]} / {'Fz0' if i < 3 else 'Mz0'}")
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("azimuth ψ [deg]")
    fig.suptitle(f"{name}: blade root loads over one revolution (μ = {rec['mu']:.2f}; cf. Tables 4.1b, 6.2b)")
    f = save_figure(fig, out / f"{name}_root_loads.png", 110)
    files.append(f.name)

    fig, axes = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    for ax, row, lab in zip(axes, s["tip"], ("flap w_tip/R", "lag v_tip/R", "elastic twist φ_tip [rad]")):
        ax.plot(psi, row)
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("azimuth ψ [deg]")
    fig.suptitle(f"{name}: blade tip response (μ = {rec['mu']:.2f}; cf. Table 8.2e)")
    f = save_figure(fig, out / f"{name}_tip_response.png", 110)
    files.append(f.name)

    fig, ax = plt.subplots(figsize=(7, 3.8))
    x = np.arange(6)
    ours = [rec["hub_Np_percent"][k] for k in HUB_COMPONENTS]
    ref = (rec.get("reference") or {}).get("hub_4p_percent")
    ax.bar(x - 0.2 if ref else x, ours, 0.4, label="ours (Drees)")
    if ref:
        ax.bar(x + 0.2, [ref[k]["seed"] for k in HUB_COMPONENTS], 0.4, label=rec["reference"]["source"])
    ax.set_xticks(x, [f"{k}4p" for k in HUB_COMPONENTS])
    ax.set_ylabel("4/rev hub load [% Fz0 (forces), % Mz0 (moments)]")
    ax.set_title(f"{name}: 4/rev vibratory hub loads, μ = {rec['mu']:.2f}")
    ax.legend()
    ax.grid(alpha=0.3, axis="y")
    f = save_figure(fig, out / f"{name}_hub_Np.png", 110)
    files.append(f.name)
    return files
