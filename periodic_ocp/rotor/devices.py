"""Semi-active devices as nodal stiffness/damping contributions (seed §2.2–2.3, Eq. 2.12–2.40).

Every device has a baseline property P̄ (a root-element EI/GJ, a spring constant K̄ or a damping
coefficient C̄) modulated periodically in azimuth ψ as in Eq. 2.12, 2.15 and 2.30:

    P(ψ) = P̄ (1 + m(ψ)),    m(ψ) = Σn ΔPn sin(nψ + φn)     (ΔPn a fraction of P̄)

and exposes two global (free-DOF, :class:`~.fem.DofMap`) matrices:

* ``nominal_matrix(fem)`` — what the device adds to the blade's K (or C) at m = 0;
* ``unit_matrix(fem)`` — the matrix multiplying m(ψ): ΔK(ψ) = m(ψ)·K_unit (Eq. 2.14),
  ΔC(ψ) = m(ψ)·C_unit (Eq. 2.37), so C(ψ) = C̄(1 + m(ψ)) for a damper.

For springs and dampers both are the same matrix; for the root-element variation the nominal part
is already in the blade (zero here) and the unit matrix is that element's EI or GJ stiffness.
``loads(fem, q, qdot, m)`` gives the device force along its line of action, the generalised force
it applies to the blade (Eq. 2.22, 2.34) and its own load path to the hub (Eq. 2.39), so the flexbeam
and device root loads can be reported separately later (Eq. 2.38–2.40).

Units: nondimensional (m0, Ω, R).  A translational spring K is K/(m0Ω²R), a rotational one
K/(m0Ω²R³); a translational damper C is C/(m0ΩR).  Geometry of the single-spring devices and
dampers (Eq. 2.19–2.20, 2.32): the device deformation at the attachment node is

    ΔL = −u sin α − e u′ cos α      (u = w for flap, v for lag; α attachment angle, e offset)

so with F = −K ΔL (Eq. 2.21) or F = −C ΔL̇ (Eq. 2.33) the loads on the blade are
F_u = −F sin α (shear) and M_u = −F e cos α (moment), i.e. the stiffness (damping) contribution
K [[sin²α, e sin α cos α], [e sin α cos α, e² cos²α]] on (u, u′) (Eq. 2.24/2.36 as rebuilt here —
the printed matrices are lost) and the device's hub reaction S^device = F sin α (Eq. 2.39).  The
dual-spring model (Eq. 2.16–2.18) has uncoupled K_u on u and K′_u = υ K_u on u′.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .fem import BladeFEM, element_elastic, scatter

__all__ = ["Modulation", "DeviceLoads", "RootElementStiffness", "DualSpring", "TorsionSpring",
           "SingleSpring", "Damper", "device_matrices", "total_matrices", "damping_ratios", "size_dampers", "DAMPING_DEFINITIONS", "periodic_matrices",
           "DeviceError"]


class DeviceError(ValueError):
    """Invalid device data; ``field`` names the quantity."""

    def __init__(self, field: str, message: str):
        super().__init__(f"{field}: {message}")
        self.field = field
        self.message = message


@dataclass(frozen=True)
class Modulation:
    """m(ψ) = Σ aₙ sin(nψ + φₙ) (Eq. 2.12/2.15/2.30); amplitudes as fractions of the baseline."""

    harmonics: tuple = ()
    amplitudes: tuple = ()
    phases: tuple = ()          # radians

    def __post_init__(self):
        h = tuple(int(n) for n in self.harmonics)
        a = tuple(float(x) for x in self.amplitudes)
        p = tuple(float(x) for x in self.phases) if self.phases else (0.0,) * len(h)
        if not (len(h) == len(a) == len(p)):
            raise DeviceError("modulation", f"harmonics, amplitudes and phases must have equal lengths, got "
                              f"{len(h)}, {len(a)}, {len(p)}")
        if any(n < 1 for n in h):
            raise DeviceError("modulation.harmonics", f"harmonics must be >= 1, got {list(h)}")
        if len(set(h)) != len(h):
            raise DeviceError("modulation.harmonics", f"harmonics must be distinct, got {list(h)}")
        object.__setattr__(self, "harmonics", h)
        object.__setattr__(self, "amplitudes", a)
        object.__setattr__(self, "phases", p)
        if self.active and self.minimum() <= -1.0:
            raise DeviceError("modulation.amplitude_percent",
                              f"1 + m(psi) reaches {1 + self.minimum():.3g}: the property would become negative")

    @property
    def active(self) -> bool:
        return any(a != 0.0 for a in self.amplitudes)

    def __call__(self, psi):
        psi = np.asarray(psi, dtype=float)
        out = np.zeros_like(psi)
        for n, a, p in zip(self.harmonics, self.amplitudes, self.phases):
            out = out + a * np.sin(n * psi + p)
        return out

    def minimum(self, n_grid: int = 3601) -> float:
        """min over ψ of m(ψ), on a dense grid."""
        if not self.harmonics:
            return 0.0
        return float(np.min(self(np.linspace(0.0, 2 * np.pi, n_grid))))


@dataclass(frozen=True)
class DeviceLoads:
    """Loads of one device for a displacement/velocity state (arrays broadcast over time).

    ``force``: force (or moment) along the device, F = −P(ψ)·ΔL or −P(ψ)·ΔL̇ (Eq. 2.21/2.33);
    ``generalized``: generalised force on the blade's free DOFs (…, ndof), = −(1 + m)·A q;
    ``shear``/``moment``: the shear and bending (or torsion) moment applied to the blade at the node
    (Eq. 2.22/2.34: F_u, M_u); ``hub_shear``: the device's own load path to the hub, F sin α
    (Eq. 2.39), so S_flex = S_total − hub_shear (Eq. 2.38, 2.40).
    """

    force: np.ndarray
    generalized: np.ndarray
    shear: np.ndarray
    moment: np.ndarray
    hub_shear: np.ndarray


class _Device:
    """Common part: ``name``, ``kind`` ("stiffness" or "damping"), ``modulation``."""

    kind = "stiffness"
    name: str
    modulation: Modulation

    def unit_matrix(self, fem: BladeFEM) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def nominal_matrix(self, fem: BladeFEM) -> np.ndarray:
        return self.unit_matrix(fem)

    def matrix(self, fem: BladeFEM, psi=0.0) -> np.ndarray:
        """The device's total contribution at azimuth ψ: nominal + m(ψ)·unit."""
        return self.nominal_matrix(fem) + float(self.modulation(psi)) * self.unit_matrix(fem)

    def check(self, fem: BladeFEM) -> None:
        """Refuse a device that does not fit the blade (``DeviceError`` naming the field)."""

    def loads(self, fem: BladeFEM, q, qdot=None, m=0.0) -> "DeviceLoads":  # pragma: no cover
        """:class:`DeviceLoads` for displacements q, velocities q̇ and modulation value m = m(ψ)."""
        raise NotImplementedError


