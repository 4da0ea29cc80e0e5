"""Trailing-edge flaps as blade sections: geometry, aerodynamic and inertial loads, hinge moment, power.

Flap paper (seeds/001…), Sec. III.A: the flaps are part of the blade, hinged at their leading edge,
rigid except about the hinge, not aerodynamically balanced, and add aerodynamic and inertial loads
but no stiffness.  Each flap spans ``span`` (6 % R, Sec. VI) centred at a continuous station x: its
loads are integrated by Gauss–Legendre points on [x − span/2, x + span/2] with the modal shapes
interpolated there (:func:`periodic_ocp.rotor.fem.shape_matrices`), so they move smoothly with x
(no mesh node is needed at a flap edge).

Section geometry (c the blade chord, pitch axis = elastic axis at c/4 as in :mod:`.airloads`):
hinge (1 − E)c aft of the leading edge, i.e. ``d_h = (¾ − E)c`` aft of the pitch axis; the flap's
centre of gravity ``x_g E c`` aft of the hinge (Table 1 prints X_g^f = 0.20 with no unit; we read it
as a fraction of the flap chord: as a fraction of the blade chord it would put the cg on the flap's
trailing edge, impossible for a flap of positive thickness).

Loads per unit span (nondimensional: m0Ω²R, m0Ω²R²; k = ½ρcR/m0, U the local air speed, ()' = d/dψ):

* aerodynamics (:mod:`.flap_aero`, scaled by ``aero_scale``; 0 switches the flap's air loads off):
  lift L = k[2π f_PG w_c U² + cl_nc(b U δ', b² δ'')] normal to the chord; moment about c/4
  m = k c [cm(U²δ, bUδ', b²δ'')]; hinge moment h_A = k c [ch_w f_PG U² w_c + ch_nc(U²δ, bUδ', b²δ'')]
  with w_c = w0 δ + w1 b δ'/U (quasi-steady) or the indicial-lag output (unsteady, 2 states per flap
  evaluated at the flap centre; assumption: one lag for the whole 6 % span).
* inertia of the flap mass m_f (``mass_ratio`` m_f/m0) at the cg, linearised: vertical position
  z_cg = w − d_cg θ − x_g E c δ (θ = θ_c + θ_tw + φ), so f_z = −m_f z̈_cg, its moment about the pitch
  axis m_x = m_f d_cg z̈_cg, in-plane centrifugal/inertial f_y = −m_f(v̈ − v), radial centrifugal
  f_x = m_f x (root loads only: the flap's tension stiffening of the modes is neglected, assumption);
  hinge moment h_I = m_f r z̈_h − I_h δ'' − I_h(θ + δ) with r = x_g E c, z_h = w − d_h θ and
  I_h = m_f (r² + (E c)²/12) (assumption: a uniform-plate radius of gyration about the cg; the paper
  gives no flap inertia); the last term is the propeller (centrifugal) moment of the flap.

Hinge moment M_h = ∫ (h_A + h_I) dx over the flap (m0Ω²R³, positive trailing edge down).  Flap power
(Eq. 6) P_f = −(1/2π)∫ M_h δ' dψ and (Eq. 7) P_t = N_b Σ_f (1/2π)∫ max(−M_h δ', 0) dψ, in
m0Ω³R³ (= W per unit; note: power is moment × Ω, so m0Ω²R³·Ω — DESIGN.md's "m0Ω³R⁴" is a typo).  In
the NLP the max is ½(s + √(s² + ε²)) (:func:`smooth_positive`); reports use the exact Eq. 7 on a
dense grid (:func:`exact_power`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .fem import shape_matrices
from .flap_aero import IndicialLag, quasi_steady

__all__ = ["FlapSection", "Flap", "FlapSet", "FlapError", "SpanwiseShapes", "smooth_positive", "exact_power"]


class FlapError(ValueError):
    """Bad flap data; ``field`` names the offending key."""

    def __init__(self, field: str, message: str):
        super().__init__(f"{field}: {message}")
        self.field = field
        self.message = message


@dataclass(frozen=True)
class FlapSection:
    """Chordwise data of a flap (Table 1 of the flap paper unless marked).

    chord_ratio : c_f/c = 0.20 (Table 1)
    mass_ratio : m_f/m0 = 0.10 (Table 1)
    cg_aft_hinge : X_g^f = 0.20, read as a fraction of c_f (Table 1; see the module docstring)
    span : 0.06 (Sec. VI: each flap spans 6 % of the blade)
    aero_scale : multiplies every flap air load (1; 0 removes them — the flapless-rotor check)
    unsteady : indicial (Hariharan–Leishman type) lag of the circulatory loads instead of C(k) = 1
    n_gauss : quadrature points over the flap span (assumption: 4, exact for the cubic modal shapes
        within one element)
    """

    chord_ratio: float = 0.20
    mass_ratio: float = 0.10
    cg_aft_hinge: float = 0.20
    span: float = 0.06
    aero_scale: float = 1.0
    unsteady: bool = False
    n_gauss: int = 4

    def __post_init__(self):
        if not 0.0 < self.chord_ratio < 1.0:
            raise FlapError("chord_ratio", f"cf/c must be in (0, 1), got {self.chord_ratio}")
        if not self.mass_ratio >= 0.0:
            raise FlapError("mass_ratio", f"must be >= 0, got {self.mass_ratio}")
        if not 0.0 <= self.cg_aft_hinge <= 1.0:
            raise FlapError("cg_aft_hinge", f"must be in [0, 1] (fraction of the flap chord), got {self.cg_aft_hinge}")
        if not 0.0 < self.span < 0.5:
            raise FlapError("span", f"must be in (0, 0.5), got {self.span}")
        if not self.aero_scale >= 0.0:
            raise FlapError("aero_scale", f"must be >= 0, got {self.aero_scale}")


@dataclass(frozen=True)
class Flap:
    """One flap: name, centre station x (/R) and section."""

    name: str
    station: float
    section: FlapSection = FlapSection()

    @property
    def inner(self) -> float:
        return self.station - 0.5 * self.section.span

    @property
    def outer(self) -> float:
        return self.station + 0.5 * self.section.span


def smooth_positive(s, eps: float):
    """½(s + √(s² + ε²)), a smooth max(s, 0) (error ≤ ε/2, at s = 0)."""
    sqrt = ca.sqrt if isinstance(s, (ca.SX, ca.MX)) else np.sqrt
    return 0.5 * (s + sqrt(s * s + eps * eps))


def exact_power(Mh: np.ndarray, ddelta: np.ndarray) -> tuple[float, float]:
    """(P_f of Eq. 6, the positive part of Eq. 7) of one flap from uniform samples over one period."""
    s = -np.asarray(Mh) * np.asarray(ddelta)
    return float(np.mean(s)), float(np.mean(np.maximum(s, 0.0)))


class SpanwiseShapes:
    """The modal shapes along the span as one smooth function of x: a Chebyshev least-squares fit of
    every row of ``shape_matrices(props, x) @ Phi`` over [a, b] (beyond the paper: flap stations as NLP
    variables).  The FE shapes are piecewise Hermite/quadratic, so a station switch between elements is
    only C¹/C⁰; the fit is C^∞, so a flap load integrated on Gauss points that move with x enters the
    blade equations with true first and second derivatives.  ``fit_error``: the largest |fit − FE|
    per row over a dense check grid, relative to the row's largest |value| (rows w, w′, v, v′, φ are
    the ones the flap loads use).  Numpy (``numeric``) and CasADi (``__call__``) evaluation."""

    ROWS_USED = (0, 1, 3, 4, 6)

    def __init__(self, props, Phi, a: float, b: float, degree: int = 14, n_fit: int = 601):
        if not props.nodes[0] <= a < b <= props.nodes[-1]:
            raise FlapError("station_bounds", f"span range [{a:.3f}, {b:.3f}] outside the blade "
                                              f"[{props.nodes[0]:.3f}, {props.nodes[-1]:.3f}]")
        self.a, self.b, self.degree = float(a), float(b), int(degree)
        self.nm = Phi.shape[1]
        x = 0.5 * (a + b) + 0.5 * (b - a) * np.cos(np.pi * (np.arange(n_fit) + 0.5) / n_fit)  # Chebyshev nodes
        S = (shape_matrices(props, x) @ Phi).reshape(n_fit, -1)
        self.coef = np.polynomial.chebyshev.chebfit(self._t(x), S, self.degree)   # (degree+1, 8·nm)
        xc = np.linspace(a, b, 997)
        Sc = shape_matrices(props, xc) @ Phi
        err = np.abs(self.numeric(xc) - Sc).max(axis=(0, 2)) / np.maximum(np.abs(Sc).max(axis=(0, 2)), 1e-300)
        self.fit_error = {i: float(err[i]) for i in self.ROWS_USED}
        self.twist_rate = float(props.twist)
        self.x_root = float(props.nodes[0])

    def _t(self, x):
        return (2.0 * x - (self.a + self.b)) / (self.b - self.a)

    def numeric(self, x) -> np.ndarray:
        """(n, 8, nm) shapes at stations x (numpy)."""
        x = np.atleast_1d(np.asarray(x, float))
        return np.polynomial.chebyshev.chebval(self._t(x), self.coef).T.reshape(x.size, 8, self.nm)

    def __call__(self, x):
        """Rows of the shapes at the SX column ``x`` (n): a list of 8 SX matrices (n × nm)."""
        t = self._t(x)
        T = [ca.SX.ones(x.size1()), t]
        for _ in range(2, self.degree + 1):
            T.append(2 * t * T[-1] - T[-2])
        M = ca.mtimes(ca.horzcat(*T[: self.degree + 1]), ca.DM(self.coef))   # (n, 8·nm)
        return [M[:, i * self.nm:(i + 1) * self.nm] for i in range(8)]

    def twist(self, x):
        """θ(x) − θ(root) of the linear twist (:meth:`BladeProperties.theta`)."""
        return self.twist_rate * (x - self.x_root)


class FlapSet:
    """The flaps of one blade on a blade model: their quadrature, shapes and CasADi loads.

    Parameters
    ----------
    flaps : list of Flap (names distinct, inside the aerodynamic span, not overlapping)
    props : BladeProperties (station range and pitch of the blade)
    Phi : (ndof, nm) modal shapes of the reduced basis
    chord, k, tip_mach, mach_cap, root_cutout : blade section data (:class:`~.airloads.SectionAero`)
    station_range : (a, b) the flaps' Gauss points may reach when the stations are NLP variables:
        the shapes are then :class:`SpanwiseShapes` over [a, b] and :meth:`loads` takes ``stations``
    """

    def __init__(self, flaps, props, Phi, *, chord: float, k: float, tip_mach: float, mach_cap: float = 0.9,
                 compressibility: bool = True, root_cutout: float = 0.0, station_range=None):
        self.flaps = list(flaps)
        self._validate(root_cutout)
        self.shapes = None if station_range is None else SpanwiseShapes(props, Phi, *station_range)
        self.chord, self.k, self.tip_mach, self.mach_cap = chord, k, tip_mach, mach_cap
        self.compressibility = compressibility
        self.lag = IndicialLag()
        self.quad = []
        for f in self.flaps:
            g, w = np.polynomial.legendre.leggauss(f.section.n_gauss)
            x = f.station + 0.5 * f.section.span * g
            S = shape_matrices(props, np.concatenate([x, [f.station]])) @ Phi  # (n+1, 8, nm)
            tw = np.asarray(props.theta(np.concatenate([x, [f.station]])), float) - float(props.theta(props.nodes[0]))
            self.quad.append(dict(x=x, w=0.5 * f.section.span * w, S=S[:-1], S_mid=S[-1], twist=tw[:-1],
                                  twist_mid=float(tw[-1]), coef=quasi_steady(f.section.chord_ratio)))

    def _validate(self, root_cutout: float):
        names = [f.name for f in self.flaps]
        if len(set(names)) != len(names):
            raise FlapError("flaps", f"flap names must be distinct: {names}")
        ordered = sorted(self.flaps, key=lambda f: f.station)
        for f in ordered:
            if f.inner < max(root_cutout, 0.0) or f.outer > 1.0:
                raise FlapError(f"flaps.{f.name}.station",
                                f"flap [{f.inner:.3f}, {f.outer:.3f}] R must lie within the aerodynamic span "
                                f"[{root_cutout:.3f}, 1]")
        for a, b in zip(ordered[:-1], ordered[1:]):
            if b.inner < a.outer - 1e-12:
                raise FlapError(f"flaps.{b.name}.station", f"flap {b.name} overlaps flap {a.name}")

    @property
    def n_flaps(self) -> int:
        return len(self.flaps)

    @property
    def n_states(self) -> int:
        """Aerodynamic lag states (2 per unsteady flap)."""
        return sum(self.lag.n_states for f in self.flaps if f.section.unsteady)

    def _pg(self, U2):
        if not self.compressibility:
            return 1.0
        M2 = self.tip_mach**2 * U2
        cap2 = self.mach_cap**2
        M2 = 0.5 * (M2 + cap2 - ca.sqrt((M2 - cap2) ** 2 + 1e-4))
        return 1.0 / ca.sqrt(1.0 - M2)

    def _symbolic_quad(self, f, q, x):
        """The quadrature of flap ``f`` centred at the SX station ``x`` (smooth in x)."""
        g, w = np.polynomial.legendre.leggauss(f.section.n_gauss)
        xg = x + 0.5 * f.section.span * ca.DM(g)
        sh = self.shapes
        return dict(q, x=xg, S=sh(xg), S_mid=sh(ca.vertcat(x)), twist=sh.twist(xg), twist_mid=sh.twist(x))

    def loads(self, kin: dict, deltas, lag_x, lag_xd, stations=None):
        """Generalized forces, root loads, lag residuals and per-flap hinge moments.

        ``stations``: the flap centres as an SX vector (needs ``station_range``); default the flaps'
        fixed stations with the FE shapes.

        ``kin``: psi, p, pd, pdd (modal), th_c, th_c_d, th_c_dd (control pitch), mu_x, mu_y, inflow
        (callable (x column, ψ) → λ), nonlinear.  ``deltas``: per flap (δ, δ', δ'') [rad, per ψ].
        ``lag_x``/``lag_xd``: the lag states and their ψ-derivatives (n_states).
        Returns dict Q (nm), F (3), M (3) about the hub centre, ``lag_res`` (n_states), ``Mh`` (n_flaps),
        ``gamma`` (n_flaps·n_gauss): the bound circulation Γ/(ΩR²) = ½ U c ΔC_l of the flap's circulatory
        lift at its Gauss points ``gamma_x`` (flap-major) — the flap's part of a wake's bound circulation.
        """
        psi, p, pd, pdd = kin["psi"], kin["p"], kin["pd"], kin["pdd"]
        cpsi, spsi = ca.cos(psi), ca.sin(psi)
        mu_x, mu_y = kin["mu_x"], kin["mu_y"]
        c, k = self.chord, self.k
        b = 0.5 * c
        nm = p.size1()
        Q = ca.SX.zeros(nm)
        F = ca.SX.zeros(3)
        M = ca.SX.zeros(3)
        lag_res, Mh, gam, gam_x = [], [], [], []
        il = 0
        for jf, (f, q, (d, dd, ddd)) in enumerate(zip(self.flaps, self.quad, deltas)):
            if stations is not None:
                if self.shapes is None:
                    raise ValueError("FlapSet.loads: symbolic stations need station_range")
                q = self._symbolic_quad(f, q, stations[jf])
            sec, co = f.section, q["coef"]
            E = sec.chord_ratio
            d_h = (0.75 - E) * c
            r = sec.cg_aft_hinge * E * c
            d_cg = d_h + r
            mf = sec.mass_ratio
            I_h = mf * (r * r + (E * c) ** 2 / 12.0)

            def kinematics(S, x, twist):
                Srow = _rows(S)
                rows = lambda i: ca.mtimes(Srow(i), p)  # noqa: E731
                Sd = lambda i, v: ca.mtimes(Srow(i), v)  # noqa: E731
                v_, wp, vp, phi = rows(3), rows(1), rows(4), rows(6)
                wd, vd, phid = Sd(0, pd), Sd(3, pd), Sd(6, pd)
                wdd, vdd, phidd = Sd(0, pdd), Sd(3, pdd), Sd(6, pdd)
                xs = _col(x)
                UR = mu_x * cpsi + mu_y * spsi + v_
                lam = kin["inflow"](xs, psi)
                UT = xs + mu_x * spsi - mu_y * cpsi + vd + vp * UR
                UP = lam + wd + wp * UR
                theta = kin["th_c"] + _col(twist) + (phi if kin["nonlinear"] else 0)
                return dict(UT=UT, UP=UP, U2=UT**2 + UP**2, theta=theta, v=v_, vdd=vdd, wdd=wdd,
                            thdd=kin["th_c_dd"] + phidd, w=rows(0))

            kq = kinematics(q["S"], q["x"], q["twist"])
            U2 = kq["U2"]
            U = ca.sqrt(U2 + 1e-12)
            pg = self._pg(U2)
            # circulatory input × U² (quasi-steady form, no 1/U)
            wqsU2 = co.w[0] * U2 * d + co.w[1] * b * U * dd
            if sec.unsteady:
                km = kinematics(q["S_mid"], [f.station] if stations is None else stations[jf],
                                [q["twist_mid"]] if stations is None else q["twist_mid"])
                Um = ca.sqrt(km["U2"] + 1e-12)
                wqs_m = co.w[0] * d + co.w[1] * b * dd / Um
                x1, x2 = lag_x[il], lag_x[il + 1]
                r1, r2 = self.lag.derivative(x1, x2, wqs_m, Um / b)
                lag_res += [lag_xd[il] - r1, lag_xd[il + 1] - r2]
                il += 2
                wcU2 = (1.0 - self.lag.A1 - self.lag.A2) * wqsU2 + (x1 + x2) * U2
            else:
                wcU2 = wqsU2
            s = sec.aero_scale
            L = s * k * (2 * math.pi * pg * wcU2 + co.cl_nc[1] * b * U * dd + co.cl_nc[2] * b * b * ddd)
            # bound circulation of the circulatory lift (Kutta–Joukowski Γ = L_c/(ρU) = ½ U c ΔC_l,c)
            gam.append(s * math.pi * c * pg * wcU2 / U)
            gam_x.append(_col(q["x"]))
            m_a = s * k * c * (co.cm[0] * U2 * d + co.cm[1] * b * U * dd + co.cm[2] * b * b * ddd)
            h_a = s * k * c * (co.ch_w * pg * wcU2 + co.ch_nc[0] * U2 * d + co.ch_nc[1] * b * U * dd
                               + co.ch_nc[2] * b * b * ddd)
            th = kq["theta"]
            zdd_cg = kq["wdd"] - d_cg * kq["thdd"] - r * ddd
            zdd_h = kq["wdd"] - d_h * kq["thdd"]
            fz = L * ca.cos(th) - mf * zdd_cg
            fy = -L * ca.sin(th) - mf * (kq["vdd"] - kq["v"])
            mx = m_a + mf * d_cg * zdd_cg
            fx = mf * _col(q["x"])
            h_i = mf * r * zdd_h - I_h * ddd - I_h * (th + d)
            wq = ca.DM(q["w"])
            Srow = _rows(q["S"])
            Q += (ca.mtimes(Srow(0).T, wq * fz) + ca.mtimes(Srow(3).T, wq * fy)
                  + ca.mtimes(Srow(6).T, wq * mx))
            xs = _col(q["x"])
            F += ca.vertcat(ca.dot(wq, fx), ca.dot(wq, fy), ca.dot(wq, fz))
            M += ca.vertcat(ca.dot(wq, kq["v"] * fz - kq["w"] * fy + mx), ca.dot(wq, kq["w"] * fx - xs * fz),
                            ca.dot(wq, xs * fy - kq["v"] * fx))
            Mh.append(ca.dot(wq, h_a + h_i))
        return dict(Q=Q, F=F, M=M, lag_res=ca.vertcat(*lag_res) if lag_res else ca.SX(0, 1),
                    Mh=ca.vertcat(*Mh), gamma=ca.vertcat(*gam), gamma_x=ca.vertcat(*gam_x))


def _rows(S):
    """Row i of the shapes as a CasADi matrix (points × modes): numpy (n, 8, nm), (8, nm) or a list of SX."""
    if isinstance(S, list):
        return lambda i: S[i]
    return lambda i: ca.DM(S[:, i, :]) if S.ndim == 3 else ca.DM(S[i, :]).T


def _col(v):
    """A column of stations/values: SX as is, numbers as DM."""
    return v if isinstance(v, (ca.SX, ca.MX)) else ca.DM(v)
