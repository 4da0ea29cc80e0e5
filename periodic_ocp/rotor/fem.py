"""Rotating-beam finite elements for flap, lag and torsion (seed §2.1.2, Eq. 2.3–2.7, Appendix B).

The seed's 11-DOF element (Eq. 2.3): Hermite-cubic flap w and lag v (value and slope at the two end
nodes) and quadratic torsion φ (three nodes: ends and midpoint).  Axial extension is neglected (the
seed: "the blade elastic extension is neglected"); the centrifugal tension enters as a known T(x).
Appendix B's matrices are lost in the text; they are rebuilt here from the linear part of the
Hodges–Dowell strain and kinetic energies (NASA TN D-7818), as in UMARC:

    U  = ½∫ [EIy (w_ζ″)² + EIz (v_η″)² + GJ φ′² + T (w′² + v′²)] dx
         − ½∫ m v² dx + ½∫ m (km2² − km1²) cos 2θ φ² dx                 (Ω = 1)
    T  = ½∫ m (ẇ² + v̇²) + m (km1² + km2²) φ̇² dx

with v_η = v cos θ + w sin θ, w_ζ = −v sin θ + w cos θ (bending about the principal axes of a
section at structural pitch θ, positive nose-up), so

    K_ww ∝ EIy cos²θ + EIz sin²θ,  K_vv ∝ EIz cos²θ + EIy sin²θ,  K_vw ∝ (EIz − EIy) sin θ cos θ,

T(x) = Ω²∫ₓ¹ m ξ dξ (ξ measured from the rotation axis, so the hub offset enters), the −m Ω² v term
is the in-plane centrifugal softening of lag, and the propeller moment m Ω²(km2² − km1²) cos 2θ φ
stiffens torsion.  Terms *not* modelled (assumptions, none needed to reproduce Tables 6.1–8.1 — see
RECONSTRUCTED_DATA.md): chordwise c.g./tension offsets, the trapeze term T k_A² φ′², precone,
non-linear (second-order) couplings.  Every integral is Gauss–Legendre with 6 points per element,
exact for T(x)H′H′ (degree 6) and every other polynomial integrand.

Conventions: nondimensional by m0, Ω, R; x radial, w up, v lead (direction of rotation), φ nose-up.

Global degrees of freedom (:class:`DofMap`) are ordered by family — all flap, then all lag, then all
torsion DOFs — with the cantilever root (node 0, at the hub offset) removed:

    [w1, w1′, w2, w2′, …, wN, wN′ | v1, v1′, …, vN, vN′ | φ(t1), φ(t2), …, φ(t2N)]

where node i (0…N) is the i-th element boundary and torsion node t (0…2N) is boundary node t/2
when t is even, the midpoint of element (t−1)/2 when t is odd.  Element-local matrices use the
seed's order (Eq. 2.3) {v1, v1′, v2, v2′, w1, w1′, w2, w2′, φ̂1, φ̂2, φ̂3}.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .properties import BladeProperties

__all__ = [
    "DofMap", "BladeFEM", "assemble", "element_matrices", "element_elastic",
    "hermite", "quadratic", "shape_matrices", "gauss_points", "tension", "SHAPE_ROWS",
]

#: Rows of :func:`shape_matrices`, in order.
SHAPE_ROWS = ("w", "w'", "w''", "v", "v'", "v''", "phi", "phi'")

_NAME_ALIASES = {
    "w": "w", "w'": "w'", "w′": "w'", "dw": "w'",
    "v": "v", "v'": "v'", "v′": "v'", "dv": "v'",
    "phi": "phi", "φ": "phi", "φ̂": "phi",
}

_NGAUSS = 6
_GX, _GW = np.polynomial.legendre.leggauss(_NGAUSS)
_GXI = 0.5 * (_GX + 1.0)   # Gauss abscissae on ξ ∈ [0, 1]
_GWI = 0.5 * _GW


# ---------------------------------------------------------------------------------------------
# DOF map
# ---------------------------------------------------------------------------------------------
class DofMap:
    """Global free-DOF numbering for an ``n_elements`` blade (root node 0 clamped).

    ``index(i, "w")``, ``index(i, "w'")``, ``index(i, "v")``, ``index(i, "v'")``, ``index(i, "phi")``
    give the position of a boundary-node DOF (i = 1…N); ``mid(e)`` the torsion DOF at the midpoint of
    element e (0…N−1); ``torsion(t)`` the DOF of torsion node t (1…2N).  ``flap``, ``lag``,
    ``torsion_dofs`` are the family slices; ``labels`` names every DOF.
    """

    def __init__(self, n_elements: int):
        if int(n_elements) < 1:
            raise ValueError(f"n_elements must be >= 1, got {n_elements}")
        self.n_elements = n = int(n_elements)
        self.ndof = 6 * n
        self.flap = slice(0, 2 * n)
        self.lag = slice(2 * n, 4 * n)
        self.torsion_dofs = slice(4 * n, 6 * n)

    def families(self) -> dict[str, slice]:
        return {"flap": self.flap, "lag": self.lag, "torsion": self.torsion_dofs}

    def index(self, node: int, name: str) -> int:
        """Global index of DOF ``name`` (w, w', v, v', phi) at boundary node ``node``."""
        n = self.n_elements
        key = _NAME_ALIASES.get(name)
        if key is None:
            raise KeyError(f"unknown DOF name {name!r}; expected one of w, w', v, v', phi")
        if not 0 <= int(node) <= n:
            raise IndexError(f"node {node} does not exist; nodes are 0..{n}")
        if node == 0:
            raise IndexError("node 0 is the clamped root: it has no free DOFs")
        i = int(node)
        if key == "w":
            return 2 * (i - 1)
        if key == "w'":
            return 2 * (i - 1) + 1
        if key == "v":
            return 2 * n + 2 * (i - 1)
        if key == "v'":
            return 2 * n + 2 * (i - 1) + 1
        return self.torsion(2 * i)

    def torsion(self, t: int) -> int:
        """Global index of the DOF of torsion node t (1…2N; even t are boundary nodes)."""
        n = self.n_elements
        if not 1 <= int(t) <= 2 * n:
            raise IndexError(f"torsion node {t} is not free; free torsion nodes are 1..{2 * n}")
        return 4 * n + int(t) - 1

    def mid(self, element: int) -> int:
        """Global index of the midpoint torsion DOF of element ``element`` (0…N−1)."""
        if not 0 <= int(element) < self.n_elements:
            raise IndexError(f"element {element} does not exist; elements are 0..{self.n_elements - 1}")
        return self.torsion(2 * int(element) + 1)

    def element_dofs(self, e: int) -> np.ndarray:
        """Global indices of element e's 11 local DOFs (seed order, Eq. 2.3); −1 = clamped."""
        def g(node, name):
            return -1 if node == 0 else self.index(node, name)
        a, b = e, e + 1
        return np.array([g(a, "v"), g(a, "v'"), g(b, "v"), g(b, "v'"),
                         g(a, "w"), g(a, "w'"), g(b, "w"), g(b, "w'"),
                         -1 if a == 0 else self.torsion(2 * a), self.torsion(2 * a + 1), self.torsion(2 * b)])

    @property
    def labels(self) -> list[str]:
        n = self.n_elements
        out = [f"{q}@{i}" for i in range(1, n + 1) for q in ("w", "w'")]
        out += [f"{q}@{i}" for i in range(1, n + 1) for q in ("v", "v'")]
        out += [f"phi@{t // 2}" if t % 2 == 0 else f"phi@mid{(t - 1) // 2}" for t in range(1, 2 * n + 1)]
        return out


