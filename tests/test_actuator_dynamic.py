"""Dynamic Preisach model (flap paper Eq. 4): the periodic linear solve against a closed form, the
classical limit as the rate goes to zero, grid convergence, and the Eq. 8 bias."""
import numpy as np
import pytest

from periodic_ocp.actuators import (DynamicPreisach, HystereticActuator, LinearActuator, PreisachModel,
                                    PreisachPlane, ReferenceActuator, grid_convergence, spectral_derivative)

OMEGA = 383 * 2 * np.pi / 60  # flap paper Table 2


@pytest.fixture(scope="module")
def static():
    return ReferenceActuator(-20, 150, 8.0, 65, 100, 20, 34, 0.5e-3, 200, 0.3, OMEGA).static_model()


def constant_rate_model(static, c1, c2):
    """μ1, μ2 only in the cell below the input range: Γ1 = c1, Γ2 = c2 for every input ≥ −20 V."""
    plane = PreisachPlane([-30.0, -20.0, 150.0])
    rho = lambda c: np.array([c / plane.areas[0], 0.0, 0.0])  # cell 0: α, β ∈ [−30, −20]
    return DynamicPreisach(static, plane, rho(c1), plane, rho(c2), OMEGA)


def test_periodic_solve_equals_harmonic_closed_form(static):
    # with constant Γ1, Γ2 Eq. 4 is the LTI filter δ_n = g0_n / (1 − c1 jnΩ − c2 (jnΩ)²)
    c1, c2 = -1e-3, -8e-7
    dyn = constant_rate_model(static, c1, c2)
    psi = 2 * np.pi * np.arange(256) / 256
    u = 65 - 75 * np.cos(3 * psi) + 10 * np.sin(5 * psi)
    g0 = static.periodic_output(u)
    jw = 1j * np.fft.rfftfreq(256, 1 / 256) * OMEGA
    closed = np.fft.irfft(np.fft.rfft(g0) / (1 - c1 * jw - c2 * jw ** 2), 256)
    np.testing.assert_allclose(dyn.periodic_output(u), closed, atol=1e-6)
    assert np.max(np.abs(dyn.residual(dyn.periodic_output(u), u))) < 1e-9


def test_dynamic_reduces_to_classical_as_rate_goes_to_zero(static):
    dyn = constant_rate_model(static, -1e-3, -8e-7)
    psi = 2 * np.pi * np.arange(256) / 256
    u = 65 - 85 * np.cos(4 * psi)
    g0 = static.periodic_output(u)
    errs = [np.max(np.abs(dyn.periodic_output(u, omega=OMEGA * s) - g0)) for s in (1, 1e-1, 1e-2, 1e-3)]
    assert errs[0] > 0.2  # a visible rate effect at 4/rev, 383 rpm (deg)
    for a, b in zip(errs, errs[1:]):
        assert b < 0.15 * a  # first order in the rate
    assert errs[-1] < 1e-3


def test_periodic_solve_converges_with_the_grid(static):
    dyn = constant_rate_model(static, -1e-3, -8e-7)
    rows = grid_convergence(dyn, lambda p: 65 - 85 * np.cos(5 * p), sizes=(64, 128, 256, 512))
    diffs = [r["max_diff_to_finest"] for r in rows]
    assert diffs[0] > diffs[1] > diffs[2] and diffs[-1] < 0.02


def test_spectral_derivative_of_a_harmonic():
    psi = 2 * np.pi * np.arange(64) / 64
    np.testing.assert_allclose(spectral_derivative(np.sin(3 * psi), 2), -9 * np.sin(3 * psi), atol=1e-11)


def test_reference_lag_is_the_transfer_function():
    ref = ReferenceActuator(-20, 150, 8.0, 65, 100, 20, 34, 0.5e-3, 200, 0.3, OMEGA)
    # closed form of the lag at 5/rev: (1 + τ s)(1 + 2ζ s/ωm + s²/ωm²) at s = j 5Ω
    s = 5j * OMEGA
    wm = 2 * np.pi * 200
    assert ref.transfer(5 * OMEGA / (2 * np.pi)) == pytest.approx(1 / ((1 + 0.5e-3 * s) * (1 + 0.6 * s / wm + (s / wm) ** 2)))


def test_bias_for_zero_mean_and_voltage_window(static):
    act = HystereticActuator(constant_rate_model(static, -1e-3, -8e-7), surrogate=None)
    psi = 2 * np.pi * np.arange(256) / 256
    uh = 40 * np.cos(2 * psi) + 30 * np.sin(5 * psi)
    b = act.bias_for_zero_mean(uh, psi)
    assert -20 + 70 <= b <= 150 - 70 and abs(np.mean(act.delta_of_voltage(b + uh, psi))) < 1e-8
    with pytest.raises(ValueError, match="limits"):
        act.bias_for_zero_mean(100 * np.cos(2 * psi), psi)
    with pytest.raises(ValueError, match="uniform"):
        act.delta_of_voltage(np.full(10, 60.0), np.linspace(0, 1, 10))
    lin = LinearActuator(8 / 170, 65.0)
    assert lin.bias_for_zero_mean(uh) == pytest.approx(65.0, abs=1e-8)
    assert lin.delta_of_voltage(150.0) == pytest.approx(4.0)
