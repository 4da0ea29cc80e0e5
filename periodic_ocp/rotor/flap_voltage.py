"""The piezo-stack voltage as the flap input (flap paper Sec. II, Eq. 8; issue 9 items 5–6).

Two pieces on top of :mod:`periodic_ocp.actuators` (``build_actuator``):

* :class:`VoltageFlapActuator` — the :mod:`.flap_actuation` interface for the OCP.  Per flap the
  decision variables are the DC bias and the voltage harmonics, coef = [u_st, u_2c, u_2s, …, u_5c,
  u_5s] [V] (Eq. 8: u(ψ) = u_st + Σ_n u_nc cos nψ + u_ns sin nψ); δ comes from the smooth surrogate's
  extra periodic states (Bouc–Wen + lag, ``residual()``/``delta()``), u ∈ [u_min, u_max] is a sampled
  linear path constraint, and ``zero_mean_delta`` asks the rotor for the Eq. 8 condition
  (mean δ = 0) as an NLP constraint that fixes u_st.
* :class:`ExactFlapPlant` — the exact (non-smooth) actuator in the loop: voltage harmonics (2–5/rev,
  V) → Eq. 8 DC bias from the exact model (``bias_for_zero_mean``) → exact periodic δ(ψ) (static or
  dynamic Preisach, ``delta_of_voltage``) → its harmonics 1…K fed to a deflection-input
  :class:`~.flap_rotor.FlapRotor` → Z.  The plant of the T-matrix controller and the re-evaluation
  of every answer.

Assumptions (not in the paper): K = 8 (δ's content above 8/rev is dropped; the rotor grid resolves
8/rev and the dropped rms fraction is reported as ``delta_truncation``); 256 samples per revolution
for the exact model (the identification grid of problems/data/actuator_apa.toml); the voltage path
constraint on 256 uniform samples with a 0.5 V margin (between samples a 5/rev, 85 V harmonic can
exceed its sampled extreme by at most (2π/256)²/8 · 25 · 85 V ≈ 0.16 V).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..core.fourier import harmonic_basis, harmonics_from_samples
from .flap_actuation import LinearFlapActuator
from .objective import FlapVibrationObjective

__all__ = ["VoltageFlapActuator", "ExactFlapPlant", "VoltageStudy", "N_SAMPLES", "DELTA_HARMONICS"]

N_SAMPLES = 256          # exact-model samples per revolution (assumption, module doc)
DELTA_HARMONICS = 8      # δ harmonics 1…K fed to the rotor (assumption, module doc)
VOLTAGE_MARGIN = 0.5     # V, margin of the sampled voltage constraint (module doc)


@dataclass(frozen=True)
class VoltageFlapActuator:
    """δ(ψ) from the voltage u(ψ) through the smooth surrogate of ``act`` (an actuator of
    :func:`periodic_ocp.actuators.build_actuator`); coef = [u_st, (u_nc, u_ns) per harmonic] [V]."""

    act: object
    harmonics: tuple = (2, 3, 4, 5)
    n_limit_samples: int = 256
    zero_mean_delta = True

    @property
    def n_params(self) -> int:
        return 1 + 2 * len(self.harmonics)

    @property
    def penalty_mask(self) -> tuple:
        """β of Eq. 9 on the harmonics only (the bias is fixed by Eq. 8, not a control effort)."""
        return (0.0,) + (1.0,) * (self.n_params - 1)

    @property
    def n_states(self) -> int:
        return int(self.act.n_states)

    def voltage(self, psi, coef):
        """u, u', u'' (CasADi or numpy)."""
        u, du, ddu = coef[0], 0, 0
        for i, n in enumerate(self.harmonics):
            a, b = coef[1 + 2 * i], coef[2 + 2 * i]
            c, s = ca.cos(n * psi), ca.sin(n * psi)
            u += a * c + b * s
            du += n * (-a * s + b * c)
            ddu += -n * n * (a * c + b * s)
        return u, du, ddu

    def deflection(self, psi, coef, x, xd):
        u, du, ddu = self.voltage(psi, coef)
        nh = self.n_states
        h, hd = ca.SX.sym("h", nh), ca.SX.sym("hd", nh)
        us, uds, udds = ca.SX.sym("u"), ca.SX.sym("ud"), ca.SX.sym("udd")
        r = self.act.residual()(h, hd, us, uds)
        d = self.act.delta()(h, us)
        # the surrogate is linear in h' (Bouc–Wen and the lag): h' = f(h, u, u') = −J⁻¹ r(h, 0, u, u')
        if nh:
            J = ca.jacobian(r, hd)
            f = -ca.solve(J, ca.substitute(r, hd, ca.DM.zeros(nh)))
            hdd = ca.jacobian(f, h) @ hd + ca.jacobian(f, us) * uds + ca.jacobian(f, uds) * udds
            dd = ca.jacobian(d, h) @ hd + ca.jacobian(d, us) * uds
            ddd = ca.jacobian(d, h) @ hdd + ca.jacobian(d, us) * udds
        else:
            dd, ddd = ca.jacobian(d, us) * uds, ca.jacobian(d, us) * udds
        F = ca.Function("voltage_flap", [h, hd, us, uds, udds], [d, dd, ddd, r])
        xa = x if nh else ca.SX(0, 1)
        xda = xd if nh else ca.SX(0, 1)
        dg, ddg, dddg, res = F(xa, xda, u, du, ddu)
        k = math.pi / 180.0   # the surrogate's δ is in degrees, the rotor's in rad
        return k * dg, k * ddg, k * dddg, res

    def delta_samples(self, coef, psi):
        raise NotImplementedError("the voltage actuator's δ comes from the solved surrogate states")

    def voltage_samples(self, coef, psi) -> np.ndarray:
        E = harmonic_basis([0, *self.harmonics], psi)
        return E @ np.asarray(coef, float).ravel()

    def limit_constraint(self, grid, lower, upper):
        """u(ψ_k) ∈ [u_min + margin, u_max − margin] on ``n_limit_samples`` uniform samples (the δ
        limits do not apply: the actuator's stroke bounds δ)."""
        psi = 2 * np.pi * np.arange(self.n_limit_samples) / self.n_limit_samples
        G = harmonic_basis([0, *self.harmonics], psi)
        return (G, np.full(len(psi), self.act.u_min + VOLTAGE_MARGIN),
                np.full(len(psi), self.act.u_max - VOLTAGE_MARGIN))

    def input_bounds(self):
        lo, hi = self.act.u_min, self.act.u_max
        half = 0.5 * (hi - lo)
        return (np.array([lo] + [-half] * (self.n_params - 1)), np.array([hi] + [half] * (self.n_params - 1)))


