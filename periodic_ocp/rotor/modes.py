"""Rotating natural modes, mode classification and modal reduction (seed Eq. 2.7–2.8, App. I).

Undamped modes solve (K − ω²M)φ = 0 (Eq. 2.7) with the centrifugal terms at the nominal rotor
speed, by ``scipy.linalg.eigh``; ω is per rev (time by 1/Ω).  Shapes are mass-normalised,
ΦᵀMΦ = I, and signed so that the largest tip displacement of their dominant family is positive.
Each mode is classified flap, lag or torsion by its kinetic-energy fraction per DOF family,
e_f = φ_fᵀ M_ff φ_f (the mass matrix has no inter-family blocks, so the fractions sum to 1).
Modal matrices (Eq. 2.8) are M̄ = ΦᵀMΦ, C̄ = ΦᵀCΦ, K̄ = ΦᵀKΦ; :func:`project` applies Φᵀ A Φ to any
nodal stiffness or damping change (a device's unit matrix, Eq. 2.14/2.37).

Damped modes (:func:`damped_modes`) are the complex eigenvalues λ of the first-order system
[[0, I], [−M⁻¹K, −M⁻¹C]]; the damping ratio of a mode is ζ = −Re λ / |λ| and its natural frequency
|λ|.  This is the definition used to size the Ch. 8 dampers (Table 8.1: 8 % flap, 11 % lag); the
classical modal estimate ζ ≈ φᵀCφ / (2ω) (mass-normalised φ) is reported beside it.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .fem import DofMap

__all__ = ["Modes", "DampedModes", "rotating_modes", "damped_modes", "parse_mode_set",
           "modal_matrices", "project", "energy_fractions", "FAMILIES"]

FAMILIES = ("flap", "lag", "torsion")
_LETTER = {"F": "flap", "L": "lag", "T": "torsion"}


def energy_fractions(shapes: np.ndarray, M: np.ndarray, dofmap: DofMap) -> np.ndarray:
    """(n_modes, 3) kinetic-energy fractions of each mode in the flap, lag and torsion DOFs."""
    shapes = np.atleast_2d(shapes.T).T
    out = np.empty((shapes.shape[1], 3))
    for j, s in enumerate((dofmap.flap, dofmap.lag, dofmap.torsion_dofs)):
        ph = shapes[s]
        out[:, j] = np.real(np.einsum("ik,ij,jk->k", ph.conj(), M[s, s], ph))
    tot = out.sum(axis=1, keepdims=True)
    return out / np.where(tot > 0, tot, 1.0)


def parse_mode_set(spec) -> dict[str, int]:
    """``"4F/4L/2T"`` (or ``"4F4L2T"``, or a dict) → {"flap": 4, "lag": 4, "torsion": 2}."""
    if isinstance(spec, dict):
        out = {f: int(spec.get(f, 0)) for f in FAMILIES}
        extra = set(spec) - set(FAMILIES)
        if extra:
            raise ValueError(f"unknown mode family {sorted(extra)[0]!r}; expected flap, lag, torsion")
    else:
        text = str(spec).replace(" ", "").upper()
        parts = re.findall(r"(\d+)([FLT])", text)
        if not parts or re.sub(r"[/,+]", "", text) != "".join(n + f for n, f in parts):
            raise ValueError(f"mode set {spec!r} not understood; expected e.g. '4F/4L/2T'")
        out = {f: 0 for f in FAMILIES}
        for n, f in parts:
            out[_LETTER[f]] += int(n)
    if any(v < 0 for v in out.values()) or sum(out.values()) == 0:
        raise ValueError(f"mode set {spec!r} selects no modes")
    return out


@dataclass(frozen=True)
class Modes:
    """A set of undamped rotating modes.

    Attributes: ``frequencies`` (per rev, ascending), ``shapes`` (ndof × n, ΦᵀMΦ = I), ``family``
    (flap/lag/torsion per mode), ``energy`` (n × 3 kinetic-energy fractions), ``dofmap``.
    """

    frequencies: np.ndarray
    shapes: np.ndarray
    family: tuple
    energy: np.ndarray
    dofmap: DofMap

    def __len__(self) -> int:
        return self.frequencies.size

    def indices(self, family: str) -> np.ndarray:
        return np.array([i for i, f in enumerate(self.family) if f == family], dtype=int)

    def by_family(self) -> dict[str, list[float]]:
        """{"flap": [...], "lag": [...], "torsion": [...]} ascending frequencies per rev."""
        return {f: [float(self.frequencies[i]) for i in self.indices(f)] for f in FAMILIES}

    def subset(self, idx) -> "Modes":
        idx = np.asarray(idx, dtype=int)
        return Modes(self.frequencies[idx], self.shapes[:, idx], tuple(self.family[i] for i in idx),
                     self.energy[idx], self.dofmap)

    def select(self, spec) -> "Modes":
        """The lowest modes of each family, e.g. ``select("4F/4L/2T")``, in ascending frequency."""
        want = parse_mode_set(spec)
        idx = []
        for f, n in want.items():
            have = self.indices(f)
            if n > have.size:
                raise ValueError(f"mode set asks for {n} {f} modes but only {have.size} were computed")
            idx.extend(have[:n].tolist())
        return self.subset(sorted(idx, key=lambda i: self.frequencies[i]))

    @property
    def labels(self) -> list[str]:
        count = {f: 0 for f in FAMILIES}
        out = []
        for f in self.family:
            count[f] += 1
            out.append(f"{count[f]}{f[0].upper()}")
        return out


def rotating_modes(M: np.ndarray, K: np.ndarray, dofmap: DofMap, n_modes: int | None = None) -> Modes:
    """Undamped rotating modes of (M, K) (Eq. 2.7), mass-normalised and classified.

    Parameters
    ----------
    M, K : ndarray, shape (n_dof, n_dof)
        Mass and stiffness matrices (centrifugal terms included), nondimensional.
    dofmap : DofMap
        The blade's degrees of freedom (to classify each mode as flap, lag or torsion).
    n_modes : int, optional
        Only the lowest ``n_modes`` (default: all).

    Returns
    -------
    Modes
        Frequencies ω [per rev], mass-normalised shapes ΦᵀMΦ = I, families; ``select("2F/2L/2T")``.
    """
    sel = None if n_modes is None else (0, min(int(n_modes), M.shape[0]) - 1)
    lam, vec = scipy.linalg.eigh(K, M, subset_by_index=sel)
    if lam[0] <= 0.0:
        raise ValueError(f"stiffness matrix is not positive definite (lowest eigenvalue {lam[0]:.3g})")
    energy = energy_fractions(vec, M, dofmap)
    fam_idx = np.argmax(energy, axis=1)
    family = tuple(FAMILIES[j] for j in fam_idx)
    # sign: tip displacement of the dominant family positive
    n = dofmap.n_elements
    tip = [dofmap.index(n, "w"), dofmap.index(n, "v"), dofmap.index(n, "phi")]
    for k in range(vec.shape[1]):
        if vec[tip[fam_idx[k]], k] < 0.0:
            vec[:, k] = -vec[:, k]
    return Modes(np.sqrt(lam), vec, family, energy, dofmap)


def project(modes: Modes | np.ndarray, A: np.ndarray) -> np.ndarray:
    """Modal projection Φᵀ A Φ of a nodal matrix (stiffness or damping change)."""
    Phi = modes.shapes if isinstance(modes, Modes) else np.asarray(modes)
    return Phi.T @ A @ Phi


def modal_matrices(modes: Modes | np.ndarray, M, K, C=None):
    """(M̄, C̄, K̄) = Φᵀ(M, C, K)Φ (Eq. 2.8); C̄ is zeros when C is None."""
    Phi = modes.shapes if isinstance(modes, Modes) else np.asarray(modes)
    Cm = np.zeros((Phi.shape[1],) * 2) if C is None else project(Phi, C)
    return project(Phi, M), Cm, project(Phi, K)


@dataclass(frozen=True)
class DampedModes:
    """Complex modes of M q̈ + C q̇ + K q = 0 (one per conjugate pair, Im λ ≥ 0, ascending |λ|).

    ``eigenvalues`` λ; ``natural_frequencies`` |λ| (per rev); ``damping_ratios`` −Re λ/|λ|;
    ``shapes`` the displacement part of the eigenvectors; ``family`` by kinetic-energy fraction.
    """

    eigenvalues: np.ndarray
    natural_frequencies: np.ndarray
    damping_ratios: np.ndarray
    shapes: np.ndarray
    family: tuple

    def first(self, family: str) -> int:
        """Index of the lowest mode of a family."""
        for i, f in enumerate(self.family):
            if f == family:
                return i
        raise ValueError(f"no {family} mode")

    def damping_ratio(self, family: str, n: int = 1) -> float:
        idx = [i for i, f in enumerate(self.family) if f == family]
        return float(self.damping_ratios[idx[n - 1]])


def damped_modes(M: np.ndarray, C: np.ndarray, K: np.ndarray, dofmap: DofMap) -> DampedModes:
    """Complex eigenvalues of the damped blade, via ``scipy.linalg.eig`` of the state matrix."""
    n = M.shape[0]
    Minv_K = scipy.linalg.solve(M, K, assume_a="pos")
    Minv_C = scipy.linalg.solve(M, C, assume_a="pos")
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv_K, -Minv_C]])
    lam, vec = scipy.linalg.eig(A)
    # keep one of each pair (and real, overdamped roots), ascending |λ|
    keep = lam.imag >= -1e-12
    lam, vec = lam[keep], vec[:n, keep]
    order = np.argsort(np.abs(lam))
    lam, vec = lam[order], vec[:, order]
    wn = np.abs(lam)
    zeta = -lam.real / np.where(wn > 0, wn, 1.0)
    energy = energy_fractions(vec, M, dofmap)
    family = tuple(FAMILIES[j] for j in np.argmax(energy, axis=1))
    return DampedModes(lam, wn, zeta, vec, family)
