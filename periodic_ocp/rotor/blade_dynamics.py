"""Modal blade equations of motion and force-summation root loads as CasADi expressions.

The elastic flap/lag/torsion blade (Eq. 2.2–2.8) in modal coordinates p (q = Φp, ΦᵀMΦ = I):

    p̈ + (C̄ + Σ_d m_d(ψ) C̄_d) ṗ + (K̄ + Σ_d m_d(ψ) K̄_d) p = Q_A + Q_NL            (Eq. 2.8, 2.14, 2.37)

* ``K̄ = diag(ω²)`` and ``C̄`` carry everything linear that the finite-element model holds at the
  structural pitch θ_s: elastic bending and torsion, centrifugal tension stiffening, lag softening,
  the propeller moment at θ_s, and the devices at their nominal values; ``m_d(ψ)`` are the device
  modulations (the decision variables of the semi-active problem) times the modal unit matrices.
* ``Q_A`` — quasi-steady airloads (:mod:`.airloads`) at the spanwise stations, projected by virtual
  work ``Σ_g w_g [S_wᵀ f_z + S_vᵀ f_y + S_φᵀ m_x]``.
* ``Q_NL`` — the moderate-deflection (Hodges–Dowell, NASA TN D-7818) terms the linear model lacks,
  written from the kinematics of the deformed elastic axis r = (x + u, v, w), with the axial
  foreshortening u = −½ pᵀG p (Ω = 1, rotating frame):

      a = (ü − 2v̇ − (x + u),  v̈ + 2u̇ − v,  ẅ)                     acceleration
      Coriolis:  −2m u̇ on lag (the flap–lag Coriolis coupling) and 2m v̇ on the foreshortening
                 (its radial counterpart), both quadratic in (p, ṗ);
      bending at the instantaneous pitch θ = θ_c(ψ) + θ_tw(x) + φ:  the stiffness
                 B(θ) = [[EIy c² + EIz s², (EIz−EIy)sc], [(EIz−EIy)sc, EIz c² + EIy s²]] on (w″, v″),
                 minus the B(θ_s) already in K̄, and the torsion moment ∂U/∂φ =
                 (EIz − EIy)[sc(w″² − v″²) + (c² − s²) w″v″];
      torsion inertia of the control pitch −I_m θ̈_c and the full propeller moment
                 −m(km2² − km1²) sinθ cosθ less its linear part at θ_s.

  With ``nonlinear=False`` only the terms linear in p remain (bending and propeller moment at
  θ_c + θ_tw, control-pitch inertia).

Root loads (Eq. 2.9–2.10) by force summation over the elastic span of the aerodynamic and inertial
loads f = f_A − m a, about the hub centre, in the rotating blade frame (e_x radial, e_y lead,
e_z up):  F = ∫ f dx,  M = ∫ r × f dx + ∫ q_x e_x dx.  These are the loads one blade applies to
the hub (through its root and its devices together).
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
from .airloads import SectionAero, section_loads
from .modal_basis import ModalBasis

__all__ = ["BladeModel", "BladeState"]


@dataclass
class BladeState:
    """Symbolic kinematics at all stations (each an (ng, 1) SX column)."""

    w: ca.SX
    wp: ca.SX
    wpp: ca.SX
    v: ca.SX
    vp: ca.SX
    vpp: ca.SX
    phi: ca.SX
    wd: ca.SX
    wpd: ca.SX
    vd: ca.SX
    phid: ca.SX
    wdd: ca.SX
    vdd: ca.SX
    phidd: ca.SX
    u: ca.SX
    ud: ca.SX
    udd: ca.SX
    Gp: ca.SX  # (nm, ng): column g = G[g] p


class BladeModel:
    """The equations of one blade for a :class:`ModalBasis` and a :class:`SectionAero`.

    Parameters
    ----------
    basis : ModalBasis
    aero : SectionAero
    modulated : list of str
        Names of the devices whose modulation m_d(ψ) is an input (in this order).
    nonlinear : bool
        Keep the quadratic Hodges–Dowell terms (Coriolis, bending–torsion coupling).
    """

    def __init__(self, basis: ModalBasis, aero: SectionAero, modulated=(), nonlinear: bool = True):
        self.basis = basis
        self.aero = aero
        self.modulated = list(modulated)
        for name in self.modulated:
            if name not in basis.device_unit:
                raise ValueError(f"unknown device {name!r}; have {list(basis.device_unit)}")
        self.nonlinear = nonlinear
        b = basis
        self.nm = b.n_modes
        self.ng = b.x.size
        rows = lambda r: ca.DM(b.S[:, r, :])  # (ng, nm)
        self._Sw, self._Swp, self._Swpp = rows(0), rows(1), rows(2)
        self._Sv, self._Svp, self._Svpp = rows(3), rows(4), rows(5)
        self._Sphi = rows(6)
        self._G = ca.DM(b.G.reshape(self.ng * self.nm, self.nm))
        self._wa = ca.DM(b.w * b.aero)  # aero quadrature weights
        self._w = ca.DM(b.w)
        self._x = ca.DM(b.x)

    # -- kinematics ----------------------------------------------------------------------------
    def state(self, p, pd, pdd) -> BladeState:
        Gp = ca.reshape(ca.mtimes(self._G, p), self.nm, self.ng)
        u = -0.5 * ca.mtimes(p.T, Gp).T
        ud = -ca.mtimes(pd.T, Gp).T
        Gpd = ca.reshape(ca.mtimes(self._G, pd), self.nm, self.ng)
        udd = -(ca.mtimes(pd.T, Gpd) + ca.mtimes(pdd.T, Gp)).T
        return BladeState(
            w=ca.mtimes(self._Sw, p), wp=ca.mtimes(self._Swp, p), wpp=ca.mtimes(self._Swpp, p),
            v=ca.mtimes(self._Sv, p), vp=ca.mtimes(self._Svp, p), vpp=ca.mtimes(self._Svpp, p),
            phi=ca.mtimes(self._Sphi, p), wd=ca.mtimes(self._Sw, pd), wpd=ca.mtimes(self._Swp, pd),
            vd=ca.mtimes(self._Sv, pd), phid=ca.mtimes(self._Sphi, pd), wdd=ca.mtimes(self._Sw, pdd),
            vdd=ca.mtimes(self._Sv, pdd), phidd=ca.mtimes(self._Sphi, pdd), u=u, ud=ud, udd=udd, Gp=Gp)

    # -- the equations -------------------------------------------------------------------------
    def evaluate(self, psi, p, pd, pdd, m, pitch, mu_x, mu_y, inflow, extra=None):
        """Residual of the modal equations and the loads at azimuth ψ.

        Parameters
        ----------
        psi : SX scalar
        p, pd, pdd : SX (nm,) modal displacements, velocities, accelerations
        m : SX (n_modulated,) device modulations m_d(ψ)
        pitch : (θ0, θ1c, θ1s) control pitch at the hub-offset station [rad]
        mu_x, mu_y : in-plane free-stream components in hub axes (x aft, y advancing side)
        inflow : callable ``(x (ng,1) SX, psi) -> λ`` total inflow (positive down) at the stations
        extra : callable, optional
            Loads of attached sections that add no stiffness (trailing-edge flaps, :mod:`.flaps`):
            ``extra(kin) -> dict(Q=(nm,), F=(3,), M=(3,), ...)`` with ``kin`` = psi, p, pd, pdd,
            th_c, th_c_d, th_c_dd, mu_x, mu_y, inflow, nonlinear.  Q is added to the generalized
            forces, F and M (about the hub centre) to the root loads; the whole dict is returned
            as ``out["extra"]``.

        Returns
        -------
        dict with ``residual`` (nm), ``F`` (3: radial, lead, up) and ``M`` (3: about e_x, e_y, e_z)
        at the hub centre, ``tip`` (w, v, φ at x = 1) and, at the stations, the out-of-plane section
        force ``lift`` and the velocities ``UT``, ``UP`` (for the bound circulation of a wake model).
        """
        b, a = self.basis, self.aero
        s = self.state(p, pd, pdd)
        x = self._x
        cpsi, spsi = ca.cos(psi), ca.sin(psi)
        th0, th1c, th1s = pitch
        th_c = th0 + th1c * cpsi + th1s * spsi
        th_c_d = -th1c * spsi + th1s * cpsi
        th_c_dd = -th1c * cpsi - th1s * spsi
        twist = ca.DM(b.twist)
        theta_s = ca.DM(b.theta_s)
        theta = th_c + twist + (s.phi if self.nonlinear else 0)
        theta_lin = th_c + twist
        m0 = ca.DM(b.mass)

        # velocities of the air relative to the deflected section (Appendix D.1)
        UR = mu_x * cpsi + mu_y * spsi + s.v
        UR_d = -mu_x * spsi + mu_y * cpsi + s.vd
        lam = inflow(x, psi)
        UT = x + s.u + mu_x * spsi - mu_y * cpsi + s.vd + s.vp * UR
        UP = lam + s.wd + s.wp * UR
        UP_d = s.wdd + s.wpd * UR + s.wp * UR_d
        fy_s, fz_s, mx_a, fr = section_loads(a, UT, UP, th_c + twist + s.phi, th_c_d + s.phid,
                                             th_c_dd + s.phidd, UP_d, UR)
        fyA, fzA = fy_s, fz_s
        fxA = fr - s.vp * fy_s - s.wp * fz_s

        # generalized airloads
        Q = (ca.mtimes(self._Sw.T, self._wa * fzA) + ca.mtimes(self._Sv.T, self._wa * fyA)
             + ca.mtimes(self._Sphi.T, self._wa * mx_a))

        # bending at the instantaneous pitch, minus what K̄ holds at θ_s
        EIy, EIz = ca.DM(b.EIy), ca.DM(b.EIz)
        dEI = EIz - EIy
        th_b = theta if self.nonlinear else theta_lin
        sb, cb = ca.sin(th_b), ca.cos(th_b)
        s0, c0 = ca.sin(theta_s), ca.cos(theta_s)
        dss = sb**2 - s0**2
        dsc = sb * cb - s0 * c0
        dMw = dEI * (dss * s.wpp + dsc * s.vpp)
        dMv = dEI * (-dss * s.vpp + dsc * s.wpp)
        w = self._w
        Q -= ca.mtimes(ca.DM(b.S[:, 2, :]).T, w * dMw) + ca.mtimes(ca.DM(b.S[:, 5, :]).T, w * dMv)
        # torsion: control-pitch inertia and propeller moment beyond its linear part at θ_s
        Im, dk2 = ca.DM(b.Im), ca.DM(b.dk2)
        if self.nonlinear:  # the exact propeller moment at θ, less the φ cos 2θ_s that K̄ holds
            q_tor = -Im * th_c_dd - dk2 * (0.5 * ca.sin(2 * theta) - s.phi * ca.cos(2 * theta_s))
        else:  # its linearisation in φ about θ_c + θ_tw
            q_tor = -Im * th_c_dd - dk2 * (0.5 * ca.sin(2 * theta_lin)
                                           + s.phi * (ca.cos(2 * theta_lin) - ca.cos(2 * theta_s)))
        Q += ca.mtimes(self._Sphi.T, w * q_tor)
        if self.nonlinear:
            # Coriolis: lag force −2m u̇ and radial force 2m v̇ acting through δu = −(Gp)ᵀδp
            Q += ca.mtimes(self._Sv.T, w * (-2.0 * m0 * s.ud))
            Q -= ca.mtimes(s.Gp, w * (2.0 * m0 * s.vd))
            dUdphi = dEI * (sb * cb * (s.wpp**2 - s.vpp**2) + (cb**2 - sb**2) * s.wpp * s.vpp)
            Q -= ca.mtimes(self._Sphi.T, w * dUdphi)

        ex = None
        if extra is not None:
            ex = extra(dict(psi=psi, p=p, pd=pd, pdd=pdd, th_c=th_c, th_c_d=th_c_d, th_c_dd=th_c_dd,
                            mu_x=mu_x, mu_y=mu_y, inflow=inflow, nonlinear=self.nonlinear))
            Q += ex["Q"]

        # the linear structure and the devices
        res = pdd + ca.mtimes(ca.DM(b.C), pd) + ca.mtimes(ca.DM(b.K), p) - Q
        for i, name in enumerate(self.modulated):
            kind, U = b.device_unit[name]
            res += m[i] * ca.mtimes(ca.DM(U), pd if kind == "damping" else p)

        # force summation (Eq. 2.9–2.10): aerodynamic + inertial loads about the hub centre
        mask = ca.DM(b.aero)
        fx = mask * fxA - m0 * (s.udd - 2.0 * s.vd - (x + s.u))
        fy = mask * fyA - m0 * (s.vdd + 2.0 * s.ud - s.v)
        fz = mask * fzA - m0 * s.wdd
        qx = mask * mx_a - Im * (s.phidd + th_c_dd) - dk2 * 0.5 * ca.sin(2 * theta)
        r = x + s.u
        F = ca.vertcat(ca.dot(w, fx), ca.dot(w, fy), ca.dot(w, fz))
        M = ca.vertcat(ca.dot(w, s.v * fz - s.w * fy + qx), ca.dot(w, s.w * fx - r * fz),
                       ca.dot(w, r * fy - s.v * fx))
        if ex is not None:
            F, M = F + ex["F"], M + ex["M"]
        tip = ca.mtimes(ca.DM(b.tip[[0, 3, 6], :]), p)
        # lift, UT, UP: the blade's own sections (the wake's bound circulation; flap lift is in extra)
        return dict(residual=res, F=F, M=M, tip=tip, extra=ex, lift=fz_s, UT=UT, UP=UP)
