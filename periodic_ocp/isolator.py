"""Single-degree-of-freedom semi-active isolator (seed 000, Ch. 9, Eq. 9.1–9.4, Table 9.1).

A mass ``m`` (the rotor) under the disturbance ``F(t) = F0 sin(Ωt + φ)`` sits on a spring ``K`` and a
parallel damper ``C`` on an infinitely massive support (the fuselage).  One of them is controllable:

* stiffness device (Eq. 9.1–9.2):  ``K(t) = K0 + K1 u(t)``,
  ``m x'' + C0 x' + (K0 + K1 u) x = F``,  support force ``Fs = C0 x' + (K0 + K1 u) x``;
* damper (Eq. 9.3–9.4):            ``C(t) = C0 + C1 u(t)``,
  ``m x'' + (C0 + C1 u) x' + K0 x = F``,  ``Fs = (C0 + C1 u) x' + K0 x``;

with the semi-active limit ``|u(t)| ≤ 1`` (Eq. 9.8–9.9: K1 = 0.7 K0, C1 = 0.75 C0).  Time is in
seconds, Ω = 2 rad/s, so one disturbance period is ``T = 2π/Ω``; harmonic ``n`` means ``nΩ``.

For a given u(t) the equations are linear in the state with T-periodic coefficients, so the periodic
steady state is exact from one monodromy shot (:func:`periodic_steady_state`), independent of the
collocation code.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

from .core.fourier import harmonics_from_samples

__all__ = [
    "IsolatorParams",
    "TABLE_9_1",
    "passive_transmissibility",
    "harmonic_input",
    "casadi_model",
    "periodic_steady_state",
    "SteadyState",
    "simulate",
    "build_isolator_ocp",
    "SharedIsolatorOCP",
    "OBJECTIVES",
]

DEVICES = ("stiffness", "damper")


@dataclass(frozen=True)
class IsolatorParams:
    """System parameters; defaults are Table 9.1 of seed 000.

    Attributes
    ----------
    m, C0, K0, F0 : float
        Mass, baseline damping, baseline stiffness, disturbance amplitude (Table 9.1:
        m = 1, Co/m = 0.4, Ko/m = 1, Fo/m = 1).
    K1_ratio, C1_ratio : float
        Semi-active authority K1/K0 = 0.7, C1/C0 = 0.75 (Table 9.1, Eq. 9.8).
    omega : float
        Disturbance frequency Ω = 2 rad/s (Table 9.1).
    device : {"stiffness", "damper"}
    """

    m: float = 1.0
    C0: float = 0.4
    K0: float = 1.0
    K1_ratio: float = 0.7
    C1_ratio: float = 0.75
    F0: float = 1.0
    omega: float = 2.0
    device: str = "stiffness"

    def __post_init__(self):
        for name in ("m", "K0", "F0", "omega"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        for name in ("C0", "K1_ratio", "C1_ratio"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)}")
        if self.device not in DEVICES:
            raise ValueError(f"device must be one of {DEVICES}, got {self.device!r}")

    @property
    def K1(self) -> float:
        return self.K1_ratio * self.K0

    @property
    def C1(self) -> float:
        return self.C1_ratio * self.C0

    @property
    def period(self) -> float:
        """Disturbance period T = 2π/Ω."""
        return 2 * np.pi / self.omega

    def with_device(self, device: str) -> "IsolatorParams":
        return replace(self, device=device)

    # -- the equations, valid for numpy and CasADi arguments -------------------------------
    def stiffness(self, u):
        return self.K0 + (self.K1 * u if self.device == "stiffness" else 0.0 * u)

    def damping(self, u):
        return self.C0 + (self.C1 * u if self.device == "damper" else 0.0 * u)

    def disturbance(self, t, phase: float = 0.0):
        """F(t) = F0 sin(Ωt + φ) (Eq. 9.2a; the phase φ of Eq. 9.17)."""
        sin = ca.sin if isinstance(t, (ca.SX, ca.MX)) else np.sin
        return self.F0 * sin(self.omega * t + phase)

    def support_force(self, x, v, u):
        """Fs = C(t) x' + K(t) x (Eq. 9.2b / 9.4b)."""
        return self.damping(u) * v + self.stiffness(u) * x


