"""Vehicle trim equations, tail rotor and energy-method torque: exact equilibria built by hand,
small-angle textbook forms, independent quadrature, the seed's torque, and CasADi vs finite differences."""
import dataclasses
import math

import casadi as ca
import numpy as np
import pytest
import scipy.integrate
import scipy.optimize

from periodic_ocp.rotor.inflow import free_stream
from periodic_ocp.rotor.rotor_data import TABLE_H1
from periodic_ocp.rotor.vehicle import (energy_method_power, energy_method_torque, hub_from_inertial,
                                        inertial_from_hub, tail_rotor_collective, tail_rotor_inflow,
                                        trim_residuals, vehicle_loads)

D = TABLE_H1
NO_TAIL = dataclasses.replace(D, ht_area_ratio=0.0)
W = D.weight


def test_rotations_are_proper_and_tilt_the_shaft_as_documented():
    for a, p in [(0.1, 0.0), (0.0, 0.2), (0.07, -0.03)]:
        C = inertial_from_hub(a, p)
        assert np.allclose(C.T @ C, np.eye(3), atol=1e-15) and np.linalg.det(C) == pytest.approx(1.0)
        assert np.allclose(hub_from_inertial(a, p), C.T)
    z_hub = inertial_from_hub(0.1, 0.0)[:, 2]
    assert z_hub[0] < 0 and z_hub[1] == 0      # α_s > 0: shaft top forward (−x_I), nose down
    z_hub = inertial_from_hub(0.0, 0.1)[:, 2]
    assert z_hub[1] > 0 and z_hub[0] == 0      # φ_s > 0: shaft top to starboard (advancing side)


@pytest.mark.parametrize("phi", [0.0, 0.05, -0.08])
def test_free_stream_and_gravity_in_hub_axes(phi):
    a, mu = 0.06, 0.3
    C_HI = hub_from_inertial(a, phi)
    v = mu * C_HI @ np.array([1.0, 0, 0])             # air moves aft along the flight path
    mu_x, lam_inf = free_stream(mu, a)
    assert v == pytest.approx([mu_x, 0.0, -lam_inf], abs=1e-16)   # no lateral component for any φ_s
    g = C_HI @ np.array([0, 0, -1.0])
    assert g == pytest.approx([-math.cos(phi) * math.sin(a), math.sin(phi), -math.cos(phi) * math.cos(a)])


def test_exact_longitudinal_equilibrium_with_thrust_along_the_shaft():
    """No tail surfaces, rotor force along the shaft: T sin α = D, T cos α = W, exactly."""
    mu = 0.3
    drag = D.dynamic_pressure(mu) * D.f_over_A
    alpha = math.atan2(drag, W)
    T = math.hypot(W, drag)
    r = trim_residuals([0, 0, T], [0, 0, 0], alpha, 0.0, 0.0, mu, NO_TAIL)
    assert np.abs(r).max() < 1e-15
    # the force residual is the unbalanced force over W (a 1 % thrust excess, along the shaft)
    r = trim_residuals([0, 0, 1.01 * T], [0, 0, 0], alpha, 0.0, 0.0, mu, NO_TAIL)
    assert r[:3] == pytest.approx([0, 0, 0.01 * T / W], abs=1e-15)


def test_exact_hover_equilibrium_with_tail_rotor():
    """Hover: the tail-rotor thrust to starboard is balanced by a port roll, its moments by the hub."""
    T_tr = 0.004
    phi = -math.asin(T_tr / W)                         # shaft tilted to port (retreating side)
    T = W * math.cos(phi)
    M_hub = [D.tr_z * T_tr, 0.0, -D.tr_x * T_tr]       # hub moments that cancel the tail rotor's
    r = trim_residuals([0, 0, T], M_hub, 0.0, phi, T_tr, 0.0, D)
    assert np.abs(r).max() < 1e-15
    # the tail rotor alone: starboard thrust above the CG rolls starboard down (Mx < 0) and yaws
    # the nose to port (Mz > 0), opposing the main-rotor torque reaction (Mz < 0)
    loads = vehicle_loads([0, 0, 0], [0, 0, 0], 0.0, 0.0, T_tr, 0.0, D)
    assert loads.tail_rotor_M == pytest.approx([-D.tr_z * T_tr, 0.0, D.tr_x * T_tr])


