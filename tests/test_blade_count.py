"""The blade count is data: a three-bladed rotor reports its 3/rev hub loads, holds the air density
(ρ̄ = γN/(3aσ) with σ = Nc/πR, the blade held fixed) and refuses an inconsistent solidity."""
import math

import numpy as np
import pytest

from periodic_ocp.config import ConfigError
from periodic_ocp.studies.problem import RotorProblem
from periodic_ocp.studies.rotor import build_rotor, case_record

THREE = {"rotor.n_blades": 3, "rotor.solidity": 3 * 0.08 / math.pi, "grid.n_elements": 12,
         "model.mode_set": "2F/2L/1T"}


def test_a_new_blade_count_without_its_solidity_is_refused(problems_dir):
    with pytest.raises(ConfigError, match=r"rotor.*n_blades.*solidity Nc/πR = 0\.07639"):
        RotorProblem.load(problems_dir / "ch4_baseline.toml", {"rotor.n_blades": 3})


def test_three_bladed_rotor_hub_loads_are_the_sum_over_its_blades(problems_dir):
    p = RotorProblem.load(problems_dir / "ch4_baseline.toml", THREE)
    four = RotorProblem.load(problems_dir / "ch4_baseline.toml").config["rotor"]
    cfg = p.config
    rotor = cfg["rotor"]
    # the air is the same: ρ̄ within the 2 % Table H.1 itself carries (ρπR²/m0 = 14.52 from ISA density)
    assert rotor.rho_bar == pytest.approx(four.rho_bar, rel=0.02)
    assert rotor.rho_bar == pytest.approx(rotor.rho_bar_dimensional, rel=0.01)
    cr = build_rotor(cfg, 0.30)
    res = cr.solve_trim()
    rec = case_record(cfg, cr, res, 0.30)
    assert rec["n_blades"] == 3 == rec["harmonic"]
    # independent path: sum the solved blade's hub-frame loads over three blades 120° apart on a dense
    # grid and take the Fourier coefficients of the sum by FFT
    M = 720
    psi = 2 * np.pi * np.arange(M) / M
    total = sum(res.solution.y(psi + 2 * np.pi * m / 3)[:6] for m in range(3))
    F = np.fft.rfft(total, axis=1) / M
    cos3, sin3 = 2 * F[:, 3].real, -2 * F[:, 3].imag
    scale = np.max(np.abs(res.hub_np))
    np.testing.assert_allclose(cos3, res.hub_np[:, 0], atol=5e-3 * scale)
    np.testing.assert_allclose(sin3, res.hub_np[:, 1], atol=5e-3 * scale)
    # only 0, N, 2N … survive in the fixed frame
    assert np.max(np.abs(F[:, [1, 2, 4, 5]])) < 2e-5 * np.max(np.abs(F[:, 0]))
