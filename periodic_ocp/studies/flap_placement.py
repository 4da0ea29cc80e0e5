"""``kind = "flap_placement"``: the flap paper's placement study on the true flap rotor (seed 001, Sec. V–VI).

Every placement point is one pair of cases of the one study pipeline (:func:`~.runner.run_cases`
with this module's :data:`ADAPTER`): the paper's T-matrix controller (Eq. 9–13) and the joint OCP
seeded by it, on one :class:`~periodic_ocp.rotor.flap_rotor.FlapRotor` with the flaps at the point's
stations — so the sweep is resumable (``out/cases/*.json``, fingerprinted) and runs its points on a
process pool (``workers``).  The response-surface study itself is
:func:`~.placement_rsm.run_placement_rsm`, fed with the OCP's (J_v, P_t) — the RSM of the summary —
and once more with the T-matrix's (the paper-like table, ``paper_controller``).

Problem file: the flap_control tables (rotor model, ``[flaps]`` with the two flaps at the initial
configuration = the centre of the move limits, ``[control]``, ``[flight]``), ``[placement]``
(:mod:`.placement_config`) and ``[study]``:

``actuator``        "linear" (the deflection is the input) or "hysteresis": the piezo-stack voltage
                    through the dynamic Preisach actuator, as ``problems/flap_hysteresis.toml`` runs
                    it (:class:`~periodic_ocp.rotor.flap_voltage.VoltageStudy`, kind
                    "preisach_dynamic": the T-matrix through the exact actuator, the OCP through
                    its smooth surrogate seeded by it, both re-evaluated with the exact actuator);
                    needs the ``[actuator]`` table of flap_control (``data``, ``perturbation_V``,
                    ``harmonics``) and, for the surrogate's ~31/rev lag, about 48 elements.  The
                    free-station NLP (``direct``, ``epsilon_front``) takes the deflection only.
``hessian_check``   the true model's finite-difference Hessian at the surfaces' stationary points (true)
``speeds``          forward-speed sweep μ for the initial configuration and A, B, C (Fig. 14; [] = off)
``workers``         process-pool size (2; the CLI's ``--workers`` overrides it)
``warm_start``      free wake only (default true there): the centre point first, every other point's
                    baseline wake <-> trim coupling started from the centre's converged baseline
                    (:mod:`.placement_warm`; false: every point from the Drees field, as before)
``controllers``     ["tmatrix", "ocp"] (default both: the summary's RSM is the OCP's, the T-matrix's is
                    ``paper_controller``); ["tmatrix"]: the paper's controller only (``controller``
                    in the summary says which RSM it is)
``direct``          the stations as NLP variables: min J over (x1, x2, flap input) (true)
``epsilon_front``   the true model's ε-constraint front, min J s.t. P_t ≤ ε·P_t(initial) (true)
``epsilon_points``  its budgets, between F_p(B) and F_p(A) (3: each a free-station OCP; the
                    ``[placement] epsilon_points`` is the surfaces' front of scripts/flap_placement_rsm.py)

With ``[model] inflow = "free_wake"`` (``problems/flap_placement_fw.toml``) the study is the paper's part
only: the CCD with the T-matrix controller, the surfaces and A/B/C re-evaluated.  Every point's rotor
couples its own baseline wake (Jv0 on it); T0 is identified on that frozen wake and the answer's Jv, P_t
are reported on its own converged wake (:func:`.flap.tmatrix_on_own_wake`, as
:meth:`.flap.FlapStudy.tmatrix_reported`); the outer iterations are in each record's ``details`` and the
summary's ``ccd_free_wake``.  With ``actuator = "hysteresis"`` (``problems/flap_placement_fw_hysteresis.toml``)
each point is the VoltageStudy whose δ-harmonic rotor couples its (warm-started) baseline wake, T0 through
the exact actuator on that frozen wake, and the answer's δ harmonics (the actuator's output) on their own
converged wake (:func:`voltage_answer_on_own_wake`).  ``direct``, ``epsilon_front``, ``hessian_check``,
``speeds`` and an "ocp" controller are refused with the free wake (one line naming the key).

Summary (the placement issue's CLI contract): ``ccd``, ``rsm``, ``configurations``, ``front``,
``hessian_check``, ``paper_controller`` (the same study with the T-matrix), ``speed_sweep``,
``direct``, ``pareto``, ``wall_time_s``.  F_v = J_v/J_v(initial), F_p = P_t/P_t(initial), each
normalised with its own controller's values at the initial configuration (Sec. V).
"""
from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
import pickle
import time
from dataclasses import dataclass
from types import SimpleNamespace
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from ..config import Table
from ..rotor.flap_cases import build_flap_rotor
from ..rotor.flap_config import read_control, read_flaps
from .case import Case
from .flap import _read_actuator, free_wake_details, tmatrix_on_own_wake
from .placement_config import read_placement
from .placement_rsm import run_placement_rsm
from .record import CaseRecord
from .rotor import read_rotor_model

__all__ = ["read_problem", "ADAPTER", "PlacementPoints", "placement_cases", "run", "ACTUATORS", "FREE_WAKE_REFUSED",
           "free_wake_iterations"]

KIND = "flap_placement"
#: actuator switch of ``[study] actuator``: the deflection, or the voltage through the dynamic Preisach model
ACTUATORS = ("linear", "hysteresis")
#: the actuators.build_actuator kind of "hysteresis" (the rate-dependent model of the actuator issue)
HYSTERESIS_KIND = "preisach_dynamic"
#: decimals of the flap stations (fraction of R) of every placement point: rounded once, where a point
#: enters the pipeline, so that a recomputed point (e.g. an RSM configuration, < 1e-10 apart between
#: runs) has the same case fingerprint on resume.  Assumption: 1e-7 R (~0.5 µm) is far below physics.
STATION_DECIMALS = 7
CONTROLLERS = ("ocp", "tmatrix")


