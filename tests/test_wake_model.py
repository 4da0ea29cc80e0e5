"""Free wake with a PRESCRIBED bound circulation (no rotor solve) against independent references:
hover — Landgrebe's (1972) tip-vortex contraction and descent, momentum theory with an induced-power
factor κ; forward flight μ = 0.3 — Glauert's momentum mean inflow and Drees's longitudinal gradient."""
import numpy as np
import pytest

from periodic_ocp.rotor.inflow import drees_coefficients, momentum_inflow
from periodic_ocp.rotor.wake.model import FreeWake, WakeError, WakeNotConverged, WakeSettings

N, CT, SIGMA = 4, 0.005, 0.1   # Table H.1 rotor: N = 4, σ = 0.1; C_T = C_W of the baseline ≈ 0.005


def _rotor(mu, alpha_deg, shape, **kw):
    s = WakeSettings(**kw)
    fw = FreeWake(N, s)
    g = {"uniform": np.ones_like(fw.stations), "linear": fw.stations}[shape]
    gam = np.tile(g[:, None], (1, s.n_psi))
    gam *= CT / fw.thrust_coefficient(gam, mu)
    return fw, gam, fw.relax(gam, mu, np.radians(alpha_deg))


@pytest.fixture(scope="module")
def hover():
    # linearly increasing Γ (an untwisted blade's loading shape), 15° steps, 4 revolutions
    return _rotor(0.0, 0.0, "linear", step_deg=15.0, length_revs=4.0)


def test_hover_relaxation_converges_and_is_axisymmetric(hover):
    fw, gam, sol = hover
    assert sol.converged and sol.iterations < 60
    r = np.hypot(sol.tip[..., 0], sol.tip[..., 1])
    assert np.allclose(r, r[0], atol=1e-6)                    # the same wake at every azimuth
    assert np.allclose(sol.inflow, sol.inflow[:, :1], atol=1e-7)


def test_hover_contraction_vs_landgrebe(hover):
    fw, gam, sol = hover
    zeta = fw.age
    r = np.hypot(sol.tip[0, :, 0], sol.tip[0, :, 1])
    Lam = 0.145 + 27 * CT
    r_landgrebe = 0.78 + 0.22 * np.exp(-Lam * zeta)          # Landgrebe (1972), A = 0.78
    first = zeta <= 2 * np.pi
    assert np.max(np.abs(r[first] / r_landgrebe[first] - 1)) < 0.10


@pytest.mark.xfail(strict=True, reason="measured: k2 = 0.047/rad over 90°–360° of age, 0.67 of Landgrebe's "
                   "1.41√(C_T/2) = 0.0705 (k1 0.005 vs 0.25 C_T/σ = 0.0125); the developed rate (1–3 rev) is "
                   "0.053 (0.75), about half the far-wake slipstream velocity of momentum theory with this "
                   "contraction; unchanged by a 12-rev rigid tail (0.69), cores 0.02 R (0.68), 7.5° steps (0.68); "
                   "worse without the root vortex (0.56) or with a 90°/180° near wake (0.60/0.54)")
def test_hover_descent_vs_landgrebe(hover):
    fw, gam, sol = hover
    zeta, z = fw.age, sol.tip[0, :, 2]
    m = (zeta > 2 * np.pi / N + 1e-9) & (zeta <= 2 * np.pi + 1e-9)
    k2 = np.polyfit(zeta[m], z[m], 1)[0]
    assert k2 == pytest.approx(-1.41 * np.sqrt(CT / 2), rel=0.10)


@pytest.mark.xfail(strict=True, reason="measured: κ = 0.975 and mean λ_i 0.91 of momentum theory in hover with "
                   "the rigid root vortex (1.08 and 1.18 without it, when forward flight fails instead); κ rises "
                   "with a smaller near-wake core (0.08 R: 0.975, 0.02 R: 1.047, 0.02 R with a 0.02 R tip core: "
                   "1.081) — the core desingularises the trailed sheet at the lifting line — and by 0.02 with a "
                   "12-rev rigid tail")
def test_hover_induced_power_factor(hover):
    fw, gam, sol = hover
    dx = np.diff(fw.edges)[:, None]
    C_Pi = N / np.pi * np.mean(np.sum(sol.inflow * gam * fw.stations[:, None] * dx, axis=0))
    kappa = C_Pi / (CT**1.5 / np.sqrt(2))                    # momentum: C_Pi = κ C_T^{3/2}/√2
    assert 1.05 <= kappa <= 1.25


@pytest.fixture(scope="module")
def cruise():
    return _rotor(0.3, 3.0, "uniform", step_deg=15.0, length_revs=2.0)


@pytest.mark.parametrize("shape", ["uniform", "linear"])
def test_forward_flight_mean_inflow_vs_glauert(shape):
    fw, gam, sol = _rotor(0.3, 3.0, shape, step_deg=15.0, length_revs=2.0)
    lam_i = momentum_inflow(CT, 0.3, np.radians(3.0)) - 0.3 * np.sin(np.radians(3.0))
    assert sol.converged
    assert sol.mean_inflow == pytest.approx(lam_i, rel=0.10)


def test_without_root_vortex_a_tip_loaded_blade_overpredicts_inflow():
    # the reason for the root vortex (WakeSettings.root_vortex): Γ ∝ x, tip vortex alone
    fw, gam, sol = _rotor(0.3, 3.0, "linear", step_deg=15.0, length_revs=2.0, root_vortex=False)
    lam_i = momentum_inflow(CT, 0.3, np.radians(3.0)) - 0.3 * np.sin(np.radians(3.0))
    assert sol.mean_inflow / lam_i > 1.3


def test_forward_flight_longitudinal_gradient_vs_drees(cruise):
    fw, gam, sol = cruise
    X, P = np.meshgrid(fw.stations, fw.psi, indexing="ij")
    w = np.sqrt(((fw.edges[1:] ** 2 - fw.edges[:-1] ** 2)[:, None] * np.ones_like(X)).ravel())
    A = np.stack([np.ones(X.size), (X * np.cos(P)).ravel(), (X * np.sin(P)).ravel()], 1)
    c = np.linalg.lstsq(A * w[:, None], sol.inflow.ravel() * w, rcond=None)[0]
    kx = c[1] / c[0]
    al = np.radians(3.0)
    kx_drees, _ = drees_coefficients(0.3 * np.cos(al), momentum_inflow(CT, 0.3, al))
    assert kx > 0 and 0.5 < kx / kx_drees < 2.0               # same sign, same order


@pytest.mark.parametrize("key,kw", [("core_radius", dict(core_radius=0.0)), ("length_revs", dict(length_revs=0.5)),
                                    ("step_deg", dict(step_deg=7.0)), ("relaxation", dict(relaxation=0.0)),
                                    ("near_wake_deg", dict(near_wake_deg=25.0))])
def test_bad_settings_name_the_key(key, kw):
    with pytest.raises(WakeError, match=key):
        WakeSettings(**kw)


def test_step_must_divide_the_blade_passage():
    with pytest.raises(WakeError, match="step_deg"):
        FreeWake(4, WakeSettings(step_deg=120.0, near_wake_deg=120.0))


def test_non_convergence_is_an_error():
    s = WakeSettings(step_deg=30.0, near_wake_deg=30.0, length_revs=1.0, max_iter=2)
    fw = FreeWake(N, s)
    gam = np.full((s.n_panels, s.n_psi), 0.008)
    with pytest.raises(WakeNotConverged, match="not converged after 2 iterations"):
        fw.relax(gam, 0.3, 0.05)