class _NodalDevice(_Device):
    """A device attached at boundary node ``node`` (1…N) acting on (u, u′), u = w or v."""

    def check(self, fem: BladeFEM) -> None:
        n = fem.dofmap.n_elements
        if not 1 <= self.node <= n:
            raise DeviceError("node", f"node {self.node} does not exist or is the clamped root; free nodes are 1..{n}")

    def _dofs(self, fem: BladeFEM):
        self.check(fem)
        u = {"flap": "w", "lag": "v"}[self.direction]
        return fem.dofmap.index(self.node, u), fem.dofmap.index(self.node, u + "'")

    def _geometry(self) -> np.ndarray:      # ∂ΔL/∂(u, u′)
        raise NotImplementedError

    def unit_matrix(self, fem: BladeFEM) -> np.ndarray:
        i, j = self._dofs(fem)
        A = np.zeros((fem.dofmap.ndof,) * 2)
        A[np.ix_([i, j], [i, j])] = self._local()
        return A

    def _local(self) -> np.ndarray:
        g = self._geometry()
        return self.value * np.outer(g, g)


def _check_value(name: str, value: float, modulation: Modulation):
    if not np.isfinite(value):
        raise DeviceError(name, f"must be finite, got {value}")
    if value < 0.0:
        raise DeviceError(name, f"must be >= 0, got {value}")
    if value == 0.0 and modulation.active:
        raise DeviceError(name, "is zero but the device has a modulation: a modulated property needs a nonzero nominal value")


