"""The flap rotor with the free wake (issue 11, rotor.flap_wake).

The flap's lift enters the wake's bound circulation: for a steady deflection δ0 of one quasi-steady
flap (blade undeformed, no inflow, compressibility off, so U = x + μ sin ψ), Kutta–Joukowski gives
Γ_f = ½ U c C_lδ δ0 with Theodorsen's closed-form slope C_lδ = 2 T10 = 2(√(1 − e²) + arccos e),
e = 1 − 2 c_f/c (NACA Rep. 496) — written out here, not taken from rotor.flap_aero; the wake panels
see its exact panel average ∫ ½ (x + μ sin ψ) c C_lδ δ0 dx / Δx over their overlap with the flap,
and nothing else changes (the other flap at δ = 0, the blade sections, the panels off the flap).
"""
import math
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from periodic_ocp.config import load_problem, problem_from_dict
from periodic_ocp.core import CollocationGrid
from periodic_ocp.rotor.flap_rotor import FlapRotor
from periodic_ocp.rotor.flaps import Flap, FlapSection
from periodic_ocp.rotor.wake.coupling import _panel_circulation, free_wake_inflow
from periodic_ocp.rotor.wake.model import FreeWake, WakeSettings
from periodic_ocp.studies.rotor import read_rotor_model

from flap_helpers import ConstantDeflection, problem_variant

MU = 0.3


@pytest.fixture(scope="module")
def rotor():
    d = load_problem("problems/flap_baseline.toml").to_dict()
    d["model"]["mode_set"] = "2F/1L/1T"
    cfg = read_rotor_model(problem_from_dict(d, "test"))
    aero = replace(cfg["aero"], compressibility=False)
    settings = WakeSettings(step_deg=30.0, length_revs=1.0, root_cutout=aero.root_cutout)
    sec = FlapSection(unsteady=False)
    flaps = [Flap("in", 0.65, sec), Flap("out", 0.83, sec)]
    fr = FlapRotor(cfg["blade"].fem, [], cfg["rotor"], aero, free_wake_inflow(settings, 2), MU, flaps=flaps,
                   actuator=ConstantDeflection(), mode_set="2F/1L/1T", grid=CollocationGrid(6, 3))
    return fr, FreeWake(fr.N, settings)


def _solution(fr, delta_in, delta_out):
    """An undeformed blade, θ0 = 8°, α_s = 0, zero induced inflow, the flaps at the given δ."""
    nx = fr.ocp.nx
    p = np.concatenate([[math.radians(8.0), 0, 0, 0, 0, 0], np.zeros(fr.inflow.n_states), [delta_in, delta_out]])
    return SimpleNamespace(x=lambda t: np.zeros((nx, np.size(t))), xdot=lambda t: np.zeros((nx, np.size(t))),
                           u=lambda t: np.zeros((0, np.size(t))), p=p)


def test_steady_flap_deflection_adds_half_U_c_Cl_delta_to_the_wake_circulation(rotor):
    from periodic_ocp.rotor.flap_wake import flap_point_circulation

    fr, fw = rotor
    d0 = math.radians(2.0)
    e = 1.0 - 2.0 * 0.20
    cl_delta = 2.0 * (math.sqrt(1 - e * e) + math.acos(e))      # Theodorsen, NACA Rep. 496
    c = fr.aero.chord
    on, off = _solution(fr, d0, 0.0), _solution(fr, 0.0, 0.0)

    # at the flap's own stations
    g, xs = flap_point_circulation(fr, on, fw.psi)
    n_in = fr.flap_list[0].section.n_gauss
    U = xs + MU * np.sin(fw.psi)[None, :]
    assert np.allclose(g[:n_in], 0.5 * U[:n_in] * c * cl_delta * d0, rtol=1e-9, atol=0)
    assert np.all(g[n_in:] == 0.0)                                # the other flap at δ = 0

    # on the wake panels through the coupling (blade sections + the hook): only the panels that
    # overlap the inboard flap change, by the exact panel average
    dG = _panel_circulation(fr, on, fw) - _panel_circulation(fr, off, fw)
    lo, hi = fr.flap_list[0].inner, fr.flap_list[0].outer
    a, b = np.clip(fw.edges[:-1], lo, hi), np.clip(fw.edges[1:], lo, hi)
    ref = 0.5 * c * cl_delta * d0 * ((b**2 - a**2) / 2 + MU * np.sin(fw.psi)[None, :].T * (b - a)).T
    ref /= np.diff(fw.edges)[:, None]
    assert np.count_nonzero(np.any(ref != 0, axis=1)) >= 1
    assert np.allclose(dG, ref, rtol=1e-9, atol=1e-14)
    assert np.all(dG[np.all(ref == 0, axis=1)] == 0.0)


