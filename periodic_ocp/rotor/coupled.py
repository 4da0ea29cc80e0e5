"""Coupled vehicle trim and periodic aeroelastic response as ONE collocation NLP (seed §2.1.3).

The seed iterates: response for a guessed trim (finite element in time, Appendix E), hub loads,
Newton update of the trim (Appendix F), repeat.  Here every piece is a constraint of one periodic
boundary-value problem solved by IPOPT:

* modal blade equations (:mod:`.blade_dynamics`) at every collocation point over ψ ∈ [0, 2π],
  periodicity folded into the last continuity equation;
* the six steady hub loads N·a0 of one blade's hub-frame loads (Fig. 2.9), lifted as Fourier
  accumulators, in the vehicle equilibrium (Eq. 2.1, :func:`.vehicle.trim_residuals`);
* the inflow unknowns and their equations (:mod:`.inflow`, thrust C_T from the same steady F_z);
* optional device modulations m_d(ψ) as controls with path bounds (the semi-active problem).

Decision variables: modal states, ``trim`` = (θ0, θ1c, θ1s, α_s, φ_s, T_tr) [rad, rad, rad, rad,
rad, /(m0Ω²R²)], ``inflow`` (the model's unknowns), the control coefficients.  θ0 is the collective
at the hub-offset station (pitch = θ0 + θ1c cos ψ + θ1s sin ψ + θ_tw (x − e)).

With the trim (and inflow) fixed and their equations switched off, the same NLP is the square
"periodic response" problem the T-matrix controller perturbs (:meth:`CoupledRotor.solve_response`).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..core import CollocationGrid, IpoptOptions, Parameter, PeriodicOCP, Solution
from ..core.fourier import FourierProjection
from .airloads import SectionAero
from .blade_dynamics import BladeModel
from .hub_loads import HUB_COMPONENTS, blade_loads_to_hub
from .inflow import InflowModel, free_stream
from .initial_trim import rigid_trim
from .modal_basis import modal_basis
from .rotor_data import RotorData
from .vehicle import tail_rotor_collective, trim_residuals

__all__ = ["CoupledRotor", "TRIM_NAMES", "ROOT_LOADS", "RotorResult"]

TRIM_NAMES = ("theta0", "theta1c", "theta1s", "alpha_s", "phi_s", "T_tr")
#: rotating root loads at the root station (hub offset), blade frame: radial, lead, vertical force;
#: moments about e_x (torsion), e_y (lead axis; flap-up moment negative), e_z (lag)
ROOT_LOADS = ("Sr", "Sx", "Sz", "Mphi", "Mbeta", "Mzeta")
_DEG = np.pi / 180
TRIM_LOWER = np.array([-10 * _DEG, -20 * _DEG, -20 * _DEG, -20 * _DEG, -20 * _DEG, -0.05])
TRIM_UPPER = np.array([30 * _DEG, 20 * _DEG, 20 * _DEG, 20 * _DEG, 20 * _DEG, 0.05])


@dataclass
class RotorResult:
    """A converged coupled solution with its loads (numpy; nondimensional unless stated)."""

    solution: Solution
    trim: dict
    inflow: np.ndarray
    hub_steady: np.ndarray        # (6,) Fx … Mz on the airframe
    hub_np: np.ndarray            # (6, 2) N/rev cos, sin
    root_harmonics: np.ndarray    # (6, 2K+1) rotating root loads at the root station
    tip_harmonics: np.ndarray     # (3, 2K+1) w, v, φ at the tip
    wall_time_s: float
    extra: dict = field(default_factory=dict)

    @property
    def Fz0(self) -> float:
        return float(self.hub_steady[2])

    @property
    def Mz0(self) -> float:
        """Steady shaft torque Q = −Mz (> 0 in powered flight)."""
        return float(-self.hub_steady[5])

    def hub_np_amplitude(self) -> np.ndarray:
        return np.hypot(self.hub_np[:, 0], self.hub_np[:, 1])

    def hub_np_percent(self) -> dict:
        a = self.hub_np_amplitude()
        return {k: float(100 * a[i] / (self.Fz0 if i < 3 else self.Mz0)) for i, k in enumerate(HUB_COMPONENTS)}


def _response_options(opts: IpoptOptions) -> IpoptOptions:
    from dataclasses import replace

    return replace(opts, extra={**opts.extra, "hessian_approximation": "limited-memory"})


class CoupledRotor:
    """The coupled trim/response problem of an N-bladed rotor in steady level flight.

    Parameters
    ----------
    fem, devices : the blade (:mod:`.fem`) and its devices (:mod:`.devices`)
    rotor : RotorData (Table H.1)
    aero : SectionAero
    inflow : InflowModel
    mu : advance ratio V/(ΩR)
    mode_set : e.g. "2F/2L/2T" or "4F/4L/2T"
    grid : CollocationGrid over ψ ∈ [0, 2π]
    controls : list of HarmonicControl/FreeControl named after modulated devices
    nonlinear : keep the quadratic Hodges–Dowell terms
    n_gauss : spanwise Gauss points per element
    harmonics_report : highest rotating harmonic reported for root loads and tip response
    psi_offset : azimuth of the solved blade at rotor azimuth ψ = 0 (2πm/N solves blade m instead of
        the reference blade; the hub loads must not change — a test of the single-blade analysis)
    objective : the declared objective (e.g. :class:`~.objective.VibrationObjective`), or None (a
        pure trim / periodic-response problem)
    """

    def __init__(self, fem, devices, rotor: RotorData, aero: SectionAero, inflow: InflowModel, mu: float, *,
                 mode_set: str = "2F/2L/2T", grid: CollocationGrid | None = None, controls=(),
                 nonlinear: bool = True, n_gauss: int = 4, harmonics_report: int = 5,
                 options: IpoptOptions | None = None, psi_offset: float = 0.0, objective=None):
        if not 0.0 <= mu < 0.5:
            raise ValueError(f"advance ratio must be in [0, 0.5), got {mu}")
        self.fem, self.devices, self.rotor, self.aero, self.inflow, self.mu = fem, list(devices), rotor, aero, inflow, float(mu)
        self.grid = grid or CollocationGrid(36, 3, "legendre")
        self.controls = list(controls)
        self.objective = objective
        self.N = rotor.n_blades
        self.K = max(harmonics_report, self.N + 1)
        self.options = options or IpoptOptions(expand=False)
        # square response solves (zero objective): the Lagrangian Hessian is Σλ∇²g with λ → 0, so a
        # quasi-Newton Hessian keeps IPOPT's Newton steps on the constraints and skips its cost
        self.response_options = _response_options(self.options)
        self.psi_offset = float(psi_offset)
        if self.psi_offset and self.controls:
            raise ValueError("psi_offset is for the uncontrolled rotor (controls are given in the reference blade's azimuth)")
        t0 = time.perf_counter()
        self.basis = modal_basis(fem, self.devices, mode_set, n_gauss=n_gauss, root_cutout=aero.root_cutout)
        self.model = BladeModel(self.basis, aero, [c.name for c in self.controls], nonlinear)
        self._build()
        self.setup_time_s = time.perf_counter() - t0

    # -- extension points (attached sections with their own inputs/states, e.g. trailing-edge flaps)
    def _extra_states(self) -> int:
        """Periodic states beyond the 2·nm modal ones (appended to x)."""
        return 0

    def _extra_params(self) -> list:
        """Global decision variables beyond trim and inflow (appended to p)."""
        return []

    def _extra_output_names(self) -> list:
        return []

    def _extra_loads(self, t, x_extra, xd_extra, p_extra):
        """``(loads callable for BladeModel.evaluate or None, finish)`` where
        ``finish(out) -> (extra residual rows, extra outputs)`` reads ``out["extra"]``."""
        return None, lambda out: (ca.SX(0, 1), ca.SX(0, 1))

    # -- the NLP -------------------------------------------------------------------------------
    def _functions(self):
        nm, nu = self.basis.n_modes, len(self.controls)
        nz = self.inflow.n_states
        ne = self._extra_states()
        npe = sum(q.size for q in self._extra_params())
        t = ca.SX.sym("psi")
        x, xd = ca.SX.sym("x", 2 * nm + ne), ca.SX.sym("xd", 2 * nm + ne)
        u = ca.SX.sym("u", nu)
        p = ca.SX.sym("p", 6 + nz + npe)
        th0, th1c, th1s, alpha_s = p[0], p[1], p[2], p[3]
        z = p[6:6 + nz]
        mu_x, _ = free_stream(self.mu, alpha_s)
        inflow = lambda xs, psi: self.inflow.local_inflow(z, xs, psi, self.mu, alpha_s)  # noqa: E731
        psi_b = t + self.psi_offset  # azimuth of the solved blade
        extra, finish = self._extra_loads(psi_b, x[2 * nm:], xd[2 * nm:], p[6 + nz:])
        out = self.model.evaluate(psi_b, x[:nm], x[nm:2 * nm], xd[nm:2 * nm], u, (th0, th1c, th1s), mu_x, 0.0,
                                  inflow, extra=extra)
        res_extra, y_extra = finish(out)
        res = ca.vertcat(xd[:nm] - x[nm:2 * nm], out["residual"], res_extra)
        F, M = out["F"], out["M"]
        Fh, Mh = blade_loads_to_hub(F, M, psi_b)
        e = self.basis.hub_offset
        M_root = ca.vertcat(M[0], M[1] + e * F[2], M[2] - e * F[1])
        y = ca.vertcat(Fh, Mh, F, M_root, out["tip"], y_extra)
        R = ca.Function("rotor_residual", [t, x, xd, u, p], [res])
        Y = ca.Function("rotor_outputs", [t, x, xd, u, p], [y])
        return R, Y

    def _build(self):
        R, Y = self._functions()
        self.residual, self.outputs = R, Y
        nm = self.basis.n_modes
        names = [f"hub_{c}" for c in HUB_COMPONENTS] + [f"root_{c}" for c in ROOT_LOADS] + ["tip_w", "tip_v", "tip_phi"]
        names += self._extra_output_names()
        ocp = PeriodicOCP(self.grid, 2 * nm + self._extra_states(), R, controls=self.controls,
                          params=[Parameter("trim", 6, TRIM_LOWER, TRIM_UPPER, 0.0),
                                  Parameter("inflow", self.inflow.n_states, -0.5, 0.5, 0.0)]
                          + self._extra_params(),
                          outputs=Y, output_names=names, name="coupled_rotor")
        ocp.add_harmonics("hub", [0, self.N], outputs=names[:6])
        N, rotor, mu = self.N, self.rotor, self.mu

        def trim_eq(s):
            c = s.coef["hub"]
            steady = N * c[:, 0]
            th = s.p["trim"]
            return trim_residuals(steady[:3], steady[3:], th[3], th[4], th[5], mu, rotor)

        field = getattr(self.inflow, "data_size", 0)  # an inflow given as NLP data (a wake's field)
        if field:
            ocp.add_data("inflow_field", field, self.inflow.data)

        def inflow_eq(s):
            C_T = N * s.coef["hub"][2, 0] * rotor.ct_per_force
            kw = {"data": s.q["inflow_field"]} if field else {}
            return ca.vertcat(*self.inflow.residuals(s.p["inflow"], C_T, mu, s.p["trim"][3], **kw))

        ocp.add_constraint("trim", trim_eq, 0.0, 0.0)
        ocp.add_constraint("inflow", inflow_eq, 0.0, 0.0)
        if self.objective is not None:
            self.objective.declare(ocp, [c.name for c in self.controls])
        self.ocp = ocp

    @property
    def free_wake(self) -> bool:
        """The inflow is a free-wake field (:func:`.wake.coupling.free_wake_inflow`)."""
        return getattr(self.inflow, "settings", None) is not None

    @property
    def wake_coupling(self) -> dict:
        """The free-wake outer iteration's options (``[inflow.free_wake]``: tol, max_outer, …)."""
        return dict(getattr(self.inflow, "coupling", {}))

    def set_inflow_field(self, z) -> None:
        """Give an :class:`.inflow.InflowField` model its new field (NLP data: no rebuild)."""
        if not getattr(self.inflow, "data_size", 0):
            raise ValueError(f"the {self.inflow.name!r} inflow has no field to set")
        self.inflow.data = np.asarray(z, float).ravel().copy()
        self.ocp.set_data("inflow_field", self.inflow.data)

    def section_circulation(self, sol: Solution, psi) -> np.ndarray:
        """Bound circulation Γ/(ΩR²) = L/(ρU) (Kutta–Joukowski) at the aerodynamic stations
        ``self.basis.x`` and blade azimuths ``psi``, shape (n_stations, len(psi)); zero off the
        aerodynamic span.  With L = m0Ω²R f_z, ρcR/m0 = γ/(3a): Γ = f_z · c/(2k U), k = γ/(6a)."""
        if not hasattr(self, "_circulation"):
            nm, nu = self.basis.n_modes, len(self.controls)
            t = ca.SX.sym("psi")
            x, xd, u = ca.SX.sym("x", 2 * nm), ca.SX.sym("xd", 2 * nm), ca.SX.sym("u", nu)
            p = ca.SX.sym("p", 6 + self.inflow.n_states)
            z, alpha_s = p[6:], p[3]
            mu_x, _ = free_stream(self.mu, alpha_s)
            out = self.model.evaluate(t, x[:nm], x[nm:], xd[nm:], u, (p[0], p[1], p[2]), mu_x, 0.0,
                                      lambda xs, ps: self.inflow.local_inflow(z, xs, ps, self.mu, alpha_s))
            U = ca.sqrt(out["UT"] ** 2 + out["UP"] ** 2 + 1e-8)
            gam = ca.DM(self.basis.aero.astype(float)) * out["lift"] * self.aero.chord / (2 * self.aero.k * U)
            self._circulation = ca.Function("circulation", [t, x, xd, u, p], [gam])
        psi = np.atleast_1d(np.asarray(psi, float))
        t = psi - self.psi_offset
        nm, nz = self.basis.n_modes, self.inflow.n_states
        # the blade's own states and parameters (a subclass may append its own, e.g. the flaps')
        X, XD, U = sol.x(t)[:2 * nm], sol.xdot(t)[:2 * nm], sol.u(t)
        P = sol.p[:6 + nz]
        out = np.empty((self.basis.x.size, psi.size))
        for i in range(psi.size):
            out[:, i] = np.asarray(self._circulation(t[i], X[:, i], XD[:, i], U[:, i] if U.size else [], P)).ravel()
        return out

    # -- initial guess ---------------------------------------------------------------------------
    def initial_trim(self) -> tuple[np.ndarray, np.ndarray, dict]:
        """Rigid-blade trim (:func:`.initial_trim.rigid_trim`) at the first flap frequency."""
        nu_beta = float(self.basis.frequencies[self.basis.modes.indices("flap")[0]])
        twist = float(self.fem.props.twist)
        rt = rigid_trim(self.mu, self.rotor, nu_beta=nu_beta, twist=twist)
        trim = np.array([rt.theta0 + twist * self.basis.hub_offset, rt.theta1c, rt.theta1s, rt.alpha_s,
                         rt.phi_s, rt.T_tr])
        z = self.inflow.initial_guess(rt.C_T, self.mu, rt.alpha_s)
        return trim, z, rt.as_dict()

    # -- solving ---------------------------------------------------------------------------------
    def solve_trim(self, *, initial: Solution | None = None, fix_controls: dict | None = None,
                   options: IpoptOptions | None = None, objective_weight: float = 0.0,
                   fix_params: dict | None = None, disable: tuple = (), data: dict | None = None) -> RotorResult:
        """Trimmed periodic response: a feasibility solve unless ``objective_weight`` > 0 asks for the
        optimum of the declared objective (the caller says which; it is never inferred).

        Without ``initial``: rigid-blade trim, then the periodic response at that trim (square NLP),
        then the coupled problem warm-started from it.  ``fix_params``/``disable``/``data``: the
        extension parameters held fixed (e.g. flap inputs), constraint groups switched off and
        objective data, passed to every solve.
        """
        t0 = time.perf_counter()
        opts = options or self.options
        info = {}
        if initial is None:
            trim, z, rigid = self.initial_trim()
            info["rigid_trim"] = rigid
            resp = self.ocp.solve(fix_params={"trim": trim, "inflow": z, **(fix_params or {})},
                                  disable=("trim", "inflow") + tuple(disable),
                                  fix_controls=fix_controls or {c.name: np.zeros(c.n_params) for c in self.controls},
                                  options=_response_options(opts), objective_weight=0.0, data=data)
            info["response_iterations"] = resp.stats.iterations
            initial = resp
        sol = self.ocp.solve(initial=initial, fix_controls=fix_controls, options=opts,
                             objective_weight=objective_weight, fix_params=fix_params, disable=tuple(disable),
                             data=data)
        info["coupled_iterations"] = sol.stats.iterations
        return self.result(sol, time.perf_counter() - t0, info)

    def solve_response(self, trim, inflow=None, *, fix_controls: dict | None = None, initial: Solution | None = None,
                       retrim_inflow: bool = True, options: IpoptOptions | None = None,
                       fix_params: dict | None = None, disable: tuple = ()) -> RotorResult:
        """Periodic response with the trim fixed (the square problem of the T-matrix controller).

        ``retrim_inflow``: keep the inflow equations (mean inflow follows the thrust) — else the inflow
        unknowns are fixed too (``inflow`` must then be given).
        """
        t0 = time.perf_counter()
        fix = {"trim": np.asarray(trim, float), **(fix_params or {})}
        disable = ["trim", *disable]
        if not retrim_inflow:
            if inflow is None:
                raise ValueError("inflow must be given when it is not re-solved")
            fix["inflow"] = np.asarray(inflow, float)
            disable.append("inflow")
        sol = self.ocp.solve(initial=initial, fix_params=fix, disable=tuple(disable), fix_controls=fix_controls,
                             options=_response_options(options or self.options), objective_weight=0.0)
        return self.result(sol, time.perf_counter() - t0, {})

    # -- post-processing -------------------------------------------------------------------------
    def result(self, sol: Solution, wall: float, info: dict) -> RotorResult:
        N, K = self.N, self.K
        c = sol.coef["hub"]
        steady = N * c[:, 0]
        hub_np = N * c[:, 1:3]
        H = list(range(K + 1))
        proj = FourierProjection(self.grid, H)
        Y = sol.y(self.grid.t_nodes)
        coef = proj.of_nodes(Y)
        th = sol.params["trim"]
        trim = dict(zip(TRIM_NAMES, th.tolist()))
        trim.update({f"{k}_deg": float(np.degrees(v)) for k, v in zip(TRIM_NAMES[:5], th[:5])})
        x75 = 0.75
        trim["theta75_deg"] = float(np.degrees(th[0] + self.fem.props.twist * (x75 - self.basis.hub_offset)))
        try:
            trim["theta_tr_deg"] = float(np.degrees(tail_rotor_collective(th[5], self.mu, self.rotor)))
        except Exception:  # reporting only
            trim["theta_tr_deg"] = float("nan")
        info = dict(info, iterations=sol.stats.iterations, status=sol.stats.status)
        return RotorResult(solution=sol, trim=trim, inflow=sol.params["inflow"], hub_steady=steady, hub_np=hub_np,
                           root_harmonics=coef[6:12], tip_harmonics=coef[12:15], wall_time_s=wall, extra=info)

    def sample(self, sol: Solution, n: int = 360) -> dict:
        """Root loads, hub-frame loads and tip response over one revolution (uniform ψ)."""
        psi = 2 * np.pi * np.arange(n) / n
        Y = sol.y(psi)
        return dict(psi=psi, hub=Y[:6], root=Y[6:12], tip=Y[12:15])
