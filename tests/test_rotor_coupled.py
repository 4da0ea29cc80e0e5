"""Coupled trim + periodic response of the rotor (issue 4 acceptance checks).

Independent references: the seed's steady thrust (Table 4.1a footnote), an energy-method torque,
Newton shooting by scipy time marching, grid refinement, blade-index invariance of the N-blade sum,
and Johnson's closed-form rigid flapping.
"""
import numpy as np
import pytest

from periodic_ocp.core import CollocationGrid
from periodic_ocp.core.fourier import harmonics_from_samples
from periodic_ocp.core.shooting import periodic_orbit
from periodic_ocp.rotor.airloads import SectionAero
from periodic_ocp.rotor.coupled import CoupledRotor
from periodic_ocp.rotor.fem import assemble
from periodic_ocp.rotor.inflow import DreesInflow, UniformInflow
from periodic_ocp.rotor.properties import BladeProperties
from periodic_ocp.rotor.rotor_config import section_aero
from periodic_ocp.rotor.rotor_data import TABLE_H1
from periodic_ocp.rotor.vehicle import energy_method_torque
from rotor_references import rigid_flapping

AERO = section_aero(TABLE_H1, root_cutout=0.04)


@pytest.fixture(scope="module")
def uniform_blade(blade_and_devices):
    blade, devices = blade_and_devices("blade_uniform.toml")
    return blade.fem, devices


def rotor(fem, devices, n=36, **kw):
    return CoupledRotor(fem, devices, TABLE_H1, AERO, DreesInflow(), 0.3, mode_set="2F/2L/2T",
                        grid=CollocationGrid(n, 3), **kw)


@pytest.fixture(scope="module")
def trimmed(uniform_blade):
    cr = rotor(*uniform_blade)
    return cr, cr.solve_trim()


def test_thrust_balances_trim_and_matches_seed(trimmed):
    cr, res = trimmed
    Fz0 = res.Fz0 * TABLE_H1.force_unit_lb
    assert Fz0 == pytest.approx(5940.0, rel=0.05)   # seed Table 4.1a footnote: Fz0 = 5940 lb
    assert Fz0 > TABLE_H1.weight_lb                 # weight plus tail download and force tilt
    # the trim equations hold at the solution (re-evaluated from the reported steady hub loads)
    from periodic_ocp.rotor.vehicle import trim_residuals
    t = res.solution.params["trim"]
    r = trim_residuals(res.hub_steady[:3], res.hub_steady[3:], t[3], t[4], t[5], 0.3, TABLE_H1)
    assert np.max(np.abs(r)) < 1e-6


def test_torque_consistent_with_energy_method(trimmed):
    cr, res = trimmed
    C_T = res.Fz0 * TABLE_H1.ct_per_force
    Q_energy = energy_method_torque(C_T, 0.3, TABLE_H1)  # induced + profile + parasite
    # the energy method is an estimate (κ = 1, empirical profile factor): 10 %
    assert res.Mz0 == pytest.approx(Q_energy, rel=0.10)


def test_collocation_matches_time_marching_shooting(trimmed):
    cr, res = trimmed
    sol = res.solution
    p = sol.p
    orb = periodic_orbit(cr.residual, 2 * np.pi, sol.x([0.0])[:, 0] * 1.02, p=p, n_samples=256, rtol=1e-9, atol=1e-11)
    Y = np.array(cr.outputs.map(256)(orb.t[None, :], orb.x, orb.xdot, np.zeros((0, 256)), np.tile(p[:, None], 256)))
    H = 4 * harmonics_from_samples(Y[:6], [4])
    shoot = np.hypot(H[:, 0], H[:, 1])
    ours = res.hub_np_amplitude()
    np.testing.assert_allclose(ours, shoot, rtol=0.01)
    assert np.max(np.abs(orb.floquet_multipliers)) < 1.0  # the trimmed orbit is stable


def test_grid_refinement_changes_hub_loads_by_less_than_one_percent(uniform_blade, trimmed):
    _, coarse = trimmed
    fine = rotor(*uniform_blade, n=72).solve_trim()
    np.testing.assert_allclose(coarse.hub_np_amplitude(), fine.hub_np_amplitude(), rtol=0.01)


def test_hub_loads_invariant_to_the_blade_solved(uniform_blade, trimmed):
    _, ref = trimmed
    other = rotor(*uniform_blade, psi_offset=2 * np.pi / 4 * 1).solve_trim()
    np.testing.assert_allclose(other.hub_np_amplitude(), ref.hub_np_amplitude(), rtol=1e-4)
    np.testing.assert_allclose(other.hub_steady, ref.hub_steady, rtol=1e-5, atol=1e-9)


def test_rigid_flapping_blade_matches_closed_form():
    # a rigid blade flapping about the hub centre: a soft 1 %-span root element, stiff elsewhere,
    # flap modes only (lag and torsion infinitely stiff), linear aerodynamics, uniform inflow;
    # isotropic sections (EIz = EIy) so that pitch does not rotate lag stiffness into flap
    nodes = [0.0, 0.01, 0.2, 0.4, 0.6, 0.8, 1.0]
    stiff = 1e3 * 0.008345
    EI = [2e-4] + [stiff] * 5
    props = BladeProperties(nodes=nodes, mass=1.0, EIy=EI, EIz=EI, GJ=[1.0] * 6, km1=0.0, km2=0.01)
    aero = SectionAero(lock_number=6.34, lift_slope=5.73, cd0=0.0, cd2=0.0, chord=0.08, root_cutout=0.0,
                       compressibility=False, non_circulatory=False, pitch_rate=False)
    mu = 0.15
    cr = CoupledRotor(assemble(props), [], TABLE_H1, aero, UniformInflow(), mu, mode_set="1F",
                      grid=CollocationGrid(24, 3), nonlinear=False)
    nu = float(cr.basis.frequencies[0])
    th0, th1c, th1s, lam = np.radians(8.0), np.radians(1.0), np.radians(-4.0), 0.03
    res = cr.solve_response([th0, th1c, th1s, 0.0, 0.0, 0.0], [lam], retrim_inflow=False)
    w = res.tip_harmonics[0]  # tip flap w/R = β at x = 1
    ref = rigid_flapping(mu, lam, th0, 0.0, th1c, th1s, gamma=6.34, nu_beta=nu)
    assert w[0] == pytest.approx(ref.beta0, rel=0.02)
    scale = abs(ref.beta0)
    assert abs(w[1] - ref.beta1c) < 0.03 * scale
    assert abs(w[2] - ref.beta1s) < 0.03 * scale
