"""Hub loads from the N-blade summation: the closed form against a brute-force sum of N phase-shifted
blades (convention-proof), against rotor_anchors §3.8's printed N = 4 formulas, and CasADi vs NumPy."""
import math

import casadi as ca
import numpy as np
import pytest

from periodic_ocp.rotor.hub_loads import (HUB_COMPONENTS, HubHarmonics, blade_loads_to_hub,
                                          hub_4p_percent, hub_harmonics, hub_np_percent)

K = 8            # rotating harmonics 0…8 in the random signals
M = 256          # samples per revolution for the brute-force sums (exact DFT for harmonics < 128)


def signal(C, psi):
    """Rotating loads (6, len(psi)) from harmonics [f0, f1c, f1s, …]."""
    out = C[:, [0]] * np.ones_like(psi)
    for n in range(1, (C.shape[1] - 1) // 2 + 1):
        out = out + C[:, [2 * n - 1]] * np.cos(n * psi) + C[:, [2 * n]] * np.sin(n * psi)
    return out


def brute_force_hub(C, N, root_offset=0.0, reference_blade=0):
    """Σ over N blades of the explicit frame rotation and moment transfer, sampled over one rev.

    Independent of the module: each blade's loads are rotated with e_x = (cos ψ, sin ψ, 0),
    e_y = (−sin ψ, cos ψ, 0) and its moments moved from the root station r = e e_x to the hub centre
    with an explicit cross product.  ``reference_blade`` chooses which blade's azimuth is ψ."""
    psi = 2 * np.pi * np.arange(M) / M
    total = np.zeros((6, M))
    for m in range(N):
        pm = psi + 2 * np.pi * (m - reference_blade) / N
        L = signal(C, pm)
        ex = np.stack([np.cos(pm), np.sin(pm), 0 * pm])
        ey = np.stack([-np.sin(pm), np.cos(pm), 0 * pm])
        ez = np.stack([0 * pm, 0 * pm, 1 + 0 * pm])
        F = L[0] * ex + L[1] * ey + L[2] * ez
        Mo = L[3] * ex + L[4] * ey + L[5] * ez + np.cross(root_offset * ex, F, axis=0)
        total += np.vstack([F, Mo])
    spec = np.fft.rfft(total, axis=1) / M
    return spec  # harmonic k: cos = 2 Re, sin = −2 Im (k ≥ 1); steady = Re[0]


@pytest.mark.parametrize("N", [2, 3, 4, 5])
@pytest.mark.parametrize("root_offset", [0.0, 0.04])
def test_closed_form_matches_brute_force_blade_sum(N, root_offset):
    C = np.random.default_rng(10 * N).normal(size=(6, 2 * K + 1))
    spec = brute_force_hub(C, N, root_offset)
    h = hub_harmonics(C, N, root_offset=root_offset)
    assert np.allclose(h.steady, spec[:, 0].real, atol=1e-12)
    assert np.allclose(h.cos, 2 * spec[:, N].real, atol=1e-12)
    assert np.allclose(h.sin, -2 * spec[:, N].imag, atol=1e-12)
    # only multiples of N survive in the fixed frame: harmonics 1…N−1 and N+1…2N−1 vanish
    others = [k for k in range(1, 2 * N) if k != N]
    assert np.abs(spec[:, others]).max() < 1e-12
    assert np.abs(spec[:, N]).max() > 1e-2  # (the N/rev sum is not trivially zero)


def test_hub_loads_do_not_depend_on_the_reference_blade():
    C = np.random.default_rng(3).normal(size=(6, 2 * K + 1))
    ref = brute_force_hub(C, 4, 0.04, reference_blade=0)
    for b in (1, 2, 3):
        assert np.allclose(brute_force_hub(C, 4, 0.04, reference_blade=b), ref, atol=1e-12)


def test_n4_formulas_of_rotor_anchors():
    """rotor_anchors §3.8 prints the N = 4 hub forces for a drag-positive in-plane shear S_x = −F_lead."""
    C = np.random.default_rng(4).normal(size=(6, 2 * K + 1))
    Sr = lambda n, k: C[0, 2 * n - 1 if k == "c" else 2 * n]  # noqa: E731
    Sx = lambda n, k: -C[1, 2 * n - 1 if k == "c" else 2 * n]  # noqa: E731
    Sz = lambda n, k: C[2, 2 * n - 1 if k == "c" else 2 * n]  # noqa: E731
    h = hub_harmonics(C, 4)
    assert h.cos[0] == pytest.approx(2 * (Sr(3, "c") + Sr(5, "c") - Sx(3, "s") + Sx(5, "s")))
    assert h.sin[0] == pytest.approx(2 * (Sr(3, "s") + Sr(5, "s") + Sx(3, "c") - Sx(5, "c")))
    assert h.cos[1] == pytest.approx(2 * (-Sr(3, "s") + Sr(5, "s") - Sx(3, "c") - Sx(5, "c")))
    assert h.sin[1] == pytest.approx(2 * (Sr(3, "c") - Sr(5, "c") - Sx(3, "s") - Sx(5, "s")))
    assert (h.cos[2], h.sin[2]) == pytest.approx((4 * Sz(4, "c"), 4 * Sz(4, "s")))


def test_steady_loads_of_a_simple_rotor():
    """Thrust and torque add up; a blade's steady flap moment cancels; 1/rev flap moments tilt the hub."""
    N, T, Q, e = 4, 0.025, 0.0015, 0.04
    C = np.zeros((6, 2 * 6 + 1))
    C[2, 0] = T                  # each blade lifts T
    C[1, 0] = -Q / e             # in-plane drag on the hub, no root moment about e_z: torque = e F_lead
    C[4, 0] = -0.01              # steady flap-up moment (negative about e_y) cancels over the blades
    C[4, 1] = -0.002             # M_lead = −0.002 cos ψ: flap-up moment over the tail
    h = hub_harmonics(C, N, root_offset=e)
    assert h.steady[2] == pytest.approx(N * T)
    assert h.steady[5] == pytest.approx(-N * Q)          # Mz < 0: aerodynamic torque on the airframe
    # root station offset: the steady lift at r = e ⋅ e_x adds −e T about e_y, which cancels too
    assert h.steady[3] == pytest.approx(0.0, abs=1e-15)
    # the 1/rev flap-up moment over the tail pitches the hub nose down (My < 0 about starboard)
    assert h.steady[4] == pytest.approx(N / 2 * (-0.002), rel=1e-12) and h.steady[4] < 0


def test_blade_loads_to_hub_frame():
    F, Mo = blade_loads_to_hub([1.0, 0.0, 0.0], [0.0, 0.0, 0.0], math.pi / 2)
    assert F == pytest.approx([0.0, 1.0, 0.0], abs=1e-15)         # radial at ψ = 90° is starboard
    F, Mo = blade_loads_to_hub([0.0, 1.0, 0.0], [0.0, 0.0, 0.0], 0.0)
    assert F == pytest.approx([0.0, 1.0, 0.0], abs=1e-15)         # lead at ψ = 0 is starboard
    F, Mo = blade_loads_to_hub([0.0, 0.0, 2.0], [0.0, 0.0, 0.0], 0.3, root_offset=0.5)
    assert Mo == pytest.approx([0.5 * 2 * math.sin(0.3), -0.5 * 2 * math.cos(0.3), 0.0])   # r × F
    psi = np.linspace(0, 2 * np.pi, 7)
    F, Mo = blade_loads_to_hub(np.ones((3, 7)), np.zeros(3), psi)
    assert F.shape == (3, 7) and Mo.shape == (3, 7)


def test_casadi_matches_numpy():
    rng = np.random.default_rng(7)
    Fs, Ms, p = ca.SX.sym("F", 3), ca.SX.sym("M", 3), ca.SX.sym("p")
    f = ca.Function("f", [Fs, Ms, p], list(blade_loads_to_hub(Fs, Ms, p, root_offset=0.04)))
    F, Mo, psi = rng.normal(size=3), rng.normal(size=3), 1.1
    Fc, Mc = f(F, Mo, psi)
    Fn, Mn = blade_loads_to_hub(F, Mo, psi, root_offset=0.04)
    assert np.allclose(np.array(Fc).ravel(), Fn, atol=1e-15) and np.allclose(np.array(Mc).ravel(), Mn, atol=1e-15)
    for sym in (ca.SX, ca.MX):
        Cs = sym.sym("C", 6, 2 * 5 + 1)
        h = hub_harmonics(Cs, 4, root_offset=0.04)
        g = ca.Function("g", [Cs], [h.steady, h.cos, h.sin, h.amplitude])
        C = rng.normal(size=(6, 11))
        hn = hub_harmonics(C, 4, root_offset=0.04)
        for a, b in zip(g(C), (hn.steady, hn.cos, hn.sin, hn.amplitude)):
            assert np.allclose(np.array(a).ravel(), b, atol=1e-14)


def test_percentages():
    steady = np.array([0, 0, 0.1, 0, 0, -0.005])
    h = HubHarmonics(4, steady, np.array([0.003, 0, 0, 0.0003, 0, 0]), np.array([0.004, 0, 0.001, 0.0004, 0, 0]))
    pct = hub_4p_percent(h)
    assert list(pct) == list(HUB_COMPONENTS)
    assert pct["Fx"] == pytest.approx(5.0) and pct["Fz"] == pytest.approx(1.0)
    assert pct["Mx"] == pytest.approx(10.0) and pct["My"] == 0.0
    assert hub_np_percent(h, Fz0=0.2, Mz0=0.01)["Fx"] == pytest.approx(2.5)
    assert h.as_dict()["amplitude"]["Fx"] == pytest.approx(0.005)


@pytest.mark.parametrize("kwargs, fragment", [
    (dict(C=np.zeros((6, 9)), N=4), "need harmonics up to N\\+1 = 5"),
    (dict(C=np.zeros((5, 13)), N=4), "expected a \\(6, 2K\\+1\\)"),
    (dict(C=np.zeros((6, 13)), N=1), "N must be an integer >= 2"),
    (dict(C=np.full((6, 13), np.nan), N=4), "finite"),
])
def test_bad_input(kwargs, fragment):
    with pytest.raises(ValueError, match=fragment):
        hub_harmonics(kwargs["C"], kwargs["N"])


def test_percent_needs_thrust_and_torque():
    h = HubHarmonics(4, np.zeros(6), np.zeros(6), np.zeros(6))
    with pytest.raises(ValueError, match="Fz0 must be > 0"):
        hub_4p_percent(h)
    with pytest.raises(ValueError, match="not 4/rev"):
        hub_4p_percent(HubHarmonics(3, np.ones(6), np.zeros(6), np.zeros(6)))
