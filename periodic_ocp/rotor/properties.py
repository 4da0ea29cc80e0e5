"""Nondimensional structural properties of one elastic hingeless blade (seed §2.1.2, Table H.1).

Units (DESIGN.md): lengths by R, mass per length by m0, time by 1/Ω, so a stiffness EI or GJ is
EI/(m0 Ω² R⁴), a spring constant K is K/(m0 Ω² R) (translational) or K/(m0 Ω² R³) (rotational),
and frequencies are per rev.

The blade is clamped at the hub offset ``nodes[0]`` and runs to the tip at x = 1.  Properties are
piecewise constant per element (the seed uses uniform blades with a softer root element — the
"flexure" of Tables 6.1 and 7.1).

Sign conventions (used by :mod:`.fem` and every later rotor module):
x radial outward, flap w positive up, lag v positive in the lead direction (direction of rotation),
elastic twist φ and pitch θ positive nose-up (right-handed about +x, since x × lead = up).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["BladeProperties", "PropertyError", "uniform_blade"]


class PropertyError(ValueError):
    """Invalid blade data.  ``field`` names the offending quantity (e.g. ``"EIy[0]"``)."""

    def __init__(self, field: str, message: str):
        super().__init__(f"{field}: {message}")
        self.field = field
        self.message = message


_PER_ELEMENT = ("mass", "EIy", "EIz", "GJ", "km1", "km2")


@dataclass(frozen=True)
class BladeProperties:
    """Per-element blade properties (all nondimensional).

    Attributes
    ----------
    nodes : (N+1,) array
        Element boundary stations, strictly increasing, from the hub offset (root clamp) to 1.0.
    mass : (N,) array
        Mass per unit length m/m0 (Table H.1: uniform, 1).
    EIy, EIz : (N,) arrays
        Flap (out-of-plane) and lag (in-plane) bending stiffness EI/(m0Ω²R⁴) about the section's
        principal axes (Table H.1: 0.008345, 0.023198).
    GJ : (N,) array
        Torsional stiffness GJ/(m0Ω²R⁴) (Table H.1: 0.003822).
    km1, km2 : (N,) arrays
        Mass radii of gyration about the chordwise and flapwise principal axes (per R); the polar
        inertia is m·(km1² + km2²) and the propeller moment m·(km2² − km1²).  Not in the seed:
        km1 = 0.01, km2 = 0.02 from RECONSTRUCTED_DATA.md (fit to Tables 8.1/H.1 torsion).
    pitch : float
        Rigid pitch θ0 at the root station [rad]; θ(x) = pitch + twist·(x − nodes[0]).  Couples flap
        and lag bending (Appendix B; zero for the seed's frequency tables).
    twist : float
        Linear pretwist dθ/dx [rad per R].  Assumption: linear; the seed's blade data give none.
    structural_damping : float
        Stiffness-proportional structural damping β, C_s = β·K_elastic (time unit 1/Ω).  Appendix
        B.3 (structural damping matrix) is lost in the seed's text; default 0 is an assumption.
    """

    nodes: np.ndarray
    mass: np.ndarray
    EIy: np.ndarray
    EIz: np.ndarray
    GJ: np.ndarray
    km1: np.ndarray
    km2: np.ndarray
    pitch: float = 0.0
    twist: float = 0.0
    structural_damping: float = 0.0

    def __post_init__(self):
        nodes = np.array(self.nodes, dtype=float).ravel()
        object.__setattr__(self, "nodes", nodes)
        if nodes.size < 2:
            raise PropertyError("nodes", f"need at least 2 nodes (one element), got {nodes.size}")
        if not np.all(np.isfinite(nodes)):
            raise PropertyError("nodes", "must be finite")
        if nodes[0] < 0.0:
            raise PropertyError("nodes", f"hub offset nodes[0] must be >= 0, got {nodes[0]}")
        if not np.all(np.diff(nodes) > 0.0):
            raise PropertyError("nodes", f"must be strictly increasing, got {nodes.tolist()}")
        if abs(nodes[-1] - 1.0) > 1e-12:
            raise PropertyError("nodes", f"the last node is the tip and must be 1.0 (lengths by R), got {nodes[-1]}")
        n = nodes.size - 1
        for name in _PER_ELEMENT:
            arr = np.array(getattr(self, name), dtype=float)
            if arr.ndim == 0:
                arr = np.full(n, float(arr))
            if arr.shape != (n,):
                raise PropertyError(name, f"expected {n} per-element values, got {arr.size}")
            for i, v in enumerate(arr):
                if not np.isfinite(v):
                    raise PropertyError(f"{name}[{i}]", f"must be finite, got {v}")
                if name in ("km1", "km2"):
                    if v < 0.0:
                        raise PropertyError(f"{name}[{i}]", f"must be >= 0, got {v}")
                elif not v > 0.0:
                    raise PropertyError(f"{name}[{i}]", f"must be > 0, got {v}")
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        for i in range(n):
            if self.km1[i] ** 2 + self.km2[i] ** 2 <= 0.0:
                raise PropertyError(f"km1[{i}]", "km1 and km2 are both zero: no torsional inertia")
        for name in ("pitch", "twist", "structural_damping"):
            v = float(getattr(self, name))
            if not np.isfinite(v):
                raise PropertyError(name, f"must be finite, got {v}")
            object.__setattr__(self, name, v)
        if self.structural_damping < 0.0:
            raise PropertyError("structural_damping", f"must be >= 0, got {self.structural_damping}")

    # -- derived quantities ----------------------------------------------------------------
    @property
    def n_elements(self) -> int:
        return self.nodes.size - 1

    @property
    def hub_offset(self) -> float:
        return float(self.nodes[0])

    @property
    def lengths(self) -> np.ndarray:
        return np.diff(self.nodes)

    @property
    def polar_inertia(self) -> np.ndarray:
        """Sectional torsional inertia I = m (km1² + km2²) per element."""
        return self.mass * (self.km1 ** 2 + self.km2 ** 2)

    def theta(self, x) -> np.ndarray:
        """Structural pitch θ(x) = pitch + twist·(x − hub offset) [rad]."""
        return self.pitch + self.twist * (np.asarray(x, dtype=float) - self.nodes[0])

    def element_of(self, x) -> np.ndarray:
        """Index of the element containing each station x (the tip belongs to the last element)."""
        x = np.asarray(x, dtype=float)
        if np.any(x < self.nodes[0] - 1e-12) or np.any(x > self.nodes[-1] + 1e-12):
            raise ValueError(f"stations must lie in [{self.nodes[0]}, {self.nodes[-1]}]")
        return np.clip(np.searchsorted(self.nodes, x, side="right") - 1, 0, self.n_elements - 1)

    def node_index(self, x: float, tol: float = 1e-9) -> int:
        """Index of the element-boundary node at station x; ``PropertyError`` if none is there."""
        i = int(np.argmin(np.abs(self.nodes - x)))
        if abs(self.nodes[i] - x) > tol:
            raise PropertyError("radius", f"no finite-element node at x = {x}; nodes are {self.nodes.tolist()}")
        return i

    def with_fractions(self, **fractions) -> "BladeProperties":
        """A copy with per-element multipliers applied, e.g. ``with_fractions(EIy=[0.7, 1, 1, 1, 1])``.

        Scalars apply to every element.  This is how the seed's softer root element (Tables 6.1,
        7.1: EI_root/EI = 0.7 ...) and the root-element stiffness variation (Eq. 2.12) are built.
        """
        kw = {name: getattr(self, name) for name in _PER_ELEMENT}
        for name, frac in fractions.items():
            if name not in _PER_ELEMENT:
                raise PropertyError(name, f"unknown property; expected one of {', '.join(_PER_ELEMENT)}")
            f = np.broadcast_to(np.asarray(frac, dtype=float), (self.n_elements,))
            for i, v in enumerate(f):
                if not v > 0.0:
                    raise PropertyError(f"{name}_fraction[{i}]", f"must be > 0, got {v}")
            kw[name] = kw[name] * f
        return BladeProperties(self.nodes, pitch=self.pitch, twist=self.twist,
                               structural_damping=self.structural_damping, **kw)


def uniform_blade(EIy: float, EIz: float, GJ: float, *, km1: float, km2: float, mass: float = 1.0,
                  hub_offset: float = 0.0, n_elements: int = 5, nodes=None, pitch: float = 0.0,
                  twist: float = 0.0, structural_damping: float = 0.0) -> BladeProperties:
    """A uniform blade on ``nodes`` (or ``n_elements`` equal elements from ``hub_offset`` to 1).

    Parameters
    ----------
    EIy, EIz, GJ : float
        Flap and lag bending and torsional stiffness EI/(m0Ω²R⁴), GJ/(m0Ω²R⁴).
    km1, km2 : float
        Mass radii of gyration about the chordwise and flapwise principal axes (per R).
    mass : float
        Mass per unit length m/m0.
    hub_offset : float
        Root clamp station (hub offset) r/R.
    n_elements : int
        Equal elements, if ``nodes`` is not given.
    nodes : array_like, optional
        Element end stations r/R.
    pitch : float
        Rigid pitch θ0 at the root station [rad].
    twist : float
        Linear pretwist dθ/dx [rad per R].
    structural_damping : float
        As :class:`BladeProperties` ``structural_damping``.

    Returns
    -------
    BladeProperties
        The blade's spanwise properties, validated.

    Examples
    --------
    >>> import periodic_ocp as po
    >>> po.uniform_blade(0.01, 0.02, 0.005, km1=0.01, km2=0.02, n_elements=4).nodes.tolist()
    [0.0, 0.25, 0.5, 0.75, 1.0]
    """
    if nodes is None:
        if int(n_elements) < 1:
            raise PropertyError("n_elements", f"must be >= 1, got {n_elements}")
        nodes = np.linspace(hub_offset, 1.0, int(n_elements) + 1)
    return BladeProperties(nodes=nodes, mass=mass, EIy=EIy, EIz=EIz, GJ=GJ, km1=km1, km2=km2,
                           pitch=pitch, twist=twist, structural_damping=structural_damping)
