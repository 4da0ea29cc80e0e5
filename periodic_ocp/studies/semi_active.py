"""``kind = "semi_active"``: optimal cyclic stiffness/damping variation of the rotor devices, with the
seed's controllers as baselines on the same model (seed Ch. 3–8).

Problem file (with ``include`` of ``data/rotor_table_h1.toml`` and a blade data file):

``[blade]``, ``[devices.*]``, ``[rotor]`` …, ``[aero]``, ``[model]``, ``[grid]``, ``[solver]`` as for
``kind = "rotor"``;
``[flight]``   ``mu``
``[limits]``   ``damping`` (± fraction of nominal, default 0.8: C(ψ) ∈ [0.2 C̄, 1.8 C̄]),
               ``stiffness_floor`` (K(ψ) ≥ floor·K̄, default 0.05), ``stiffness_cap`` (m ≤ cap, none)
``[cases.NAME]``
    ``method``        "ocp" | "ocp_free" | "tmatrix" | "tmatrix_scaled" | "ga" | "fixed"
    ``inputs``        {device = [harmonics]}, e.g. {flap_damper = [2, 3], lag_damper = [2, 3]}
    ``Wu``            input weight (Ju = 100 Wu uᵀu, default 0)
    ``limit``         ± damping limit of this case (overrides [limits]); ``unconstrained = true``
                      drops every device limit (T-matrix "unscaled" and the unconstrained optimum)
    ``delta``, ``iterations``   T-matrix perturbation (0.05) and iterations (1)
    ``population``, ``generations``, ``seed``   the non-gradient search (20, 50, 0); ``search_bound``
                      its box on each coefficient (default: the largest finite device limit)
    ``workers``       processes evaluating each generation of the search (default 1, one after the
                      other; > 1: forked copies of the rotor, the population updated once per
                      generation — a different, equally seeded search)
    ``seed_with``     "tmatrix_scaled": start the OCP from the scaled T-matrix inputs (default: baseline)
    ``free_harmonics`` for ``ocp_free``: the modulation may use every harmonic 1…n (default 8)
    ``amplitudes_percent``, ``phases_deg``   for ``fixed``: ΔP_n sin(nψ + φ_n) per harmonic
                      (one device; the Ch. 4 sensitivity points)
    ``verify``        re-solve with the inputs fixed and shoot in time (default true for OCP cases)

With ``[model] inflow = "free_wake"`` (seed App. C.2) the baseline is the converged wake ↔ trim
iteration, the OCP is re-solved with wake updates between solves, and the controllers identify on the
baseline's frozen wake and report their answer on its own converged wake (see
:mod:`periodic_ocp.rotor.semi_active`); each record's ``details["free_wake"]`` gives the outer
iterations of its method and of the baseline.

Every case runs through :func:`~.runner.run_cases` with this module's model adapter (:data:`ADAPTER`:
one :class:`SemiActiveRotor` per :func:`rotor_key` — the OCP and T-matrix cases of one input set and
weight share it across damping limits, each limit a per-solve ``bounds`` on the same NLP, each OCP
warm-started (primal and multipliers) from the previous OCP case of its group in the problem's order —
and one T-matrix identification per inputs and weight shared by every limit).  Summary ``cases``: one :class:`~.record.CaseRecord` per case (``method``,
``Jz``, ``Ju``, ``J``, ``n_blades``, ``harmonic``, ``hub_Np_percent``, ``inputs`` as {device, harmonic,
amplitude_percent, phase_deg} in the seed's ΔX sin(nψ + φ) form, ``limit``, ``solver`` (status,
iterations), ``wall_time_s``, ``response_solves``, ``verification`` …), also in ``cases/*.json`` and
``records.csv``.
"""
from __future__ import annotations

import time
import weakref
from pathlib import Path

import numpy as np

from ..config import Table
from ..control.verify import verify as check_answer
from ..core.fourier import harmonic_amplitudes, harmonics_from_samples
from ..core.shooting import periodic_orbit
from ..rotor.semi_active import (ControlResult, SemiActiveRotor, device_inputs, from_seed_form)
from .case import METHODS, Case
from .record import CaseRecord
from .rotor import read_rotor_model

__all__ = ["read_problem", "make_rotor", "rotor_key", "run_case", "case_record", "verify", "ADAPTER", "run",
           "METHODS", "Case"]


def read_case(name: str, t: Table, devices, limits: dict) -> Case:
    """A ``[cases.NAME]`` table as a :class:`~.case.Case` (see :meth:`Case.from_table`)."""
    return Case.from_table(name, t, devices, limits)


