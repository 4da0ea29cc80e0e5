"""Blade finite elements against closed forms and textbook benchmarks (issue 3)."""
import numpy as np
import pytest
import scipy.integrate
import scipy.linalg

from periodic_ocp.rotor.fem import (SHAPE_ROWS, DofMap, assemble, gauss_points, shape_matrices,
                                    tension)
from periodic_ocp.rotor.properties import BladeProperties, PropertyError, uniform_blade

# Clamped-free Euler-Bernoulli beam: βnL (textbook, e.g. Meirovitch; rotor_anchors §4.1).
BETA_L = np.array([1.875104, 4.694091, 7.854757])

# Hodges & Rutkowski (AIAA J 19(11), 1981), uniform cantilever clamped at the axis, ω̄ = ω√(mL⁴/EI)
# against Ω̄ = Ω√(mL⁴/EI) (rotor_anchors §4.1).
HR = {
    0: (3.5160, 22.0345, 61.6973),
    2: (4.1373, 22.6149, 62.2732),
    4: (5.5850, 24.2734, 63.9668),
    6: (7.3604, 26.8091, 66.6840),
    8: (9.2568, 29.9954, 70.2930),
    10: (11.2023, 33.6404, 74.6494),
    12: (13.1702, 37.6031, 79.6145),
}
# rotor_anchors §4.1: the same benchmark with 5 equal Hermite elements (an independent code).
HR12_5EL = (13.1758, 37.6270, 79.8179)


def family(fem, name, rotor_speed=1.0, n=None):
    s = fem.dofmap.families()[name]
    lam = scipy.linalg.eigh(fem.K(rotor_speed)[s, s], fem.M[s, s], eigvals_only=True)
    return np.sqrt(lam[:n])


def hr_blade(omega_bar, n_elements=5, nodes=None):
    """Ω = 1 (nondimensional), m = 1, L = 1 from the axis: EI = 1/Ω̄², ω̄ = ω·Ω̄."""
    EI = 1.0 / omega_bar**2
    return uniform_blade(EI, EI, 1.0, km1=0.01, km2=0.02, n_elements=n_elements, nodes=nodes)


def test_nonrotating_cantilever_matches_beta_L():
    p = uniform_blade(1.0, 1.0, 1.0, km1=0.01, km2=0.02, n_elements=10)
    fem = assemble(p)
    for fam in ("flap", "lag"):
        beta = np.sqrt(family(fem, fam, rotor_speed=0.0, n=3))
        np.testing.assert_allclose(beta, BETA_L, rtol=2e-4)


@pytest.mark.parametrize("omega_bar", sorted(HR))
def test_hodges_rutkowski_rotating_beam_converged(omega_bar):
    if omega_bar == 0:      # EI = m = L = 1, not rotating: ω̄ = ω
        fem = assemble(uniform_blade(1.0, 1.0, 1.0, km1=0.01, km2=0.02, n_elements=40))
        w = family(fem, "flap", rotor_speed=0.0, n=3)
    else:
        w = family(assemble(hr_blade(omega_bar, n_elements=40)), "flap", n=3) * omega_bar
    np.testing.assert_allclose(w, HR[omega_bar], rtol=1e-4)


def test_hodges_rutkowski_five_elements():
    w = family(assemble(hr_blade(12.0, 5)), "flap", n=3) * 12.0
    np.testing.assert_allclose(w, HR12_5EL, rtol=2e-5)


def test_mesh_convergence_monotone():
    errs = []
    for n in (2, 5, 10, 20, 40):
        w = family(assemble(hr_blade(12.0, n)), "flap", n=3) * 12.0
        errs.append(np.abs(w / np.array(HR[12]) - 1.0))
    errs = np.array(errs)
    assert np.all(np.diff(errs[:, 2]) < 0.0), errs    # third mode error shrinks with every refinement
    assert errs[-1].max() < 1e-4
    # Hermite cubics: error ~ h⁴, so doubling the mesh cuts the mode-3 error by ~16 (allow 8)
    assert errs[2, 2] / errs[3, 2] > 8.0


def test_nonuniform_mesh_and_hub_offset_node_positions():
    nodes = [0.0, 0.05, 0.12, 0.25, 0.4, 0.6, 0.75, 0.9, 1.0]
    w = family(assemble(hr_blade(12.0, nodes=nodes)), "flap", n=2) * 12.0
    np.testing.assert_allclose(w, HR[12][:2], rtol=2e-3)