def read_problem(problem: Table) -> dict:
    problem.str("kind", choices=(KIND,))
    title = problem.str("title", "flap placement")
    model = read_rotor_model(problem)
    free_wake = model["model"]["inflow"].name == "free_wake"
    flaps = read_flaps(problem.table("flaps"))
    control = read_control(problem.table("control", {}), len(flaps))
    fl = problem.table("flight", {})
    mu = fl.float("mu", 0.30, ge=0.0, lt=0.5)
    fl.done()
    pl = read_placement(problem.table("placement"))
    if len(flaps) != pl.limits.k:
        raise problem.error("flaps", f"{pl.limits.k} flaps needed (one per move limit), got {len(flaps)}")
    centre = pl.limits.to_physical(np.zeros(pl.limits.k))
    for f, c in zip(sorted(flaps, key=lambda f: f.station), centre):
        if abs(f.station - c) > 1e-9:
            raise problem.error(f"flaps.{f.name}.station",
                                f"must be the centre of its move limits (the initial configuration) {c:.4f}")
    act_table = _read_actuator(problem, control) if "actuator" in problem.keys() else None
    st = problem.table("study", {})
    actuator = st.str("actuator", "linear", choices=ACTUATORS)
    fixed = actuator == "linear" and not free_wake   # the free-station NLP's defaults (fixed inflow model)
    study = dict(actuator=actuator, hessian_check=st.bool("hessian_check", not free_wake),
                 direct=st.bool("direct", fixed), epsilon_front=st.bool("epsilon_front", fixed),
                 epsilon_points=st.int("epsilon_points", 3, ge=2, le=50),
                 speeds=st.floats("speeds", [], ge=0.0, lt=0.5), workers=st.int("workers", 2, ge=1, le=64),
                 warm_start=st.bool("warm_start", free_wake),
                 controllers=tuple(st.strs("controllers", ["tmatrix"] if free_wake else list(CONTROLLERS),
                                           choices=CONTROLLERS)))
    if free_wake:
        _refuse_on_free_wake(st, study)
    elif study["warm_start"]:
        raise st.error("warm_start", "warm starts are of the free-wake baseline coupling: needs [model] inflow = \"free_wake\"")
    if not study["controllers"]:
        raise st.error("controllers", "at least one of 'tmatrix', 'ocp' needed")
    if actuator == "hysteresis":
        if act_table is None:
            raise st.error("actuator", "'hysteresis' needs an [actuator] table (data, perturbation_V), "
                                       "as problems/flap_hysteresis.toml")
        for key in ("direct", "epsilon_front"):
            if study[key]:
                raise st.error(key, "the free-station NLP takes the deflection input only: set it false "
                                    "with actuator = 'hysteresis'")
    if "ocp" not in study["controllers"] and study["speeds"]:
        raise st.error("speeds", "the speed sweep compares the OCP: include 'ocp' in controllers or set speeds = []")
    if "ocp" not in study["controllers"] and (study["direct"] or study["epsilon_front"]):
        raise st.error("controllers", "direct and epsilon_front are normalised by the OCP: include 'ocp' "
                                      "or set both false")
    st.done()
    problem.done()
    return dict(title=title, model=model, flaps=sorted(flaps, key=lambda f: f.station), control=control, mu=mu,
                placement=pl, study=study, actuator=act_table, cases=[])


#: what the free-wake placement runs: the paper's part (nine-point CCD with the T-matrix controller,
#: surfaces, A/B/C re-evaluated); each of these needs a converged wake per OCP or per station step
FREE_WAKE_REFUSED = ("direct", "epsilon_front", "hessian_check")


def _refuse_on_free_wake(st: Table, study: dict) -> None:
    """``[model] inflow = "free_wake"``: every point is the T-matrix controller on its own converged
    wake (as :meth:`.flap.FlapStudy.tmatrix_reported`; with ``actuator = "hysteresis"`` through the exact
    actuator, :func:`voltage_answer_on_own_wake`); the rest of the study is refused by key."""
    why = "is not available with [model] inflow = \"free_wake\" (the placement runs the paper's CCD with the T-matrix)"
    for key in FREE_WAKE_REFUSED:
        if study[key]:
            raise st.error(key, f"{why}: set it false")
    if study["speeds"]:
        raise st.error("speeds", f"a speed sweep {why}: set speeds = []")
    if "ocp" in study["controllers"]:
        raise st.error("controllers", f"'ocp' {why}: set controllers = [\"tmatrix\"]")


# -- the model adapter (studies.runner) -----------------------------------------------------------
def round_stations(stations) -> tuple:
    """The stations of a placement point, rounded once to :data:`STATION_DECIMALS` (see there)."""
    return tuple(round(float(v), STATION_DECIMALS) for v in stations)


def placement_cases(stations, mu: float, actuator: str = "linear", controllers=CONTROLLERS,
                    warm: dict | None = None) -> list[Case]:
    """The cases of one placement point: the paper's T-matrix controller, then the OCP (seeded by
    it), of ``controllers``; ``actuator`` is part of the case (name and fingerprint).  ``warm``
    (free wake, :mod:`.placement_warm`): ``{"store": file}`` — the centre point, whose worker writes its
    converged baseline there; ``{"from": key, "file": file}`` — a point whose baseline coupling starts
    from that stored baseline (name suffix ``_warm``; key and file in the fingerprint)."""
    s = round_stations(stations)
    tag = "_".join(f"{v:.6f}" for v in s) + f"_mu{mu:.4f}" + ("" if actuator == "linear" else f"_{actuator}")
    extra = (("stations", s), ("mu", float(mu)), ("actuator", actuator))
    if warm and "store" in warm:
        extra += (("warm_store", str(warm["store"])),)
    elif warm:
        tag += "_warm"
        extra += (("warm_from", str(warm["from"])), ("warm_file", str(warm["file"])))
    return [Case(name=f"{m}_{tag}", method=m, inputs=(), limit=None, verify=False, extra=extra)
            for m in CONTROLLERS[::-1] if m in controllers]


