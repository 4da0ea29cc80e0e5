"""``kind = "flap_control"``: active trailing-edge flaps (flap paper, Sec. III–IV) on the study pipeline.

Problem file: the rotor-model tables of :mod:`.rotor` (``[blade]``, ``[rotor]`` …, ``[model]``,
``[grid]``, ``[solver]``, ``[aero]``) plus ``[flaps]``, ``[control]``, ``[flight]`` and
``[cases.NAME]`` (:mod:`periodic_ocp.rotor.flap_config`).  :func:`read_problem` is this kind's
reader (:data:`~.problem.READERS`), :data:`ADAPTER` its model adapter (:data:`~.runner.ADAPTERS`), so
every case runs through :func:`~.runner.run_cases` (resume, fingerprint, progress, executor).

One model per actuator: a :class:`FlapStudy` holding the :class:`~periodic_ocp.rotor.flap_rotor.FlapRotor`
(2–5/rev inputs), the band-limited rotor of ``ocp_free`` (1…n/rev, built on demand) and the T-matrix
answer, which seeds the OCPs (computed once per model, whichever case needs it first; an OCP case's
``response_solves`` include it).  Every OCP optimum is verified (:meth:`FlapRotor.verify`).

Summary ``cases``: one :class:`~.record.CaseRecord` per case with ``method``, ``Jv``, ``Jv_baseline``,
``hub_4p`` {Fx..Mz: N/rev amplitude}, ``flap_power`` {P_t, P_t_W, …}, ``flaps`` [{station,
delta_harmonics, delta_peak_deg}], ``status``, ``wall_time_s``, ``response_solves`` (issue 8).

With ``[model] inflow = "free_wake"`` (issue 11, :mod:`periodic_ocp.rotor.flap_wake`) the baseline is
the converged wake ↔ trim iteration, the T-matrix is identified on the baseline's frozen wake and its
answer reported on its own converged wake, the OCPs are re-solved between wake updates; each record's
``details["free_wake"]`` gives the outer iterations of the method (``outer_iterations``) and of the
baseline, and the T-matrix's Jv on the frozen wake (``method.Jv_baseline_wake``).
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from types import SimpleNamespace

from ..config import Table
from ..rotor.flap_voltage import VoltageStudy
from ..rotor.flap_config import read_control, read_flap_cases, read_flaps
from ..rotor.flaps import FlapError, FlapSet
from .case import Case
from .record import CaseRecord
from .rotor import read_rotor_model

ROOT = Path(__file__).resolve().parents[2]

__all__ = ["read_problem", "FlapStudy", "FlapAdapter", "ADAPTER", "flap_case_record", "free_wake_details",
           "tmatrix_on_own_wake", "run"]


def read_problem(problem: Table) -> dict:
    """The validated flap_control configuration (one-line ConfigError naming the key)."""
    problem.str("kind", choices=("flap_control",))
    title = problem.str("title", "trailing-edge flap control")
    model = read_rotor_model(problem)
    flaps = read_flaps(problem.table("flaps"))
    try:   # the flap geometry against the blade (inside the aerodynamic span, no overlap), before any solve
        FlapSet._validate(SimpleNamespace(flaps=flaps), model["aero"].root_cutout)
    except FlapError as err:
        raise problem.error(err.field, err.message) from None
    control = read_control(problem.table("control", {}), len(flaps))
    actuator = _read_actuator(problem, control) if "actuator" in problem.keys() else None
    if actuator is not None and model["model"]["inflow"].name == "free_wake":
        raise problem.error("actuator", "the voltage actuator runs with Drees inflow; the free wake "
                                        "([model] inflow = \"free_wake\") takes the deflection input (no [actuator])")
    flight = problem.table("flight", {})
    mu = flight.float("mu", 0.30, ge=0.0, lt=0.5)
    flight.done()
    cases = [_case(name, c, flaps, control) for name, c in read_flap_cases(problem).items()]
    for c in cases:
        if c.option("actuator") != "deflection" and c.method == "ocp_free":
            raise problem.error(f"cases.{c.name}.method", "ocp_free needs the deflection input (no [actuator] table)")
    problem.done()
    return dict(title=title, mu=mu, flaps=flaps, control=control, actuator=actuator, cases=cases, **model)


def _read_actuator(problem: Table, control: dict) -> dict:
    """``[actuator]``: the voltage actuator's data file and its T-matrix step (issue 9)."""
    t = problem.table("actuator")
    name = t.str("data")
    src = Path(problem.source.replace(" (modified)", ""))
    here = [src.parent / name] if src.parent.exists() else []
    found = [p for p in [Path(name), *here, ROOT / "problems" / name] if p.is_file()]
    if not found:
        raise t.error("data", f"actuator data file {name!r} not found")
    hs = t.ints("harmonics", list(control["harmonics"]), min_length=1)
    if any(n <= 0 for n in hs) or len(set(hs)) != len(hs):
        raise t.error("harmonics", f"distinct harmonics >= 1 needed (the DC bias is separate), got {hs}")
    out = dict(data=str(found[0].resolve()), harmonics=tuple(hs),
               perturbation_V=t.float("perturbation_V", 10.0, gt=0.0, le=50.0))
    t.done()
    return out