def test_lag_equals_flap_minus_omega_squared_for_equal_stiffness():
    p = uniform_blade(0.01, 0.01, 0.004, km1=0.01, km2=0.02, hub_offset=0.04, n_elements=5)
    fem = assemble(p)
    flap, lag = family(fem, "flap"), family(fem, "lag")
    np.testing.assert_allclose(lag**2, flap**2 - 1.0, rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("km1,km2", [(0.01, 0.02), (0.0, 0.03), (0.02, 0.02)])
def test_torsion_closed_form(km1, km2):
    """ν² = ν0² + (km2² − km1²)/km², ν0 = (2n−1)π/(2L)·√(GJ/(m km²)) for a clamped-free rod."""
    e, GJ = 0.04, 0.003822
    fem = assemble(uniform_blade(1.0, 1.0, GJ, km1=km1, km2=km2, hub_offset=e, n_elements=20))
    km_sq = km1**2 + km2**2
    nu0 = (2 * np.arange(1, 4) - 1) * np.pi / (2 * (1 - e)) * np.sqrt(GJ / km_sq)
    exact = np.sqrt(nu0**2 + (km2**2 - km1**2) / km_sq)
    np.testing.assert_allclose(family(fem, "torsion", n=3), exact, rtol=3e-5)


def test_quadratic_torsion_better_than_linear_rate():
    """Quadratic torsion elements: error ~ h⁴ in frequency (linear ones would give h²)."""
    e, GJ = 0.04, 0.003822
    km_sq = 5e-4
    exact = np.pi / (2 * (1 - e)) * np.sqrt(GJ / km_sq)
    err = [abs(family(assemble(uniform_blade(1, 1, GJ, km1=np.sqrt(km_sq / 2), km2=np.sqrt(km_sq / 2),
                                             hub_offset=e, n_elements=n)), "torsion", n=2)[1]
               / (3 * exact) - 1) for n in (4, 8)]
    assert err[0] / err[1] > 12.0


def test_tension_exact():
    p = uniform_blade(1, 1, 1, km1=0.01, km2=0.02, hub_offset=0.04)
    x = np.linspace(0.04, 1.0, 17)
    np.testing.assert_allclose(tension(p, x), 0.5 * (1 - x**2), atol=1e-15)
    nodes = [0.1, 0.3, 0.7, 1.0]
    q = BladeProperties(nodes=nodes, mass=[2.0, 1.0, 0.5], EIy=1, EIz=1, GJ=1, km1=0.01, km2=0.02)

    def m(xi):
        return 2.0 if xi < 0.3 else (1.0 if xi < 0.7 else 0.5)

    for xx in (0.1, 0.2, 0.3, 0.55, 0.9):
        ref = scipy.integrate.quad(lambda s: m(s) * s, xx, 1.0, points=[0.3, 0.7])[0]
        assert tension(q, xx) == pytest.approx(ref, rel=1e-10)
    assert tension(q, 0.5, rotor_speed=1.1) == pytest.approx(1.21 * tension(q, 0.5))


def test_assembled_matrices_symmetric_positive_definite():
    p = uniform_blade(0.008345, 0.023198, 0.003822, km1=0.01, km2=0.02, hub_offset=0.04,
                      pitch=np.radians(12.0), twist=np.radians(-8.0))
    fem = assemble(p)
    for A in (fem.M, fem.K_elastic, fem.K(), fem.K_tension):
        np.testing.assert_allclose(A, A.T, atol=1e-14)
    for A in (fem.M, fem.K_elastic, fem.K()):
        assert np.linalg.eigvalsh(A).min() > 0.0
    assert fem.dofmap.ndof == 30       # seed §2.1.2: 30 DOFs with 5 elements
    # pitch couples flap and lag bending
    assert np.abs(fem.K_elastic[fem.dofmap.flap, fem.dofmap.lag]).max() > 0.0


def test_pitch_90_degrees_swaps_flap_and_lag_bending():
    a = uniform_blade(0.008, 0.02, 0.004, km1=0.01, km2=0.02, hub_offset=0.04, pitch=np.pi / 2)
    b = uniform_blade(0.02, 0.008, 0.004, km1=0.01, km2=0.02, hub_offset=0.04)
    fa, fb = assemble(a), assemble(b)
    for fam in ("flap", "lag"):
        np.testing.assert_allclose(family(fa, fam), family(fb, fam), rtol=1e-9)


def test_equal_stiffness_no_pitch_coupling():
    p = uniform_blade(0.01, 0.01, 0.004, km1=0.01, km2=0.02, pitch=0.3, twist=-0.2)
    fem = assemble(p)
    assert np.abs(fem.K_elastic[fem.dofmap.flap, fem.dofmap.lag]).max() < 1e-15


def test_propeller_moment_uses_cos_2theta():
    """At θ = 45° the propeller moment vanishes: torsion is the non-rotating rod."""
    e, GJ, km1, km2 = 0.0, 0.004, 0.01, 0.02
    fem = assemble(uniform_blade(1, 1, GJ, km1=km1, km2=km2, hub_offset=e, n_elements=20, pitch=np.pi / 4))
    nu0 = np.pi / 2 * np.sqrt(GJ / (km1**2 + km2**2))
    assert family(fem, "torsion", n=1)[0] == pytest.approx(nu0, rel=1e-5)


def test_dofmap():
    dm = DofMap(5)
    assert dm.ndof == 30
    assert dm.index(1, "w") == 0 and dm.index(1, "w′") == 1 and dm.index(5, "w'") == 9
    assert dm.index(1, "v") == 10 and dm.index(5, "v'") == 19
    assert dm.index(1, "phi") == dm.torsion(2) == 21 and dm.mid(0) == 20 and dm.index(5, "φ") == 29
    with pytest.raises(IndexError, match="clamped"):
        dm.index(0, "w")
    with pytest.raises(IndexError, match="does not exist"):
        dm.index(6, "w")
    with pytest.raises(KeyError):
        dm.index(1, "u")
    labels = dm.labels
    assert len(labels) == 30 and labels[0] == "w@1" and labels[20] == "phi@mid0" and labels[21] == "phi@1"
    assert dm.element_dofs(0).tolist()[:2] == [-1, -1]


def test_shape_matrices_interpolate_nodes_and_derivatives():
    p = uniform_blade(0.01, 0.02, 0.004, km1=0.01, km2=0.02, hub_offset=0.04, n_elements=5)
    fem = assemble(p)
    dm = fem.dofmap
    rng = np.random.default_rng(0)
    q = rng.standard_normal(dm.ndof)
    S = shape_matrices(p, p.nodes)
    assert S.shape == (6, len(SHAPE_ROWS), dm.ndof)
    np.testing.assert_allclose((S[0] @ q)[[0, 1, 3, 4, 6]], 0.0, atol=1e-15)   # clamped root
    for i in range(1, 6):
        vals = S[i] @ q
        assert vals[0] == pytest.approx(q[dm.index(i, "w")])
        assert vals[1] == pytest.approx(q[dm.index(i, "w'")])
        assert vals[3] == pytest.approx(q[dm.index(i, "v")])
        assert vals[4] == pytest.approx(q[dm.index(i, "v'")])
        assert vals[6] == pytest.approx(q[dm.index(i, "phi")])
    mids = 0.5 * (p.nodes[:-1] + p.nodes[1:])
    np.testing.assert_allclose(shape_matrices(p, mids)[:, 6] @ q, [q[dm.mid(e)] for e in range(5)])
    # derivatives by central differences inside elements
    x = np.array([0.1, 0.33, 0.55, 0.97])
    h = 1e-6
    Sp, Sm, S0 = shape_matrices(p, x + h), shape_matrices(p, x - h), shape_matrices(p, x)
    for val, der in ((0, 1), (1, 2), (3, 4), (4, 5), (6, 7)):
        fd = ((Sp[:, val] - Sm[:, val]) @ q) / (2 * h)
        np.testing.assert_allclose(S0[:, der] @ q, fd, rtol=1e-5, atol=1e-6)


def test_gauss_quadrature_of_shapes_rebuilds_mass_and_stiffness():
    """∫ m SᵀS and ∫ EI S″ᵀS″ at Gauss points reproduce the assembled M and K_elastic."""
    p = uniform_blade(0.01, 0.02, 0.004, km1=0.01, km2=0.02, hub_offset=0.04,
                      nodes=[0.04, 0.2, 0.4, 0.6, 0.8, 1.0])
    fem = assemble(p)
    x, wq, elem = gauss_points(p, 4)
    assert wq.sum() == pytest.approx(0.96)
    S = shape_matrices(p, x)
    M = (np.einsum("k,kd,ke->de", wq, S[:, 0], S[:, 0]) + np.einsum("k,kd,ke->de", wq, S[:, 3], S[:, 3])
         + 5e-4 * np.einsum("k,kd,ke->de", wq, S[:, 6], S[:, 6]))
    np.testing.assert_allclose(M, fem.M, atol=1e-14)
    K = (0.01 * np.einsum("k,kd,ke->de", wq, S[:, 2], S[:, 2]) + 0.02 * np.einsum("k,kd,ke->de", wq, S[:, 5], S[:, 5])
         + 0.004 * np.einsum("k,kd,ke->de", wq, S[:, 7], S[:, 7]))
    np.testing.assert_allclose(K, fem.K_elastic, atol=1e-12)


@pytest.mark.parametrize("kwargs,field", [
    (dict(EIy=-0.01), "EIy[0]"),
    (dict(GJ=0.0), "GJ[0]"),
    (dict(mass=[1, 1, -1, 1, 1]), "mass[2]"),
    (dict(km1=-0.1), "km1[0]"),
    (dict(nodes=[0.04, 0.3, 0.2, 1.0]), "nodes"),
    (dict(nodes=[0.04, 0.5, 0.9]), "nodes"),
    (dict(EIz=[0.1, 0.1]), "EIz"),
    (dict(structural_damping=-1.0), "structural_damping"),
])
def test_bad_properties_refused_naming_field(kwargs, field):
    base = dict(nodes=[0.04, 0.2, 0.4, 0.6, 0.8, 1.0], mass=1.0, EIy=0.008, EIz=0.02, GJ=0.004,
                km1=0.01, km2=0.02)
    base.update(kwargs)
    with pytest.raises(PropertyError) as err:
        BladeProperties(**base)
    assert err.value.field == field
    assert str(err.value).startswith(field)
