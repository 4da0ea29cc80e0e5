"""Newton shooting on an implicit residual: against the exact monodromy orbit of the isolator."""
import casadi as ca
import numpy as np
import pytest

from periodic_ocp.core.fourier import harmonics_from_samples
from periodic_ocp.core.shooting import explicit_rhs, periodic_orbit
from periodic_ocp.isolator import TABLE_9_1, casadi_model, harmonic_input, periodic_steady_state


@pytest.mark.parametrize("device", ["stiffness", "damper"])
def test_shooting_matches_monodromy_orbit(device):
    p = TABLE_9_1.with_device(device)
    res, out = casadi_model(p)
    u = harmonic_input(0.6, -0.7, p.omega)
    orb = periodic_orbit(res, p.period, [0.0, 0.0], u_of_t=lambda t: [u(t)], n_samples=256)
    ref = periodic_steady_state(p, u, n_samples=256)
    np.testing.assert_allclose(orb.x[0], ref.x, atol=1e-8)
    Fs = np.array([float(out(t, x, xd, [u(t)], [])[0]) for t, x, xd in zip(orb.t, orb.x.T, orb.xdot.T)])
    np.testing.assert_allclose(harmonics_from_samples(Fs, [1, 3]), harmonics_from_samples(ref.Fs, [1, 3]), atol=1e-8)
    # Floquet multipliers of the shooting monodromy matrix = those of the exact one
    np.testing.assert_allclose(np.sort(np.abs(orb.floquet_multipliers)),
                               np.sort(np.abs(ref.floquet_multipliers)), rtol=1e-5)


def test_non_affine_residual_refused():
    t, x, xd = ca.SX.sym("t"), ca.SX.sym("x", 1), ca.SX.sym("xd", 1)
    r = ca.Function("r", [t, x, xd, ca.SX.sym("u", 0), ca.SX.sym("p", 0)], [xd**2 + x])
    with pytest.raises(ValueError, match="affine"):
        explicit_rhs(r, lambda t: [], [])
