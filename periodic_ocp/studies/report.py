"""One report module for the CLI and every study script: Markdown tables, figure saving, the load
labels and the seed-form input text.

Load names are those of the model: hub loads :data:`HUB` (Fx, Fy, Fz in m0Ω²R²; Mx, My, Mz in
m0Ω²R³), rotating root loads :data:`ROOT_LOADS` (Sr, Sx, Sz, Mφ, Mβ, Mζ; :data:`ROOT_LABEL` their
printed symbols).  Seed tables are data (``problems/data/*_seed_tables.toml``, read by
:func:`seed_tables`), never Python literals in a script.
"""
from __future__ import annotations

import tomllib
from pathlib import Path

from ..rotor.coupled import ROOT_LOADS
from ..rotor.hub_loads import HUB_COMPONENTS as HUB

__all__ = ["HUB", "ROOT_LOADS", "ROOT_LABEL", "md_table", "inputs_text", "pyplot", "save_figure", "seed_tables",
           "SEED_TABLES"]

ROOT_LABEL = {"Sr": "Sr", "Sx": "Sx", "Sz": "Sz", "Mphi": "Mφ", "Mbeta": "Mβ", "Mzeta": "Mζ"}
SEED_TABLES = Path(__file__).resolve().parents[2] / "problems" / "data"


def md_table(header: list, rows: list) -> str:
    """A Markdown table (cells formatted by the caller; ``|`` escaped)."""
    esc = lambda s: str(s).replace("|", "\\|")  # noqa: E731
    out = ["| " + " | ".join(esc(h) for h in header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(esc(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def inputs_text(report: list, digits: int = 0) -> str:
    """'flap 2/rev 33% 7°; …' from a list of {device, harmonic, amplitude_percent, phase_deg}
    (the seed's ΔP_n sin(nψ + φ_n) form; "_damper" dropped from device names)."""
    return "; ".join(f"{r['device'].replace('_damper', '')} {r['harmonic']}/rev {r['amplitude_percent']:.{digits}f}% "
                     f"{r['phase_deg']:.0f}°" for r in report)


def pyplot():
    """matplotlib.pyplot on the non-interactive Agg backend (figures are files)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path: Path, dpi: int = 110, tight: bool = True) -> Path:
    """Lay out (``tight``), save ``fig`` to ``path`` (directories made) and close it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if tight:
        fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    pyplot().close(fig)
    return path


def seed_tables(name: str) -> dict:
    """``problems/data/<name>_seed_tables.toml`` as a dict (each entry names its seed table)."""
    path = SEED_TABLES / f"{name}_seed_tables.toml"
    with open(path, "rb") as f:
        return tomllib.load(f)
