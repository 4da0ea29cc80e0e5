"""Rotating modes against the seed's frequency tables, and modal reduction (issue 3)."""
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

from periodic_ocp.config import load_problem
from periodic_ocp.rotor.blade_config import read_blade_and_devices
from periodic_ocp.rotor.devices import RootElementStiffness, SingleSpring, total_matrices
from periodic_ocp.rotor.fem import assemble
from periodic_ocp.rotor.modes import (damped_modes, energy_fractions, modal_matrices,
                                      parse_mode_set, project, rotating_modes)
from periodic_ocp.rotor.properties import uniform_blade

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"

# Published rotating natural frequencies (per rev), seed 000_3a89ad2f61321e1a.txt.
TABLE_8_1 = {"flap": [1.147, 3.405, 7.508, 13.601], "lag": [0.750, 4.372, 11.073, 21.137],
             "torsion": [4.590, 13.604]}
TABLE_7_1 = {"flap": [1.147, 3.399, 7.447, 13.342], "lag": [0.750, 4.364, 10.963, 20.653],
             "torsion": [4.590, 13.595]}
TABLE_6_1 = {"flap": [1.199, 3.593, 7.825], "lag": [0.802, 4.503, 11.174], "torsion": [4.833, 13.742]}


def problem_modes(name):
    blade, devices = read_blade_and_devices(load_problem(PROBLEMS / name))
    M, _, K = total_matrices(blade.fem, devices)
    return blade, devices, rotating_modes(M, K, blade.fem.dofmap)


def rel_diff(modes, table):
    got = modes.by_family()
    return {f: np.array(got[f][: len(v)]) / np.array(v) - 1.0 for f, v in table.items()}


@pytest.mark.parametrize("name", ["blade_uniform.toml", "blade_dampers.toml"])
def test_table_8_1_uniform_blade_within_0_05_percent(name):
    blade, _, modes = problem_modes(name)
    assert blade.props.n_elements == 5
    for f, d in rel_diff(modes, TABLE_8_1).items():
        assert np.abs(d).max() < 5e-4, (f, 100 * d)


def test_table_7_1_single_springs_within_0_05_percent():
    _, devices, modes = problem_modes("blade_single_spring.toml")
    assert len(devices) == 3
    for f, d in rel_diff(modes, TABLE_7_1).items():
        assert np.abs(d).max() < 5e-4, (f, 100 * d)


def test_table_6_1_dual_springs_flap_lag_within_0_1_percent_torsion_reported():
    _, _, modes = problem_modes("blade_dual_spring.toml")
    d = rel_diff(modes, TABLE_6_1)
    assert np.abs(d["flap"]).max() < 1e-3, 100 * d["flap"]
    assert np.abs(d["lag"]).max() < 1e-3, 100 * d["lag"]
    # RECONSTRUCTED_DATA.md: no single torsion spring at 0.2R reproduces Table 6.1 better than ±1.9 %;
    # the root-element reading used here is reported (summary) and must stay within 3 %.
    print("Table 6.1 torsion difference [%]:", np.round(100 * d["torsion"], 3))
    assert np.abs(d["torsion"]).max() < 0.03


def test_springs_stiffen_the_blade_against_the_bare_flexure():
    """Table 7.1 blade = flexure (0.7 EI at the root) + springs: springs raise every first mode."""
    blade, devices, modes = problem_modes("blade_single_spring.toml")
    bare = rotating_modes(blade.fem.M, blade.fem.K(), blade.fem.dofmap).by_family()
    with_dev = modes.by_family()
    for f in ("flap", "lag", "torsion"):
        assert with_dev[f][0] > bare[f][0]


def test_modes_mass_normalised_classified_and_sorted():
    fem = assemble(uniform_blade(0.008345, 0.023198, 0.003822, km1=0.01, km2=0.02, hub_offset=0.04,
                                 pitch=np.radians(10), twist=np.radians(-8)))
    modes = rotating_modes(fem.M, fem.K(), fem.dofmap)
    Phi = modes.shapes
    np.testing.assert_allclose(Phi.T @ fem.M @ Phi, np.eye(len(modes)), atol=1e-10)
    np.testing.assert_allclose(Phi.T @ fem.K() @ Phi, np.diag(modes.frequencies**2), atol=1e-8)
    np.testing.assert_allclose(modes.energy.sum(axis=1), 1.0)
    assert all(np.diff(modes.frequencies) >= 0)
    fam = modes.by_family()
    assert [len(fam[f]) for f in ("flap", "lag", "torsion")] == [10, 10, 10]
    for f in fam:
        assert fam[f] == sorted(fam[f])
    # dominant energy fraction above 1/2 for the low modes even with pitch coupling
    assert np.all(modes.energy[:8].max(axis=1) > 0.5)


