"""Rotor inflow models (seed Appendix C): a pluggable interface, uniform and Drees linear inflow.

Conventions (DESIGN.md; nondimensional by ΩR): hub axes x aft, y to the advancing side, z up the
shaft; azimuth ψ = 0 over the tail, counter-clockwise seen from above.  The flight speed is the
advance ratio μ = V/(ΩR); the shaft is tilted forward by α_s (and laterally by φ_s, a rotation about
the flight direction taken first — see :mod:`.vehicle` — so φ_s does not change the free stream seen
by the rotor).  In hub axes the air moves at (μ cos α_s, 0, −μ sin α_s) relative to the hub:

    μ_x = μ cos α_s          in-plane advance ratio
    λ_∞ = μ sin α_s          free-stream inflow, positive DOWN through the disk

Inflow λ is positive down through the disk and is the *total* inflow λ = λ_∞ + λ_i.

Mean inflow: Glauert momentum theory (Johnson, *Helicopter Theory* §4.1; Leishman §2.14)

    λ_i = C_T / (2 √(μ_x² + λ²)),   λ = λ_∞ + λ_i.

Linear inflow (seed Appendix C.1, Eq. C.1, garbled; rebuilt in the standard form of Johnson 1980
and Leishman 2006, rotor_anchors §3.2): the **induced** part only is distributed,

    λ(x, ψ) = λ_∞ + λ_i0 (1 + k_x x cos ψ + k_y x sin ψ),

with, for Drees (1949), χ = atan(μ_x/λ) the wake skew angle from the total mean inflow and

    k_x = (4/3)(1 − cos χ − 1.8 μ_x²)/sin χ = (4/3)[μ_x/(√(μ_x²+λ²) + λ) − 1.8 μ_x √(μ_x²+λ²)],
    k_y = −2 μ_x.

The second form of k_x (identical, rotor_anchors §3.2/§4.5) has no 1/sin χ and is smooth at μ_x → 0
(hover: k_x = k_y = 0), so IPOPT can differentiate it.  k_x > 0 puts more inflow over the tail
(ψ = 0), k_y < 0 less on the advancing side.

Pluggable interface: an :class:`InflowModel` adds ``n_states`` unknowns ``z`` to the NLP, gives their
``initial_guess``, the ``residuals`` that close them (one equation per unknown) and the ``local_inflow``
λ(x, ψ) as an expression.  ``residuals`` and ``local_inflow`` accept NumPy numbers or CasADi symbols
(``initial_guess`` is NumPy).  A model that needs
more forcing than the thrust (Pitt–Peters: the aerodynamic roll/pitch moments; a free wake: the
circulation) adds keyword arguments with neutral defaults.
"""
from __future__ import annotations

import math
from abc import ABC, abstractmethod

import numpy as np
import scipy.optimize

from ._backend import backend, component, is_casadi

__all__ = ["free_stream", "momentum_inflow", "drees_coefficients", "wake_skew_angle",
           "InflowModel", "UniformInflow", "DreesInflow", "InflowField", "inflow_model"]


def free_stream(mu, alpha_s):
    """In-plane advance ratio and free-stream inflow in hub axes.

    Parameters
    ----------
    mu : float or CasADi
        Advance ratio μ = V/(ΩR) (flight speed).
    alpha_s : float or CasADi
        Forward shaft tilt, rad (positive nose down).

    Returns
    -------
    (mu_x, lambda_inf) : μ cos α_s, μ sin α_s (positive down through the disk).
    """
    bk = backend(mu, alpha_s)
    return mu * bk.cos(alpha_s), mu * bk.sin(alpha_s)


def wake_skew_angle(mu_x, lam):
    """Wake skew angle χ = atan2(μ_x, λ), rad (0 in hover, → 90° edgewise)."""
    return backend(mu_x, lam).atan2(mu_x, lam)


