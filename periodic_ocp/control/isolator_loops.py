"""Time-domain T-matrix controllers on the semi-active isolator (seed 000, §9.3–9.4, Figs. 9.3–9.5).

The plant (:mod:`periodic_ocp.isolator`, Eq. 9.1–9.4) is integrated continuously with scipy
(DOP853) from rest at t = 0; the state is carried across controller updates, the input
``u(t) = u_c cos 2Ωt + u_s sin 2Ωt`` (Eq. 9.11a) holds its coefficients between updates (the F/T
unit, Fig. 9.2; a step change of the coefficients at each update), and the disturbance is
``F0 sin(Ωt + φ(t))`` with the phase step of Eq. 9.17 (φ = 0 before ``t_change``).

Measurement (the T/F unit): z(k) = [Fs_c(Ω), Fs_s(Ω)] (Eq. 9.11b) by a DFT of Fs over the last
``measure_cycles`` whole disturbance cycles of each update interval (uniform samples, absolute time
origin, so the phases are those of the steady-state map :func:`steady_state_plant`).

Controllers (W1 = I, W2 = 0 as in §9.4.2.1 unless given):

* :func:`open_loop` (Fig. 9.3): ``u = scale(T̄ z0)`` from the off-line T and z0, never updated.
* :func:`closed_loop` (Eq. 9.15–9.16, Fig. 9.4): ``u(k) = scale(u(k−1) + T̄ z(k))`` every
  ``update_cycles`` = 2 cycles, fixed off-line T.  Starts from u = 0 at t = 0.
* :func:`adaptive_loop` (Fig. 9.5): a sequence of small inputs, one per ``batch_cycles`` = 6-cycle
  step, batch least squares (Eq. 9.13) for the initial T at the end of it, then the closed-loop law
  every ``update_cycles`` = 4 cycles with a recursive least-squares (variable forgetting factor,
  Eq. 9.14) update of T before each control update.

Our reading of the seed where it is ambiguous:

* §9.4.4 says both "5 time steps of six disturbance cycles" and "the first 24π s" for the batch
  phase; with a period of π s these are 30 and 24 cycles.  We keep 24π s (4 steps of 6 cycles,
  the first at u = 0), because the 32π s phase change and Figs. 9.16–9.17 (reduction reached
  before the change) depend on it; ``batch_inputs`` sets any other sequence.
* Off-line T (open and closed loop): perturbation of the exact periodic steady state
  (``delta`` = 1e-4, i.e. the Jacobian at u = 0).  See ``scripts/ch9_isolator_figures.py`` for why
  the seed's T is ≈ 4° off this one.
* The F/T unit of Fig. 9.2 shows 1/(s+1) blocks; we read them as smoothing of the coefficient steps
  and do not model them (they change the transition after an update, not any steady state).
* Adaptive loop: one time step of ``update_cycles`` = 4 cycles carries both the RLS update (with
  the input applied during the step and z measured at its end) and the control update; the
  identified model is the incremental Δz = T Δu.  In a −90…90° sweep (15° steps) it settled
  everywhere within 28.0–28.5 % of Fo, against 28.0 % before the change.  The intercept form
  z = z0 + T u reached 29.2 % and had not settled by the end of the run at 75° and 90°.  The small
  excess at ±15–30° is the closed-loop fixed point with a frozen secant T: scaling on |u| = 1 is
  optimal only when T is a rotation-scaling, which the estimate is only approximately.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from scipy.integrate import solve_ivp

from ..core.fourier import harmonics_from_samples
from ..isolator import IsolatorParams, harmonic_input, periodic_steady_state
from .least_squares import RecursiveLeastSquares, batch_least_squares
from .tmatrix import (Identification, identify_by_perturbation, optimal_gain, scale_to_limit,
                      single_harmonic_peak)

__all__ = [
    "LoopResult",
    "steady_state_plant",
    "offline_tmatrix",
    "cycle_amplitudes",
    "open_loop",
    "closed_loop",
    "adaptive_loop",
    "DEFAULT_BATCH_INPUTS",
]

#: Small-input sequence of the batch identification, one per 6-cycle step (our choice; the seed
#: gives none): baseline, then ±0.2 steps whose increments span both input directions.
DEFAULT_BATCH_INPUTS = ((0.0, 0.0), (0.2, 0.0), (0.0, 0.2), (-0.2, 0.0))


# -- steady-state plant and off-line identification ------------------------------------------------
def steady_state_plant(p: IsolatorParams, phase: float = 0.0, n_samples: int = 256) -> Callable:
    """``z_of_u(u) -> [Fs_c(Ω), Fs_s(Ω)]`` of the exact periodic orbit for the 2Ω input u (Eq. 9.11)."""
    def z_of_u(u):
        u = np.asarray(u, float)
        if u.shape != (2,):
            raise ValueError(f"the isolator input is [u_2c, u_2s], got shape {u.shape}")
        return periodic_steady_state(p, harmonic_input(u[0], u[1], p.omega), phase=phase,
                                     n_samples=n_samples).z
    return z_of_u


def offline_tmatrix(p: IsolatorParams, delta: float = 1e-4, phase: float = 0.0,
                    central: bool = False) -> Identification:
    """Off-line T and z0 by perturbing the exact steady state about u = 0 (Eq. 9.12)."""
    return identify_by_perturbation(steady_state_plant(p, phase), np.zeros(2), delta, central=central)


def cycle_amplitudes(t: np.ndarray, Fs: np.ndarray, p: IsolatorParams, harmonic: int = 1):
    """Amplitude of Fs at ``harmonic``·Ω over each whole disturbance cycle of a uniform history.

    Returns ``(t_end_of_cycle, amplitude / F0)``.  ``t`` must start at a multiple of the period and
    have an integer number of samples per period.
    """
    dt = t[1] - t[0]
    M = int(round(p.period / dt))
    if M < 8 or not np.isclose(M * dt, p.period, rtol=1e-9):
        raise ValueError("history is not sampled an integer number of times per period")
    n = (t.size - 1) // M
    if n < 1:
        raise ValueError("history is shorter than one period")
    c = harmonics_from_samples(Fs[: n * M].reshape(n, M), [harmonic])
    return t[0] + p.period * np.arange(1, n + 1), np.hypot(c[:, 0], c[:, 1]) / p.F0


# -- continuous integration across updates ---------------------------------------------------------
class _Plant:
    """Integrates the isolator cycle-block by cycle-block, carrying the state."""

    def __init__(self, p: IsolatorParams, samples_per_period: int, rtol: float, atol: float):
        if samples_per_period < 16:
            raise ValueError("samples_per_period must be >= 16")
        self.p, self.M, self.rtol, self.atol = p, int(samples_per_period), rtol, atol
        self.y = np.zeros(2)
        self.cycle = 0
        self._t, self._u, self._F, self._Fs = [], [], [], []
        self._last = None

    @property
    def t(self) -> float:
        return self.cycle * self.p.period

    def run(self, n_cycles: int, u, phase: float, measure_cycles: int = 1) -> np.ndarray:
        """Advance ``n_cycles`` whole cycles with constant coefficients u; return z of the last cycles."""
        if n_cycles < 1 or not 1 <= measure_cycles <= n_cycles:
            raise ValueError(f"need 1 <= measure_cycles ({measure_cycles}) <= n_cycles ({n_cycles})")
        p, M = self.p, self.M
        uc, us = (float(v) for v in u)
        w2 = 2 * p.omega

        def f(t, y):
            uu = uc * np.cos(w2 * t) + us * np.sin(w2 * t)
            return [y[1], (p.disturbance(t, phase) - p.damping(uu) * y[1] - p.stiffness(uu) * y[0]) / p.m]

        t0 = self.cycle * p.period
        ts = t0 + p.period * np.arange(n_cycles * M + 1) / M
        s = solve_ivp(f, (ts[0], ts[-1]), self.y, method="DOP853", t_eval=ts, rtol=self.rtol,
                      atol=self.atol, max_step=p.period / 16)
        if not s.success:
            raise RuntimeError(f"time integration failed at t = {t0:.3f} s: {s.message}")
        uu = uc * np.cos(w2 * ts) + us * np.sin(w2 * ts)
        Fs = p.support_force(s.y[0], s.y[1], uu)
        self._t.append(ts[:-1]); self._u.append(uu[:-1])
        self._F.append(p.disturbance(ts[:-1], phase)); self._Fs.append(Fs[:-1])
        self._last = (ts[-1], uu[-1], p.disturbance(ts[-1], phase), Fs[-1])
        self.y = s.y[:, -1].copy()
        self.cycle += n_cycles
        win = Fs[(n_cycles - measure_cycles) * M: n_cycles * M].reshape(measure_cycles, M).mean(0)
        return harmonics_from_samples(win, [1])

    def history(self):
        cat = lambda parts, last: np.concatenate(parts + [np.array([last])])
        t, u, F, Fs = self._last
        return cat(self._t, t), cat(self._u, u), cat(self._F, F), cat(self._Fs, Fs)


# -- results ---------------------------------------------------------------------------------------
@dataclass
class LoopResult:
    """Time histories and per-update records of one controller run.

    Attributes
    ----------
    method : {"open_loop", "closed_loop", "adaptive"}
    device : str
    phase : float
        Disturbance phase step φ of Eq. 9.17 [rad]; ``t_change`` its time [s].
    t, u, F, Fs : ndarray
        Time [s], input u(t) [-], disturbance F(t) and support force Fs(t) [units of force].
    t_k : (n,) ndarray
        Update times [s] (closed loop: row 0 is the initial input at t = 0; adaptive: the first rows
        are the ends of the batch steps).
    z_k : (n, 2) ndarray
        Measured z(k) = [Fs_c(Ω), Fs_s(Ω)] at each update, before it (NaN where nothing was
        measured: the initial row of the closed loop).
    u_k : (n, 2) ndarray
        Input [u_2c, u_2s] applied from t_k on.
    T_k : (n, 2, 2) ndarray
        T used for the update at t_k (NaN for the batch steps before the batch estimate exists).
    forgetting : (n,) ndarray or None
        RLS forgetting factor λ(k) (adaptive only; NaN at the batch step).
    steady_amplitude : float
        |Fs(Ω)| / F0 over the last cycle of the run (after the change).
    steady_amplitude_3 : float
        |Fs(3Ω)| / F0 over the last cycle.
    settled : bool
        True when the last two updates moved u by < ``settle_tol`` and |Fs(Ω)| over the last cycle
        agrees with the cycle one update interval earlier to ``settle_tol`` (relative).
    wall_time : float
    info : dict
        Extra records (off-line identification, batch estimate, settings).
    """

    method: str
    device: str
    phase: float
    t_change: float
    t: np.ndarray
    u: np.ndarray
    F: np.ndarray
    Fs: np.ndarray
    t_k: np.ndarray
    z_k: np.ndarray
    u_k: np.ndarray
    T_k: np.ndarray
    forgetting: np.ndarray | None
    steady_amplitude: float
    steady_amplitude_3: float
    settled: bool
    wall_time: float
    params: IsolatorParams
    info: dict = field(default_factory=dict)

    @property
    def phase_deg(self) -> float:
        return float(np.degrees(self.phase))

    @property
    def u_final(self) -> np.ndarray:
        return self.u_k[-1].copy() if len(self.u_k) else np.zeros(2)

    def cycle_amplitudes(self, harmonic: int = 1):
        """Per-cycle |Fs| at ``harmonic``·Ω (units of F0), for amplitude-vs-time plots."""
        return cycle_amplitudes(self.t, self.Fs, self.params, harmonic)


def _check_common(p, phase, t_change, t_end, limit):
    if not isinstance(p, IsolatorParams):
        raise TypeError("p must be an IsolatorParams")
    if not np.isfinite(phase):
        raise ValueError("phase must be finite")
    for name, v in (("t_change", t_change), ("t_end", t_end)):
        c = v / p.period
        if v < 0 or not np.isclose(c, round(c), atol=1e-9):
            raise ValueError(f"{name} = {v} s must be a non-negative whole number of periods ({p.period:.6g} s)")
    if t_end <= t_change:
        raise ValueError("t_end must come after t_change")
    if limit is not None and not limit > 0:
        raise ValueError(f"limit must be positive or None, got {limit}")
    return int(round(t_change / p.period)), int(round(t_end / p.period))


def _scaler(limit):
    return (lambda u: np.asarray(u, float).copy()) if limit is None else \
        (lambda u: scale_to_limit(u, single_harmonic_peak, limit))


def _advance(plant, n, u, phase_at, t_change_cycle, measure_cycles):
    """Advance n cycles, splitting at the phase change; z from the final block's last cycles."""
    c0 = plant.cycle
    if c0 < t_change_cycle < c0 + n:
        plant.run(t_change_cycle - c0, u, phase_at(c0), 1)
        n -= t_change_cycle - c0
    return plant.run(n, u, phase_at(plant.cycle), min(measure_cycles, n))


