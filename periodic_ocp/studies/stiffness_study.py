"""Running the discrete controllable stiffness studies (seed Ch. 6, Ch. 7, Appendix I): the cases of
a ``kind = "semi_active"`` problem file, resumable one case at a time, and the sweep points of the
flexure-stiffness and advance-ratio figures (Figs. 6.5–6.8, 7.7–7.10).

Every case runs through the one runner, :func:`~.runner.run_cases` (:func:`records_of`), so the
problem file alone defines the physics.  Each finished case is written to ``<out>/cases/<name>.json``
with its fingerprint at once: an interrupted study keeps what it finished and a second run continues
it.

Units: hub loads in the records are % of the steady thrust Fz0 and torque Mz0 (the seed's units);
``*_amp`` arrays are the nondimensional 4/rev amplitudes [Fx, Fy, Fz (m0Ω²R²), Mx, My, Mz (m0Ω²R³)];
root-load amplitudes are per harmonic 1…5/rev of [Sr, Sx, Sz (m0Ω²R²), Mφ, Mβ, Mζ (m0Ω²R³)].
"""
from __future__ import annotations

import time
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..core.fourier import harmonic_amplitudes
from .problem import RotorProblem
from .report import HUB
from .semi_active import make_rotor, run_case

__all__ = ["problem_dict", "load_config", "root_amplitudes", "records_of", "sweep_point", "jz_against"]


def problem_dict(path: str | Path) -> dict:
    """The problem file as a plain dict, its ``include`` files merged (a deep copy)."""
    return RotorProblem.load(path).data


def load_config(path: str | Path, changes: dict | None = None, cases: dict | None = None) -> RotorProblem:
    """The validated problem of a file with dotted-key ``changes`` (see
    :meth:`~.problem.RotorProblem.with_overrides`) and optionally a replacement ``cases`` table."""
    p = RotorProblem.load(path, changes or None)
    return p.with_overrides(cases=cases) if cases is not None else p


def root_amplitudes(root_harmonics: np.ndarray, n_max: int = 5) -> np.ndarray:
    """(6, n_max) amplitudes of the root loads from [a0, a1, b1, …] rows."""
    return harmonic_amplitudes(root_harmonics, n_max)


def records_of(problem: RotorProblem, out: Path, only=None, run: bool = True, log=print, executor=None,
               workers: int = 1) -> dict:
    """The study scripts' step: every case of ``problem`` (or those named in ``only``) through
    :func:`~.runner.run_cases` with records in ``out/cases``; returns ``{name: record dict}`` of the
    finished ones (``run=False``: only read them)."""
    from .runner import run_cases

    cases = [c for c in problem.cases if only is None or c.name in only]
    recs = run_cases(problem, cases, out=out, log=log, compute=run, executor=executor, workers=workers)
    return {k: r.to_dict() for k, r in recs.items() if r.ok}


# -- sweep points (Figs. 6.5–6.8, 7.7–7.10) -----------------------------------------------------------
@lru_cache(maxsize=4)
def _problem(path: str) -> RotorProblem:
    return RotorProblem.load(path)


def sweep_point(point: dict) -> dict:
    """One point of a flexure-stiffness or advance-ratio sweep (a top-level function for
    :func:`~periodic_ocp.studies.sweep.run_sweep`'s process pool).

    ``point``: ``problem`` (path), ``param`` ("EIy" | "EIz" | "GJ": the root-element (flexure)
    fraction, scaled by ``value``; "mu": the advance ratio ``value``), ``inputs`` ("flap+lag"),
    ``harmonics`` (e.g. "2,3"), ``Wu``, ``n_elements`` (0: the file's grid).
    Returns the uncontrolled and controlled (OCP and scaled T-matrix) 4/rev hub amplitudes
    (nondimensional), Jz against the point's own baseline, Ju, J, wall times and solve counts.
    """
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
    cfg = _problem(str(point["problem"])).with_overrides(changes, cases=cases).config
    t0 = time.perf_counter()
    sa = make_rotor(cfg, cfg["cases"][0])
    base = sa.baseline()
    out = dict(setup_s=time.perf_counter() - t0, Fz0=base.Fz0, Mz0=base.Mz0)
    out.update({f"base_{k}": v for k, v in zip(HUB, base.hub_np_amplitude())})
    for name, case in zip(("ocp", "tm"), cfg["cases"]):
        r = run_case(sa, case, lambda m: None)
        out.update({f"{name}_Jz": r.Jz, f"{name}_Ju": r.Ju, f"{name}_J": r.J, f"{name}_s": r.wall_time_s,
                    f"{name}_solves": r.response_solves, f"{name}_violation": sa.peak_violation(r.inputs)})
        out.update({f"{name}_{k}": v for k, v in zip(HUB, r.result.hub_np_amplitude())})
        if name == "ocp":
            out["ocp_status"] = r.info.get("status", "")
        out[f"{name}_inputs"] = " ".join(f"{i['device']}{i['harmonic']}:{i['amplitude_percent']:.1f}%@{i['phase_deg']:.0f}"
                                         for i in sa.inputs_report(r.inputs))
    return out




def jz_against(row: dict, prefix: str, ref: dict) -> float:
    """Jz of the amplitudes ``row[prefix_Fx…]`` against the reference amplitudes ``ref[base_Fx…]``
    (the seed's figures normalise every point by the nominal configuration's baseline, Jz = 100)."""
    return float((100.0 / 6.0) * sum((row[f"{prefix}_{k}"] / ref[f"base_{k}"]) ** 2 for k in HUB))