TABLE_9_1 = IsolatorParams()


def passive_transmissibility(p: IsolatorParams) -> float:
    """``|Ko + iΩCo| / |Ko − mΩ² + iΩCo|`` — the closed-form passive force transmissibility (u ≡ 0 in
    Eq. 9.1–9.4).

    Parameters
    ----------
    p : IsolatorParams
        The system (Table 9.1 by default).

    Returns
    -------
    float
        ``|Fs(Ω)| / F0`` of the passive isolator.

    Examples
    --------
    Table 9.1 (m = 1, Co = 0.4, Ko = 1, Ω = 2): √(1 + 0.8²) / √((1 − 4)² + 0.8²):

    >>> import periodic_ocp as po
    >>> round(po.passive_transmissibility(po.IsolatorParams()), 6)
    0.412461
    """
    w = p.omega
    return abs(p.K0 + 1j * w * p.C0) / abs(p.K0 - p.m * w**2 + 1j * w * p.C0)


def harmonic_input(u2c: float, u2s: float, omega: float, n: int = 2) -> Callable:
    """u(t) = u_c cos(nΩt) + u_s sin(nΩt) (Eq. 9.11a: the 2Ω input of the seed)."""
    return lambda t: u2c * np.cos(n * omega * t) + u2s * np.sin(n * omega * t)


def casadi_model(p: IsolatorParams, phase: float = 0.0) -> tuple[ca.Function, ca.Function]:
    """Residual ``(t, x, xdot, u, p) -> r`` and output ``-> [Fs, u]`` for the collocation core.

    State ``[x, x']``; one control u; no parameters.
    """
    t = ca.SX.sym("t")
    x = ca.SX.sym("x", 2)
    xd = ca.SX.sym("xd", 2)
    u = ca.SX.sym("u", 1)
    par = ca.SX.sym("p", 0)
    acc = (p.disturbance(t, phase) - p.damping(u) * x[1] - p.stiffness(u) * x[0]) / p.m
    r = ca.vertcat(xd[0] - x[1], xd[1] - acc)
    Fs = p.support_force(x[0], x[1], u)
    res = ca.Function("isolator_residual", [t, x, xd, u, par], [r])
    out = ca.Function("isolator_outputs", [t, x, xd, u, par], [ca.vertcat(Fs, x[0])])
    return res, out


def _flow(f, y0, t0, t1, breakpoints, rtol, atol, dense=False):
    """Integrate across the given breakpoints (control discontinuities) one segment at a time."""
    pts = [t0] + [b for b in np.sort(np.asarray(breakpoints, float)) if t0 < b < t1] + [t1]
    y = np.asarray(y0, float)
    sols = []
    for a, b in zip(pts[:-1], pts[1:]):
        s = solve_ivp(f, (a, b), y, method="DOP853", rtol=rtol, atol=atol, dense_output=dense)
        if not s.success:
            raise RuntimeError(f"time integration failed: {s.message}")
        y = s.y[:, -1]
        sols.append(s)
    return y, sols


@dataclass
class SteadyState:
    """Periodic steady state sampled uniformly over one disturbance period."""

    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    u: np.ndarray
    Fs: np.ndarray
    floquet_multipliers: np.ndarray
    params: IsolatorParams

    def support_harmonics(self, harmonics=(0, 1, 2, 3, 4, 5)) -> np.ndarray:
        """Fourier coefficients of Fs, ``[a0, a1, b1, a2, b2, …]`` (cos/sin about Ωt)."""
        return harmonics_from_samples(self.Fs, list(harmonics))

    def support_amplitudes(self, harmonics=(1, 2, 3, 4, 5)) -> dict[int, float]:
        """Amplitude of each harmonic of Fs in units of F0."""
        out = {}
        for n in harmonics:
            c = harmonics_from_samples(self.Fs, [n])
            out[n] = float(np.hypot(*c) if n else abs(c[0])) / self.params.F0
        return out

    @property
    def z(self) -> np.ndarray:
        """The seed's output vector z = [Fs_c(Ω), Fs_s(Ω)] (Eq. 9.11b)."""
        return harmonics_from_samples(self.Fs, [1])

    @property
    def rms_force(self) -> float:
        """RMS of the oscillating part of Fs over one period (total transmitted force)."""
        f = self.Fs - self.Fs.mean()
        return float(np.sqrt(np.mean(f**2)))