def _finish(plant, method, p, phase, t_change, t_k, z_k, u_k, T_k, lam, settle_tol, every, t0,
            info):
    t, u, F, Fs = plant.history()
    tc, a1 = cycle_amplitudes(t, Fs, p, 1)
    _, a3 = cycle_amplitudes(t, Fs, p, 3)
    u_k = np.array(u_k).reshape(-1, 2)
    du = np.linalg.norm(np.diff(u_k[-3:], axis=0), axis=1) if len(u_k) >= 3 else np.array([0.0])
    settled = bool(np.all(du < settle_tol) and len(a1) > every and
                   abs(a1[-1] - a1[-1 - every]) <= settle_tol * max(a1[-1], 1e-12))
    return LoopResult(method=method, device=p.device, phase=phase, t_change=t_change, t=t, u=u, F=F,
                      Fs=Fs, t_k=np.array(t_k), z_k=np.array(z_k).reshape(-1, 2), u_k=u_k,
                      T_k=np.array(T_k).reshape(-1, 2, 2),
                      forgetting=None if lam is None else np.array(lam),
                      steady_amplitude=float(a1[-1]), steady_amplitude_3=float(a3[-1]),
                      settled=settled, wall_time=time.perf_counter() - t0, params=p, info=info)


# -- the three controllers -------------------------------------------------------------------------
def open_loop(p: IsolatorParams, phase: float = 0.0, *, t_change: float = 10 * np.pi,
              t_end: float = 40 * np.pi, ident: Identification | None = None, W1=1.0, W2=0.0,
              limit: float | None = 1.0, samples_per_period: int = 64, rtol: float = 1e-9,
              atol: float = 1e-11, settle_tol: float = 1e-3) -> LoopResult:
    """Open-loop controller (Fig. 9.3): u = scale(T̄ z0) (Eq. 9.7, 9.10), held for the whole run.

    Parameters
    ----------
    p : IsolatorParams
    phase : float
        Disturbance phase step φ [rad] at ``t_change`` (Eq. 9.17; seed: t = 10π s).
    t_end : float
        End of the run [s], a whole number of periods.
    ident : Identification, optional
        Off-line T and z0; default :func:`offline_tmatrix` (δ = 1e-4).
    W1, W2 : weights of Eq. 9.5.
    limit : float or None
        Bound on |u(t)| for the scaling of Eq. 9.10 (None: unscaled).
    """
    t0 = time.perf_counter()
    c_change, c_end = _check_common(p, phase, t_change, t_end, limit)
    ident = ident or offline_tmatrix(p)
    gain = optimal_gain(ident.T, W1, W2)
    u = _scaler(limit)(gain @ ident.z0)
    plant = _Plant(p, samples_per_period, rtol, atol)
    if c_change > 0:
        plant.run(c_change, u, 0.0)
    z = plant.run(c_end - c_change, u, phase)
    return _finish(plant, "open_loop", p, phase, t_change, [0.0], [z], [u], [ident.T], None,
                   settle_tol, 1, t0, {"identification": ident, "gain": gain})


