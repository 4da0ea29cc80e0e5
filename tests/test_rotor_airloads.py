"""Quasi-steady section airloads against Johnson's small-angle forms, reverse flow, Prandtl–Glauert."""
import casadi as ca
import numpy as np
import pytest

from periodic_ocp.rotor.airloads import SectionAero, section_loads

INCOMP = SectionAero(compressibility=False, non_circulatory=False)


def test_small_angle_limit_matches_johnson():
    # Johnson, Helicopter Theory §5: F_z = (γ/6)(U_T²θ − U_P U_T), F_x (drag-positive) =
    # (γ/6)(θ U_P U_T − U_P²) + (γ/6a) c_d U_T²
    a, g = INCOMP.lift_slope, INCOMP.lock_number
    UT, UP, th = 0.8, 0.016, 0.05
    fy, fz, mx, fr = section_loads(INCOMP, UT, UP, th)
    alpha = th - UP / UT
    cd = INCOMP.cd0 + INCOMP.cd2 * alpha**2
    assert fz == pytest.approx(g / 6 * (UT**2 * th - UP * UT), rel=3e-3)
    assert -fy == pytest.approx(g / 6 * (th * UP * UT - UP**2) + g / (6 * a) * cd * UT**2, rel=1e-2)
    # Cm = 0, forward flow: no moment about 1/4 chord, but for the smooth reverse-flow switch
    # (leak ε²/4U_T² of the 3/4-chord moment)
    assert abs(mx) <= 0.5 * INCOMP.chord * abs(fz) * INCOMP.reverse_flow_width**2 / (4 * UT**2) * 1.01


def test_reverse_flow_reverses_lift_and_moves_centre_to_three_quarter_chord():
    g, c = INCOMP.lock_number, INCOMP.chord
    UT, th = -0.2, 0.1
    fy, fz, mx, _ = section_loads(INCOMP, UT, 0.0, th)
    assert fz == pytest.approx(-g / 6 * th * UT**2, rel=1e-2)   # lift from pitch changes sign
    assert mx == pytest.approx(-0.5 * c * fz, rel=1e-2)         # acting at 3/4 chord: c/2 behind the EA


def test_prandtl_glauert_factor():
    aero = SectionAero(non_circulatory=False)
    inc = SectionAero(compressibility=False, non_circulatory=False)
    UT = 1.2
    M = aero.tip_mach * UT
    fz_c = section_loads(aero, UT, 0.0, 0.05)[1]
    fz_i = section_loads(inc, UT, 0.0, 0.05)[1]
    assert fz_c / fz_i == pytest.approx(1 / np.sqrt(1 - M**2), rel=1e-3)


def test_numpy_and_casadi_agree_and_derivatives_match_finite_differences():
    aero = SectionAero()
    v = dict(UT=0.7, UP=0.03, theta=0.12, theta_dot=0.02, theta_ddot=-0.1, UP_dot=0.01, UR=0.2)
    xs = ca.SX.sym("x", 7)
    sym = section_loads(aero, *[xs[i] for i in range(7)])
    f = ca.Function("f", [xs], [ca.vertcat(*sym)])
    x0 = np.array(list(v.values()))
    np.testing.assert_allclose(np.array(f(x0)).ravel(), section_loads(aero, *x0), rtol=1e-13)
    J = np.array(ca.Function("J", [xs], [ca.jacobian(ca.vertcat(*sym), xs)])(x0))
    h = 1e-6
    fd = np.column_stack([(np.array(section_loads(aero, *(x0 + h * e))) - np.array(section_loads(aero, *(x0 - h * e)))) / (2 * h)
                          for e in np.eye(7)])
    np.testing.assert_allclose(J, fd, rtol=1e-6, atol=1e-9)