def _check_direction(direction: str):
    if direction not in ("flap", "lag"):
        raise DeviceError("direction", f"must be 'flap' or 'lag', got {direction!r}")


@dataclass(frozen=True)
class RootElementStiffness(_Device):
    """Root-element EIy, EIz or GJ varied as EI(ψ) = EI_root (1 + m(ψ)) (Eq. 2.12–2.13).

    ``unit_matrix`` is element ``element``'s elastic stiffness from that property alone (Eq. B.2
    rebuilt in :func:`~.fem.element_elastic`); the nominal part is already in the blade.  Its loads
    are carried by the flexure itself, so :meth:`loads` reports the change of generalised force only.

    Attributes
    ----------
    property : {"EIy", "EIz", "GJ"}
        The varied root-element property.
    element : int
        The element index (0: the root element).
    modulation : Modulation
        m(ψ) and its limits.
    name : str
        The device name used by problem files and cases.
    """

    property: str = "EIy"
    element: int = 0
    modulation: Modulation = field(default_factory=Modulation)
    name: str = "root_element"

    def __post_init__(self):
        if self.property not in ("EIy", "EIz", "GJ"):
            raise DeviceError("property", f"must be one of 'EIy', 'EIz', 'GJ', got {self.property!r}")

    def check(self, fem: BladeFEM) -> None:
        n = fem.dofmap.n_elements
        if not 0 <= self.element < n:
            raise DeviceError("element", f"element {self.element} does not exist; elements are 0..{n - 1}")

    def nominal_matrix(self, fem: BladeFEM) -> np.ndarray:
        return np.zeros((fem.dofmap.ndof,) * 2)

    def unit_matrix(self, fem: BladeFEM) -> np.ndarray:
        self.check(fem)
        p, e = fem.props, self.element
        kw = {k: (getattr(p, k)[e] if k == self.property else 0.0) for k in ("EIy", "EIz", "GJ")}
        return scatter(fem.dofmap, e, element_elastic(p, e, **kw))

    def loads(self, fem: BladeFEM, q, qdot=None, m=0.0) -> DeviceLoads:
        gen = -np.asarray(m)[..., None] * (np.asarray(q) @ self.unit_matrix(fem))
        z = np.zeros(np.shape(gen)[:-1])
        return DeviceLoads(z, gen, z, z, z)


@dataclass(frozen=True)
class DualSpring(_NodalDevice):
    """Dual-spring flap or lag device (Eq. 2.15–2.18): K on u and K′ = υK on u′ at ``node``.

    Loads on the blade: shear −K u, moment −K′ u′; the springs connect the blade to the hub, so the
    device hub reaction equals minus the shear on the blade (K u).
    """

    direction: str = "flap"
    node: int = 1
    stiffness: float = 0.0
    upsilon: float = 0.0
    modulation: Modulation = field(default_factory=Modulation)
    name: str = "dual_spring"

    def __post_init__(self):
        _check_direction(self.direction)
        _check_value("stiffness", self.stiffness, self.modulation)
        if not (np.isfinite(self.upsilon) and self.upsilon >= 0.0):
            raise DeviceError("upsilon", f"must be >= 0, got {self.upsilon}")

    @property
    def value(self):
        return self.stiffness

    def _local(self) -> np.ndarray:
        return np.diag([self.stiffness, self.upsilon * self.stiffness])

    def loads(self, fem: BladeFEM, q, qdot=None, m=0.0) -> DeviceLoads:
        i, j = self._dofs(fem)
        q = np.asarray(q)
        s = 1.0 + np.asarray(m)
        shear = -s * self.stiffness * q[..., i]
        moment = -s * self.upsilon * self.stiffness * q[..., j]
        gen = np.zeros(q.shape[:-1] + (fem.dofmap.ndof,))
        gen[..., i], gen[..., j] = shear, moment
        return DeviceLoads(shear, gen, shear, moment, -shear)