def test_horizontal_tail_download_and_pitching_moment():
    mu, a = 0.3, math.radians(4.0)
    args = ([0.0, 0.0, W], [0, 0, 0], a, 0.0, 0.0, mu)
    loads = vehicle_loads(*args, D)
    q = 0.5 * mu**2 * D.rho_bar
    lift = q * 0.011 * 6.0 * (-a)                      # Eq. A.2 with α_ht = −α_s (no incidence, downwash)
    assert loads.tail_lift == pytest.approx(lift) and lift < 0
    F_expected = lift * np.array([math.sin(a), 0.0, math.cos(a)])    # normal to the free stream
    assert loads.tail_F == pytest.approx(F_expected)
    assert loads.tail_M[1] == pytest.approx(0.95 * -F_expected[2]) and loads.tail_M[1] > 0  # nose up
    dr = trim_residuals(*args, D) - trim_residuals(*args, NO_TAIL)
    assert dr == pytest.approx(np.concatenate([F_expected, np.cross([0.95, 0, 0], F_expected)]) / W)
    # fuselage drag along the free stream, through the CG
    drag = q * 0.01
    assert loads.fuselage_F == pytest.approx(drag * np.array([math.cos(a), 0.0, -math.sin(a)]))


def test_small_angle_forms_of_rotor_anchors():
    """rotor_anchors §3.10 in hub axes: T α ≈ H + D, Y + T φ + T_tr ≈ 0, T ≈ W + D α (no tail),
    to second order in the angles."""
    mu, a, p = 0.3, 0.01, -0.012
    H, Y, T, T_tr = 0.0015, -0.0008, W, 0.002
    r = trim_residuals([H, Y, T], [0, 0, 0], a, p, T_tr, mu, NO_TAIL) * W
    drag = D.dynamic_pressure(mu) * D.f_over_A
    assert r[0] == pytest.approx(H + drag - W * a, abs=W * 2e-4)
    assert r[1] == pytest.approx(Y + W * p + T_tr, abs=W * 2e-4)
    assert r[2] == pytest.approx(T - W - drag * a, abs=W * 2e-4)
    # roll and pitch: the hub force at height h above the CG; yaw: the tail-rotor arm
    assert r[3] == pytest.approx(-0.2 * Y - 0.2 * T_tr, abs=1e-15)
    assert r[4] == pytest.approx(0.2 * H, abs=1e-15)
    assert r[5] == pytest.approx(1.2 * T_tr, abs=1e-15)


def test_casadi_residuals_match_numpy_and_finite_differences():
    F, M = ca.SX.sym("F", 3), ca.SX.sym("M", 3)
    a, p, t = ca.SX.sym("a"), ca.SX.sym("p"), ca.SX.sym("t")
    x = ca.vertcat(F, M, a, p, t)
    r = trim_residuals(F, M, a, p, t, 0.3, D)
    f = ca.Function("f", [x], [r, ca.jacobian(r, x)])
    x0 = np.array([0.003, -0.001, 0.104, 0.0005, -0.002, -0.0058, 0.06, -0.03, 0.0048])
    num = lambda v: trim_residuals(v[:3], v[3:6], v[6], v[7], v[8], 0.3, D)  # noqa: E731
    rc, J = f(x0)
    assert np.allclose(np.array(rc).ravel(), num(x0), atol=1e-15)
    h = 1e-6
    J_fd = np.column_stack([(num(x0 + h * e) - num(x0 - h * e)) / (2 * h) for e in np.eye(9)])
    assert np.allclose(np.array(J), J_fd, rtol=1e-7, atol=1e-9)
    mu = ca.MX.sym("mu")   # MX and a symbolic advance ratio work too
    assert trim_residuals(ca.MX.sym("F", 3), [0, 0, 0], 0.05, 0.0, 0.0, mu, D).shape == (6, 1)


