"""Smooth surrogate of the dynamic Preisach actuator for periodic collocation.

The relay hysterons are not differentiable, so the NLP sees a Bouc–Wen hysteresis state followed
by a second-order lag (three extra periodic states h = [z, δ, δ'], ψ = Ωt, primes d/dψ; the
surrogate of the static model has a1 = a2 = 0, h = [z] and δ = s):

    z'  = A u' − β |u'|_ε z − γ u' |z|_ε              Bouc–Wen, n = 1 (Ismail et al. 2009 review)
    s   = c0 + k_u u + z                             rate-independent part [deg]
    δ'  = v,   a2 Ω² v' + a1 Ω v + δ = s            rate dependence (a1 [s], a2 [s²])

with |x|_ε = sqrt(x² + ε²) the smoothing (ε_u in V/rad, ε_z in deg).  The seven parameters are
identified against the exact (dynamic Preisach) model by nonlinear least squares on periodic loops
(:func:`fit_surrogate`).  For the fit the Bouc–Wen state is integrated exactly per sample step
(on a monotone step with fixed sign of z it is the linear ODE dz/du = A − κ z); the lag is applied
harmonic by harmonic — the exact periodic steady state.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
from scipy.optimize import least_squares

__all__ = ["BoucWenSurrogate", "fit_surrogate"]

PARAMS = ("k_u", "A", "beta", "gamma", "c0", "a1", "a2")


@dataclass
class BoucWenSurrogate:
    """Parameters (see module doc) and the smoothing widths; ``omega`` Ω [rad/s]."""

    k_u: float
    A: float
    beta: float
    gamma: float
    c0: float
    a1: float
    a2: float
    omega: float
    eps_u: float = 1.0
    eps_z: float = 1e-2

    @property
    def rate(self) -> bool:
        """With a1 = a2 = 0 (a static surrogate) only z is a state and δ = s."""
        return bool(self.a1 != 0.0 or self.a2 != 0.0)

    @property
    def n_states(self) -> int:
        return 3 if self.rate else 1

    @property
    def state_names(self) -> tuple:
        return ("z_deg", "delta_deg", "ddelta_dpsi")[: self.n_states]

    @classmethod
    def from_vector(cls, p, omega, **kw) -> "BoucWenSurrogate":
        return cls(*[float(v) for v in p], omega=omega, **kw)

    def vector(self) -> np.ndarray:
        return np.array([getattr(self, k) for k in PARAMS])

    @property
    def z_max(self) -> float:
        """Largest fixed point |A/(β ± γ)| of the branch equations (|z| stays below it from z = 0
        when β ± γ > 0)."""
        return float(max(abs(self.A / (self.beta + self.gamma)), abs(self.A / (self.beta - self.gamma))))

    def bounds(self, stroke: float) -> tuple[np.ndarray, np.ndarray]:
        """Box bounds on h for the NLP (generous: the periodic solution is far inside)."""
        zm = 1.5 * self.z_max
        n = self.n_states
        return np.array([-zm, -2 * stroke, -50 * stroke])[:n], np.array([zm, 2 * stroke, 50 * stroke])[:n]

    # -- CasADi -------------------------------------------------------------------------------
    def residual_function(self) -> ca.Function:
        """SX ``residual(h, hdot, u, udot) -> r`` (n_states rows), derivatives in ψ."""
        h, hd = ca.SX.sym("h", self.n_states), ca.SX.sym("hdot", self.n_states)
        u, ud = ca.SX.sym("u"), ca.SX.sym("udot")
        z = h[0]
        absu = ca.sqrt(ud ** 2 + self.eps_u ** 2)
        absz = ca.sqrt(z ** 2 + self.eps_z ** 2)
        s = self.c0 + self.k_u * u + z
        w = self.omega
        r = hd[0] - (self.A * ud - self.beta * absu * z - self.gamma * ud * absz)
        if self.rate:
            d, v = h[1], h[2]
            r = ca.vertcat(r, hd[1] - v, self.a2 * w * w * hd[2] + self.a1 * w * v + d - s)
        return ca.Function("actuator_residual", [h, hd, u, ud], [r], ["h", "hdot", "u", "udot"], ["r"])

    def delta_function(self) -> ca.Function:
        """SX ``delta(h, u) -> δ`` [deg]."""
        h, u = ca.SX.sym("h", self.n_states), ca.SX.sym("u")
        d = h[1] if self.rate else self.c0 + self.k_u * u + h[0]
        return ca.Function("actuator_delta", [h, u], [d], ["h", "u"], ["delta"])

    # -- numpy periodic response ------------------------------------------------------------
    def hysteresis_state(self, u, periods: int = 4) -> np.ndarray:
        """Periodic Bouc–Wen z on the samples of one period (rows: loops), by exact exponential
        steps in u (rate independent, smoothing ignored), repeated until periodic."""
        u = np.atleast_2d(np.asarray(u, float))
        z = np.zeros(u.shape[0])
        out = np.empty_like(u)
        n = u.shape[1]
        for _ in range(periods):
            for k in range(n):
                du = u[:, (k + 1) % n] - u[:, k]
                z = _exp_step(z, du, self.A, self.beta, self.gamma)
                out[:, (k + 1) % n] = z
        return out

    def periodic_output(self, u) -> np.ndarray:
        """δ samples for one period of input samples (rows: loops)."""
        u = np.atleast_2d(np.asarray(u, float))
        s = self.c0 + self.k_u * u + self.hysteresis_state(u)
        n = u.shape[1]
        k = np.fft.rfftfreq(n, 1.0 / n)
        jw = 1j * k * self.omega
        H = 1.0 / (1 + self.a1 * jw + self.a2 * jw ** 2)
        return np.fft.irfft(np.fft.rfft(s, axis=1) * H, n, axis=1)

    def states(self, u) -> np.ndarray:
        """Periodic h = [z, δ, δ'] (n_states, n) on one period of samples of one input."""
        from .dynamic import spectral_derivative

        u = np.asarray(u, float).ravel()
        z = self.hysteresis_state(u)[0]
        d = self.periodic_output(u)[0]
        return np.vstack([z, d, spectral_derivative(d, 1)])[: self.n_states]


def _exp_step(z, du, A, beta, gamma):
    """Exact step of dz/du = A − (β sgn(du) + γ sgn(z)) z over du (sign of z frozen in the step;
    if z changes sign inside the step the step is split at z = 0)."""
    z = np.array(z, float)
    s = np.sign(du)
    adu = np.abs(du)

    def seg(z0, length, sz):
        kap = beta + gamma * sz * s  # dz/d|u| = A s − kap z  (d|u| = |du|)
        rate0 = A * s
        with np.errstate(divide="ignore", invalid="ignore"):
            zin = np.where(np.abs(kap) > 1e-14, rate0 / kap, 0.0)
            e = np.exp(-kap * length)
            zn = np.where(np.abs(kap) > 1e-14, zin + (z0 - zin) * e, z0 + rate0 * length)
        return zn

    sz = np.where(z != 0, np.sign(z), s)
    zn = seg(z, adu, sz)
    crossed = np.sign(zn) * sz < 0
    if np.any(crossed):
        # length to reach z = 0 on the first segment: z(l) = zin + (z0 - zin) e^{-kap l} = 0
        kap = beta + gamma * sz * s
        with np.errstate(divide="ignore", invalid="ignore"):
            zin = A * s / kap
            l0 = np.where(crossed, -np.log(np.clip(zin / (zin - z), 1e-300, None)) / kap, 0.0)
        l0 = np.clip(np.nan_to_num(l0), 0.0, adu)
        zn2 = seg(np.zeros_like(z), adu - l0, -sz)
        zn = np.where(crossed, zn2, zn)
    return zn


def fit_surrogate(exact_loops, omega: float, x0=None, rate: bool = True, **kw) -> tuple[BoucWenSurrogate, dict]:
    """Least-squares surrogate parameters from ``[(u, δ_exact), ...]`` (equal sample counts);
    ``rate=False`` fixes a1 = a2 = 0 (a surrogate of the static model)."""
    U = np.vstack([np.asarray(u, float) for u, _ in exact_loops])
    D = np.vstack([np.asarray(d, float) for _, d in exact_loops])
    stroke = float(D.max() - D.min())
    if x0 is None:
        du = float(U.max() - U.min())
        x0 = [0.5 * stroke / du, 1.0 * stroke / du, 3.0 / du, 0.5 / du, float(D.mean()) - 0.5 * stroke / du * float(U.mean()), 1e-3, 1e-6]
    x0 = np.asarray(x0, float)[: 7 if rate else 5]
    scale = np.abs(x0) + 1e-12

    def full(q):
        p = q * scale
        return p if rate else np.r_[p, 0.0, 0.0]

    def resid(q):
        m = BoucWenSurrogate.from_vector(full(q), omega, **kw)
        return (m.periodic_output(U) - D).ravel()

    res = least_squares(resid, x0 / scale, x_scale="jac", max_nfev=400)
    model = BoucWenSurrogate.from_vector(full(res.x), omega, **kw)
    return model, {"status": int(res.status), "nfev": int(res.nfev), "success": bool(res.success),
                   "rms_deg": float(np.sqrt(np.mean(res.fun ** 2)))}
