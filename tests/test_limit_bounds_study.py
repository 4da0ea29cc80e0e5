"""Damping-limit cases on one shared rotor (each limit a per-solve bound, the OCP warm from its
neighbour) and the ``workers`` key of non-gradient cases."""
from types import SimpleNamespace

import numpy as np
import pytest

from periodic_ocp.config import ConfigError, Table
from periodic_ocp.studies.case import Case
from periodic_ocp.studies.semi_active import case_bounds, rotor_key, run_case

SPEC = {"lag_damper": [2, 3]}


def _table(**kw):
    return Table(dict(method="ga", inputs=SPEC, **kw), "cases.x")


def test_workers_key_is_read_validated_and_part_of_the_fingerprint():
    devices = [SimpleNamespace(name="lag_damper")]
    limits = dict(damping=0.8)
    one = Case.from_table("x", _table(), devices, limits)
    two = Case.from_table("x", _table(workers=2), devices, limits)
    assert (one.workers, two.workers) == (1, 2)
    assert one.fingerprint != two.fingerprint          # a deferred search is a different search
    with pytest.raises(ConfigError, match="workers"):
        Case.from_table("x", _table(workers=0), devices, limits)


def test_limits_share_a_rotor_but_constrained_and_unconstrained_do_not():
    a, b = Case.make("ocp", SPEC, 0.4), Case.make("tmatrix_scaled", SPEC, 0.8)
    assert rotor_key(a) == rotor_key(b)
    assert rotor_key(a) != rotor_key(Case.make("ocp", SPEC, None))
    # the non-gradient search scales to the rotor's declared limits: one rotor per limit
    assert rotor_key(Case.make("ga", SPEC, 0.4)) != rotor_key(Case.make("ga", SPEC, 0.8))


def test_a_tighter_limit_as_bounds_on_the_shared_rotor(lag_damper_rotor):
    sa = lag_damper_rotor                               # declared limit ±80 %
    c80, c40 = Case.make("ocp", SPEC, 0.8), Case.make("ocp", SPEC, 0.4)
    assert case_bounds(sa, c40) == {"lag_damper": (-0.4, 0.4)}
    ids = {}
    tm = run_case(sa, Case.make("tmatrix_scaled", SPEC, 0.4, delta=0.05), print, ids)
    psi = np.linspace(0, 2 * np.pi, 20001)
    peak = lambda inp: np.max(np.abs(sa.cr.controls[0].evaluate(inp["lag_damper"], psi, 2 * np.pi)))
    assert peak(tm.inputs) == pytest.approx(0.4, abs=1e-4)   # scaled down onto the ±40 % bound (Eq. 9.10)
    o80 = run_case(sa, c80, print, ids)
    warm = run_case(sa, c40, print, ids, warm=o80.result.solution)
    cold = run_case(sa, c40, print, ids)                # second path to the same optimum: from the baseline
    assert warm.Jz == pytest.approx(cold.Jz, rel=1e-6)
    assert peak(warm.inputs) <= 0.4 + 1e-7
    assert o80.Jz <= warm.Jz * (1 + 1e-9) and warm.Jz <= tm.Jz * (1 + 1e-6)   # looser limit, optimiser vs controller
    # and back to the wider limit, warm from the ±40 % optimum: its active set must be left (the
    # reduced SQP once stopped there at iteration 0 on the old multipliers)
    wide = run_case(sa, c80, print, ids, warm=warm.result.solution)
    assert wide.Jz == pytest.approx(o80.Jz, rel=1e-6) and wide.Jz < warm.Jz