@pytest.mark.slow
def test_flap_ocp_with_wake_updates_is_the_fixed_input_coupled_solution():
    """The OCP with the wake frozen inside IPOPT and updated between solves reaches the fixed point
    of a second method (its inputs fixed, trim and own wake iterated from the baseline's wake), and
    the T-matrix answer on its own wake does not beat it.  A coarse free wake (30° steps, one
    revolution, 4 inflow harmonics — small for speed, not accuracy), 2F/1L/1T, 12 elements."""
    from periodic_ocp.rotor.flap_actuation import LinearFlapActuator
    from periodic_ocp.rotor.flap_wake import evaluate_own_wake, restore_field, solve_ocp_free_wake

    d = load_problem("problems/flap_baseline.toml").to_dict()
    d["model"]["mode_set"] = "2F/1L/1T"
    cfg = read_rotor_model(problem_from_dict(d, "test"))
    s = WakeSettings(step_deg=30.0, near_wake_deg=30.0, length_revs=1.0, root_cutout=cfg["aero"].root_cutout,
                     relaxation=0.3, tol_geometry=5e-4, max_iter=300)
    inflow = free_wake_inflow(s, 4)
    inflow.coupling = dict(tol=5e-3, max_outer=15)
    flaps = [Flap("in", 0.65, FlapSection()), Flap("out", 0.83, FlapSection())]
    fr = FlapRotor(cfg["blade"].fem, [], cfg["rotor"], cfg["aero"], inflow, MU, flaps=flaps,
                   actuator=LinearFlapActuator((2, 3, 4, 5)), mode_set="2F/1L/1T", grid=CollocationGrid(12, 3),
                   options=cfg["solver"])
    b = fr.baseline()
    assert fr.wake_info["baseline"]["converged"]
    oc = solve_ocp_free_wake(fr)
    fw = oc.info["free_wake"]
    assert fw["converged"] and fw["inflow_change"][-1] < 5e-3 and fw["hub_4p_change"][-1] < 5e-3
    assert oc.Jv < b.Jv
    restore_field(fr, oc)
    v = fr.verify(oc)
    assert v["resolve_rel_diff"] < 1e-3 and v["max_limit_violation_deg"] <= 1e-6
    # second method: the OCP's inputs fixed, trim + own wake coupled from the baseline's frozen wake
    own = evaluate_own_wake(fr, oc.inputs)
    assert own.info["free_wake"]["converged"]
    assert own.Jv == pytest.approx(oc.Jv, rel=0.03, abs=0.005 * b.Jv)
    tm = fr.tmatrix(delta=math.radians(0.5), iterations=2)
    tm_own = evaluate_own_wake(fr, tm.inputs, tm)
    assert fr.J(oc.Z, oc.inputs) <= fr.J(tm_own.Z, tm_own.inputs) * 1.02
    print(f"baseline {fr.wake_info['baseline']['outer_iterations']} outer; OCP Jv/Jv0 {oc.Jv / b.Jv:.4f} "
          f"({fw['outer_iterations']} outer, IPOPT {fw['ipopt_iterations']}); fixed-input coupled "
          f"{own.Jv / b.Jv:.4f}; T-matrix own wake {tm_own.Jv / b.Jv:.4f} ({tm_own.info['free_wake']['outer_iterations']} "
          f"outer), on the baseline wake {tm.Jv / b.Jv:.4f}")


FW_PROBLEM = Path(__file__).resolve().parents[1] / "problems" / "flap_control_fw.toml"


def _fw_variant(tmp_path, old, new):
    return problem_variant(FW_PROBLEM, tmp_path, old, new)


def test_flap_problem_selects_the_free_wake():
    from periodic_ocp.studies.flap import read_problem

    cfg = read_problem(load_problem(FW_PROBLEM))
    inflow = cfg["model"]["inflow"]
    assert inflow.name == "free_wake" and inflow.settings.step_deg == 7.5 and inflow.coupling["tol"] == 5e-3


@pytest.mark.parametrize("old, new, key", [
    ("step_deg = 7.5", "step_deg = 7.0", "inflow.free_wake.step_deg"),          # does not divide 360/N
    ("core_radius = 0.075", "core_radius = 0.0", "inflow.free_wake.core_radius"),  # non-positive core
    ('[cases.tmatrix]', '[actuator]\ndata = "data/actuator_apa.toml"\n[cases.tmatrix]', "actuator: the voltage actuator runs with Drees"),
])
def test_bad_free_wake_flap_input_exits_2_naming_the_key(tmp_path, capsys, old, new, key):
    import re

    from periodic_ocp.cli import main

    rc = main(["run", str(_fw_variant(tmp_path, old, new)), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1
    assert re.search(re.escape(key), err), err
