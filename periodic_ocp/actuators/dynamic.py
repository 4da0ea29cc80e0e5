"""Dynamic Preisach model (flap paper Eq. 2–4) and its periodic solution.

    δ = δ_r + Γ0[u] + (dδ/dt) Γ1[u] + (d²δ/dt²) Γ2[u],     Γk[u] = ∬ μk γ̂_αβ[u] dα dβ   (Eq. 4)

μ0 is the static measure (a :class:`PreisachModel`); μ1 [s], μ2 [s²] are signed densities on their
own (coarser) planes.  The paper writes the rates in ψ; we keep physical time so one model holds at
any rotor speed: with ψ = Ωt, dδ/dt = Ω dδ/dψ.

Periodic solution (how it is solved): for a periodic input the three Preisach outputs are fixed
periodic functions g0, g1, g2 of ψ after wiping-out (:meth:`PreisachPlane.periodic_regressor`),
so Eq. 4 is a *linear* periodic ODE in δ,

    (I − Ω g1 D − Ω² g2 D²) δ = δ_r + g0,

discretised with the Fourier (spectral) differentiation matrix D on the uniform periodic grid and
solved as one dense linear system.  It converges as the grid is refined (g_k have kinks at the
input reversals, so the rate is algebraic, not spectral): :func:`grid_convergence` reports it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import circulant

from .preisach import PreisachModel, PreisachPlane

__all__ = ["DynamicPreisach", "fourier_derivative_matrix", "spectral_derivative", "grid_convergence"]


def fourier_derivative_matrix(n: int) -> np.ndarray:
    """d/dψ on n uniform samples of a 2π-periodic function (Nyquist mode dropped for even n)."""
    k = np.fft.fftfreq(n, 1.0 / n)
    if n % 2 == 0:
        k[n // 2] = 0.0
    col = np.real(np.fft.ifft(1j * k * np.fft.fft(np.eye(n)[:, 0])))
    return circulant(col)


def spectral_derivative(y, order: int = 1) -> np.ndarray:
    """Derivative d^order y/dψ^order of uniform periodic samples (FFT)."""
    y = np.asarray(y, float)
    n = y.size
    k = np.fft.fftfreq(n, 1.0 / n)
    if n % 2 == 0 and order % 2 == 1:
        k[n // 2] = 0.0
    return np.real(np.fft.ifft((1j * k) ** order * np.fft.fft(y)))


@dataclass
class DynamicPreisach:
    """Eq. 4: a static :class:`PreisachModel` plus rate measures ``rho1`` [s] on ``plane1`` and
    ``rho2`` [s²] on ``plane2``.  ``omega`` is the rotor speed Ω [rad/s] (ψ = Ωt)."""

    static: PreisachModel
    plane1: PreisachPlane
    rho1: np.ndarray
    plane2: PreisachPlane
    rho2: np.ndarray
    omega: float

    def __post_init__(self):
        self.rho1 = np.asarray(self.rho1, float).ravel()
        self.rho2 = np.asarray(self.rho2, float).ravel()
        if self.rho1.size != self.plane1.n_cells or self.rho2.size != self.plane2.n_cells:
            raise ValueError("rate measures do not match their planes")

    def coefficients(self, u) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Periodic g0 (with offset), g1 [s], g2 [s²] for one period of samples ``u``."""
        g0 = self.static.periodic_output(u)
        g1 = self.plane1.periodic_regressor(u) @ self.rho1
        g2 = self.plane2.periodic_regressor(u) @ self.rho2
        return g0, g1, g2

    def periodic_output(self, u, omega: float | None = None) -> np.ndarray:
        """Periodic δ(ψ) on the uniform grid of one period of input samples ``u`` (Eq. 4).

        Raises ``np.linalg.LinAlgError`` if the periodic problem is singular."""
        u = np.asarray(u, float).ravel()
        w = self.omega if omega is None else float(omega)
        g0, g1, g2 = self.coefficients(u)
        D = fourier_derivative_matrix(u.size)
        M = np.eye(u.size) - (w * g1)[:, None] * D - (w * w * g2)[:, None] * (D @ D)
        return np.linalg.solve(M, g0)

    def residual(self, delta, u, omega: float | None = None) -> np.ndarray:
        """Residual of Eq. 4 for given periodic samples δ (spectral derivatives)."""
        w = self.omega if omega is None else float(omega)
        g0, g1, g2 = self.coefficients(u)
        return delta - g0 - w * g1 * spectral_derivative(delta, 1) - w * w * g2 * spectral_derivative(delta, 2)


def grid_convergence(model: DynamicPreisach, u_of_psi, sizes=(64, 128, 256, 512, 1024)) -> list[dict]:
    """Max difference of the periodic δ on each grid from the finest grid, sampled at the coarsest
    grid's points (nested uniform grids), with the observed order between successive grids."""
    sizes = sorted(int(n) for n in sizes)
    n0, nf = sizes[0], sizes[-1]
    sols = {}
    for n in sizes:
        psi = 2 * np.pi * np.arange(n) / n
        sols[n] = model.periodic_output(u_of_psi(psi))[:: n // n0]
    ref = sols[nf]
    rows, prev = [], None
    for n in sizes[:-1]:
        err = float(np.max(np.abs(sols[n] - ref)))
        order = None if prev is None or err == 0 else float(np.log2(prev / err))
        rows.append({"n": n, "max_diff_to_finest": err, "observed_order": order})
        prev = err
    return rows
