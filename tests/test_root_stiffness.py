"""Root-element stiffness studies (seed Ch. 4–5): problem files, the sweep points of
scripts/ch4_sensitivity.py and scripts/ch5_root_stiffness.py, and their conventions."""
from pathlib import Path

import numpy as np
import pytest

from periodic_ocp.rotor.coupled import CoupledRotor
from periodic_ocp.rotor.devices import Modulation, RootElementStiffness
from periodic_ocp.rotor.modal_basis import modal_basis
from periodic_ocp.studies.root_stiffness import (FAMILY_DEVICE, fixed_input_rotor, load_config,
                                                 optimal_control_rotor, sensitivity_point,
                                                 single_harmonic_inputs)
from periodic_ocp.studies.semi_active import make_rotor, rotor_args, run_case

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
CH4 = str(PROBLEMS / "ch4_sensitivity.toml")
CH5 = str(PROBLEMS / "ch5_root_stiffness.toml")
COARSE = 12          # collocation elements for the tests (Fz4p within 0.1 % of 24 elements)


def test_problem_files_parse_with_the_three_root_element_devices():
    for path in (CH4, CH5):
        cfg = load_config(path, COARSE)
        devs = {d.name: d for d in cfg["devices"]}
        assert set(devs) == set(FAMILY_DEVICE.values())
        assert [(devs[n].property, devs[n].element) for n in ("flap_root", "lag_root", "torsion_root")] == \
            [("EIy", 0), ("EIz", 0), ("GJ", 0)]
        assert all(isinstance(d, RootElementStiffness) for d in devs.values())
        assert cfg["mu"] == pytest.approx(0.30) and cfg["model"]["mode_set"] == "2F/2L/2T"
        assert cfg["grid"].n_elements == COARSE
    ch4 = load_config(CH4)
    assert all(c.method == "fixed" for c in ch4["cases"]) and len(ch4["cases"]) == 9
    ch5 = load_config(CH5)
    assert {c.method for c in ch5["cases"]} == {"ocp", "tmatrix_scaled", "ga"}
    assert ch5["limits"]["stiffness_floor"] == 0.5 and ch5["limits"]["stiffness_cap"] == 0.5


def test_root_element_unit_matrix_is_the_element_stiffness_and_scales_with_the_blade():
    cfg = load_config(CH5, COARSE)
    fem = cfg["blade"].fem
    dev = next(d for d in cfg["devices"] if d.name == "lag_root")
    U = dev.unit_matrix(fem)
    # doubling EIz of the root element adds exactly U to the assembled elastic stiffness (Eq. 2.13)
    from periodic_ocp.rotor.fem import assemble
    fractions = np.ones(fem.props.n_elements)
    fractions[0] = 2.0
    K2 = assemble(fem.props.with_fractions(EIz=fractions)).K_elastic
    assert np.abs(U).max() > 0.0
    np.testing.assert_allclose(K2 - fem.K_elastic, U, atol=1e-12 * np.abs(U).max())
    # the baseline-stiffness sweeps scale the device with the blade (ΔEI stays a fraction of it)
    lag08 = load_config(CH5, COARSE, family="lag", factor=0.8)
    np.testing.assert_allclose(dev.unit_matrix(lag08["blade"].fem), 0.8 * U, rtol=1e-12, atol=1e-15)
    f1 = modal_basis(fem, cfg["devices"], "2F/2L/2T", root_cutout=0.04)
    f2 = modal_basis(lag08["blade"].fem, cfg["devices"], "2F/2L/2T", root_cutout=0.04)
    lag, flap = f1.modes.indices("lag")[0], f1.modes.indices("flap")[0]
    assert f2.frequencies[f2.modes.indices("lag")[0]] < f1.frequencies[lag]
    assert f2.frequencies[f2.modes.indices("flap")[0]] == pytest.approx(f1.frequencies[flap], rel=1e-9)


@pytest.fixture(scope="module")
def rotor():
    return fixed_input_rotor(CH4, COARSE, None)


@pytest.mark.parametrize("family,n,amp,phase", [("flap", 2, 15.0, 240.0), ("lag", 3, 5.0, 135.0),
                                                ("torsion", 5, 15.0, -30.0), ("flap", 1, 7.0, 400.0)])