def drees_coefficients(mu_x, lam):
    """Drees (1949) linear-inflow gradients (k_x, k_y) in the smooth form (module docstring).

    Parameters
    ----------
    mu_x : in-plane advance ratio μ cos α_s (≥ 0).
    lam : total mean inflow λ = λ_∞ + λ_i0 (positive down).  Defined for λ > 0 or μ_x > 0.

    Returns
    -------
    (k_x, k_y)
    """
    bk = backend(mu_x, lam)
    r = bk.sqrt(mu_x * mu_x + lam * lam)
    k_x = (4.0 / 3.0) * (mu_x / (r + lam) - 1.8 * mu_x * r)
    return k_x, -2.0 * mu_x


def _momentum_scalar(C_T: float, mu: float, alpha_s: float, xtol: float) -> float:
    mu_x, lam_inf = mu * math.cos(alpha_s), mu * math.sin(alpha_s)
    if abs(mu_x) <= 1e-12 * mu:  # axial flight to rounding (cos(±π/2) is not exactly 0)
        mu_x = 0.0
    if C_T == 0.0:
        return lam_inf
    if mu_x == 0.0 and lam_inf >= 0.0:  # axial climb or hover: λ_i(λ_∞ + λ_i) = C_T/2 in closed form
        return lam_inf + (-0.5 * lam_inf + math.sqrt(0.25 * lam_inf * lam_inf + 0.5 * C_T))
    # f is negative at λ = λ_∞ and non-negative at the upper end (proof in the docstring).
    upper = []
    if mu_x > 0:
        upper.append(C_T / (2.0 * mu_x))
    if lam_inf >= 0:
        upper.append(math.sqrt(C_T / 2.0))
    if not upper:
        raise ValueError(f"momentum_inflow: no momentum solution bracket for a rotor in axial descent "
                         f"(mu cos(alpha_s) = {mu_x:g}, mu sin(alpha_s) = {lam_inf:g}): vortex-ring state")

    def f(lam):
        return lam - lam_inf - C_T / (2.0 * math.sqrt(mu_x * mu_x + lam * lam))

    a, b = lam_inf, lam_inf + min(upper)
    if f(b) == 0.0:
        return b
    return scipy.optimize.brentq(f, a, b, xtol=xtol, rtol=4 * np.finfo(float).eps, maxiter=200)


def momentum_inflow(C_T, mu, alpha_s=0.0, *, xtol: float = 1e-15):
    """Total mean inflow λ from Glauert momentum theory (NumPy; initial guesses and tests).

    Solves ``λ = μ sin α_s + C_T/(2√((μ cos α_s)² + λ²))`` for λ (positive down).  The root is
    bracketed by ``[λ_∞, λ_∞ + min(C_T/(2μ_x), √(C_T/2))]`` (the second bound only when λ_∞ ≥ 0): the
    residual is negative at λ_∞ and non-negative at either bound, so a bracketing solver
    (scipy ``brentq``) cannot miss it, unlike a bare Newton iteration from a poor start.  Hover and
    axial climb (μ cos α_s = 0) use the closed form λ_i = −λ_∞/2 + √(λ_∞²/4 + C_T/2).  For an aft
    tilt (λ_∞ < 0) at low μ momentum theory may have several roots (descent, vortex ring); the one in
    the bracket is returned, and exact axial descent is refused.

    Parameters
    ----------
    C_T : float or array
        Thrust coefficient T/(ρπR²(ΩR)²), ≥ 0.
    mu : float or array
        Advance ratio μ = V/(ΩR) (≥ 0).
    alpha_s : float or array
        Forward shaft (disk) tilt, rad.

    Returns
    -------
    float or ndarray : λ; the induced part is λ − μ sin α_s.

    Raises
    ------
    ValueError
        For C_T < 0, μ < 0, non-finite input, or axial descent (no momentum-theory solution).
    """
    C_T, mu, alpha_s = np.broadcast_arrays(np.asarray(C_T, float), np.asarray(mu, float),
                                           np.asarray(alpha_s, float))
    if not (np.all(np.isfinite(C_T)) and np.all(np.isfinite(mu)) and np.all(np.isfinite(alpha_s))):
        raise ValueError("momentum_inflow: C_T, mu and alpha_s must be finite")
    if np.any(C_T < 0):
        raise ValueError(f"momentum_inflow: C_T must be >= 0, got {C_T.min():g}")
    if np.any(mu < 0):
        raise ValueError(f"momentum_inflow: mu must be >= 0, got {mu.min():g}")
    out = np.array([_momentum_scalar(float(c), float(m), float(a), xtol)
                    for c, m, a in zip(C_T.ravel(), mu.ravel(), alpha_s.ravel())]).reshape(C_T.shape)
    return float(out) if out.ndim == 0 else out


