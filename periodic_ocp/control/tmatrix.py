"""T-matrix (transfer-matrix) controller: identification, optimal gain and input scaling.

Rotor-agnostic: a plant is any callable ``z_of_u(u) -> z`` mapping a frequency-domain input vector
(cos/sin coefficients of the device harmonics, DESIGN.md ordering) to the output harmonics it
produces in steady state.  The linear model of seed 000, Eq. 3.3 / 9.6, is

    z = z0 + T (u - u0),                                                    (Eq. 3.3, 9.6)

with ``z0 = z(u0)`` (``u0 = 0``: the uncontrolled baseline).  For the objective (Eq. 3.4, 9.5)

    J = zᵀ W1 z + uᵀ W2 u                                                   (Eq. 9.5)

the stationary point ``∂J/∂u = 0`` is (Eq. 9.7, 3.5)

    T̄ = −(Tᵀ W1 T + W2)⁻¹ Tᵀ W1,                                           (Eq. 9.7b)
    u* = T̄ (z0 − T u0)        (= T̄ z0 for u0 = 0, Eq. 9.7a).

Reading of the garbled source: ``W2`` penalises the *total* input ``u`` (Eq. 9.5 weights ``uc``, Eq.
3.4 weights ``ΔU``, the deviation from the passive property), not the step ``u − u0``.

Semi-active limit, "scaling down" (Eq. 9.10): if the peak of the time-domain input ``max_t |u(t)|``
exceeds the limit, the whole coefficient vector is multiplied by ``limit / peak``.  Because the peak
is positively homogeneous of degree one, the scaled input touches the limit exactly.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from scipy.linalg import LinAlgError, cho_factor, cho_solve
from scipy.optimize import minimize_scalar

from ..core.fourier import harmonic_basis, n_coefficients

__all__ = [
    "Identification",
    "TMatrixResult",
    "identify_by_perturbation",
    "optimal_gain",
    "optimal_input",
    "objective",
    "scale_to_limit",
    "single_harmonic_peak",
    "grid_peak",
    "tmatrix_control",
    "scale_to_bounds",
]


# -- validation helpers ---------------------------------------------------------------------------
def _as_vector(x, name: str) -> np.ndarray:
    v = np.asarray(x, dtype=float)
    if v.ndim == 0:
        v = v.reshape(1)
    if v.ndim != 1 or v.size == 0:
        raise ValueError(f"{name} must be a non-empty 1-D vector, got shape {np.shape(x)}")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{name} contains non-finite values: {v}")
    return v


def _as_matrix(T) -> np.ndarray:
    M = np.asarray(T, dtype=float)
    if M.ndim != 2 or 0 in M.shape:
        raise ValueError(f"T must be a 2-D (n_z, n_u) matrix, got shape {np.shape(T)}")
    if not np.all(np.isfinite(M)):
        raise ValueError("T contains non-finite values")
    return M


def _weight(W, n: int, name: str, allow_zero: bool) -> np.ndarray:
    """Scalar (× I), 1-D (diagonal) or 2-D symmetric positive semi-definite weight of size n."""
    A = np.asarray(W, dtype=float)
    if A.ndim == 0:
        A = float(A) * np.eye(n)
    elif A.ndim == 1:
        if A.size != n:
            raise ValueError(f"{name} diagonal must have length {n}, got {A.size}")
        A = np.diag(A)
    elif A.shape != (n, n):
        raise ValueError(f"{name} must be scalar, length-{n} diagonal or {n}x{n}, got shape {A.shape}")
    if not np.all(np.isfinite(A)):
        raise ValueError(f"{name} contains non-finite values")
    if not np.allclose(A, A.T, rtol=1e-12, atol=1e-14 * max(1.0, np.abs(A).max())):
        raise ValueError(f"{name} must be symmetric")
    eig = np.linalg.eigvalsh(A)
    scale = max(1.0, np.abs(eig).max())
    if eig.min() < -1e-12 * scale:
        raise ValueError(f"{name} must be positive semi-definite (smallest eigenvalue {eig.min():.3g})")
    if not allow_zero and eig.max() <= 0:
        raise ValueError(f"{name} must not be zero: no output would be weighted")
    return A


# -- identification (Eq. 9.12 / 3.3) --------------------------------------------------------------
@dataclass
class Identification:
    """Off-line T-matrix identified by one-at-a-time perturbation (Eq. 9.12).

    Attributes
    ----------
    T : (n_z, n_u) ndarray
        Transfer matrix, column j = (z(u0 + δ_j e_j) − z0) / δ_j (forward) or the central difference.
    z0 : (n_z,) ndarray
        Output at the reference input, ``z(u0)``.
    u0 : (n_u,) ndarray
        Reference input (0 for the uncontrolled baseline).
    delta : (n_u,) ndarray
        Perturbation of each input.
    n_evaluations : int
        Number of plant evaluations ``z_of_u`` used (n_u + 1 forward, 2 n_u + 1 central).
    wall_time : float
        Seconds spent, plant evaluations included.
    """

    T: np.ndarray
    z0: np.ndarray
    u0: np.ndarray
    delta: np.ndarray
    n_evaluations: int
    wall_time: float


def identify_by_perturbation(z_of_u: Callable, u0, delta, *, central: bool = False) -> Identification:
    """Identify T by perturbing one input at a time about ``u0`` (Eq. 9.12, Eq. 3.3).

    Parameters
    ----------
    z_of_u : callable
        ``z_of_u(u) -> z`` steady-state output harmonics for input coefficients ``u``.
    u0 : array_like, (n_u,)
        Reference input.
    delta : float or array_like (n_u,)
        Non-zero perturbation, one per input (a scalar is used for all).  The seed's Eq. 9.12 is the
        forward difference; ``central=True`` gives the symmetric one (one more evaluation per input;
        removes the even-order part of the bilinear curvature).

    Returns
    -------
    Identification
    """
    t0 = time.perf_counter()
    u0 = _as_vector(u0, "u0")
    d = np.asarray(delta, dtype=float)
    d = np.full(u0.size, float(d)) if d.ndim == 0 else d
    if d.shape != u0.shape:
        raise ValueError(f"delta must be a scalar or have shape {u0.shape}, got {d.shape}")
    if not np.all(np.isfinite(d)) or np.any(d == 0):
        raise ValueError(f"every perturbation must be finite and non-zero, got {d}")

    def evaluate(u):
        z = np.asarray(z_of_u(u), dtype=float)
        if z.ndim != 1 or not np.all(np.isfinite(z)):
            raise ValueError(f"z_of_u must return a finite 1-D vector, got {z!r}")
        return z

    z0 = evaluate(u0.copy())
    n_eval = 1
    cols = []
    for j in range(u0.size):
        e = np.zeros_like(u0)
        e[j] = d[j]
        zp = evaluate(u0 + e)
        if zp.shape != z0.shape:
            raise ValueError("z_of_u returned outputs of varying length")
        n_eval += 1
        if central:
            zm = evaluate(u0 - e)
            n_eval += 1
            cols.append((zp - zm) / (2 * d[j]))
        else:
            cols.append((zp - z0) / d[j])
    return Identification(T=np.column_stack(cols), z0=z0, u0=u0, delta=d, n_evaluations=n_eval,
                          wall_time=time.perf_counter() - t0)


# -- gain and optimal input (Eq. 9.7 / 3.5) -------------------------------------------------------
def _hessian_factor(T, W1, W2):
    T = _as_matrix(T)
    nz, nu = T.shape
    W1 = _weight(W1, nz, "W1", allow_zero=False)
    W2 = _weight(W2, nu, "W2", allow_zero=True)
    H = T.T @ W1 @ T + W2
    try:
        c = cho_factor(H)
    except LinAlgError:
        raise ValueError("Tᵀ W1 T + W2 is singular: T is rank-deficient in the weighted outputs and "
                         "W2 does not regularise it (increase W2 or add outputs)") from None
    # Cholesky succeeds on numerically indefinite matrices that are nearly singular; guard.
    if np.linalg.cond(H) > 1e14:
        raise ValueError(f"Tᵀ W1 T + W2 is ill-conditioned (cond = {np.linalg.cond(H):.2e})")
    return T, W1, W2, c


def optimal_gain(T, W1=1.0, W2=0.0) -> np.ndarray:
    """Controller gain T̄ = −(Tᵀ W1 T + W2)⁻¹ Tᵀ W1 (Eq. 9.7b, Eq. 3.5).

    Parameters
    ----------
    T : (n_z, n_u) array_like
    W1 : scalar, (n_z,) or (n_z, n_z)
        Output weight, symmetric positive semi-definite, not zero.  Scalar means ``W1 · I``.
    W2 : scalar, (n_u,) or (n_u, n_u)
        Input weight, symmetric positive semi-definite.

    Returns
    -------
    (n_u, n_z) ndarray
    """
    T, W1, _, c = _hessian_factor(T, W1, W2)
    return -cho_solve(c, T.T @ W1)


def optimal_input(T, z0, W1=1.0, W2=0.0, u0=None) -> np.ndarray:
    """Minimiser of J = zᵀW1z + uᵀW2u with z = z0 + T (u − u0) (Eq. 9.7a, Eq. 3.5).

    ``u* = T̄ (z0 − T u0)``; with ``u0 = None`` (zero) this is Eq. 9.7a, ``u* = T̄ z0``.
    """
    T = _as_matrix(T)
    z0 = _as_vector(z0, "z0")
    if z0.size != T.shape[0]:
        raise ValueError(f"z0 has length {z0.size}, T has {T.shape[0]} rows")
    u0 = np.zeros(T.shape[1]) if u0 is None else _as_vector(u0, "u0")
    if u0.size != T.shape[1]:
        raise ValueError(f"u0 has length {u0.size}, T has {T.shape[1]} columns")
    return optimal_gain(T, W1, W2) @ (z0 - T @ u0)


def objective(u, T, z0, W1=1.0, W2=0.0, u0=None) -> float:
    """J(u) = zᵀW1z + uᵀW2u of the linear model z = z0 + T (u − u0) (Eq. 9.5)."""
    T = _as_matrix(T)
    u = _as_vector(u, "u")
    u0 = np.zeros_like(u) if u0 is None else _as_vector(u0, "u0")
    W1 = _weight(W1, T.shape[0], "W1", allow_zero=False)
    W2 = _weight(W2, T.shape[1], "W2", allow_zero=True)
    z = np.asarray(z0, float) + T @ (u - u0)
    return float(z @ W1 @ z + u @ W2 @ u)


# -- scaling down (Eq. 9.10) ----------------------------------------------------------------------
def single_harmonic_peak(u) -> float:
    """max_t |u_c cos nΩt + u_s sin nΩt| = √(u_c² + u_s²) for one harmonic (the seed's |u_2Ω|)."""
    u = _as_vector(u, "u")
    if u.size != 2:
        raise ValueError(f"a single harmonic has 2 coefficients, got {u.size}")
    return float(np.hypot(u[0], u[1]))


def grid_peak(harmonics, n_inputs: int = 1, n_grid: int | None = None, refine: bool = True) -> Callable:
    """Callable giving max over inputs of max_t |u_i(t)| for multi-harmonic inputs.

    ``u`` is the concatenation of ``n_inputs`` coefficient blocks, each ordered as in
    :mod:`periodic_ocp.core.fourier` for ``harmonics``.  The maximum is taken on a uniform grid of
    ``n_grid`` points per period (default 64 × highest harmonic) and, with ``refine``, polished by a
    bounded scalar search around the best grid point, so it is exact to ~1e-10 rather than to the
    grid's O((π n / n_grid)²).
    """
    harmonics = list(harmonics)
    nc = n_coefficients(harmonics)
    if n_inputs < 1:
        raise ValueError("n_inputs must be >= 1")
    nmax = max(max(harmonics), 1)
    n_grid = int(n_grid or 64 * nmax)
    if n_grid < 4 * nmax:
        raise ValueError(f"n_grid = {n_grid} is too coarse for harmonic {nmax}")
    t = 2 * np.pi * np.arange(n_grid) / n_grid
    E = harmonic_basis(harmonics, t)
    h = 2 * np.pi / n_grid

    def peak(u) -> float:
        u = _as_vector(u, "u")
        if u.size != nc * n_inputs:
            raise ValueError(f"u must have {nc * n_inputs} coefficients, got {u.size}")
        best = 0.0
        for c in u.reshape(n_inputs, nc):
            vals = np.abs(E @ c)
            i = int(np.argmax(vals))
            m = float(vals[i])
            if refine and m > 0:
                r = minimize_scalar(lambda s: -abs(float(harmonic_basis(harmonics, [s])[0] @ c)),
                                    bounds=(t[i] - h, t[i] + h), method="bounded",
                                    options={"xatol": 1e-12})
                m = max(m, -float(r.fun))
            best = max(best, m)
        return best

    return peak


def scale_to_limit(u, peak: Callable = single_harmonic_peak, limit: float = 1.0) -> np.ndarray:
    """"Scaling down" of the frequency-domain input to the device limit (Eq. 9.10).

    Returns ``u · limit / peak(u)`` when ``peak(u) > limit``, else ``u`` unchanged (a copy).

    Parameters
    ----------
    u : (n_u,) array_like
    peak : callable
        ``peak(u) -> max_t |u(t)|`` (see :func:`single_harmonic_peak`, :func:`grid_peak`).
    limit : float
        Positive bound on |u(t)| (1 in the seed, Eq. 9.9).
    """
    u = _as_vector(u, "u")
    if not (np.isfinite(limit) and limit > 0):
        raise ValueError(f"limit must be positive and finite, got {limit}")
    pk = float(peak(u))
    if not (np.isfinite(pk) and pk >= 0):
        raise ValueError(f"peak(u) must be finite and non-negative, got {pk}")
    return u * (limit / pk) if pk > limit else u.copy()


# -- the complete open-loop controller -------------------------------------------------------------
@dataclass
class TMatrixResult:
    """Open-loop T-matrix controller (Fig. 9.3): identification, Eq. 9.7 input, scaling (Eq. 9.10).

    Attributes
    ----------
    u : ndarray
        Applied input (scaled if a limit was given).
    u_unscaled : ndarray
        Eq. 9.7a input before scaling.
    scale : float
        Factor applied, ``u = scale · u_unscaled`` (1 when within the limit).
    gain : ndarray
        T̄ of Eq. 9.7b.
    identification : Identification
    z_predicted : ndarray
        Linear-model prediction ``z0 + T (u − u0)``.
    z_achieved : ndarray or None
        ``z_of_u(u)`` when ``verify=True`` (one more plant evaluation).
    n_evaluations : int
        Plant evaluations in total.
    wall_time : float
        Seconds, identification included.
    """

    u: np.ndarray
    u_unscaled: np.ndarray
    scale: float
    gain: np.ndarray
    identification: Identification
    z_predicted: np.ndarray
    z_achieved: np.ndarray | None = None
    n_evaluations: int = 0
    wall_time: float = 0.0
    info: dict = field(default_factory=dict)
    history: list = field(default_factory=list)
    status: int = 0
    message: str = "T-matrix input computed"

    # scipy.optimize.OptimizeResult names
    @property
    def x(self) -> np.ndarray:
        return self.u

    @property
    def nfev(self) -> int:
        return self.n_evaluations

    @property
    def success(self) -> bool:
        return self.status == 0

    @property
    def T(self) -> np.ndarray:
        return self.identification.T

    @property
    def z0(self) -> np.ndarray:
        return self.identification.z0


def tmatrix_control(z_of_u: Callable, u0, delta, W1=1.0, W2=0.0, *, peak: Callable | None = None,
                    limit: float | None = None, scale: Callable | None = None, iterations: int = 1,
                    relinearise: bool = True, central: bool = False, verify: bool = True,
                    scale_iterates: bool = False) -> TMatrixResult:
    """The T-matrix controller on a plant ``z_of_u(u) -> z``: identify (Eq. 9.12 / 3.3), solve Eq. 9.7
    (3.5), optionally iterate, scale to the limits (Eq. 9.10).  The one implementation used by the
    isolator, the semi-active rotor and the flap rotor.

    ``iterations`` > 1: apply ``u``, then solve Eq. 9.7 again about it (``u = T̄ (z(u) − T u) ``,
    identifying T again about ``u`` when ``relinearise``).  Limits: ``peak`` with ``limit`` scales by
    ``limit / peak(u)`` (one-sided, ``|u(t)| ≤ limit``, :func:`scale_to_limit`); ``scale(u) -> (u_scaled,
    factor)`` any other rule, e.g. :func:`scale_to_bounds` for two-sided bounds on several signals.
    ``verify``: evaluate the plant once more at the applied input (``z_achieved``).

    Parameters
    ----------
    z_of_u : callable
        The plant, ``u (n,) -> z (m,)`` (e.g. the 4/rev hub-load cos/sin coefficients of a trimmed
        periodic response).
    u0 : array_like, shape (n,)
        Input about which T is identified (usually zero: the uncontrolled rotor).
    delta : float or array_like, shape (n,)
        Perturbation of each input for the identification (Eq. 3.3 / 9.12).
    W1, W2 : float or ndarray
        Output and input weights of J = zᵀW1z + uᵀW2u (Eq. 3.4 / 9.6).
    peak, limit : callable and float, optional
        One-sided scaling: ``u ← u · limit / peak(u)`` when ``peak(u) > limit`` (Eq. 9.10).
    scale : callable, optional
        ``scale(u) -> (u_scaled, factor)``, any other limit rule (:func:`scale_to_bounds`).
    iterations : int
        Controller updates (1: the seed's one-step controller).
    relinearise : bool
        Identify T again about each new input.
    central : bool
        Central instead of forward differences in the identification.
    verify : bool
        Evaluate the plant at the applied input (``z_achieved``).
    scale_iterates : bool
        Apply the limit rule to every iterate before the plant sees it (a plant that cannot take an
        input beyond its limits, e.g. a voltage-driven actuator; the feedback form then acts on the
        input actually applied).

    Returns
    -------
    TMatrixResult
        ``u`` (applied), ``u_unscaled``, ``scale``, ``gain`` T̄, ``identification``, ``z_predicted``,
        ``z_achieved``, ``n_evaluations``, ``wall_time``.

    Examples
    --------
    On a linear plant z = z0 + T u the one-step controller with W2 = 0 cancels z exactly:

    >>> import numpy as np, periodic_ocp as po
    >>> T, z0 = np.array([[2.0, 0.5], [0.0, 1.0]]), np.array([1.0, -1.0])
    >>> r = po.tmatrix_control(lambda u: z0 + T @ u, np.zeros(2), 1e-3)
    >>> np.allclose(r.u, np.linalg.solve(T, -z0)), np.allclose(r.z_achieved, 0.0)
    (True, True)
    """
    t0 = time.perf_counter()
    if (peak is None) != (limit is None):
        raise ValueError("give both peak and limit to scale, or neither")
    if scale is not None and peak is not None:
        raise ValueError("give either peak/limit or scale, not both")
    if int(iterations) < 1:
        raise ValueError(f"iterations must be >= 1, got {iterations}")
    calls = [0]

    def plant(u):
        calls[0] += 1
        return z_of_u(u)

    u = _as_vector(u0, "u0").copy()
    ident, history = None, []
    for k in range(int(iterations)):
        if ident is None or relinearise:
            ident = identify_by_perturbation(plant, u, delta, central=central)
        z_now = np.asarray(plant(u), float) if k else ident.z0
        u = optimal_input(ident.T, z_now, W1, W2, u0=u)
        if scale_iterates and k < int(iterations) - 1:
            u = _apply_limits(u, peak, limit, scale)
        history.append(u.copy())
    gain = optimal_gain(ident.T, W1, W2)
    u_raw = u
    if scale is not None:
        u, factor = scale(u_raw)
        factor = float(factor)
    else:
        u = u_raw.copy() if limit is None else scale_to_limit(u_raw, peak, limit)
        nrm = np.linalg.norm(u_raw)
        factor = float(np.linalg.norm(u) / nrm) if nrm > 0 else 1.0
    z_pred = ident.z0 + ident.T @ (u - ident.u0)
    z_ach = None
    if verify:
        z_ach = np.asarray(plant(u), dtype=float)
    return TMatrixResult(u=u, u_unscaled=u_raw, scale=factor, gain=gain, identification=ident,
                         z_predicted=z_pred, z_achieved=z_ach, n_evaluations=calls[0],
                         wall_time=time.perf_counter() - t0, history=history)


def _apply_limits(u, peak, limit, scale) -> np.ndarray:
    if scale is not None:
        return np.asarray(scale(u)[0], float)
    return u.copy() if limit is None else scale_to_limit(u, peak, limit)


def scale_to_bounds(u, signals, n_grid: int = 4096, period: float = 2 * np.pi) -> tuple[np.ndarray, float]:
    """"Scaling down" (Eq. 9.10, §9.2.2) of all inputs by one factor so that every signal lies within
    its one- or two-sided bounds.

    ``signals``: one ``(n_params, evaluate, lower, upper)`` per consecutive block of ``u``, with
    ``evaluate(coef, t) -> values`` the signal (e.g. m(ψ) of a harmonic modulation) and ``lower`` /
    ``upper`` its bounds (±inf: none).  The extremes are located on an ``n_grid`` grid and refined by
    a bounded scalar search, so the scaled input touches its limit without exceeding it.  Returns
    ``(u_scaled, factor)``.
    """
    u = _as_vector(u, "u")
    s, k0 = 1.0, 0
    t = period * np.arange(n_grid) / n_grid
    h = period / n_grid
    for n_params, evaluate, lower, upper in signals:
        coef = u[k0:k0 + n_params]
        k0 += n_params
        m = evaluate(coef, t)
        for sign, bound in ((1.0, upper), (-1.0, lower)):
            if not np.isfinite(bound):
                continue
            k = int(np.argmax(sign * m))
            r = minimize_scalar(lambda x: -sign * evaluate(coef, [x])[0], bounds=(t[k] - h, t[k] + h),
                                method="bounded", options={"xatol": 1e-12})
            extreme = sign * max(sign * m[k], -r.fun)  # the signed extreme value of the signal
            if (sign > 0 and extreme > bound) or (sign < 0 and extreme < bound):
                s = min(s, bound / extreme)
    if k0 != u.size:
        raise ValueError(f"the signals take {k0} coefficients, u has {u.size}")
    return u * s, s
