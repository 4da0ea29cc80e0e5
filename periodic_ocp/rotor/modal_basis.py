"""The blade's reduced modal basis sampled at spanwise quadrature stations (numpy, built once).

The aeroelastic equations (Eq. 2.8) are written in modal coordinates p, q = Φ p (Eq. 2.7–2.8), with
the distributed inertial and aerodynamic loads evaluated at spanwise Gauss stations and projected
back on the modes by virtual work.  This module precomputes, for a blade, its devices and a chosen
mode set:

* the stations ``x`` (Gauss–Legendre on every element, the element containing the root cut-out
  split there), weights ``w``, and which stations carry airloads;
* the modal shape rows ``S[g] = shape(x_g) Φ`` for (w, w′, w″, v, v′, v″, φ, φ′);
* the foreshortening forms ``G[g] = Φᵀ[∫ₑ^{x_g}(S_w′ᵀS_w′ + S_v′ᵀS_v′) dξ]Φ`` so that the axial
  shortening of the elastic axis is ``u(x_g) = −½ pᵀ G[g] p`` exactly for the FEM polynomials
  (Hodges–Dowell inextensional kinematics, NASA TN D-7818);
* modal mass, stiffness and damping of the blade with its devices at nominal values
  (``M = I``, ``K = diag(ω²)``) and the modal unit matrices of every device (Eq. 2.14, 2.37);
* the structural pitch θ_s(x) at which the FEM bending stiffness was assembled.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .devices import total_matrices
from .fem import BladeFEM, shape_matrices
from .modes import Modes, project, rotating_modes

__all__ = ["ModalBasis", "modal_basis", "stations"]

ROWS = {"w": 0, "w'": 1, "w''": 2, "v": 3, "v'": 4, "v''": 5, "phi": 6, "phi'": 7}


def stations(nodes: np.ndarray, n_gauss: int, breaks=()) -> tuple[np.ndarray, np.ndarray]:
    """Gauss–Legendre stations and weights on every interval between ``nodes`` ∪ ``breaks``."""
    pts = np.unique(np.concatenate([np.asarray(nodes, float),
                                    [b for b in breaks if nodes[0] < b < nodes[-1]]]))
    g, w = np.polynomial.legendre.leggauss(int(n_gauss))
    a, l = pts[:-1, None], np.diff(pts)[:, None]
    return (a + l * 0.5 * (g + 1.0)).ravel(), (l * 0.5 * w).ravel()


def _foreshortening(props, Phi: np.ndarray, x: np.ndarray) -> np.ndarray:
    """G[g] = Φᵀ ∫_{e}^{x_g} (S_w′ᵀ S_w′ + S_v′ᵀ S_v′) dξ Φ, integrated exactly (degree-4 integrand)."""
    nodes = props.nodes
    gq, wq = np.polynomial.legendre.leggauss(4)

    def integral(a: float, b: float) -> np.ndarray:
        if b <= a:
            return np.zeros((Phi.shape[1],) * 2)
        xs = a + (b - a) * 0.5 * (gq + 1.0)
        S = shape_matrices(props, xs) @ Phi  # (4, 8, nm)
        wp, vp = S[:, 1, :], S[:, 4, :]
        return 0.5 * (b - a) * (np.einsum("k,ki,kj->ij", wq, wp, wp) + np.einsum("k,ki,kj->ij", wq, vp, vp))

    # cumulative over whole elements, then the partial element up to each station
    cum = [np.zeros((Phi.shape[1],) * 2)]
    for a, b in zip(nodes[:-1], nodes[1:]):
        cum.append(cum[-1] + integral(a, b))
    G = np.empty((x.size, Phi.shape[1], Phi.shape[1]))
    for g, xg in enumerate(x):
        e = min(int(np.searchsorted(nodes, xg, side="right")) - 1, len(nodes) - 2)
        # integrate within the element of xg (stations never sit on a node)
        G[g] = cum[e] + integral(nodes[e], xg)
    return G


@dataclass(frozen=True)
class ModalBasis:
    """Modal shapes and section properties at the spanwise stations (all nondimensional).

    Attributes
    ----------
    x, w : (ng,) stations and quadrature weights over the elastic span [e, 1]
    aero : (ng,) 1.0 where the station is outboard of the root cut-out (carries airloads), else 0
    S : (ng, 8, nm) modal shape rows (w, w′, w″, v, v′, v″, φ, φ′)
    G : (ng, nm, nm) foreshortening forms, u = −½ pᵀ G p
    mass, Im, dk2 : (ng,) m, m(km1² + km2²) (polar inertia), m(km2² − km1²) (propeller moment)
    EIy, EIz : (ng,) bending stiffnesses at the stations
    theta_s : (ng,) structural pitch at which the FEM bending stiffness was assembled [rad]
    twist : (ng,) built-in twist θ_tw(x) of the aerodynamic pitch [rad] (= θ_s − θ_s(e))
    K, C : (nm, nm) modal stiffness diag(ω²) and damping (structural + nominal dampers); M = I
    device_unit : dict name -> (kind, (nm, nm)) modal unit matrices of the modulated devices
    modes : Modes (frequencies, families, full shapes)
    hub_offset : float
    """

    x: np.ndarray
    w: np.ndarray
    aero: np.ndarray
    S: np.ndarray
    G: np.ndarray
    mass: np.ndarray
    Im: np.ndarray
    dk2: np.ndarray
    EIy: np.ndarray
    EIz: np.ndarray
    theta_s: np.ndarray
    twist: np.ndarray
    K: np.ndarray
    C: np.ndarray
    device_unit: dict
    modes: Modes
    hub_offset: float
    tip: np.ndarray = field(repr=False, default=None)  # (8, nm) shape rows at the tip

    @property
    def n_modes(self) -> int:
        return self.K.shape[0]

    @property
    def frequencies(self) -> np.ndarray:
        return self.modes.frequencies


def modal_basis(fem: BladeFEM, devices=(), mode_set="2F/2L/2T", *, n_gauss: int = 4,
                root_cutout: float = 0.0, n_compute: int | None = None) -> ModalBasis:
    """Build the :class:`ModalBasis` of a blade with devices at their nominal values.

    Parameters
    ----------
    fem : BladeFEM
    devices : list of rotor.devices objects (their nominal matrices enter the modes; the modulated
        ones also give unit matrices, keyed by device name)
    mode_set : str, e.g. "2F/2L/2T" (Ch. 4–6) or "4F/4L/2T" (Ch. 7–8, Appendix I)
    n_gauss : stations per interval
    root_cutout : x below which no airloads act (assumption; the seed gives none)
    """
    props = fem.props
    M, C, K = total_matrices(fem, devices)
    modes = rotating_modes(M, K, fem.dofmap, n_compute).select(mode_set)
    Phi = modes.shapes
    x, w = stations(props.nodes, n_gauss, breaks=(root_cutout,))
    S = shape_matrices(props, x) @ Phi
    e = props.element_of(x)
    m = props.mass[e]
    Km = project(Phi, K)
    Cm = project(Phi, C)
    units = {d.name: (d.kind, project(Phi, d.unit_matrix(fem))) for d in devices}
    theta_s = np.asarray(props.theta(x), float) * np.ones_like(x)
    return ModalBasis(
        x=x, w=w, aero=(x >= root_cutout).astype(float), S=S, G=_foreshortening(props, Phi, x),
        mass=m, Im=m * (props.km1[e] ** 2 + props.km2[e] ** 2), dk2=m * (props.km2[e] ** 2 - props.km1[e] ** 2),
        EIy=props.EIy[e], EIz=props.EIz[e], theta_s=theta_s, twist=theta_s - float(props.theta(props.nodes[0])),
        K=0.5 * (Km + Km.T), C=0.5 * (Cm + Cm.T), device_unit=units, modes=modes,
        hub_offset=float(props.nodes[0]), tip=(shape_matrices(props, [1.0]) @ Phi)[0])
