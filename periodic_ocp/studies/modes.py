"""``periodic-ocp modes PROBLEM --out DIR``: rotating natural frequencies and mode shapes of a blade.

Problem file: ``kind = "modes"`` (a ``kind = "rotor"`` file is accepted too: only its ``[blade]`` and
``[devices]`` are read), ``[blade]`` and ``[devices.NAME]`` as in :mod:`periodic_ocp.rotor.blade_config`,
and optionally

``[modes]``      ``mode_set`` (default "4F/4L/2T"), ``fan_max_speed`` (Ω/Ω0, default 1.2),
                 ``fan_points`` (default 25), ``figures`` (default true)
``[reference]``  ``source`` (e.g. "Table 8.1") and published ``flap``, ``lag``, ``torsion`` frequencies
                 (per rev) to compare with; the summary then carries their % differences.

Summary keys: ``frequencies_per_rev`` {flap, lag, torsion} (undamped rotating frequencies at the
nominal rotor speed, the mode-set counts of each family, ascending), ``mode_set``, ``n_elements``,
``nodes``, ``devices``, ``damping_ratio`` {flap, lag} of the first modes when dampers are present
(modal definition ζ = φᵀCφ/2ω, see :func:`periodic_ocp.rotor.devices.damping_ratios`) with
``damping_ratio_complex`` (from the damped-blade eigenvalues) and ``damper_coefficients``,
``reference`` (differences), ``figures``.  Figures: ``mode_shapes.png``, ``fan_plot.png``.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .report import save_figure

from ..config import Table
from ..rotor.blade_config import read_blade_and_devices
from ..rotor.devices import Damper, damping_ratios, total_matrices
from ..rotor.fem import shape_matrices
from ..rotor.modes import FAMILIES, parse_mode_set, rotating_modes

__all__ = ["run", "fan_data"]


def fan_data(fem, devices, speeds, counts: dict[str, int]) -> dict[str, np.ndarray]:
    """Frequencies ω/Ω0 of the lowest ``counts[f]`` modes of each family at rotor speeds Ω/Ω0.

    Elastic stiffness and device constants are dimensional (fixed); the centrifugal terms scale with
    (Ω/Ω0)², so ω/Ω0 at Ω = Ω0 is the per-rev frequency.
    """
    out = {f: np.full((len(speeds), counts[f]), np.nan) for f in FAMILIES}
    for k, s in enumerate(speeds):
        M, _, K = total_matrices(fem, devices, rotor_speed=float(s))
        modes = rotating_modes(M, K, fem.dofmap)
        for f in FAMILIES:
            fr = modes.frequencies[modes.indices(f)][: counts[f]]
            out[f][k, : fr.size] = fr
    return out


def _describe(d) -> dict:
    out = {"name": d.name, "type": type(d).__name__, "kind": d.kind}
    for k in ("property", "element", "direction", "node", "stiffness", "upsilon", "damping", "offset"):
        if hasattr(d, k):
            out[k] = getattr(d, k)
    if hasattr(d, "alpha"):
        out["alpha_deg"] = math.degrees(d.alpha)
    if d.modulation.harmonics:
        out["modulation"] = {"harmonics": list(d.modulation.harmonics),
                             "amplitude_percent": [100 * a for a in d.modulation.amplitudes],
                             "phase_deg": [math.degrees(p) for p in d.modulation.phases]}
    return out


def _plot_shapes(path: Path, props, modes, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x = np.linspace(props.hub_offset, 1.0, 201)
    S = shape_matrices(props, x)
    rows = {"flap": (0, "flap w (normalised)"), "lag": (3, "lag v (normalised)"),
            "torsion": (6, "elastic twist φ (normalised)")}
    fig, axes = plt.subplots(3, 1, figsize=(7, 9), sharex=True)
    for ax, f in zip(axes, FAMILIES):
        row, ylabel = rows[f]
        for i, label in zip(range(len(modes)), modes.labels):
            if modes.family[i] != f:
                continue
            y = S[:, row, :] @ modes.shapes[:, i]
            y = y / np.max(np.abs(y))
            ax.plot(np.concatenate([[0.0], x]), np.concatenate([[0.0], y]),
                    label=f"{label}: {modes.frequencies[i]:.3f}/rev")
        ax.axvline(props.hub_offset, color="0.6", lw=0.8, ls=":")
        ax.axhline(0.0, color="0.6", lw=0.5)
        ax.set_ylabel(ylabel + " [-]")
        ax.legend(fontsize=8, loc="best")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("radial station r/R [-]")
    axes[0].set_title(title)
    save_figure(fig, path, 110)


def _plot_fan(path: Path, speeds, fan, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 6))
    pct = 100.0 * np.asarray(speeds)
    styles = {"flap": ("C0", "-"), "lag": ("C1", "--"), "torsion": ("C2", "-.")}
    ymax = 0.0
    for f in FAMILIES:
        c, ls = styles[f]
        for j in range(fan[f].shape[1]):
            ax.plot(pct, fan[f][:, j], color=c, ls=ls, lw=1.6, label=f if j == 0 else None)
            ymax = max(ymax, np.nanmax(fan[f][:, j]))
    for n in range(1, 7):
        ax.plot(pct, n * np.asarray(speeds), color="0.5", lw=0.7)
        ax.annotate(f"{n}/rev", (pct[-1], n * speeds[-1]), fontsize=7, color="0.4",
                    xytext=(2, 0), textcoords="offset points", va="center")
    ax.axvline(100.0, color="k", lw=0.6, ls=":")
    ax.set_xlim(0.0, pct[-1] * 1.06)
    ax.set_ylim(0.0, min(ymax * 1.05, max(7.5 * speeds[-1], ymax * 1.05)))
    ax.set_xlabel("rotor speed Ω/Ω0 [% of nominal]")
    ax.set_ylabel("natural frequency ω/Ω0 [per nominal rev]")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left")
    save_figure(fig, path, 110)


def _read_reference(t: Table) -> dict | None:
    if not t.keys():
        return None
    ref = {"source": t.str("source", "reference")}
    for f in FAMILIES:
        ref[f] = t.floats(f, [], gt=0.0)
    t.done()
    return ref


def run(problem: Table, out: Path, log) -> dict:
    """Compute the blade's rotating modes, write the figures into ``out``, return the summary."""
    out = Path(out)
    kind = problem.str("kind", "modes", choices=("modes", "rotor"))
    blade, devices = read_blade_and_devices(problem)
    settings = problem.table("modes", {})
    spec = settings.str("mode_set", "4F/4L/2T")
    try:
        counts = parse_mode_set(spec)
    except ValueError as err:
        raise settings.error("mode_set", str(err)) from None
    fan_max = settings.float("fan_max_speed", 1.2, gt=0.0, le=5.0)
    fan_points = settings.int("fan_points", 25, ge=2, le=1000)
    figures = settings.bool("figures", True)
    settings.done()
    reference = _read_reference(problem.table("reference", {}))
    if kind == "modes":
        problem.done()

    props, fem = blade.props, blade.fem
    need = sum(counts.values())
    if need > fem.dofmap.ndof:
        raise settings.error("mode_set", f"asks for {need} modes but the blade has {fem.dofmap.ndof} DOFs")
    M, C, K = total_matrices(fem, devices)
    modes = rotating_modes(M, K, fem.dofmap)
    try:
        selected = modes.select(counts)
    except ValueError as err:
        raise settings.error("mode_set", str(err)) from None
    freqs = selected.by_family()
    log(f"blade: {props.n_elements} elements, nodes {np.round(props.nodes, 4).tolist()}, {len(devices)} device(s)")
    for f in FAMILIES:
        log(f"  {f:8s} " + ", ".join(f"{v:.4f}" for v in freqs[f]) + " /rev")

    summary: dict = {
        "frequencies_per_rev": freqs,
        "mode_set": spec,
        "n_elements": props.n_elements,
        "nodes": props.nodes.tolist(),
        "n_dof": fem.dofmap.ndof,
        "devices": [_describe(d) for d in devices],
    }
    dampers = [d for d in devices if isinstance(d, Damper)]
    if dampers:
        summary["damping_ratio"] = damping_ratios(fem, devices, "modal")
        summary["damping_ratio_definition"] = "modal: zeta = phi^T C phi / (2 omega), mass-normalised undamped mode"
        summary["damping_ratio_complex"] = damping_ratios(fem, devices, "complex")
        summary["damper_coefficients"] = {d.name: d.damping for d in dampers}
        log("  damping ratio (modal) " + ", ".join(f"{k} {100 * v:.2f} %" for k, v in summary["damping_ratio"].items())
            + "; (complex eigenvalue) " + ", ".join(f"{k} {100 * v:.2f} %" for k, v in summary["damping_ratio_complex"].items()))
    if reference is not None:
        diff = {}
        for f in FAMILIES:
            ours = freqs[f]
            n = min(len(ours), len(reference[f]))
            diff[f] = [100.0 * (ours[i] / reference[f][i] - 1.0) for i in range(n)]
        summary["reference"] = {"source": reference["source"],
                                "published": {f: reference[f] for f in FAMILIES},
                                "difference_percent": diff}
        worst = max((abs(v) for f in FAMILIES for v in diff[f]), default=0.0)
        log(f"  vs {reference['source']}: largest difference {worst:.3f} %")

    if figures:
        out.mkdir(parents=True, exist_ok=True)
        title = Path(problem.source).name
        _plot_shapes(out / "mode_shapes.png", props, selected, f"{title}: rotating mode shapes")
        speeds = np.linspace(0.0, fan_max, fan_points)
        fan = fan_data(fem, devices, speeds, counts)
        _plot_fan(out / "fan_plot.png", speeds, fan, f"{title}: fan plot")
        summary["figures"] = ["mode_shapes.png", "fan_plot.png"]
        summary["fan"] = {"rotor_speed": speeds.tolist(),
                          **{f: [[None if np.isnan(v) else float(v) for v in row] for row in fan[f]]
                             for f in FAMILIES}}
        log(f"  figures: {', '.join(summary['figures'])} in {out}")
    return summary
