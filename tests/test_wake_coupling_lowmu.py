"""The low-μ wake ↔ response iteration (soft release, coupling.couple_free_wake): Aitken's accelerated
update reaches the fixed point of the plain, heavily under-relaxed iteration (a second method for the
same fixed point) on a small rotor, and a non-converged iteration is an error with its history."""
import numpy as np
import pytest

from periodic_ocp.config import load_problem
from periodic_ocp.core import CollocationGrid
from periodic_ocp.rotor.coupled import CoupledRotor
from periodic_ocp.rotor.wake.coupling import CouplingNotConverged, couple_free_wake, free_wake_inflow
from periodic_ocp.rotor.wake.model import WakeSettings
from periodic_ocp.studies.rotor import read_problem

MU = 0.20


def _rotor():
    cfg = read_problem(load_problem("problems/ch8_baseline_fw.toml"))
    s = WakeSettings(step_deg=30.0, near_wake_deg=30.0, length_revs=1.0, core_radius=0.075, relaxation=0.3,
                     tol_geometry=5e-4, root_cutout=cfg["aero"].root_cutout)
    return CoupledRotor(cfg["blade"].fem, cfg["devices"], cfg["rotor"], cfg["aero"], free_wake_inflow(s, 2), MU,
                        mode_set="2F/2L/2T", grid=CollocationGrid(20, 3), options=cfg["solver"])


def test_aitken_reaches_the_plain_under_relaxed_fixed_point():
    tol = 1e-3
    fast = couple_free_wake(_rotor(), tol=tol, max_outer=40, release_band=0.02)
    slow = couple_free_wake(_rotor(), tol=tol, max_outer=200, release_band=0.02, aitken=False, relaxation=0.2)
    a, b = np.asarray(fast.result.hub_np), np.asarray(slow.result.hub_np)
    # both stop with 4/rev hub-load changes < tol per update; the plain iteration's distance to its fixed
    # point is ≲ change · ω/(1 − ρ) — a few tol — so the two agree to 5 tol (measured: 14 vs 52 updates, 1.4e-4 apart)
    for sl in (slice(0, 3), slice(3, 6)):
        assert np.linalg.norm(a[sl] - b[sl]) < 5 * tol * np.linalg.norm(b[sl])
    assert fast.outer_iterations < slow.outer_iterations


def test_a_non_converged_iteration_is_an_error_with_its_history():
    with pytest.raises(CouplingNotConverged, match="not converged after 2 outer iterations") as exc:
        couple_free_wake(_rotor(), max_outer=2, release_band=0.02)
    h = exc.value.coupling.history
    assert len(h) == 2 and {"inflow_change", "inflow_change_rms", "hub_4p_change"} <= set(h[0])
