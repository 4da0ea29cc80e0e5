"""Figures of the free-vortex wake of the Ch. 8 baseline (μ = 0.35, problems/ch8_baseline_fw.toml):
tip- and root-vortex trajectories of all blades at ψ = 0 (top and side views), and the induced-inflow
map λ_i(r, ψ) over the disk beside Drees's at the same thrust and shaft tilt.

Reads results/wake/ch8_fw_wake.npz written by scripts/bench_wake.py (run that first).
Usage: python scripts/free_wake.py [--results results]
"""
from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from periodic_ocp.rotor.inflow import DreesInflow  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def blades(arr, N):
    """Markers of blade m at ψ = 0: blade 0's at ψ = 2πm/N (the wake's periodicity)."""
    n = arr.shape[0]
    return [arr[(m * n // N) % n] for m in range(N)]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", type=Path, default=ROOT / "results")
    a = ap.parse_args(argv)
    d = np.load(a.results / "wake" / "ch8_fw_wake.npz")
    N, mu, alpha_s = int(d["n_blades"]), float(d["mu"]), float(d["alpha_s"])
    out = a.results / "wake"
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.8))
    t = np.linspace(0, 2 * np.pi, 200)
    ax[0].plot(np.cos(t), np.sin(t), "k:", lw=0.8)
    for m, tip in enumerate(blades(d["tip"], N)):
        ax[0].plot(tip[:, 0], tip[:, 1], lw=1.0, label=f"tip vortex, blade {m}")
        ax[1].plot(tip[:, 0], tip[:, 2], lw=1.0)
    if d["root"].size:
        for root in blades(d["root"], N):
            ax[0].plot(root[:, 0], root[:, 1], "--", lw=0.6, color="gray")
            ax[1].plot(root[:, 0], root[:, 2], "--", lw=0.6, color="gray")
    for m in range(N):
        p = 2 * np.pi * m / N
        ax[0].plot([0, np.cos(p)], [0, np.sin(p)], "k-", lw=2)
    ax[0].set(xlabel="x/R (aft)", ylabel="y/R (advancing side)", title=f"Top view at ψ = 0, μ = {mu:.2f}", aspect="equal")
    ax[0].legend(fontsize=7, loc="upper left")
    ax[1].plot([-1, 1], [0, 0], "k-", lw=2)
    ax[1].set(xlabel="x/R (aft)", ylabel="z/R (up the shaft)", title="Side view (root vortices dashed)")
    fig.tight_layout()
    fig.savefig(out / "ch8_fw_geometry.png", dpi=130)
    plt.close(fig)
    # inflow maps over the disk
    x, psi, lam = d["stations"], d["psi"], d["inflow"]
    P = np.append(psi, 2 * np.pi)
    L = np.concatenate([lam, lam[:, :1]], axis=1)
    drees = DreesInflow().local_inflow(d["drees_z"], x[:, None], P[None, :], mu, alpha_s) - mu * np.sin(alpha_s)
    vmin, vmax = min(L.min(), drees.min()), max(L.max(), drees.max())
    fig, ax = plt.subplots(1, 2, figsize=(11, 5), subplot_kw=dict(projection="polar"))
    for axi, field, title in ((ax[0], L, "free wake λ_i(r, ψ)"), (ax[1], drees, "Drees λ_i(r, ψ)")):
        m = axi.pcolormesh(P, x, field, shading="gouraud", vmin=vmin, vmax=vmax, cmap="RdBu_r")
        axi.set_title(title)
        axi.set_theta_zero_location("S")   # ψ = 0 over the tail (aft, drawn down), counter-clockwise
    fig.colorbar(m, ax=ax, shrink=0.8, label="induced inflow λ_i (positive down)")
    fig.savefig(out / "ch8_fw_inflow_map.png", dpi=130)
    plt.close(fig)
    print(f"wrote {out / 'ch8_fw_geometry.png'} and {out / 'ch8_fw_inflow_map.png'}")


if __name__ == "__main__":
    main()