def points_problem(problem):
    """The problem the placement points are fingerprinted on: without ``[study]`` (how the study is
    run — speeds, checks, workers — does not change a point; the actuator is in the case)."""
    return problem.with_overrides({"study": None}) if "study" in problem.data else problem


class FlapPlacementAdapter:
    """One FlapRotor per (stations, μ); the T-matrix answer of a rotor is kept to seed its OCP."""

    kind = KIND

    @staticmethod
    def group_key(problem, case: Case) -> tuple:
        # a warm-started point's rotor is another model than the same point's cold one
        return (tuple(case.option("stations")), case.option("mu"), case.option("actuator", "linear"),
                case.option("warm_file"))

    @staticmethod
    def build(problem, case: Case):
        cfg = problem.config
        placed = [dataclasses.replace(f, station=float(s)) for f, s in zip(cfg["flaps"], case.option("stations"))]
        if case.option("actuator", "linear") == "hysteresis":
            from ..rotor.flap_voltage import VoltageStudy

            if cfg["actuator"] is None:
                raise ValueError(f"case {case.name!r}: the hysteresis actuator needs an [actuator] table")
            vcfg = dict(cfg["model"], flaps=placed, control=cfg["control"], mu=case.option("mu"),
                        actuator=cfg["actuator"])
            # the δ-harmonic rotor's baseline: with the free wake the (warm-startable) converged coupling
            return VoltageStudy(vcfg, HYSTERESIS_KIND, baseline=lambda fr: _placement_baseline(fr, case))
        fr = build_flap_rotor(cfg["model"], placed, cfg["control"], case.option("mu"))
        return _placement_baseline(fr, case)

    def run(self, fr, problem, case: Case, log) -> CaseRecord:
        from ..rotor.flap_voltage import VoltageStudy

        if isinstance(fr, VoltageStudy):
            return self._run_voltage(fr, case, log)
        t0 = time.perf_counter()
        c = problem.config["control"]
        if fr.free_wake:
            fr.log = log   # the outer wake iterations
        tm = getattr(fr, "_placement_tmatrix", None)   # one T-matrix answer per rotor, seeding its OCP
        if tm is None:   # with the free wake identified on the baseline's frozen wake (FlapRotor.evaluate)
            tm = fr._placement_tmatrix = fr.tmatrix(delta=c["perturbation"], iterations=c["iterations"])
        if case.method == "tmatrix":   # the free wake: reported on its own converged wake, as FlapStudy
            r = tmatrix_on_own_wake(fr, tm) if fr.free_wake else tm
        elif fr.free_wake:
            raise ValueError(f"case {case.name!r}: the free-wake placement runs the T-matrix controller only")
        else:
            r = fr.solve_ocp(seed=tm.inputs)
        b = fr.baseline()
        rec = CaseRecord(
            name=case.name, kind=KIND, method=case.method, Jv=r.Jv, Jv_baseline=b.Jv,
            flap_power=r.flap_power["P_t"],
            flaps=[dict(name=f.name, station=f.station, delta_peak_deg=pk, delta_harmonics=h)
                   for f, pk, h in zip(fr.flap_list, r.delta_peak_deg, fr.delta_harmonics(r.inputs))],
            inputs=[float(v) for v in r.inputs], n_blades=fr.N, harmonic=fr.N,
            solver=dict(status=r.info.get("status"), iterations=r.info.get("iterations"),
                        P_t_W=r.flap_power["P_t_W"], P_t_smooth_W=r.flap_power.get("P_t_smooth_W"),
                        power_unit_W=fr.power_unit_W),
            wall_time_s=r.wall_time_s, case_wall_time_s=time.perf_counter() - t0,
            response_solves=r.response_solves,
            trim={k: v for k, v in r.rotor.trim.items() if k.endswith("_deg")})
        if fr.free_wake:
            rec.details = _free_wake_point_details(fr, r, case)
        return rec

    @staticmethod
    def _run_voltage(vs, case: Case, log=None) -> CaseRecord:
        """The hysteresis point: the answer re-evaluated with the exact actuator (Jv, P_t); the
        surrogate's claim, the voltage range and the δ peaks beside it.  With the free wake the
        T-matrix is identified on the baseline's frozen wake and the answer's δ harmonics (the exact
        actuator's output: the hysteresis does not depend on the wake) are reported on their own
        converged wake (:func:`voltage_answer_on_own_wake`)."""
        t0 = time.perf_counter()
        fr = vs.plant.rotor
        if fr.free_wake:
            if case.method != "tmatrix":
                raise ValueError(f"case {case.name!r}: the free-wake placement runs the T-matrix controller only")
            fr.log = log   # the outer wake iterations
        ans = vs.tmatrix() if case.method == "tmatrix" else vs.ocp()
        r, acts = ans["exact"], ans["actuation"]
        if fr.free_wake:
            r = voltage_answer_on_own_wake(vs, ans)
        b = fr.baseline()
        volts = vs.plant.voltage_report(acts, ans["harmonics_V"], [f.name for f in fr.flap_list])
        rec = CaseRecord(
            name=case.name, kind=KIND, method=case.method, Jv=r.Jv, Jv_baseline=b.Jv, Jv_surrogate=ans.get("Jv_surrogate"),
            flap_power=r.flap_power["P_t"], actuator="hysteresis", voltage=volts,
            flaps=[dict(name=f.name, station=f.station, delta_peak_deg=float(np.max(np.abs(a["delta_deg"]))),
                        delta_truncation=a["truncation"]) for f, a in zip(fr.flap_list, acts)],
            inputs=[float(v) for v in ans["harmonics_V"]], n_blades=fr.N, harmonic=fr.N,
            solver=dict(status=ans["status"], iterations=ans.get("iterations"), P_t_W=r.flap_power["P_t_W"],
                        power_unit_W=fr.power_unit_W, scale=ans.get("scale")),
            wall_time_s=ans["wall_time_s"], case_wall_time_s=time.perf_counter() - t0,
            response_solves=ans["response_solves"],
            trim={k: v for k, v in r.rotor.trim.items() if k.endswith("_deg")})
        if fr.free_wake:   # as the deflection path
            rec.details = _free_wake_point_details(fr, r, case)
        return rec

    @staticmethod
    def progress(rec: CaseRecord) -> str:
        st = [f["station"] for f in rec.flaps]
        fw = (rec.details or {}).get("free_wake")
        ws = (rec.details or {}).get("warm_start") or {}
        extra = "" if not fw else (f", free wake: {fw['outer_iterations']} outer iterations "
                                   f"(baseline {fw['baseline_outer_iterations']}"
                                   f"{', warm from the centre' if ws.get('warm') else ''}"
                                   f"{', warm start failed: cold' if ws.get('fallback') else ''})")
        return (f"{rec.method} at x = ({st[0]:.4f}, {st[1]:.4f}): Jv/Jv0 = {rec.Jv / rec.Jv_baseline:.4f}, "
                f"P_t = {rec.solver['P_t_W']:.3f} W{extra} ({rec.case_wall_time_s:.1f} s)")


