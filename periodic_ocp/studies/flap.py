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
"""
from __future__ import annotations

import time
from pathlib import Path
from types import SimpleNamespace

from ..config import Table
from ..rotor.flap_config import read_control, read_flap_cases, read_flaps
from ..rotor.flaps import FlapError, FlapSet
from .case import Case
from .record import CaseRecord
from .rotor import read_rotor_model

__all__ = ["read_problem", "FlapStudy", "FlapAdapter", "ADAPTER", "flap_case_record", "run"]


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
    flight = problem.table("flight", {})
    mu = flight.float("mu", 0.30, ge=0.0, lt=0.5)
    flight.done()
    cases = [_case(name, c, flaps, control) for name, c in read_flap_cases(problem).items()]
    problem.done()
    return dict(title=title, mu=mu, flaps=flaps, control=control, cases=cases, **model)


def _case(name: str, c: dict, flaps, control: dict) -> Case:
    budget = c.get("power_budget_W") or control.get("power_budget_W")
    return Case(name=name, method=c["method"], inputs=tuple((f.name, control["harmonics"]) for f in flaps),
                delta=control["perturbation"], iterations=control["iterations"],
                free_harmonics=control["free_harmonics"], verify=c["method"] != "tmatrix",
                extra=(("power_budget_W", budget), ("actuator", c.get("actuator", "linear"))))


class FlapStudy:
    """The models of one flap problem: the 2–5/rev rotor, the ``ocp_free`` rotor and the T-matrix answer."""

    def __init__(self, cfg: dict):
        from ..rotor.flap_cases import build_flap_rotor

        self.cfg = cfg
        self.rotor = build_flap_rotor(cfg, cfg["flaps"], cfg["control"], cfg["mu"])
        self.rotor.baseline()
        self._free = None
        self._tmatrix = None

    @property
    def free(self):
        if self._free is None:
            from ..rotor.flap_cases import build_flap_rotor

            c = self.cfg
            self._free = build_flap_rotor(c, c["flaps"], c["control"], c["mu"],
                                          harmonics=range(1, c["control"]["free_harmonics"] + 1))
        return self._free

    def tmatrix(self, case: Case):
        if self._tmatrix is None:
            self._tmatrix = self.rotor.tmatrix(delta=case.delta, iterations=case.iterations)
        return self._tmatrix


def flap_case_record(fr, case: Case, r, verification: dict | None = None) -> CaseRecord:
    """The :class:`~.record.CaseRecord` of a finished flap case (issue 8's summary keys)."""
    d = fr.record(r, case.method, verification)
    rec = CaseRecord(
        name=case.name, kind="flap_control", method=case.method, J=d["J"], Jv=d["Jv"], Jv_baseline=d["Jv_baseline"],
        flap_power=d["flap_power"], n_blades=fr.N, harmonic=fr.N, hub_4p=d["hub_4p"],
        hub_Np_percent=d["hub_4p_percent"], baseline_hub_Np_percent=fr.baseline().rotor.hub_np_percent(),
        hub_Np_amp=list(d["hub_4p"].values()), baseline_hub_Np_amp=list(d["hub_4p_baseline"].values()),
        flaps=d["flaps"], actuator=case.option("actuator", "linear"), status=d["status"],
        solver=dict(status=d["status"], iterations=d["iterations"]), wall_time_s=d["wall_time_s"],
        response_solves=d["response_solves"], trim=d["trim"], verification=verification,
        info=dict(Jv_ratio=d["Jv_ratio"], Z=d["Z"], units=d["units"]))
    if "scale" in r.info:
        rec.scale = r.info["scale"]
    return rec


class FlapAdapter:
    """The model adapter of ``kind = "flap_control"`` (see :mod:`periodic_ocp.studies.runner`)."""

    kind = "flap_control"

    @staticmethod
    def group_key(problem, case: Case) -> tuple:
        return (case.option("actuator", "linear"), case.delta, case.iterations)

    @staticmethod
    def build(problem, case: Case) -> FlapStudy:
        return FlapStudy(problem.config)

    @staticmethod
    def run(model: FlapStudy, problem, case: Case, log) -> CaseRecord:
        t0 = time.perf_counter()
        m = case.method
        tm = model.tmatrix(case)
        if m == "tmatrix":
            fr = model.rotor
            rec = flap_case_record(fr, case, tm)
            rec.info.update(tmatrix=dict(history=tm.info["history"], beta_sensitivity=fr.beta_sensitivity(
                tm.info["T"], tm.info["z0"], [1e-8, 1e-7, 1e-6, 1e-5, 1e-4])))
        else:
            from ..rotor.flap_cases import expand_inputs

            fr, seed = model.rotor, tm.inputs
            if m == "ocp_free":
                fr = model.free
                seed = expand_inputs(tm.inputs, model.rotor, fr)
            budget_W = case.option("power_budget_W")
            r = fr.solve_ocp(seed=seed, power_budget=None if budget_W is None else budget_W / fr.power_unit_W)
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
        return (f"{rec.method} ({rec.actuator}): Jv/Jv0 = {rec.Jv / rec.Jv_baseline:.4f}, "
                f"P_t = {rec.flap_power['P_t_W']:.3f} W, peak δ = {peak:.2f}°, {rec.wall_time_s:.1f} s, "
                f"{rec.response_solves} response solves")


ADAPTER = FlapAdapter()


def run(problem: Table, out: Path, log) -> dict:
    """``periodic-ocp run`` of a flap problem: every case through :func:`~.runner.run_cases`
    (records in ``out/cases/*.json`` and ``out/records.csv``)."""
    from .problem import RotorProblem
    from .record import write_csv
    from .runner import run_cases

    rp = problem if isinstance(problem, RotorProblem) else RotorProblem.from_dict(problem.to_dict(), problem.source)
    cfg = rp.config
    out.mkdir(parents=True, exist_ok=True)
    records = run_cases(rp, out=out, log=log, errors="raise")
    write_csv(records, out / "records.csv")
    return dict(title=cfg["title"], mu=cfg["mu"], cases={k: r.to_dict() for k, r in records.items()},
                model=dict(mode_set=cfg["model"]["mode_set"], inflow=cfg["model"]["inflow"].name,
                           grid=dict(n_elements=cfg["grid"].n_elements, degree=cfg["grid"].degree)))