def closed_loop(p: IsolatorParams, phase: float = 0.0, *, t_change: float = 10 * np.pi,
                t_end: float = 40 * np.pi, ident: Identification | None = None, W1=1.0, W2=0.0,
                limit: float | None = 1.0, update_cycles: int = 2, measure_cycles: int = 1,
                u_init=(0.0, 0.0), samples_per_period: int = 64, rtol: float = 1e-9,
                atol: float = 1e-11, settle_tol: float = 1e-3) -> LoopResult:
    """Closed-loop controller (Eq. 9.15–9.16, Fig. 9.4) with the off-line T fixed.

    Every ``update_cycles`` cycles: measure z(k) over the last ``measure_cycles`` cycles, then
    ``u(k) = scale(u(k−1) + T̄ z(k))``.  ``t_change`` must fall on an update (seed: 10π s = 5th).
    """
    t0 = time.perf_counter()
    c_change, c_end = _check_common(p, phase, t_change, t_end, limit)
    if update_cycles < 1 or not 1 <= measure_cycles <= update_cycles:
        raise ValueError("need update_cycles >= 1 and 1 <= measure_cycles <= update_cycles")
    ident = ident or offline_tmatrix(p)
    gain = optimal_gain(ident.T, W1, W2)
    scale = _scaler(limit)
    u = scale(np.asarray(u_init, float))
    plant = _Plant(p, samples_per_period, rtol, atol)
    phase_at = lambda c: phase if c >= c_change else 0.0
    t_k, z_k, u_k, T_k = [0.0], [np.full(2, np.nan)], [u], [ident.T]
    while plant.cycle < c_end:
        n = min(update_cycles, c_end - plant.cycle)
        z = _advance(plant, n, u, phase_at, c_change, measure_cycles)
        u = scale(u + gain @ z)
        t_k.append(plant.t); z_k.append(z); u_k.append(u); T_k.append(ident.T)
    every = max(1, update_cycles)
    return _finish(plant, "closed_loop", p, phase, t_change, t_k, z_k, u_k, T_k, None, settle_tol,
                   every, t0, {"identification": ident, "gain": gain})