def read_problem(problem: Table) -> dict:
    problem.str("kind", choices=("semi_active",))
    title = problem.str("title", "semi-active control")
    model_cfg = read_rotor_model(problem)
    devices = model_cfg["devices"]
    fl = problem.table("flight")
    mu = fl.float("mu", ge=0.0, lt=0.5)
    fl.done()
    lt = problem.table("limits", {})
    limits = dict(damping=lt.float("damping", 0.8, gt=0.0, le=1.0),
                  stiffness_floor=lt.float("stiffness_floor", 0.05, ge=0.0, lt=1.0),
                  stiffness_cap=lt.float("stiffness_cap", None, gt=0.0))
    lt.done()
    cases = [read_case(n, t, devices, limits) for n, t in problem.named_tables("cases").items()]
    if not cases:
        raise problem.error("cases", "at least one case is needed")
    problem.done()
    return dict(title=title, mu=mu, limits=limits, cases=cases, **model_cfg)


def rotor_args(cfg: dict) -> dict:
    m = cfg["model"]
    return dict(fem=cfg["blade"].fem, devices=cfg["devices"], rotor=cfg["rotor"], aero=cfg["aero"],
                inflow=m["inflow"], mu=cfg["mu"], mode_set=m["mode_set"], grid=cfg["grid"],
                nonlinear=m["nonlinear"], n_gauss=m["n_gauss"], options=cfg["solver"])


def make_rotor(cfg: dict, case: Case) -> SemiActiveRotor:
    lim = cfg["limits"]
    free = case.unconstrained
    ins = device_inputs(cfg["devices"], case.spec, damping_limit=None if free else case.limit,
                        stiffness_floor=None if free else lim["stiffness_floor"],
                        stiffness_cap=None if free else lim["stiffness_cap"])
    return SemiActiveRotor(rotor_args(cfg), ins, Wu=case.Wu, free_form=case.method == "ocp_free",
                           free_harmonics=case.free_harmonics)


def limit_by_bounds(case: Case) -> bool:
    """Whether ``case`` runs on a shared rotor with its damping limit as per-solve ``bounds``: the OCP
    (from the baseline or a neighbour) and the T-matrix cases; the non-gradient search, ``fixed``,
    ``ocp_free`` and the T-matrix-seeded OCP use the rotor's declared limits."""
    return case.method in ("ocp", "tmatrix", "tmatrix_scaled") and case.seed_with == "baseline"


def rotor_key(case: Case) -> tuple:
    """Cases with equal keys share one :class:`SemiActiveRotor` (same inputs, weights and — unless
    :func:`limit_by_bounds` — limits; constrained and unconstrained never share)."""
    limit = ("bounds", case.unconstrained) if limit_by_bounds(case) else case.limit
    return (case.inputs, limit, case.Wu, case.method == "ocp_free", case.free_harmonics)


def case_bounds(sa: SemiActiveRotor, case: Case) -> dict | None:
    """The per-solve device bounds of ``case`` on ``sa`` (its damping limit), ``None`` for the
    rotor's declared ones."""
    if not limit_by_bounds(case) or case.unconstrained:
        return None
    return sa.damping_bounds(case.limit) or None


def verify(sa: SemiActiveRotor, cr_res: ControlResult, bounds: dict | None = None) -> dict:
    """Independent checks of an answer (:func:`~periodic_ocp.control.verify.verify`): re-solve with the
    inputs fixed from a cold start (rigid-blade trim, then response, then trim — not the path that
    produced it), Newton shooting by scipy time marching, and the device limits on a dense azimuth grid."""
    res = cr_res.result
    cr = sa.cr
    sol = res.solution
    p = sol.p
    ctrl = cr.controls

    def resolve():
        return cr.solve_trim(fix_controls=cr_res.inputs).hub_np_amplitude(), {}

    def u_of_t(t):
        return [float(c.evaluate(sol.controls[c.name], [t], 2 * np.pi)[0]) for c in ctrl]

    def shooting():
        try:
            orb = periodic_orbit(cr.residual, 2 * np.pi, sol.x([0.0])[:, 0], u_of_t=u_of_t, p=p, n_samples=256,
                                 rtol=1e-9, atol=1e-11)
        except RuntimeError as exc:
            return None, {"shooting_error": str(exc)}
        U = np.array([u_of_t(t) for t in orb.t]).T.reshape(len(ctrl), -1)
        Y = np.array(cr.outputs.map(orb.t.size)(orb.t[None, :], orb.x, orb.xdot, U, np.tile(p[:, None], orb.t.size)))
        H = cr.N * harmonics_from_samples(Y[:6], [cr.N])
        return np.hypot(H[:, 0], H[:, 1]), dict(floquet_max_abs=float(np.max(np.abs(orb.floquet_multipliers))),
                                                shooting_newton_iterations=orb.newton_iterations)

    return check_answer(res.hub_np_amplitude(), {"resolve": resolve, "shooting": shooting},
                        violation=sa.peak_violation(cr_res.inputs, bounds=bounds))


