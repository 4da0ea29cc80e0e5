"""Root-element stiffness studies of seed 000 (Ch. 4 sensitivity, Ch. 5 optimal control): the
pieces the sweep scripts share.

The blade is the uniform blade of Table H.1 with the root element's flap, lag and torsion stiffness
varied as EI(ψ) = EI_root [1 + Σn ΔEI_n sin(nψ + φn)] (Eq. 2.12–2.13;
``problems/data/blade_uniform_root_element.toml``).  A point of a sweep is a trimmed periodic
response with the modulation fixed (:meth:`~periodic_ocp.rotor.semi_active.SemiActiveRotor.evaluate`);
its record holds the 4/rev hub loads in % of the baseline (the seed's Figs. 4.1–4.9 axis: 100 =
uncontrolled), in % of Fz0/Mz0 (Table 4.1a units), Jz, and the 1…5/rev amplitudes of the six root
loads (Tables 4.1b, 4.3–4.5; nondimensional, m0Ω²R² and m0Ω²R³).

Models are built once per process (:func:`fixed_input_rotor`, :func:`optimal_control_rotor` are
cached), so the top-level point functions can run in a :func:`~.sweep.run_sweep` process pool.

Phase convention (DESIGN.md, Eq. 2.12): a harmonic ΔP sin(nψ + φ) has cos/sin coefficients
(ΔP sin φ, ΔP cos φ) (:func:`~periodic_ocp.rotor.semi_active.from_seed_form`).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..core.fourier import harmonic_amplitudes

from ..rotor.hub_loads import HUB_COMPONENTS
from ..rotor.semi_active import SemiActiveRotor, device_inputs, from_seed_form
from ..rotor.coupled import ROOT_LOADS  # rotating root loads, Table 4.1b rows
from .problem import RotorProblem
from .semi_active import rotor_args

__all__ = ["ROOT_LOADS", "FAMILY_DEVICE", "SENSITIVITY_HARMONICS", "load_config",
           "ReferencedRotor", "fixed_input_rotor", "single_harmonic_inputs", "root_amplitudes",
           "response_record", "sensitivity_point", "verified_sensitivity_point", "contour_point", "optimal_control_rotor",
           "frequencies", "control_sweep_point", "multistart_point", "parse_spec", "SolvedPoint",
           "nearest_solved", "modal_projection", "mapped_solution"]

#: device names of data/blade_uniform_root_element.toml by stiffness family (Eq. 2.12)
FAMILY_DEVICE = {"flap": "flap_root", "lag": "lag_root", "torsion": "torsion_root"}
FAMILY_PROPERTY = {"flap": "EIy", "lag": "EIz", "torsion": "GJ"}
#: harmonics of the Ch. 4 sensitivity study (§4.1: 1/rev … 5/rev)
SENSITIVITY_HARMONICS = (1, 2, 3, 4, 5)


# -- configuration ------------------------------------------------------------------------------
def load_config(problem: str | Path, n_elements: int | None = None, mu: float | None = None,
                family: str | None = None, factor: float = 1.0) -> dict:
    """The validated configuration of a problem file (:class:`~.problem.RotorProblem`), optionally with
    another number of grid elements (development runs), advance ratio, or the whole blade's ``family``
    ("flap" EIy, "lag" EIz, "torsion" GJ) stiffness × ``factor`` (the baseline-stiffness sweeps of
    §5.4, Figs. 5.6–5.8: a change of the blade data; the root-element devices take their unit matrices
    from the blade, so ΔEI stays a fraction of the scaled baseline)."""
    changes = {}
    if n_elements is not None:
        changes["grid.n_elements"] = int(n_elements)
    if mu is not None:
        changes["flight.mu"] = float(mu)
    if family is not None and factor != 1.0:
        f = float(factor)
        changes[f"blade.{FAMILY_PROPERTY[family]}"] = lambda v: [x * f for x in v] if isinstance(v, list) else v * f
    return RotorProblem.load(problem, changes or None).config


#: Off-nominal sweeps (Figs. 5.6–5.9) report Jz on the nominal rotor's scale ("the vibration index
#: (without cyclic stiffness variation) initially increases by 30 %"): SemiActiveRotor's
#: ``reference_amp`` carries the nominal rotor's 4/rev amplitudes.
ReferencedRotor = SemiActiveRotor


# -- fixed-input points (Ch. 4, Fig. 5.1) ---------------------------------------------------------
@lru_cache(maxsize=4)
def fixed_input_rotor(problem: str, n_elements: int | None = None, mu: float | None = None) -> SemiActiveRotor:
    """The rotor of ``problem`` with every root-element device controllable at 1…5/rev, for
    evaluations with the inputs fixed (no limits: fixed inputs are evaluated, not constrained).
    Cached per process; the baseline is solved on construction."""
    cfg = load_config(problem, n_elements, mu)
    spec = {d.name: list(SENSITIVITY_HARMONICS) for d in cfg["devices"]}
    ins = device_inputs(cfg["devices"], spec, damping_limit=None, stiffness_floor=None)
    sa = SemiActiveRotor(rotor_args(cfg), ins)
    sa.baseline()
    return sa


def single_harmonic_inputs(sa: SemiActiveRotor, device: str, harmonic: int, amplitude_percent: float,
                           phase_deg: float) -> dict:
    """Inputs of ``sa`` with one harmonic ΔP sin(nψ + φ) on ``device`` (Eq. 2.12), all else zero."""
    inputs = sa.zero()
    control = {c.name: c for c in sa.cr.controls}[device]
    k = control.harmonics.index(int(harmonic))
    inputs[device][2 * k:2 * k + 2] = from_seed_form([amplitude_percent], [phase_deg])
    return inputs


def root_amplitudes(res) -> np.ndarray:
    """(6, 5) amplitudes of the 1…5/rev harmonics of the root loads Sr, Sx, Sz, Mφ, Mβ, Mζ."""
    return harmonic_amplitudes(res.root_harmonics, 5)


def response_record(sa: SemiActiveRotor, res) -> dict:
    """Flat record of a response: ``{k}`` 4/rev hub load k in % of its baseline (Figs. 4.1–4.9),
    ``{k}_pF0`` in % of Fz0 / Mz0 (Table 4.1a), ``Jz``, ``{load}_{n}`` root-load amplitudes."""
    base = sa.baseline()
    amp, amp0 = res.hub_np_amplitude(), base.hub_np_amplitude()
    rec = {k: float(100.0 * amp[i] / amp0[i]) for i, k in enumerate(HUB_COMPONENTS)}
    rec.update({f"{k}_pF0": v for k, v in res.hub_np_percent().items()})
    rec["Jz"] = sa.Jz(res)
    R = root_amplitudes(res)
    for i, name in enumerate(ROOT_LOADS):
        for n in range(5):
            rec[f"{name}_{n + 1}"] = float(R[i, n])
    rec["status"] = res.solution.stats.status
    return rec


def sensitivity_point(point: dict) -> dict:
    """A Ch. 4 sweep point: ``problem``, ``n_elements`` (0 = the file's), ``mu``, ``family`` (flap |
    lag | torsion), ``harmonic``, ``amplitude`` [% of baseline stiffness], ``phase`` [deg]."""
    sa = fixed_input_rotor(str(point["problem"]), int(point["n_elements"]) or None, float(point["mu"]))
    dev = FAMILY_DEVICE[point["family"]]
    inputs = single_harmonic_inputs(sa, dev, int(point["harmonic"]), float(point["amplitude"]),
                                    float(point["phase"]))
    return response_record(sa, sa.evaluate(inputs))


def verified_sensitivity_point(point: dict) -> dict:
    """:func:`sensitivity_point` plus the independent checks of :func:`~.semi_active.verify` (re-solve,
    Newton shooting by time marching): columns ``resolve_rel_diff``, ``shooting_rel_diff``,
    ``floquet_max_abs``, ``verified``."""
    from .semi_active import verify

    sa = fixed_input_rotor(str(point["problem"]), int(point["n_elements"]) or None, float(point["mu"]))
    dev = FAMILY_DEVICE[point["family"]]
    inputs = single_harmonic_inputs(sa, dev, int(point["harmonic"]), float(point["amplitude"]),
                                    float(point["phase"]))
    t0 = time.perf_counter()
    res = sa.evaluate(inputs)
    rec = response_record(sa, res)
    v = verify(sa, sa.control_result("fixed", inputs, res, 1, time.perf_counter() - t0))
    rec.update({k: v.get(k, float("nan")) for k in ("resolve_rel_diff", "shooting_rel_diff", "floquet_max_abs")})
    rec["verified"] = bool(v["verified"])
    return rec


def contour_point(point: dict) -> dict:
    """A point of the Fig. 5.1 grid: ``problem``, ``n_elements``, ``mu``, ``family``, ``harmonic`` and
    the modulation's cos/sin coefficients ``cos``, ``sin`` (fractions of the baseline stiffness)."""
    sa = fixed_input_rotor(str(point["problem"]), int(point["n_elements"]) or None, float(point["mu"]))
    dev = FAMILY_DEVICE[point["family"]]
    inputs = sa.zero()
    c = {c.name: c for c in sa.cr.controls}[dev]
    k = c.harmonics.index(int(point["harmonic"]))
    inputs[dev][2 * k:2 * k + 2] = [float(point["cos"]), float(point["sin"])]
    rec = response_record(sa, sa.evaluate(inputs))
    return {k: rec[k] for k in ("Jz",) + tuple(HUB_COMPONENTS) + ("status",)}