ADAPTER = FlapPlacementAdapter()


def _free_wake_point_details(fr, r, case: Case) -> dict:
    """A free-wake point's record ``details`` (deflection and voltage paths alike): the outer wake
    iterations of its baseline and of the answer ``r`` (:func:`.flap.free_wake_details`, Jv on the
    frozen wake there) and how its baseline coupling was started (``warm_start``)."""
    d = free_wake_details(fr, r)
    d["warm_start"] = getattr(fr, "_placement_warm", None) or dict(
        warm=False, cold=True, stored_for_others=bool(case.option("warm_store")))
    return d


def _placement_baseline(fr, case: Case):
    """Solve the baseline of the point's rotor ``fr``: with the free wake from the centre's stored
    coupling when the case names one (cold if that fails, :func:`.placement_warm.warm_baseline`), and
    the centre's stored for the others (:func:`.placement_warm.save_start`).  Returns ``fr``."""
    if case.option("warm_file"):   # the baseline coupling from the centre's (cold if that fails)
        from .placement_warm import warm_baseline

        fr._placement_warm = warm_baseline(fr, case.option("warm_file"), case.option("warm_from"))
    else:
        fr.baseline()
    if case.option("warm_store") and fr.free_wake:   # the centre: its baseline for the others' starts
        from .placement_warm import save_start

        save_start(fr, case.option("warm_store"), dict(stations=list(case.option("stations")), mu=case.option("mu")))
    return fr


def voltage_answer_on_own_wake(vs, ans: dict):
    """A voltage answer of :class:`~periodic_ocp.rotor.flap_voltage.VoltageStudy` (free wake) on its own
    converged wake: the exact actuator's δ harmonics of the answer (fixed: the hysteresis does not
    depend on the wake) through :func:`~periodic_ocp.rotor.flap_wake.evaluate_own_wake`, started from
    the answer on the baseline's frozen wake (``ans["exact"]``).  The FlapResult, ``info["free_wake"]``."""
    from ..rotor.flap_wake import evaluate_own_wake

    if "own_wake" not in ans:
        coef = np.radians(np.concatenate([a["delta_coef_deg"] for a in ans["actuation"]]))
        ans["own_wake"] = evaluate_own_wake(vs.plant.rotor, coef, ans["exact"])
    return ans["own_wake"]