def run_case(sa: SemiActiveRotor, case: Case, log, identifications: dict | None = None,
             warm=None) -> ControlResult:
    """Run ``case``'s method on ``sa``.  ``identifications``: T-matrix answers by
    (inputs, Wu, delta, iterations) shared by the cases of one problem — the identification does not
    depend on the limits, so every limit and scaling reuses one (filled here).  ``warm``: a solved
    OCP's :class:`~periodic_ocp.core.ocp.Solution` on ``sa`` (a neighbouring limit) to start the OCP
    from, multipliers included.  The case's limit is a per-solve bound (:func:`case_bounds`)."""
    m = case.method
    ids = {} if identifications is None else identifications
    bounds = case_bounds(sa, case)

    def tmatrix(iterations: int, scaled: bool) -> ControlResult:
        key = (case.inputs, case.Wu, case.delta, iterations)
        r = sa.tmatrix(delta=case.delta, iterations=iterations, scaled=scaled, identified=ids.get(key),
                       bounds=bounds)
        ids.setdefault(key, r.info["identified"])
        return r

    if m in ("ocp", "ocp_free"):
        seed, t_seed, solves = None, 0.0, 0
        if case.seed_with == "tmatrix_scaled" and not sa.free_form:
            tm = tmatrix(1, True)
            seed, t_seed, solves = tm.inputs, tm.wall_time_s, tm.response_solves
        if seed is None and warm is not None:
            r = sa.solve_ocp(initial=warm, warm_multipliers=True, bounds=bounds)
        else:
            r = sa.solve_ocp(seed=seed, bounds=bounds)
        # the case's cost includes the T-matrix start it used
        r.wall_time_s += t_seed
        r.response_solves += solves
        r.info["seed_time_s"] = t_seed
        return r
    if m in ("tmatrix", "tmatrix_scaled"):
        return tmatrix(case.iterations, m == "tmatrix_scaled")
    if m == "ga":
        return sa.nongradient(population=case.population, generations=case.generations, seed=case.seed,
                              bound=case.search_bound, progress=lambda msg: log("      " + msg),
                              workers=case.workers if case.workers > 1 else None)
    # fixed inputs (sensitivity)
    t0 = time.perf_counter()
    dev = next(iter(case.spec))
    inputs = {dev: from_seed_form(case.amplitudes, case.phases)}
    res = sa.evaluate(inputs)
    return sa._own_wake("fixed", inputs, res, 1, t0)


def _extreme(sa: SemiActiveRotor, inputs: dict, which) -> dict:
    """min/max over a dense ψ grid of P(ψ)/P̄ = 1 + m(ψ) per device."""
    psi = 2 * np.pi * np.arange(20000) / 20000
    return {c.name: float(which(1.0 + c.evaluate(inputs[c.name], psi, 2 * np.pi))) for c in sa.cr.controls}


def case_record(sa: SemiActiveRotor, case: Case, r: ControlResult, wall: float | None = None) -> CaseRecord:
    """The :class:`~.record.CaseRecord` of a finished case (``wall``: the whole case's time)."""
    res, base = r.result, sa.baseline()
    bounds = case_bounds(sa, case) or {}
    kinds = {i.kind for i in sa.inputs}
    stiff = next((i for i in sa.inputs if i.kind != "damping"), None)
    floor = None if case.unconstrained or stiff is None else stiff.lower + 1.0
    cap = None if case.unconstrained or stiff is None else stiff.upper
    rec = CaseRecord(
        name=case.name, kind="semi_active", method=r.method, Jz=r.Jz, Ju=r.Ju, J=r.J,
        n_blades=sa.cr.N, harmonic=sa.cr.N,
        hub_Np_percent=res.hub_np_percent(), baseline_hub_Np_percent=base.hub_np_percent(),
        hub_Np_amp=res.hub_np_amplitude().tolist(), baseline_hub_Np_amp=base.hub_np_amplitude().tolist(),
        Fz0=res.Fz0, Mz0=res.Mz0, baseline_Fz0=base.Fz0, baseline_Mz0=base.Mz0,
        root_amp=harmonic_amplitudes(res.root_harmonics, 5).tolist(),
        baseline_root_amp=harmonic_amplitudes(base.root_harmonics, 5).tolist(),
        spec=case.spec, inputs=sa.inputs_report(r.inputs),
        coefficients={k: np.asarray(v).tolist() for k, v in r.inputs.items()},
        limit=case.limit if "damping" in kinds else None, Wu=case.Wu,
        device_limits=[dict(device=i.device, kind=i.kind, m_min=bounds.get(i.device, (i.lower, i.upper))[0],
                            m_max=bounds.get(i.device, (i.lower, i.upper))[1]) for i in sa.inputs],
        stiffness_floor=floor if floor is None or np.isfinite(floor) else None,
        stiffness_cap=cap if cap is None or np.isfinite(cap) else None,
        min_property_fraction=_extreme(sa, r.inputs, min), max_property_fraction=_extreme(sa, r.inputs, max),
        peak_violation=sa.peak_violation(r.inputs, bounds=bounds),
        solver=dict(status=res.solution.stats.status, iterations=r.info.get("iterations", res.extra.get("iterations"))),
        wall_time_s=r.wall_time_s, case_wall_time_s=r.wall_time_s if wall is None else wall,
        response_solves=r.response_solves, trim={k: v for k, v in res.trim.items() if k.endswith("_deg")})
    if sa.free_wake:
        # outer wake ↔ solve iterations of this method and of the baseline (Jz = 100 there)
        rec.details = dict(free_wake=dict(method=r.info.get("free_wake"), baseline=sa.wake_info.get("baseline"),
                                          outer_iterations=(r.info.get("free_wake") or {}).get("outer_iterations")))
    if "scale" in r.info:
        rec.scale = r.info["scale"]
        rec.unscaled_inputs = sa.inputs_report(r.info["unscaled"])
    return rec