# -- optimal control at off-nominal configurations (Figs. 5.6–5.9) --------------------------------
@lru_cache(maxsize=2)
def _nominal_reference(problem: str, n_elements: int | None) -> tuple:
    """4/rev amplitudes of the nominal rotor at the problem's advance ratio (Jz = 100 there)."""
    return tuple(fixed_input_rotor(problem, n_elements, None).baseline_amp.tolist())


def optimal_control_rotor(problem: str, n_elements: int | None, spec: dict, Wu: float, family: str | None = None,
                          factor: float = 1.0, mu: float | None = None, one_off: bool = False) -> ReferencedRotor:
    """The rotor of ``problem`` (limits of its ``[limits]``) with the blade's ``family`` stiffness ×
    ``factor`` at advance ratio ``mu``, inputs ``spec`` ({device: harmonics}) and weight Wu, Jz on the
    nominal rotor's scale (:class:`ReferencedRotor`).  ``one_off``: a model used for a few solves only
    (a sweep point: its blade data, hence its node functions, are its own) — the per-node derivatives
    run on CasADi's virtual machine instead of ``"auto"``'s C compilation, which would generate ~2 s
    of C and start a background compiler (minutes of a shared core) for a library no other point loads."""
    cfg = load_config(problem, n_elements, mu, family, factor)
    if one_off and cfg["solver"].derivatives == "auto":
        cfg = dict(cfg, solver=replace(cfg["solver"], derivatives="nodes"))
    lim = cfg["limits"]
    ins = device_inputs(cfg["devices"], spec, damping_limit=lim["damping"], stiffness_floor=lim["stiffness_floor"],
                        stiffness_cap=lim["stiffness_cap"])
    ref = np.array(_nominal_reference(problem, n_elements))
    return ReferencedRotor(rotor_args(cfg), ins, Wu=Wu, reference_amp=ref)


