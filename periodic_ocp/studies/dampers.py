"""Helpers of the Ch. 8 controllable-damper studies (scripts/ch8_*.py): configuration variants,
one-call case runs for sweeps, and the load tables of Tables 8.2–8.12.

Every function works on the ``cfg`` dict of :func:`~.semi_active.read_problem`; variants are new
dicts (the devices are frozen dataclasses, replaced, never mutated).  A case dict has the keys
:func:`~.semi_active.read_case` produces, built here by :func:`case`.

Seed numbers quoted by the scripts come from ``seeds/000_3a89ad2f61321e1a.txt`` Ch. 8 (free-wake
inflow; ours is Drees).  Loads are nondimensional (forces m0Ω²R², moments m0Ω²R³), the units of the
Ch. 8 tables (RECONSTRUCTED_DATA.md).
"""
from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..config import load_problem
from ..core import CollocationGrid
from ..rotor.device_loads import load_paths, percent_change
from ..rotor.devices import Damper, damping_ratios
from ..rotor.fem import assemble
from .semi_active import make_rotor, read_problem

__all__ = ["load_config", "case", "with_damper", "with_mu", "rotor", "load_tables", "load_changes",
           "md_table", "damping_of"]

FLAP_LAG = {"flap_damper": [2, 3], "lag_damper": [2, 3]}
LAG = {"lag_damper": [2, 3]}


def load_config(problem: str | Path, elements: int | None = None, mode_set: str | None = None) -> dict:
    """``read_problem`` of a semi-active problem file, with optional grid / mode-set overrides
    (development runs: ``elements=24, mode_set="2F/2L/2T"``)."""
    cfg = read_problem(load_problem(problem))
    if elements:
        g = cfg["grid"]
        cfg["grid"] = CollocationGrid(int(elements), g.degree, g.scheme)
    if mode_set:
        cfg["model"] = dict(cfg["model"], mode_set=mode_set)
    return cfg


def case(method: str, spec: dict, limit: float | None = 0.8, **kw) -> dict:
    """A case dict as :func:`~.semi_active.read_case` makes it; ``limit=None``: unconstrained."""
    out = dict(name=kw.pop("name", method), method=method, spec={k: list(v) for k, v in spec.items()},
               Wu=0.0, limit=limit, unconstrained=limit is None, delta=0.05, iterations=1, population=20,
               generations=50, seed=0, seed_with="baseline", free_harmonics=8, verify=method.startswith("ocp"))
    unknown = set(kw) - set(out)
    if unknown:
        raise ValueError(f"unknown case keys {sorted(unknown)}")
    out.update(kw)
    return out


def _damper(cfg: dict, name: str) -> Damper:
    d = next((d for d in cfg["devices"] if d.name == name), None)
    if not isinstance(d, Damper):
        raise ValueError(f"no damper {name!r} in the problem ({[d.name for d in cfg['devices']]})")
    return d


def with_damper(cfg: dict, name: str, *, alpha_deg: float | None = None, offset_chords: float | None = None,
                size: float | None = None, radius: float | None = None) -> dict:
    """A variant of ``cfg`` with damper ``name`` re-mounted or re-sized (seed §8.2.2, Figs. 8.7–8.10).

    Parameters
    ----------
    alpha_deg : mounting angle α [deg] (Fig. 8.7)
    offset_chords : offset e [chords] (Fig. 8.8)
    size : C̄ as a multiple of its nominal value (Fig. 8.10)
    radius : attachment station L [R] (Fig. 8.9).  The seed's damper loads act at a FEM node
        (§2.3.2); both Table 8.1 dampers sit on the 0.2R node, so a new node is inserted at L (the
        element containing L split in two, same properties) and only this damper moves to it — the
        mesh then has one element more than the nominal blade (a small change: the published
        frequencies are 5-element values, RECONSTRUCTED_DATA.md)

    The nominal C̄ (the Table 8.1 sizing) is kept unless ``size`` is given: the same damper mounted
    differently (assumption: the seed does not say whether it re-sized the damper in Figs. 8.7–8.9).
    """
    d = _damper(cfg, name)
    chord = cfg["blade"].chord
    kw = {}
    if alpha_deg is not None:
        kw["alpha"] = math.radians(alpha_deg)
    if offset_chords is not None:
        if chord is None:
            raise ValueError("offset_chords needs blade.chord")
        kw["offset"] = offset_chords * chord
    if size is not None:
        if not size > 0:
            raise ValueError(f"size must be > 0, got {size}")
        kw["damping"] = d.damping * size
    out = dict(cfg)
    out["devices"] = [replace(x, **kw) if x.name == name else x for x in cfg["devices"]]
    if radius is not None:
        out = _move_attachment(out, name, float(radius))
    return out


def _move_attachment(cfg: dict, name: str, radius: float) -> dict:
    blade = cfg["blade"]
    props = blade.props
    nodes = np.asarray(props.nodes, float)
    if not nodes[0] < radius < 1.0:
        raise ValueError(f"radius {radius} must lie inside the blade ({nodes[0]}, 1)")
    hit = np.flatnonzero(np.isclose(nodes, radius, rtol=0, atol=1e-12))
    devices = list(cfg["devices"])
    if hit.size:
        node = int(hit[0])
    else:
        e = int(np.searchsorted(nodes, radius)) - 1        # element split at radius
        node = e + 1
        per = {k: np.insert(np.asarray(getattr(props, k)), e, getattr(props, k)[e])
               for k in ("mass", "EIy", "EIz", "GJ", "km1", "km2")}
        props = replace(props, nodes=np.insert(nodes, node, radius), **per)
        blade = replace(blade, props=props, fem=assemble(props))
        devices = [replace(d, node=d.node + 1) if getattr(d, "node", 0) >= node else d for d in devices]
        for d in devices:
            if hasattr(d, "element") and d.element >= e:
                raise ValueError(f"splitting element {e} would change root-element device {d.name!r}")
    devices = [replace(d, node=node) if d.name == name else d for d in devices]
    return dict(cfg, blade=blade, devices=devices)


def with_mu(cfg: dict, mu: float) -> dict:
    """A variant of ``cfg`` at advance ratio ``mu``."""
    return dict(cfg, mu=float(mu))


def damping_of(cfg: dict) -> dict:
    """Modal damping ratios of the first flap and lag modes (Table 8.1: 8 %, 11 %) of ``cfg``'s blade."""
    return damping_ratios(cfg["blade"].fem, cfg["devices"])


def rotor(cfg: dict, c: dict):
    """The SemiActiveRotor of case ``c`` (baseline solved)."""
    sa = make_rotor(cfg, c)
    sa.baseline()
    return sa


def load_tables(sa, res) -> dict:
    """1–5/rev amplitudes of total root loads, flexbeam root loads, damper forces and tip response
    (the layout of Tables 8.2b–e) of a result of ``sa``."""
    return load_paths(sa.cr, res).amplitudes()


def load_changes(new: dict, base: dict) -> dict:
    """% change of every entry of :func:`load_tables` against the baseline's (Tables 8.4–8.7)."""
    return {grp: {k: percent_change(v, base[grp][k]).tolist() for k, v in rows.items()}
            for grp, rows in new.items()}


def md_table(header: list, rows: list) -> str:
    """A Markdown table (cells formatted by the caller; ``|`` escaped)."""
    esc = lambda s: str(s).replace("|", "\\|")  # noqa: E731
    out = ["| " + " | ".join(esc(h) for h in header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(esc(c) for c in r) + " |" for r in rows]
    return "\n".join(out)