def periodic_steady_state(p: IsolatorParams, u_of_t: Callable = lambda t: 0.0, *, phase: float = 0.0,
                          breakpoints=(), n_samples: int = 2048, rtol: float = 1e-12,
                          atol: float = 1e-13) -> SteadyState:
    """Exact periodic orbit for a T-periodic input u(t) by one monodromy shot (the response from rest
    and both monodromy columns integrated together, the orbit then by linearity: one pass).

    With u fixed the equations are ``y' = A(t) y + b(t)``; ``x0 = (I − Φ)⁻¹ y_p(T)`` where Φ is the
    monodromy matrix and ``y_p`` the response from rest.  ``breakpoints`` are the times in [0, T]
    where u(t) is discontinuous (integration restarts there).

    Parameters
    ----------
    p : IsolatorParams
        The system; ``p.device`` says which of K or C ``u`` modulates.
    u_of_t : callable
        The T-periodic control u(t) [-], ``|u| ≤ 1`` for the semi-active device (Eq. 9.8–9.9).
    phase : float
        Disturbance phase φ [rad] of F0 sin(Ωt + φ).
    breakpoints : sequence of float
        Discontinuities of u in [0, T] [s].
    n_samples : int
        Uniform samples of the returned orbit over one period.
    rtol, atol : float
        ``solve_ivp`` tolerances.

    Returns
    -------
    SteadyState
        ``t``, ``x``, ``v``, ``u``, ``Fs`` sampled over one period, the Floquet multipliers,
        ``support_amplitudes()`` (``|Fs(nΩ)| / F0``).

    Examples
    --------
    Without control the shot reproduces the closed-form transmissibility:

    >>> import periodic_ocp as po
    >>> p = po.IsolatorParams(device="damper")
    >>> a = po.periodic_steady_state(p).support_amplitudes()
    >>> abs(a[1] - po.passive_transmissibility(p)) < 1e-9, a[2] < 1e-9
    (True, True)
    """
    T = p.period

    def f(t, y):
        # particular response from rest and both monodromy columns in one pass: u(t) evaluated once
        u = u_of_t(t)
        k, c = p.stiffness(u) / p.m, p.damping(u) / p.m
        return [y[1], p.disturbance(t, phase) / p.m - c * y[1] - k * y[0],
                y[3], -c * y[3] - k * y[2], y[5], -c * y[5] - k * y[4]]

    yT, sols = _flow(f, [0.0, 0.0, 1.0, 0.0, 0.0, 1.0], 0.0, T, breakpoints, rtol, atol, dense=True)
    Phi = yT[2:].reshape(2, 2).T
    y0 = np.linalg.solve(np.eye(2) - Phi, yT[:2])
    ts = T * np.arange(n_samples) / n_samples
    # the orbit from y0 by linearity: y(t) = y_p(t) + Φ(t) y0
    Y = np.empty((2, n_samples))
    for s in sols:
        sel = (ts >= s.t[0]) & (ts <= s.t[-1])
        Z = s.sol(ts[sel])
        Y[:, sel] = Z[:2] + Z[2:4] * y0[0] + Z[4:6] * y0[1]
    u = np.array([u_of_t(t) for t in ts], float)
    Fs = p.support_force(Y[0], Y[1], u)
    return SteadyState(t=ts, x=Y[0], v=Y[1], u=u, Fs=Fs, floquet_multipliers=np.linalg.eigvals(Phi),
                       params=p)