def frequencies(sa: SemiActiveRotor) -> dict:
    """First rotating natural frequency [/rev] of each family of the rotor's modal basis."""
    b = sa.cr.basis
    return {f"nu_{fam}": float(b.frequencies[b.modes.indices(fam)[0]]) for fam in ("flap", "lag", "torsion")}


def parse_spec(text: str) -> dict:
    """"dev:2,3;dev:3" → {dev: [2, 3], dev: [3]} (the input sets of sweep points)."""
    spec = {}
    for part in str(text).split(";"):
        dev, h = part.split(":")
        spec[dev.strip()] = [int(n) for n in h.split(",")]
    return spec


@lru_cache(maxsize=2)
def _nominal_control_rotor(problem: str, n_elements: int | None, spec: str, Wu: float) -> ReferencedRotor:
    return optimal_control_rotor(problem, n_elements, parse_spec(spec), Wu)


def multistart_point(point: dict) -> dict:
    """One start of an OCP multistart at the nominal rotor: inputs ``spec`` with weight ``Wu``, the
    initial coefficients drawn uniformly in ±``radius`` (fractions of the baseline stiffness; scaled into
    the limits) by the generator seeded with ``start``.  Columns Jz, Ju, J, status, iterations, wall time
    and ``optimum``, the answer in the seed's amplitude/phase form (text)."""
    sa = _nominal_control_rotor(str(point["problem"]), int(point["n_elements"]) or None, str(point["spec"]),
                                float(point["Wu"]))
    sa.baseline()
    u0 = np.random.default_rng(int(point["start"])).uniform(-1.0, 1.0, sa.n_params) * float(point["radius"])
    r = sa.solve_ocp(seed=sa.split(u0))
    rec = dict(Jz=r.Jz, Ju=r.Ju, J=r.J, status=r.info.get("status"), iterations=r.info.get("iterations"),
               wall_s=r.wall_time_s)
    # one text column (the input sets differ between points and a sweep CSV has one header)
    rec["optimum"] = "; ".join(f"{i['harmonic']}/rev {i['device']} {i['amplitude_percent']:.1f} % / "
                               f"{wrap_phase(i['phase_deg']):.0f} deg" for i in sa.inputs_report(r.inputs))
    return rec


