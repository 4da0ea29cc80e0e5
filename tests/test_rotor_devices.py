"""Semi-active devices: geometry (Eq. 2.19–2.24, 2.32–2.36), loads (2.38–2.40), sizing, validation."""
import numpy as np
import pytest
import scipy.linalg

from periodic_ocp.config import ConfigError, problem_from_dict
from periodic_ocp.rotor.blade_config import read_blade, read_blade_and_devices
from periodic_ocp.rotor.devices import (Damper, DeviceError, DualSpring, Modulation,
                                        RootElementStiffness, SingleSpring, TorsionSpring,
                                        damping_ratios, device_matrices, periodic_matrices,
                                        size_dampers, total_matrices)
from periodic_ocp.rotor.fem import assemble
from periodic_ocp.rotor.properties import uniform_blade

NODES = [0.04, 0.2, 0.4, 0.6, 0.8, 1.0]


@pytest.fixture(scope="module")
def fem():
    return assemble(uniform_blade(0.008345, 0.023198, 0.003822, km1=0.01, km2=0.02, nodes=NODES))


def family_freqs(fem, K, name, n=3):
    s = fem.dofmap.families()[name]
    return np.sqrt(scipy.linalg.eigh(K[s, s], fem.M[s, s], eigvals_only=True)[:n])


def test_single_spring_energy_is_half_k_delta_l_squared(fem):
    """½qᵀK_dev q = ½K ΔL², ΔL = −w sin α − e w′ cos α (Eq. 2.19); same for lag (Eq. 2.20)."""
    rng = np.random.default_rng(1)
    q = rng.standard_normal(fem.dofmap.ndof)
    alpha, e, K = np.radians(15.0), 0.04, 3.7
    for direction, u in (("flap", "w"), ("lag", "v")):
        dev = SingleSpring(direction, 1, K, alpha, e)
        A = dev.unit_matrix(fem)
        i, j = fem.dofmap.index(1, u), fem.dofmap.index(1, u + "'")
        dL = -q[i] * np.sin(alpha) - e * q[j] * np.cos(alpha)
        assert 0.5 * q @ A @ q == pytest.approx(0.5 * K * dL**2, rel=1e-12)
        assert dev.deformation(fem, q) == pytest.approx(dL)
        np.testing.assert_allclose(A, A.T)
        assert np.linalg.eigvalsh(A).min() > -1e-12


def test_single_spring_loads_cancel_in_total_root_shear(fem):
    """Force on the blade −F sin α and the device's hub shear F sin α cancel (Eq. 2.38–2.40)."""
    rng = np.random.default_rng(2)
    q = rng.standard_normal((7, fem.dofmap.ndof))
    dev = SingleSpring("flap", 1, 2.0, np.radians(15.0), 0.04)
    m = 0.3 * np.sin(2 * np.linspace(0, 2 * np.pi, 7))
    ld = dev.loads(fem, q, m=m)
    np.testing.assert_allclose(ld.generalized, -(1 + m)[:, None] * (q @ dev.unit_matrix(fem)), atol=1e-12)
    np.testing.assert_allclose(ld.force, -(1 + m) * 2.0 * dev.deformation(fem, q))       # Eq. 2.21
    np.testing.assert_allclose(ld.shear + ld.hub_shear, 0.0, atol=1e-12)
    np.testing.assert_allclose(ld.moment, -ld.force * 0.04 * np.cos(np.radians(15.0)))


def test_damper_loads_use_velocities(fem):
    rng = np.random.default_rng(3)
    qd = rng.standard_normal(fem.dofmap.ndof)
    d = Damper("lag", 1, 4.0, np.radians(20.0), 0.08)
    assert d.kind == "damping"
    ld = d.loads(fem, None, qd)
    i, j = fem.dofmap.index(1, "v"), fem.dofmap.index(1, "v'")
    dLdot = -qd[i] * np.sin(np.radians(20)) - 0.08 * qd[j] * np.cos(np.radians(20))   # Eq. 2.32b
    assert ld.force == pytest.approx(-4.0 * dLdot)                                      # Eq. 2.33
    np.testing.assert_allclose(ld.generalized, -d.unit_matrix(fem) @ qd, atol=1e-12)
    dK, dC = device_matrices(fem, [d])
    assert not dK.any() and np.allclose(dC, d.unit_matrix(fem))
    with pytest.raises(ValueError, match="velocities"):
        d.loads(fem, qd)