# ---------------------------------------------------------------------------------------------
# Shape functions
# ---------------------------------------------------------------------------------------------
def hermite(xi, length):
    """Hermite cubics on ξ ∈ [0, 1] for an element of ``length``: (H, dH/dx, d²H/dx²), each (4, n).

    H1 = 1 − 3ξ² + 2ξ³, H2 = l(ξ − 2ξ² + ξ³), H3 = 3ξ² − 2ξ³, H4 = l(−ξ² + ξ³), multiplying
    (u1, u1′, u2, u2′); derivatives are with respect to x (= R-scaled radius), not ξ.
    """
    xi = np.asarray(xi, dtype=float)
    l = np.asarray(length, dtype=float)
    H = np.array([1 - 3 * xi**2 + 2 * xi**3, l * (xi - 2 * xi**2 + xi**3),
                  3 * xi**2 - 2 * xi**3, l * (-xi**2 + xi**3)])
    dH = np.array([(-6 * xi + 6 * xi**2) / l, 1 - 4 * xi + 3 * xi**2,
                   (6 * xi - 6 * xi**2) / l, -2 * xi + 3 * xi**2])
    d2H = np.array([(-6 + 12 * xi) / l**2, (-4 + 6 * xi) / l,
                    (6 - 12 * xi) / l**2, (-2 + 6 * xi) / l])
    return H, dH, d2H


