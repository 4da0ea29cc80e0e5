"""Independent periodic-orbit checks by time marching (scipy), for any implicit residual model.

The collocation problems of :mod:`.problem` state their dynamics implicitly, ``r(t, x, x', u, p) = 0``.
When r is affine in x' (true for mechanical systems ``M(x) q'' = F``), the explicit right-hand side
is ``x' = −J⁻¹ r(t, x, 0, u, p)`` with ``J = ∂r/∂x'`` — evaluated numerically at each step, so the
check shares no discretisation, no NLP and no solver with the collocation solution:

* :func:`time_march` — integrate from an initial state over whole periods (``solve_ivp``, DOP853);
* :func:`periodic_orbit` — Newton shooting on ``Φ_T(x0) − x0 = 0`` with a finite-difference
  monodromy matrix, started from a guess (optionally after some marching periods); returns the
  orbit, its Floquet multipliers (eigenvalues of the monodromy matrix: |μ| < 1 is a stable orbit)
  and uniform samples of the states and outputs over one period.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

__all__ = ["explicit_rhs", "time_march", "periodic_orbit", "Orbit"]


def explicit_rhs(residual: ca.Function, u_of_t: Callable, p) -> Callable:
    """``f(t, x) -> x'`` from an implicit residual affine in x' (checked at the first call)."""
    nx = residual.size1_in(1)
    t, x, xd = ca.SX.sym("t"), ca.SX.sym("x", nx), ca.SX.sym("xd", nx)
    nu, npar = residual.size1_in(3), residual.size1_in(4)
    u, par = ca.SX.sym("u", nu), ca.SX.sym("p", npar)
    r = residual(t, x, xd, u, par)
    J = ca.jacobian(r, xd)
    if ca.depends_on(J, xd):
        raise ValueError("the residual is not affine in x'; no explicit right-hand side")
    r0 = ca.substitute(r, xd, ca.SX.zeros(nx))
    F = ca.Function("J_r0", [t, x, u, par], [J, r0])
    p = np.asarray(p, float).ravel()

    def f(tt, xx):
        Jv, rv = F(tt, xx, np.atleast_1d(u_of_t(tt)) if nu else np.zeros(0), p)
        return -np.linalg.solve(np.array(Jv), np.array(rv).ravel())

    return f


def time_march(f: Callable, x0, t0: float, t1: float, *, rtol: float = 1e-10, atol: float = 1e-12,
               t_eval=None, breakpoints=()):
    """Integrate ``x' = f(t, x)`` from ``x0``; restarts at ``breakpoints`` (input discontinuities)."""
    pts = [t0] + [b for b in sorted(breakpoints) if t0 < b < t1] + [t1]
    x = np.asarray(x0, float)
    ts, xs = [], []
    for a, b in zip(pts[:-1], pts[1:]):
        te = None if t_eval is None else [tt for tt in t_eval if a <= tt < b or (b == t1 and tt == b)]
        s = solve_ivp(f, (a, b), x, method="DOP853", rtol=rtol, atol=atol, t_eval=te)
        if not s.success:
            raise RuntimeError(f"time integration failed at t = {s.t[-1]:.6g}: {s.message}")
        x = s.y[:, -1]
        ts.append(s.t)
        xs.append(s.y)
    return x, (np.concatenate(ts), np.concatenate(xs, axis=1))


@dataclass
class Orbit:
    """A periodic orbit found by shooting."""

    x0: np.ndarray
    t: np.ndarray  # uniform samples over one period (endpoint excluded)
    x: np.ndarray  # (nx, n)
    xdot: np.ndarray
    monodromy: np.ndarray
    floquet_multipliers: np.ndarray
    newton_iterations: int
    residual: float


def periodic_orbit(residual: ca.Function, period: float, x_guess, *, u_of_t: Callable = lambda t: [],
                   p=(), n_samples: int = 512, march_periods: int = 0, tol: float = 1e-9,
                   max_newton: int = 12, rtol: float = 1e-10, atol: float = 1e-12, fd_step: float = 1e-6,
                   breakpoints=()) -> Orbit:
    """Periodic orbit by Newton shooting (finite-difference monodromy matrix).

    Raises ``RuntimeError`` when Newton does not reach ``‖Φ_T(x0) − x0‖∞ ≤ tol``.
    """
    f = explicit_rhs(residual, u_of_t, p)
    x0 = np.asarray(x_guess, float).ravel()
    if march_periods:
        x0, _ = time_march(f, x0, 0.0, march_periods * period, rtol=rtol, atol=atol,
                           breakpoints=[b + k * period for k in range(march_periods) for b in breakpoints])
    nx = x0.size

    def flow(x):
        return time_march(f, x, 0.0, period, rtol=rtol, atol=atol, breakpoints=breakpoints)[0]

    res = np.inf
    for it in range(1, max_newton + 1):
        xT = flow(x0)
        F = xT - x0
        res = float(np.max(np.abs(F)))
        scale = max(1.0, float(np.max(np.abs(x0))))
        Phi = np.empty((nx, nx))
        for j in range(nx):
            h = fd_step * max(1.0, abs(x0[j]))
            e = np.zeros(nx)
            e[j] = h
            Phi[:, j] = (flow(x0 + e) - xT) / h
        if res <= tol * scale:
            break
        x0 = x0 - np.linalg.solve(Phi - np.eye(nx), F)
    else:
        raise RuntimeError(f"shooting did not converge: periodicity residual {res:.3e} after {max_newton} Newton steps")
    ts = period * np.arange(n_samples) / n_samples
    _, (tt, X) = time_march(f, x0, 0.0, period, rtol=rtol, atol=atol, t_eval=ts, breakpoints=breakpoints)
    Xd = np.column_stack([f(t, X[:, k]) for k, t in enumerate(tt)])
    return Orbit(x0=x0, t=tt, x=X, xdot=Xd, monodromy=Phi, floquet_multipliers=np.linalg.eigvals(Phi),
                 newton_iterations=it, residual=res)
