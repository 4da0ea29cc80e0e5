"""The synthesised reference actuator (the APA500L data of the flap paper, Sec. II, is not given).

"Truth" used to generate the measurements the identification works from:

* quasi-static hysteresis: a classical Preisach model on a fine plane with the Gaussian-type density
  ρ(α, β) ∝ exp(−((α+β)/2 − c)²/(2 s_c²)) · exp(−(α−β)²/(2 s_w²)) (interaction width s_w sets
  the loop width, s_c the curvature of the branches), scaled to the free stroke;
* rate dependence: the static output passes through the linear lag
  H(s) = 1 / ((1 + τ s)(1 + 2ζ s/ω_m + s²/ω_m²)) — a first-order creep/amplifier lag and the
  flap-linkage mode.  This is a *different* mechanism from Eq. 4, so fitting μ1, μ2 is a real
  model fit, not parameter recovery.

Every value comes from the problem data file (``problems/data/actuator_apa.toml``), each marked there
as an assumption with its reason.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .preisach import PreisachModel, PreisachPlane

__all__ = ["ReferenceActuator"]


@dataclass
class ReferenceActuator:
    u_min: float          # V
    u_max: float          # V
    stroke_deg: float     # free flap stroke between saturations
    centre_V: float       # c
    spread_V: float       # s_c
    width_V: float        # s_w
    n_intervals: int      # fine plane
    tau_s: float          # first-order lag
    mode_hz: float        # linkage mode
    mode_damping: float   # ζ
    omega: float          # rotor speed Ω [rad/s]

    def static_model(self) -> PreisachModel:
        """The quasi-static truth (fine plane, offset so the stroke is centred on zero)."""
        if getattr(self, "_static", None) is None:
            self._static = self._build_static()
        return self._static

    def _build_static(self) -> PreisachModel:
        plane = PreisachPlane.uniform(self.u_min, self.u_max, self.n_intervals)
        a, b = plane.cell_centres()
        rho = np.exp(-((a + b) / 2 - self.centre_V) ** 2 / (2 * self.spread_V ** 2)) \
            * np.exp(-(a - b) ** 2 / (2 * self.width_V ** 2))
        rho *= self.stroke_deg / float(np.sum(rho * plane.areas))
        return PreisachModel(plane, rho, offset=-0.5 * self.stroke_deg)

    def transfer(self, f_hz) -> np.ndarray:
        """H(j 2π f) of the rate-dependent lag."""
        s = 2j * np.pi * np.asarray(f_hz, float)
        wm = 2 * np.pi * self.mode_hz
        return 1.0 / ((1 + self.tau_s * s) * (1 + 2 * self.mode_damping * s / wm + (s / wm) ** 2))

    def periodic_response(self, u, omega: float | None = None) -> np.ndarray:
        """Periodic δ [deg] for one period (2π/Ω) of input samples: static Preisach output filtered
        by H at each harmonic (the exact periodic steady state of the lag)."""
        w = self.omega if omega is None else float(omega)
        g = self.static_model().periodic_output(u)
        n = g.size
        k = np.fft.rfftfreq(n, 1.0 / n)  # harmonic numbers
        return np.fft.irfft(np.fft.rfft(g) * self.transfer(k * w / (2 * np.pi)), n)