# -- neighbour warm starts of the sweep points ---------------------------------------------------
@dataclass
class SolvedPoint:
    """What a solved sweep point leaves for its neighbours in this process: its place in the sweep
    (family, stiffness factor, μ), the FE mode shapes of its basis, its baseline and its OCP optimum
    (the baseline start)."""

    family: str
    factor: float
    mu: float
    shapes: np.ndarray
    baseline: object
    ocp: object


#: per process, {(problem, n_elements, spec, Wu): [SolvedPoint, …]} — the sweep points solved here
_SOLVED: dict = {}


def nearest_solved(key: tuple, family: str, factor: float, mu: float) -> SolvedPoint | None:
    """The solved point of sweep ``key`` nearest to (family, factor, μ): the same family or the
    nominal blade ("none"; for a nominal-blade point any family), distance |Δfactor| + 4 |Δμ| (a sweep
    step of either is ≈ 0.1)."""
    cands = [s for s in _SOLVED.get(key, ()) if family == "none" or s.family in (family, "none")]
    if not cands:
        return None
    return min(cands, key=lambda s: abs(s.factor - factor) + 4.0 * abs(s.mu - mu))


def modal_projection(cr, shapes_old: np.ndarray) -> np.ndarray:
    """T = Φᵀ M Φ_old: the modal coordinates of another basis of the same blade mesh in ``cr``'s basis
    (mass-weighted projection; ΦᵀMΦ = I, so T = I for an equal basis and a mode whose sign flipped
    gets −1).  M is the FE mass matrix with the devices at their nominal values."""
    from ..rotor.devices import total_matrices

    M = total_matrices(cr.fem, cr.devices)[0]
    return cr.basis.modes.shapes.T @ (M @ shapes_old)


def mapped_solution(sol, cr, T: np.ndarray):
    """A start for ``cr``'s NLP from a neighbouring rotor's solution ``sol``: its modal states (X0, Xc,
    XD: [q; q̇] per point) projected by T, every other block (hub-frame outputs and their Fourier
    accumulators, trim, inflow, inputs) as it is."""
    if cr.ocp._built is None:
        cr.ocp.build()
    b = cr.ocp._built
    w = np.asarray(sol._w, float).copy()
    nx = cr.ocp.nx
    B = np.eye(nx)
    B[:2 * T.shape[0], :2 * T.shape[0]] = np.kron(np.eye(2), T)  # states beyond [q; q̇] as they are
    for blk in ("X0", "Xc", "XD"):
        if blk not in b.wsl:   # XD is a block only with lifted state derivatives (PeriodicOCP.lift_derivatives)
            continue
        sl = b.wsl[blk]
        X = w[sl].reshape(nx, -1, order="F")
        w[sl] = (B @ X).ravel(order="F")
    return replace(sol, _w=w, _lam_x=None, _lam_g=None)


def _warm(solve, cold):
    """``solve()`` from a neighbour's start; on a failed solve ``cold()`` (the start of a lone point)."""
    from ..core.solver import SolveError

    try:
        return solve(), True
    except SolveError:
        return cold(), False


