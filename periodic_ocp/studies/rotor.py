"""``kind = "rotor"``: the trimmed, uncontrolled rotor in level flight — trim, hub and root loads.

Problem file (with ``include = ["data/rotor_table_h1.toml"]`` for Table H.1):

``[blade]``, ``[devices.*]``   the blade (:mod:`periodic_ocp.rotor.blade_config`)
``[rotor]`` … ``[air]``         rotor and vehicle data (:mod:`periodic_ocp.rotor.rotor_data`)
``[aero]``, ``[model]``, ``[grid]``, ``[solver]``   (:mod:`periodic_ocp.rotor.rotor_config`)
``[cases.NAME]``               ``mu`` (advance ratio V/ΩR) and optionally ``[cases.NAME.reference]``:
                               the seed's values to print beside ours — ``source``,
                               ``Fz0_lb``, ``Mz0_ftlb``, ``hub_4p_percent`` {Fx … Mz},
                               ``root_load_harmonics`` {Sr, Sx, Sz, Mphi, Mbeta, Mzeta: 1…5/rev},
                               ``root_load_units`` ("fraction": of Fz0/Mz0, as Tables 4.1b, 6.2b/d;
                               "nondimensional": m0Ω²R², m0Ω²R³, as Tables 8.2b–e — RECONSTRUCTED_DATA),
                               ``tip_response`` {w, v, phi: 1…5/rev}
``[output]``                   ``figures`` (true), ``n_samples`` (360 per revolution)

Summary: ``cases`` (and, for one case, the same keys at the top level): ``trim`` (deg), ``Fz0_lb``,
``Mz0_ftlb``, ``hub_steady``, ``n_blades`` and ``harmonic`` (= N), ``hub_Np_percent`` (the N/rev hub loads in
% Fz0 / % Mz0), ``hub_Np`` (nondimensional cos/sin),
``root_load_harmonics`` (amplitudes 1…5/rev in the seed's Table 4.1b form, fractions of Fz0/Mz0) and
``root_load_harmonics_nondim``, ``tip_response_harmonics``, ``energy_method_torque_ftlb``,
``solver``, ``wall_time_s``, ``reference`` (the seed's numbers and ours/seed).
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ..config import Table
from ..core.fourier import harmonic_amplitudes
from ..rotor.blade_config import read_blade_and_devices
from ..rotor.coupled import ROOT_LOADS, CoupledRotor, RotorResult
from ..rotor.hub_loads import HUB_COMPONENTS
from ..rotor.rotor_config import read_aero, read_grid, read_inflow, read_model, read_solver
from ..rotor.rotor_data import read_rotor_data
from ..rotor.vehicle import energy_method_torque
from .case import Case
from .record import CaseRecord

TIP = ("w", "v", "phi")


def read_reference(t: Table) -> dict:
    ref = dict(source=t.str("source", "seed"))
    for k in ("Fz0_lb", "Mz0_ftlb"):
        v = t.float(k, None, gt=0.0)
        if v is not None:
            ref[k] = v
    if "hub_4p_percent" in t:
        h = t.table("hub_4p_percent")
        ref["hub_4p_percent"] = {k: h.float(k, ge=0.0) for k in HUB_COMPONENTS}
        h.done()
    if "root_load_harmonics" in t:
        r = t.table("root_load_harmonics")
        ref["root_load_harmonics"] = {k: r.floats(k, length=5) for k in ROOT_LOADS if k in r}
        r.done()
    ref["root_load_units"] = t.str("root_load_units", "fraction", choices=("fraction", "nondimensional"))
    if "tip_response" in t:
        r = t.table("tip_response")
        ref["tip_response"] = {k: r.floats(k, length=5) for k in TIP if k in r}
        r.done()
    t.done()
    return ref


def read_rotor_model(problem: Table) -> dict:
    """The tables every rotor study shares: blade and devices, rotor data, aero, model, grid, solver."""
    blade, devices = read_blade_and_devices(problem)
    rotor = read_rotor_data(problem)
    out = dict(blade=blade, devices=devices, rotor=rotor,
               aero=read_aero(problem.table("aero", {}), rotor, blade.props.hub_offset),
               model=read_model(problem.table("model", {})), grid=read_grid(problem.table("grid", {})),
               solver=read_solver(problem.table("solver", {})))
    read_inflow(problem, out["model"], rotor, out["aero"])
    return out


def read_problem(problem: Table) -> dict:
    problem.str("kind", choices=("rotor",))
    title = problem.str("title", "trimmed rotor")
    model_cfg = read_rotor_model(problem)
    for d in model_cfg["devices"]:
        if d.modulation.active:
            raise problem.error(f"devices.{d.name}.modulation",
                                "kind = 'rotor' solves the uncontrolled rotor; prescribe a modulation with "
                                "kind = 'semi_active' and method = 'fixed'")
    out = problem.table("output", {})
    figures, n_samples = out.bool("figures", True), out.int("n_samples", 360, ge=36, le=10000)
    out.done()
    cases = {}
    for name, t in problem.named_tables("cases").items():
        c = dict(mu=t.float("mu", ge=0.0, lt=0.5))
        c["reference"] = read_reference(t.table("reference")) if "reference" in t else None
        t.done()
        cases[name] = c
    if not cases:
        raise problem.error("cases", "at least one flight condition [cases.NAME] with mu is needed")
    problem.done()
    return dict(title=title, figures=figures, n_samples=n_samples, cases=cases, **model_cfg)


def case_record(cfg: dict, cr: CoupledRotor, res: RotorResult, mu: float) -> dict:
    rotor = cfg["rotor"]
    F, Mu = rotor.force_unit_lb, rotor.moment_unit_ftlb
    Fz0, Mz0 = res.Fz0, res.Mz0
    K = 5
    root = harmonic_amplitudes(res.root_harmonics, K)
    frac = np.vstack([root[:3] / Fz0, root[3:] / Mz0])
    tip = harmonic_amplitudes(res.tip_harmonics, K)
    C_T = Fz0 * rotor.ct_per_force
    sol = res.solution
    rec = dict(
        mu=mu, trim={k: v for k, v in res.trim.items() if k.endswith("_deg")} | {"T_tr": res.trim["T_tr"],
                                                                                 "T_tr_lb": res.trim["T_tr"] * F},
        inflow=dict(zip(cr.inflow.state_names, res.inflow.tolist())),
        Fz0_lb=Fz0 * F, Mz0_ftlb=Mz0 * Mu, C_T=C_T, C_T_over_sigma=C_T / rotor.solidity,
        hub_steady=dict(zip(HUB_COMPONENTS, res.hub_steady.tolist())),
        n_blades=cr.N, harmonic=cr.N,
        hub_Np_percent=res.hub_np_percent(),
        hub_Np={k: {"cos": float(res.hub_np[i, 0]), "sin": float(res.hub_np[i, 1])} for i, k in enumerate(HUB_COMPONENTS)},
        root_load_harmonics={k: frac[i].tolist() for i, k in enumerate(ROOT_LOADS)},
        root_load_harmonics_nondim={k: root[i].tolist() for i, k in enumerate(ROOT_LOADS)},
        root_load_note="amplitudes at 1..5/rev at the blade root (hub offset), rotating frame; "
                       "'root_load_harmonics' in fractions of Fz0 (shears) and Mz0 (moments) as the "
                       "seed's Table 4.1b, '_nondim' in m0Ω²R², m0Ω²R³",
        tip_response_harmonics={k: tip[i].tolist() for i, k in enumerate(TIP)},
        energy_method_torque_ftlb=energy_method_torque(C_T, mu, rotor) * Mu,
        modes=dict(mode_set=cr.basis.modes.labels, frequencies_per_rev=cr.basis.frequencies.tolist()),
        solver=dict(status=sol.stats.status, iterations=res.extra.get("iterations"),
                    response_iterations=res.extra.get("response_iterations"),
                    primal_infeasibility=sol.stats.primal_infeasibility),
        wall_time_s=res.wall_time_s)
    return rec


def compare(rec: dict, ref: dict | None) -> dict | None:
    if ref is None:
        return None
    out = dict(source=ref["source"])
    for k in ("Fz0_lb", "Mz0_ftlb"):
        if k in ref:
            out[k] = dict(seed=ref[k], ours=rec[k], ratio=rec[k] / ref[k])
    if "hub_4p_percent" in ref and rec["n_blades"] == 4:  # the seed's rotor is four-bladed
        out["hub_4p_percent"] = {k: dict(seed=v, ours=rec["hub_Np_percent"][k],
                                         ratio=rec["hub_Np_percent"][k] / v if v else None)
                                 for k, v in ref["hub_4p_percent"].items()}
    if "root_load_harmonics" in ref:
        key = "root_load_harmonics" if ref["root_load_units"] == "fraction" else "root_load_harmonics_nondim"
        out["root_load_harmonics"] = {
            k: dict(seed=v, ours=rec[key][k], ratio=[o / abs(s) if s else None for o, s in zip(rec[key][k], v)])
            for k, v in ref["root_load_harmonics"].items()}
        out["root_load_units"] = ref["root_load_units"]
    if "tip_response" in ref:
        out["tip_response"] = {k: dict(seed=v, ours=rec["tip_response_harmonics"][k],
                                       ratio=[o / abs(s) if s else None for o, s in zip(rec["tip_response_harmonics"][k], v)])
                               for k, v in ref["tip_response"].items()}
    return out


def build_rotor(cfg: dict, mu: float, controls=()) -> CoupledRotor:
    m = cfg["model"]
    return CoupledRotor(cfg["blade"].fem, cfg["devices"], cfg["rotor"], cfg["aero"], m["inflow"], mu,
                        mode_set=m["mode_set"], grid=cfg["grid"], controls=controls, nonlinear=m["nonlinear"],
                        n_gauss=m["n_gauss"], options=cfg["solver"])


class RotorAdapter:
    """The model adapter of ``kind = "rotor"`` (see :mod:`periodic_ocp.studies.runner`): one
    :class:`~periodic_ocp.rotor.coupled.CoupledRotor` per advance ratio, trimmed by ``solve_trim``;
    the record's ``details`` are :func:`case_record`'s dict (with the samples the figures need)."""

    kind = "rotor"

    @staticmethod
    def group_key(problem, case: Case) -> float:
        return case.option("mu")

    @staticmethod
    def build(problem, case: Case) -> CoupledRotor:
        return build_rotor(problem.config, case.option("mu"))

    @staticmethod
    def run(cr: CoupledRotor, problem, case: Case, log) -> CaseRecord:
        cfg = problem.config
        t0 = time.perf_counter()
        wake = None
        if cr.inflow.name == "free_wake":  # frozen-wake solves and wake updates to convergence
            from ..rotor.wake.coupling import couple_free_wake

            wake = couple_free_wake(cr, log=log, **cr.inflow.coupling)
            res = wake.result
        else:
            res = cr.solve_trim()
        rec = case_record(cfg, cr, res, case.option("mu"))
        if wake is not None:
            rec["free_wake"] = wake.summary()
        rec["reference"] = compare(rec, case.option("reference"))
        rec["wall_time_s"] = time.perf_counter() - t0
        if cfg["figures"]:
            s = cr.sample(res.solution, cfg["n_samples"])
            rec["samples"] = {k: np.asarray(s[k]).tolist() for k in ("psi", "root", "tip")}
        return CaseRecord(name=case.name, kind="rotor", method="trim", n_blades=rec["n_blades"],
                          harmonic=rec["harmonic"], hub_Np_percent=rec["hub_Np_percent"], Fz0=res.Fz0,
                          Mz0=res.Mz0, solver=rec["solver"], trim=rec["trim"], wall_time_s=rec["wall_time_s"],
                          details=rec)

    @staticmethod
    def progress(r: CaseRecord) -> str:
        d = r.details
        return (f"mu = {d['mu']:.3f}, Fz0 = {d['Fz0_lb']:.0f} lb, Mz0 = {d['Mz0_ftlb']:.0f} ft·lb, "
                f"{d['harmonic']}/rev hub loads [% Fz0, % Mz0] "
                + " ".join(f"{k} {v:.3f}" for k, v in d["hub_Np_percent"].items())
                + f" ({d['wall_time_s']:.1f} s)\n    trim: "
                + ", ".join(f"{k[:-4]} {v:.3f}°" for k, v in d["trim"].items() if k.endswith("_deg")))


ADAPTER = RotorAdapter()


def run(problem: Table, out: Path, log) -> dict:
    """``periodic-ocp run`` of a rotor problem: every flight condition through
    :func:`~.runner.run_cases` (records in ``out/cases/*.json``; resumable)."""
    from .problem import RotorProblem
    from .runner import run_cases

    rp = RotorProblem.of(problem)
    cfg = rp.config
    out.mkdir(parents=True, exist_ok=True)
    todo = [Case(name=name, method="trim", inputs=(), limit=None, verify=False,
                 extra=(("mu", c["mu"]), ("reference", c["reference"]))) for name, c in cfg["cases"].items()]
    records = run_cases(rp, todo, out=out, log=log, errors="raise")
    cases = {}
    for name, r in records.items():
        rec = r.details
        rec["wall_time_s"] += r.setup_s or 0.0          # the rotor's build counts, as before
        samples = rec.pop("samples", None)
        if cfg["figures"]:
            from .rotor_plots import plot_case

            rec["figures"] = plot_case(out, name, samples, r.Fz0, r.Mz0, rec)
        cases[name] = rec
    summary = dict(title=cfg["title"], cases=cases,
                   model=dict(mode_set=cfg["model"]["mode_set"], nonlinear=cfg["model"]["nonlinear"],
                              inflow=cfg["model"]["inflow"].name, root_cutout=cfg["aero"].root_cutout,
                              grid=dict(n_elements=cfg["grid"].n_elements, degree=cfg["grid"].degree,
                                        scheme=cfg["grid"].scheme)))
    if len(cases) == 1:
        summary.update(next(iter(cases.values())))
    return summary