@dataclass
class ExactFlapPlant:
    """Voltage harmonics → exact actuator → deflection-input rotor (see the module doc).

    ``rotor``: a :class:`~.flap_rotor.FlapRotor` with ``LinearFlapActuator(range(1, K + 1))``;
    ``act``: the exact actuator; ``harmonics``: the voltage harmonics (2–5/rev)."""

    rotor: object
    act: object
    harmonics: tuple = (2, 3, 4, 5)
    n_samples: int = N_SAMPLES
    solves: int = 0
    _cache: dict = field(default_factory=dict)

    def __post_init__(self):
        if not isinstance(self.rotor.actuator, LinearFlapActuator):
            raise ValueError("ExactFlapPlant: the rotor's input must be the deflection (LinearFlapActuator)")
        self.psi = 2 * np.pi * np.arange(self.n_samples) / self.n_samples
        self.E = harmonic_basis(list(self.harmonics), self.psi)

    @property
    def n_flaps(self) -> int:
        return self.rotor.n_flaps

    @property
    def n_inputs(self) -> int:
        return self.n_flaps * 2 * len(self.harmonics)

    def _split(self, u):
        u = np.asarray(u, float).ravel()
        if u.size != self.n_inputs:
            raise ValueError(f"voltage harmonics: expected {self.n_inputs} values, got {u.size}")
        m = 2 * len(self.harmonics)
        return [u[j * m:(j + 1) * m] for j in range(self.n_flaps)]

    def actuation(self, u) -> list[dict]:
        """Per flap: the Eq. 8 bias, the voltage and the exact δ(ψ) samples [deg] and its harmonics."""
        out = []
        kd = list(self.rotor.actuator.harmonics)
        for c in self._split(u):
            uh = self.E @ c
            bias = self.act.bias_for_zero_mean(uh, self.psi)
            v = bias + uh
            d = self.act.delta_of_voltage(v, self.psi)
            H = harmonics_from_samples(d, kd)
            resid = d - harmonic_basis(kd, self.psi) @ H
            out.append(dict(steady_V=float(bias), u=v, delta_deg=d, delta_coef_deg=H,
                            truncation=float(np.sqrt(np.mean(resid ** 2)) / max(np.sqrt(np.mean(d ** 2)), 1e-300))))
        return out

    def evaluate(self, u):
        """The trimmed response (a :class:`~.flap_rotor.FlapResult` of the deflection rotor) and the
        per-flap actuation (cached per input)."""
        key = tuple(np.round(np.asarray(u, float).ravel(), 12))
        if key not in self._cache:
            acts = self.actuation(u)
            coef = np.radians(np.concatenate([a["delta_coef_deg"] for a in acts]))
            self._cache[key] = (self.rotor.evaluate(coef), acts)
            self.solves += 1
        return self._cache[key]

    def z(self, u) -> np.ndarray:
        """The plant of the T-matrix controller: voltage harmonics ↦ Z (12 N/rev cos/sin hub loads)."""
        return self.evaluate(u)[0].Z

    def feasible(self, u) -> bool:
        """An Eq. 8 bias exists for every flap and the voltage stays in [u_min, u_max] on a dense grid."""
        psi = 2 * np.pi * np.arange(20000) / 20000
        E = harmonic_basis(list(self.harmonics), psi)
        try:
            for c in self._split(u):
                b = self.act.bias_for_zero_mean(self.E @ c, self.psi)
                v = b + E @ c
                if v.min() < self.act.u_min or v.max() > self.act.u_max:
                    return False
        except ValueError:
            return False
        return True

    def scale_to_voltage_limits(self, u) -> tuple[np.ndarray, float]:
        """"Scaling down" (Eq. 9.10 of the first seed, as the paper's controller needs limits): the
        largest s ≤ 1 with an Eq. 8 bias inside [u_min, u_max] for s·u (bisection, 40 steps)."""
        u = np.asarray(u, float)
        if self.feasible(u):
            return u.copy(), 1.0
        lo, hi = 0.0, 1.0
        for _ in range(40):
            s = 0.5 * (lo + hi)
            lo, hi = (s, hi) if self.feasible(s * u) else (lo, s)
        return lo * u, lo

    def voltage_report(self, acts, u, flap_names) -> list[dict]:
        """Issue 9's ``voltage`` entries [{flap, steady_V, harmonics, min_V, max_V}] (min/max on a
        dense grid of 20000 points)."""
        psi = 2 * np.pi * np.arange(20000) / 20000
        E = harmonic_basis(list(self.harmonics), psi)
        out = []
        for name, a, c in zip(flap_names, acts, self._split(u)):
            v = a["steady_V"] + E @ c
            out.append(dict(flap=name, steady_V=a["steady_V"], min_V=float(v.min()), max_V=float(v.max()),
                            harmonics={str(n): [float(c[2 * i]), float(c[2 * i + 1])]
                                       for i, n in enumerate(self.harmonics)}))
        return out