def test_stiff_torsion_spring_clamps_the_node(fem):
    """A very stiff torsion spring at 0.2R: torsion of a rod clamped at 0.2R (closed form)."""
    p = uniform_blade(1.0, 1.0, 0.003822, km1=0.01, km2=0.02, hub_offset=0.04,
                      nodes=np.r_[np.linspace(0.04, 0.2, 5), np.linspace(0.2, 1.0, 21)[1:]])
    f = assemble(p)
    dev = TorsionSpring(node=4, stiffness=1e6)
    K = f.K() + dev.unit_matrix(f)
    km_sq = 5e-4
    nu0 = (2 * np.arange(1, 3) - 1) * np.pi / (2 * 0.8) * np.sqrt(0.003822 / km_sq)
    exact = np.sqrt(nu0**2 + 3e-4 / km_sq)
    np.testing.assert_allclose(family_freqs(f, K, "torsion", 2), exact, rtol=1e-4)


def test_stiff_dual_spring_clamps_the_node():
    """Huge K and K′ = υK at 0.2R: non-rotating flap of a cantilever of length 0.8 (βnL)."""
    p = uniform_blade(1.0, 1.0, 1.0, km1=0.01, km2=0.02,
                      nodes=np.r_[0.0, 0.1, np.linspace(0.2, 1.0, 17)])
    f = assemble(p)
    dev = DualSpring("flap", 2, 1e9, 1.0)
    K = f.K(0.0) + dev.unit_matrix(f)
    beta_l = np.array([1.875104, 4.694091, 7.854757])
    np.testing.assert_allclose(family_freqs(f, K, "flap", 3), beta_l**2 / 0.8**2, rtol=2e-4)


def test_root_element_variation_matches_reassembled_blade(fem):
    """K + m·K_unit equals the blade re-assembled with EI_root(1 + m) (Eq. 2.12–2.13)."""
    mod = Modulation((2, 3), (0.3, 0.1), (np.radians(40.0), 0.0))
    psi = 1.1
    m = mod(psi)
    assert m == pytest.approx(0.3 * np.sin(2 * psi + np.radians(40.0)) + 0.1 * np.sin(3 * psi))
    for prop in ("EIy", "EIz", "GJ"):
        dev = RootElementStiffness(prop, modulation=mod)
        assert not dev.nominal_matrix(fem).any()
        frac = np.ones(5)
        frac[0] = 1.0 + m
        ref = assemble(fem.props.with_fractions(**{prop: frac})).K()
        np.testing.assert_allclose(fem.K() + dev.matrix(fem, psi), ref, atol=1e-12)


def test_dampers_sized_to_table_8_1_ratios(fem):
    """Table 8.1: 8 % critical damping in the 1st flap mode, 11 % in the 1st lag mode."""
    devs = [Damper("flap", 1, 1.0, np.radians(30), 0.08, name="fd"),
            Damper("lag", 1, 1.0, np.radians(20), 0.08, name="ld")]
    modal = size_dampers(fem, devs, {"fd": 0.08, "ld": 0.11})
    z = damping_ratios(fem, modal, "modal")
    assert z["flap"] == pytest.approx(0.08, rel=1e-9) and z["lag"] == pytest.approx(0.11, rel=1e-9)
    cplx = size_dampers(fem, devs, {"fd": 0.08, "ld": 0.11}, "complex")
    z = damping_ratios(fem, cplx, "complex")
    assert z["flap"] == pytest.approx(0.08, abs=1e-8) and z["lag"] == pytest.approx(0.11, abs=1e-8)
    # the dampers add no stiffness: undamped frequencies unchanged (§8.1)
    M, C, K = total_matrices(fem, modal)
    np.testing.assert_allclose(K, fem.K())
    assert np.abs(C).max() > 0