def _case(name: str, c: dict, flaps, control: dict) -> Case:
    budget = c.get("power_budget_W") or control.get("power_budget_W")
    return Case(name=name, method=c["method"], inputs=tuple((f.name, control["harmonics"]) for f in flaps),
                delta=control["perturbation"], iterations=control["iterations"],
                free_harmonics=control["free_harmonics"], verify=c["method"] != "tmatrix",
                extra=(("power_budget_W", budget), ("actuator", c.get("actuator", "deflection"))))


class FlapStudy:
    """The models of one flap problem: the 2–5/rev rotor, the ``ocp_free`` rotor and the T-matrix answer."""

    def __init__(self, cfg: dict):
        from ..rotor.flap_cases import build_flap_rotor

        self.cfg = cfg
        self.rotor = build_flap_rotor(cfg, cfg["flaps"], cfg["control"], cfg["mu"])
        self.rotor.baseline()
        self._free = None
        self._tmatrix = self._tmatrix_own = None

    @property
    def free(self):
        if self._free is None:
            from ..rotor.flap_cases import build_flap_rotor

            c = self.cfg
            self._free = build_flap_rotor(c, c["flaps"], c["control"], c["mu"],
                                          harmonics=range(1, c["control"]["free_harmonics"] + 1))
        return self._free

    def tmatrix(self, case: Case):
        """The T-matrix answer (on the baseline's frozen wake with the free wake: the OCPs' seed)."""
        if self._tmatrix is None:
            self._tmatrix = self.rotor.tmatrix(delta=case.delta, iterations=case.iterations)
        return self._tmatrix

    def tmatrix_reported(self, case: Case):
        """The T-matrix answer as reported: with the free wake re-evaluated on its own converged wake
        (:func:`~periodic_ocp.rotor.flap_wake.evaluate_own_wake`; ``info["free_wake"]`` keeps Jv on the
        baseline's frozen wake, where it was identified), else :meth:`tmatrix`."""
        tm = self.tmatrix(case)
        if not self.rotor.free_wake:
            return tm
        if self._tmatrix_own is None:
            self._tmatrix_own = tmatrix_on_own_wake(self.rotor, tm)
        return self._tmatrix_own


def tmatrix_on_own_wake(fr, tm):
    """The T-matrix answer ``tm`` (identified on the baseline's frozen wake) re-evaluated on its own
    converged wake (:func:`~periodic_ocp.rotor.flap_wake.evaluate_own_wake`): the reported answer with
    the free wake (``info["free_wake"]`` keeps Jv on the frozen wake; wall time includes ``tm``'s)."""
    from ..rotor.flap_wake import evaluate_own_wake

    own = evaluate_own_wake(fr, tm.inputs, tm)
    own.info = {**tm.info, "free_wake": own.info["free_wake"], "status": own.info["status"],
                "iterations": own.info["iterations"]}
    own.wall_time_s += tm.wall_time_s
    return own


def free_wake_details(fr, r) -> dict:
    """A record's ``details`` with the free wake: the outer wake ↔ solve iterations of the method
    (``r.info["free_wake"]``) and of the baseline (its summary, Jv_baseline there)."""
    fw = r.info.get("free_wake")
    return dict(free_wake=dict(method=fw, baseline=fr.wake_info.get("baseline"),
                               outer_iterations=(fw or {}).get("outer_iterations"),
                               baseline_outer_iterations=fr.wake_info["baseline"]["outer_iterations"]))


