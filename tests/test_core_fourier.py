"""Fourier projection on the collocation grid: exactness against closed-form coefficients."""
import numpy as np
import pytest

from periodic_ocp.core import CollocationGrid, FourierProjection, harmonics_from_samples
from periodic_ocp.core.fourier import amplitude, coefficient_labels, harmonic_basis

TWO_PI = 2 * np.pi


def t2_coefficients(harmonics):
    """Closed form for f(t) = t² on [0, 2π): a0 = 4π²/3, a_n = 4/n², b_n = −4π/n."""
    out = []
    for n in harmonics:
        out.extend([4 * np.pi**2 / 3] if n == 0 else [4 / n**2, -4 * np.pi / n])
    return np.array(out)


@pytest.mark.parametrize("scheme", ["legendre", "radau"])
@pytest.mark.parametrize("degree", [3, 4])
def test_node_projection_exact_for_polynomial_signal(scheme, degree):
    # t² is a polynomial of degree 2 <= d-1 on every element, so its interpolant is exact
    g = CollocationGrid(7, degree, scheme)
    H = [0, 1, 2, 5, 9]
    c = FourierProjection(g, H).of_nodes(g.t_nodes**2)[0]
    np.testing.assert_allclose(c, t2_coefficients(H), rtol=0, atol=1e-11)


@pytest.mark.parametrize("scheme", ["legendre", "radau"])
def test_state_projection_exact_for_degree_d_polynomial(scheme):
    # t³ is degree 3 = d: represented exactly by the state polynomial (start value + d nodes)
    g = CollocationGrid(5, 3, scheme)
    H = [0, 1, 3]
    # ∫ t³ cos(nt), ∫ t³ sin(nt) on [0, 2π] in closed form
    def exact(n):
        if n == 0:
            return [(TWO_PI**4 / 4) / TWO_PI]
        a = (3 * TWO_PI**2 / n**2) / np.pi          # ∫t³cos = 3(2π)²/n² + 0
        b = (-(TWO_PI**3) / n + 6 * TWO_PI / n**3) / np.pi
        return [a, b]
    ref = np.concatenate([exact(n) for n in H])
    c = FourierProjection(g, H).of_state(g.t_start[None] ** 3, g.t_nodes[None] ** 3)[0]
    np.testing.assert_allclose(c, ref, rtol=0, atol=1e-9)


def test_trig_signal_converges_at_high_order():
    H = [0, 1, 2, 3, 4]
    f = lambda t: 0.3 + np.cos(3 * t) + 0.5 * np.sin(2 * t) - 0.2 * np.cos(4 * t + 0.4)
    ref = np.array([0.3, 0, 0, 0, 0.5, 1.0, 0, -0.2 * np.cos(0.4), 0.2 * np.sin(0.4)])
    errs = []
    for N in (10, 20, 40):
        g = CollocationGrid(N, 4, "legendre")
        errs.append(np.max(np.abs(FourierProjection(g, H).of_nodes(f(g.t_nodes))[0] - ref)))
    assert errs[-1] < 1e-9
    # interpolation of degree d-1 = 3: error O(h^4) at least
    assert errs[0] / errs[1] > 12 and errs[1] / errs[2] > 12


def test_quadrature_variant_matches_exact_for_smooth_signal():
    g = CollocationGrid(30, 3, "legendre")
    y = np.exp(np.sin(g.t_nodes))
    a = FourierProjection(g, [0, 1, 2, 3], exact=True).of_nodes(y)
    b = FourierProjection(g, [0, 1, 2, 3], exact=False).of_nodes(y)
    # reference by FFT of uniform samples (spectrally accurate)
    ts = TWO_PI * np.arange(256) / 256
    ref = harmonics_from_samples(np.exp(np.sin(ts)), [0, 1, 2, 3])
    np.testing.assert_allclose(b[0], ref, atol=1e-9)
    np.testing.assert_allclose(a[0], ref, atol=1e-6)


def test_period_other_than_two_pi():
    T = np.pi  # Ω = 2 rad/s: harmonic n is 2n rad/s
    g = CollocationGrid(40, 4, "legendre", period=T)
    y = 0.7 * np.sin(2 * g.t_nodes) - 0.1 * np.cos(6 * g.t_nodes)
    c = FourierProjection(g, [1, 3]).of_nodes(y)[0]
    np.testing.assert_allclose(c, [0, 0.7, -0.1, 0], atol=1e-10)


def test_fft_reference_and_basis_round_trip():
    H = [0, 1, 4]
    coef = np.array([0.5, 1.0, -2.0, 0.25, 0.75])
    t = TWO_PI * np.arange(64) / 64
    y = harmonic_basis(H, t) @ coef
    np.testing.assert_allclose(harmonics_from_samples(y, H), coef, atol=1e-13)
    assert coefficient_labels(H) == [(0, "c"), (1, "c"), (1, "s"), (4, "c"), (4, "s")]
    assert amplitude(coef, H, 1) == pytest.approx(np.sqrt(5.0))


def test_bad_harmonics_refused():
    with pytest.raises(ValueError, match="harmonics"):
        FourierProjection(CollocationGrid(4, 2), [1, 1])
    with pytest.raises(ValueError, match="harmonics"):
        harmonic_basis([-1], [0.0])
