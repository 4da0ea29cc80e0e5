"""Anderson mixing (rotor/wake/anderson.py) against fixed points known in closed form, and the
Anderson-accelerated wake relaxation (coupling.relax_anderson) against the plain relaxation's fixed
point (a second method for the same wake)."""
import numpy as np
import pytest

from periodic_ocp.rotor.wake.anderson import AndersonMixer
from periodic_ocp.rotor.wake.coupling import relax_anderson
from periodic_ocp.rotor.wake.model import FreeWake, WakeSettings

DOTTIE = 0.7390851332151607      # the real root of cos x = x


def _iterate(G, x, mixer, tol, n=200):
    for k in range(1, n + 1):
        g = G(x)
        if np.max(np.abs(g - x)) < tol:
            return x, k
        x = mixer.step(x, g)
    return x, n


def test_cosine_map_reaches_the_dottie_number_faster_than_the_plain_iteration():
    x0 = np.zeros(3)
    xa, ka = _iterate(np.cos, x0, AndersonMixer(depth=3), 1e-13)
    xp, kp = _iterate(np.cos, x0, AndersonMixer(depth=0), 1e-13)    # depth 0: x <- G(x)
    assert np.allclose(xa, DOTTIE, atol=1e-12) and np.allclose(xp, DOTTIE, atol=1e-12)
    assert ka < 15 < 60 < kp     # contraction |sin x*| = 0.67: the plain iteration needs ~75 steps


def test_rotating_linear_map_converges_in_at_most_n_plus_one_steps():
    # G(x) = A x + b, A = 0.98 x (rotations by 120°, the slowest block undamped).
    # Full-depth Anderson II is GMRES on (I - A) x = b (Walker & Ni 2011): exact after <= n + 1 maps.
    c, s = np.cos(2 * np.pi / 3), np.sin(2 * np.pi / 3)
    R = np.array([[c, -s], [s, c]])
    A = 0.98 * np.kron(np.eye(3), R) @ np.diag([1.0, 1.0, 0.9, 0.9, 0.5, 0.5])
    b = np.arange(1.0, 7.0)
    exact = np.linalg.solve(np.eye(6) - A, b)
    x, k = _iterate(lambda x: A @ x + b, np.zeros(6), AndersonMixer(depth=6), 1e-9)
    assert np.allclose(x, exact, atol=1e-8) and k <= 6 + 2
    _, kp = _iterate(lambda x: A @ x + b, np.zeros(6), AndersonMixer(depth=0), 1e-9)
    assert kp > 100              # the plain x <- G(x): spectral radius 0.98, ~1000 maps to 1e-9


def test_bad_mixer_input_names_its_key():
    with pytest.raises(ValueError, match="beta"):
        AndersonMixer(beta=0.0)
    with pytest.raises(ValueError, match="depth"):
        AndersonMixer(depth=-1)


def test_accelerated_wake_relaxation_reaches_the_plain_fixed_point():
    s = WakeSettings(step_deg=15.0, length_revs=1.0, tol_geometry=1e-7, tol_inflow=1e-7, max_iter=600)
    fw = FreeWake(4, s)
    g = np.tile(fw.stations[:, None], (1, s.n_psi)) * (1 + 0.2 * np.sin(fw.psi))[None, :]
    g *= 0.006 / fw.thrust_coefficient(g, 0.15)
    plain = fw.relax(g, 0.15, 0.03)
    acc = relax_anderson(fw, g, 0.15, 0.03, None, depth=5, steps=3)
    assert plain.converged and acc.converged
    scale = np.abs(plain.inflow).mean()
    assert np.abs(acc.inflow - plain.inflow).max() < 1e-4 * scale
    np.testing.assert_allclose(acc.chains, plain.chains, atol=1e-5)
