"""Helicopter, rotor and fuselage data of the seed's Table H.1, and the derived nondimensional factors.

Source: dissertation ``seeds/000_3a89ad2f61321e1a.txt``, Appendix H, Table H.1 ("Rotor and fuselage
properties"), and Appendix A (fuselage, horizontal tail, tail rotor loads).  Every value the seed
does not print is marked **assumption** with its source where the field is defined.

Conventions (DESIGN.md): lengths by R, time by 1/Ω (ψ = Ωt), forces by m0Ω²R², moments by m0Ω²R³,
velocities by ΩR.  Hub/body axes: x aft, y to starboard (the advancing side, ψ = 90°), z up the
shaft; the shaft is fixed in the fuselage without built-in tilt (assumption), so the body axes are
the hub axes.  Positions of the tail surfaces are in these axes: x measured aft from the rotor
shaft, z measured up from the centre of gravity (assumption: Table H.1 gives (x_tr/R, z_tr/R) =
(1.2, 0.2) and h/R = 0.2 without naming the datum; z_tr = h puts the tail rotor at hub height).

Air density in the nondimensional model
---------------------------------------
The blade aerodynamics are nondimensionalised with the Lock number, ρcR/m0 = γ/(3a) (γ = ρacR⁴/I_b,
I_b = m0R³/3), so the air density the rotor loads carry is fixed by γ.  Everything here that needs
ρπR²/m0 — the thrust coefficient, the fuselage and tail dynamic pressure — uses the single value

    ρ̄ = ρπR²/m0 = γN/(3aσ)          (:attr:`RotorData.rho_bar`; C_T = T̄·3aσ/(γN))

so that the rotor, the fuselage and the tails see the same air.  Table H.1 is consistent to about
2 %: with σ = 0.1 ρ̄ = 14.75; with c/R = 0.08 instead of σ (Nc/πR = 0.1019) ρ̄ = γπ/(3a c/R) = 14.48;
from the sea-level density 0.002377 slug/ft³ ρ̄ = 14.52.  ``air_density`` is used only for dimensional
reports (C_T from pounds) and the consistency checks (:attr:`RotorData.air_density_from_lock`).

:func:`read_rotor_data` reads the ``[rotor]``, ``[tail_rotor]``, ``[horizontal_tail]``, ``[fuselage]``
and ``[air]`` tables of a problem file (``problems/data/rotor_table_h1.toml`` holds Table H.1; a
problem file pulls it in with ``include = ["data/rotor_table_h1.toml"]``).  A missing key takes the
Table H.1 value; an unknown key or a bad value raises a one-line ConfigError naming the key.

The blade stiffnesses of Table H.1 (EIy, EIz, GJ /(m0Ω²R⁴) = 0.008345, 0.023198, 0.003822) belong to
the structural model and are read from ``[blade]`` (:mod:`.blade_config`); twist, precone and root
cut-out are blade-model data too and are not here.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

from ..config import ConfigError, Table

__all__ = ["RotorData", "RotorDataError", "read_rotor_data", "TABLE_H1"]

class RotorDataError(ValueError):
    """Invalid rotor data; ``field`` names the quantity."""

    def __init__(self, field: str, message: str):
        super().__init__(f"{field}: {message}")
        self.field = field
        self.message = message


#: relative tolerance of the solidity and air-density consistency checks: Table H.1 itself is
#: consistent to 2 % (σ = 0.1 against Nc/πR = 0.1019; ρ̄ = 14.75 against 14.52, module docstring)
SOLIDITY_TOLERANCE = 0.05


@dataclass(frozen=True)
class RotorData:
    """Table H.1 (main rotor, tail rotor, horizontal tail, fuselage, weight) plus marked assumptions.

    Dimensional inputs carry their unit in the name; everything else is nondimensional (by R, m0, Ω)
    or a plain coefficient.  The derived nondimensional factors are properties.
    """

    # --- main rotor (Table H.1, "Main Rotor Properties") -------------------------------------------
    n_blades: int = 4                 #: Table H.1: number of blades N
    lock_number: float = 6.34         #: Table H.1: Lock number γ = ρacR⁴/I_b
    solidity: float = 0.1             #: Table H.1: solidity σ (Nc/πR = 0.1019 with c/R = 0.08)
    omega_rad_s: float = 40.1234      #: Table H.1: rotational speed Ω, rad/s
    ct_over_sigma: float = 0.07       #: Table H.1: C_T/σ (the weight coefficient the rotor is sized for)
    radius_ft: float = 16.2           #: Table H.1: blade radius R, ft
    chord: float = 0.08               #: Table H.1: blade chord c/R
    m0_slug_ft: float = 0.135         #: Table H.1: reference mass per unit length m0, slug/ft
    # --- rotor blade aerodynamics (Table H.1, "Rotor Blade Properties") -------------------------
    lift_slope: float = 5.73          #: Table H.1: lift-curve slope a, 1/rad
    cd0: float = 0.0095               #: Table H.1: skin-friction (profile) drag coefficient Cd0
    cd2: float = 0.2                  #: Table H.1: induced drag coefficient Cd2 (c_d = Cd0 + Cd2 α²)
    cm0: float = 0.0                  #: Table H.1: pitching-moment coefficient Cm
    #: Table H.1: rotating flap / lag / torsion natural frequencies, per rev.  RECONSTRUCTED_DATA.md:
    #: these are the Ch. 7 single-spring (Table 7.1) blade's; the uniform blade has 1.147, 3.405 /
    #: 0.750, 4.372 / 4.590, 13.604 (Table 8.1).  Reference values; the blade model computes its own.
    flap_frequencies: tuple = (1.147, 3.399)
    lag_frequencies: tuple = (0.750, 4.364)
    torsion_frequencies: tuple = (4.590, 13.595)
    # --- tail rotor (Table H.1, "Tail Rotor Properties"; Appendix A.3) ---------------------------
    tr_n_blades: int = 4              #: Table H.1: number of tail-rotor blades N_tr
    tr_radius_ft: float = 3.24        #: Table H.1: tail-rotor radius R_tr, ft
    tr_solidity: float = 0.15         #: Table H.1: tail-rotor solidity σ_tr
    tr_speed_ratio: float = 5.0       #: Table H.1: Ω_tr = 5Ω
    tr_lift_slope: float = 6.0        #: Table H.1: tail-rotor lift-curve slope a_tr, 1/rad
    tr_x: float = 1.2                 #: Table H.1: tail-rotor hub x_tr/R (aft of the shaft)
    tr_z: float = 0.2                 #: Table H.1: tail-rotor hub z_tr/R (above the CG, assumption on datum)
    # --- horizontal tail (Table H.1, "Horizontal Tail Properties"; Appendix A.2) -----------------
    ht_area_ratio: float = 0.011      #: Table H.1: S_ht/(πR²)
    ht_lift_slope: float = 6.0        #: Table H.1: a_ht, 1/rad
    ht_x: float = 0.95                #: Table H.1: x_ht/R (aft of the shaft)
    ht_z: float = 0.0                 #: assumption (not in the seed): tail at the CG height
    ht_incidence_deg: float = 0.0     #: assumption (not in the seed): no incidence to the shaft normal
    ht_downwash_deg: float = 0.0      #: assumption (not in the seed): no rotor/fuselage downwash at the tail
    # --- fuselage (Table H.1, "Fuselage Properties"; Appendix A.1) --------------------------------
    weight_lb: float = 5800.0         #: Table H.1: net weight W, lb
    x_cg: float = 0.0                 #: Table H.1: CG x_cg/R (aft of the shaft)
    y_cg: float = 0.0                 #: Table H.1: CG y_cg/R (to starboard of the shaft)
    hub_height: float = 0.2           #: Table H.1: hub h/R above the CG
    #: assumption: f/A, fuselage equivalent flat-plate area over disk area πR².  Not printed in the
    #: seed; RECONSTRUCTED_DATA.md: 0.01 reproduces the seed's torque Mz0 = 5244 ft·lb at μ = 0.3.
    f_over_A: float = 0.01
    #: assumption: fuselage side-force and moment coefficients of Appendix A.1 (C_yf, C_mxf, C_myf,
    #: C_mzf), all 0 (the seed prints no values).  Used as Y_F = q A C_yf, M_F = q A R C_m·f.
    fus_C_yf: float = 0.0
    fus_C_mxf: float = 0.0
    fus_C_myf: float = 0.0
    fus_C_mzf: float = 0.0
    # --- air (not in the seed) ---------------------------------------------------------------------
    #: assumption: ISA sea-level density, slug/ft³ (consistent with γ, m0, c, a to 0.25 %, see
    #: :attr:`air_density_from_lock`).  Dimensional reports only; the model uses :attr:`rho_bar`.
    air_density_slug_ft3: float = 0.002377
    #: assumption: ISA sea-level speed of sound, ft/s.
    speed_of_sound_ft_s: float = 1116.4

    def __post_init__(self):
        pos = ("lock_number", "omega_rad_s", "ct_over_sigma", "radius_ft", "chord", "m0_slug_ft",
               "lift_slope", "tr_radius_ft", "tr_speed_ratio", "tr_lift_slope", "weight_lb",
               "air_density_slug_ft3", "speed_of_sound_ft_s")
        nonneg = ("cd0", "cd2", "ht_area_ratio", "ht_lift_slope", "f_over_A", "hub_height")
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name in ("n_blades", "tr_n_blades"):
                if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                    raise RotorDataError(f.name, f"must be a positive integer, got {v!r}")
            elif f.name.endswith("_frequencies"):
                if not isinstance(v, tuple) or not all(
                        isinstance(x, (int, float)) and math.isfinite(x) and x > 0 for x in v):
                    raise RotorDataError(f.name, f"must be a tuple of positive numbers, got {v!r}")
            else:
                if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                    raise RotorDataError(f.name, f"must be a finite number, got {v!r}")
                if f.name in pos and not v > 0:
                    raise RotorDataError(f.name, f"must be > 0, got {v}")
                if f.name in nonneg and not v >= 0:
                    raise RotorDataError(f.name, f"must be >= 0, got {v}")
        for name in ("solidity", "tr_solidity"):
            v = getattr(self, name)
            if not 0 < v < 1:
                raise RotorDataError(name, f"must be in (0, 1), got {v}")
        if not self.chord < 1:
            raise RotorDataError("chord", f"c/R must be < 1, got {self.chord}")
        if self.n_blades < 2:
            raise RotorDataError("n_blades", f"the hub-load summation needs N >= 2, got {self.n_blades}")
        # the blade count is data: N enters ρ̄ = γN/(3aσ) (the air the rotor, fuselage and tails see)
        # through N/σ.  Held fixed when N changes: the blade (c/R, γ, a), so σ must follow Nc/πR —
        # otherwise a new N silently changes the air density.
        geo = self.geometric_solidity
        if abs(geo - self.solidity) > SOLIDITY_TOLERANCE * self.solidity:
            raise RotorDataError(
                "n_blades", f"N = {self.n_blades} with c/R = {self.chord:g} gives the solidity Nc/πR = {geo:.4g}, "
                f"not σ = {self.solidity:g} ({100 * abs(geo / self.solidity - 1):.0f} % off): ρ̄ = γN/(3aσ) would "
                f"change with N; give rotor.solidity = {geo:.4g} (the blade held fixed)")
        rb, rd = self.rho_bar, self.rho_bar_dimensional
        if abs(rb - rd) > SOLIDITY_TOLERANCE * rd:
            raise RotorDataError(
                "lock_number", f"ρ̄ = γN/(3aσ) = {rb:.4g} disagrees with ρπR²/m0 = {rd:.4g} from the air density "
                f"({100 * abs(rb / rd - 1):.0f} % off): check lock_number, n_blades, solidity, lift_slope")

    # --- units ------------------------------------------------------------------------------------
    @property
    def tip_speed_ft_s(self) -> float:
        """ΩR, ft/s (the velocity unit)."""
        return self.omega_rad_s * self.radius_ft

    @property
    def force_unit_lb(self) -> float:
        """m0Ω²R², lb (≈ 57,040 lb for Table H.1): the force unit."""
        return self.m0_slug_ft * self.omega_rad_s**2 * self.radius_ft**2

    @property
    def moment_unit_ftlb(self) -> float:
        """m0Ω²R³, ft·lb: the moment unit."""
        return self.force_unit_lb * self.radius_ft

    @property
    def weight(self) -> float:
        """W̄ = W/(m0Ω²R²)."""
        return self.weight_lb / self.force_unit_lb

    # --- air --------------------------------------------------------------------------------------
    @property
    def rho_c_R_over_m0(self) -> float:
        """ρcR/m0 = γ/(3a): the sectional air-load factor of the blade aerodynamics (uniform I_b = m0R³/3)."""
        return self.lock_number / (3.0 * self.lift_slope)

    @property
    def rho_bar(self) -> float:
        """ρπR²/m0 = γN/(3aσ), the nondimensional air density of the whole model (module docstring)."""
        return self.lock_number * self.n_blades / (3.0 * self.lift_slope * self.solidity)

    @property
    def ct_per_force(self) -> float:
        """C_T per unit nondimensional thrust: C_T = T̄ · 3aσ/(γN) = T̄/ρ̄."""
        return 1.0 / self.rho_bar

    def dynamic_pressure(self, mu):
        """½ρV²πR²/(m0Ω²R²) = ½ μ² ρ̄ for advance ratio μ = V/(ΩR) (NumPy or CasADi)."""
        return 0.5 * self.rho_bar * mu * mu

    @property
    def air_density_from_lock(self) -> float:
        """ρ = γ m0/(3 a c R), slug/ft³: the density implied by γ, m0, a and c/R (I_b = m0R³/3)."""
        return self.lock_number * self.m0_slug_ft / (3.0 * self.lift_slope * self.chord * self.radius_ft**2)

    @property
    def rho_bar_dimensional(self) -> float:
        """ρπR²/m0 from :attr:`air_density_slug_ft3` (reports; the model uses :attr:`rho_bar`)."""
        return self.air_density_slug_ft3 * math.pi * self.radius_ft**2 / self.m0_slug_ft

    @property
    def tip_mach(self) -> float:
        """Hover tip Mach number ΩR/a∞."""
        return self.tip_speed_ft_s / self.speed_of_sound_ft_s

    @property
    def geometric_solidity(self) -> float:
        """Nc/(πR) from c/R (0.1019 for Table H.1, which prints σ = 0.1)."""
        return self.n_blades * self.chord / math.pi

    @property
    def c_w(self) -> float:
        """Weight coefficient C_W = W̄/ρ̄."""
        return self.weight * self.ct_per_force

    # --- tail rotor -------------------------------------------------------------------------------
    @property
    def tr_radius(self) -> float:
        """R_tr/R."""
        return self.tr_radius_ft / self.radius_ft

    @property
    def tr_tip_speed(self) -> float:
        """Ω_tr R_tr/(ΩR)."""
        return self.tr_speed_ratio * self.tr_radius

    def tr_advance_ratio(self, mu):
        """μ_tr = V/(Ω_tr R_tr) for the main-rotor advance ratio μ = V/(ΩR)."""
        return mu / self.tr_tip_speed

    @property
    def tr_ct_per_force(self) -> float:
        """C_T,tr per unit nondimensional tail-rotor thrust T̄_tr (by m0Ω²R²):
        C_T,tr = T̄_tr / (ρ̄ (R_tr/R)² (Ω_trR_tr/ΩR)²)."""
        return 1.0 / (self.rho_bar * self.tr_radius**2 * self.tr_tip_speed**2)

    def speed_of_flight_ft_s(self, mu) -> float:
        """V = μΩR, ft/s."""
        return mu * self.tip_speed_ft_s


TABLE_H1 = RotorData()
"""The Table H.1 data set with the assumptions above."""

# (problem-file table, key, RotorData field, reader options)
_SCHEMA = {
    "rotor": [
        ("n_blades", "n_blades", "int", dict(ge=2)),
        ("lock_number", "lock_number", "float", dict(gt=0)),
        ("solidity", "solidity", "float", dict(gt=0, lt=1)),
        ("omega_rad_s", "omega_rad_s", "float", dict(gt=0)),
        ("ct_over_sigma", "ct_over_sigma", "float", dict(gt=0)),
        ("radius_ft", "radius_ft", "float", dict(gt=0)),
        ("chord", "chord", "float", dict(gt=0, lt=1)),
        ("m0_slug_ft", "m0_slug_ft", "float", dict(gt=0)),
        ("lift_slope", "lift_slope", "float", dict(gt=0)),
        ("cd0", "cd0", "float", dict(ge=0)),
        ("cd2", "cd2", "float", dict(ge=0)),
        ("cm0", "cm0", "float", {}),
        ("flap_frequencies", "flap_frequencies", "floats", dict(gt=0, min_length=1)),
        ("lag_frequencies", "lag_frequencies", "floats", dict(gt=0, min_length=1)),
        ("torsion_frequencies", "torsion_frequencies", "floats", dict(gt=0, min_length=1)),
    ],
    "tail_rotor": [
        ("n_blades", "tr_n_blades", "int", dict(ge=1)),
        ("radius_ft", "tr_radius_ft", "float", dict(gt=0)),
        ("solidity", "tr_solidity", "float", dict(gt=0, lt=1)),
        ("speed_ratio", "tr_speed_ratio", "float", dict(gt=0)),
        ("lift_slope", "tr_lift_slope", "float", dict(gt=0)),
        ("x", "tr_x", "float", {}),
        ("z", "tr_z", "float", {}),
    ],
    "horizontal_tail": [
        ("area_ratio", "ht_area_ratio", "float", dict(ge=0)),
        ("lift_slope", "ht_lift_slope", "float", dict(ge=0)),
        ("x", "ht_x", "float", {}),
        ("z", "ht_z", "float", {}),
        ("incidence_deg", "ht_incidence_deg", "float", dict(ge=-30, le=30)),
        ("downwash_deg", "ht_downwash_deg", "float", dict(ge=-30, le=30)),
    ],
    "fuselage": [
        ("weight_lb", "weight_lb", "float", dict(gt=0)),
        ("x_cg", "x_cg", "float", {}),
        ("y_cg", "y_cg", "float", {}),
        ("hub_height", "hub_height", "float", dict(ge=0)),
        ("f_over_A", "f_over_A", "float", dict(ge=0)),
        ("C_yf", "fus_C_yf", "float", {}),
        ("C_mxf", "fus_C_mxf", "float", {}),
        ("C_myf", "fus_C_myf", "float", {}),
        ("C_mzf", "fus_C_mzf", "float", {}),
    ],
    "air": [
        ("density_slug_ft3", "air_density_slug_ft3", "float", dict(gt=0)),
        ("speed_of_sound_ft_s", "speed_of_sound_ft_s", "float", dict(gt=0)),
    ],
}


def read_rotor_data(problem: Table) -> RotorData:
    """RotorData from the ``[rotor]``, ``[tail_rotor]``, ``[horizontal_tail]``, ``[fuselage]`` and
    ``[air]`` tables of a problem file (each optional; a missing key takes its Table H.1 value).

    Parameters
    ----------
    problem : periodic_ocp.config.Table
        The top-level problem table (e.g. from :func:`periodic_ocp.config.load_problem`).

    Raises
    ------
    ConfigError
        One line naming the key, for an unknown key, a wrong type or an out-of-range value.
    """
    values = {}
    for name, schema in _SCHEMA.items():
        t = problem.table(name, {})
        for key, field_name, kind, opts in schema:
            default = getattr(TABLE_H1, field_name)
            if kind == "int":
                values[field_name] = t.int(key, default, **opts)
            elif kind == "floats":
                values[field_name] = tuple(t.floats(key, list(default), **opts))
            else:
                values[field_name] = t.float(key, default, **opts)
        t.done()
    try:
        return RotorData(**values)
    except RotorDataError as exc:  # cross-field checks not covered by the readers: name the file's key
        where = next((f"{table}.{key}" for table, schema in _SCHEMA.items() for key, field_name, _, _ in schema
                      if field_name == exc.field), exc.field)
        raise ConfigError(f"{problem.source}: {where}: {exc.message}") from None
