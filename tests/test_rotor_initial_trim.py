"""Rigid-blade propulsive trim (the coupled solve's initial guess): flapping against the closed form,
loads against the linear-theory power identity and thrust formula, and the seed's steady loads."""
import dataclasses
import math

import numpy as np
import pytest

from periodic_ocp.rotor.initial_trim import RigidTrimError, rigid_flapping, rigid_hub_loads, rigid_trim
from periodic_ocp.rotor.inflow import momentum_inflow
from periodic_ocp.rotor.rotor_data import TABLE_H1
from periodic_ocp.rotor.vehicle import energy_method_torque, trim_residuals
from rotor_references import rigid_flapping as closed_form_flapping
from rotor_references import rigid_thrust_coefficient

D = TABLE_H1
SPEEDS = (0.0, 0.1, 0.3, 0.4)


@pytest.fixture(scope="module")
def trims():
    return {mu: rigid_trim(mu, D) for mu in SPEEDS}


@pytest.mark.parametrize("mu_x, nu, tw", [(0.0, 1.147, 0.0), (0.3, 1.147, -0.14), (0.4, 1.0, 0.0)])
def test_numerical_harmonic_balance_matches_closed_form(mu_x, nu, tw):
    got = rigid_flapping(mu_x, 0.03, 0.15, 0.02, -0.07, gamma=6.34, nu_beta=nu, twist=tw)
    ref = closed_form_flapping(mu_x, 0.03, 0.15, tw, 0.02, -0.07, gamma=6.34, nu_beta=nu)
    assert got == pytest.approx((ref.beta0, ref.beta1c, ref.beta1s), rel=1e-12, abs=1e-15)


@pytest.mark.parametrize("mu", SPEEDS)
def test_trim_is_an_equilibrium_of_the_rigid_rotor(trims, mu):
    t = trims[mu]
    r = trim_residuals(t.hub_F, t.hub_M, t.alpha_s, t.phi_s, t.T_tr, mu, D)
    assert np.abs(r).max() < 1e-10 and t.residual < 1e-10
    assert t.lam == pytest.approx(momentum_inflow(t.C_T, mu, t.alpha_s), rel=1e-9)
    mu_x = mu * math.cos(t.alpha_s)
    ref = closed_form_flapping(mu_x, t.lam, t.theta0, 0.0, t.theta1c, t.theta1s, gamma=6.34, nu_beta=1.147)
    assert (t.beta0, t.beta1c, t.beta1s) == pytest.approx((ref.beta0, ref.beta1c, ref.beta1s), rel=1e-10, abs=1e-14)


@pytest.mark.parametrize("mu", SPEEDS)
def test_rigid_loads_obey_linear_theory(trims, mu):
    """Force-summation hub loads against two closed forms of linear blade-element theory:
    thrust C_T/(σa) = ½[θ0(1/3 + μ²/2) + μθ1s/2 − λ/2] and the power identity
    Q = λT − μ_x H + (NγCd0/24a)(1 + 3μ_x²) (U_T·F_x = U_P·F_z + D·U_T at each section)."""
    t = trims[mu]
    mu_x = mu * math.cos(t.alpha_s)
    ct = rigid_thrust_coefficient(mu_x, t.lam, t.theta0, 0.0, t.theta1s, sigma=D.solidity, a=D.lift_slope)
    assert t.C_T == pytest.approx(ct, rel=2e-3)            # (exact kinematics: cos β0 ≈ 0.999)
    Fx, _, Fz = t.hub_F
    Q_identity = t.lam * Fz - mu_x * Fx + D.n_blades * D.lock_number * D.cd0 / (24 * D.lift_slope) * (1 + 3 * mu_x**2)
    assert -t.hub_M[2] == pytest.approx(Q_identity, rel=2e-3)
    # the energy method (empirical 1 + 4.65μ² profile factor) is a few % above the rigid torque
    Q_energy = energy_method_torque(t.C_T, mu, D, alpha_s=t.alpha_s)
    assert -t.hub_M[2] == pytest.approx(Q_energy, rel=0.07)


def test_pitching_hub_moment_is_the_flap_spring_moment(trims):
    t = trims[0.3]
    K = (t.nu_beta**2 - 1) / 3                      # K_β/(m0Ω²R³) for I_b = 1/3
    assert t.hub_M[1] == pytest.approx(-D.n_blades / 2 * K * t.beta1c, rel=0.01)


def test_seed_steady_loads_at_mu_03(trims):
    """Table 4.1a footnote: Fz0 = 5940 lb, Mz0 = 5244 ft·lb at μ = 0.3 (elastic blade, Drees inflow)."""
    t = trims[0.3]
    assert t.hub_F[2] * D.force_unit_lb == pytest.approx(5940, rel=0.02)
    assert -t.hub_M[2] * D.moment_unit_ftlb == pytest.approx(5244, rel=0.07)


def test_trim_trends(trims):
    for mu in (0.1, 0.3, 0.4):
        t = trims[mu]
        assert t.theta1s < 0          # less pitch on the advancing side
        assert t.phi_s < 0 < t.T_tr   # tail rotor pushes to starboard; the shaft tilts to port
        assert t.theta_tr > 0
    a = [trims[mu].alpha_s for mu in SPEEDS]
    assert all(x < y for x, y in zip(a, a[1:]))       # more forward tilt with speed (fuselage drag)
    hover = trims[0.0]
    assert abs(hover.alpha_s) < math.radians(0.2) and abs(hover.theta1s) < math.radians(0.2)
    assert hover.lam == pytest.approx(math.sqrt(hover.C_T / 2), rel=1e-9)


def test_twist_and_flap_frequency_options():
    t = rigid_trim(0.3, D, twist=math.radians(-8.0), nu_beta=1.1)
    base = rigid_trim(0.3, D)
    assert t.residual < 1e-10 and t.nu_beta == 1.1
    assert t.theta0 > base.theta0                        # washout needs more root collective
    assert t.hub_F[2] == pytest.approx(base.hub_F[2], rel=0.01)
    d = t.as_dict()
    assert d["twist"] == pytest.approx(math.radians(-8.0)) and len(d["hub_F"]) == 3


def test_hub_loads_of_a_flat_rotor_at_rest_in_the_air():
    # zero pitch, flapping and inflow in hover: only profile drag, i.e. a pure torque
    F, M = rigid_hub_loads(0.0, 0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), D, nu_beta=1.147)
    Q0 = D.n_blades * D.lock_number / 6 * D.cd0 / D.lift_slope / 4
    assert F == pytest.approx([0, 0, 0], abs=1e-15) and M == pytest.approx([0, 0, -Q0], abs=1e-15)


@pytest.mark.parametrize("kwargs, exc, fragment", [
    (dict(mu=0.6), ValueError, "mu must be in"),
    (dict(mu=-0.1), ValueError, "mu must be in"),
    (dict(mu=0.3, nu_beta=0.0), ValueError, "nu_beta"),
])
def test_bad_input(kwargs, exc, fragment):
    with pytest.raises(exc, match=fragment):
        rigid_trim(data=D, **kwargs)


def test_non_convergence_is_an_error():
    heavy = dataclasses.replace(D, weight_lb=5800 * 40)   # C_T far beyond any linear-aero trim
    with pytest.raises(RigidTrimError, match="no convergence"):
        rigid_trim(0.3, heavy)
