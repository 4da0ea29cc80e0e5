"""Design of experiments and response-surface placement: CCD, quadratic surfaces, Pareto fronts.

Rotor-agnostic (numpy/scipy only).  The method is the flap paper's (seed 001, Sec. V–VI):

* Design variables scaled so that the move limits are ``±alpha`` about their centre (Table 2:
  0.59–0.71 R ↔ x1 = ∓1.414, 0.77–0.89 R ↔ x2 = ∓1.414).  Our reading of the text: the map is
  linear, ``r = centre + x·(upper − lower)/(2·alpha)`` (0.0424 R per unit); it reproduces every
  station the paper prints (e.g. x2 = −0.352 → 81.5 %R, x1 = −0.334 → 63.6 %R), whereas the
  alternative 0.04 R per unit gives 81.6 and 63.7.
* The central composite design (Sec. V.A, Fig. 3): 2^k factorial points at ±1, 2k axial points at
  ±alpha, and centre points (one: the analysis is deterministic).  alpha = (2^k)^(1/4) makes it
  rotatable (prediction variance a function of the radius only); the paper's alpha = 1.414 is that
  value for k = 2, rounded.
* Second-order surfaces (Eq. 15–16) ``f = A0 + Σ Ai xi + Σ_{i<=j} Aij xi xj`` by least squares.
* Stationary point ``∇f = 0`` with the Hessian eigenvalues and the verdict (Sec. VI.B).
* Exhaustive search on a fine grid inside the move limits.  The paper's region is the **box** of
  Eq. 14 (independent bounds on x1 and x2, the rectangle of Fig. 2): its configuration C,
  (x1, x2) = (−0.334, −1.414), lies at radius 1.453 > 1.414, outside the rotatable circle, so only
  the box contains it.  ``region="circle"`` is offered for comparison.
* The Pareto front of two surfaces on that grid (non-dominated filter, Fig. 8–9), configurations A
  (min of the first objective), B (min of the second) and the trade-off C.  The paper's rule for C
  (Sec. VI.C, "a jump to the left … owing to the discontinuity"): our reading is that C is the end
  point, on B's side, of the largest discontinuity of the front — the least-vibration design of the
  branch that starts at B.  With Eq. 17 this gives (−0.337, −1.414), F = (0.733, 1.269), as printed.
  When the front has no such gap (the true flap rotor's), C falls back to the front's knee (ours:
  the point nearest the utopia point in range-normalised objectives); ``rule`` records which.
* The model's Hessian by central differences, to check the surfaces' verdicts (beyond the paper);
  the ε-constraint front drivers are in :mod:`periodic_ocp.core.epsilon_front`.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import numpy as np
from scipy.optimize import minimize

__all__ = [
    "MoveLimits", "central_composite", "rotatable_alpha", "quadratic_basis", "coefficient_names",
    "QuadraticSurface", "SurfaceFit", "StationaryPoint", "fit_quadratic", "prediction_variance",
    "classify_hessian", "design_grid", "minimize_in_region", "pareto_mask", "dominated_by", "FrontGap",
    "largest_front_gap", "front_knee", "KNEE_RULE", "Configuration", "PlacementRSM", "analyse_placement",
    "finite_difference_hessian",
]


# -- design variables ------------------------------------------------------------------------------
@dataclass(frozen=True)
class MoveLimits:
    """Physical move limits and their scaling to ``[-alpha, alpha]`` (seed 001 Table 2, Eq. 14).

    ``r = centre + x * unit`` with ``centre = (lower + upper)/2`` and
    ``unit = (upper - lower)/(2 alpha)``.
    """

    lower: tuple[float, ...]
    upper: tuple[float, ...]
    alpha: float = 1.414

    def __post_init__(self):
        lo, up = np.asarray(self.lower, float), np.asarray(self.upper, float)
        if lo.ndim != 1 or lo.shape != up.shape or lo.size == 0:
            raise ValueError(f"move limits: lower and upper must be equal-length vectors, got "
                             f"{self.lower!r} and {self.upper!r}")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(up))):
            raise ValueError("move limits: lower/upper must be finite")
        bad = np.nonzero(~(up > lo))[0]
        if bad.size:
            i = int(bad[0])
            raise ValueError(f"move limits: upper[{i}] = {up[i]} must exceed lower[{i}] = {lo[i]}")
        if not (math.isfinite(self.alpha) and self.alpha > 0):
            raise ValueError(f"move limits: alpha must be > 0, got {self.alpha}")
        object.__setattr__(self, "lower", tuple(float(v) for v in lo))
        object.__setattr__(self, "upper", tuple(float(v) for v in up))

    @property
    def k(self) -> int:
        return len(self.lower)

    @property
    def centre(self) -> np.ndarray:
        return 0.5 * (np.asarray(self.lower) + np.asarray(self.upper))

    @property
    def unit(self) -> np.ndarray:
        """Physical length of one scaled unit (0.06/1.414 = 0.0424 R for Table 2)."""
        return (np.asarray(self.upper) - np.asarray(self.lower)) / (2.0 * self.alpha)

    def to_physical(self, x) -> np.ndarray:
        return self.centre + np.asarray(x, float) * self.unit

    def to_scaled(self, r) -> np.ndarray:
        return (np.asarray(r, float) - self.centre) / self.unit


def rotatable_alpha(k: int) -> float:
    """Axial distance of the rotatable CCD with a full factorial, ``(2^k)^(1/4)`` (Myers–Montgomery)."""
    return float(2.0 ** (k / 4.0))


def central_composite(k: int = 2, alpha: float = 1.414, n_centre: int = 1) -> np.ndarray:
    """The central composite design in scaled variables, shape ``(n_centre + 2k + 2^k, k)``.

    Order (for k = 2 the row order of seed 001 Tables 3–4): centre points; axial points, the last
    variable first, ``+alpha`` before ``-alpha``; factorial points in lexicographic order of
    ``(-1, +1)``.
    """
    if k < 1:
        raise ValueError(f"central_composite: k must be >= 1, got {k}")
    if not (alpha > 0):
        raise ValueError(f"central_composite: alpha must be > 0, got {alpha}")
    if n_centre < 0:
        raise ValueError(f"central_composite: n_centre must be >= 0, got {n_centre}")
    rows = [np.zeros(k) for _ in range(n_centre)]
    for i in reversed(range(k)):
        for s in (+1.0, -1.0):
            e = np.zeros(k)
            e[i] = s * alpha
            rows.append(e)
    rows += [np.array(p, float) for p in itertools.product((-1.0, 1.0), repeat=k)]
    return np.array(rows)


# -- quadratic surfaces ----------------------------------------------------------------------------
def _pairs(k: int) -> list[tuple[int, int]]:
    return [(i, j) for i in range(k) for j in range(i, k)]


def coefficient_names(k: int) -> list[str]:
    """``A0, A1..Ak, A11, A12, …, Akk`` (Eq. 16 for k = 2: A0 A1 A2 A11 A12 A22)."""
    return ["A0"] + [f"A{i + 1}" for i in range(k)] + [f"A{i + 1}{j + 1}" for i, j in _pairs(k)]


def quadratic_basis(X) -> np.ndarray:
    """Regressors of Eq. 15 for points ``X`` of shape ``(n, k)``: ``[1, xi, xi xj (i<=j)]``."""
    X = np.atleast_2d(np.asarray(X, float))
    k = X.shape[1]
    cols = [np.ones(len(X))] + [X[:, i] for i in range(k)] + [X[:, i] * X[:, j] for i, j in _pairs(k)]
    return np.column_stack(cols)


def classify_hessian(eigenvalues, rtol: float = 1e-9) -> str:
    """``"minimum"`` (all > 0), ``"maximum"`` (all < 0), ``"saddle"`` (mixed) or ``"degenerate"``."""
    lam = np.asarray(eigenvalues, float)
    tol = rtol * max(1.0, float(np.max(np.abs(lam))))
    if np.any(np.abs(lam) <= tol):
        return "degenerate"
    if np.all(lam > 0):
        return "minimum"
    if np.all(lam < 0):
        return "maximum"
    return "saddle"


@dataclass(frozen=True)
class StationaryPoint:
    """Where ``∇f = 0``: the point, value, Hessian eigenvalues (ascending) and the verdict."""

    x: np.ndarray
    value: float
    eigenvalues: np.ndarray
    kind: str
    inside: bool | None = None  # inside the move limits, when they were given


@dataclass(frozen=True)
class QuadraticSurface:
    """``f(x) = A0 + Σ Ai xi + Σ_{i<=j} Aij xi xj`` (seed 001 Eq. 15; Eq. 16 for k = 2)."""

    coefficients: np.ndarray

    def __post_init__(self):
        c = np.asarray(self.coefficients, float).ravel()
        k = (math.isqrt(8 * c.size + 1) - 3) // 2  # p = (k+1)(k+2)/2
        if k < 1 or (k + 1) * (k + 2) // 2 != c.size:
            raise ValueError(f"quadratic surface: {c.size} coefficients is not (k+1)(k+2)/2 for any k")
        if not np.all(np.isfinite(c)):
            raise ValueError("quadratic surface: coefficients must be finite")
        object.__setattr__(self, "coefficients", c)

    @classmethod
    def from_dict(cls, d: Mapping[str, float]) -> "QuadraticSurface":
        """From ``{"A0": …, "A1": …, …}``; every name of :func:`coefficient_names` is required."""
        for k in range(1, 10):
            names = coefficient_names(k)
            if len(names) == len(d):
                missing = [n for n in names if n not in d]
                if missing:
                    raise ValueError(f"quadratic surface: coefficient {missing[0]} is missing")
                return cls(np.array([float(d[n]) for n in names]))
        raise ValueError(f"quadratic surface: {len(d)} coefficients is not (k+1)(k+2)/2 for any k")

    @property
    def k(self) -> int:
        return (math.isqrt(8 * self.coefficients.size + 1) - 3) // 2

    def as_dict(self) -> dict[str, float]:
        return dict(zip(coefficient_names(self.k), map(float, self.coefficients)))

    def __call__(self, X) -> np.ndarray | float:
        X = np.asarray(X, float)
        if X.ndim == 0 or X.shape[-1] != self.k:
            raise ValueError(f"quadratic surface: points need {self.k} coordinates, got shape {X.shape}")
        flat = X.reshape(-1, self.k)
        out = quadratic_basis(flat) @ self.coefficients
        return float(out[0]) if X.ndim == 1 else out.reshape(X.shape[:-1])

    @property
    def linear(self) -> np.ndarray:
        return self.coefficients[1:1 + self.k].copy()

    def hessian(self) -> np.ndarray:
        """Constant Hessian: ``2 Aii`` on the diagonal, ``Aij`` off it."""
        H = np.zeros((self.k, self.k))
        for c, (i, j) in zip(self.coefficients[1 + self.k:], _pairs(self.k)):
            if i == j:
                H[i, i] = 2.0 * c
            else:
                H[i, j] = H[j, i] = c
        return H

    def gradient(self, x) -> np.ndarray:
        return self.linear + self.hessian() @ np.asarray(x, float)

    def stationary_point(self, limits_alpha: float | None = None, region: str = "box") -> StationaryPoint:
        """Solve ``H x = −b``; ``inside`` is checked against ``[-alpha, alpha]`` (box) or radius alpha."""
        H = self.hessian()
        lam = np.linalg.eigvalsh(H)
        kind = classify_hessian(lam)
        if kind == "degenerate":
            raise ValueError(f"quadratic surface: singular Hessian (eigenvalues {lam}), no unique "
                             "stationary point")
        x = np.linalg.solve(H, -self.linear)
        inside = None
        if limits_alpha is not None:
            inside = bool(_in_region(x[None, :], limits_alpha, region)[0])
        return StationaryPoint(x=x, value=float(self(x)), eigenvalues=lam, kind=kind, inside=inside)


@dataclass(frozen=True)
class SurfaceFit:
    """A least-squares fit of Eq. 15 to data, with its quality measures.

    ``errors_percent`` is ``100 (f(x_i) − y_i)/y_i``, the sign convention of seed 001 Tables 3–4
    (e.g. row 2 of Table 3: (0.5598 − 0.5645)/0.5645 = −0.83 %).  ``press_rms`` is the root mean
    square leave-one-out residual ``e_i/(1 − h_ii)`` over the points with leverage below one (a point
    of leverage one, like the centre of the k = 2 rotatable CCD, is fitted exactly and cannot be
    left out); ``leverage`` is the hat-matrix diagonal.
    """

    surface: QuadraticSurface
    X: np.ndarray
    y: np.ndarray
    predicted: np.ndarray
    r2: float
    r2_adj: float
    leverage: np.ndarray
    press_rms: float

    @property
    def residuals(self) -> np.ndarray:
        return self.y - self.predicted

    @property
    def errors_percent(self) -> np.ndarray:
        return 100.0 * (self.predicted - self.y) / self.y

    @property
    def error_mean_percent(self) -> float:
        return float(np.mean(self.errors_percent))

    @property
    def error_std_percent(self) -> float:
        """Sample standard deviation (n − 1) of the percentage errors."""
        return float(np.std(self.errors_percent, ddof=1))


def fit_quadratic(X, y) -> SurfaceFit:
    """Least-squares second-order surface (Eq. 15) through ``(X, y)``; ``n >= p`` and full rank."""
    X = np.atleast_2d(np.asarray(X, float))
    y = np.asarray(y, float).ravel()
    if X.shape[0] != y.size:
        raise ValueError(f"fit_quadratic: {X.shape[0]} points but {y.size} responses")
    if not (np.all(np.isfinite(X)) and np.all(np.isfinite(y))):
        raise ValueError("fit_quadratic: points and responses must be finite")
    M = quadratic_basis(X)
    n, p = M.shape
    if n < p:
        raise ValueError(f"fit_quadratic: {n} points cannot determine {p} coefficients")
    coef, _, rank, _ = np.linalg.lstsq(M, y, rcond=None)
    if rank < p:
        raise ValueError(f"fit_quadratic: the design is rank {rank} < {p}; the coefficients are not "
                         "identifiable")
    pred = M @ coef
    ss_res = float(np.sum((y - pred) ** 2))
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0 else 1.0
    r2_adj = 1.0 - (1.0 - r2) * (n - 1) / (n - p) if n > p else float("nan")
    Q, _ = np.linalg.qr(M)
    h = np.sum(Q ** 2, axis=1)
    free = h < 1 - 1e-6  # leverage one (the centre of the k = 2 rotatable CCD): no leave-one-out
    loo = (y - pred)[free] / (1 - h[free])
    press = float(np.sqrt(np.mean(loo ** 2))) if loo.size else float("nan")
    return SurfaceFit(surface=QuadraticSurface(coef), X=X, y=y, predicted=pred, r2=r2, r2_adj=r2_adj,
                      leverage=h, press_rms=press)


def prediction_variance(design, X) -> np.ndarray:
    """Scaled prediction variance ``x_bᵀ (MᵀM)⁻¹ x_b`` of the quadratic fit on ``design`` (σ² = 1)."""
    M = quadratic_basis(design)
    G = np.linalg.inv(M.T @ M)
    B = quadratic_basis(X)
    return np.einsum("ij,jk,ik->i", B, G, B)


# -- search inside the move limits -----------------------------------------------------------------
def _in_region(X: np.ndarray, alpha: float, region: str) -> np.ndarray:
    if region == "box":
        return np.all(np.abs(X) <= alpha * (1 + 1e-12), axis=-1)
    if region == "circle":
        return np.sum(X ** 2, axis=-1) <= alpha ** 2 * (1 + 1e-12)
    raise ValueError(f"region must be 'box' or 'circle', got {region!r}")


def design_grid(k: int, alpha: float, n: int = 401, region: str = "box") -> np.ndarray:
    """All points of an ``n^k`` grid on ``[-alpha, alpha]^k`` inside the region, shape ``(m, k)``."""
    if n < 2:
        raise ValueError(f"design_grid: n must be >= 2, got {n}")
    g = np.linspace(-alpha, alpha, n)
    X = np.stack(np.meshgrid(*([g] * k), indexing="ij"), axis=-1).reshape(-1, k)
    return X[_in_region(X, alpha, region)]


def minimize_in_region(f: Callable, grid: np.ndarray, alpha: float, region: str = "box",
                       polish: bool = True) -> tuple[np.ndarray, float]:
    """Exhaustive search of ``f`` (vectorised over rows) on ``grid``, then a local polish.

    The polish is scipy ``minimize`` (L-BFGS-B with the box bounds; SLSQP with ``|x|² <= alpha²``
    for the circle) from the best grid point; it is kept only if it improves on the grid value.
    """
    vals = np.asarray(f(grid), float)
    i = int(np.argmin(vals))
    x, v = grid[i].copy(), float(vals[i])
    if polish:
        fun = lambda z: float(np.asarray(f(z[None, :]), float)[0])
        if region == "box":
            res = minimize(fun, x, method="L-BFGS-B", bounds=[(-alpha, alpha)] * grid.shape[1],
                           options={"ftol": 1e-15, "gtol": 1e-12})
        else:
            res = minimize(fun, x, method="SLSQP", options={"ftol": 1e-15},
                           constraints=[{"type": "ineq", "fun": lambda z: alpha ** 2 - z @ z}])
        if res.fun < v and bool(_in_region(res.x[None, :], alpha, region)[0]):
            x, v = np.asarray(res.x, float), float(res.fun)
    return x, v


def pareto_mask(F) -> np.ndarray:
    """Non-dominated rows of ``F`` (``(n, m)``, every objective minimised).

    A row is dominated if another is ``<=`` in every objective and ``<`` in one.  Two objectives:
    sort by (f1, f2) and keep the running minimum of f2 (O(n log n)); more objectives: pairwise.
    """
    F = np.asarray(F, float)
    if F.ndim != 2 or F.shape[0] == 0:
        raise ValueError(f"pareto_mask: expected an (n, m) array, got shape {F.shape}")
    n, m = F.shape
    keep = np.zeros(n, bool)
    if m == 1:
        keep[F[:, 0] == F[:, 0].min()] = True
        return keep
    if m == 2:
        order = np.lexsort((F[:, 1], F[:, 0]))
        best2 = np.inf
        last = None  # the last kept objective pair (exact duplicates of it are kept too)
        for idx in order:
            f1, f2 = F[idx]
            if f2 < best2:
                keep[idx] = True
                best2, last = f2, (f1, f2)
            elif last is not None and f1 == last[0] and f2 == last[1]:
                keep[idx] = True
        return keep
    for i in range(n):
        le = np.all(F <= F[i], axis=1)
        lt = np.any(F < F[i], axis=1)
        keep[i] = not np.any(le & lt)
    return keep


def dominated_by(F, G) -> np.ndarray:
    """Rows of ``F`` dominated by some row of ``G`` (all objectives minimised), e.g. ε-constraint
    points against the CCD evaluations."""
    F, G = np.atleast_2d(np.asarray(F, float)), np.atleast_2d(np.asarray(G, float))
    if F.shape[1] != G.shape[1]:
        raise ValueError(f"dominated_by: {F.shape[1]} objectives against {G.shape[1]}")
    le = np.all(G[None, :, :] <= F[:, None, :], axis=2)
    lt = np.any(G[None, :, :] < F[:, None, :], axis=2)
    return np.any(le & lt, axis=1)


@dataclass(frozen=True)
class FrontGap:
    """The largest jump between neighbours of a two-objective front sorted by the first objective."""

    size: float          # Euclidean distance in objective space
    median_step: float   # median neighbour distance along the front (the grid's resolution)
    extent: float        # diagonal of the front's bounding box
    before: int          # index (into the sorted front) of the low-f1 side of the gap
    after: int           # index of the high-f1 side


def largest_front_gap(front_F: np.ndarray) -> FrontGap:
    """The largest neighbour distance of ``front_F`` (rows sorted by the first objective)."""
    d = np.hypot(np.diff(front_F[:, 0]), np.diff(front_F[:, 1]))
    if d.size == 0:
        raise ValueError("largest_front_gap: the front has a single point")
    j = int(np.argmax(d))
    return FrontGap(size=float(d[j]), median_step=float(np.median(d)),
                    extent=float(np.hypot(*np.ptp(front_F[:, :2], axis=0))), before=j, after=j + 1)


# -- the paper's placement analysis ----------------------------------------------------------------
@dataclass(frozen=True)
class Configuration:
    """A named design: scaled ``x``, physical ``stations`` and the surfaces' predictions."""

    name: str
    x: np.ndarray
    stations: np.ndarray
    predicted: dict[str, float]
    rule: str

    def to_dict(self) -> dict:
        return {"x": [float(v) for v in self.x], "stations": [float(v) for v in self.stations],
                **{f"{k}_rsm": float(v) for k, v in self.predicted.items()}, "rule": self.rule}


