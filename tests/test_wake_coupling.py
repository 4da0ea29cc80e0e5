"""The inflow field inside the coupled rotor NLP: a frozen Drees field reproduces the Drees rotor's
trimmed solution (a second method for the same fixed point), without rebuilding the NLP; the
Kutta–Joukowski circulation integrates back to the rotor's thrust."""
import numpy as np
import pytest

from periodic_ocp.config import load_problem
from periodic_ocp.core import CollocationGrid
from periodic_ocp.rotor.coupled import CoupledRotor
from periodic_ocp.rotor.inflow import DreesInflow
from periodic_ocp.rotor.wake.coupling import _panel_circulation, free_wake_inflow
from periodic_ocp.rotor.wake.model import FreeWake, WakeSettings
from periodic_ocp.studies.rotor import read_problem

pytestmark = pytest.mark.slow


def _rotor(cfg, inflow):
    return CoupledRotor(cfg["blade"].fem, cfg["devices"], cfg["rotor"], cfg["aero"], inflow, 0.35,
                        mode_set="2F/2L/2T", grid=CollocationGrid(20, 3), options=cfg["solver"])


def test_frozen_drees_field_is_the_drees_solution():
    cfg = read_problem(load_problem("problems/ch8_baseline_fw.toml"))
    d = _rotor(cfg, DreesInflow()).solve_trim()
    s = WakeSettings(step_deg=30.0, near_wake_deg=30.0, length_revs=1.0, root_cutout=cfg["aero"].root_cutout)
    cr = _rotor(cfg, free_wake_inflow(s, n_harmonics=2))
    a = d.trim["alpha_s"]
    psi = 2 * np.pi * np.arange(12) / 12
    st = cr.inflow.stations
    lam = DreesInflow().local_inflow(d.inflow, st[:, None], psi[None, :], 0.35, a) - 0.35 * np.sin(a)
    cr.set_inflow_field(np.zeros(cr.inflow.n_states))
    cr.solve_trim(options=cr.response_options)
    built = cr.ocp._built
    cr.set_inflow_field(cr.inflow.coefficients(lam))
    r = cr.solve_trim(options=cr.response_options)
    assert cr.ocp._built is built                                    # a datum changed, not the NLP
    assert np.allclose(r.hub_np, d.hub_np, rtol=0, atol=1e-6 * np.abs(d.hub_np).max())
    assert r.trim["theta0"] == pytest.approx(d.trim["theta0"], abs=1e-7)
    # Kutta–Joukowski: C_T = (N/π)⟨∫ Γ U_T dx⟩ against the thrust from the force summation (measured
    # 0.00781 vs 0.00722: +8 %, the KJ sum leaves out the blade's flap tilt, drag and apparent mass)
    fw = FreeWake(cr.N, s)
    gam = _panel_circulation(cr, r.solution, fw)
    C_T = r.Fz0 * cfg["rotor"].ct_per_force
    assert fw.thrust_coefficient(gam, 0.35 * np.cos(a)) == pytest.approx(C_T, rel=0.10)