def simulate(p: IsolatorParams, t_end: float, u_of_t: Callable, *, phase_of_t: Callable | None = None,
             y0=(0.0, 0.0), t_start: float = 0.0, max_step: float | None = None, rtol: float = 1e-9,
             atol: float = 1e-11, n_out_per_period: int = 64):
    """Time history from ``y0`` with an arbitrary input u(t) and disturbance phase φ(t) (Eq. 9.17).

    Returns ``(t, x, v, u, F, Fs)`` sampled ``n_out_per_period`` times per disturbance period.
    """
    phase_of_t = phase_of_t or (lambda t: 0.0)

    def f(t, y):
        u = u_of_t(t)
        return [y[1], (p.disturbance(t, phase_of_t(t)) - p.damping(u) * y[1] - p.stiffness(u) * y[0]) / p.m]

    periods = (t_end - t_start) / p.period * n_out_per_period
    n = int(round(periods) if abs(periods - round(periods)) < 1e-9 else np.ceil(periods)) + 1
    t_eval = np.linspace(t_start, t_end, n)
    s = solve_ivp(f, (t_start, t_end), list(y0), method="DOP853", rtol=rtol, atol=atol, t_eval=t_eval,
                  max_step=max_step or p.period / 16)
    if not s.success:
        raise RuntimeError(f"time integration failed: {s.message}")
    u = np.array([u_of_t(t) for t in s.t])
    F = np.array([p.disturbance(t, phase_of_t(t)) for t in s.t])
    Fs = p.support_force(s.y[0], s.y[1], u)
    return s.t, s.y[0], s.y[1], u, F, Fs


# -- the periodic optimal control problem ----------------------------------------------------------

OBJECTIVES = ("first_harmonic", "total_force")


def build_isolator_ocp(p: IsolatorParams, grid, control, objective: str = "first_harmonic",
                       phase: float = 0.0, n_report: int = 7):
    """The isolator as a :class:`~periodic_ocp.core.PeriodicOCP` with ``|u(t)| ≤ limit`` as a path bound.

    Objectives (both normalised by F0²):

    * ``"first_harmonic"`` — ``|Fs(Ω)|² = a1² + b1²``, the seed's z of Eq. 9.11b with W1 = I, W2 = 0;
    * ``"total_force"`` — the mean square of the oscillating support force over one period,
      (1/T)∫(Fs − F̄s)² dt = ½ Σ_n≥1 (a_n² + b_n²), all harmonics at once.

    Harmonic sets registered: ``"Fs"`` (harmonics 0…n_report of Fs) and ``"power"`` (mean of Fs²).

    Parameters
    ----------
    p : IsolatorParams
        The system (Table 9.1 by default).
    grid : CollocationGrid
        Collocation grid over one period T = 2π/Ω.
    control : control parametrisation
        The control u(t) with its path bound (:mod:`periodic_ocp.core.controls`: harmonic or free).
    objective : {"first_harmonic", "total_force"}
        See above.
    phase : float
        Disturbance phase φ [rad].
    n_report : int
        Highest harmonic of Fs registered for reporting.

    Returns
    -------
    PeriodicOCP
        Ready to ``solve()``.
    """
    from .core.problem import PeriodicOCP

    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {OBJECTIVES}, got {objective!r}")
    res, out = casadi_model(p, phase)
    t, x, xd, u, par = (ca.SX.sym("t"), ca.SX.sym("x", 2), ca.SX.sym("xd", 2), ca.SX.sym("u", 1),
                        ca.SX.sym("p", 0))
    Fs = out(t, x, xd, u, par)[0]
    outputs = ca.Function("outputs", [t, x, xd, u, par], [ca.vertcat(Fs, Fs**2)])
    ocp = PeriodicOCP(grid, 2, res, controls=[control], outputs=outputs,
                      output_names=["Fs", "Fs2"], name=f"isolator_{p.device}_{objective}")
    ocp.add_harmonics("Fs", list(range(n_report + 1)), outputs=["Fs"])
    ocp.add_harmonics("power", [0], outputs=["Fs2"])
    F02 = p.F0**2
    if objective == "first_harmonic":
        ocp.set_objective(lambda s: (s.coef["Fs"][0, 1] ** 2 + s.coef["Fs"][0, 2] ** 2) / F02)
    else:
        ocp.set_objective(lambda s: (s.coef["power"][0, 0] - s.coef["Fs"][0, 0] ** 2) / F02)
    return ocp


