"""Free wake with a PRESCRIBED bound circulation (no rotor solve) against independent references:
hover — Landgrebe's (1972) tip-vortex contraction and descent, momentum theory with an induced-power
factor κ; forward flight μ = 0.3 — Glauert's momentum mean inflow and Drees's longitudinal gradient."""
import numpy as np
import pytest

from periodic_ocp.rotor.inflow import drees_coefficients, momentum_inflow
from periodic_ocp.rotor.wake.hover_references import cylinder_descent, landgrebe_tip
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


@pytest.mark.xfail(strict=True, reason="k2 = 0.047/rad over 90°–360° of age, 0.67 of Landgrebe's 1.41√(C_T/2) = 0.0705 "
                   "(k1 0.005 vs 0.25 C_T/σ = 0.0125), out of reach for an inviscid wake with this Γ: a vortex on a "
                   "vortex cylinder descends at k = √(NΓ F/2π) with F ≤ 1/2 (rotor.wake.hover_references), so k ≤ "
                   "√(NΓ/4π) = 0.87 of Landgrebe's for Γ ∝ x (0.72 uniform); Landgrebe's own geometry induces 0.5 of its "
                   "k2 at its tip vortex (0.49, test below); no inboard-sheet model reaches it (4/8 inboard trailers rigid "
                   "0.59/0.59, free 0.65/0.61, free root vortex 0.70, the prescribed hover sheet 0.59: scripts/wake_hover_checks.py; "
                   "the coupled Ch. 8 hover with the sheet reaches 0.98: tests/test_hover_sheet.py)")
def test_hover_descent_vs_landgrebe(hover):
    fw, gam, sol = hover
    zeta, z = fw.age, sol.tip[0, :, 2]
    m = (zeta > 2 * np.pi / N + 1e-9) & (zeta <= 2 * np.pi + 1e-9)
    k2 = np.polyfit(zeta[m], z[m], 1)[0]
    assert k2 == pytest.approx(-1.41 * np.sqrt(CT / 2), rel=0.10)


def test_landgrebe_geometry_is_not_self_induced_with_this_circulation(hover):
    # Landgrebe's tip vortex (root vortex contracted with it, descending at λ_h), the same Γ and near
    # wake: Biot–Savart gives its markers (90°–360°) about half its k2.  The induced velocity scales as
    # 1/pitch, so the self-consistent rate is k2_L √(w/k2_L) — the free wake's k2 (0.67 k2_L) to 10 %
    fw, gam, sol = hover
    zeta = fw.age
    r_l, z_l = landgrebe_tip(zeta, CT, SIGMA, N)
    ph = fw.psi[:, None] - zeta[None, :]
    chains = np.array([np.stack([x * r_l * np.cos(ph), x * r_l * np.sin(ph), np.broadcast_to(z, ph.shape)], -1)
                       for x, z in ((sol.x_v[0], z_l), (sol.x_root[0], -np.sqrt(CT / 2) * zeta))])
    Vm, lam = fw.prescribed_velocities(gam, chains)
    k2_L = 1.41 * np.sqrt(CT / 2)
    m = (zeta > 2 * np.pi / N + 1e-9) & (zeta <= 2 * np.pi + 1e-9)
    ratio = np.mean(-Vm[0, 0, m, 2]) / k2_L
    assert ratio < 0.6
    k2_free = -np.polyfit(zeta[m], sol.tip[0, m, 2], 1)[0] / k2_L
    assert np.sqrt(ratio) == pytest.approx(k2_free, rel=0.10)


def test_hover_developed_descent_vs_vortex_cylinder():
    # revolutions 3–5 of an 8-revolution wake: the descent against a vortex cylinder of the local
    # radius and the wake's extent above and below (the free end rolls up, which the cylinder lacks:
    # tolerance 6 %, measured +4.1 %)
    fw, gam, sol = _rotor(0.0, 0.0, "linear", step_deg=15.0, length_revs=8.0)
    zeta, tip, n = fw.age, sol.tip[0], fw.s.n_psi
    z, r = tip[:, 2], np.hypot(tip[:, 0], tip[:, 1])
    k = -(z[5 * n] - z[3 * n]) / (zeta[5 * n] - zeta[3 * n])
    kc = cylinder_descent(N * sol.gamma_v[0], -z[4 * n], z[4 * n] - z[fw.s.n_free], r[3 * n:5 * n + 1].mean())
    assert k == pytest.approx(kc, rel=0.06)


@pytest.mark.xfail(strict=True, reason="κ = 0.975 (mean λ_i 0.91 of momentum theory) against BEMT's 1.059 for this Γ "
                   "without tip loss (rotor.wake.hover_references.bemt_kappa): the 4-rev wake's truncation (8 rev 0.992, "
                   "12-rev rigid tail 0.998) and the 0.08 R near-wake core, which removes the tip loss (0.02 R: 1.047, "
                   "1.069 with the tail) but which the μ = 0.3 Glauert check needs (0.02 R: +37 % uniform, +30 % Γ ∝ x; "
                   "0.04 R: +22/+11 %) — both loadings carry Γ ≠ 0 to the tip, 0.005 R from the tip station; the prescribed "
                   "hover sheet (rotor.wake.hover_sheet, Landgrebe descent) gives 1.025, within 5 % of BEMT but < 1.05")
def test_hover_induced_power_factor(hover):
    fw, gam, sol = hover
    dx = np.diff(fw.edges)[:, None]
    C_Pi = N / np.pi * np.mean(np.sum(sol.inflow * gam * fw.stations[:, None] * dx, axis=0))
    kappa = C_Pi / (CT**1.5 / np.sqrt(2))                    # momentum: C_Pi = κ C_T^{3/2}/√2
    assert 1.05 <= kappa <= 1.25


def test_inboard_trailers_relax():
    # four rigid inboard trailers of −Γ_v/4 each instead of the root vortex: a converged wake, its
    # trailers released in order between the root cut-out and the root vortex's band edges
    fw, gam, sol = _rotor(0.0, 0.0, "linear", step_deg=15.0, length_revs=2.0, inboard_trailers=4)
    assert sol.converged and sol.chains.shape[0] == 5
    x = sol.chains[1:, 0, 0, 0]
    assert np.all(np.diff(x) > 0) and fw.edges[0] <= x[0] and x[-1] < fw.edges[-1]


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
                                    ("near_wake_deg", dict(near_wake_deg=25.0)),
                                    ("inboard_trailers", dict(inboard_trailers=0))])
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