@dataclass
class PlacementRSM:
    """Result of :func:`analyse_placement` (seed 001 Sec. VI.A–C)."""

    limits: MoveLimits
    names: tuple[str, str]
    fits: dict[str, SurfaceFit] | None
    surfaces: dict[str, QuadraticSurface]
    stationary: dict[str, StationaryPoint]
    configurations: dict[str, Configuration]
    grid: np.ndarray
    grid_values: np.ndarray          # (m, 2): both surfaces on the grid
    front: np.ndarray                # indices into grid, sorted by the first objective
    gap: FrontGap
    region: str

    def to_dict(self) -> dict:
        """JSON-ready: ``rsm`` (coefficients, R², stationary points), ``configurations``, ``front``."""
        rsm = {}
        for name in self.names:
            s, sp = self.surfaces[name], self.stationary[name]
            entry = {**s.as_dict(), "stationary": {
                "x": [float(v) for v in sp.x], "stations": [float(v) for v in self.limits.to_physical(sp.x)],
                "value": sp.value, "eigenvalues": [float(v) for v in sp.eigenvalues], "kind": sp.kind,
                "inside": sp.inside}}
            if self.fits is not None:
                f = self.fits[name]
                entry.update(r2=f.r2, r2_adj=f.r2_adj, press_rms=f.press_rms,
                             error_mean_percent=f.error_mean_percent,
                             error_std_percent=f.error_std_percent)
            rsm[name] = entry
        fx = self.grid[self.front]
        fv = self.grid_values[self.front]
        return {
            "rsm": rsm,
            "configurations": {k: c.to_dict() for k, c in self.configurations.items()},
            "front": [{"x": [float(a) for a in x], self.names[0]: float(v[0]), self.names[1]: float(v[1])}
                      for x, v in zip(fx, fv)],
            "front_gap": {"size": self.gap.size, "median_step": self.gap.median_step,
                          "extent": self.gap.extent},
            "region": self.region,
        }


