"""The flap rotor (rotor.flap_rotor) against independent references, on a small model.

* flaps with zero lift slope (aero_scale = 0) and zero mass reproduce the flapless CoupledRotor;
* a flap held at a constant deflection δ changes the trimmed collective by the rigid-blade estimate
  Δθ0 = −(C_lδ/a) δ ∫_flaps (x² + μ²/2) dx / ∫_aero span (x² + μ²/2) dx (equal mean thrust of a
  rigid blade in forward flight, U_T = x + μ sin ψ; torsion made stiff and compressibility off so
  that the flap acts as pure lift, as in the estimate);
* in hover the unsteady flap's lag states follow the indicial model's frequency response;
* bad flap data fail with one message naming the key.
"""
import math

import numpy as np
import pytest

from periodic_ocp.config import load_problem, problem_from_dict
from periodic_ocp.core import CollocationGrid
from periodic_ocp.rotor.coupled import CoupledRotor
from periodic_ocp.rotor.flap_aero import quasi_steady
from periodic_ocp.rotor.flap_rotor import FlapRotor
from periodic_ocp.rotor.flaps import Flap, FlapError, FlapSection
from periodic_ocp.rotor.rotor_config import section_aero
from periodic_ocp.studies.rotor import read_rotor_model

from flap_helpers import ConstantDeflection

MU = 0.3


def _cfg(stiff_torsion=False):
    pr = load_problem("problems/flap_baseline.toml")
    d = pr.to_dict()
    if stiff_torsion:
        d["blade"]["GJ"] = 100 * d["blade"]["GJ"]
    d["model"]["mode_set"] = "2F/1L/1T"
    return read_rotor_model(problem_from_dict(d, "test"))


def _args(cfg, **kw):
    m = cfg["model"]
    return dict(mode_set=m["mode_set"], grid=CollocationGrid(12, 3, "legendre"), nonlinear=m["nonlinear"],
                n_gauss=m["n_gauss"], options=cfg["solver"], **kw)


@pytest.fixture(scope="module")
def cfg():
    return _cfg()


def test_massless_liftless_flaps_are_the_flapless_rotor(cfg):
    sec = FlapSection(aero_scale=0.0, mass_ratio=0.0)
    flaps = [Flap("in", 0.65, sec), Flap("out", 0.83, sec)]
    fr = FlapRotor(cfg["blade"].fem, [], cfg["rotor"], cfg["aero"], cfg["model"]["inflow"], MU, flaps=flaps,
                   **_args(cfg))
    plain = CoupledRotor(cfg["blade"].fem, [], cfg["rotor"], cfg["aero"], cfg["model"]["inflow"], MU, **_args(cfg))
    ref = plain.solve_trim()
    u = np.zeros(16)
    u[4] = math.radians(3.0)   # a moving flap without air loads or mass changes nothing either
    got = fr.evaluate(u).rotor
    assert np.allclose(got.hub_np, ref.hub_np, rtol=1e-6, atol=1e-6 * np.abs(ref.hub_np).max())
    assert np.allclose(got.hub_steady, ref.hub_steady, rtol=1e-7, atol=1e-9)
    assert np.allclose(got.solution.params["trim"], ref.solution.params["trim"], atol=1e-8)


def test_constant_flap_changes_collective_as_rigid_blade_estimate():
    cfg = _cfg(stiff_torsion=True)
    aero = section_aero(cfg["rotor"], root_cutout=cfg["aero"].root_cutout, compressibility=False)
    sec = FlapSection(mass_ratio=0.0)
    flaps = [Flap("in", 0.65, sec), Flap("out", 0.83, sec)]
    fr = FlapRotor(cfg["blade"].fem, [], cfg["rotor"], aero, cfg["model"]["inflow"], MU, flaps=flaps,
                   actuator=ConstantDeflection(), **_args(cfg))
    d0 = math.radians(2.0)
    base = fr.baseline().rotor
    got = fr.evaluate([d0, d0]).rotor
    dth = got.solution.params["trim"][0] - base.solution.params["trim"][0]
    g = lambda a, b: (b**3 - a**3) / 3 + MU**2 / 2 * (b - a)  # noqa: E731  ∫(x² + μ²/2) dx
    flap_w = sum(g(f.inner, f.outer) for f in flaps)
    est = -quasi_steady(0.2).cl[0] / aero.lift_slope * d0 * flap_w / g(aero.root_cutout, 1.0)
    assert dth == pytest.approx(est, rel=0.05)


@pytest.mark.parametrize("flaps, key", [
    ([Flap("a", 0.99)], "flaps.a.station"),
    ([Flap("a", 0.65), Flap("b", 0.68)], "flaps.b.station"),
])
def test_bad_flaps_name_the_key(cfg, flaps, key):
    with pytest.raises(FlapError, match=key.replace(".", r"\.")):
        FlapRotor(cfg["blade"].fem, [], cfg["rotor"], cfg["aero"], cfg["model"]["inflow"], MU, flaps=flaps,
                  **_args(cfg))


def test_bad_flap_chord_names_the_key():
    with pytest.raises(FlapError, match="chord_ratio"):
        FlapSection(chord_ratio=1.0)


def test_unsteady_flap_states_in_hover_follow_jones_response(cfg):
    """In hover U is constant around the azimuth, so the flap's lag states must be the steady
    sinusoidal response of the indicial model: w_c = C_J(k) w_qs at k = n b/U (flap_aero), here for a
    4/rev flap input — checks their wiring into the rotor (time scale U/b, input w_qs)."""
    from periodic_ocp.rotor.flap_aero import IndicialLag

    sec = FlapSection(unsteady=True)
    fr = FlapRotor(cfg["blade"].fem, [], cfg["rotor"], cfg["aero"], cfg["model"]["inflow"], 0.0,
                   flaps=[Flap("out", 0.83, sec)], **_args(cfg))
    u = np.zeros(8)
    u[4] = math.radians(2.0)   # 4/rev cosine
    sol = fr.evaluate(u).rotor.solution
    nm = fr.basis.n_modes
    psi = 2 * np.pi * np.arange(256) / 256
    X = sol.x(psi)[2 * nm:2 * nm + 2]
    b = 0.5 * cfg["aero"].chord
    k = 4 * b / 0.83                          # U ≈ x at the flap centre in hover
    q = quasi_steady(0.2)
    lag = IndicialLag()
    # phasor of w_qs = w0 δ + w1 (b/U) δ', δ = δ4c cos 4ψ
    wqs = u[4] * (q.w[0] + 1j * k * q.w[1])
    wc_expected = lag.frequency_response(k) * wqs
    states = X[0] + X[1]
    ph = 2 * np.mean(states * np.exp(-4j * psi))
    got = ph + (1 - lag.A1 - lag.A2) * wqs
    assert abs(got - wc_expected) < 0.01 * abs(wc_expected)