# -- the placement points through the runner ---------------------------------------------------
class PlacementPoints:
    """``evaluate``/``map`` pair for :func:`run_placement_rsm`: each batch of stations is one
    :func:`run_cases` call (both controllers per point, resumable in ``out``, on ``executor``)."""

    def __init__(self, problem, out: Path | None, executor=None, log=print, mu: float | None = None,
                 actuator: str | None = None):
        self.problem, self.out, self.executor, self.log = problem, out, executor, log
        self.points = points_problem(problem)
        self.mu = problem.config["mu"] if mu is None else mu
        self.actuator = problem.config["study"]["actuator"] if actuator is None else actuator
        self.controllers = tuple(problem.config["study"]["controllers"])
        self.free_wake = problem.config["model"]["model"]["inflow"].name == "free_wake"
        #: free wake with ``[study] warm_start`` and an ``out``: the centre first, the rest warm from it
        self.warm = bool(self.free_wake and problem.config["study"].get("warm_start") and out is not None)
        lim = problem.config["placement"].limits
        self.centre = round_stations(lim.to_physical(np.zeros(lim.k)))
        self.records: dict = {}   # (stations, mu) -> {method: CaseRecord}

    def warm_plan(self, mu: float):
        """``stations -> warm`` argument of :func:`placement_cases` (None: every point cold)."""
        if not self.warm:
            return lambda s: None
        from .placement_warm import start_file, start_key

        key = start_key(self.points.physics_fingerprint(), self.centre, mu, self.actuator)
        f = start_file(self.out, key)
        return lambda s: {"store": f} if s == self.centre else {"from": key, "file": f}

    def batch(self, stations_list, mu: float | None = None, errors: str = "raise") -> list[dict]:
        """``{method: CaseRecord}`` per stations; ``errors="record"``: a failed point is a record with
        its ``error`` (the runner's), not an exception."""
        from .runner import run_cases

        mu = self.mu if mu is None else mu
        stations_list = [round_stations(s) for s in stations_list]
        plan = self.warm_plan(mu)

        def cases_of(s):
            return placement_cases(s, mu, self.actuator, self.controllers, warm=plan(s))

        recs = {}
        if self.warm and (self.centre in stations_list or not plan(None)["file"].exists()):
            # the centre first (its worker stores the baseline the others start from), then the rest
            recs.update(run_cases(self.points, cases_of(self.centre), out=self.out, executor=self.executor,
                                  log=self.log, errors=errors))
        cases = [c for s in stations_list for c in cases_of(s) if c.name not in recs]
        uniq = list({c.name: c for c in cases}.values())
        recs.update(run_cases(self.points, uniq, out=self.out, executor=self.executor, log=self.log, errors=errors))
        out = []
        for s in stations_list:
            got = {c.method: recs[c.name] for c in cases_of(s)}
            self.records[(s, mu)] = got
            out.append(got)
        return out

    def map_for(self, method: str):
        """A ``map(fn, stations_list)`` giving (J_v, P_t) of ``method`` (``fn`` is not called)."""
        def _map(_fn, stations_list):
            return [(g[method].Jv, g[method].flap_power) for g in self.batch(list(stations_list))]
        return _map


def _never(_stations):  # the evaluate of run_placement_rsm; every batch goes through map_for
    raise AssertionError("placement points are evaluated through PlacementPoints.map_for")


def run(problem: Table, out: Path, log, workers: int | None = None) -> dict:
    """``periodic-ocp run`` of a flap_placement problem (records in ``out/cases``)."""
    from .problem import RotorProblem

    t0 = time.perf_counter()
    rp = RotorProblem.of(problem)
    cfg = rp.config
    st, pl = cfg["study"], cfg["placement"]
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    n = workers or st["workers"]
    pool = ProcessPoolExecutor(n) if n > 1 else None
    try:
        pts = PlacementPoints(rp, out, pool, log)
        kw = dict(n_centre=pl.centre_points, n_grid=pl.grid, region=pl.region, log=log)
        free = FreePlacement(cfg, pts, pl.limits, log, out) if st["direct"] or st["epsilon_front"] else None
        eps = dict(epsilon_solve=free.epsilon_solve, epsilon_summary=free.epsilon_summary,
                   epsilon_verify=free.epsilon_verify, epsilon_points=st["epsilon_points"]) if st["epsilon_front"] else {}
        main = "ocp" if "ocp" in st["controllers"] else "tmatrix"   # the controller of the summary's RSM
        summary = run_placement_rsm(_never, pl.limits, map=pts.map_for(main),
                                    fd_step=pl.fd_step if st["hessian_check"] else None, **eps, **kw)
        if st["direct"]:
            summary["direct"] = free.direct()
            if st["epsilon_front"]:
                F = np.array([[c["F_v"], c["F_p"]] for c in summary["ccd"]])
                summary["pareto_below_direct"] = free.front_below(summary["direct"], st["epsilon_points"], F)
        ccd = pts.batch([c["stations"] for c in summary["ccd"]])
        # J of Eq. 9 with the deflection's β (the voltage's β is in V⁻²: the hysteresis study has no J ratio)
        summary["ccd_objective"] = [_objective(cfg, g["ocp"]) / free.ref["J"] for g in ccd] if free else None
        summary["ccd_actuation"] = [{m: _actuation(g[m]) for m in g} for g in ccd]
        summary["ccd_free_wake"] = [free_wake_iterations(g) for g in ccd] if pts.free_wake else None
        # per point: model setup + T-matrix + OCP, as recorded when it was computed (a resumed run's
        # ccd_wall_time_s only counts what it computed itself)
        summary["ccd_point_time_s"] = [sum((r.setup_s or 0.0) + (r.case_wall_time_s or 0.0) for r in g.values())
                                       for g in ccd]
        summary["controller"] = main
        summary["paper_controller"] = None
        if main == "ocp" and "tmatrix" in st["controllers"]:
            paper = run_placement_rsm(_never, pl.limits, map=pts.map_for("tmatrix"), fd_step=None, **kw)
            summary["paper_controller"] = {k: paper[k] for k in ("ccd", "rsm", "configurations", "front_gap")}
        summary["speed_sweep"] = speed_sweep(pts, summary, st["speeds"], pl.limits) if st["speeds"] else None
        cf = pts.batch([c["stations"] for c in summary["configurations"].values()]) if free or pts.free_wake else []
        for c, g in zip(summary["configurations"].values(), cf):
            if free is not None:
                c["F_J"] = _objective(cfg, g["ocp"]) / free.ref["J"]
            if pts.free_wake:
                c["free_wake"] = free_wake_iterations(g)
        summary["acceptance"] = acceptance(summary)
    finally:
        if pool is not None:
            pool.shutdown(cancel_futures=True)
    summary.setdefault("direct", None)
    summary.setdefault("pareto", None)
    c = cfg["control"]
    summary["control"] = dict(beta=list(c["beta"]), delta_bound=bool(c.get("delta_bound", True)),
                              delta_limit_deg=c["delta_limit_deg"])
    summary.update(title=cfg["title"], mu=cfg["mu"], actuator=st["actuator"], workers=n,
                   inflow=cfg["model"]["model"]["inflow"].name,
                   model=dict(mode_set=cfg["model"]["model"]["mode_set"], n_elements=cfg["model"]["grid"].n_elements,
                              degree=cfg["model"]["grid"].degree),
                   study_wall_time_s=time.perf_counter() - t0)
    from .flap_placement_report import write_report

    write_report(summary, out)
    return summary


