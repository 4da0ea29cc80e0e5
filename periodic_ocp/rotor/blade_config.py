"""Read a blade and its semi-active devices from a problem file (the reusable rotor schema).

Every rotor problem file (modes, trim, response, OCP) describes the blade in ``[blade]`` and its
devices in ``[devices.NAME]`` tables; :func:`read_blade` and :func:`read_devices` turn them into
:class:`~.properties.BladeProperties` and :mod:`.devices` objects.  Bad data raises a one-line
:class:`~periodic_ocp.config.ConfigError` naming the key.  All values nondimensional (m0, Ω, R).

``[blade]``
    ``EIy``, ``EIz``, ``GJ``   baseline flap, lag, torsion stiffness /(m0Ω²R⁴) (> 0, required)
    ``km1``, ``km2``           mass radii of gyration /R (>= 0, required)
    ``mass``                   m/m0 (default 1)
    ``hub_offset``             root clamp station /R (default 0; or nodes[0])
    ``nodes``                  element boundaries from the hub offset to 1.0, strictly increasing
    ``n_elements``             instead of ``nodes``: equal elements from the hub offset (default 5)
    ``pitch_deg``              structural pitch θ0 at the root station (default 0)
    ``twist_deg_per_R``        linear pretwist dθ/dx (default 0)
    ``structural_damping``     β in C_s = β K_elastic (default 0; assumption, App. B.3 lost)
    ``radius_ft``              rotor radius in ft (needed by ``stiffness_unit = "per_ft"``)
    ``chord``                  c/R (needed by ``offset_chords``)
``[blade.root_element]``       flexure fractions of the root element: ``EIy``, ``EIz``, ``GJ``
                               (Tables 6.1, 7.1: EI_root/EI)
``[blade.element_fractions]``  per-element multipliers (lists, one per element): ``EIy``, ``EIz``,
                               ``GJ``, ``mass`` (a property may not be in both fraction tables)

``[devices.NAME]`` (any number; NAME labels the device in outputs) — ``type`` is one of

    ``root_element``    ``property`` (EIy | EIz | GJ), ``element`` (default 0)        Eq. 2.12–2.13
    ``dual_spring``     ``direction``, location, ``stiffness``, ``stiffness_unit``,
                        ``upsilon`` (υ in K′ = υK, /R²)                                Eq. 2.15–2.18
    ``torsion_spring``  location, ``stiffness``, ``stiffness_unit``                   Eq. 2.15, 2.22c
    ``single_spring``   ``direction``, location, ``stiffness``, ``stiffness_unit``,
                        ``alpha_deg``, offset                                          Eq. 2.19–2.24
    ``damper``          ``direction``, location, ``alpha_deg``, offset, and either ``damping``
                        (C̄ /(m0ΩR)) or ``target_damping_ratio`` (ζ of the first mode of
                        ``direction``) with ``sizing`` = "modal" (default) | "complex"  Eq. 2.30–2.36

    ``direction``       "flap" | "lag"
    location            ``node`` (boundary node 1…N) or ``radius`` (/R, must be a node)
    offset              ``offset`` (e /R) or ``offset_chords`` (e/c, needs ``blade.chord``)
    ``stiffness_unit``  "nondimensional" (default: /(m0Ω²R), torsion /(m0Ω²R³)) |
                        "per_R"  (× EI/R³, torsion × GJ/R²) |
                        "per_ft" (× EI/ft³, torsion × GJ/ft²; RECONSTRUCTED_DATA: Table 7.1's unit) |
                        "root_element" (× 12EI/l³, torsion × 7GJ/(3l): the diagonal end stiffness
                        of the root element, length l, baseline EI; RECONSTRUCTED_DATA: Table 6.1)

    ``[devices.NAME.modulation]``  ``harmonics`` (n ≥ 1), ``amplitude_percent`` (ΔPₙ, % of the
                        nominal value), ``phase_deg`` (φₙ): P(ψ) = P̄[1 + Σ ΔPₙ sin(nψ + φₙ)]

EI and GJ in the stiffness units are the baseline ``[blade]`` values (before root fractions).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..config import ConfigError, Table
from .devices import (Damper, DeviceError, DualSpring, Modulation, RootElementStiffness,
                      SingleSpring, TorsionSpring, size_dampers)
from .fem import BladeFEM, assemble
from .properties import BladeProperties, PropertyError

__all__ = ["BladeData", "read_blade", "read_devices", "read_blade_and_devices", "DEVICE_TYPES",
           "STIFFNESS_UNITS"]

DEVICE_TYPES = ("root_element", "dual_spring", "torsion_spring", "single_spring", "damper")
STIFFNESS_UNITS = ("nondimensional", "per_R", "per_ft", "root_element")
_FRACTION_KEYS = ("EIy", "EIz", "GJ", "mass")


@dataclass(frozen=True)
class BladeData:
    """A blade read from ``[blade]``: ``props`` plus the baseline stiffnesses and the dimensional
    data the device units refer to (``radius_ft``, ``chord``); ``fem`` the assembled bare blade."""

    props: BladeProperties
    EIy: float
    EIz: float
    GJ: float
    radius_ft: float | None
    chord: float | None
    fem: BladeFEM


def _prop_error(table: Table, err: PropertyError) -> ConfigError:
    return table.error(err.field, err.message)


def read_blade(table: Table) -> BladeData:
    """Read ``[blade]`` (see the module docstring); ``table`` is the blade table itself."""
    if "nodes" in table and "n_elements" in table:
        raise table.error("n_elements", "give either nodes or n_elements, not both")
    hub = table.float("hub_offset", None, ge=0.0, lt=1.0)
    if "nodes" in table:
        nodes = table.floats("nodes", min_length=2, ge=0.0, le=1.0)
        if hub is not None and abs(nodes[0] - hub) > 1e-12:
            raise table.error("nodes", f"nodes[0] = {nodes[0]} must equal hub_offset = {hub}")
    else:
        n = table.int("n_elements", 5, ge=1, le=1000)
        nodes = np.linspace(0.0 if hub is None else hub, 1.0, n + 1).tolist()
    base = {k: table.float(k, gt=0.0) for k in ("EIy", "EIz", "GJ")}
    kw = dict(base, mass=table.float("mass", 1.0, gt=0.0),
              km1=table.float("km1", ge=0.0), km2=table.float("km2", ge=0.0))
    pitch = math.radians(table.float("pitch_deg", 0.0, ge=-90.0, le=90.0))
    twist = math.radians(table.float("twist_deg_per_R", 0.0))
    beta = table.float("structural_damping", 0.0, ge=0.0)
    radius_ft = table.float("radius_ft", None, gt=0.0)
    chord = table.float("chord", None, gt=0.0, lt=1.0)
    try:
        props = BladeProperties(nodes=nodes, pitch=pitch, twist=twist, structural_damping=beta, **kw)
    except PropertyError as err:
        raise _prop_error(table, err) from None
    n_el = props.n_elements

    fractions: dict[str, np.ndarray] = {}
    root = table.table("root_element", {})
    for k in ("EIy", "EIz", "GJ"):
        f = root.float(k, None, gt=0.0)
        if f is not None:
            arr = np.ones(n_el)
            arr[0] = f
            fractions[k] = arr
    root.done()
    per = table.table("element_fractions", {})
    for k in _FRACTION_KEYS:
        if k in per:
            if k in fractions:
                raise per.error(k, f"{k} is already set by blade.root_element")
            fractions[k] = np.asarray(per.floats(k, length=n_el, gt=0.0))
    per.done()
    table.done()
    if fractions:
        props = props.with_fractions(**fractions)
    return BladeData(props=props, radius_ft=radius_ft, chord=chord, fem=assemble(props), **base)


def _modulation(t: Table) -> Modulation:
    if "modulation" not in t:
        return Modulation()
    m = t.table("modulation")
    h = m.ints("harmonics", [], ge=1, unique=True)
    a = m.floats("amplitude_percent", [0.0] * len(h))
    p = m.floats("phase_deg", [0.0] * len(h))
    for key, v in (("amplitude_percent", a), ("phase_deg", p)):
        if len(v) != len(h):
            raise m.error(key, f"expected {len(h)} values (one per harmonic), got {len(v)}")
    m.done()
    try:
        return Modulation(tuple(h), tuple(x / 100.0 for x in a), tuple(math.radians(x) for x in p))
    except DeviceError as err:
        raise m.error(err.field.split(".")[-1], err.message) from None


def _node(t: Table, blade: BladeData) -> int:
    props = blade.props
    if "node" in t and "radius" in t:
        raise t.error("radius", "give either node or radius, not both")
    if "radius" in t:
        r = t.float("radius", gt=0.0, le=1.0)
        try:
            i = props.node_index(r)
        except PropertyError as err:
            raise t.error("radius", err.message) from None
    else:
        i = t.int("node")
    if not 1 <= i <= props.n_elements:
        key = "radius" if "radius" in t else "node"
        raise t.error(key, f"node {i} does not exist or is the clamped root; free nodes are 1..{props.n_elements} "
                           f"at {[round(float(x), 6) for x in props.nodes[1:]]}")
    return i


def _offset(t: Table, blade: BladeData) -> float:
    if "offset" in t and "offset_chords" in t:
        raise t.error("offset_chords", "give either offset or offset_chords, not both")
    if "offset_chords" in t:
        e = t.float("offset_chords", ge=0.0)
        if blade.chord is None:
            raise t.error("offset_chords", "needs blade.chord (c/R)")
        return e * blade.chord
    return t.float("offset", ge=0.0)


def _stiffness(t: Table, blade: BladeData, family: str) -> float:
    """Nondimensional spring constant from ``stiffness`` in ``stiffness_unit``."""
    k = t.float("stiffness", ge=0.0)
    unit = t.str("stiffness_unit", "nondimensional", choices=STIFFNESS_UNITS)
    ref = {"flap": blade.EIy, "lag": blade.EIz, "torsion": blade.GJ}[family]
    torsion = family == "torsion"
    if unit == "nondimensional":
        return k
    if unit == "per_R":
        return k * ref
    if unit == "per_ft":
        if blade.radius_ft is None:
            raise t.error("stiffness_unit", "'per_ft' needs blade.radius_ft")
        return k * ref * blade.radius_ft ** (2 if torsion else 3)
    l0 = float(blade.props.lengths[0])
    return k * (7.0 * ref / (3.0 * l0) if torsion else 12.0 * ref / l0**3)


#: a spring stiffer than this multiple of the root element's end stiffness is a rigid link that only
#: ruins the conditioning of the stiffness matrix (assumption: double precision leaves ~1e-16 · 1e8 =
#: 1e-8 relative accuracy in the modes at that ratio)
MAX_STIFFNESS_RATIO = 1e8


def _checked_stiffness(t: Table, blade: BladeData, family: str) -> float:
    k = _stiffness(t, blade, family)
    ref = {"flap": blade.EIy, "lag": blade.EIz, "torsion": blade.GJ}[family]
    l0 = float(blade.props.lengths[0])
    end = 7.0 * ref / (3.0 * l0) if family == "torsion" else 12.0 * ref / l0**3
    if k > MAX_STIFFNESS_RATIO * end:
        raise t.error("stiffness", f"{k:.3g} (nondimensional) is {k / end:.2g} times the root element's end "
                                   f"stiffness: an ill-conditioned stiffness matrix (at most {MAX_STIFFNESS_RATIO:g} times)")
    return k


def _one_device(name: str, t: Table, blade: BladeData):
    typ = t.str("type", choices=DEVICE_TYPES)
    mod = _modulation(t)
    target = None
    if typ == "root_element":
        dev = RootElementStiffness(property=t.str("property", choices=("EIy", "EIz", "GJ")),
                                   element=t.int("element", 0, ge=0, le=blade.props.n_elements - 1),
                                   modulation=mod, name=name)
    elif typ == "torsion_spring":
        dev = TorsionSpring(node=_node(t, blade), stiffness=_checked_stiffness(t, blade, "torsion"),
                            modulation=mod, name=name)
    else:
        direction = t.str("direction", choices=("flap", "lag"))
        node = _node(t, blade)
        if typ == "dual_spring":
            dev = DualSpring(direction, node, _checked_stiffness(t, blade, direction), t.float("upsilon", ge=0.0),
                             mod, name)
        else:
            alpha = math.radians(t.float("alpha_deg", ge=-90.0, le=90.0))
            e = _offset(t, blade)
            if typ == "single_spring":
                dev = SingleSpring(direction, node, _checked_stiffness(t, blade, direction), alpha, e, mod, name)
            else:
                if ("damping" in t) == ("target_damping_ratio" in t):
                    raise t.error("damping", "give exactly one of damping or target_damping_ratio")
                if "damping" in t:
                    c = t.float("damping", ge=0.0)
                    if "sizing" in t:
                        raise t.error("sizing", "only used with target_damping_ratio")
                else:
                    target = (t.float("target_damping_ratio", gt=0.0, lt=1.0),
                              t.str("sizing", "modal", choices=("modal", "complex")))
                    c = 1.0     # placeholder, sized below
                dev = Damper(direction, node, c, alpha, e, mod, name)
    t.done()
    dev.check(blade.fem)
    return dev, target


def read_devices(problem: Table, blade: BladeData) -> list:
    """Read every ``[devices.NAME]`` table of ``problem`` (the table holding ``devices``).

    Dampers given a ``target_damping_ratio`` are sized on the bare blade plus all the other devices
    (:func:`~.devices.size_dampers`).  Returns the device objects in file order.
    """
    named = problem.named_tables("devices", {})
    devices, targets, tables = [], {}, {}
    for name, t in named.items():
        try:
            dev, target = _one_device(name, t, blade)
        except DeviceError as err:
            raise t.error(err.field, err.message) from None
        devices.append(dev)
        tables[name] = t
        if target is not None:
            targets[name] = target
    for definition in ("modal", "complex"):
        sub = {n: z for n, (z, d) in targets.items() if d == definition}
        if sub:
            try:
                devices = size_dampers(blade.fem, devices, sub, definition)
            except DeviceError as err:
                raise tables[err.field].error("target_damping_ratio", err.message) from None
    return devices


def read_blade_and_devices(problem: Table) -> tuple[BladeData, list]:
    """``read_blade(problem.table("blade"))`` and ``read_devices(problem, blade)``."""
    blade = read_blade(problem.table("blade"))
    return blade, read_devices(problem, blade)