class SemiActiveAdapter:
    """The model adapter of ``kind = "semi_active"`` (see :mod:`periodic_ocp.studies.runner`)."""

    kind = "semi_active"

    def __init__(self):
        #: T-matrix identifications of this process by problem physics (reused across limits)
        self.identifications: dict = {}
        #: the last converged OCP solution per shared rotor (the next limit's warm start)
        self.warm = weakref.WeakKeyDictionary()

    @staticmethod
    def group_key(problem, case: Case) -> tuple:
        return rotor_key(case)

    @staticmethod
    def build(problem, case: Case) -> SemiActiveRotor:
        sa = make_rotor(problem.config, case)
        if sa.free_wake:
            sa.log = print   # outer-iteration progress of the free-wake couplings
        sa.baseline()
        return sa

    def run(self, sa: SemiActiveRotor, problem, case: Case, log) -> CaseRecord:
        t0 = time.perf_counter()
        ids = self.identifications.setdefault(problem.physics_fingerprint(), {})
        warm = self.warm.get(sa) if case.method == "ocp" and limit_by_bounds(case) else None
        r = run_case(sa, case, log, ids, **({"warm": warm[1]} if warm else {}))
        if warm:
            log(f"    {case.name}: warm-started from {warm[0]} ({r.info.get('iterations')} iterations)")
        if case.method == "ocp" and limit_by_bounds(case):
            self.warm[sa] = (case.name, r.result.solution)
        rec = case_record(sa, case, r, time.perf_counter() - t0)
        if case.method == "ocp":
            rec.solver["warm_start"] = warm[0] if warm else "baseline"
        if case.verify:
            rec.verification = verify(sa, r, case_bounds(sa, case))
            if not rec.verification["verified"]:
                log(f"    WARNING: {case.name} failed its independent verification: {rec.verification}")
        return rec

    @staticmethod
    def progress(rec: CaseRecord) -> str:
        lim = "; ".join(f"{d['device']} m ∈ [{d['m_min']:g}, {d['m_max']:g}]" for d in rec.device_limits)
        return (f"{rec.method}, {lim}: Jz = {rec.Jz:.2f}, Ju = {rec.Ju:.2f} ({rec.wall_time_s:.1f} s, "
                f"{rec.response_solves} response solves)")


ADAPTER = SemiActiveAdapter()


def run(problem: Table, out: Path, log) -> dict:
    """``periodic-ocp run`` of a semi-active problem: every case through :func:`~.runner.run_cases`
    (records in ``out/cases/*.json`` and ``out/records.csv``)."""
    from .runner import model_summary, run_problem

    rp, records = run_problem(problem, out, log)
    cfg = rp.config
    return dict(title=cfg["title"], mu=cfg["mu"], limits=cfg["limits"],
                cases={k: r.to_dict() for k, r in records.items()}, model=model_summary(cfg),
                inflow_note=("free-wake inflow (seed App. C.2): baseline and OCP with their converged wakes; "
                             "controller identifications on the baseline's frozen wake, answers on their own"
                             if cfg["model"]["inflow"].name == "free_wake"
                             else "Drees inflow (the seed's Ch. 7-8 results use free-wake inflow)"))