def free_wake_iterations(point: dict) -> dict:
    """Per controller of a placement point (``{method: CaseRecord}``): the outer wake ↔ trim
    iterations of its baseline and of its answer on its own wake, and Jv/Jv0 of the answer on the
    baseline's frozen wake (where the T-matrix was identified) beside its own wake's."""
    out = {}
    for m, rec in point.items():
        fw = (rec.details or {}).get("free_wake") or {}
        jf = (fw.get("method") or {}).get("Jv_baseline_wake")
        ws = (rec.details or {}).get("warm_start") or {}
        out[m] = dict(baseline_outer_iterations=fw.get("baseline_outer_iterations"),
                      baseline_start="centre" if ws.get("warm") else ("cold (warm start failed)" if ws.get("fallback")
                                                                      else "cold"),
                      outer_iterations=fw.get("outer_iterations"),
                      Jv_ratio_frozen_wake=None if jf is None else float(jf / rec.Jv_baseline),
                      Jv_ratio_own_wake=float(rec.Jv / rec.Jv_baseline))
    return out


def speed_sweep(pts: PlacementPoints, summary: dict, speeds, limits) -> dict:
    """Jv/Jv0 and P_t of the OCP for the initial configuration and A, B, C at each μ (Fig. 14)."""
    layouts = {"initial": [float(v) for v in limits.to_physical(np.zeros(limits.k))]}
    layouts.update({k: c["stations"] for k, c in summary["configurations"].items()})
    rows = {k: [] for k in layouts}
    for mu in speeds:
        got = pts.batch(list(layouts.values()), mu=float(mu), errors="record")
        for k, g in zip(layouts, got):
            rows[k].append({"mu": float(mu), **{m: (dict(error=g[m].error) if g[m].error else
                                                    dict(Jv=g[m].Jv, Jv_ratio=g[m].Jv / g[m].Jv_baseline,
                                                         P_t=g[m].flap_power, P_t_W=g[m].solver["P_t_W"]))
                                                 for m in g}})
    return dict(layouts=layouts, rows=rows, relative_to_initial=speed_trend(rows))


#: the paper's Fig. 14 trend (Sec. VI.D text; the figure prints no numbers): A lowers the vibration
#: below the initial layout's at every speed for 33–111 % more flap power
PAPER_A_POWER_INCREASE = (0.33, 1.11)


def speed_trend(rows: dict) -> list[dict]:
    """Per μ, the OCP's Jv and P_t of A, B, C over the initial layout's (Sec. VI.D's statements:
    A less vibration for 33–111 % more power, B ≈ initial, C less vibration for little more power),
    and whether A's beat the initial layout's at that speed."""
    out = []
    for i, r0 in enumerate(rows["initial"]):
        d = {"mu": r0["mu"]}
        for k in (k for k in rows if k != "initial"):
            r = rows[k][i]["ocp"]
            if "error" in r or "error" in r0["ocp"]:
                d[k] = dict(error="a failed point (see rows)")
                continue
            d[k] = dict(Jv=r["Jv"] / r0["ocp"]["Jv"], P_t=r["P_t"] / r0["ocp"]["P_t"])
        if "A" in d and "error" not in d["A"]:
            lo, hi = PAPER_A_POWER_INCREASE
            d["A_as_paper"] = bool(d["A"]["Jv"] < 1.0 and lo <= d["A"]["P_t"] - 1.0 <= hi)
        out.append(d)
    return out


#: the placement issue's RSM error band at the nine points (Tables 3-4: |error| <= 5 %)
RSM_BAND_PERCENT = 5.0
#: the placement issue's time target for the nine-point design (the paper's 9 x 48 min): 10 min
CCD_TIME_LIMIT_S = 600.0


def acceptance(summary: dict) -> dict:
    """The placement issue's acceptance items measured on a summary: the surfaces' largest |error|
    at the CCD points against ±5 %; the direct optimum's J (re-solved by the FE fixed-placement OCP)
    against the best CCD point's and configuration A's (F_J, same J of Eq. 9, same bounds); every
    ε-front point verified and undominated by a CCD point; the nine-point design's wall time."""
    t = summary.get("ccd_wall_time_s")
    out = dict(band_percent=RSM_BAND_PERCENT, ccd_wall_time_s=t,
               ccd_within_time=None if t is None else bool(t < CCD_TIME_LIMIT_S))
    for nm in ("F_v", "F_p"):
        e = max(abs(c["error_percent"][nm]) for c in summary["ccd"])
        out[f"rsm_max_error_percent_{nm}"] = float(e)
        out[f"rsm_within_band_{nm}"] = bool(e <= RSM_BAND_PERCENT)
    d, J = summary.get("direct"), summary.get("ccd_objective")
    if d and J:
        v = (d.get("verification") or {}).get("F_J")
        a = summary["configurations"].get("A", {}).get("F_J")
        out.update(direct_F_J_verified=v, best_ccd_F_J=float(min(J)), A_F_J=a,
                   direct_le_best_ccd=None if v is None else bool(v <= min(J) * (1 + 1e-6)),
                   direct_le_A=None if v is None or a is None else bool(v <= a * (1 + 1e-6)))
    front = (summary.get("pareto") or []) + (summary.get("pareto_below_direct") or [])
    if front:
        ok = [p for p in front if p.get("status") != "failed" and (p.get("verification") or {}).get("F_v") is not None]
        undominated = sum(1 for p in ok if p.get("dominated_by_ccd") is False)
        out.update(front_points=len(front), front_verified=len(ok), front_undominated=undominated,
                   front_all_verified_undominated=len(front) == len(ok) == undominated)
    return out