def test_modulated_damping_matrix(fem):
    d = Damper("lag", 1, 2.0, np.radians(20), 0.08, Modulation((2,), (0.5,), (0.0,)))
    psi = np.pi / 4                    # sin(2ψ) = 1 → C = 1.5 C̄
    np.testing.assert_allclose(d.matrix(fem, psi), 1.5 * d.unit_matrix(fem))


@pytest.mark.parametrize("make,field", [
    (lambda: SingleSpring("flap", 1, -1.0, 0.2, 0.04), "stiffness"),
    (lambda: DualSpring("lag", 1, 1.0, -0.1), "upsilon"),
    (lambda: Damper("lag", 1, 0.0, 0.3, 0.08, Modulation((2,), (0.3,))), "damping"),
    (lambda: TorsionSpring(1, 0.0, Modulation((3,), (0.2,))), "stiffness"),
    (lambda: SingleSpring("axial", 1, 1.0, 0.2, 0.04), "direction"),
    (lambda: RootElementStiffness("EA"), "property"),
    (lambda: Modulation((2, 3), (0.7, 0.5)), "modulation.amplitude_percent"),
    (lambda: Modulation((2, 2), (0.1, 0.1)), "modulation.harmonics"),
])
def test_bad_device_data_refused_naming_field(make, field):
    with pytest.raises(DeviceError) as err:
        make()
    assert err.value.field == field


def test_device_on_missing_node_refused(fem):
    with pytest.raises(DeviceError, match="node 6 does not exist") as err:
        SingleSpring("flap", 6, 1.0, 0.2, 0.04).unit_matrix(fem)
    assert err.value.field == "node"
    with pytest.raises(DeviceError, match="clamped"):
        TorsionSpring(0, 1.0).unit_matrix(fem)


# --- problem-file schema -------------------------------------------------------------------------
BLADE = {"hub_offset": 0.04, "nodes": NODES, "EIy": 0.008345, "EIz": 0.023198, "GJ": 0.003822,
         "km1": 0.01, "km2": 0.02, "chord": 0.08, "radius_ft": 16.2}


def read(blade=None, devices=None):
    data = {"blade": dict(BLADE, **(blade or {}))}
    if devices is not None:
        data["devices"] = devices
    return read_blade_and_devices(problem_from_dict(data, "t.toml"))


def test_schema_units_and_offsets():
    blade, devs = read(devices={
        "a": {"type": "single_spring", "direction": "flap", "radius": 0.2, "stiffness": 0.12231,
              "stiffness_unit": "per_ft", "alpha_deg": 15, "offset_chords": 0.5},
        "b": {"type": "dual_spring", "direction": "lag", "node": 1, "stiffness": 0.1,
              "stiffness_unit": "root_element", "upsilon": 0.16**2 / 3},
        "c": {"type": "torsion_spring", "node": 1, "stiffness": 2.0, "stiffness_unit": "per_R"},
        "d": {"type": "root_element", "property": "GJ",
              "modulation": {"harmonics": [3, 4], "amplitude_percent": [10, 5], "phase_deg": [90, 0]}},
    })
    a, b, c, d = devs
    assert a.stiffness == pytest.approx(0.12231 * 16.2**3 * 0.008345) and a.offset == pytest.approx(0.04)
    assert b.stiffness == pytest.approx(0.1 * 12 * 0.023198 / 0.16**3)
    assert b.upsilon * b.stiffness == pytest.approx(0.1 * 4 * 0.023198 / 0.16)
    assert c.stiffness == pytest.approx(2.0 * 0.003822)
    assert d.modulation.amplitudes == (0.1, 0.05) and d.modulation.phases[0] == pytest.approx(np.pi / 2)
    assert [x.name for x in devs] == ["a", "b", "c", "d"]


def test_schema_root_element_and_n_elements():
    blade, _ = read({"root_element": {"EIy": 0.7, "GJ": 0.7}})
    assert blade.props.EIy[0] == pytest.approx(0.7 * 0.008345) and blade.props.EIy[1] == 0.008345
    assert blade.props.EIz[0] == 0.023198 and blade.EIy == 0.008345
    data = dict(BLADE)
    del data["nodes"]
    data["n_elements"] = 8
    b = read_blade(problem_from_dict({"blade": data}).table("blade"))
    assert b.props.n_elements == 8 and b.props.nodes[0] == 0.04


