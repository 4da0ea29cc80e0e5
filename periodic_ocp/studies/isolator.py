"""The Ch. 9 semi-active isolator study (``kind = "isolator"``): passive, T-matrix and periodic OCP.

Each case of the problem file gives a device (stiffness or damper) and a method:

* ``passive`` — u = 0 (Fig. 9.6), or a constant ``u_constant`` (a softer/stiffer passive device
  within the same limits — the reference a free-form input must also beat);
* ``tmatrix`` — the seed's open-loop T-matrix input (Eq. 9.7, 9.12) on the 2Ω harmonics, W1 = I,
  W2 = 0, without limits (Fig. 9.7, §9.4.2.2);
* ``tmatrix_scaled`` — the same, "scaled down" to |u| ≤ limit (Eq. 9.10, Fig. 9.8, 9.10);
* ``ocp_harmonic`` — u(t) restricted to chosen harmonics (default 2Ω), optimised directly with
  |u(t)| ≤ limit as a path constraint;
* ``ocp_free`` — u(t) a free piecewise-linear periodic signal under the same limit; with
  ``zero_mean = true`` its mean is held at zero (the baseline device property, like the seed's
  2Ω input), otherwise the optimiser may also shift the mean property.

OCP objectives: ``first_harmonic`` (|Fs(Ω)|², the seed's z) or ``total_force`` (mean square of the
oscillating support force, all harmonics).  Passive and T-matrix steady states come from the exact
monodromy orbit; every OCP optimum is re-simulated the same way from its own u(t) and the agreement
is reported (``verification``).
"""
from __future__ import annotations

import math
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..config import Table
from ..core import CollocationGrid, FreeControl, HarmonicControl, IpoptOptions
from .case import Case
from .record import CaseRecord
from ..isolator import (OBJECTIVES, IsolatorParams, SharedIsolatorOCP, harmonic_input,
                        passive_transmissibility, periodic_steady_state)

METHODS = ("passive", "tmatrix", "tmatrix_scaled", "ocp_harmonic", "ocp_free")
DEVICES = ("stiffness", "damper")
DEFAULT_FILE = Path(__file__).resolve().parent.parent / "data" / "ch9_isolator.toml"
REPORT_HARMONICS = (1, 2, 3, 4, 5, 6, 7)


def default_problem_dict() -> dict:
    """The built-in default: the packaged copy of ``problems/ch9_isolator.toml``."""
    import tomllib

    return tomllib.loads(DEFAULT_FILE.read_text())


# -- reading the problem file --------------------------------------------------------------------
def read_system(t: Table) -> IsolatorParams:
    """``[system]`` — Table 9.1 values by default."""
    d = IsolatorParams()
    p = dict(m=t.float("m", d.m, gt=0), C0=t.float("C0", d.C0, ge=0), K0=t.float("K0", d.K0, gt=0),
             K1_ratio=t.float("K1_ratio", d.K1_ratio, ge=0, lt=1.5),
             C1_ratio=t.float("C1_ratio", d.C1_ratio, ge=0, le=1),
             F0=t.float("F0", d.F0, gt=0), omega=t.float("omega", d.omega, gt=0))
    t.done()
    return IsolatorParams(**p)


def _check_system(problem: Table, p: IsolatorParams, cases: list) -> None:
    """Degenerate systems the cases would meet, as one-line errors naming the key: a device without
    authority (T-matrix Hessian singular), a spring or damper that goes negative within a case's limit
    (K(u) = K0 (1 + K1/K0 u), C(u) = C0 (1 + C1/C0 u), |u| ≤ L, Eq. 9.8), and an undamped system driven
    at its resonance Ω = √(K0/m) (no periodic steady state)."""
    s = problem.table("system", {})
    if p.C0 == 0 and abs(p.omega - np.sqrt(p.K0 / p.m)) <= 1e-6 * p.omega:
        raise s.error("C0", f"0 with Ω = √(K0/m) = {p.omega:g}: an undamped system driven at resonance has no "
                            "periodic steady state")
    for c in cases:
        key, ratio = ("K1_ratio", p.K1_ratio) if c["device"] == "stiffness" else ("C1_ratio", p.C1_ratio)
        if c["method"] != "passive" and (ratio == 0 or (c["device"] == "damper" and p.C0 == 0)):
            raise s.error(key if ratio == 0 else "C0", f"the {c['device']} device of case {c['name']!r} has no "
                                                      "authority (its modulation changes nothing)")
        L = c["limit"]
        if c["device"] == "stiffness" and L is not None and 1.0 - p.K1_ratio * L <= 0.0:
            raise s.error("K1_ratio", f"{p.K1_ratio:g}: the spring K0 (1 − K1/K0 · {L:g}) of case {c['name']!r} "
                                      "goes negative within its limit")


