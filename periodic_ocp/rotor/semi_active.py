"""Optimal periodic semi-active control of the rotor (seed Ch. 2.2–2.4, 3): the joint OCP and its
baselines on the same model.

Each controlled device d has a modulation m_d(ψ) = Σ_{n∈H_d} (a_n cos nψ + b_n sin nψ) of its
nominal property (stiffness or damping): P_d(ψ) = P̄_d (1 + m_d(ψ)) (Eq. 2.12, 2.15, 2.30).  The seed
writes a harmonic as ΔP_n sin(nψ + φ_n), so ``a_n = ΔP_n sin φ_n`` and ``b_n = ΔP_n cos φ_n``
(:func:`seed_form`).  Device limits are path constraints on m_d(ψ) at every collocation point and
between them (:class:`~periodic_ocp.core.HarmonicControl`): dampers C(ψ) ∈ [(1 − L) C̄, (1 + L) C̄]
(±80 % by default), stiffness K(ψ) ≥ floor · K̄.

Objective (DESIGN.md, our reading of the garbled Eq. 3.4):

    J  = Jz + Ju,   Jz = (100/6) Σ_{k∈Fx…Mz} |h_k^{N/rev}|² / |h_k,0^{N/rev}|²,   Ju = 100 uᵀ W_u u

with h_0 the 4/rev hub loads of the trimmed uncontrolled rotor (Jz = 100 there) and u the cos/sin
coefficients in fractions of the nominal property.  :func:`jz_vector` scales the twelve 4/rev
cos/sin hub-load components so that Jz = |z|²: the seed's T-matrix controller with W1 = I on this z
minimises exactly the same Jz.

The OCP solves trim, periodic response and modulation in one IPOPT problem
(:meth:`SemiActiveRotor.solve_ocp`); the T-matrix controller (:meth:`SemiActiveRotor.tmatrix`) and a
non-gradient search (:meth:`SemiActiveRotor.nongradient`) call the same model through trimmed
periodic-response solves with the inputs fixed (:meth:`SemiActiveRotor.evaluate`).

Free-wake inflow (``inflow`` an :class:`.inflow.InflowField` with wake settings, seed App. C.2): the
baseline is the converged wake ↔ trim iteration (:func:`.wake.coupling.couple_free_wake`); the OCP
is solved with the wake frozen inside IPOPT and the wake updated between OCP solves (the coupling's
``solve`` hook) to the coupling tolerance.  The controllers' identification/search evaluations use
the *baseline's wake frozen* (one trimmed solve each, as with Drees); their final answer is then
re-evaluated with its own converged wake (:meth:`SemiActiveRotor.evaluate_converged`), which is the
reported result (``info["free_wake"]`` keeps Jz on the frozen baseline wake for comparison).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..core import HarmonicControl, IpoptOptions, Solution, SolveError
from .coupled import CoupledRotor, RotorResult
from .objective import VibrationObjective

__all__ = ["DeviceInput", "SemiActiveRotor", "seed_form", "from_seed_form", "ControlResult", "jz_vector"]


def seed_form(coefs, harmonics) -> list[dict]:
    """cos/sin coefficients → the seed's ΔP_n sin(nψ + φ_n): amplitude [% of nominal], phase [deg]."""
    out = []
    c = np.asarray(coefs, float).ravel()
    for i, n in enumerate(harmonics):
        a, b = c[2 * i], c[2 * i + 1]
        out.append(dict(harmonic=int(n), amplitude_percent=100.0 * math.hypot(a, b),
                        phase_deg=math.degrees(math.atan2(a, b))))
    return out


def from_seed_form(amplitudes_percent, phases_deg) -> np.ndarray:
    """The inverse of :func:`seed_form`: [a_n, b_n, …] from ΔP_n [%] and φ_n [deg]."""
    out = []
    for A, ph in zip(amplitudes_percent, phases_deg):
        A, ph = A / 100.0, math.radians(ph)
        out.extend([A * math.sin(ph), A * math.cos(ph)])
    return np.array(out)


