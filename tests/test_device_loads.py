"""Damper forces and flexbeam root loads (seed Eq. 2.33, 2.38–2.40): load-path accounting on a
solved, modulated rotor."""
import numpy as np
import pytest

from periodic_ocp.rotor.coupled import ROOT_LOADS
from periodic_ocp.rotor.device_loads import damper_hub_path, harmonic_amplitudes, load_paths, percent_change
from periodic_ocp.rotor.devices import Damper
from periodic_ocp.rotor.semi_active import from_seed_form



@pytest.fixture(scope="module")
def modulated(lag_damper_rotor):
    """2F/2L/2T rotor at μ = 0.35 with both Table 8.1 dampers, lag damping 2,3/rev-modulated."""
    sa = lag_damper_rotor
    inputs = {"lag_damper": from_seed_form([29.0, 52.0], [80.0, -165.0])}   # Table 8.3's shape
    res = sa.evaluate(inputs)
    return sa, res, load_paths(sa.cr, res, n=240)


def test_flexbeam_plus_damper_paths_equal_the_total_root_loads(modulated):
    sa, res, lp = modulated
    device = sum(d.hub for d in lp.dampers.values())
    np.testing.assert_allclose(lp.flexbeam + device, lp.total, rtol=0, atol=1e-14)
    # the sampled total is the model's own root load: its harmonics match RotorResult.root_harmonics
    amp = harmonic_amplitudes(lp.total, [1, 2, 3])
    ref = np.hypot(res.root_harmonics[:, 1:7:2], res.root_harmonics[:, 2:7:2])
    np.testing.assert_allclose(amp, ref, rtol=1e-3, atol=1e-4 * np.max(ref))
    # the dampers carry real load: their path is a sizeable part of the total in every component
    # they act on (rms over the revolution)
    rms = lambda y: np.sqrt(np.mean((y - y.mean()) ** 2))  # noqa: E731
    for k in ("Sr", "Sx", "Sz", "Mbeta", "Mzeta"):
        i = ROOT_LOADS.index(k)
        assert rms(device[i]) > 0.05 * rms(lp.total[i]), k
    i = ROOT_LOADS.index("Mphi")   # no torsion moment through the dampers: Mφ^flex = Mφ (Tables 8.2b/c)
    np.testing.assert_array_equal(lp.flexbeam[i], lp.total[i])


def test_damper_force_matches_Damper_loads_on_the_nodal_dofs(modulated):
    """Force from the modal velocities interpolated at the attachment station vs Damper.loads on
    q̇ = Φṗ through the FEM DOF map, with C(ψ) = C̄(1 + m(ψ)) from the solution's coefficients."""
    sa, res, lp = modulated
    cr = sa.cr
    nm = cr.basis.n_modes
    psi = lp.psi[::7]
    X = res.solution.x(psi)
    qdot = (cr.basis.modes.shapes @ X[nm:]).T              # (n, ndof)
    q = (cr.basis.modes.shapes @ X[:nm]).T
    coef = res.solution.controls["lag_damper"]
    m_lag = coef[0] * np.cos(2 * psi) + coef[1] * np.sin(2 * psi) + coef[2] * np.cos(3 * psi) + coef[3] * np.sin(3 * psi)
    for d in cr.devices:
        assert isinstance(d, Damper)
        m = m_lag if d.name == "lag_damper" else np.zeros_like(psi)
        ref = d.loads(cr.fem, q, qdot, m)
        h = lp.dampers[d.name]
        np.testing.assert_allclose(h.modulation[::7], m, atol=1e-14)
        np.testing.assert_allclose(h.force[::7], ref.force, rtol=1e-10, atol=1e-12 * np.max(np.abs(ref.force)))
        # Eq. 2.39: the damper's vertical / drag shear at the hub is Damper.loads' hub_shear
        row = ROOT_LOADS.index("Sz" if d.direction == "flap" else "Sx")
        np.testing.assert_allclose(h.hub[row, ::7], ref.hub_shear, rtol=1e-10, atol=1e-12 * np.max(np.abs(ref.force)))
    assert np.ptp(lp.dampers["lag_damper"].modulation) > 0.5


@pytest.mark.parametrize("direction", ["flap", "lag"])
def test_damper_is_a_two_force_member(modulated, direction):
    """Hub-side path + the loads Damper.loads applies to the blade, taken to the root station, = 0:
    shear −F sin α at arm ℓ and the nodal moment on u′ (M_β = −Q_w′, M_ζ = +Q_v′)."""
    sa, _, _ = modulated
    fem = sa.cr.fem
    d = next(x for x in sa.cr.devices if x.direction == direction)
    d = Damper(d.direction, d.node, d.damping, np.radians(27.0), 0.11, d.modulation, d.name)  # not the defaults
    rng = np.random.default_rng(3)
    qdot = rng.normal(size=(5, fem.dofmap.ndof))
    blade = d.loads(fem, None, qdot, rng.uniform(-0.5, 0.5, 5))
    L, eh = float(fem.props.nodes[d.node]), float(fem.props.nodes[0])
    hub = damper_hub_path(d, blade.force, eh, L)
    if direction == "flap":
        s_row, m_row, m_blade = ROOT_LOADS.index("Sz"), ROOT_LOADS.index("Mbeta"), -(L - eh) * blade.shear - blade.moment
    else:
        s_row, m_row, m_blade = ROOT_LOADS.index("Sx"), ROOT_LOADS.index("Mzeta"), (L - eh) * blade.shear + blade.moment
    np.testing.assert_allclose(hub[s_row] + blade.shear, 0.0, atol=1e-14)
    np.testing.assert_allclose(hub[m_row] + m_blade, 0.0, atol=1e-14)
    assert np.all(np.abs(hub[m_row]) > 0)


def test_harmonic_amplitudes_and_percent_change():
    psi = 2 * np.pi * np.arange(64) / 64
    y = 0.3 + 2.0 * np.cos(psi - 0.4) + 0.5 * np.sin(3 * psi + 1.0)
    np.testing.assert_allclose(harmonic_amplitudes(y, [1, 2, 3])[0], [2.0, 0.0, 0.5], atol=1e-12)
    np.testing.assert_allclose(percent_change([3.0, 1.0], [2.0, 4.0]), [50.0, -75.0])
    with pytest.raises(ValueError, match="harmonics must be"):
        harmonic_amplitudes(y, [0, 1])
