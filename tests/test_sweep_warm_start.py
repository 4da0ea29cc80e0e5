"""Neighbour warm starts of the Ch. 5 sweep points: the mass-weighted projection between the modal bases
of two blades, and a warm-started point against the same point solved from the rigid-blade trim."""
from pathlib import Path

import numpy as np
import pytest

from periodic_ocp.studies import root_stiffness as rs

CH5 = str(Path(__file__).resolve().parents[1] / "problems" / "ch5_root_stiffness.toml")
SPEC = {"flap_root": [2, 3], "lag_root": [2, 3]}


def test_modal_projection_is_the_identity_on_its_own_basis_and_near_it_for_a_neighbour():
    a = rs.optimal_control_rotor(CH5, 8, SPEC, 1.0, "flap", 0.8, 0.30, one_off=True)
    b = rs.optimal_control_rotor(CH5, 8, SPEC, 1.0, "flap", 0.9, 0.30, one_off=True)
    # ΦᵀMΦ = I (the modes are mass-normalised): the projection of a basis on itself
    np.testing.assert_allclose(rs.modal_projection(a.cr, a.cr.basis.modes.shapes), np.eye(a.cr.basis.n_modes),
                               atol=1e-10)
    T = rs.modal_projection(b.cr, a.cr.basis.modes.shapes)
    # 10 % softer flap stiffness: each mode stays itself (|T_ii| ≈ 1, a sign flip shows as −1) and
    # T is nearly orthogonal (both bases span almost the same space)
    assert np.all(np.abs(np.abs(np.diag(T)) - 1) < 0.02)
    np.testing.assert_allclose(T.T @ T, np.eye(T.shape[0]), atol=0.02)
    # a mode flipped in the old basis is flipped back by the projection
    flipped = a.cr.basis.modes.shapes.copy()
    flipped[:, 0] *= -1
    assert rs.modal_projection(b.cr, flipped)[0, 0] == pytest.approx(-T[0, 0])


def test_neighbour_baseline_maps_into_the_new_nlp_and_starts_it_at_the_same_trim():
    # second path: the 0.8 rotor's baseline from the 0.9 rotor's mapped baseline vs from the rigid trim
    a = rs.optimal_control_rotor(CH5, 8, SPEC, 1.0, "flap", 0.9, 0.30, one_off=True)
    b = rs.optimal_control_rotor(CH5, 8, SPEC, 1.0, "flap", 0.8, 0.30, one_off=True)
    T = rs.modal_projection(b.cr, a.cr.basis.modes.shapes)
    start = rs.mapped_solution(a.baseline().solution, b.cr, T)
    assert start._w.size == sum(s.stop - s.start for s in b.cr.ocp._built.wsl.values())
    warm = b.baseline(start)
    cold = rs.optimal_control_rotor(CH5, 8, SPEC, 1.0, "flap", 0.8, 0.30, one_off=True).baseline()
    np.testing.assert_allclose(warm.solution.params["trim"], cold.solution.params["trim"], atol=1e-8)
    np.testing.assert_allclose(warm.hub_np, cold.hub_np, rtol=1e-6, atol=1e-9)


@pytest.mark.slow
def test_warm_started_point_equals_the_cold_one():
    # second path to the same point: from the neighbour (×0.9) instead of the rigid-blade trim
    rs._SOLVED.clear()
    base = dict(problem=CH5, n_elements=12, spec="flap_root:2,3;lag_root:2,3", Wu=1.0, family="flap", mu=0.30)
    rs.control_sweep_point(dict(base, factor=0.9))
    warm = rs.control_sweep_point(dict(base, factor=0.8))
    cold = rs.control_sweep_point(dict(base, factor=0.8, warm=False))
    assert warm["warm_start"].startswith("flap x0.9") and cold["warm_start"] == "cold"
    for k in ("Jz_uncontrolled", "Jz_tmatrix", "Ju_tmatrix", "Jz_ocp", "Ju_ocp", "J_ocp", "nu_flap"):
        assert warm[k] == pytest.approx(cold[k], rel=1e-6), k
