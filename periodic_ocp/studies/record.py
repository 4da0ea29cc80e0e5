"""One :class:`CaseRecord` schema for every method and chapter, written as JSON and as flat CSV.

Every record has every field (``None`` where it does not apply), whichever method, model adapter or
chapter produced it; :meth:`CaseRecord.to_dict` is the JSON form, :meth:`CaseRecord.csv_row` the flat
form (nested values become columns ``hub_Np_percent_Fx``, ``root_amp_Sr_2`` …; a list of inputs
becomes one text cell in the seed's ΔP_n sin(nψ + φ_n) form — never JSON in a cell).

Units: hub loads in % of the steady thrust Fz0 and torque Mz0 (``*_percent``) and nondimensional
(``*_amp``: forces m0Ω²R², moments m0Ω²R³), at the N_b/rev harmonic (``harmonic`` = ``n_blades``);
root-load amplitudes per 1…5/rev of [Sr, Sx, Sz, Mφ, Mβ, Mζ]; ``Jz``, ``Ju``, ``J`` as DESIGN.md
(uncontrolled Jz = 100).  The flap rotor's fields (``Jv`` = ZᵀZ of the 12 N/rev cos/sin hub loads,
second seed Eq. 9–11, ``Jv_baseline``, ``Jv_surrogate`` (the smooth actuator model's claim beside
the exact model's ``Jv``), ``hub_4p`` {Fx..Mz: N/rev amplitude, nondimensional} (issue 8's name),
``flap_power`` {P_t: Eq. 7 in m0Ω³R³, P_t_W: in W, per flap …}, ``flaps``, ``actuator``, ``voltage``
in V, ``status`` the solver's) are ``None`` for the semi-active devices.  ``info``: method-specific
detail (T-matrix history, β sensitivity, power budget).
"""
from __future__ import annotations

import csv
import json
import math
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np

from .output import json_default

__all__ = ["CaseRecord", "write_csv", "read_records", "write_json"]


@dataclass
class CaseRecord:
    # identity
    name: str
    kind: str
    method: str
    problem: str = ""
    fingerprint: str = ""
    error: str | None = None
    # objective (DESIGN.md; Eq. 3.4) and the flap rotor's (second seed, Eq. 9–11)
    Jz: float | None = None
    Ju: float | None = None
    J: float | None = None
    Jv: float | None = None
    Jv_baseline: float | None = None
    Jv_surrogate: float | None = None
    flap_power: dict | None = None
    # hub loads at the N_b/rev harmonic
    n_blades: int | None = None
    harmonic: int | None = None
    hub_4p: dict | None = None
    hub_Np_percent: dict | None = None
    baseline_hub_Np_percent: dict | None = None
    hub_Np_amp: list | None = None
    baseline_hub_Np_amp: list | None = None
    Fz0: float | None = None
    Mz0: float | None = None
    baseline_Fz0: float | None = None
    baseline_Mz0: float | None = None
    root_amp: list | None = None
    baseline_root_amp: list | None = None
    # inputs and limits
    spec: dict | None = None
    inputs: list | None = None
    coefficients: dict | None = None
    unscaled_inputs: list | None = None
    scale: float | None = None
    limit: float | None = None
    Wu: float | None = None
    device_limits: list | None = None
    stiffness_floor: float | None = None
    stiffness_cap: float | None = None
    min_property_fraction: dict | None = None
    max_property_fraction: dict | None = None
    peak_violation: float | None = None
    flaps: list | None = None
    actuator: str | None = None
    voltage: list | None = None
    # cost and checks
    status: str | None = None
    solver: dict | None = None
    response_solves: int | None = None
    wall_time_s: float | None = None
    case_wall_time_s: float | None = None
    setup_s: float | None = None
    trim: dict | None = None
    verification: dict | None = None
    #: the kind's own record where the shared fields do not cover it (``isolator``: support-force
    #: harmonics, steady-state samples; ``rotor``: trim, Fz0 in lb, root-load harmonics, reference)
    details: dict | None = None
    #: method diagnostics beyond the shared fields (flap rotor: Jv ratio, the 12 hub-load components Z)
    info: dict | None = None

    def to_dict(self) -> dict:
        """The JSON form (numpy values converted)."""
        return json.loads(json.dumps(asdict(self), default=json_default))

    @classmethod
    def from_dict(cls, d: dict) -> "CaseRecord":
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(d) - names)
        if unknown:
            raise ValueError(f"record {d.get('name')!r}: unknown fields {unknown}")
        return cls(**d)

    def csv_row(self) -> dict:
        """The flat form: one scalar per column."""
        row: dict = {}
        for k, v in self.to_dict().items():
            _flatten(row, k, v)
        return row

    @property
    def ok(self) -> bool:
        return self.error is None


def _flatten(row: dict, key: str, v) -> None:
    if isinstance(v, dict):
        for k, x in v.items():
            _flatten(row, f"{key}_{k}", x)
    elif isinstance(v, list) and v and all(isinstance(x, dict) and "device" in x for x in v):
        row[key] = "; ".join(_input_text(x) for x in v)
    elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
        row[key] = "; ".join(" ".join(f"{a}={_cell(b)}" for a, b in x.items()) for x in v)
    elif isinstance(v, list):
        for i, x in enumerate(v, 1):
            _flatten(row, f"{key}_{i}", x)
    else:
        row[key] = _cell(v)


def _input_text(x: dict) -> str:
    if "harmonic" in x and "amplitude_percent" in x:
        return f"{x['device']} {x['harmonic']}/rev {x['amplitude_percent']:.6g}% {x['phase_deg']:.6g}deg"
    return " ".join(f"{a}={_cell(b)}" for a, b in x.items())


def _cell(v):
    if v is None:
        return ""
    if isinstance(v, float) and not math.isfinite(v):
        return str(v)
    return v


def write_json(records: dict, path: Path) -> Path:
    """``{name: record}`` to one JSON file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({k: r.to_dict() for k, r in records.items()}, indent=1, default=json_default) + "\n")
    return path


def write_csv(records, path: Path) -> Path:
    """Records (an iterable or ``{name: record}``) to one flat CSV, columns in schema order."""
    recs = list(records.values()) if isinstance(records, dict) else list(records)
    rows = [r.csv_row() for r in recs]
    header: list = []
    for row in rows:
        header += [k for k in row if k not in header]
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, header)
        w.writeheader()
        w.writerows(rows)
    return path


def read_records(directory: Path) -> dict:
    """``{name: CaseRecord}`` of the ``*.json`` records a run wrote to ``directory``."""
    out = {}
    for f in sorted(Path(directory).glob("*.json")):
        d = json.loads(f.read_text())
        d.pop("_fingerprint", None)
        out[d["name"]] = CaseRecord.from_dict(d)
    return out


def amplitudes(x) -> list:
    return np.asarray(x, float).tolist()
