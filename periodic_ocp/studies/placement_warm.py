"""Warm starts of the free-wake placement points from the centre point's converged baseline.

The flap stations change the uncontrolled rotor only through the flap mass (δ = 0 at the baseline),
so every CCD point's baseline wake ↔ trim iteration (:meth:`~periodic_ocp.rotor.flap_rotor.FlapRotor.baseline`)
can start from the centre point's converged one — its inflow field, wake geometry and trimmed
solution (the first solve's initial guess) — instead of the Drees field and the prescribed wake
(the placement issue's "each point warm-started from its neighbour").  The converged answer is the
same fixed point to within the coupling tolerance (tests/test_placement_warm.py).

The centre's worker writes the start to a file (:func:`save_start`, a pickle; the Solution without
its compiled problem) named by :func:`start_key` — the points' physics fingerprint, the centre's
stations, μ and actuator — in ``out/warm_start/``; the other points' cases name that file and key in
their ``extra`` (so a warm record's fingerprint differs from a cold one's), and their workers read it
(:func:`load_start`).  A warm start that does not converge falls back to the cold start
(:func:`warm_baseline`); the record's ``details["warm_start"]`` says which happened.
"""
from __future__ import annotations

import copy
import hashlib
import pickle
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["BaselineStart", "start_key", "start_file", "save_start", "load_start", "warm_baseline", "WARM_DIR"]

#: the directory of the stored starts inside a study's ``out``
WARM_DIR = "warm_start"


@dataclass
class BaselineStart:
    """A converged free-wake baseline to start a neighbour's coupling from."""

    field: np.ndarray       # the inflow field's coefficients (InflowField.data)
    wake: object            # the converged WakeSolution
    solution: object        # the trimmed Solution (``problem`` dropped: not picklable, not needed)
    source: dict            # where it came from: stations, mu, outer iterations, key


def start_key(points_fingerprint: str, stations, mu: float, actuator: str = "linear") -> str:
    """SHA-1 naming the start of the rotor at ``stations`` (the centre) on the points' physics."""
    s = ",".join(f"{float(v):.7f}" for v in stations)
    return hashlib.sha1(f"{points_fingerprint}:warm:{s}:{float(mu):.6f}:{actuator}".encode()).hexdigest()


def start_file(out, key: str) -> Path:
    """The start's file in a study directory (absolute: pool workers read it)."""
    return (Path(out) / WARM_DIR / f"{key}.pkl").resolve()


def save_start(fr, path, source: dict) -> None:
    """Write the converged baseline of the free-wake FlapRotor ``fr`` to ``path`` (atomically)."""
    b = fr.baseline()
    sol = copy.copy(b.rotor.solution)
    sol.problem = None
    st = BaselineStart(field=np.array(fr._baseline_field, float), wake=fr._baseline_wake, solution=sol,
                       source=dict(source, baseline_outer_iterations=fr.wake_info["baseline"]["outer_iterations"]))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(f".{id(st)}.tmp")
    tmp.write_bytes(pickle.dumps(st))
    tmp.replace(path)


def load_start(path) -> BaselineStart:
    """The stored start at ``path``; a missing or unreadable file raises FileNotFoundError / ValueError."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"warm start {path} missing (the centre point's baseline)")
    try:
        st = pickle.loads(path.read_bytes())
    except Exception as exc:   # a truncated file
        raise ValueError(f"warm start {path} unreadable: {type(exc).__name__}: {exc}") from exc
    if not isinstance(st, BaselineStart):
        raise ValueError(f"warm start {path}: not a BaselineStart")
    return st


def warm_baseline(fr, path, key: str) -> dict:
    """Solve the baseline of ``fr`` from the start at ``path``; on a missing start or a coupling that
    does not converge from it, reset and solve it cold.  Returns the record's ``warm_start`` entry."""
    from ..core.solver import SolveError

    try:
        st = load_start(path)
    except (FileNotFoundError, ValueError) as exc:
        fr.baseline()
        return dict(warm=False, key=key, fallback=f"cold start: {exc}"[:300])
    try:
        fr.baseline(warm=st)
    except SolveError as exc:   # not converged from the warm start: the cold start decides
        fr._baseline = None
        fr.wake_info.pop("baseline", None)
        fr.baseline()
        return dict(warm=False, key=key, source=st.source, fallback=f"cold start: {type(exc).__name__}: {exc}"[:300])
    return dict(warm=True, key=key, source=st.source)