def quadratic(xi, length):
    """Quadratic Lagrange functions at ξ = 0, ½, 1: (N, dN/dx), each (3, n)."""
    xi = np.asarray(xi, dtype=float)
    l = np.asarray(length, dtype=float)
    N = np.array([(1 - xi) * (1 - 2 * xi), 4 * xi * (1 - xi), xi * (2 * xi - 1)])
    dN = np.array([4 * xi - 3, 4 - 8 * xi, 4 * xi - 1]) / l
    return N, dN


# ---------------------------------------------------------------------------------------------
# Centrifugal tension
# ---------------------------------------------------------------------------------------------
def tension(props: BladeProperties, x, rotor_speed: float = 1.0) -> np.ndarray:
    """Centrifugal tension T(x) = Ω²∫ₓ¹ m ξ dξ (exact for piecewise-constant m; ξ from the axis)."""
    x = np.asarray(x, dtype=float)
    nodes, m = props.nodes, props.mass
    seg = 0.5 * m * (nodes[1:] ** 2 - nodes[:-1] ** 2)          # tension carried by each element
    outboard = np.concatenate([np.cumsum(seg[::-1])[::-1][1:], [0.0]])  # T at each element's tip
    e = props.element_of(x)
    return rotor_speed**2 * (0.5 * m[e] * (nodes[e + 1] ** 2 - x**2) + outboard[e])


# ---------------------------------------------------------------------------------------------
# Element matrices
# ---------------------------------------------------------------------------------------------
_V, _W, _P = slice(0, 4), slice(4, 8), slice(8, 11)


def _gauss(props: BladeProperties, e: int):
    l = props.lengths[e]
    x = props.nodes[e] + l * _GXI
    return x, l * _GWI, l


def element_elastic(props: BladeProperties, e: int, *, EIy=None, EIz=None, GJ=None) -> np.ndarray:
    """Elastic stiffness (11×11, seed order) of element e; override EIy/EIz/GJ to get one part.

    Bending about the principal axes at structural pitch θ(x) (Appendix B, Hodges–Dowell linear
    terms); torsion K = ∫ GJ N′N′ᵀ dx.  ``element_elastic(p, 0, EIy=p.EIy[0], EIz=0, GJ=0)`` is the
    root element's flap-bending part, the unit matrix of the Eq. 2.12–2.13 stiffness variation.
    """
    EIy = props.EIy[e] if EIy is None else EIy
    EIz = props.EIz[e] if EIz is None else EIz
    GJ = props.GJ[e] if GJ is None else GJ
    x, wq, l = _gauss(props, e)
    th = props.theta(x)
    c, s = np.cos(th), np.sin(th)
    _, _, d2H = hermite(_GXI, l)
    _, dN = quadratic(_GXI, l)
    k_ww = EIy * c**2 + EIz * s**2
    k_vv = EIz * c**2 + EIy * s**2
    k_vw = (EIz - EIy) * s * c
    K = np.zeros((11, 11))
    K[_W, _W] = (d2H * (wq * k_ww)) @ d2H.T
    K[_V, _V] = (d2H * (wq * k_vv)) @ d2H.T
    K[_V, _W] = (d2H * (wq * k_vw)) @ d2H.T
    K[_W, _V] = K[_V, _W].T
    K[_P, _P] = GJ * (dN * wq) @ dN.T
    return K


