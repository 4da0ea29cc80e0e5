"""Helpers of the Ch. 8 controllable-damper studies (scripts/ch8_*.py): problem variants, the
model of a case, and the load tables of Tables 8.2–8.12.

Every variant is a :class:`~.problem.RotorProblem` made by ``with_overrides`` of the problem *data*
(validated again), never an edit of a validated configuration; cases are :class:`~.case.Case`
objects (:meth:`Case.make`), so a script's case has every field the runner reads.

Seed numbers quoted by the scripts come from ``seeds/000_3a89ad2f61321e1a.txt`` Ch. 8 (free-wake
inflow; ours is Drees).  Loads are nondimensional (forces m0Ω²R², moments m0Ω²R³), the units of the
Ch. 8 tables (RECONSTRUCTED_DATA.md).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..rotor.device_loads import load_paths, percent_change
from ..rotor.devices import Damper, damping_ratios
from .case import Case
from .problem import RotorProblem
from .report import md_table
from .semi_active import ADAPTER

__all__ = ["load_config", "case", "with_damper", "with_mu", "rotor", "load_tables", "load_changes",
           "md_table", "damping_of"]

FLAP_LAG = {"flap_damper": [2, 3], "lag_damper": [2, 3]}
LAG = {"lag_damper": [2, 3]}
_ELEMENT_KEYS = ("mass", "EIy", "EIz", "GJ", "km1", "km2")


def load_config(problem: str | Path, elements: int | None = None, mode_set: str | None = None) -> RotorProblem:
    """A semi-active problem file with optional grid / mode-set overrides (development runs:
    ``elements=24, mode_set="2F/2L/2T"``)."""
    changes = {}
    if elements:
        changes["grid.n_elements"] = int(elements)
    if mode_set:
        changes["model.mode_set"] = mode_set
    return RotorProblem.load(problem, changes or None)


case = Case.make  # a case in code: case("ocp", FLAP_LAG, 0.8, generations=5)


def _damper(problem: RotorProblem, name: str) -> Damper:
    devices = problem.config["devices"]
    d = next((d for d in devices if d.name == name), None)
    if not isinstance(d, Damper):
        raise ValueError(f"no damper {name!r} in the problem ({[d.name for d in devices]})")
    return d


def with_damper(problem: RotorProblem, name: str, *, alpha_deg: float | None = None,
                offset_chords: float | None = None, size: float | None = None,
                radius: float | None = None) -> RotorProblem:
    """A variant of ``problem`` with damper ``name`` re-mounted or re-sized (seed §8.2.2, Figs. 8.7–8.10).

    Parameters
    ----------
    alpha_deg : mounting angle α [deg] (Fig. 8.7)
    offset_chords : offset e [chords] (Fig. 8.8)
    size : C̄ as a multiple of its nominal value (Fig. 8.10)
    radius : attachment station L [R] (Fig. 8.9).  The seed's damper loads act at a FEM node
        (§2.3.2); both Table 8.1 dampers sit on the 0.2R node, so ``radius`` is inserted into
        ``blade.nodes`` (the element containing L split in two, same properties) and only this
        damper moves to it — the mesh then has one element more than the nominal blade (a small
        change: the published frequencies are 5-element values, RECONSTRUCTED_DATA.md)

    Every damper keeps the nominal C̄ of the Table 8.1 sizing (``damping`` replaces
    ``target_damping_ratio`` in the data) unless ``size`` is given: the same damper mounted
    differently (assumption: the seed does not say whether it re-sized the damper in Figs. 8.7–8.9).
    """
    d = _damper(problem, name)
    dev = f"devices.{name}"
    changes: dict = {}
    if any(v is not None for v in (alpha_deg, offset_chords, size, radius)):
        for x in problem.config["devices"]:   # pin every damper's nominal sizing
            if isinstance(x, Damper):
                changes.update({f"devices.{x.name}.damping": float(x.damping),
                                f"devices.{x.name}.target_damping_ratio": None, f"devices.{x.name}.sizing": None})
    if alpha_deg is not None:
        changes[f"{dev}.alpha_deg"] = float(alpha_deg)
    if offset_chords is not None:
        changes[f"{dev}.offset_chords"] = float(offset_chords)
    if size is not None:
        if not size > 0:
            raise ValueError(f"size must be > 0, got {size}")
        changes[f"{dev}.damping"] = float(d.damping * size)
    if radius is not None:
        changes.update(_attachment_changes(problem, name, float(radius)))
    return problem.with_overrides(changes)


def _attachment_changes(problem: RotorProblem, name: str, radius: float) -> dict:
    nodes = np.asarray(problem.config["blade"].props.nodes, float)
    if not nodes[0] < radius < 1.0:
        raise ValueError(f"radius {radius} must lie inside the blade ({nodes[0]}, 1)")
    data = problem.data
    changes: dict = {f"devices.{name}.radius": radius, f"devices.{name}.node": None}
    if np.any(np.isclose(nodes, radius, rtol=0, atol=1e-12)):
        return changes
    e = int(np.searchsorted(nodes, radius)) - 1            # element split at radius
    blade = data["blade"]
    changes["blade.nodes"] = np.insert(nodes, e + 1, radius).tolist()
    changes["blade.n_elements"] = None
    for k in _ELEMENT_KEYS:
        if isinstance(blade.get(k), list):
            changes[f"blade.{k}"] = blade[k][:e + 1] + blade[k][e:]
    for other, t in data.get("devices", {}).items():
        if "element" in t and int(t["element"]) >= e:
            raise ValueError(f"splitting element {e} would change root-element device {other!r}")
        if other != name and "node" in t and int(t["node"]) >= e + 1:
            changes[f"devices.{other}.node"] = int(t["node"]) + 1
    return changes


def with_mu(problem: RotorProblem, mu: float) -> RotorProblem:
    """A variant of ``problem`` at advance ratio ``mu``."""
    return problem.with_overrides({"flight.mu": float(mu)})


def damping_of(problem: RotorProblem) -> dict:
    """Modal damping ratios of the first flap and lag modes (Table 8.1: 8 %, 11 %) of the blade."""
    cfg = problem.config
    return damping_ratios(cfg["blade"].fem, cfg["devices"])


def rotor(problem: RotorProblem, c: Case):
    """The SemiActiveRotor of case ``c`` (baseline solved): the runner's model of that case."""
    return ADAPTER.build(problem, c)


def load_tables(sa, res) -> dict:
    """1–5/rev amplitudes of total root loads, flexbeam root loads, damper forces and tip response
    (the layout of Tables 8.2b–e) of a result of ``sa``."""
    return load_paths(sa.cr, res).amplitudes()


def load_changes(new: dict, base: dict) -> dict:
    """% change of every entry of :func:`load_tables` against the baseline's (Tables 8.4–8.7)."""
    return {grp: {k: percent_change(v, base[grp][k]).tolist() for k, v in rows.items()}
            for grp, rows in new.items()}