@dataclass(frozen=True)
class DeviceInput:
    """One controlled device: its name, harmonics and path bounds on m(ψ).

    ``lower``/``upper`` bound the modulation m(ψ) (fractions of the nominal property); for a damper
    with limit L they are −L, +L; for a stiffness device −(1 − floor) and a cap.
    """

    device: str
    harmonics: tuple
    kind: str
    lower: float
    upper: float

    @property
    def n_params(self) -> int:
        return 2 * len(self.harmonics)


def device_inputs(devices, spec: dict, *, damping_limit: float | None = 0.8, stiffness_floor: float = 0.05,
                  stiffness_cap: float | None = None) -> list[DeviceInput]:
    """DeviceInputs for ``spec`` = {device name: harmonics}; limits ``None`` means unbounded."""
    by_name = {d.name: d for d in devices}
    out = []
    for name, harmonics in spec.items():
        if name not in by_name:
            raise ValueError(f"unknown device {name!r}; the blade has {sorted(by_name)}")
        kind = by_name[name].kind
        if kind == "damping":
            lo, hi = (-np.inf, np.inf) if damping_limit is None else (-damping_limit, damping_limit)
        else:
            lo = -np.inf if stiffness_floor is None else stiffness_floor - 1.0
            hi = np.inf if stiffness_cap is None else stiffness_cap
        out.append(DeviceInput(name, tuple(int(n) for n in harmonics), kind, lo, hi))
    return out


def jz_vector(hub_np: np.ndarray, baseline_amp: np.ndarray) -> np.ndarray:
    """z (12,) with |z|² = Jz: the N/rev cos/sin hub loads over their baseline amplitudes, × √(100/6)."""
    return (np.sqrt(100.0 / 6.0) * hub_np / baseline_amp[:, None]).ravel()


@dataclass
class ControlResult:
    """A controller's or the optimiser's answer, evaluated on the model."""

    method: str
    inputs: dict                  # device -> coefficient vector
    result: RotorResult           # trimmed response with these inputs
    Jz: float
    Ju: float
    response_solves: int
    wall_time_s: float
    info: dict = field(default_factory=dict)

    @property
    def J(self) -> float:
        return self.Jz + self.Ju


