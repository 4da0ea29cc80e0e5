"""Running the discrete controllable stiffness studies (seed Ch. 6, Ch. 7, Appendix I): the cases of
a ``kind = "semi_active"`` problem file, resumable one case at a time, and the sweep points of the
flexure-stiffness and advance-ratio figures (Figs. 6.5–6.8, 7.7–7.10).

Every case is run through :mod:`periodic_ocp.studies.semi_active` (``make_rotor``, ``run_case``,
``case_record``, ``verify``), so the problem file alone defines the physics.  Each finished case is
written to ``<out>/cases/<name>.json`` at once: an interrupted study keeps what it finished and a
second run continues it.

Units: hub loads in the records are % of the steady thrust Fz0 and torque Mz0 (the seed's units);
``*_amp`` arrays are the nondimensional 4/rev amplitudes [Fx, Fy, Fz (m0Ω²R²), Mx, My, Mz (m0Ω²R³)];
root-load amplitudes are per harmonic 1…5/rev of [Sr, Sx, Sz (m0Ω²R²), Mφ, Mβ, Mζ (m0Ω²R³)].
"""
from __future__ import annotations

import copy
import json
import time
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..config import load_problem, problem_from_dict
from ..core.fourier import harmonic_amplitudes
from .output import json_default
from .semi_active import case_record, make_rotor, read_problem, rotor_key, run_case, verify

__all__ = ["problem_dict", "override", "load_config", "root_amplitudes", "run_cases", "case_key",
           "sweep_point", "jz_against", "json_default"]


def problem_dict(path: str | Path) -> dict:
    """The problem file as a plain dict, its ``include`` files merged (a deep copy)."""
    return load_problem(path).to_dict()


def override(data: dict, changes: dict) -> dict:
    """A copy of ``data`` with dotted keys replaced, e.g. ``{"flight.mu": 0.25}``; a value that is a
    callable is applied to the old value (``{"blade.root_element.EIy": lambda v: 0.75 * v}``)."""
    out = copy.deepcopy(data)
    for key, value in changes.items():
        *path, last = key.split(".")
        t = out
        for k in path:
            t = t.setdefault(k, {})
        t[last] = value(t[last]) if callable(value) else value
    return out


def load_config(path: str | Path, changes: dict | None = None, cases: dict | None = None) -> dict:
    """The validated configuration of a problem file (``read_problem``), optionally with dotted-key
    ``changes`` and a replacement ``cases`` table."""
    data = override(problem_dict(path), changes or {})
    if cases is not None:
        data["cases"] = copy.deepcopy(cases)
    return read_problem(problem_from_dict(data, f"{path} (modified)" if changes or cases else str(path)))


def root_amplitudes(root_harmonics: np.ndarray, n_max: int = 5) -> np.ndarray:
    """(6, n_max) amplitudes of the root loads from [a0, a1, b1, …] rows."""
    return harmonic_amplitudes(root_harmonics, n_max)


case_key = rotor_key  # cases with equal keys share one SemiActiveRotor (the runner's grouping)


def _record(sa, case: dict, r, wall: float) -> dict:
    rec = case_record(sa, case, r)
    base = sa.baseline()
    rec.update(case_wall_time_s=wall, spec={k: list(v) for k, v in case["spec"].items()},
               hub_4p_amp=r.result.hub_np_amplitude(), baseline_hub_4p_amp=base.hub_np_amplitude(),
               root_amp=root_amplitudes(r.result.root_harmonics),
               baseline_root_amp=root_amplitudes(base.root_harmonics),
               Fz0=r.result.Fz0, Mz0=r.result.Mz0, baseline_Fz0=base.Fz0, baseline_Mz0=base.Mz0,
               stiffness_floor=None if case["unconstrained"] else sa.inputs[0].lower + 1.0,
               stiffness_cap=None if case["unconstrained"] else sa.inputs[0].upper,
               min_property_fraction=_extreme(sa, r.inputs, min), max_property_fraction=_extreme(sa, r.inputs, max))
    return rec


def _extreme(sa, inputs: dict, which) -> dict:
    """min/max over a dense ψ grid of P(ψ)/P̄ = 1 + m(ψ) per device."""
    psi = 2 * np.pi * np.arange(20000) / 20000
    return {c.name: float(which(1.0 + c.evaluate(inputs[c.name], psi, 2 * np.pi))) for c in sa.cr.controls}