class VoltageStudy:
    """One voltage actuator on one flap problem: the exact plant, the paper's T-matrix controller
    through it and the OCP through the surrogate (issue 9 item 5).

    ``cfg``: the validated flap_control configuration (:func:`periodic_ocp.studies.flap.read_problem`)
    with its ``actuator`` table; ``kind``: "linear" | "preisach" | "preisach_dynamic" (``actuator``:
    an actuator object instead of building ``kind`` from the data file).  β of Eq. 9 in
    V⁻² (assumption, not in the paper): β_δ·k², k the linear actuator's gain [rad/V], so that Σβ uᵀu
    weighs a voltage as the deflection controller's β_δ weighs the flap angle it would give without
    hysteresis.  ``baseline``: how the rotor's baseline is solved (``baseline(rotor)``; default
    ``rotor.baseline()``) — with the free wake the placement's warm start from the centre's coupling."""

    def __init__(self, cfg: dict, kind: str, actuator=None, baseline=None):
        from ..actuators import LinearActuator, build_actuator
        from .flap_cases import build_flap_rotor

        a = cfg["actuator"]
        self.cfg, self.kind = cfg, kind
        self.act = actuator if actuator is not None else build_actuator(a["data"], kind)
        lin = self.act if isinstance(self.act, LinearActuator) else build_actuator(a["data"], "linear")
        gain = math.radians(lin.gain)
        self.beta_V = [b * gain ** 2 for b in cfg["control"]["beta"]]
        self.harmonics = tuple(a["harmonics"])
        rotor = build_flap_rotor(cfg, cfg["flaps"], cfg["control"], cfg["mu"], harmonics=range(1, DELTA_HARMONICS + 1))
        self.plant = ExactFlapPlant(rotor, self.act, self.harmonics)
        if baseline is None:
            rotor.baseline()
        else:
            baseline(rotor)
        self._tm = self._ocp = None

    @property
    def n_flaps(self) -> int:
        return self.plant.n_flaps

    @property
    def objective(self) -> FlapVibrationObjective:
        """Eq. 9 on the voltage harmonics (β in V⁻², the bias unpenalised: it is not an input here)."""
        nf = self.n_flaps
        beta = self.beta_V if len(self.beta_V) == nf else self.beta_V * nf
        return FlapVibrationObjective(tuple(beta), 2 * len(self.harmonics), self.plant.rotor.N)

    def _weights(self):
        W = self.objective
        return W.w_z * np.eye(12), np.diag(W.input_weights)

    def J(self, ans: dict) -> float:
        """Eq. 9 of an answer on its exact re-evaluation: (1 − Σβ) Jv + Σ_j β_j u_jᵀu_j (harmonics, V)."""
        return self.objective.value(ans["exact"].Z, ans["harmonics_V"])

    def tmatrix(self) -> dict:
        """T₀ by perturbations of ``perturbation_V`` about zero voltage harmonics (the Eq. 8 bias
        alone) through the exact actuator, Eq. 12 iterated with the same T₀ on the applied (scaled)
        input, the answer scaled into the voltage limits."""
        if self._tm is None:
            from ..control.tmatrix import tmatrix_control

            t0, n0 = time.perf_counter(), self.plant.solves
            W1, W2 = self._weights()
            c = self.cfg["control"]
            tm = tmatrix_control(self.plant.z, np.zeros(self.plant.n_inputs), self.cfg["actuator"]["perturbation_V"],
                                 W1, W2, scale=self.plant.scale_to_voltage_limits, iterations=c["iterations"],
                                 relinearise=False, scale_iterates=True)
            r, acts = self.plant.evaluate(tm.u)
            self._tm = dict(exact=r, actuation=acts, harmonics_V=tm.u, status=tm.message, scale=tm.scale,
                            wall_time_s=time.perf_counter() - t0, response_solves=self.plant.solves - n0,
                            T=tm.T, z0=tm.z0)
        return self._tm

    def ocp(self) -> dict:
        """The joint OCP through the surrogate (u ∈ [u_min, u_max] sampled, mean δ = 0), seeded by
        the T-matrix answer, re-evaluated with the exact actuator."""
        if self._ocp is None:
            from .flap_cases import build_flap_rotor

            tm = self.tmatrix()
            t0 = time.perf_counter()
            cfg = self.cfg
            act = VoltageFlapActuator(self.act, self.harmonics)
            fr = build_flap_rotor(cfg, cfg["flaps"], cfg["control"], cfg["mu"], actuator=act, beta=self.beta_V)
            m = 2 * len(self.harmonics)
            seed = np.concatenate([np.r_[a["steady_V"], tm["harmonics_V"][j * m:(j + 1) * m]]
                                   for j, a in enumerate(tm["actuation"])])
            o = fr.solve_ocp(seed=seed)
            status = o.info.get("status")
            if status not in ("Solve_Succeeded", "Solved_To_Acceptable_Level"):
                raise RuntimeError(f"voltage OCP did not converge: status {status}, {o.info.get('iterations')} iterations")
            p = act.n_params
            uh = np.concatenate([o.inputs[j * p + 1:(j + 1) * p] for j in range(self.n_flaps)])
            n0 = self.plant.solves
            r, acts = self.plant.evaluate(uh)
            self._ocp = dict(exact=r, actuation=acts, harmonics_V=uh, status=status, iterations=o.info.get("iterations"),
                             Jv_surrogate=o.Jv, flap_power_surrogate=o.flap_power,
                             surrogate_steady_V=[float(o.inputs[j * p]) for j in range(self.n_flaps)],
                             wall_time_s=time.perf_counter() - t0 + tm["wall_time_s"],
                             response_solves=o.response_solves + tm["response_solves"] + self.plant.solves - n0)
        return self._ocp