def _actuation(rec: CaseRecord) -> dict:
    """Per flap the peak δ [deg] (and the voltage range [V] with the hysteresis actuator): where a
    point's answer sits against its limits or, with ``delta_bound = false``, against the authority
    (|δ| ≤ delta_limit_deg, u ∈ [u_min, u_max])."""
    d = dict(delta_peak_deg=[float(f["delta_peak_deg"]) for f in rec.flaps])
    if (rec.solver or {}).get("P_t_smooth_W") is not None:   # the NLP's smooth max of Eq. 7 over the exact one
        d["P_t_smooth_over_exact"] = float(rec.solver["P_t_smooth_W"] / rec.solver["P_t_W"])
    if rec.voltage:
        d["voltage_V"] = [[float(v["min_V"]), float(v["max_V"])] for v in rec.voltage]
    return d


def _objective(cfg: dict, rec: CaseRecord) -> float:
    """J of Eq. 9 (W_Z of Eq. 11) from a record: (1 − Σβ) Jv + Σ β_j |u_j|²."""
    beta = np.asarray(cfg["control"]["beta"], float)
    nf = len(cfg["flaps"])
    u = np.asarray(rec.inputs, float).reshape(nf, -1)
    b = np.broadcast_to(beta, (nf,))
    return float((1.0 - b.sum()) * rec.Jv + np.sum(b[:, None] * u * u))


class FreePlacement:
    """The stations as NLP variables (:mod:`.flap_placement_direct`): the direct optimum and the
    ε-constraint front (min J s.t. P_t ≤ ε·P_t(initial)) for :func:`run_placement_rsm`, on one
    free-station rotor built on first use; normalised by the initial configuration's OCP record."""

    def __init__(self, cfg: dict, pts: PlacementPoints, limits, log, out: Path | None = None):
        self.cfg, self.pts, self.limits, self.log, self.out = cfg, pts, limits, log, out
        self._fr = None
        centre = [float(v) for v in limits.to_physical(np.zeros(limits.k))]
        g = pts.batch([centre])[0]["ocp"]
        self.ref = dict(Jv=g.Jv, P_t=g.flap_power, J=_objective(cfg, g), inputs=np.asarray(g.inputs))

    @property
    def rotor(self):
        if self._fr is None:
            from .flap_placement_direct import free_flap_rotor

            lim = self.limits
            self._fr = free_flap_rotor(self.cfg, list(zip(lim.lower, lim.upper)))
        return self._fr

    def direct(self) -> dict:
        """The direct optimum with its checks; kept in ``out/direct.json`` (by problem fingerprint)."""
        import json

        from .flap_placement_direct import direct_placement, gradient_check

        fp = self.pts.points.physics_fingerprint()
        f = None if self.out is None else Path(self.out) / "direct.json"
        if f is not None and f.exists():
            d = json.loads(f.read_text())
            if d.get("fingerprint") == fp:
                self.log("direct placement: resumed from " + str(f))
                return d["direct"]
        out = self._direct(direct_placement, gradient_check)
        if f is not None:
            from .output import json_default

            f.write_text(json.dumps(dict(fingerprint=fp, direct=out), indent=1, default=json_default))
        return out

    def _direct(self, direct_placement, gradient_check) -> dict:
        out, r = direct_placement(self.rotor, self.cfg, self.ref, seed=self.ref["inputs"], log=self.log)
        try:
            out["gradient_check"] = gradient_check(self.rotor, out["stations"], r.rotor.solution)
        except Exception as exc:   # a failed re-solve of the check is reported, never a number
            out["gradient_check"] = dict(error=f"{type(exc).__name__}: {exc}"[:300])
        return out

    def front_below(self, direct: dict, n: int, ccd_F) -> list[dict]:
        """ε-constraint points with budgets below the direct optimum's F_p (where P_t ≤ ε is active):
        ε = F_p(direct)·(1 − 0.4 i/n), i = 1…n, swept down warm-started from the direct optimum, each
        verified by the FE model's fixed-placement OCP under the same budget."""
        from ..core.epsilon_front import epsilon_constraint_front
        from ..core.response_surface import dominated_by

        fr = self.rotor
        eps = [direct["F_p"] * (1.0 - 0.4 * i / n) for i in range(1, n + 1)]
        start_key = "direct:" + ",".join(f"{v:.8f}" for v in direct["stations"])
        if self.store.has(self.store.key(eps[0], start_key)):   # resumed: the first point needs no start
            start = self.store.Start(start_key)
        else:
            start = fr.solve_ocp(seed=self.ref["inputs"], stations=direct["stations"])
            start.cache_key = start_key
        self.log(f"epsilon-constraint front below the direct optimum (F_p = {direct['F_p']:.4f}): {len(eps)} budgets")
        pts = epsilon_constraint_front(self.epsilon_solve, eps, warm_start=start, verify=self.epsilon_verify,
                                       describe=lambda r: ", ".join(f"{k}={v:.4g}" for k, v in
                                                                    self.epsilon_summary(r).items()
                                                                    if isinstance(v, float)),
                                       on_failure="record", log=self.log)
        rows = []
        for p in pts:
            row = dict(epsilon=p.epsilon, sweep="direct-down")
            if p.error is not None:
                row.update(status="failed", error=p.error)
            else:
                s = self.epsilon_summary(p.result)
                row.update(s, verification=p.verification,
                           dominated_by_ccd=bool(dominated_by([[s["F_v"], s["F_p"]]], np.asarray(ccd_F))[0]))
            rows.append(row)
        return rows

    @property
    def store(self) -> "EpsilonStore":
        if getattr(self, "_store", None) is None:
            self._store = EpsilonStore(None if self.out is None else Path(self.out) / "epsilon",
                                       self.pts.points.physics_fingerprint(), self.log)
        return self._store

    def epsilon_solve(self, eps: float, warm):
        """min J s.t. P_t ≤ ε·P_t(initial), stations free, from ``warm``; kept in ``out/epsilon`` under
        a key chaining the start (an RSM configuration's x or the neighbour's key) and ε, so an
        interrupted front resumes with the same warm starts."""
        parent = ("x:" + ",".join(f"{v:.8f}" for v in warm)) if isinstance(warm, np.ndarray) else warm.cache_key
        key = self.store.key(eps, parent)
        got = self.store.load(key)
        if got is not None:
            return got
        fr = self.rotor
        if isinstance(warm, np.ndarray):   # an RSM configuration's scaled x: start at its stations
            st = np.clip(self.limits.to_physical(warm), fr.station_bounds[:, 0], fr.station_bounds[:, 1])
            init = fr.solve_ocp(seed=self.ref["inputs"], stations=st).rotor.solution
        else:
            init = warm.rotor.solution   # a stored (unpickled) point's grid is an equal copy: it compares equal
        r = fr.solve_ocp(power_budget=eps * self.ref["P_t"], initial=init)
        if not r.info.get("power_budget_satisfied"):
            raise RuntimeError(f"flap power budget {eps:.4g} x P_t(initial) not met: status {r.info.get('status')}")
        return self.store.save(key, r)

    def epsilon_summary(self, r) -> dict:
        return dict(F_v=r.Jv / self.ref["Jv"], F_p=r.flap_power["P_t"] / self.ref["P_t"],
                    F_J=self.rotor.J(r.Z, r.inputs) / self.ref["J"], stations=r.info["stations"],
                    status=r.info.get("status"))

    def epsilon_verify(self, eps: float, r) -> dict:
        """The FE model's fixed-placement OCP at the point's stations under the same budget (kept
        beside the point in ``out/epsilon``)."""
        return self.store.verified(r.cache_key, lambda: self._verify(eps, r))

    def _verify(self, eps: float, r) -> dict:
        placed = [dataclasses.replace(f, station=float(s)) for f, s in zip(self.cfg["flaps"], r.info["stations"])]
        fe = build_flap_rotor(self.cfg["model"], placed, self.cfg["control"], self.cfg["mu"])
        rv = fe.solve_ocp(seed=r.inputs, power_budget=eps * self.ref["P_t"])
        return dict(F_v=rv.Jv / self.ref["Jv"], F_p=rv.flap_power["P_t"] / self.ref["P_t"],
                    F_J=fe.J(rv.Z, rv.inputs) / self.ref["J"], status=rv.info.get("status"),
                    budget_satisfied=rv.info.get("power_budget_satisfied"))