class SemiActiveRotor:
    """The coupled rotor with controlled devices: OCP, T-matrix and non-gradient search.

    Parameters
    ----------
    rotor_args : dict
        Keyword arguments of :class:`~.coupled.CoupledRotor` except ``controls``: fem, devices,
        rotor, aero, inflow, mu, mode_set, grid, nonlinear, n_gauss, options.
    inputs : list of DeviceInput
    Wu : float or array (per coefficient) — the input weighting of Ju
    free_form : bool
        Modulations not restricted to the chosen harmonics: every harmonic 1…``free_harmonics`` of
        each device (same bounds, zero mean).  A piecewise-linear signal with one knot per element
        was tried first and rejected: the optimiser used its grid-scale content to exploit the
        collocation error (Jz = 1.7 on the Ch. 8 damper case, which time marching of the same
        input put 16 times higher); band-limiting to harmonics the grid resolves keeps the answer
        verifiable.
    free_harmonics : int
    reference_amp : array (6,), optional
        4/rev hub-load amplitudes that normalise Jz (default: this rotor's own uncontrolled
        baseline, Jz = 100 there); e.g. the nominal rotor's, for Jz on one scale across a sweep of
        blade properties or advance ratio.
    """

    def __init__(self, rotor_args: dict, inputs: list[DeviceInput], Wu=0.0, free_form: bool = False,
                 free_harmonics: int = 8, reference_amp=None):
        self.reference_amp = None if reference_amp is None else np.asarray(reference_amp, float).reshape(6)
        self.inputs = list(inputs)
        self.free_form = free_form
        if free_form:
            controls = [HarmonicControl(i.device, list(range(1, free_harmonics + 1)), i.lower, i.upper,
                                        coef_bound=5.0) for i in self.inputs]
        else:
            controls = [HarmonicControl(i.device, list(i.harmonics), i.lower, i.upper, coef_bound=5.0)
                        for i in self.inputs]
        self.n_params = sum(c.n_params for c in controls)
        W = np.asarray(Wu, float).ravel()
        self.Wu = np.full(self.n_params, W.item()) if W.size == 1 else W
        if self.Wu.size != self.n_params:
            raise ValueError(f"Wu: expected 1 or {self.n_params} weights, got {self.Wu.size}")
        self.objective = VibrationObjective(tuple(self.Wu.tolist()))
        self.cr = CoupledRotor(controls=controls, objective=self.objective, **rotor_args)
        self._baseline: RotorResult | None = None
        self._baseline_field = self._baseline_wake = None
        #: free-wake summaries (baseline coupling), see :meth:`baseline`
        self.wake_info: dict = {}
        self.log = None   # optional callable(str) for the outer-iteration progress

    # -- inputs ---------------------------------------------------------------------------------
    def split(self, u: np.ndarray) -> dict:
        """Flat input vector → {device: coefficients}."""
        out, k = {}, 0
        for c in self.cr.controls:
            out[c.name] = np.asarray(u[k:k + c.n_params], float)
            k += c.n_params
        return out

    def flat(self, inputs: dict) -> np.ndarray:
        return np.concatenate([np.asarray(inputs[c.name], float) for c in self.cr.controls])

    def zero(self) -> dict:
        return {c.name: np.zeros(c.n_params) for c in self.cr.controls}

    def peak_violation(self, inputs: dict, n_dense: int = 20000, bounds: dict | None = None) -> float:
        """Largest violation of a device limit (or of ``bounds``, as in :meth:`solve_ocp`) on a dense ψ
        grid (0 if none)."""
        from dataclasses import replace

        bounds = bounds or {}
        ctrls = [replace(c, lower=bounds[c.name][0], upper=bounds[c.name][1]) if c.name in bounds else c
                 for c in self.cr.controls]
        return max([c.max_violation(inputs[c.name], 2 * np.pi, n_dense) for c in ctrls] + [0.0])

    def damping_bounds(self, limit: float) -> dict:
        """``{damper: (−limit, +limit)}`` for every damping input: the ``bounds`` of :meth:`solve_ocp`
        for another damper limit L (C(ψ) ∈ [(1 − L) C̄, (1 + L) C̄], §2.3.1)."""
        return {i.device: (-float(limit), float(limit)) for i in self.inputs if i.kind == "damping"}

    def scale_to_limits(self, u: np.ndarray, bounds: dict | None = None) -> tuple[np.ndarray, float]:
        """The seed's "scaling down" (Eq. 9.10, §9.2.2) of all inputs by one factor to the device
        limits, or to ``bounds`` ({device: (lower, upper)} as in :meth:`solve_ocp`)
        (:func:`~periodic_ocp.control.tmatrix.scale_to_bounds` on every m_d(ψ))."""
        from ..control.tmatrix import scale_to_bounds

        b = bounds or {}
        signals = [(c.n_params, (lambda coef, t, c=c: c.evaluate(coef, t, 2 * np.pi)),
                    *b.get(c.name, (c.lower, c.upper))) for c in self.cr.controls]
        return scale_to_bounds(np.asarray(u, float), signals)

    def inputs_report(self, inputs: dict) -> list[dict]:
        out = []
        for c, i in zip(self.cr.controls, self.inputs):
            for rec in seed_form(inputs[c.name], c.harmonics):
                out.append(dict(device=c.name, **rec))
        return out

    # -- objective --------------------------------------------------------------------------------
    @property
    def free_wake(self) -> bool:
        return self.cr.free_wake

    @property
    def wake_coupling(self) -> dict | None:
        """The free-wake coupling options (:attr:`.coupled.CoupledRotor.wake_coupling`), None for
        Drees/uniform inflow."""
        return self.cr.wake_coupling if self.cr.free_wake else None

    def baseline(self, initial: Solution | None = None) -> RotorResult:
        """The trimmed uncontrolled rotor (Jz = 100 by definition); with the free wake the converged
        wake ↔ trim iteration (its field is kept as the controllers' frozen wake).  ``initial``: the
        start of its first solve (e.g. a neighbouring rotor's baseline; default the rigid-blade trim
        and the periodic response at it; not used with the free wake)."""
        if self._baseline is None:
            if self.free_wake:
                from .wake.coupling import couple_free_wake

                zero, cr = self.zero(), self.cr
                c = couple_free_wake(cr, lambda init: cr.solve_trim(initial=init, fix_controls=zero,
                                                                    options=cr.response_options),
                                     log=self.log, **self.wake_coupling)
                self._baseline_field = cr.inflow.data.copy()
                self._baseline_wake = c.wake
                self.wake_info["baseline"] = c.summary()
                self._baseline = c.result
            else:
                self._baseline = self.cr.solve_trim(initial=initial, fix_controls=self.zero())
        return self._baseline

    def freeze_baseline_wake(self) -> None:
        """Put the baseline's converged wake field back into the NLP (free wake only)."""
        if self.free_wake:
            self.baseline()
            self.cr.set_inflow_field(self._baseline_field)

    @property
    def baseline_amp(self) -> np.ndarray:
        """The normalising 4/rev amplitudes of Jz (``reference_amp`` or the own baseline)."""
        return self.reference_amp if self.reference_amp is not None else self.baseline().hub_np_amplitude()

    def Jz(self, res: RotorResult) -> float:
        return float(np.sum(jz_vector(res.hub_np, self.baseline_amp) ** 2))

    def Ju(self, inputs: dict) -> float:
        u = self.flat(inputs)
        return float(100.0 * np.sum(self.Wu * u**2))

    @property
    def objective_data(self) -> dict:
        """The declared objective's data for this rotor: Jz normalised by :attr:`baseline_amp`."""
        return self.objective.data(self.cr.N, self.baseline_amp)

    # -- evaluation on the model ----------------------------------------------------------------
    def evaluate(self, inputs: dict, initial: Solution | None = None, retrim: bool = True) -> RotorResult:
        """Trimmed periodic response with the inputs fixed (or the response at the baseline trim)."""
        b = self.baseline()
        self.freeze_baseline_wake()
        if retrim:
            return self.cr.solve_trim(initial=initial or b.solution, fix_controls=inputs,
                                      options=self.cr.response_options)
        return self.cr.solve_response(b.solution.params["trim"], fix_controls=inputs,
                                      initial=initial or b.solution)

    def evaluate_converged(self, inputs: dict, frozen: RotorResult | None = None) -> tuple[RotorResult, dict]:
        """The trimmed response with the inputs fixed and *its own* converged free wake, started from
        ``frozen`` (the answer on the baseline's wake, solved here if not given).  Returns the result
        and a summary: outer iterations and Jz on the frozen baseline wake vs. the own wake.
        Without the free wake: :meth:`evaluate` and an empty dict."""
        frozen = frozen or self.evaluate(inputs)
        if not self.free_wake:
            return frozen, {}
        from .wake.coupling import couple_free_wake

        cr = self.cr
        c = couple_free_wake(cr, lambda init: cr.solve_trim(initial=init, fix_controls=inputs,
                                                            options=cr.response_options),
                             initial=frozen, initial_wake=self._baseline_wake, log=self.log, **self.wake_coupling)
        info = dict(c.summary(), Jz_baseline_wake=self.Jz(frozen), Jz_own_wake=self.Jz(c.result))
        return c.result, info

    def control_result(self, method: str, inputs: dict, res: RotorResult, solves: int, wall: float, **info):
        return ControlResult(method, inputs, res, self.Jz(res), self.Ju(inputs), solves, wall, info)

    def _own_wake(self, method: str, inputs: dict, res: RotorResult, solves: int, t0: float, **info):
        """The control result of a controller's answer: with the free wake re-evaluated on its own
        converged wake (:meth:`evaluate_converged`), the frozen-wake Jz kept in ``info["free_wake"]``."""
        if self.free_wake:
            res, fw = self.evaluate_converged(inputs, res)
            info["free_wake"] = fw
            solves += fw["outer_iterations"]
        return self.control_result(method, inputs, res, solves, time.perf_counter() - t0, **info)

    # -- the joint OCP --------------------------------------------------------------------------
    def solve_ocp(self, seed: dict | None = None, options: IpoptOptions | None = None,
                  initial: Solution | None = None, warm_multipliers: bool = False,
                  bounds: dict | None = None) -> ControlResult:
        """Trim, response and modulation in one IPOPT solve, warm-started from the baseline (and the
        coefficients of ``seed``, e.g. the scaled T-matrix answer, clipped into the limits), or from
        ``initial`` (e.g. the optimum of a neighbouring limit, with its multipliers if
        ``warm_multipliers``: no baseline solve when ``reference_amp`` is given).  ``bounds``
        ({device: (lower, upper)} of m(ψ), e.g. :meth:`damping_bounds`) replaces the device limits
        for this solve on the same NLP (a limit sweep builds nothing new)."""
        if seed is not None and bounds:
            raise ValueError("bounds: a seed is scaled to the declared limits; give one or the other")
        t0 = time.perf_counter()
        init = initial if initial is not None else self.baseline().solution
        if seed is not None:
            u0, _ = self.scale_to_limits(self.flat(seed))
            init = self.evaluate(self.split(u0 * 0.999)).solution
        opts = options or self.cr.options
        if "mu_strategy" not in opts.extra:
            # the cold-start options measured on the Ch. 8 flap+lag case (core.ipopt_options); a warm
            # start with multipliers replaces mu_init by its own
            from dataclasses import replace

            from ..core.ipopt_options import OCP_COLD_START

            opts = replace(opts, extra={**OCP_COLD_START, **opts.extra})
        # J ≈ 100 at the baseline: scale it to O(1) for IPOPT's tolerances (DESIGN/ocp_anchors §4.2)
        data = self.objective_data
        n_ipopt = []

        def ocp_solve(start, warm=warm_multipliers):
            s1 = time.perf_counter()
            sol = self.cr.ocp.solve(initial=start, options=opts, objective_weight=0.01, data=data,
                                    warm_multipliers=warm, control_bounds=bounds)
            n_ipopt.append(sol.stats.iterations)
            return self.cr.result(sol, time.perf_counter() - s1, {})

        self.freeze_baseline_wake()
        res = ocp_solve(init)
        fw = None
        if self.free_wake:
            # the wake frozen inside IPOPT, updated between OCP solves until inflow and 4/rev loads settle
            from .wake.coupling import couple_free_wake

            c = couple_free_wake(self.cr, lambda start: ocp_solve(start or res.solution, False), initial=res,
                                 initial_wake=self._baseline_wake, log=self.log, **self.wake_coupling)
            res = c.result
            fw = dict(c.summary(), ipopt_iterations=list(n_ipopt))
        sol = res.solution
        res.wall_time_s = time.perf_counter() - t0
        inputs = {c.name: sol.controls[c.name].copy() for c in self.cr.controls}
        out = self.control_result("ocp_free" if self.free_form else "ocp", inputs, res, 0,
                                  time.perf_counter() - t0, iterations=int(sum(n_ipopt)),
                                  status=sol.stats.status, bounds=dict(bounds or {}))
        out.info["objective"] = sol.objective
        if fw is not None:
            out.info["free_wake"] = fw
        return out

    # -- the T-matrix controller (Eq. 3.3–3.5) ------------------------------------------------
    def plant(self, count: list | None = None):
        """The plant ``u -> z`` of the controllers: the trimmed periodic response with the inputs
        fixed, z = the Jz-scaled N/rev cos/sin hub loads (:func:`jz_vector`); repeated inputs are
        answered from a cache (``count[0]`` counts calls)."""
        self.baseline()
        cache = {}

        def z_of(u):
            if count is not None:
                count[0] += 1
            key = tuple(np.round(u, 14))
            if key not in cache:
                cache[key] = self.evaluate(self.split(u))
            return jz_vector(cache[key].hub_np, self.baseline_amp)

        return z_of

    def identify_tmatrix(self, *, delta: float = 0.05, iterations: int = 1, relinearise: bool = True):
        """The unscaled T-matrix answer (:func:`~periodic_ocp.control.tmatrix.tmatrix_control` on
        :meth:`plant`): T identified by perturbing each input by ``delta`` (Eq. 3.3), trim re-solved each
        time; u = T̄ z (Eq. 3.5, W1 = I on the Jz-scaled z, W2 = 100 Wu), optionally iterated.  It does
        not depend on the device limits, so one identification serves every limit and scaling."""
        from ..control.tmatrix import tmatrix_control

        return tmatrix_control(self.plant(), np.zeros(self.n_params), delta, 1.0, 100.0 * np.diag(self.Wu),
                               iterations=iterations, relinearise=relinearise, verify=False)

    def tmatrix(self, *, delta: float = 0.05, iterations: int = 1, scaled: bool = True,
                relinearise: bool = True, identified=None, bounds: dict | None = None) -> ControlResult:
        """The seed's T-matrix controller: :meth:`identify_tmatrix` (or the given ``identified`` answer
        of an equal rotor, e.g. the same inputs under another limit — then no identification solve is
        counted) and, when ``scaled``, the scaling down to this rotor's device limits (§9.2.2) or to
        ``bounds`` (e.g. :meth:`damping_bounds` of another limit, on the same rotor)."""
        t0 = time.perf_counter()
        fresh = identified is None
        r = self.identify_tmatrix(delta=delta, iterations=iterations, relinearise=relinearise) if fresh else identified
        u_raw = r.u_unscaled
        u, scale = self.scale_to_limits(u_raw, bounds) if scaled else (u_raw.copy(), 1.0)
        res = self.evaluate(self.split(u))
        method = "tmatrix_scaled" if scaled else "tmatrix"
        return self._own_wake(method, self.split(u), res, (r.nfev if fresh else 0) + 1, t0,
                                   T=r.T, scale=scale, unscaled=self.split(u_raw), identified=r,
                                   reused_identification=not fresh,
                                   history=[h.tolist() for h in r.history], status=r.status, message=r.message)

    # -- non-gradient search (§3.1.2) -----------------------------------------------------------
    def nongradient(self, *, population: int = 20, generations: int = 50, seed: int = 0,
                    bound: float | None = None, progress=None, workers=None) -> ControlResult:
        """The non-gradient search (:func:`~periodic_ocp.control.search.nongradient_search`; the seed's
        genetic algorithm of §3.1.2) on J(u) = Jz + Ju through trimmed response solves; candidates
        outside the device limits are scaled down to them (as the seed scales its inputs).

        ``workers``: ``None`` or 1 evaluates the members one after the other (scipy's "immediate"
        updating); an int > 1 evaluates each generation on that many forked processes, each with a
        copy of this rotor (its NLPs and compiled functions already built); a map callable
        ``(func, iterable)`` is used as given (``func`` refers to this rotor through a per-process
        registry, so it suits executors forked from this process).  Parallel searches update the
        population once per generation ("deferred"): a different, equally seeded search."""
        from ..control.search import nongradient_search

        t0 = time.perf_counter()
        self.baseline()
        lim = bound if bound is not None else max(
            [abs(v) for i in self.inputs for v in (i.lower, i.upper) if np.isfinite(v)] + [1.0])
        key = id(self)
        _ROTORS[key] = self
        J, tf = _RotorJ(key), _RotorScale(key)
        pool = None
        try:
            if isinstance(workers, int) and workers > 1:
                import multiprocessing as mp
                from concurrent.futures import ProcessPoolExecutor

                # build this rotor's response NLP before forking, so no worker builds it again
                self.evaluate(self.zero())
                pool = ProcessPoolExecutor(workers, mp_context=mp.get_context("fork"))
                mapper = pool.map
            elif workers is None or workers == 1:
                mapper = None
            elif callable(workers):
                mapper = workers
            else:
                raise ValueError(f"workers must be None, a positive int or a map callable, got {workers!r}")
            r = nongradient_search(J, self.n_params, lim, population=population, generations=generations, seed=seed,
                                   transform=tf, failures=(SolveError,), progress=progress, workers=mapper)
        finally:
            if pool is not None:
                pool.shutdown()
            _ROTORS.pop(key, None)
        res = self.evaluate(self.split(r.x))
        return self._own_wake("ga", self.split(r.x), res, r.nfev + 1, t0,
                                   generations=r.nit, population=r.population, status=r.status, message=r.message,
                                   workers=workers if isinstance(workers, int) else (None if workers is None else "map"))


_ROTORS: dict = {}  # rotors of running searches, by id: forked workers inherit them


class _RotorJ:
    """J(u) = Jz + Ju of a registered rotor (picklable: it carries the registry key only)."""

    def __init__(self, key):
        self.key = key

    def __call__(self, u):
        sa = _ROTORS[self.key]
        inputs = sa.split(u)
        return sa.Jz(sa.evaluate(inputs)) + sa.Ju(inputs)


class _RotorScale(_RotorJ):
    """The scaling of a candidate down to a registered rotor's device limits."""

    def __call__(self, u):
        return _ROTORS[self.key].scale_to_limits(u)[0]