def adaptive_loop(p: IsolatorParams, phase: float = 0.0, *, t_change: float = 32 * np.pi,
                  t_end: float = 80 * np.pi, batch_inputs=DEFAULT_BATCH_INPUTS,
                  batch_cycles: int = 6, update_cycles: int = 4, measure_cycles: int = 1,
                  model: str = "incremental", sigma0: float = 0.0025, lambda_min: float = 0.15,
                  W1=1.0, W2=0.0, limit: float | None = 1.0, samples_per_period: int = 64,
                  rtol: float = 1e-9, atol: float = 1e-11, settle_tol: float = 1e-3) -> LoopResult:
    """Closed-loop adaptive controller (Fig. 9.5): batch LS (Eq. 9.13), then RLS (Eq. 9.14).

    Parameters
    ----------
    batch_inputs : sequence of (u_2c, u_2s)
        Inputs of the identification steps, ``batch_cycles`` cycles each, applied from t = 0; z of
        the last cycle of each step is a batch data point.  Default 4 steps → controller on at 24π s.
    update_cycles : int
        Length of one adaptive time step (RLS update followed by the Eq. 9.15–9.16 update).
    model : {"incremental", "intercept"}
        Identified model form (see :mod:`periodic_ocp.control.least_squares`).
    sigma0, lambda_min : float
        Variable forgetting factor constants (seed: Σo = 0.0025, λ ≥ 0.15).
    """
    t0 = time.perf_counter()
    c_change, c_end = _check_common(p, phase, t_change, t_end, limit)
    if model not in ("incremental", "intercept"):
        raise ValueError("model must be 'incremental' or 'intercept' (z0 ≠ 0 rules out 'origin')")
    U = np.asarray(batch_inputs, float)
    if U.ndim != 2 or U.shape[1] != 2:
        raise ValueError(f"batch_inputs must be a sequence of (u_2c, u_2s), got shape {U.shape}")
    if batch_cycles < 1 or update_cycles < 1 or not 1 <= measure_cycles <= min(batch_cycles, update_cycles):
        raise ValueError("need batch_cycles, update_cycles >= 1 and measure_cycles within both")
    c_on = len(U) * batch_cycles
    if c_on > c_change:
        raise ValueError(f"the batch phase ends at {c_on} cycles, after the phase change ({c_change})")
    scale = _scaler(limit)
    for row in U:
        if single_harmonic_peak(row) > (limit if limit is not None else np.inf):
            raise ValueError(f"batch input {row} exceeds the limit {limit}")
    plant = _Plant(p, samples_per_period, rtol, atol)
    phase_at = lambda c: phase if c >= c_change else 0.0
    Zb = np.array([_advance(plant, batch_cycles, row, phase_at, c_change, measure_cycles) for row in U])
    est = batch_least_squares(U, Zb, model=model)
    rls = RecursiveLeastSquares.from_batch(est, sigma0=sigma0, lambda_min=lambda_min)
    u = U[-1].copy()
    t_k = list(p.period * batch_cycles * np.arange(1, len(U) + 1))
    z_k, u_k, T_k, lam = list(Zb), list(U[1:]) + [None], [np.full((2, 2), np.nan)] * len(U), \
        [np.nan] * len(U)
    # first control action at the end of the batch with the batch T
    u = scale(u + optimal_gain(est.T, W1, W2) @ Zb[-1])
    u_k[-1] = u
    T_k[-1] = est.T
    while plant.cycle < c_end:
        n = min(update_cycles, c_end - plant.cycle)
        z = _advance(plant, n, u, phase_at, c_change, measure_cycles)
        step = rls.update(u, z)
        u = scale(u + optimal_gain(step.T, W1, W2) @ z)
        t_k.append(plant.t); z_k.append(z); u_k.append(u); T_k.append(step.T)
        lam.append(step.forgetting)
    return _finish(plant, "adaptive", p, phase, t_change, t_k, z_k, u_k, T_k, lam, settle_tol,
                   update_cycles, t0, {"batch": est, "model": model, "batch_inputs": U})