@pytest.mark.parametrize("blade,devices,key", [
    ({"EIy": -0.01}, None, "blade.EIy"),
    ({"nodes": [0.04, 0.3, 0.2, 1.0]}, None, "blade.nodes"),
    ({"nodes": [0.0, 0.5, 1.0]}, None, "blade.nodes"),
    ({"n_elements": 4}, None, "blade.n_elements"),
    ({"root_element": {"EIy": 0.0}}, None, "blade.root_element.EIy"),
    ({"element_fractions": {"EIy": [1, 1]}}, None, "blade.element_fractions.EIy"),
    ({"colour": "red"}, None, "blade.colour"),
    ({}, {"x": {"type": "single_spring", "direction": "flap", "radius": 0.3, "stiffness": 1.0,
                "alpha_deg": 15, "offset": 0.04}}, "devices.x.radius"),
    ({}, {"x": {"type": "single_spring", "direction": "flap", "node": 7, "stiffness": 1.0,
                "alpha_deg": 15, "offset": 0.04}}, "devices.x.node"),
    ({}, {"x": {"type": "dual_spring", "direction": "flap", "node": 1, "stiffness": -0.2,
                "upsilon": 0.01}}, "devices.x.stiffness"),
    ({}, {"x": {"type": "damper", "direction": "lag", "node": 1, "damping": 0.0, "alpha_deg": 20,
                "offset": 0.08, "modulation": {"harmonics": [2], "amplitude_percent": [30]}}},
     "devices.x.damping"),
    ({}, {"x": {"type": "damper", "direction": "lag", "node": 1, "alpha_deg": 20, "offset": 0.08}},
     "devices.x.damping"),
    ({}, {"x": {"type": "damper", "direction": "lag", "node": 1, "target_damping_ratio": 1.5,
                "alpha_deg": 20, "offset": 0.08}}, "devices.x.target_damping_ratio"),
    ({}, {"x": {"type": "spring", "node": 1}}, "devices.x.type"),
    ({}, {"x": {"type": "torsion_spring", "node": 1, "stiffness": 1.0, "stiffness_unit": "per_ft",
                "modulation": {"harmonics": [2, 3], "amplitude_percent": [80, 40]}}},
     "devices.x.modulation.amplitude_percent"),
    ({"radius_ft": None}, {"x": {"type": "torsion_spring", "node": 1, "stiffness": 1.0,
                                 "stiffness_unit": "per_ft"}}, "devices.x.stiffness_unit"),
    ({}, {"x": {"type": "torsion_spring", "node": 1, "stiffness": 1.0, "stifness_unit": "per_R"}},
     "devices.x.stifness_unit"),
])
def test_schema_bad_data_names_the_key(blade, devices, key):
    data = dict(BLADE, **blade)                # a value None removes the key
    data = {k: v for k, v in data.items() if v is not None}
    probl = {"blade": data}
    if devices is not None:
        probl["devices"] = devices
    with pytest.raises(ConfigError) as err:
        read_blade_and_devices(problem_from_dict(probl, "t.toml"))
    msg = str(err.value)
    print(msg)
    assert msg.startswith(f"t.toml: {key}:"), msg
    assert "\n" not in msg


def test_periodic_matrices_combine_devices(fem):
    mod = Modulation((2,), (0.4,), (0.0,))
    spring = SingleSpring("flap", 1, 2.0, np.radians(15), 0.04, mod, name="s")
    damper = Damper("lag", 1, 3.0, np.radians(20), 0.08, mod, name="d")
    root = RootElementStiffness("EIz", modulation=mod)
    psi = np.pi / 4                                       # m = 0.4
    M, C, K = periodic_matrices(fem, [spring, damper, root], psi)
    np.testing.assert_allclose(K, fem.K() + 1.4 * spring.unit_matrix(fem) + 0.4 * root.unit_matrix(fem))
    np.testing.assert_allclose(C, 1.4 * damper.unit_matrix(fem))
    np.testing.assert_allclose(M, fem.M)