class InflowModel(ABC):
    """An inflow model that plugs into the coupled NLP.

    The model owns ``n_states`` unknowns ``z`` (a NumPy vector or a CasADi column); ``residuals`` returns
    the same number of equations (zero at the solution), written so that they have the scale of an
    inflow ratio (≈ 0.01–0.05) for IPOPT.  ``local_inflow`` is the total inflow λ(x, ψ), positive down.
    """

    #: short name used in problem files and reports
    name: str = ""

    @property
    @abstractmethod
    def n_states(self) -> int:
        """Number of inflow unknowns added to the NLP."""

    @property
    @abstractmethod
    def state_names(self) -> tuple:
        """Names of the unknowns, for reports."""

    @abstractmethod
    def initial_guess(self, C_T: float, mu: float, alpha_s: float = 0.0) -> np.ndarray:
        """Unknowns consistent with momentum theory for thrust coefficient ``C_T`` (NumPy)."""

    @abstractmethod
    def residuals(self, z, C_T, mu, alpha_s):
        """Equations closing the unknowns (list of ``n_states`` expressions) for the rotor thrust
        coefficient ``C_T`` (along the shaft), advance ratio ``mu`` and forward shaft tilt ``alpha_s``."""

    @abstractmethod
    def local_inflow(self, z, x, psi, mu, alpha_s):
        """Total inflow λ(x, ψ) (positive down) at radius ``x`` (/R) and azimuth ``psi``."""

    def mean_inflow(self, z, mu, alpha_s):
        """Total mean inflow λ_∞ + λ_i0."""
        return free_stream(mu, alpha_s)[1] + component(z, 0)


class UniformInflow(InflowModel):
    """Uniform inflow λ = λ_∞ + λ_i0 with the Glauert momentum equation for λ_i0 (one unknown).

    Residual (scaled as an inflow): ``λ_i0 − C_T/(2√(μ_x² + (λ_∞ + λ_i0)²))``; smooth wherever the
    rotor is not at rest in still air (μ_x ≠ 0 or λ ≠ 0).
    """

    name = "uniform"

    @property
    def n_states(self) -> int:
        return 1

    @property
    def state_names(self) -> tuple:
        return ("lambda_i0",)

    def initial_guess(self, C_T, mu, alpha_s=0.0):
        lam = momentum_inflow(C_T, mu, alpha_s)
        return np.array([lam - mu * math.sin(alpha_s)])

    def residuals(self, z, C_T, mu, alpha_s):
        lam_i = component(z, 0)
        mu_x, lam_inf = free_stream(mu, alpha_s)
        bk = backend(lam_i, C_T, mu, alpha_s)
        lam = lam_inf + lam_i
        return [lam_i - C_T / (2.0 * bk.sqrt(mu_x * mu_x + lam * lam))]

    def local_inflow(self, z, x, psi, mu, alpha_s):
        lam = self.mean_inflow(z, mu, alpha_s)
        return lam + 0.0 * x * backend(lam, x, psi).cos(psi)   # broadcast to the shape of (x, ψ)