def test_mode_set_selection():
    fem = assemble(uniform_blade(0.008345, 0.023198, 0.003822, km1=0.01, km2=0.02, hub_offset=0.04))
    modes = rotating_modes(fem.M, fem.K(), fem.dofmap)
    sel = modes.select("2F/2L/2T")
    assert len(sel) == 6 and sorted(sel.family) == ["flap"] * 2 + ["lag"] * 2 + ["torsion"] * 2
    big = modes.select("4F4L2T")
    assert len(big) == 10 and big.labels[:3] == ["1L", "1F", "2F"]
    assert parse_mode_set({"flap": 3, "lag": 1}) == {"flap": 3, "lag": 1, "torsion": 0}
    for bad in ("4X", "flap", "0F", ""):
        with pytest.raises(ValueError):
            parse_mode_set(bad)
    with pytest.raises(ValueError, match="only 10"):
        modes.select("11F")


def test_modal_projection_reproduces_full_fem_of_perturbed_blade():
    """Φᵀ(K + ΔK)Φ with modes of the baseline blade converges to the full-FEM frequencies."""
    p = uniform_blade(0.008345, 0.023198, 0.003822, km1=0.01, km2=0.02, hub_offset=0.04, n_elements=10)
    fem = assemble(p)
    base = rotating_modes(fem.M, fem.K(), fem.dofmap)
    dK = (0.6 * RootElementStiffness("EIy").unit_matrix(fem)
          + SingleSpring("flap", 2, 0.5, np.radians(15), 0.04).unit_matrix(fem))
    full = np.array(rotating_modes(fem.M, fem.K() + dK, fem.dofmap).by_family()["flap"][:4])
    errs = []
    for k in (4, 8, 16, 20):
        sub = base.select({"flap": k})
        Mm, Cm, Km = modal_matrices(sub, fem.M, fem.K() + dK)
        np.testing.assert_allclose(Mm, np.eye(k), atol=1e-10)
        assert not Cm.any()
        w = np.sqrt(scipy.linalg.eigh(Km, Mm, eigvals_only=True))[:4]
        errs.append(np.abs(w / full - 1.0).max())
    assert errs[0] > 1e-3                  # the perturbation is not trivial for few modes
    assert errs[1] < 1e-3 and errs[2] < errs[1]
    assert errs[3] < 1e-10                 # the complete flap basis is exact
    np.testing.assert_allclose(project(base, dK), base.shapes.T @ dK @ base.shapes)


def test_rayleigh_damping_ratio_closed_form():
    """C = βK gives every mode ζ = βω/2 exactly (complex eigenvalues and modal estimate)."""
    beta = 0.01
    p = uniform_blade(0.008345, 0.023198, 0.003822, km1=0.01, km2=0.02, hub_offset=0.04,
                      structural_damping=beta)
    fem = assemble(p)
    # centrifugal terms outside C: use K_elastic only as the stiffness for an exact Rayleigh case
    dm = damped_modes(fem.M, fem.C, fem.K_elastic, fem.dofmap)
    lam = np.sqrt(scipy.linalg.eigh(fem.K_elastic, fem.M, eigvals_only=True))
    np.testing.assert_allclose(dm.natural_frequencies[:6], lam[:6], rtol=1e-8)
    np.testing.assert_allclose(dm.damping_ratios[:6], beta * lam[:6] / 2, rtol=1e-7)


def test_energy_fractions_pure_family():
    fem = assemble(uniform_blade(0.01, 0.02, 0.004, km1=0.01, km2=0.02))
    v = np.zeros(fem.dofmap.ndof)
    v[fem.dofmap.lag] = 1.0
    np.testing.assert_allclose(energy_fractions(v[:, None], fem.M, fem.dofmap), [[0, 1, 0]])