@pytest.mark.parametrize("C_T, mu", [(0.008, 0.0), (0.008, 0.3), (-0.004, 0.2), (0.01, 1e-4)])
def test_tail_rotor_inflow_solves_momentum_equation(C_T, mu):
    lam = tail_rotor_inflow(C_T, mu)
    ref = scipy.optimize.brentq(lambda l: l - C_T / (2 * math.sqrt(mu**2 + l**2)), -1, 1, xtol=1e-16)
    assert lam == pytest.approx(ref, rel=1e-12)
    if mu == 0.0:
        assert lam == pytest.approx(math.sqrt(C_T / 2))


@pytest.mark.parametrize("mu", [0.0, 0.15, 0.3])
def test_tail_rotor_collective_reproduces_thrust_by_blade_element_quadrature(mu):
    T_tr = 250.0 / D.force_unit_lb                       # 250 lb
    theta = tail_rotor_collective(T_tr, mu, D)
    C_T = T_tr * D.tr_ct_per_force
    mu_tr = D.tr_advance_ratio(mu)
    lam = tail_rotor_inflow(C_T, mu_tr)
    # C_T = (σa/2)(1/2π)∫∫ (U_T² θ − U_P U_T) dx dψ, U_T = x + μ sin ψ, U_P = λ (Johnson 1980 §5.3)
    integral = scipy.integrate.dblquad(
        lambda x, p: (x + mu_tr * math.sin(p)) ** 2 * theta - lam * (x + mu_tr * math.sin(p)),
        0, 2 * math.pi, 0, 1)[0] / (2 * math.pi)
    assert D.tr_solidity * D.tr_lift_slope / 2 * integral == pytest.approx(C_T, rel=1e-10)
    assert 0.02 < theta < 0.3
    x = ca.SX.sym("T")
    assert float(ca.Function("f", [x], [tail_rotor_collective(x, mu, D)])(T_tr)) == pytest.approx(theta, rel=1e-14)


def test_energy_method_hover_closed_form():
    C_T = 0.007
    P = energy_method_power(C_T, 0.0, D, kappa=1.15)
    assert P.induced == pytest.approx(1.15 * C_T**1.5 / math.sqrt(2))
    assert P.profile == pytest.approx(0.1 * 0.0095 / 8) and P.parasite == 0.0
    assert energy_method_torque(C_T, 0.0, D, kappa=1.15) == pytest.approx(P.total * D.rho_bar)


def test_energy_method_reproduces_the_seed_torque():
    """RECONSTRUCTED_DATA.md: at μ = 0.3 with Fz0 = 5940 lb the energy method gives 5260–5430 ft·lb
    (κ from 1 to 1.15) against the seed's Mz0 = 5244 ft·lb (Table 4.1a footnote)."""
    C_T = 5940.0 / D.force_unit_lb * D.ct_per_force
    Q1 = energy_method_torque(C_T, 0.3, D) * D.moment_unit_ftlb
    Q2 = energy_method_torque(C_T, 0.3, D, kappa=1.15) * D.moment_unit_ftlb
    assert Q1 == pytest.approx(5260, rel=0.005) and Q2 == pytest.approx(5430, rel=0.005)
    assert Q1 == pytest.approx(5244, rel=0.01)
    # parasite power ½(f/A)μ³ is about a third of it
    P = energy_method_power(C_T, 0.3, D)
    assert P.parasite / P.total == pytest.approx(0.35, abs=0.02)
    with pytest.raises(ValueError, match="kappa"):
        energy_method_power(C_T, 0.3, D, kappa=0.0)
