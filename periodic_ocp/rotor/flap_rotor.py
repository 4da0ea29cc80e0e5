"""The hingeless rotor with active trailing-edge flaps: baseline, evaluation, plant, T-matrix, OCP.

Flap paper (seeds/001…), Sec. III–IV.  :class:`FlapRotor` is a :class:`~.coupled.CoupledRotor` whose
blade carries the flaps of :mod:`.flaps`; each flap's deflection δ_j(ψ) comes from an actuator
(:mod:`.flap_actuation`, default the identity on δ's 2–5/rev harmonics, zero mean as the paper's DC
bias gives, Eq. 8).  The actuator inputs of all flaps are ONE global NLP parameter ``flap``
(n_flaps × actuator.n_params, flap-major), so the trim, the periodic response and the flap inputs
are solved together (the paper: "the vehicle trim is solved while including the flap inputs").

Vibration measure (Eq. 9–11): Z = the 12 N/rev cos/sin hub loads Fx, Fy, Fz (m0Ω²R²), Mx, My, Mz
(m0Ω²R³) of the trimmed rotor; Jv = ZᵀZ; the objective J = (1 − Σβ_j) ZᵀZ + Σ_j β_j u_jᵀu_j is
declared with the problem (:class:`~.objective.FlapVibrationObjective`, ``CoupledRotor(objective=...)``).

* :meth:`FlapRotor.tmatrix` — the paper's controller: ``control.tmatrix.tmatrix_control`` on the
  plant :meth:`FlapRotor.z` (T₀ by 16 perturbations about zero input: 17 response solves; the Eq. 13
  optimum; Eq. 12 iterated with the same T₀; scaled down to the deflection limit when exceeded).
* :meth:`FlapRotor.solve_ocp` — trim + response + flap inputs in one IPOPT problem minimising the
  same J with |δ_j(ψ)| ≤ δ_max everywhere (Bernstein-tightened samples; none with
  ``delta_limit_deg=None``, the paper's unconstrained Eq. 9) and optionally the flap
  power (Eq. 7, smoothed) ≤ a budget.
* :meth:`FlapRotor.verify` — re-solve with the inputs fixed from a cold start, Newton shooting by
  scipy time marching, δ limit on a dense grid.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..core import Parameter
from ..core.fourier import harmonics_from_samples
from .coupled import CoupledRotor, RotorResult
from .flap_actuation import LinearFlapActuator
from .flaps import FlapSet, exact_power, smooth_positive
from .objective import FlapVibrationObjective

__all__ = ["FlapRotor", "FlapResult", "FLAP_OUTPUTS"]


def _station_bounds(bounds, flaps):
    """``station_bounds``: None, or one (lower, upper) per flap containing its station -> (n, 2) array."""
    if bounds is None:
        return None
    b = np.asarray(bounds, float)
    if b.shape != (len(flaps), 2) or np.any(b[:, 0] > b[:, 1]):
        raise ValueError(f"station_bounds: one (lower, upper) per flap ({len(flaps)}) needed, got {bounds}")
    for f, (lo, hi) in zip(flaps, b):
        if not lo - 1e-12 <= f.station <= hi + 1e-12:
            raise ValueError(f"station_bounds: flap {f.name} at {f.station} outside [{lo}, {hi}]")
    return b

#: per-flap outputs appended to the rotor outputs: δ [rad], δ' [rad per ψ], hinge moment M_h
#: (m0Ω²R³), actuator power −M_h δ' and its smoothed positive part (m0Ω³R³)
FLAP_OUTPUTS = ("delta", "delta_rate", "Mh", "power", "power_pos")


@dataclass
class FlapResult:
    """A trimmed flap-rotor solution with its vibration and flap data (nondimensional unless stated)."""

    rotor: RotorResult
    inputs: np.ndarray            # (n_flaps * n_params,) actuator inputs
    Z: np.ndarray                 # (12,) N/rev cos/sin hub loads (Eq. 10 order: Fx c, Fx s, Fy c …)
    Jv: float
    flap_power: dict              # P_t exact (Eq. 7) and per flap P_f (Eq. 6), nondim and W
    delta_peak_deg: list
    wall_time_s: float
    response_solves: int = 1
    info: dict = field(default_factory=dict)


class FlapRotor(CoupledRotor):
    """A :class:`CoupledRotor` with trailing-edge flaps and their inputs.

    Parameters (beyond :class:`CoupledRotor`'s; ``controls`` and ``psi_offset`` are not allowed)
    ----------
    flaps : list of :class:`~.flaps.Flap`
    actuator : the flap-input model (:mod:`.flap_actuation`), the same for every flap
    delta_limit_deg : |δ_j(ψ)| limit of the OCP and of the T-matrix scaling (default 4°, issue 8);
        None: no deflection bound — the paper's unconstrained controller of Eq. 9 (the flap motion is
        held back by β alone; the peaks are a reported check, :attr:`FlapResult.delta_peak_deg`)
    beta : β_j of Eq. 9 per flap (Σβ < 1).  The paper gives none (Sec. IV); with δ in rad and Z in
        m0Ω²R²/m0Ω²R³ we choose 1e-6 (assumption): the 16 inputs outnumber the 12 outputs, so some
        β > 0 is needed for Eq. 13 to have a unique answer, and 1e-6 costs about 1 % of the baseline
        Jv for inputs of 1°; :meth:`beta_sensitivity` shows the effect of 1e-8 … 1e-4
    power_smoothing : ε of the smooth max ½(s + √(s² + ε²)) in Eq. 7 [m0Ω³R³] (assumption: 1e-9,
        0.05 W on the flap-paper rotor, where −M_h δ' of a 1–4° flap peaks at 1–10 W: smaller ε made
        the budget-constrained OCP stall on the near-kinks; the NLP's P_t exceeds the exact one by at
        most N_b·N_f·ε/2, and :meth:`solve_ocp` re-checks the budget with the exact Eq. 7)
    """

    def __init__(self, fem, devices, rotor, aero, inflow, mu, *, flaps, actuator=None,
                 delta_limit_deg: float | None = 4.0,
                 beta=1e-6, power_smoothing: float = 1e-9, station_bounds=None, **kw):
        if kw.get("controls"):
            raise ValueError("FlapRotor: the flap inputs are its controls; no other controls")
        self.flap_list = list(flaps)
        self.actuator = actuator or LinearFlapActuator()
        if not self.flap_list:
            raise ValueError("flaps: at least one flap is needed")
        if delta_limit_deg is not None and not 0.0 < delta_limit_deg <= 30.0:
            raise ValueError(f"delta_limit_deg must be in (0, 30] or None, got {delta_limit_deg}")
        #: |δ| bound [rad] of the OCP and the T-matrix scaling; None: unbounded (Eq. 9 as the paper)
        self.delta_limit = None if delta_limit_deg is None else math.radians(delta_limit_deg)
        b = np.asarray(beta, float).ravel()
        self.beta = np.full(len(self.flap_list), b.item()) if b.size == 1 else b
        if self.beta.size != len(self.flap_list) or np.any(self.beta < 0) or self.beta.sum() >= 1.0:
            raise ValueError(f"beta: one value >= 0 per flap with sum < 1, got {list(b)}")
        self.power_smoothing = float(power_smoothing)
        self.station_bounds = _station_bounds(station_bounds, self.flap_list)
        self._flapset = None
        self._baseline = None
        self._gamma_fn = None
        self._baseline_field = self._baseline_wake = None
        #: free-wake summaries (the baseline's coupling), see :meth:`baseline`; ``log``: progress callable
        self.wake_info: dict = {}
        self.log = None
        # the objective is declared with the problem (Eq. 9–11), not added to the NLP afterwards
        kw.setdefault("objective", FlapVibrationObjective(tuple(self.beta), self.actuator.n_params, rotor.n_blades,
                                                          input_mask=getattr(self.actuator, "penalty_mask", None)))
        super().__init__(fem, devices, rotor, aero, inflow, mu, **kw)
        self._declare_flap_problem()

    # -- sizes -----------------------------------------------------------------------------------
    @property
    def n_flaps(self) -> int:
        return len(self.flap_list)

    @property
    def n_inputs(self) -> int:
        return self.n_flaps * self.actuator.n_params

    def _n_lag(self) -> int:
        return sum(2 for f in self.flap_list if f.section.unsteady)

    # -- CoupledRotor extension points -------------------------------------------------------
    def _extra_states(self) -> int:
        return self._n_lag() + self.n_flaps * self.actuator.n_states

    def _extra_params(self) -> list:
        lb, ub = self.actuator.input_bounds()
        out = [Parameter("flap", self.n_inputs, np.tile(lb, self.n_flaps), np.tile(ub, self.n_flaps), 0.0, input=True)]
        if self.station_bounds is not None:   # the flap centres as NLP variables inside their move limits
            sb = self.station_bounds
            out.append(Parameter("flap_station", self.n_flaps, sb[:, 0], sb[:, 1], self.stations, input=True))
        return out

    @property
    def stations(self) -> np.ndarray:
        return np.array([f.station for f in self.flap_list])

    def _station_range(self):
        if self.station_bounds is None:
            return None
        h = 0.5 * max(f.section.span for f in self.flap_list)
        return float(self.station_bounds[:, 0].min() - h), float(self.station_bounds[:, 1].max() + h)

    def _extra_output_names(self) -> list:
        return [f"flap_{f.name}_{o}" for f in self.flap_list for o in FLAP_OUTPUTS]

    @property
    def flapset(self) -> FlapSet:
        if self._flapset is None:
            a = self.aero
            self._flapset = FlapSet(self.flap_list, self.fem.props, self.basis.modes.shapes, chord=a.chord, k=a.k,
                                    tip_mach=a.tip_mach, mach_cap=a.mach_cap, compressibility=a.compressibility,
                                    root_cutout=a.root_cutout, station_range=self._station_range())
        return self._flapset

    def _extra_loads(self, t, xe, xde, pe):
        if self.psi_offset:
            raise ValueError("FlapRotor: psi_offset must be 0 (inputs are in the reference blade's azimuth)")
        nl, act = self._n_lag(), self.actuator
        npar, nst = act.n_params, act.n_states
        deltas, act_res = [], []
        for j in range(self.n_flaps):
            xa = xe[nl + j * nst: nl + (j + 1) * nst]
            xda = xde[nl + j * nst: nl + (j + 1) * nst]
            d, dd, ddd, r = act.deflection(t, pe[j * npar:(j + 1) * npar], xa, xda)
            deltas.append((d, dd, ddd))
            act_res.append(r)
        fs = self.flapset
        xs = None if self.station_bounds is None else pe[self.n_inputs:self.n_inputs + self.n_flaps]

        def loads(kin):
            return fs.loads(kin, deltas, xe[:nl], xde[:nl], stations=xs)

        eps = self.power_smoothing

        def finish(out):
            ex = out["extra"]
            ys = []
            for j, (d, dd, _) in enumerate(deltas):
                Mh = ex["Mh"][j]
                pw = -Mh * dd
                ys += [d, dd, Mh, pw, smooth_positive(pw, eps)]
            return ca.vertcat(ex["lag_res"], *act_res), ca.vertcat(*ys)

        return loads, finish

    # -- the flap problem: limits, power, objective ------------------------------------------
    def _output_rows(self, what: str) -> list[str]:
        return [f"flap_{f.name}_{what}" for f in self.flap_list]

    def _declare_flap_problem(self):
        """The flap limits and the flap-power budget (the objective is :attr:`objective`)."""
        ocp = self.ocp
        nf, npar = self.n_flaps, self.actuator.n_params
        ocp.add_harmonics("flap_power", [0], outputs=self._output_rows("power") + self._output_rows("power_pos"))
        pc = self._limit_constraint()   # None with delta_limit None: no flap_limits group at all
        if pc is not None:
            G, lb, ub = pc

            def lim(s):
                u = s.p["flap"]
                return ca.vertcat(*[ca.mtimes(ca.DM(G), u[j * npar:(j + 1) * npar]) for j in range(nf)])

            ocp.add_constraint("flap_limits", lim, np.tile(lb, nf), np.tile(ub, nf))
        elif self.delta_limit is not None:  # an actuator with states: δ bounded at the collocation points
            idx = [self.ocp.output_names.index(n) for n in self._output_rows("delta")]
            Y = self.outputs
            t, x, xd = ca.SX.sym("t"), ca.SX.sym("x", self.ocp.nx), ca.SX.sym("xd", self.ocp.nx)
            u, p = ca.SX.sym("u", 0), ca.SX.sym("p", self.ocp.np)
            y = Y(t, x, xd, u, p)
            fn = ca.Function("flap_delta", [t, x, xd, u, p], [ca.vertcat(*[y[i] for i in idx])])
            ocp.add_path_constraint("flap_limits", fn, -self.delta_limit, self.delta_limit)
        if getattr(self.actuator, "zero_mean_delta", False):   # Eq. 8: the DC bias makes the mean δ zero
            ocp.add_harmonics("flap_delta_mean", [0], outputs=self._output_rows("delta"))
            ocp.add_constraint("flap_delta_mean", lambda s: s.coef["flap_delta_mean"][:, 0], 0.0, 0.0)
        N = self.N
        # P_t / budget − 1 ≤ 0 (relative, so IPOPT's absolute tolerances act on a number of order 1);
        # 1/budget = 0 switches it off
        ocp.add_data("inv_power_budget", 1, 0.0)
        ocp.add_constraint("flap_power_budget",
                           lambda s: N * ca.sum1(s.coef["flap_power"][nf:, 0]) * s.q["inv_power_budget"][0] - 1.0,
                           -np.inf, 0.0)

    # -- solves ----------------------------------------------------------------------------------
    def _fixed(self, u) -> dict:
        u = np.asarray(u, float).ravel()
        if u.size != self.n_inputs:
            raise ValueError(f"flap inputs: expected {self.n_inputs} values, got {u.size}")
        return {"flap": u} if self.station_bounds is None else {"flap": u, "flap_station": self.stations}

    def baseline(self, warm=None) -> FlapResult:
        """The trimmed rotor with the flaps at δ = 0 (their mass still on the blade); with the free
        wake the converged wake ↔ trim iteration, whose field is kept as the controllers' frozen wake.
        ``warm`` (free wake, first call only): a converged baseline of a neighbouring rotor to start
        the iteration from, with ``field`` (inflow coefficients), ``wake`` (WakeSolution) and
        ``solution`` (the trimmed Solution: the first solve's initial guess) instead of Drees's field."""
        if self._baseline is None:
            t0 = time.perf_counter()
            z = np.zeros(self.n_inputs)
            if self.free_wake:
                from .wake.coupling import couple_free_wake

                fix, off = self._fixed(z), self._limit_groups()

                def solve(init):
                    return self.solve_trim(initial=init, fix_params=fix, disable=off, options=self.response_options)

                start = {}
                if warm is not None:
                    self.set_inflow_field(warm.field)
                    start = dict(initial=solve(warm.solution), initial_wake=warm.wake)
                c = couple_free_wake(self, solve, log=self.log, **start, **self.wake_coupling)
                res = c.result
                self._baseline_field, self._baseline_wake = self.inflow.data.copy(), c.wake
                self.wake_info["baseline"] = c.summary()
            else:
                res = self.solve_trim(fix_params=self._fixed(z), disable=self._limit_groups())
            self._baseline = self.flap_result(res, z, time.perf_counter() - t0)
        return self._baseline

    # -- free-wake inflow (rotor.flap_wake; free_wake, wake_coupling: CoupledRotor's) ----------
    def freeze_baseline_wake(self) -> None:
        """Put the baseline's converged wake field back into the NLP (free wake only)."""
        if self.free_wake:
            self.baseline()
            self.set_inflow_field(self._baseline_field)

    def extra_circulation(self, sol, edges, psi) -> np.ndarray:
        """The coupling's hook: the flaps' bound circulation on the wake panels between ``edges``
        (:func:`.flap_wake.flap_panel_circulation`), added to the blade sections' Γ."""
        from .flap_wake import flap_panel_circulation

        return flap_panel_circulation(self, sol, edges, psi)

    def _limit_groups(self) -> tuple:
        return ("flap_power_budget",) + (("flap_delta_mean",) if getattr(self.actuator, "zero_mean_delta", False)
                                         else ()) + (("flap_limits",) if self._limit_constraint() is not None else ())

    def _limit_constraint(self):
        """The actuator's linear |δ| ≤ δ_max constraint (G, lb, ub), or None (no bound, or a stateful actuator)."""
        if self.delta_limit is None:
            return None
        return self.actuator.limit_constraint(self.grid, -self.delta_limit, self.delta_limit)

    def evaluate(self, u, initial=None) -> FlapResult:
        """Trimmed periodic response with the flap inputs ``u`` fixed (the paper's one aeroelastic call)."""
        t0 = time.perf_counter()
        b = self.baseline()
        self.freeze_baseline_wake()   # free wake: the controllers' plant is the baseline's frozen wake
        res = self.solve_trim(initial=initial or b.rotor.solution, fix_params=self._fixed(u),
                              disable=self._limit_groups(), options=self.response_options)
        return self.flap_result(res, u, time.perf_counter() - t0)

    def z(self, u) -> np.ndarray:
        """The plant of the T-matrix controller: u ↦ Z (12 N/rev cos/sin hub loads, Eq. 10)."""
        return self.evaluate(u).Z

    def J(self, Z, u) -> float:
        """Eq. 9 with W_Z of Eq. 11."""
        return self.objective.value(Z, u)

    # -- post-processing -------------------------------------------------------------------------
    def flap_result(self, res: RotorResult, u, wall: float, solves: int = 1, **info) -> FlapResult:
        Z = res.hub_np.ravel().copy()  # (6, 2) → Fx c, Fx s, Fy c, …
        psi = 2 * np.pi * np.arange(4096) / 4096
        Y = res.solution.y(psi)
        names = self.ocp.output_names
        per, total_pos = [], 0.0
        unit_W = self.power_unit_W
        peaks = []
        for f in self.flap_list:
            Mh = Y[names.index(f"flap_{f.name}_Mh")]
            dd = Y[names.index(f"flap_{f.name}_delta_rate")]
            d = Y[names.index(f"flap_{f.name}_delta")]
            Pf, Ppos = exact_power(Mh, dd)
            total_pos += Ppos
            peaks.append(float(np.degrees(np.max(np.abs(d)))))
            per.append(dict(flap=f.name, P_f=Pf, P_f_W=Pf * unit_W, P_pos=Ppos, P_pos_W=Ppos * unit_W,
                            Mh_amplitude=float(0.5 * (Mh.max() - Mh.min()))))
        Pt = self.N * total_pos
        smooth = float(self.N * np.sum(res.solution.coef["flap_power"][self.n_flaps:, 0]))
        power = dict(P_t=Pt, P_t_W=Pt * unit_W, P_t_smooth=smooth, P_t_smooth_W=smooth * unit_W,
                     units="m0 Omega^3 R^3 (= W per unit: %.4g)" % unit_W, flaps=per)
        return FlapResult(res, np.asarray(u, float).ravel().copy(), Z, float(Z @ Z), power, peaks, wall, solves,
                          dict(info, status=res.extra.get("status"), iterations=res.extra.get("iterations")))

    @property
    def power_unit_W(self) -> float:
        """m0Ω³R³ in W (from the ft/slug data: 1 ft·lb/s = 1.35582 W)."""
        r = self.rotor
        return r.m0_slug_ft * r.omega_rad_s**3 * r.radius_ft**3 * 1.3558179483314004

    def delta_harmonics(self, u) -> list[dict]:
        """Per flap {harmonic: [cos, sin]} in degrees (linear actuator: the inputs themselves)."""
        u = np.asarray(u, float).ravel()
        npar = self.actuator.n_params
        out = []
        for j, f in enumerate(self.flap_list):
            c = np.degrees(u[j * npar:(j + 1) * npar])
            out.append({str(n): [float(c[2 * i]), float(c[2 * i + 1])] for i, n in enumerate(self.actuator.harmonics)})
        return out

    def peak_violation(self, u, n_dense: int = 20000) -> float:
        """Largest excess of |δ_j(ψ)| over the limit on a dense grid [rad] (0 if none or unbounded)."""
        if self.delta_limit is None:
            return 0.0
        psi = 2 * np.pi * np.arange(n_dense) / n_dense
        u = np.asarray(u, float).ravel()
        npar = self.actuator.n_params
        worst = 0.0
        for j in range(self.n_flaps):
            d = self.actuator.delta_samples(u[j * npar:(j + 1) * npar], psi)
            worst = max(worst, float(np.max(np.abs(d)) - self.delta_limit))
        return max(worst, 0.0)

    def record(self, r: FlapResult, method: str, verification: dict | None = None) -> dict:
        """The case record of the flap_control study (issue 8's summary.json keys)."""
        from .hub_loads import HUB_COMPONENTS

        amp = r.rotor.hub_np_amplitude()
        b = self.baseline()
        return dict(
            method=method, Jv=r.Jv, Jv_baseline=b.Jv, Jv_ratio=r.Jv / b.Jv, J=self.J(r.Z, r.inputs),
            hub_4p={k: float(amp[i]) for i, k in enumerate(HUB_COMPONENTS)},
            hub_4p_baseline={k: float(a) for k, a in zip(HUB_COMPONENTS, b.rotor.hub_np_amplitude())},
            hub_4p_percent=r.rotor.hub_np_percent(), Z=r.Z.tolist(),
            flap_power=r.flap_power,
            flaps=[dict(name=f.name, station=f.station, delta_harmonics=h, delta_peak_deg=pk)
                   for f, h, pk in zip(self.flap_list, self.delta_harmonics(r.inputs), r.delta_peak_deg)],
            trim={k: v for k, v in r.rotor.trim.items() if k.endswith("_deg")},
            status=r.info.get("status"), iterations=r.info.get("iterations"), wall_time_s=r.wall_time_s,
            response_solves=r.response_solves, verification=verification,
            units=dict(Z="m0 Omega^2 R^2 (forces), m0 Omega^2 R^3 (moments)", delta="deg",
                       flap_power="m0 Omega^3 R^3 and W"))

    # -- the paper's controller (Eq. 9–13) ---------------------------------------------------
    def tmatrix(self, *, delta: float = math.radians(0.5), iterations: int = 3, scale: bool = True) -> FlapResult:
        """The paper's controller through :func:`~periodic_ocp.control.tmatrix.tmatrix_control` on the
        plant :meth:`z`: T₀ about zero input by 16 perturbations (17 response solves), the Eq. 13
        optimum, Eq. 12 iterated ``iterations`` times with the same T₀ (``relinearise=False``; each
        step one response solve), scaled down to the limit when the peak exceeds it."""
        from ..control.tmatrix import tmatrix_control

        t0 = time.perf_counter()
        b = self.baseline()
        cache = {}

        def z_of(u):   # one response solve per distinct input
            return self._cached(cache, u).Z

        W = self.objective
        peak, limit = self._tmatrix_peak() if scale else (None, None)
        tm = tmatrix_control(z_of, np.zeros(self.n_inputs), delta, W.w_z * np.eye(12), np.diag(W.input_weights),
                             peak=peak, limit=limit, iterations=max(1, iterations), relinearise=False)
        # Eq. 12's iterates and their responses (the last one solved here if the scaling changed it)
        history = [dict(Jv=float(r.Z @ r.Z), J=self.J(r.Z, u)) for u in tm.history for r in [self._cached(cache, u)]]
        u = tm.u
        res = self._cached(cache, u)
        return self.flap_result(res.rotor, u, time.perf_counter() - t0, solves=len(cache), method="tmatrix",
                                T=tm.T, z0=tm.z0, scale=tm.scale, history=history, Jv_baseline=b.Jv,
                                message=tm.message)

    def _cached(self, cache: dict, u) -> FlapResult:
        key = tuple(np.round(u, 15))
        if key not in cache:
            cache[key] = self.evaluate(u)
        return cache[key]

    def _tmatrix_peak(self):
        """(peak(u), limit) of the T-matrix scaling: max_ψ |δ_j(ψ)| over the flaps and δ_max."""
        from ..control.tmatrix import grid_peak

        if self.delta_limit is None:   # unbounded: no scaling (the paper's Eq. 13 input as it is)
            return None, None
        return grid_peak(list(self.actuator.harmonics), n_inputs=self.n_flaps), self.delta_limit * (1 - 1e-6)

    def beta_sensitivity(self, T, z0, betas) -> list[dict]:
        """Linear-model (Eq. 12) Jv and input norm of the Eq. 13 optimum for equal β_j = β."""
        from ..control.tmatrix import optimal_input

        out = []
        npar = self.actuator.n_params
        for bval in betas:
            W1 = (1.0 - self.n_flaps * bval) * np.eye(12)
            u = optimal_input(T, z0, W1, bval * np.eye(self.n_flaps * npar))
            z = z0 + T @ u
            out.append(dict(beta=float(bval), Jv_linear=float(z @ z), u_norm_deg=float(np.degrees(np.linalg.norm(u))),
                            delta_peak_deg=float(np.degrees(max(
                                np.max(np.abs(self.actuator.delta_samples(u[j * npar:(j + 1) * npar],
                                                                          np.linspace(0, 2 * np.pi, 2048))))
                                for j in range(self.n_flaps))))))
        return out

    # -- the joint OCP ------------------------------------------------------------------------
    def solve_ocp(self, seed=None, *, power_budget: float | None = None, options=None, stations=None,
                  initial=None) -> FlapResult:
        """Trim, response and flap inputs in one IPOPT problem (objective J of Eq. 9, |δ| ≤ δ_max,
        optionally P_t (smoothed Eq. 7, m0Ω³R³) ≤ ``power_budget``), warm-started from the response
        to ``seed`` (e.g. the T-matrix answer, scaled into the limits) or the baseline.  With
        ``station_bounds``: the flap centres are free inside them unless ``stations`` fixes them;
        ``initial`` (a previous solution, e.g. an ε-neighbour's) overrides the warm start."""
        t0 = time.perf_counter()
        b = self.baseline()
        init = b.rotor.solution
        solves = 0
        if seed is not None and initial is None:
            init = self.evaluate(np.asarray(seed, float) * 0.999).rotor.solution
            solves = 1
        if initial is not None:
            init = initial
        fix = None
        if stations is not None:
            if self.station_bounds is None:
                raise ValueError("solve_ocp: stations need station_bounds")
            fix = {"flap_station": np.asarray(stations, float).ravel()}
        opts = options or self.options
        if "mu_strategy" not in opts.extra:
            from dataclasses import replace

            opts = replace(opts, extra={**opts.extra, "mu_strategy": "adaptive"})
        cap = None if power_budget is None else float(power_budget)
        if cap is not None and not cap > 0:
            raise ValueError(f"power_budget must be > 0, got {power_budget}")
        iters, corrections = 0, 0
        while True:
            data = dict(self.objective.data(b.Jv), inv_power_budget=0.0 if cap is None else 1.0 / cap)
            sol = self.ocp.solve(initial=init, options=opts, objective_weight=1.0, data=data, fix_params=fix)
            iters += sol.stats.iterations
            res = self.result(sol, time.perf_counter() - t0, {})
            out = self.flap_result(res, sol.params["flap"].copy(), time.perf_counter() - t0, solves=solves,
                                   method="ocp", objective=sol.objective, Jv_baseline=b.Jv)
            if self.station_bounds is not None:
                out.info["stations"] = [float(v) for v in sol.params["flap_station"]]
            if cap is None:
                break
            # the NLP integrates the smoothed Eq. 7 by collocation quadrature; the exact Eq. 7 on a
            # dense grid decides: tighten the NLP budget by the ratio until it holds (≤ 3 times)
            exact = out.flap_power["P_t"]
            if exact <= power_budget * (1 + 1e-4) or corrections == 3:
                break
            cap *= power_budget / exact * (1 - 1e-4)
            init = sol
            corrections += 1
        out.info.update(iterations=iters, budget_corrections=corrections,
                        power_budget_satisfied=None if power_budget is None
                        else bool(out.flap_power["P_t"] <= power_budget * (1 + 1e-4)))
        return out

    # -- verification ----------------------------------------------------------------------
    def verify(self, r: FlapResult) -> dict:
        """Re-solve with the inputs fixed from a cold start, Newton shooting (scipy time marching)
        of the periodic orbit, and the δ limit on a dense grid.  ``verified``: re-solve within 1 %,
        every shooting hub-load amplitude within 1 % of its baseline amplitude, no limit excess."""
        from ..core.shooting import periodic_orbit

        again = self.solve_trim(fix_params=self._fixed(r.inputs), disable=self._limit_groups())
        a0, a1 = r.rotor.hub_np_amplitude(), again.hub_np_amplitude()
        out = dict(resolve_rel_diff=float(np.max(np.abs(a1 - a0)) / np.max(a0)),
                   max_limit_violation_deg=float(np.degrees(self.peak_violation(r.inputs))))
        sol = r.rotor.solution
        p = sol.p
        try:
            orb = periodic_orbit(self.residual, 2 * np.pi, sol.x([0.0])[:, 0], p=p, n_samples=256, rtol=1e-9,
                                 atol=1e-11)
            n = orb.t.size
            Y = np.array(self.outputs.map(n)(orb.t[None, :], orb.x, orb.xdot, np.zeros((0, n)),
                                             np.tile(p[:, None], n)))
            H = self.N * harmonics_from_samples(Y[:6], [self.N])
            shoot = np.hypot(H[:, 0], H[:, 1])
            Zs = H.ravel()
            ab = self.baseline().rotor.hub_np_amplitude()
            out.update(shooting_rel_diff=float(np.max(np.abs(shoot - a0)) / np.max(a0)),
                       shooting_diff_of_baseline=float(np.max(np.abs(shoot - a0) / ab)),
                       shooting_Jv=float(Zs @ Zs), shooting_Jv_over_baseline=float(Zs @ Zs / self.baseline().Jv),
                       floquet_max_abs=float(np.max(np.abs(orb.floquet_multipliers))),
                       shooting_newton_iterations=orb.newton_iterations)
        except RuntimeError as exc:
            out["shooting_error"] = str(exc)
        # a reduced answer's own amplitudes are small: the shooting check is on the scale of the
        # baseline loads (each component within 1 % of its baseline amplitude)
        out["verified"] = bool(out["resolve_rel_diff"] < 0.01 and out.get("shooting_diff_of_baseline", 1.0) < 0.01
                               and out["max_limit_violation_deg"] <= 1e-6)
        return out