def control_sweep_point(point: dict) -> dict:
    """A point of the Figs. 5.6–5.9 sweeps: the uncontrolled Jz, the scaled one-step T-matrix and the
    OCP (started from the baseline and from the T-matrix answer; the better is kept) for inputs
    ``spec`` (a string "dev:2,3;dev:2,3") with weight ``Wu``, at ``family`` stiffness × ``factor``
    and advance ratio ``mu``; all Jz on the nominal rotor's scale.

    Warm start from the nearest point this process solved (:func:`nearest_solved`; ``point["warm"]``
    false: none): the baseline trim from its baseline and the baseline-start OCP from its OCP optimum,
    the modal states mapped by :func:`modal_projection` (the bases differ); a start that fails is
    re-solved cold.  Measured at 36 elements (column ``warm_start`` names the neighbour): the same Jz, T-matrix
    and OCP optimum to ≤ 1e-8, the baseline trim 2 instead of 3 + 3 iterations, the OCP 6 instead of 9."""
    spec = parse_spec(point["spec"])
    fam = point["family"] if point["family"] in FAMILY_DEVICE else None
    factor, mu = float(point["factor"]), float(point["mu"])
    sa = optimal_control_rotor(str(point["problem"]), int(point["n_elements"]) or None, spec, float(point["Wu"]),
                               fam, factor, mu, one_off=True)
    t0 = time.perf_counter()
    key = (str(point["problem"]), int(point["n_elements"]), str(point["spec"]), float(point["Wu"]))
    near = nearest_solved(key, point["family"], factor, mu) if point.get("warm", True) else None
    T = modal_projection(sa.cr, near.shapes) if near is not None else None
    warm = dict(baseline=False, ocp=False)
    if near is not None:
        base, warm["baseline"] = _warm(lambda: sa.baseline(mapped_solution(near.baseline.solution, sa.cr, T)),
                                       sa.baseline)
    else:
        base = sa.baseline()
    rec = dict(frequencies(sa), Jz_uncontrolled=sa.Jz(base))
    rec.update({f"{k}_pF0_uncontrolled": v for k, v in base.hub_np_percent().items()})
    # the T-matrix perturbations start from this point's own baseline, as for a lone point: started
    # from the neighbour's responses (baseline + its change) they converge in 1 Newton iteration instead
    # of 2, but the identification then moves Jz_tmatrix by up to 3e-5 (12 elements; the response
    # tolerance divided by δ = 0.05 and amplified by the inversion) for ≈ 0.05 s CPU per solve
    tm = sa.tmatrix(delta=0.05, scaled=True)
    rec.update(Jz_tmatrix=tm.Jz, Ju_tmatrix=tm.Ju, tmatrix_solves=tm.response_solves, tmatrix_s=tm.wall_time_s)
    if near is not None:
        first, warm["ocp"] = _warm(lambda: sa.solve_ocp(initial=mapped_solution(near.ocp, sa.cr, T)), sa.solve_ocp)
    else:
        first = sa.solve_ocp()
    starts = [first]
    try:
        starts.append(sa.solve_ocp(seed=tm.inputs))
    except Exception:  # the baseline start stands; recorded as a one-start spread
        pass
    best = min(starts, key=lambda r: r.J)
    psi = np.linspace(0.0, 2 * np.pi, 4001)
    again = sa.evaluate(best.inputs)
    a0, a1 = best.result.hub_np_amplitude(), again.hub_np_amplitude()
    rec.update(Jz_ocp=best.Jz, Ju_ocp=best.Ju, J_ocp=best.J, ocp_s=sum(r.wall_time_s for r in starts),
               ocp_starts=len(starts), ocp_J_spread=max(r.J for r in starts) - best.J,
               ocp_status=best.info.get("status"), resolve_rel_diff=float(np.max(np.abs(a1 - a0)) / np.max(a0)),
               limit_violation=sa.peak_violation(best.inputs),
               peak_modulation=max(float(np.max(np.abs(c.evaluate(best.inputs[c.name], psi, 2 * np.pi))))
                                   for c in sa.cr.controls))
    for r in sa.inputs_report(best.inputs):
        key_ = f"{r['device']}_{r['harmonic']}"
        rec[f"{key_}_amp"], rec[f"{key_}_phase"] = r["amplitude_percent"], r["phase_deg"]
    rec["warm_start"] = (f"{near.family} x{near.factor:g} mu {near.mu:g}: "
                         + ", ".join(k for k, v in warm.items() if v)) if near is not None else "cold"
    rec["wall_s"] = time.perf_counter() - t0
    _SOLVED.setdefault(key, []).append(SolvedPoint(point["family"], factor, mu, sa.cr.basis.modes.shapes.copy(),
                                                   base, first.result.solution))
    return rec


def inputs_table_rows(report: list[dict]) -> dict:
    """{(device, harmonic): (amplitude %, phase deg)} of an ``inputs_report`` list."""
    return {(r["device"], int(r["harmonic"])): (r["amplitude_percent"], r["phase_deg"]) for r in report}


def wrap_phase(deg: float) -> float:
    """Phase in [−180°, 180°) (the seed's Ch. 5 tables quote e.g. −111°)."""
    return float((deg + 180.0) % 360.0 - 180.0)


__all__ += ["inputs_table_rows", "wrap_phase"]