def read_grid(t: Table, period: float) -> CollocationGrid:
    g = CollocationGrid(t.int("n_elements", 60, ge=4, le=2000), t.int("degree", 3, ge=1, le=9),
                        t.str("scheme", "legendre", choices=("legendre", "radau")), period)
    t.done()
    return g


#: MUMPS fill-reducing ordering of the isolator's KKT systems: AMD (0) instead of the package default
#: METIS (5, chosen for the rotor).  Measured in one run on the default job's 11 OCP cases (60
#: elements): IPOPT 0.11 → 0.05 s on the free-form case, the same iterates (|Fs(Ω)| within 7e-16).
ISOLATOR_PIVOT_ORDER = 0
#: (IPOPT's adaptive barrier update was measured too: 163 → 123 iterations over those cases, but the
#: flat first-harmonic optima moved by up to 2.9e-6 in u2s, above this job's 1e-8 reproducibility
#: bar for its summary, so the monotone default stays.)


def read_solver(t: Table) -> IpoptOptions:
    o = IpoptOptions(linear_solver=t.str("linear_solver", "mumps", choices=("mumps", "spral")),
                     tol=t.float("tol", 1e-10, gt=0, lt=1), max_iter=t.int("max_iter", 500, ge=1),
                     print_level=t.int("print_level", 0, ge=0, le=12),
                     extra={"mumps_pivot_order": ISOLATOR_PIVOT_ORDER})
    t.done()
    return o


def read_case(name: str, t: Table) -> dict:
    device = t.str("device", choices=DEVICES)
    method = t.str("method", choices=METHODS)
    case = dict(name=name, device=device, method=method)
    if method.startswith("ocp"):
        case["objective"] = t.str("objective", "first_harmonic", choices=OBJECTIVES)
    unconstrained = t.bool("unconstrained", False)
    if unconstrained and method in ("tmatrix_scaled", "ocp_free"):
        raise t.error("unconstrained", f"method {method!r} needs a limit")
    case["limit"] = None if unconstrained else t.float("limit", 1.0, gt=0, le=1.0)
    if method == "ocp_harmonic":
        case["harmonics"] = t.ints("harmonics", [2], min_length=1, ge=1, le=20, unique=True)
    if method == "ocp_free":
        case["free_degree"] = t.int("free_degree", 1, ge=0, le=1)
        case["zero_mean"] = t.bool("zero_mean", False)
    if method == "passive":
        lim = case["limit"] if case["limit"] is not None else np.inf
        case["u_constant"] = t.float("u_constant", 0.0, ge=-lim, le=lim)
    t.done()
    return case


def read_problem(problem: Table) -> dict:
    problem.str("kind", choices=("isolator",))
    title = problem.str("title", "semi-active isolator")
    system = read_system(problem.table("system", {}))
    grid = read_grid(problem.table("grid", {}), system.period)
    solver = read_solver(problem.table("solver", {}))
    tm = problem.table("tmatrix", {})
    delta = tm.float("delta", 1e-4, gt=0, le=1)
    tm.done()
    out = problem.table("output", {})
    n_samples = out.int("n_samples", 256, ge=200, le=100000)
    figures = out.bool("figures", True)
    out.done()
    cases = [read_case(n, t) for n, t in problem.named_tables("cases").items()]
    if not cases:
        raise problem.error("cases", "at least one case is needed")
    _check_system(problem, system, cases)
    problem.done()
    return dict(title=title, system=system, grid=grid, solver=solver, delta=delta,
                n_samples=n_samples, figures=figures, cases=cases)