class SharedIsolatorOCP:
    """One isolator NLP for both devices and both objectives of a control parametrisation, so a study of
    several cases builds (transcribes, expands, differentiates) it once and re-solves it.

    The device authorities enter as fixed NLP parameters ``[k1, c1]``: K(u) = K0 + k1 u, C(u) = C0 + c1 u
    (Eq. 9.1–9.4; the stiffness device is k1 = K1, c1 = 0, the damper k1 = 0, c1 = C1), and the
    objective is ``w1 |Fs(Ω)|² + w2 (mean square of the oscillating Fs)`` over F0² with the weights as
    problem data (``(1, 0)``: ``"first_harmonic"``, ``(0, 1)``: ``"total_force"``, as
    :func:`build_isolator_ocp`).  With ``zero_mean`` the constraint mean(u) = 0 is declared and is
    switched on per solve.  ``p`` gives m, C0, K0, F0 and Ω; its device is chosen at each solve.
    """

    def __init__(self, p: IsolatorParams, grid, control, *, n_report: int = 7, zero_mean: bool = False,
                 phase: float = 0.0):
        from .core.problem import Parameter, PeriodicOCP

        self.params, self.grid, self.control = p, grid, control
        t, x, xd, u = ca.SX.sym("t"), ca.SX.sym("x", 2), ca.SX.sym("xd", 2), ca.SX.sym("u", 1)
        dev = ca.SX.sym("device", 2)
        K, C = p.K0 + dev[0] * u, p.C0 + dev[1] * u
        acc = (p.disturbance(t, phase) - C * x[1] - K * x[0]) / p.m
        Fs = C * x[1] + K * x[0]
        res = ca.Function("isolator_residual", [t, x, xd, u, dev], [ca.vertcat(xd[0] - x[1], xd[1] - acc)])
        outputs = ca.Function("outputs", [t, x, xd, u, dev], [ca.vertcat(Fs, Fs**2)])
        ocp = PeriodicOCP(grid, 2, res, controls=[control], params=[Parameter("device", 2, 0.0, np.inf, 0.0)],
                          outputs=outputs, output_names=["Fs", "Fs2"], name="isolator_shared")
        ocp.add_harmonics("Fs", list(range(n_report + 1)), outputs=["Fs"])
        ocp.add_harmonics("power", [0], outputs=["Fs2"])
        ocp.add_data("objective_weights", 2, [1.0, 0.0])
        F02 = p.F0**2

        def objective(s):
            w, c = s.q["objective_weights"], s.coef["Fs"]
            return (w[0] * (c[0, 1] ** 2 + c[0, 2] ** 2) + w[1] * (s.coef["power"][0, 0] - c[0, 0] ** 2)) / F02

        ocp.set_objective(objective)
        self.zero_mean = zero_mean
        if zero_mean:
            ocp.add_constraint("zero_mean", lambda s: ca.sum1(s.c[control.name]) / grid.n_elements, 0.0, 0.0)
        self.ocp = ocp

    def device_values(self, device: str) -> list:
        """``[k1, c1]`` of ``device`` ("stiffness" or "damper")."""
        if device not in DEVICES:
            raise ValueError(f"device must be one of {DEVICES}, got {device!r}")
        p = self.params
        return [p.K1, 0.0] if device == "stiffness" else [0.0, p.C1]

    def solve(self, device: str, objective: str = "first_harmonic", *, initial_control=None,
              zero_mean: bool = False, options=None):
        """Solve for ``device`` and ``objective``, starting from the control coefficients
        ``initial_control`` (default: the control's own initial values)."""
        if objective not in OBJECTIVES:
            raise ValueError(f"objective must be one of {OBJECTIVES}, got {objective!r}")
        if zero_mean and not self.zero_mean:
            raise ValueError("zero_mean: this NLP was built without the zero-mean constraint")
        if initial_control is not None:
            self.control.initial = np.asarray(initial_control, float).ravel().copy()
        w = [1.0, 0.0] if objective == "first_harmonic" else [0.0, 1.0]
        disable = ("zero_mean",) if self.zero_mean and not zero_mean else ()
        return self.ocp.solve(options=options, fix_params={"device": self.device_values(device)},
                              data={"objective_weights": w}, disable=disable)