def analyse_placement(surfaces: Mapping[str, QuadraticSurface] | None = None, *,
                      limits: MoveLimits, design=None, responses: Mapping[str, Sequence[float]] | None = None,
                      n_grid: int = 401, region: str = "box", min_gap_ratio: float = 10.0,
                      min_gap_fraction: float = 0.05, fallback: str | None = "knee") -> PlacementRSM:
    """Stationary points, configurations A/B/C and the Pareto front of two surfaces (Sec. VI).

    Give either ``surfaces`` (``{name: QuadraticSurface}``, two entries: vibration first, power
    second) or ``design`` (scaled points) with ``responses`` (``{name: values}``), which are fitted
    by :func:`fit_quadratic`.  A = the minimum of the first objective on the grid (polished), B = the
    minimum of the second, C = the end point on B's side of the largest gap of the front (our
    reading of Sec. VI.C).  The front counts as discontinuous when its largest gap exceeds both
    ``min_gap_ratio`` × the median step and ``min_gap_fraction`` × the front's extent (Eq. 17:
    740× and 21 %); otherwise the paper's rule is void and C is, with ``fallback="knee"`` (ours, not
    the paper's), the front's knee (:func:`front_knee`), or omitted with ``fallback=None``.  Each
    configuration's ``rule`` says which rule picked it.
    """
    if fallback not in ("knee", None):
        raise ValueError(f"analyse_placement: fallback must be 'knee' or None, got {fallback!r}")
    fits = None
    if surfaces is None:
        if design is None or responses is None:
            raise ValueError("analyse_placement: give surfaces, or design and responses")
        fits = {k: fit_quadratic(design, v) for k, v in responses.items()}
        surfaces = {k: f.surface for k, f in fits.items()}
    if len(surfaces) != 2:
        raise ValueError(f"analyse_placement: expected two objectives, got {list(surfaces)}")
    names = tuple(surfaces)
    for nm in names:
        if surfaces[nm].k != limits.k:
            raise ValueError(f"analyse_placement: surface {nm} has {surfaces[nm].k} variables, "
                             f"the move limits {limits.k}")
    a = limits.alpha
    stationary = {nm: surfaces[nm].stationary_point(a, region) for nm in names}
    grid = design_grid(limits.k, a, n_grid, region)
    vals = np.column_stack([surfaces[nm](grid) for nm in names])

    def config(label, x, rule):
        return Configuration(label, x, limits.to_physical(x), {nm: float(surfaces[nm](x)) for nm in names}, rule)

    configs = {}
    for label, nm in (("A", names[0]), ("B", names[1])):
        x, _ = minimize_in_region(surfaces[nm], grid, a, region)
        configs[label] = config(label, x, f"minimum of {nm} inside the move limits")
    mask = pareto_mask(vals)
    idx = np.nonzero(mask)[0]
    front = idx[np.lexsort((vals[idx, 1], vals[idx, 0]))]
    gap = largest_front_gap(vals[front])
    if gap.size >= min_gap_ratio * gap.median_step and gap.size >= min_gap_fraction * gap.extent:
        configs["C"] = config("C", _branch_end(surfaces[names[0]], grid[front[gap.after]], a, region, n_grid),
                              f"end of the Pareto branch on {names[1]}'s side of the largest front gap")
    elif fallback == "knee":
        configs["C"] = config("C", grid[front[front_knee(vals[front])]].copy(), KNEE_RULE)
    return PlacementRSM(limits=limits, names=names, fits=fits, surfaces=dict(surfaces),
                        stationary=stationary, configurations=configs, grid=grid, grid_values=vals,
                        front=front, gap=gap, region=region)


