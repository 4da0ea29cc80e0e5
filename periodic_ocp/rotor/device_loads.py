"""Damper forces and flexbeam root loads of a solved rotor (seed §2.3.3, Eq. 2.33, 2.38–2.40).

With controllable dampers between the blade and the hub there are two load paths to the hub: the
flexbeam (the blade root) and the dampers.  The coupled model's root loads (:mod:`.coupled`,
``ROOT_LOADS``) are force summations of the aerodynamic and inertial loads — the *total* blade root
loads (Eq. 2.40), in which the damper forces cancel.  This module reports the two paths separately:

    S^flex = S − Σ_d S^damper_d,     M^flex = M − Σ_d M^damper_d          (Eq. 2.38–2.40)

Damper kinematics are those of :class:`~.devices.Damper` (Eq. 2.32–2.33): the piston velocity is
ΔL̇ = −u̇ sin α − e u̇′ cos α (u = w for the flap damper, v for the lag damper) at the attachment
station L (a FEM node), the damper force F = −C̄ (1 + m(ψ)) ΔL̇ [m0Ω²R²].  The velocities are
interpolated from the modal velocities, u̇ = S(L) Φ ṗ (:func:`~.fem.shape_matrices`), and m(ψ)
from the solution's control coefficients.

Geometry of the damper's own load path (rebuilt — the seed's Figs. 2.21–2.23 are lost; fixed by
the ΔL above with the hub end inboard of the attachment): the damper is a two-force member on the
line through the attachment point A = (L, 0, e) (flap: offset e along the blade's e_z; lag: (L, e,
0), offset along e_y), with unit vector d = (cos α, −sin α) on (e_x, e_u) from its hub end to A.
It pushes the blade with F d and the hub with −F d, so in the frame and sign convention of the
root loads (loads *on the hub*, blade frame e_x radial, e_y lead, e_z up, moments about the root
station x = e_h; :data:`~.coupled.ROOT_LOADS` = (Sr, Sx, Sz, Mφ, Mβ, Mζ)):

    S_r^damper = −F cos α,   S_u^damper = F sin α  (Eq. 2.39),
    flap: M_β^damper = −F (e cos α + ℓ sin α);   lag: M_ζ^damper = F (e cos α + ℓ sin α),

ℓ = L − e_h, and no torsion moment (the line meets the elastic axis' plane), so M_φ^flex = M_φ as in
the seed's Tables 8.2b/c.  The radial component and the moments are what Eq. 2.38's remark
("any direct damper contributions to the root radial shear force, and the blade root moments,
cancel out as well") implies; the seed's Table 8.2c (S_r^flex > S_r, M_ζ^flex > M_ζ at 1/rev) is
consistent with them.

Units: nondimensional, forces by m0Ω²R², moments by m0Ω²R³ — the units of the seed's Ch. 8 tables
(RECONSTRUCTED_DATA.md).  Our S_x is the lead-positive in-plane shear (the seed's drag shear has
the opposite sign); the tables compare amplitudes, which do not depend on it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.fourier import harmonics_from_samples
from .coupled import ROOT_LOADS, CoupledRotor, RotorResult
from .devices import Damper
from .fem import shape_matrices

__all__ = ["DamperHistory", "LoadPaths", "damper_history", "damper_hub_path", "load_paths",
           "harmonic_amplitudes", "percent_change"]

_U_ROW = {"flap": (0, 1), "lag": (3, 4)}        # (u, u′) rows of shape_matrices
_MOMENT_ROW = {"flap": 4, "lag": 5}             # Mβ, Mζ in ROOT_LOADS order
_MOMENT_SIGN = {"flap": -1.0, "lag": 1.0}


@dataclass(frozen=True)
class DamperHistory:
    """One damper over a revolution (arrays over ``psi``).

    Attributes
    ----------
    name : str
    psi : (n,) azimuth [rad]
    modulation : (n,) m(ψ), C(ψ) = C̄ (1 + m(ψ))
    piston_velocity : (n,) ΔL̇ [ΩR] (Eq. 2.32)
    force : (n,) F = −C(ψ) ΔL̇ [m0Ω²R²] (Eq. 2.33)
    hub : (6, n) the damper's load path to the hub in ROOT_LOADS order [m0Ω²R², m0Ω²R³]
    """

    name: str
    psi: np.ndarray
    modulation: np.ndarray
    piston_velocity: np.ndarray
    force: np.ndarray
    hub: np.ndarray


@dataclass(frozen=True)
class LoadPaths:
    """Total, flexbeam and damper root loads of one solution over a revolution.

    Attributes
    ----------
    psi : (n,) uniform azimuths over one revolution (endpoint excluded)
    total : (6, n) total blade root loads (Eq. 2.40), ROOT_LOADS order
    flexbeam : (6, n) flexbeam root loads (Eq. 2.38), total − Σ damper paths
    dampers : dict name -> DamperHistory
    tip : (3, n) tip w, v [R] and φ [rad]
    """

    psi: np.ndarray
    total: np.ndarray
    flexbeam: np.ndarray
    dampers: dict
    tip: np.ndarray

    def amplitudes(self, harmonics=range(1, 6)) -> dict:
        """Amplitudes of ``harmonics`` (default 1–5/rev): {"total": {Sr: [...]}, "flexbeam": …,
        "damper_force": {name: [...]}, "tip": {w, v, phi}} — the layout of Tables 8.2b–e."""
        H = list(harmonics)
        tot = harmonic_amplitudes(self.total, H)
        flex = harmonic_amplitudes(self.flexbeam, H)
        tip = harmonic_amplitudes(self.tip, H)
        return dict(total={k: tot[i].tolist() for i, k in enumerate(ROOT_LOADS)},
                    flexbeam={k: flex[i].tolist() for i, k in enumerate(ROOT_LOADS)},
                    damper_force={n: harmonic_amplitudes(d.force[None, :], H)[0].tolist()
                                  for n, d in self.dampers.items()},
                    tip={k: tip[i].tolist() for i, k in enumerate(("w", "v", "phi"))})


def harmonic_amplitudes(samples: np.ndarray, harmonics) -> np.ndarray:
    """Amplitudes √(a_n² + b_n²) of ``harmonics`` (n ≥ 1) of uniform samples (rows × n)."""
    H = [int(n) for n in harmonics]
    if any(n < 1 for n in H):
        raise ValueError(f"harmonics must be >= 1, got {H}")
    c = harmonics_from_samples(np.atleast_2d(samples), H)
    return np.hypot(c[:, 0::2], c[:, 1::2])


def percent_change(new, base) -> np.ndarray:
    """100 (new − base)/base, elementwise (the seed's "change in harmonics (% baseline)")."""
    new, base = np.asarray(new, float), np.asarray(base, float)
    return 100.0 * (new - base) / base


def damper_hub_path(damper: Damper, force, hub_offset: float, attachment: float) -> np.ndarray:
    """The damper's loads on the hub, (6, n) in ROOT_LOADS order, for damper force(s) F.

    Parameters
    ----------
    damper : Damper (direction, alpha [rad], offset e [R])
    force : (n,) F [m0Ω²R²]
    hub_offset : e_h, the root station the moments are taken about [R]
    attachment : L, the attachment station [R]
    """
    F = np.atleast_1d(np.asarray(force, float))
    a, e, arm = damper.alpha, damper.offset, attachment - hub_offset
    out = np.zeros((6, F.size))
    out[0] = -F * np.cos(a)
    out[1 if damper.direction == "lag" else 2] = F * np.sin(a)
    out[_MOMENT_ROW[damper.direction]] = _MOMENT_SIGN[damper.direction] * F * (e * np.cos(a) + arm * np.sin(a))
    return out


def _modulation(cr: CoupledRotor, res: RotorResult, name: str, psi: np.ndarray) -> np.ndarray:
    for c in cr.controls:
        if c.name == name:
            return c.evaluate(res.solution.controls[name], psi, 2 * np.pi)
    return np.zeros_like(psi)


def damper_history(cr: CoupledRotor, res: RotorResult, damper: Damper, psi: np.ndarray) -> DamperHistory:
    """Modulation, piston velocity, force and hub path of ``damper`` at azimuths ``psi``."""
    props = cr.fem.props
    L = float(props.nodes[damper.node])
    nm = cr.basis.n_modes
    pdot = res.solution.x(psi)[nm:]                           # (nm, n) modal velocities
    S = shape_matrices(props, [L])[0] @ cr.basis.modes.shapes  # (8, nm) at the attachment
    iu, iup = _U_ROW[damper.direction]
    ud, upd = S[iu] @ pdot, S[iup] @ pdot
    dLdot = -np.sin(damper.alpha) * ud - damper.offset * np.cos(damper.alpha) * upd   # Eq. 2.32
    m = _modulation(cr, res, damper.name, psi)
    F = -damper.damping * (1.0 + m) * dLdot                                            # Eq. 2.33
    hub = damper_hub_path(damper, F, float(props.nodes[0]), L)
    return DamperHistory(damper.name, psi, m, dLdot, F, hub)


def load_paths(cr: CoupledRotor, res: RotorResult, n: int = 360) -> LoadPaths:
    """Total, flexbeam and damper root loads of ``res`` at ``n`` uniform azimuths (Eq. 2.38–2.40).

    Parameters
    ----------
    cr : the CoupledRotor that produced ``res`` (``SemiActiveRotor.cr``)
    res : RotorResult
    n : samples per revolution (≥ 12 for the 1–5/rev harmonics; 360 by default)
    """
    if n < 12:
        raise ValueError(f"need at least 12 samples per revolution for 1-5/rev harmonics, got {n}")
    s = cr.sample(res.solution, n)
    psi = s["psi"]
    dampers = {d.name: damper_history(cr, res, d, psi) for d in cr.devices if isinstance(d, Damper)}
    device = sum((h.hub for h in dampers.values()), np.zeros_like(s["root"]))
    return LoadPaths(psi=psi, total=s["root"], flexbeam=s["root"] - device, dampers=dampers, tip=s["tip"])