@dataclass(frozen=True)
class TorsionSpring(_NodalDevice):
    """Torsion spring K_φ on φ at ``node`` (Eq. 2.15, 2.22c: M = −K_φ φ), both spring models.

    Attributes
    ----------
    node : int
        FEM node of the spring.
    stiffness : float
        Nominal K_φ, nondimensional (m0 Ω² R³).
    modulation : Modulation
        m(ψ) and its limits.
    name : str
        The device name used by problem files and cases.
    direction : str
        ``"torsion"``.
    """

    node: int = 1
    stiffness: float = 0.0
    modulation: Modulation = field(default_factory=Modulation)
    name: str = "torsion_spring"
    direction: str = "torsion"

    def __post_init__(self):
        _check_value("stiffness", self.stiffness, self.modulation)

    def unit_matrix(self, fem: BladeFEM) -> np.ndarray:
        self.check(fem)
        A = np.zeros((fem.dofmap.ndof,) * 2)
        k = fem.dofmap.index(self.node, "phi")
        A[k, k] = self.stiffness
        return A

    def loads(self, fem: BladeFEM, q, qdot=None, m=0.0) -> DeviceLoads:
        self.check(fem)
        q = np.asarray(q)
        k = fem.dofmap.index(self.node, "phi")
        moment = -(1.0 + np.asarray(m)) * self.stiffness * q[..., k]
        gen = np.zeros(q.shape[:-1] + (fem.dofmap.ndof,))
        gen[..., k] = moment
        z = np.zeros_like(moment)
        return DeviceLoads(moment, gen, z, moment, z)


class _Inclined(_NodalDevice):
    def __post_init__(self):
        _check_direction(self.direction)
        if not np.isfinite(self.alpha):
            raise DeviceError("alpha", f"must be finite, got {self.alpha}")
        if not (np.isfinite(self.offset) and self.offset >= 0.0):
            raise DeviceError("offset", f"must be >= 0, got {self.offset}")

    def _geometry(self) -> np.ndarray:
        """∂ΔL/∂(u, u′) = (−sin α, −e cos α) (Eq. 2.19–2.20)."""
        return np.array([-np.sin(self.alpha), -self.offset * np.cos(self.alpha)])

    def deformation(self, fem: BladeFEM, q) -> np.ndarray:
        """ΔL (Eq. 2.19/2.20) — or ΔL̇ (Eq. 2.32) when given q̇."""
        i, j = self._dofs(fem)
        q = np.asarray(q)
        g = self._geometry()
        return g[0] * q[..., i] + g[1] * q[..., j]

    def _loads(self, fem: BladeFEM, x, m) -> DeviceLoads:
        i, j = self._dofs(fem)
        F = -(1.0 + np.asarray(m)) * self.value * self.deformation(fem, x)
        g = self._geometry()
        shear, moment = F * g[0], F * g[1]          # F_u = −F sin α, M_u = −F e cos α
        gen = np.zeros(np.shape(F) + (fem.dofmap.ndof,))
        gen[..., i], gen[..., j] = shear, moment
        return DeviceLoads(F, gen, shear, moment, F * np.sin(self.alpha))


@dataclass(frozen=True)
class SingleSpring(_Inclined):
    """Single inclined spring, flap or lag (Eq. 2.19–2.24), attached at ``node``.

    ``alpha`` attachment angle [rad], ``offset`` e [R]; stiffness K [m0Ω²R].
    """

    direction: str = "flap"
    node: int = 1
    stiffness: float = 0.0
    alpha: float = 0.0
    offset: float = 0.0
    modulation: Modulation = field(default_factory=Modulation)
    name: str = "single_spring"

    def __post_init__(self):
        super().__post_init__()
        _check_value("stiffness", self.stiffness, self.modulation)

    @property
    def value(self):
        return self.stiffness

    def loads(self, fem: BladeFEM, q, qdot=None, m=0.0) -> DeviceLoads:
        """Eq. 2.21–2.22 from the displacements q."""
        return self._loads(fem, q, m)