#: ``rule`` of a configuration C picked by the fallback (the front has no gap for the paper's rule)
KNEE_RULE = ("knee (ours; the front has no gap for the paper's rule): the front point nearest the utopia "
             "point in objectives normalised to [0, 1] over the front")


def front_knee(front_F: np.ndarray) -> int:
    """Index of the knee of a two-objective front: the point nearest the utopia point (each
    objective's minimum over the front) after scaling each objective by its range over the front
    to [0, 1] (Euclidean distance).  A single point, or a front with no spread, is its own knee."""
    F = np.asarray(front_F, float)[:, :2]
    span = np.ptp(F, axis=0)
    span[span == 0] = 1.0
    Z = (F - F.min(axis=0)) / span
    return int(np.argmin(np.hypot(Z[:, 0], Z[:, 1])))


def _branch_end(f: QuadraticSurface, x_grid: np.ndarray, alpha: float, region: str, n_grid: int) -> np.ndarray:
    """Refine the grid's branch end: the end of a front branch at a gap is a local minimum of the first
    objective (else the branch would continue), so polish it locally; keep the grid point if the
    polish moves more than three grid steps (it left the branch)."""
    x, _ = minimize_in_region(f, x_grid[None, :], alpha, region)
    return x if np.max(np.abs(x - x_grid)) <= 3 * 2 * alpha / (n_grid - 1) else x_grid.copy()