class DreesInflow(UniformInflow):
    """Drees linear inflow (seed Appendix C.1): the Glauert mean inflow of :class:`UniformInflow`
    (same unknown λ_i0 and residual), distributed as λ_∞ + λ_i0 (1 + k_x x cos ψ + k_y x sin ψ)."""

    name = "drees"

    def gradients(self, z, mu, alpha_s):
        """(k_x, k_y) at the current mean inflow."""
        mu_x, _ = free_stream(mu, alpha_s)
        return drees_coefficients(mu_x, self.mean_inflow(z, mu, alpha_s))

    def local_inflow(self, z, x, psi, mu, alpha_s):
        lam_i = component(z, 0)
        _, lam_inf = free_stream(mu, alpha_s)
        k_x, k_y = self.gradients(z, mu, alpha_s)
        bk = backend(lam_i, x, psi, mu, alpha_s)
        return lam_inf + lam_i * (1.0 + k_x * x * bk.cos(psi) + k_y * x * bk.sin(psi))


class InflowField(InflowModel):
    """A given induced-inflow field λ_i(x, ψ) (e.g. a free wake's, seed App. C.2) plus the free stream:

        λ(x, ψ) = μ sin α_s + Σ_k w_k(x) [a_k0 + Σ_{n=1}^{H} (a_kn cos nψ + b_kn sin nψ)],

    with w_k(x) linear interpolation between the radial ``stations`` (linear extrapolation beyond
    the end ones: the wake's stations are panel mid-points, inside the aerodynamic span).
    The unknowns z are the coefficients (station-major, ``[a0, a1, b1, …]`` per station) and their
    equations z − d = 0 hold them at the NLP *data* d (``data_size``): a new field is a new datum,
    not a new NLP (:meth:`CoupledRotor.set_inflow_field`).  λ_∞ follows the trimmed shaft tilt.
    ``H`` (``n_harmonics``): assumption 12 — the blade 3–5/rev loads that make the 4/rev hub loads
    need the inflow to at least 5/rev; 12 keeps the first blade-vortex harmonics too.
    """

    name = "free_wake"

    def __init__(self, stations, n_harmonics: int = 12, settings=None):
        st = np.asarray(stations, float)
        if st.ndim != 1 or st.size < 2 or np.any(np.diff(st) <= 0):
            raise ValueError("InflowField: stations must be an increasing vector of at least 2 radii")
        if not n_harmonics >= 0:
            raise ValueError(f"InflowField: n_harmonics must be >= 0, got {n_harmonics}")
        self.stations, self.H = st, int(n_harmonics)
        self.settings = settings            # the free-wake settings this field comes from (reports)
        self.data = np.zeros(self.n_states)  # the current field (kept in step with the NLP datum)

    @property
    def n_coef(self) -> int:
        return 2 * self.H + 1

    @property
    def n_states(self) -> int:
        return self.stations.size * self.n_coef

    @property
    def data_size(self) -> int:
        return self.n_states

    @property
    def state_names(self) -> tuple:
        lab = ["c0"] + [f"{t}{n}" for n in range(1, self.H + 1) for t in ("c", "s")]
        return tuple(f"lambda_x{x:.3f}_{l}" for x in self.stations for l in lab)

    def coefficients(self, lam_i, axis: int = -1) -> np.ndarray:
        """Field vector z from uniform ψ-samples of λ_i at the stations, shape (n_stations, n_psi)."""
        from ..core.fourier import harmonics_from_samples

        return harmonics_from_samples(np.asarray(lam_i, float), range(self.H + 1), axis=axis).ravel()

    def drees_field(self, C_T: float, mu: float, alpha_s: float = 0.0, n_psi: int = 72) -> np.ndarray:
        """The Drees induced field (:class:`DreesInflow`) at momentum inflow as a field vector z —
        the start of a wake iteration."""
        d = DreesInflow()
        z = d.initial_guess(C_T, mu, alpha_s)
        psi = 2 * np.pi * np.arange(max(n_psi, 2 * self.H + 2)) / max(n_psi, 2 * self.H + 2)
        lam = d.local_inflow(z, self.stations[:, None], psi[None, :], mu, alpha_s) - mu * math.sin(alpha_s)
        return self.coefficients(lam)

    def initial_guess(self, C_T, mu, alpha_s=0.0):
        return self.data.copy()

    def residuals(self, z, C_T, mu, alpha_s, data=None):
        if data is None:
            raise ValueError("InflowField.residuals needs the field datum (data=...)")
        return [z[i] - data[i] for i in range(self.n_states)]

    def _weights(self, x) -> np.ndarray:
        """Linear interpolation between the stations, linear extrapolation beyond the end ones."""
        x = np.asarray(x, float).ravel()
        st = self.stations
        k = np.clip(np.searchsorted(st, x) - 1, 0, st.size - 2)
        t = (x - st[k]) / (st[k + 1] - st[k])
        W = np.zeros((x.size, st.size))
        W[np.arange(x.size), k] = 1.0 - t
        W[np.arange(x.size), k + 1] += t
        return W

    def local_inflow(self, z, x, psi, mu, alpha_s):
        """λ at numeric radii ``x``: with CasADi ``z``/``psi`` a column over ``x`` (the aerodynamic
        stations of :class:`.blade_dynamics.BladeModel`); with NumPy, ``x`` and ``psi`` broadcast."""
        _, lam_inf = free_stream(mu, alpha_s)
        try:
            xs = np.asarray(x.full() if hasattr(x, "full") else x, float)
        except Exception:  # a symbolic radius
            raise ValueError("InflowField.local_inflow needs numeric radii (the aerodynamic stations)") from None
        if is_casadi(z, psi, mu, alpha_s):
            import casadi as ca

            bk = backend(z, psi)
            basis = ca.vertcat(1.0, *[f(n * psi) for n in range(1, self.H + 1) for f in (bk.cos, bk.sin)])
            C = ca.reshape(z, self.n_coef, self.stations.size).T  # (n_stations, n_coef), station-major
            return lam_inf + ca.mtimes(ca.DM(self._weights(xs)), ca.mtimes(C, basis))
        xb, pb = np.broadcast_arrays(xs, np.asarray(psi, float))
        p = pb.ravel()
        B = np.stack([np.ones_like(p)] + [f(n * p) for n in range(1, self.H + 1) for f in (np.cos, np.sin)])
        C = np.asarray(z, float).reshape(self.stations.size, self.n_coef)
        lam_i = np.einsum("ps,sc,cp->p", self._weights(xb), C, B).reshape(xb.shape)
        return lam_inf + lam_i

    def mean_inflow(self, z, mu, alpha_s):
        """λ_∞ + the annulus-area mean of the 0/rev field between the first and last stations."""
        x = self.stations
        w = np.zeros(x.size)
        dA = np.diff(x**2) / 2                                    # trapezoid of ∫ λ 2x dx
        w[:-1] += dA
        w[1:] += dA
        w /= w.sum()
        bk = backend(z, mu, alpha_s)
        m = sum(w[k] * component(z, k * self.n_coef) for k in range(x.size))
        return free_stream(mu, alpha_s)[1] + m + 0.0 * bk.sin(alpha_s)


_MODELS = {"uniform": UniformInflow, "drees": DreesInflow}


def inflow_model(name: str) -> InflowModel:
    """An inflow model by name (``"uniform"`` or ``"drees"``).

    Parameters
    ----------
    name : str
        ``"uniform"`` (momentum theory) or ``"drees"`` (Drees' linear inflow).

    Returns
    -------
    InflowModel
        A new instance of the model.

    Examples
    --------
    >>> import periodic_ocp as po
    >>> type(po.inflow_model("drees")).__name__
    'DreesInflow'
    """
    try:
        return _MODELS[name]()
    except KeyError:
        raise ValueError(f"unknown inflow model {name!r}; choose one of {', '.join(map(repr, _MODELS))}") from None