def run_cases(cfg: dict, out: Path, log=print, only=None, run: bool = True) -> dict:
    """Run every case of ``cfg`` not yet in ``out/cases`` (or only the names in ``only``; with
    ``run=False`` only read the finished ones); return the records {name: record}.  One rotor per :func:`case_key`; each record gains the total case wall
    time (T-matrix seeding included; model build and baseline excluded, in ``setup_s``), root-load amplitudes, the baseline's, and the dense-grid range
    of every device property."""
    cdir = Path(out) / "cases"
    cdir.mkdir(parents=True, exist_ok=True)
    rotors: dict = {}
    records = {}
    todo = [c for c in cfg["cases"] if only is None or c["name"] in only]
    for i, case in enumerate(todo, 1):
        f = cdir / f"{case['name']}.json"
        if f.exists():
            records[case["name"]] = json.loads(f.read_text())
            log(f"[{i}/{len(todo)}] {case['name']}: already done ({f})")
            continue
        if not run:
            continue
        log(f"[{i}/{len(todo)}] {case['name']}: {case['method']} on {case['spec']}, Wu = {case['Wu']:g} ...")
        key = case_key(case)
        ts = time.perf_counter()
        if key not in rotors:
            rotors[key] = make_rotor(cfg, case)
            rotors[key].baseline()
        sa = rotors[key]
        setup = time.perf_counter() - ts
        t0 = time.perf_counter()
        r = run_case(sa, case, log)
        rec = _record(sa, case, r, time.perf_counter() - t0)
        rec["setup_s"] = setup  # model build + baseline trim, shared by the cases of one rotor
        if case["verify"]:
            rec["verification"] = verify(sa, r)
            if not rec["verification"]["verified"]:
                log(f"    WARNING: {case['name']} failed its independent verification: {rec['verification']}")
        f.write_text(json.dumps(rec, indent=1, default=json_default))
        records[case["name"]] = json.loads(f.read_text())
        log(f"    Jz = {r.Jz:.2f}, Ju = {r.Ju:.2f}, J = {r.J:.2f}; {r.wall_time_s:.1f} s "
            f"(case {rec['case_wall_time_s']:.1f} s), {r.response_solves} response solves")
    return records


# -- sweep points (Figs. 6.5–6.8, 7.7–7.10) -----------------------------------------------------------
@lru_cache(maxsize=4)
def _problem(path: str) -> str:
    return json.dumps(problem_dict(path))


def sweep_point(point: dict) -> dict:
    """One point of a flexure-stiffness or advance-ratio sweep (a top-level function for
    :func:`~periodic_ocp.studies.sweep.run_sweep`'s process pool).

    ``point``: ``problem`` (path), ``param`` ("EIy" | "EIz" | "GJ": the root-element (flexure)
    fraction, scaled by ``value``; "mu": the advance ratio ``value``), ``inputs`` ("flap+lag"),
    ``harmonics`` (e.g. "2,3"), ``Wu``, ``n_elements`` (0: the file's grid).
    Returns the uncontrolled and controlled (OCP and scaled T-matrix) 4/rev hub amplitudes
    (nondimensional), Jz against the point's own baseline, Ju, J, wall times and solve counts.
    """
    data = json.loads(_problem(str(point["problem"])))
    changes = {}
    if point["param"] == "mu":
        changes["flight.mu"] = float(point["value"])
    else:
        changes[f"blade.root_element.{point['param']}"] = lambda v: v * float(point["value"])
    if int(point.get("n_elements", 0)):
        changes["grid.n_elements"] = int(point["n_elements"])
    harm = [int(h) for h in str(point["harmonics"]).split(",")]
    spec = {d: harm for d in str(point["inputs"]).split("+")}
    cases = {"ocp": dict(method="ocp", inputs=spec, Wu=float(point["Wu"])),
             "tm": dict(method="tmatrix_scaled", inputs=spec, Wu=float(point["Wu"]))}
    data = override(data, changes)
    data["cases"] = cases
    cfg = read_problem(problem_from_dict(data, f"{point['problem']} ({point['param']} = {point['value']})"))
    t0 = time.perf_counter()
    sa = make_rotor(cfg, cfg["cases"][0])
    base = sa.baseline()
    out = dict(setup_s=time.perf_counter() - t0, Fz0=base.Fz0, Mz0=base.Mz0)
    out.update({f"base_{k}": v for k, v in zip(_HUB, base.hub_np_amplitude())})
    for name, case in zip(("ocp", "tm"), cfg["cases"]):
        r = run_case(sa, case, lambda m: None)
        out.update({f"{name}_Jz": r.Jz, f"{name}_Ju": r.Ju, f"{name}_J": r.J, f"{name}_s": r.wall_time_s,
                    f"{name}_solves": r.response_solves, f"{name}_violation": sa.peak_violation(r.inputs)})
        out.update({f"{name}_{k}": v for k, v in zip(_HUB, r.result.hub_np_amplitude())})
        if name == "ocp":
            out["ocp_status"] = r.info.get("status", "")
        out[f"{name}_inputs"] = " ".join(f"{i['device']}{i['harmonic']}:{i['amplitude_percent']:.1f}%@{i['phase_deg']:.0f}"
                                         for i in sa.inputs_report(r.inputs))
    return out


_HUB = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")


def jz_against(row: dict, prefix: str, ref: dict) -> float:
    """Jz of the amplitudes ``row[prefix_Fx…]`` against the reference amplitudes ``ref[base_Fx…]``
    (the seed's figures normalise every point by the nominal configuration's baseline, Jz = 100)."""
    return float((100.0 / 6.0) * sum((row[f"{prefix}_{k}"] / ref[f"base_{k}"]) ** 2 for k in _HUB))