def test_sweep_inputs_follow_eq_2_12(rotor, family, n, amp, phase):
    """The scripts' inputs give m(ψ) = ΔEI sin(nψ + φ), computed independently by the device model's
    Modulation (Eq. 2.12), on that device and harmonic only."""
    dev = FAMILY_DEVICE[family]
    inputs = single_harmonic_inputs(rotor, dev, n, amp, phase)
    psi = np.linspace(0.0, 2 * np.pi, 361)
    ref = Modulation((n,), (amp / 100.0,), (np.radians(phase),))(psi)
    for c in rotor.cr.controls:
        m = c.evaluate(inputs[c.name], psi, 2 * np.pi)
        np.testing.assert_allclose(m, ref if c.name == dev else 0.0, atol=1e-14)


def test_zero_variation_reproduces_the_device_free_rotor(rotor):
    """Amplitude 0 through the sweep path gives the hub loads of a rotor built without any device or
    control (a different NLP): Jz = 100 on that rotor's scale."""
    res = rotor.evaluate(single_harmonic_inputs(rotor, "flap_root", 2, 0.0, 123.0))
    cfg = load_config(CH4, COARSE)
    args = dict(rotor_args(cfg), devices=[])
    plain = CoupledRotor(**args).solve_trim()
    amp0 = plain.hub_np_amplitude()
    np.testing.assert_allclose(res.hub_np_amplitude(), amp0, rtol=1e-6)
    jz = (100.0 / 6.0) * np.sum(res.hub_np_amplitude() ** 2 / amp0**2)
    assert jz == pytest.approx(100.0, rel=1e-6)
    assert rotor.Jz(res) == pytest.approx(100.0, rel=1e-6)


def test_sweep_point_agrees_with_the_problem_file_runner(rotor):
    """The Ch. 4 sweep point (all 15 device harmonics as fixed inputs) and the runner's ``fixed``
    case of problems/ch4_sensitivity.toml (only 2/rev flap) are the same response."""
    cfg = load_config(CH4, COARSE)
    case = next(c for c in cfg["cases"] if c.name == "flap2_240")
    sa = make_rotor(cfg, case)
    r = run_case(sa, case, lambda m: None)
    pt = sensitivity_point(dict(problem=CH4, n_elements=COARSE, mu=0.30, family="flap", harmonic=2,
                                amplitude=15.0, phase=240.0))
    for i, k in enumerate(("Fx", "Fy", "Fz", "Mx", "My", "Mz")):
        assert pt[k] == pytest.approx(100 * r.result.hub_np_amplitude()[i] / sa.baseline_amp[i], rel=1e-6)
    assert pt["Jz"] == pytest.approx(r.Jz, rel=1e-6)
    # the seed's headline Ch. 4 trend (§4.1.1, Table 4.2): 15 % 2/rev flap at 240° removes most of Fz4p
    assert pt["Fz"] < 50.0


def test_ch5_tiny_case_runs_and_the_ocp_is_not_worse_than_the_tmatrix():
    cfg = load_config(CH5, COARSE)
    cases = {c.name: c for c in cfg["cases"]}
    sa = make_rotor(cfg, cases["f3_ocp"])
    oc = run_case(sa, cases["f3_ocp"], lambda m: None)
    tm = run_case(sa, cases["f3_tmatrix"], lambda m: None)
    assert oc.Jz <= tm.Jz * (1 + 1e-6)
    # Jz is the declared objective's value: the OCP's own objective, rescaled, is the same number
    # computed by another path (the lifted Fourier variables of the NLP vs the re-evaluated response)
    assert oc.info["objective"] == pytest.approx(oc.J, rel=1e-6)
    assert sa.peak_violation(oc.inputs) <= 1e-9          # EI(ψ) within ±50 % on a dense grid
    assert oc.info["status"] == "Solve_Succeeded"


def test_referenced_rotor_is_on_the_nominal_scale():
    """Figs. 5.6–5.9 report Jz on the nominal rotor's scale: at the nominal configuration the
    re-referenced rotor's baseline is Jz = 100 (two different NLPs), off nominal it is not."""
    nominal = optimal_control_rotor(CH5, COARSE, {"flap_root": [3]}, 0.0)
    assert nominal.Jz(nominal.baseline()) == pytest.approx(100.0, rel=1e-6)
    soft = optimal_control_rotor(CH5, COARSE, {"flap_root": [3]}, 0.0, family="lag", factor=0.8)
    amp_soft = soft.baseline().hub_np_amplitude()
    ref = nominal.baseline().hub_np_amplitude()
    assert soft.Jz(soft.baseline()) == pytest.approx((100 / 6) * np.sum(amp_soft**2 / ref**2), rel=1e-9)
    assert abs(soft.Jz(soft.baseline()) - 100.0) > 1.0