def flap_case_record(fr, case: Case, r, verification: dict | None = None) -> CaseRecord:
    """The :class:`~.record.CaseRecord` of a finished flap case (issue 8's summary keys)."""
    d = fr.record(r, case.method, verification)
    rec = CaseRecord(
        name=case.name, kind="flap_control", method=case.method, J=d["J"], Jv=d["Jv"], Jv_baseline=d["Jv_baseline"],
        flap_power=d["flap_power"], n_blades=fr.N, harmonic=fr.N, hub_4p=d["hub_4p"],
        hub_Np_percent=d["hub_4p_percent"], baseline_hub_Np_percent=fr.baseline().rotor.hub_np_percent(),
        hub_Np_amp=list(d["hub_4p"].values()), baseline_hub_Np_amp=list(d["hub_4p_baseline"].values()),
        flaps=d["flaps"], actuator=case.option("actuator", "deflection"), status=d["status"],
        solver=dict(status=d["status"], iterations=d["iterations"]), wall_time_s=d["wall_time_s"],
        response_solves=d["response_solves"], trim=d["trim"], verification=verification,
        info=dict(Jv_ratio=d["Jv_ratio"], Z=d["Z"], units=d["units"]))
    if "scale" in r.info:
        rec.scale = r.info["scale"]
    if fr.free_wake:   # outer wake ↔ solve iterations of this method and of the baseline
        rec.details = free_wake_details(fr, r)
    return rec


def voltage_case_record(vs: VoltageStudy, case: Case, log) -> CaseRecord:
    """A voltage-actuator case: the T-matrix through the exact actuator, or the OCP through the
    surrogate (seeded by it); both re-evaluated with the exact actuator in the loop (reported ``Jv``
    and ``flap_power``), the surrogate's claim in ``Jv_surrogate``."""
    t0 = time.perf_counter()
    tm = vs.tmatrix()
    if case.method == "tmatrix":
        ans = tm
    elif case.method == "ocp":
        ans = vs.ocp()
    else:
        raise ValueError(f"case {case.name!r}: method {case.method!r} is not available with a voltage actuator")
    plant, fr = vs.plant, vs.plant.rotor
    r, acts = ans["exact"], ans["actuation"]
    b = fr.baseline()
    from ..rotor.hub_loads import HUB_COMPONENTS

    amp = r.rotor.hub_np_amplitude()
    volts = plant.voltage_report(acts, ans["harmonics_V"], [f.name for f in fr.flap_list])
    flaps = [dict(name=f.name, station=f.station, delta_peak_deg=float(np.max(np.abs(a["delta_deg"]))),
                  delta_harmonics={str(n): [float(a["delta_coef_deg"][2 * i]), float(a["delta_coef_deg"][2 * i + 1])]
                                   for i, n in enumerate(fr.actuator.harmonics)}, delta_truncation=a["truncation"])
             for f, a in zip(fr.flap_list, acts)]
    u_lo, u_hi = vs.act.u_min, vs.act.u_max
    excess = max(max(u_lo - v["min_V"], v["max_V"] - u_hi, 0.0) for v in volts)
    rec = CaseRecord(
        name=case.name, kind="flap_control", method=case.method, J=vs.J(ans), Jv=r.Jv, Jv_baseline=b.Jv,
        Jv_surrogate=ans.get("Jv_surrogate"), flap_power=r.flap_power, n_blades=fr.N, harmonic=fr.N,
        hub_4p={k: float(amp[i]) for i, k in enumerate(HUB_COMPONENTS)},
        hub_Np_percent=r.rotor.hub_np_percent(), baseline_hub_Np_percent=b.rotor.hub_np_percent(),
        hub_Np_amp=amp.tolist(), baseline_hub_Np_amp=b.rotor.hub_np_amplitude().tolist(),
        flaps=flaps, actuator=vs.kind, voltage=volts, status=ans["status"],
        solver=dict(status=ans["status"], iterations=ans.get("iterations")), wall_time_s=ans["wall_time_s"],
        response_solves=ans["response_solves"], peak_violation=excess, scale=ans.get("scale"),
        trim={k: v for k, v in r.rotor.trim.items() if k.endswith("_deg")},
        verification=dict(voltage_excess_V=excess, voltage_limits_V=[u_lo, u_hi], exact_resolve=True,
                          verified=bool(excess <= 1e-9)),
        info=dict(Jv_ratio=r.Jv / b.Jv, Jv_surrogate_ratio=None if ans.get("Jv_surrogate") is None
                  else ans["Jv_surrogate"] / b.Jv, flap_power_surrogate=ans.get("flap_power_surrogate"),
                  surrogate_steady_V=ans.get("surrogate_steady_V"), beta_per_V2=vs.beta_V,
                  units=dict(Z="m0 Omega^2 R^2 (forces), m0 Omega^2 R^3 (moments)", voltage="V", delta="deg")))
    rec.case_wall_time_s = time.perf_counter() - t0
    if excess > 1e-9:
        log(f"    WARNING: {case.name}: voltage exceeds its limits by {excess:.3g} V on the dense grid")
    return rec