# -- checks on the true model ----------------------------------------------------------------------
def finite_difference_hessian(evaluate: Callable[[np.ndarray], float], x0, step, *,
                              map: Callable = map) -> tuple[np.ndarray, np.ndarray, np.ndarray, str]:
    """Central-difference gradient and Hessian of a scalar ``evaluate(x)`` at ``x0``.

    Stencil: ``x0``, ``x0 ± h_i e_i`` and ``x0 ± h_i e_i ± h_j e_j`` (for k = 2 the nine points of a
    face-centred design), all independent, so ``map`` may be an executor's ``map``.  Second order
    accurate; exact for a quadratic.  Returns ``(gradient, hessian, eigenvalues, verdict)``.
    """
    x0 = np.asarray(x0, float)
    k = x0.size
    h = np.broadcast_to(np.asarray(step, float), (k,)).copy()
    if np.any(h <= 0):
        raise ValueError(f"finite_difference_hessian: steps must be > 0, got {h}")
    pts, keys = [x0], [()]
    for i in range(k):
        for s in (1, -1):
            e = x0.copy(); e[i] += s * h[i]
            pts.append(e); keys.append(((i, s),))
    for i, j in itertools.combinations(range(k), 2):
        for si, sj in itertools.product((1, -1), repeat=2):
            e = x0.copy(); e[i] += si * h[i]; e[j] += sj * h[j]
            pts.append(e); keys.append(((i, si), (j, sj)))
    vals = dict(zip(keys, (float(v) for v in map(evaluate, pts))))
    f0 = vals[()]
    g = np.array([(vals[((i, 1),)] - vals[((i, -1),)]) / (2 * h[i]) for i in range(k)])
    H = np.zeros((k, k))
    for i in range(k):
        H[i, i] = (vals[((i, 1),)] - 2 * f0 + vals[((i, -1),)]) / h[i] ** 2
    for i, j in itertools.combinations(range(k), 2):
        H[i, j] = H[j, i] = (vals[((i, 1), (j, 1))] - vals[((i, 1), (j, -1))]
                             - vals[((i, -1), (j, 1))] + vals[((i, -1), (j, -1))]) / (4 * h[i] * h[j])
    lam = np.linalg.eigvalsh(H)
    return g, H, lam, classify_hessian(lam)