def element_matrices(props: BladeProperties, e: int) -> dict[str, np.ndarray]:
    """All 11×11 matrices of element e (seed order, Ω = 1).

    Keys: ``mass``, ``elastic``, ``tension`` (∫T H′H′ᵀ on v and w), ``softening`` (−∫m H Hᵀ on v),
    ``propeller`` (∫m(km2² − km1²) cos 2θ N Nᵀ on φ).  The rotating stiffness at rotor speed Ω/Ω0 = s
    is elastic + s²(tension + softening + propeller).
    """
    x, wq, l = _gauss(props, e)
    H, dH, _ = hermite(_GXI, l)
    N, _ = quadratic(_GXI, l)
    m = props.mass[e]
    Ip = props.polar_inertia[e]
    T = tension(props, np.clip(x, props.nodes[e], props.nodes[e + 1]))
    out = {k: np.zeros((11, 11)) for k in ("mass", "tension", "softening", "propeller")}
    mb = m * (H * wq) @ H.T
    out["mass"][_V, _V] = mb
    out["mass"][_W, _W] = mb
    out["mass"][_P, _P] = Ip * (N * wq) @ N.T
    kt = (dH * (wq * T)) @ dH.T
    out["tension"][_V, _V] = kt
    out["tension"][_W, _W] = kt
    out["softening"][_V, _V] = -mb
    pm = m * (props.km2[e] ** 2 - props.km1[e] ** 2) * np.cos(2.0 * props.theta(x))
    out["propeller"][_P, _P] = (N * (wq * pm)) @ N.T
    out["elastic"] = element_elastic(props, e)
    return out