# -- the methods ---------------------------------------------------------------------------------
def _z(p: IsolatorParams, u) -> np.ndarray:
    """z(u) = [Fs_c(Ω), Fs_s(Ω)] of the exact periodic orbit for the 2Ω input u = [u2c, u2s]."""
    return periodic_steady_state(p, harmonic_input(u[0], u[1], p.omega)).z


def tmatrix_input(p: IsolatorParams, delta: float, limit: float | None):
    """The seed's open-loop controller (:func:`~periodic_ocp.control.tmatrix.tmatrix_control` on the
    exact steady state): T by perturbation (Eq. 9.12), u = T̄ z0 (Eq. 9.7) with W1 = I, W2 = 0, then
    scaled down to |u| ≤ limit (Eq. 9.10).  Returns (u, info)."""
    from ..control.tmatrix import single_harmonic_peak, tmatrix_control

    t0 = time.perf_counter()
    scaled = dict(peak=single_harmonic_peak, limit=limit) if limit is not None else {}
    r = tmatrix_control(lambda u: _z(p, u), np.zeros(2), delta, 1.0, 0.0, verify=False, **scaled)
    info = dict(T=r.T, z0=r.z0, unscaled=r.u_unscaled.copy(), response_solves=r.nfev,
                wall_time_s=time.perf_counter() - t0)
    return r.u, info


def _amplitudes_from_coef(c: np.ndarray, F0: float) -> dict:
    # coef layout of harmonics 0..n: [a0, a1, b1, a2, b2, ...]
    return {str(n): float(np.hypot(c[2 * n - 1], c[2 * n]) / F0) for n in REPORT_HARMONICS}


def _sample_record(t, u, x, Fs) -> dict:
    return dict(t=np.asarray(t).tolist(), u=np.asarray(u).tolist(), x=np.asarray(x).tolist(),
                Fs=np.asarray(Fs).tolist())


def input_function(ctrl, coef, period: float):
    """u(t) of a harmonic or free control with coefficients ``coef`` as a scalar Python function: the
    value of ``ctrl.evaluate(coef, [t], period)`` (the same formula) without building a basis matrix per
    call — the right-hand side of the verification's integration calls it ~1600 times per case."""
    coef = [float(c) for c in np.asarray(coef, float).ravel()]
    if isinstance(ctrl, HarmonicControl):
        w = 2 * np.pi / period
        terms, k = [], 0
        for n in ctrl.harmonics:
            if n == 0:
                terms.append((0.0, coef[k], 0.0))
                k += 1
            else:
                terms.append((n * w, coef[k], coef[k + 1]))
                k += 2
        cos, sin = math.cos, math.sin
        return lambda t: sum(a if nw == 0.0 else a * cos(nw * t) + b * sin(nw * t) for nw, a, b in terms)
    N = len(coef)
    h = period / N

    def u(t):
        t = float(t) % period
        k = min(int(t / h), N - 1)
        if ctrl.degree == 0:
            return coef[k]
        tau = t / h - k
        return (1.0 - tau) * coef[k] + tau * coef[(k + 1) % N]
    return u