@dataclass(frozen=True)
class Damper(_Inclined):
    """Controllable orifice damper, flap or lag (Eq. 2.28–2.36), attached at ``node``.

    C(ψ) = C̄(1 + m(ψ)) (Eq. 2.30); same kinematics as the single spring with velocities
    (Eq. 2.32); ``damping`` C̄ [m0ΩR].  ``kind == "damping"``: its matrices go into C.
    """

    direction: str = "lag"
    node: int = 1
    damping: float = 0.0
    alpha: float = 0.0
    offset: float = 0.0
    modulation: Modulation = field(default_factory=Modulation)
    name: str = "damper"
    kind = "damping"

    def __post_init__(self):
        super().__post_init__()
        _check_value("damping", self.damping, self.modulation)

    @property
    def value(self):
        return self.damping

    def loads(self, fem: BladeFEM, q=None, qdot=None, m=0.0) -> DeviceLoads:
        """Eq. 2.33–2.34 and 2.39 from the velocities q̇."""
        if qdot is None:
            raise ValueError("a damper's loads need the velocities qdot")
        return self._loads(fem, qdot, m)

    def with_damping(self, damping: float) -> "Damper":
        return Damper(self.direction, self.node, float(damping), self.alpha, self.offset,
                      self.modulation, self.name)


def device_matrices(fem: BladeFEM, devices) -> tuple[np.ndarray, np.ndarray]:
    """(ΔK, ΔC): the devices' nominal contributions summed over ``devices``."""
    dK = np.zeros((fem.dofmap.ndof,) * 2)
    dC = np.zeros_like(dK)
    for d in devices:
        A = d.nominal_matrix(fem)
        if d.kind == "damping":
            dC += A
        else:
            dK += A
    return dK, dC


def total_matrices(fem: BladeFEM, devices, rotor_speed: float = 1.0):
    """(M, C, K) of the blade with every device at its nominal value (m = 0)."""
    dK, dC = device_matrices(fem, devices)
    return fem.M, fem.C + dC, fem.K(rotor_speed) + dK


DAMPING_DEFINITIONS = ("modal", "complex")


def damping_ratios(fem: BladeFEM, devices, definition: str = "modal") -> dict[str, float]:
    """Damping ratio of the first flap and the first lag mode of the blade with its devices.

    ``definition="modal"`` (default): ζ = φᵀCφ / (2ω) for the mass-normalised undamped rotating
    mode φ of frequency ω — the ratio the modal equations (Eq. 2.8, C̄ = ΦᵀCΦ) carry on their
    diagonal.  ``definition="complex"``: ζ = −Re λ/|λ| of the complex eigenvalue of the full damped
    blade.  The two agree for light damping; for the Table 8.1 dampers (8 %, 11 %) the complex
    ratios of the modally-sized dampers are reported beside them (see :func:`size_dampers`).
    """
    from .modes import damped_modes, rotating_modes

    M, C, K = total_matrices(fem, devices)
    if definition == "complex":
        dm = damped_modes(M, C, K, fem.dofmap)
        return {f: dm.damping_ratio(f) for f in ("flap", "lag")}
    if definition != "modal":
        raise ValueError(f"definition must be one of {DAMPING_DEFINITIONS}, got {definition!r}")
    modes = rotating_modes(M, K, fem.dofmap)
    out = {}
    for f in ("flap", "lag"):
        i = modes.indices(f)[0]
        phi = modes.shapes[:, i]
        out[f] = float(phi @ C @ phi / (2.0 * modes.frequencies[i]))
    return out