def scatter(dofmap: DofMap, e: int, local: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Add an 11×11 element matrix into a global (ndof×ndof) matrix, dropping clamped DOFs."""
    if out is None:
        out = np.zeros((dofmap.ndof, dofmap.ndof))
    g = dofmap.element_dofs(e)
    keep = g >= 0
    gi = g[keep]
    out[np.ix_(gi, gi)] += local[np.ix_(keep, keep)]
    return out


# ---------------------------------------------------------------------------------------------
# Assembly
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class BladeFEM:
    """Assembled global matrices of the bare blade (Eq. 2.5–2.6, no devices), Ω = 1.

    ``M``; stiffness parts ``K_elastic``, ``K_tension``, ``K_softening``, ``K_propeller``;
    ``C`` the structural damping β·K_elastic.  :meth:`K` gives the rotating stiffness at rotor speed
    ratio s = Ω/Ω0 (elastic + s²·centrifugal), with frequencies still in units of the nominal Ω0.
    """

    props: BladeProperties
    dofmap: DofMap
    M: np.ndarray
    K_elastic: np.ndarray
    K_tension: np.ndarray
    K_softening: np.ndarray
    K_propeller: np.ndarray
    C: np.ndarray

    @property
    def K_centrifugal(self) -> np.ndarray:
        return self.K_tension + self.K_softening + self.K_propeller

    def K(self, rotor_speed: float = 1.0) -> np.ndarray:
        """Rotating stiffness at Ω/Ω0 = ``rotor_speed`` (nondimensional by the nominal Ω0)."""
        return self.K_elastic + rotor_speed**2 * self.K_centrifugal

    def element_matrix(self, e: int, local: np.ndarray) -> np.ndarray:
        """Scatter an 11×11 matrix of element e into the global free-DOF space."""
        return scatter(self.dofmap, e, local)


def assemble(props: BladeProperties) -> BladeFEM:
    """Assemble the blade's global matrices with the cantilever root at the hub offset."""
    dm = DofMap(props.n_elements)
    parts = {k: np.zeros((dm.ndof, dm.ndof)) for k in ("mass", "elastic", "tension", "softening", "propeller")}
    for e in range(props.n_elements):
        for k, local in element_matrices(props, e).items():
            scatter(dm, e, local, parts[k])
    sym = {k: 0.5 * (v + v.T) for k, v in parts.items()}
    return BladeFEM(props=props, dofmap=dm, M=sym["mass"], K_elastic=sym["elastic"],
                    K_tension=sym["tension"], K_softening=sym["softening"],
                    K_propeller=sym["propeller"], C=props.structural_damping * sym["elastic"])


# ---------------------------------------------------------------------------------------------
# Interpolation at arbitrary stations (for the aeroelastic model)
# ---------------------------------------------------------------------------------------------
def shape_matrices(props: BladeProperties, x) -> np.ndarray:
    """Interpolation matrices S(x) of shape (len(x), 8, ndof), vectorised over stations x.

    ``S[k] @ q`` gives (w, w′, w″, v, v′, v″, φ, φ′) at station x[k] (rows in :data:`SHAPE_ROWS`),
    for the global free-DOF vector q of :class:`DofMap`.  Primes are d/dx with x = r/R, so w′ is
    the slope and w″ the curvature.  x must lie in [hub offset, 1]; a station on an inner node is
    taken in the outboard element (w, w′, v, v′, φ are continuous; w″, v″, φ′ jump between
    elements).  Inboard of the hub offset the blade is rigid and clamped: use 0 there.

    Typical use (spanwise Gauss quadrature of airloads)::

        x, wq, _ = gauss_points(props, 4)
        S = shape_matrices(props, x)              # (n, 8, ndof)
        w, wp = S[:, 0] @ q, S[:, 1] @ q          # displacements at the points
        F_gen = np.einsum("k,kd,k->d", wq, S[:, 0], Lw)   # generalized force of a flap load Lw(x)
    """
    x = np.atleast_1d(np.asarray(x, dtype=float))
    e = props.element_of(x)
    l = props.lengths[e]
    xi = np.clip((x - props.nodes[e]) / l, 0.0, 1.0)
    H, dH, d2H = hermite(xi, l)        # (4, n)
    N, dN = quadratic(xi, l)           # (3, n)
    dm = DofMap(props.n_elements)
    G = np.stack([dm.element_dofs(i) for i in range(props.n_elements)])[e]   # (n, 11)
    n = x.size
    S = np.zeros((n, 8, dm.ndof))
    rows = np.arange(n)[:, None]

    def put(row, funcs, cols):
        g = G[:, cols]                         # (n, k)
        vals = funcs.T                         # (n, k)
        mask = g >= 0
        r = np.broadcast_to(rows, g.shape)
        np.add.at(S[:, row, :], (r[mask], g[mask]), vals[mask])

    for row, f in ((0, H), (1, dH), (2, d2H)):
        put(row, f, _W)
    for row, f in ((3, H), (4, dH), (5, d2H)):
        put(row, f, _V)
    put(6, N, _P)
    put(7, dN, _P)
    return S


def gauss_points(props: BladeProperties, n: int = 4):
    """Element-wise Gauss–Legendre stations over the elastic span: (x, weights, element index).

    ``sum(weights * f(x))`` integrates f over [hub offset, 1], exact for polynomials of degree
    2n − 1 on each element.
    """
    g, w = np.polynomial.legendre.leggauss(int(n))
    a, l = props.nodes[:-1, None], props.lengths[:, None]
    x = (a + l * 0.5 * (g + 1.0)).ravel()
    wq = (l * 0.5 * w).ravel()
    elem = np.repeat(np.arange(props.n_elements), int(n))
    return x, wq, elem