def _steady_record(p: IsolatorParams, u_of_t, n_samples: int, breakpoints=()) -> tuple[dict, object]:
    ss = periodic_steady_state(p, u_of_t, breakpoints=breakpoints, n_samples=max(n_samples, 1024))
    amps = {str(n): a for n, a in ss.support_amplitudes(REPORT_HARMONICS).items()}
    step = max(1, ss.t.size // n_samples)
    rec = dict(support_amplitude=amps, support_rms=ss.rms_force / p.F0,
               floquet_multipliers_abs=np.abs(ss.floquet_multipliers).tolist(),
               **_sample_record(ss.t[::step], ss.u[::step], ss.x[::step], ss.Fs[::step]))
    return rec, ss


def _case_control(case: dict, p: IsolatorParams, grid: CollocationGrid, seed_u=None):
    """The control of an OCP case (its path bound) and its initial coefficients (the 2Ω seed)."""
    lim = case["limit"]
    lo, hi = (-lim, lim) if lim is not None else (-np.inf, np.inf)
    if case["method"] == "ocp_harmonic":
        ctrl = HarmonicControl("u", case["harmonics"], lo, hi, coef_bound=50.0)
        init = np.zeros(ctrl.n_params)
        if seed_u is not None and 2 in case["harmonics"]:
            i = 2 * case["harmonics"].index(2)
            init[i:i + 2] = seed_u
        return ctrl, init
    init = np.zeros(grid.n_elements)
    if seed_u is not None:
        init = np.clip(harmonic_input(seed_u[0], seed_u[1], p.omega)(grid.t_start), lo, hi)
    return FreeControl("u", lo, hi, degree=case["free_degree"], initial=init), init


def shared_ocp(case: dict, p: IsolatorParams, grid: CollocationGrid, ocps: dict) -> SharedIsolatorOCP:
    """The NLP of an OCP case from ``ocps`` (built on first use): one per control parametrisation,
    limit and zero-mean row, shared by both devices and both objectives (the default job: 4 NLPs for 11
    cases).  The zero-mean row stays out of the NLPs that do not need it: its dense Jacobian row doubles
    the expanded free-form build (measured: 0.34 s against 0.20 s CPU)."""
    structure = tuple(case["harmonics"]) if case["method"] == "ocp_harmonic" else case["free_degree"]
    zero_mean = bool(case.get("zero_mean"))
    key = (case["method"], structure, case["limit"], zero_mean)
    if key not in ocps:
        ctrl, _ = _case_control(case, p, grid)
        ocps[key] = SharedIsolatorOCP(p, grid, ctrl, n_report=max(REPORT_HARMONICS), zero_mean=zero_mean)
    return ocps[key]


def run_ocp(case: dict, p: IsolatorParams, grid: CollocationGrid, solver: IpoptOptions,
            n_samples: int, seed_u=None, ocps: dict | None = None) -> dict:
    """Solve one OCP case (on the shared NLP of ``ocps``, :func:`shared_ocp`) and verify it by exact
    re-simulation of its own u(t)."""
    shared = shared_ocp(case, p, grid, {} if ocps is None else ocps)
    ctrl = shared.control
    _, init = _case_control(case, p, grid, seed_u)
    if case["method"] == "ocp_harmonic" and solver.expand:
        # a few coefficients against ~1400 path rows: CasADi's AD of the unexpanded graph builds the
        # solver in 0.04 s instead of 0.28 s (expanded) at the same IPOPT time and optimum (measured,
        # Table 9.1, 60 elements); the free-form OCP stays expanded (its IPOPT time halves)
        solver = replace(solver, expand=False, derivatives="graph")
    t0 = time.perf_counter()
    # zero_mean: the same mean stiffness/damping as the passive device, only the modulation free
    sol = shared.solve(p.device, case["objective"], initial_control=init, zero_mean=bool(case.get("zero_mean")),
                       options=solver)
    wall = time.perf_counter() - t0
    c = sol.coef["Fs"][0]
    rec = dict(support_amplitude=_amplitudes_from_coef(c, p.F0),
               support_rms=float(np.sqrt(max(sol.coef["power"][0, 0] - c[0] ** 2, 0.0))) / p.F0,
               objective_value=sol.objective, solver=sol.stats.to_dict(), wall_time_s=wall)
    if case["method"] == "ocp_harmonic":
        coefs = sol.controls["u"]
        rec["coefficients"] = {f"u{n}{'c' if k == 'c' else 's'}": float(v)
                               for (n, k), v in zip(ctrl.labels, coefs)}
        if 2 in case["harmonics"]:
            i = 2 * case["harmonics"].index(2)
            rec["u2c"], rec["u2s"] = float(coefs[i]), float(coefs[i + 1])
        u_of_t, bps = input_function(ctrl, coefs, p.period), ()
    else:
        u_of_t, bps = input_function(ctrl, sol.controls["u"], p.period), grid.t_start
    # independent verification: exact periodic orbit of the OCP's own u(t)
    ver, _ = _steady_record(p, u_of_t, n_samples, bps)
    ts = p.period * np.arange(n_samples) / n_samples
    Y = sol.y(ts)
    rec.update(_sample_record(ts, sol.u(ts)[0], sol.x(ts)[0], Y[0]))
    dense = p.period * np.arange(20000) / 20000
    keys = [str(n) for n in REPORT_HARMONICS]
    claimed = np.array([rec["support_amplitude"][k] for k in keys])
    simulated = np.array([ver["support_amplitude"][k] for k in keys])
    rec["verification"] = dict(
        method="monodromy shot of the OCP's u(t) (scipy DOP853, rtol 1e-12)",
        support_amplitude=ver["support_amplitude"], support_rms=ver["support_rms"],
        # largest harmonic-amplitude difference relative to the largest simulated harmonic
        rel_diff_harmonics=float(np.max(np.abs(claimed - simulated)) / np.max(simulated)),
        rel_diff_rms=abs(rec["support_rms"] - ver["support_rms"]) / ver["support_rms"],
        max_abs_u_dense=float(np.max(np.abs(ctrl.evaluate(sol.controls["u"], dense, p.period)))),
        floquet_multipliers_abs=ver["floquet_multipliers_abs"])
    return rec


def run_case(case: dict, cfg: dict, cache: dict, ocps: dict | None = None) -> dict:
    p = cfg["system"].with_device(case["device"])
    rec = dict(device=case["device"], method=case["method"], limit=case["limit"])
    t0 = time.perf_counter()
    if case["method"] == "passive":
        uc = case["u_constant"]
        steady, _ = _steady_record(p, lambda t: uc, cfg["n_samples"])
        rec.update(steady, u_constant=uc, solver=dict(status="exact (monodromy)"),
                   closed_form_transmissibility=passive_transmissibility(
                       replace(p, K0=float(p.stiffness(uc)), C0=float(p.damping(uc)))))
    elif case["method"] in ("tmatrix", "tmatrix_scaled"):
        lim = case["limit"] if case["method"] == "tmatrix_scaled" else None
        u, info = tmatrix_input(p, cfg["delta"], lim)
        steady, _ = _steady_record(p, harmonic_input(u[0], u[1], p.omega), cfg["n_samples"])
        rec.update(steady, u2c=float(u[0]), u2s=float(u[1]), input_amplitude=float(np.hypot(*u)),
                   unscaled_u2c=float(info["unscaled"][0]), unscaled_u2s=float(info["unscaled"][1]),
                   T=info["T"].tolist(), response_solves=info["response_solves"],
                   solver=dict(status="exact (monodromy)"))
        cache.setdefault(case["device"], u if lim is not None else u / max(1.0, np.hypot(*u)))
    else:
        seed_u = cache.get(case["device"])
        if seed_u is None:
            seed_u, _ = tmatrix_input(p, cfg["delta"], case["limit"] or 1.0)
        rec["objective"] = case["objective"]
        rec.update(run_ocp(case, p, cfg["grid"], cfg["solver"], cfg["n_samples"], seed_u, ocps))
    rec["wall_time_s"] = time.perf_counter() - t0
    return rec


def seed_cache(cfg: dict) -> dict:
    """{device: 2Ω input} the T-matrix cases leave for the OCPs of :func:`run_case` when every case
    runs in :func:`run_order` — computed up front, so a resumed run seeds its OCPs the same way."""
    cache: dict = {}
    for case in run_order(cfg["cases"]):
        if case["method"] in ("tmatrix", "tmatrix_scaled") and case["device"] not in cache:
            lim = case["limit"] if case["method"] == "tmatrix_scaled" else None
            u, _ = tmatrix_input(cfg["system"].with_device(case["device"]), cfg["delta"], lim)
            cache[case["device"]] = u if lim is not None else u / max(1.0, np.hypot(*u))
    return cache


def run_order(cases: list) -> list:
    """T-matrix cases first: they seed the OCPs of the same device."""
    return sorted(cases, key=lambda c: METHODS.index(c["method"]))


def compare(cases: dict) -> dict:
    """OCP against the scaled T-matrix of the same device and limit: % lower |Fs(Ω)| and RMS."""
    out = {}
    for name, rec in cases.items():
        if not rec["method"].startswith("ocp") or rec["limit"] is None:
            continue
        ref = next((r for r in cases.values() if r["method"] == "tmatrix_scaled"
                    and r["device"] == rec["device"] and r["limit"] == rec["limit"]), None)
        if ref is None:
            continue
        a, b = rec["support_amplitude"]["1"], ref["support_amplitude"]["1"]
        out[name] = dict(against="tmatrix_scaled", first_harmonic_reduction_percent=100 * (1 - a / b),
                         rms_reduction_percent=100 * (1 - rec["support_rms"] / ref["support_rms"]),
                         wall_time_ratio=rec["wall_time_s"] / max(ref["wall_time_s"], 1e-9))
    return out


def as_case(case: dict) -> Case:
    """An isolator case (a dict of :func:`read_case`) as the pipeline's :class:`~.case.Case`."""
    rest = {k: v for k, v in case.items() if k not in ("name", "method", "limit")}
    return Case(name=case["name"], method=case["method"], inputs=(), limit=case["limit"], verify=False,
                extra=tuple(rest.items()))


class IsolatorAdapter:
    """The model adapter of ``kind = "isolator"`` (see :mod:`periodic_ocp.studies.runner`): one model
    per problem, its configuration, the T-matrix seeds of its OCPs (:func:`seed_cache`) and the OCPs
    its cases share (:func:`shared_ocp`)."""

    kind = "isolator"

    @staticmethod
    def group_key(problem, case: Case) -> str:
        return "isolator"

    @staticmethod
    def build(problem, case: Case) -> dict:
        cfg = problem.config
        return dict(cfg=cfg, cache=seed_cache(cfg), ocps={})

    @staticmethod
    def run(model: dict, problem, case: Case, log) -> CaseRecord:
        d = dict(name=case.name, method=case.method, limit=case.limit, **dict(case.extra))
        rec = run_case(d, model["cfg"], model["cache"], model["ocps"])
        return CaseRecord(name=case.name, kind="isolator", method=case.method, limit=case.limit,
                          solver=rec.get("solver"), wall_time_s=rec["wall_time_s"],
                          response_solves=rec.get("response_solves"), details=rec)

    @staticmethod
    def progress(rec: CaseRecord) -> str:
        d = rec.details
        extra = f" objective={d['objective']}" if "objective" in d else ""
        return (f"{d['device']} {d['method']}{extra}: |Fs(Ω)| = {d['support_amplitude']['1']:.4f} Fo, "
                f"|Fs(3Ω)| = {d['support_amplitude']['3']:.4f} Fo ({d['wall_time_s']:.2f} s)")


ADAPTER = IsolatorAdapter()


def run(problem: Table, out: Path, log) -> dict:
    """``periodic-ocp run`` of an isolator problem: every case through :func:`~.runner.run_cases`
    (records in ``out/cases/*.json``; resumable), T-matrix cases first."""
    from .problem import RotorProblem
    from .runner import run_cases

    rp = RotorProblem.of(problem)
    cfg = rp.config
    out.mkdir(parents=True, exist_ok=True)
    records = run_cases(rp, [as_case(c) for c in run_order(cfg["cases"])], out=out, log=log, errors="raise")
    cases = {c["name"]: records[c["name"]].details for c in cfg["cases"]}  # file order
    summary = dict(title=cfg["title"], system=vars(cfg["system"]) | {"period_s": cfg["system"].period},
                   grid=dict(n_elements=cfg["grid"].n_elements, degree=cfg["grid"].degree,
                             scheme=cfg["grid"].scheme),
                   cases=cases, comparison=compare(cases))
    if cfg["figures"]:
        from .isolator_plots import plot_cases

        summary["figures"] = plot_cases(cases, cfg["system"], out)
    return summary