@dataclass
class StoredFrontResult:
    """A finished ε-constraint point read back from disk: what the summaries and the next warm start
    use (``rotor.solution`` is the NLP solution without its problem object)."""

    Jv: float
    flap_power: dict
    Z: np.ndarray
    inputs: np.ndarray
    info: dict
    rotor: SimpleNamespace
    cache_key: str = ""


class EpsilonStore:
    """The ε-constraint points of a study on disk (``dir``/*.pkl, the verifications *.json): one file
    per point, named by the SHA-1 of the points' physics fingerprint, the chain's start and ε — the
    ε-front's side of the runner's fingerprinted case records.  ``dir=None`` keeps nothing."""

    @dataclass
    class Start:
        cache_key: str

    def __init__(self, dir: Path | None, fingerprint: str, log=print):
        self.dir, self.fp, self.log = dir, fingerprint, log
        if dir is not None:
            dir.mkdir(parents=True, exist_ok=True)

    def key(self, eps: float, parent: str) -> str:
        return hashlib.sha1(f"{self.fp}:{parent}:{float(eps):.12g}".encode()).hexdigest()

    def has(self, key: str) -> bool:
        return self.dir is not None and (self.dir / f"{key}.pkl").exists()

    def load(self, key: str):
        if not self.has(key):
            return None
        try:
            r = pickle.loads((self.dir / f"{key}.pkl").read_bytes())
        except Exception:   # a truncated file of an interrupted write: solve again
            return None
        self.log(f"    epsilon point resumed from {self.dir / key}.pkl")
        return r

    def save(self, key: str, r):
        sol = copy.copy(r.rotor.solution)
        sol.problem = None   # holds the compiled NLP (closures): not picklable, not needed to warm start
        stored = StoredFrontResult(Jv=float(r.Jv), flap_power=dict(r.flap_power), Z=np.asarray(r.Z), inputs=np.asarray(r.inputs),
                                   info=dict(r.info), rotor=SimpleNamespace(solution=sol), cache_key=key)
        if self.dir is not None:
            tmp = self.dir / f"{key}.pkl.tmp"
            tmp.write_bytes(pickle.dumps(stored))
            tmp.replace(self.dir / f"{key}.pkl")
        r.cache_key = key
        return r

    def verified(self, key: str, compute) -> dict:
        f = None if self.dir is None else self.dir / f"{key}.verify.json"
        if f is not None and f.exists():
            return json.loads(f.read_text())
        v = compute()
        if f is not None:
            from .output import json_default

            f.write_text(json.dumps(v, default=json_default))
        return v