class FlapAdapter:
    """The model adapter of ``kind = "flap_control"`` (see :mod:`periodic_ocp.studies.runner`)."""

    kind = "flap_control"

    @staticmethod
    def group_key(problem, case: Case) -> tuple:
        return (case.option("actuator", "deflection"), case.delta, case.iterations)

    @staticmethod
    def build(problem, case: Case):
        kind = case.option("actuator", "deflection")
        if kind == "deflection":
            return FlapStudy(problem.config)
        return VoltageStudy(problem.config, kind)

    @staticmethod
    def run(model, problem, case: Case, log) -> CaseRecord:
        if isinstance(model, VoltageStudy):
            return voltage_case_record(model, case, log)
        t0 = time.perf_counter()
        m = case.method
        model.rotor.log = log if model.rotor.free_wake else None   # the free wake's outer iterations
        tm = model.tmatrix(case)
        if m == "tmatrix":
            fr = model.rotor
            r = model.tmatrix_reported(case)
            rec = flap_case_record(fr, case, r)
            rec.info.update(tmatrix=dict(history=tm.info["history"], beta_sensitivity=fr.beta_sensitivity(
                tm.info["T"], tm.info["z0"], [1e-8, 1e-7, 1e-6, 1e-5, 1e-4])))
        else:
            from ..rotor.flap_cases import expand_inputs

            fr, seed = model.rotor, tm.inputs
            if m == "ocp_free":
                fr = model.free
                fr.log = model.rotor.log
                seed = expand_inputs(tm.inputs, model.rotor, fr)
            budget_W = case.option("power_budget_W")
            budget = None if budget_W is None else budget_W / fr.power_unit_W
            if fr.free_wake:   # the wake frozen inside IPOPT, updated between OCP solves
                from ..rotor.flap_wake import restore_field, solve_ocp_free_wake

                r = solve_ocp_free_wake(fr, seed, power_budget=budget)
                restore_field(fr, r)   # verify on the OCP's own converged wake
            else:
                r = fr.solve_ocp(seed=seed, power_budget=budget)
            r.response_solves += tm.response_solves   # the case's cost includes its T-matrix start
            rec = flap_case_record(fr, case, r, fr.verify(r))
            rec.info.update(power_budget_W=budget_W, power_budget_satisfied=r.info.get("power_budget_satisfied"))
            if not rec.verification["verified"]:
                log(f"    WARNING: {case.name} failed its independent verification: {rec.verification}")
        rec.case_wall_time_s = time.perf_counter() - t0
        return rec

    @staticmethod
    def progress(rec: CaseRecord) -> str:
        peak = max(f["delta_peak_deg"] for f in rec.flaps)
        extra = ""
        if rec.voltage:
            sur = "" if rec.Jv_surrogate is None else f" (surrogate {rec.Jv_surrogate / rec.Jv_baseline:.4f})"
            extra = f"{sur}, u ∈ [{min(v['min_V'] for v in rec.voltage):.1f}, {max(v['max_V'] for v in rec.voltage):.1f}] V"
        fw = (rec.details or {}).get("free_wake")
        if fw:
            extra += f", free wake: {fw['outer_iterations']} outer iterations (baseline {fw['baseline_outer_iterations']})"
        return (f"{rec.method} ({rec.actuator}): Jv/Jv0 = {rec.Jv / rec.Jv_baseline:.4f}, "
                f"P_t = {rec.flap_power['P_t_W']:.3f} W, peak δ = {peak:.2f}°{extra}, {rec.wall_time_s:.1f} s, "
                f"{rec.response_solves} response solves")


ADAPTER = FlapAdapter()


def run(problem: Table, out: Path, log) -> dict:
    """``periodic-ocp run`` of a flap problem: every case through :func:`~.runner.run_cases`
    (records in ``out/cases/*.json`` and ``out/records.csv``)."""
    from .runner import model_summary, run_problem

    rp, records = run_problem(problem, out, log)
    cfg = rp.config
    return dict(title=cfg["title"], mu=cfg["mu"], cases={k: r.to_dict() for k, r in records.items()},
                model=model_summary(cfg))
