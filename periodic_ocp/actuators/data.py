"""Actuator data files (``problems/data/actuator_apa.toml``): validation and identification.

:func:`load_actuator_data` reads and checks the file through :class:`periodic_ocp.config.Table`
(one-line errors naming the key); :func:`identify` runs the whole identification of Sec. II on the
synthesised reference; :func:`build_actuator` gives the object the flap rotor calls.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..config import ConfigError, Table, load_problem
from .dynamic import DynamicPreisach
from .identify import fit_rate_measures, forc_table, loop_error, static_from_forcs
from .model import HystereticActuator, LinearActuator
from .preisach import PreisachPlane
from .reference import ReferenceActuator
from .surrogate import BoucWenSurrogate, fit_surrogate

__all__ = ["ActuatorData", "Identified", "load_actuator_data", "identify", "build_actuator", "sine_loop",
           "KINDS"]

KINDS = ("linear", "preisach", "preisach_dynamic")
_CLOSE_TOL = 1e-6  # fraction of the stroke by which a loop's branches may miss each other at the ends


@dataclass(frozen=True)
class ActuatorData:
    source: str
    name: str
    u_min: float
    u_max: float
    omega: float
    reference: ReferenceActuator
    loop_u: np.ndarray
    loop_up: np.ndarray
    loop_down: np.ndarray
    rate_levels: np.ndarray
    samples: int
    fit_harmonics: tuple
    held_out_harmonics: tuple
    fit_loops: tuple
    eps_u: float
    eps_z: float
    surrogate_harmonics: tuple
    surrogate_loops: tuple


def _loops(t: Table, key: str, lo: float, hi: float) -> tuple:
    raw = t._get(key, None)
    if not isinstance(raw, list) or not raw or not all(isinstance(r, list) and len(r) == 2 for r in raw):
        raise t.error(key, "expected a list of [amplitude, mean] pairs in V")
    out = []
    for i, (a, m) in enumerate(raw):
        a, m = t._as_float(f"{key}[{i}]", a), t._as_float(f"{key}[{i}]", m)
        if a <= 0 or m - a < lo - 1e-9 or m + a > hi + 1e-9:
            raise t.error(f"{key}[{i}]", f"loop [{a}, {m}] must have amplitude > 0 and stay in [{lo}, {hi}] V")
        out.append((a, m))
    return tuple(out)


def load_actuator_data(problem: Table | str | Path) -> ActuatorData:
    """Validated actuator data (a path or an already loaded :class:`Table`)."""
    t = problem if isinstance(problem, Table) else load_problem(problem)
    src = t.source
    if "kind" in t:
        t.str("kind", choices=["actuator"])
    name = t.str("name", "actuator")
    lim = t.table("limits")
    u_min = lim.float("u_min_V")
    u_max = lim.float("u_max_V")
    if not u_max > u_min:
        raise lim.error("u_max_V", f"must be > u_min_V = {u_min} (limits reversed?), got {u_max}")
    lim.done()
    rot = t.table("rotor")
    omega = rot.float("rpm", gt=0) * 2 * np.pi / 60
    rot.done()
    r = t.table("reference")
    ref = ReferenceActuator(
        u_min, u_max, r.float("stroke_deg", gt=0), r.float("centre_V"), r.float("spread_V", gt=0),
        r.float("width_V", gt=0), r.int("n_intervals", ge=4), r.float("tau_ms", ge=0) * 1e-3,
        r.float("mode_hz", gt=0), r.float("mode_damping", gt=0), omega)
    r.done()
    ml = t.table("major_loop")
    u = np.array(ml.floats("u_V", min_length=3))
    up = np.array(ml.floats("ascending_deg", length=u.size))
    dn = np.array(ml.floats("descending_deg", length=u.size))
    if np.any(np.diff(u) <= 0):
        raise ml.error("u_V", "voltages must increase strictly")
    if abs(u[0] - u_min) > 1e-9 or abs(u[-1] - u_max) > 1e-9:
        raise ml.error("u_V", f"must run from u_min_V = {u_min} to u_max_V = {u_max}")
    stroke = up[-1] - up[0]
    if not stroke > 0:
        raise ml.error("ascending_deg", f"non-positive measure mass: the stroke {stroke} must be > 0")
    tol = _CLOSE_TOL * stroke
    for end, i in (("first", 0), ("last", -1)):
        if abs(up[i] - dn[i]) > tol:
            raise ml.error("descending_deg", f"loop not closed: {end} value {dn[i]} differs from the ascending branch {up[i]}")
    if np.any(np.diff(up) < -tol) or np.any(np.diff(dn) < -tol):
        bad = "ascending_deg" if np.any(np.diff(up) < -tol) else "descending_deg"
        raise ml.error(bad, "non-positive measure mass: the branch must not decrease with the voltage")
    if np.any(dn - up < -tol):
        raise ml.error("descending_deg", "non-positive measure mass: the descending branch lies below the ascending one")
    ml.done()
    idn = t.table("identification")
    rate_levels = np.array(idn.floats("rate_levels_V", min_length=2))
    if np.any(np.diff(rate_levels) <= 0) or rate_levels[0] > u_min or abs(rate_levels[-1] - u_max) > 1e-9:
        raise idn.error("rate_levels_V", f"must increase, start at or below {u_min} and end at {u_max}")
    samples = idn.int("samples", ge=32)
    fit_h = tuple(idn.ints("fit_harmonics", min_length=1, ge=1, unique=True))
    held = tuple(idn.ints("held_out_harmonics", min_length=1, ge=1, unique=True))
    if set(fit_h) & set(held):
        raise idn.error("held_out_harmonics", "must differ from fit_harmonics")
    fit_loops = _loops(idn, "loops_V", u_min, u_max)
    idn.done()
    sg = t.table("surrogate")
    eps_u = sg.float("eps_u_V_per_rad", gt=0)
    eps_z = sg.float("eps_z_deg", gt=0)
    sh = tuple(sg.ints("harmonics", min_length=1, ge=1, unique=True))
    sl = _loops(sg, "loops_V", u_min, u_max)
    sg.done()
    t.done()
    return ActuatorData(src, name, u_min, u_max, omega, ref, u, up, dn, rate_levels, samples, fit_h, held,
                        fit_loops, eps_u, eps_z, sh, sl)


def sine_loop(amplitude: float, mean: float, harmonic: int, samples: int) -> tuple[np.ndarray, np.ndarray]:
    """ψ grid and u = mean − amplitude·cos(nψ) (starts at its minimum)."""
    psi = 2 * np.pi * np.arange(samples) / samples
    return psi, mean - amplitude * np.cos(harmonic * psi)


@dataclass
class Identified:
    data: ActuatorData
    dynamic: DynamicPreisach
    surrogate_dynamic: BoucWenSurrogate
    surrogate_static: BoucWenSurrogate
    measures: dict = field(default_factory=dict)

    @property
    def static(self):
        return self.dynamic.static


def identify(data: ActuatorData) -> Identified:
    """μ0 from the major loop + FORCs of the reference, μ1 and μ2 by least squares on the fit loops,
    the surrogates by nonlinear least squares on the exact models; ``measures`` holds the errors."""
    ref, n = data.reference, data.samples
    d_lo, d_hi = data.u_min, data.u_max
    truth = ref.static_model()
    plane0 = PreisachPlane(data.loop_u)
    Y = forc_table(lambda u: truth.output(u)[0], plane0.levels)
    static, negative = static_from_forcs(Y, plane0, data.loop_up, data.loop_down)
    stroke = static.stroke

    def loops(harmonics, pairs):
        return [(h, a, m, sine_loop(a, m, h, n)[1]) for h in harmonics for a, m in pairs]

    fit = loops(data.fit_harmonics, data.fit_loops)
    rate_plane = PreisachPlane(data.rate_levels)
    dyn, info = fit_rate_measures(static, rate_plane, rate_plane,
                                  [(u, ref.periodic_response(u)) for *_, u in fit], data.omega)

    def errors(group):
        rows = []
        for h, a, m, u in group:
            r = ref.periodic_response(u)
            rows.append({"harmonic": h, "amplitude_V": a, "mean_V": m,
                         "dynamic_error_of_stroke": loop_error(dyn.periodic_output(u), r, stroke),
                         "static_error_of_stroke": loop_error(static.periodic_output(u), r, stroke)})
        return rows

    sur_loops = loops(data.surrogate_harmonics, data.surrogate_loops)
    kw = dict(eps_u=data.eps_u, eps_z=data.eps_z)
    # fitted on every second sample (the Bouc-Wen step is exact for piecewise-linear u; halves the
    # cost), its errors below are measured on the full grid
    sd, sd_info = fit_surrogate([(u[::2], dyn.periodic_output(u)[::2]) for *_, u in sur_loops], data.omega, **kw)
    ss, ss_info = fit_surrogate([(u[::2], static.periodic_output(u)[::2]) for *_, u in sur_loops], data.omega,
                                rate=False, **kw)
    sur_rows = []
    checks = sur_loops + loops(data.held_out_harmonics, data.surrogate_loops)
    P = {"dynamic": sd.periodic_output(np.vstack([u for *_, u in checks])),
         "static": ss.periodic_output(np.vstack([u for *_, u in checks]))}
    for k, (h, a, m, u) in enumerate(checks):
        sur_rows.append({"harmonic": h, "amplitude_V": a, "mean_V": m, "held_out": h in data.held_out_harmonics,
                         "major": bool(m - a <= d_lo + 1e-9 and m + a >= d_hi - 1e-9),
                         "dynamic_error_of_stroke": loop_error(P["dynamic"][k], dyn.periodic_output(u), stroke),
                         "static_error_of_stroke": loop_error(P["static"][k], static.periodic_output(u), stroke)})
    measures = {
        "stroke_deg": stroke,
        "offset_deg": static.offset,
        "mu0": {"levels_V": plane0.levels.tolist(), "cell_alpha_index": plane0.I.tolist(),
                "cell_beta_index": plane0.J.tolist(), "density_deg_per_V2": static.density.tolist(),
                "negative_masses_clipped": negative},
        "mu1_s": {"levels_V": rate_plane.levels.tolist(), "density": dyn.rho1.tolist()},
        "mu2_s2": {"levels_V": rate_plane.levels.tolist(), "density": dyn.rho2.tolist()},
        "rate_fit": info,
        "fitted_loops": errors(fit),
        "held_out_loops": errors(loops(data.held_out_harmonics, data.fit_loops)),
        "surrogate_dynamic": {**{k: float(v) for k, v in zip(("k_u", "A", "beta", "gamma", "c0", "a1_s", "a2_s2"),
                                                              sd.vector())}, "fit": sd_info},
        "surrogate_loops": sur_rows,
        "surrogate_max_error_of_stroke": {
            "dynamic": max(r["dynamic_error_of_stroke"] for r in sur_rows),
            "static": max(r["static_error_of_stroke"] for r in sur_rows)},
        "surrogate_static": {**{k: float(v) for k, v in zip(("k_u", "A", "beta", "gamma", "c0"), ss.vector()[:5])},
                             "fit": ss_info},
    }
    return Identified(data, dyn, sd, ss, measures)


@lru_cache(maxsize=4)
def _identified(path: str, mtime: float) -> Identified:
    return identify(load_actuator_data(path))


def build_actuator(source, kind: str = "preisach_dynamic"):
    """The actuator the flap rotor calls (flap paper Sec. II, Eq. 1–4).

    Parameters
    ----------
    source : str, Path or Identified
        An actuator data file (``problems/data/actuator_apa.toml``; identification cached per file) or
        an :class:`Identified`.
    kind : str
        One of :data:`KINDS`: ``"linear"``, ``"preisach"``, ``"preisach_dynamic"``.

    Returns
    -------
    actuator
        ``delta_of_voltage(u, psi)`` [deg], ``bias_for_zero_mean``, ``u_min``/``u_max`` [V] and the
        CasADi surrogate (``n_states``, ``residual()``, ``delta()``) (see :mod:`periodic_ocp.actuators`).
    """
    if kind not in KINDS:
        raise ValueError(f"actuator kind must be one of {KINDS}, got {kind!r}")
    ident = source if isinstance(source, Identified) else _identified(str(Path(source).resolve()),
                                                                     Path(source).stat().st_mtime)
    d = ident.data
    if kind == "linear":
        # the chord of the identified quasi-static major loop: same stroke, no hysteresis
        gain = ident.static.stroke / (d.u_max - d.u_min)
        u0 = d.u_min - (ident.static.offset / gain)
        return LinearActuator(gain, u0, d.u_min, d.u_max)
    dynamic = kind == "preisach_dynamic"
    return HystereticActuator(ident.dynamic, ident.surrogate_dynamic if dynamic else ident.surrogate_static,
                              dynamic, d.u_min, d.u_max)