def size_dampers(fem: BladeFEM, devices, targets: dict[str, float], definition: str = "modal", *,
                 c_max: float = 1e3, tol: float = 1e-10, max_sweeps: int = 20) -> list:
    """Damper coefficients that give the first mode of each damper's direction its target ζ.

    ``targets`` maps a damper's name to the damping ratio of the first mode of its direction
    (Table 8.1: 8 % first flap, 11 % first lag).  With ``definition="modal"`` (default) ζ is linear
    in the coefficients and is solved exactly (one linear system; dampers of both directions and
    structural damping all counted).  With ``"complex"`` each damper is sized by ``brentq`` on the
    damped-blade eigenvalue with the others fixed, sweeping until the coefficients settle.
    Returns the device list with the sized dampers replaced.
    """
    devices = list(devices)
    names = [d.name for d in devices]
    for name, z in targets.items():
        if name not in names or not isinstance(devices[names.index(name)], Damper):
            raise DeviceError(name, "damping-ratio target given for something that is not a damper")
        if not 0.0 < z < 1.0:
            raise DeviceError(name, f"target damping ratio must be in (0, 1), got {z}")
    fams = [devices[names.index(n)].direction for n in targets]
    if len(set(fams)) != len(fams):
        raise DeviceError(list(targets)[-1], "two dampers are sized on the same first mode; give one a 'damping' instead")
    if definition == "modal":
        return _size_modal(fem, devices, targets)
    if definition != "complex":
        raise ValueError(f"definition must be one of {DAMPING_DEFINITIONS}, got {definition!r}")
    return _size_complex(fem, devices, targets, c_max, tol, max_sweeps)


def _size_modal(fem, devices, targets):
    from .modes import rotating_modes

    names = [d.name for d in devices]
    fixed = [d for d in devices if d.name not in targets]
    M, C0, K = total_matrices(fem, fixed)
    modes = rotating_modes(M, K, fem.dofmap)
    sized = [devices[names.index(n)] for n in targets]
    A = np.zeros((len(sized), len(sized)))
    b = np.zeros(len(sized))
    for r, d in enumerate(sized):
        i = modes.indices(d.direction)[0]
        phi, w = modes.shapes[:, i], modes.frequencies[i]
        b[r] = 2.0 * targets[d.name] * w - phi @ C0 @ phi
        for c, d2 in enumerate(sized):
            A[r, c] = phi @ d2.with_damping(1.0).unit_matrix(fem) @ phi
    try:
        coef = np.linalg.solve(A, b)
    except np.linalg.LinAlgError:
        raise DeviceError(sized[0].name, "damper geometry gives no damping to the mode it is sized on") from None
    for d, c in zip(sized, coef):
        if not c > 0.0:
            raise DeviceError(d.name, f"target damping ratio needs damping {c:.4g} <= 0 (other damping already exceeds it)")
        devices[names.index(d.name)] = d.with_damping(c)
    return devices


def _size_complex(fem, devices, targets, c_max, tol, max_sweeps):
    from scipy.optimize import brentq

    names = [d.name for d in devices]
    for _ in range(max_sweeps):
        change = 0.0
        for name, z in targets.items():
            k = names.index(name)
            d = devices[k]

            def resid(c, k=k, d=d, z=z):
                trial = devices[:k] + [d.with_damping(c)] + devices[k + 1:]
                return damping_ratios(fem, trial, "complex")[d.direction] - z

            lo, hi = 0.0, 1e-4          # bracket by doubling: ζ(c) rises, peaks, then falls
            while resid(hi) < 0.0:
                lo, hi = hi, 2.0 * hi
                if hi > c_max:
                    raise DeviceError(name, f"cannot reach damping ratio {z} with damping <= {c_max}")
            c = brentq(resid, max(lo, 1e-300), hi, xtol=tol, rtol=1e-12)
            change = max(change, abs(c - d.damping))
            devices[k] = d.with_damping(c)
        if change <= tol * 10:
            break
    return devices


def periodic_matrices(fem: BladeFEM, devices, psi: float, rotor_speed: float = 1.0):
    """(M, C(ψ), K(ψ)) with every device modulated: K(ψ) = K + Σ[K̄_d + m_d(ψ) K_unit,d] (Eq. 2.14),
    C(ψ) likewise (Eq. 2.37).  Numeric; a symbolic builder multiplies the unit matrices by m(ψ)."""
    M, C, K = total_matrices(fem, devices, rotor_speed)
    C, K = C.copy(), K.copy()
    for d in devices:
        m = float(d.modulation(psi))
        if m:
            (C if d.kind == "damping" else K)[...] += m * d.unit_matrix(fem)
    return M, C, K
