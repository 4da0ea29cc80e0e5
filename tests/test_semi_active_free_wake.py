"""The semi-active study with free-wake inflow (issue 11): the OCP with the wake frozen inside IPOPT
and updated between solves reaches the same fixed point as a second method — its inputs fixed, the
trimmed rotor and its own wake iterated to convergence — and is not beaten by the T-matrix answer
evaluated on its own wake."""
import numpy as np
import pytest

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def fw_lag_damper_rotor(blade_and_devices):
    """The Ch. 8 blade at μ = 0.35, 2F/2L/2T, 20 elements, a coarse free wake (30° steps, one
    revolution, 4 inflow harmonics — small for speed, not accuracy), lag damper at 2,3/rev, ±80 %."""
    from periodic_ocp.core import CollocationGrid
    from periodic_ocp.rotor.rotor_config import section_aero
    from periodic_ocp.rotor.rotor_data import TABLE_H1
    from periodic_ocp.rotor.semi_active import SemiActiveRotor, device_inputs
    from periodic_ocp.rotor.wake.coupling import free_wake_inflow
    from periodic_ocp.rotor.wake.model import WakeSettings

    blade, devices = blade_and_devices("blade_dampers.toml")
    aero = section_aero(TABLE_H1, root_cutout=0.04)
    s = WakeSettings(step_deg=30.0, near_wake_deg=30.0, length_revs=1.0, root_cutout=0.04, relaxation=0.3,
                     tol_geometry=5e-4, max_iter=300)
    inflow = free_wake_inflow(s, n_harmonics=4)
    inflow.coupling = dict(tol=5e-3, max_outer=15)
    args = dict(fem=blade.fem, devices=devices, rotor=TABLE_H1, aero=aero, inflow=inflow, mu=0.35,
                mode_set="2F/2L/2T", grid=CollocationGrid(20, 3))
    sa = SemiActiveRotor(args, device_inputs(devices, {"lag_damper": [2, 3]}, damping_limit=0.8))
    sa.baseline()
    return sa


def test_free_wake_ocp_is_the_fixed_input_coupled_solution(fw_lag_damper_rotor):
    sa = fw_lag_damper_rotor
    assert sa.free_wake and sa.wake_info["baseline"]["converged"]
    oc = sa.solve_ocp()
    fw = oc.info["free_wake"]
    assert fw["converged"] and fw["outer_iterations"] >= 1
    assert fw["inflow_change"][-1] < 5e-3 and fw["hub_4p_change"][-1] < 5e-3
    # second method: inputs fixed, trim + own wake coupled from the baseline's frozen wake
    res, info = sa.evaluate_converged(oc.inputs)
    assert info["converged"]
    assert sa.Jz(res) == pytest.approx(oc.Jz, rel=0.03, abs=0.5)   # 0.5 % load tolerance -> ~1 % on Jz
    # the controllers' answer on its own wake does not beat the OCP (same model, same limits)
    tm = sa.tmatrix(delta=0.05, scaled=True)
    assert "free_wake" in tm.info and tm.info["free_wake"]["converged"]
    assert oc.Jz <= tm.Jz * 1.02
    assert sa.peak_violation(oc.inputs) <= 1e-6
    print(f"OCP Jz {oc.Jz:.2f} ({fw['outer_iterations']} outer, IPOPT {fw['ipopt_iterations']}); fixed-input "
          f"coupled Jz {sa.Jz(res):.2f}; T-matrix Jz own wake {tm.Jz:.2f}, on the baseline wake "
          f"{tm.info['free_wake']['Jz_baseline_wake']:.2f}")
