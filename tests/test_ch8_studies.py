"""The Ch. 8 damper studies: problem files, configuration variants, and the damping-limit claim
(OCP ≤ scaled T-matrix, limit held between the collocation points) on a coarse grid."""
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from periodic_ocp.rotor.devices import total_matrices
from periodic_ocp.rotor.modes import rotating_modes
from periodic_ocp.studies.dampers import FLAP_LAG, case, damping_of, load_config, md_table, rotor, with_damper
from periodic_ocp.studies.semi_active import run_case

ROOT = Path(__file__).resolve().parents[1]
LIMITS = ROOT / "problems" / "ch8_damping_limits.toml"


def test_damping_limit_problem_has_one_case_per_method_and_limit():
    cfg = load_config(LIMITS).config
    cases = {(c.method, c.limit) for c in cfg["cases"]}
    assert len(cases) == len(cfg["cases"])
    limits = sorted({c.limit for c in cfg["cases"] if c.limit is not None})
    assert limits[0] == pytest.approx(0.2) and limits[-1] == pytest.approx(1.0) and len(limits) >= 4
    for L in limits:
        assert {("ocp", L), ("tmatrix_scaled", L)} <= cases
    assert ("ocp", None) in cases                       # the unconstrained optimum
    assert all(c.spec == FLAP_LAG for c in cfg["cases"])
    assert cfg["mu"] == pytest.approx(0.35) and cfg["model"]["mode_set"] == "4F/4L/2T"


def test_seed_tables_file_is_complete():
    s = tomllib.loads((ROOT / "problems" / "data" / "ch8_seed_tables.toml").read_text())
    for grp in ("root", "flexbeam", "damper_force", "tip"):
        assert all(len(v) == 5 for v in s["baseline"][grp].values())
    for cfg in ("lag", "flap_lag"):
        assert s[cfg]["Jz"] < 100
        for grp in ("damper_force", "root", "flexbeam", "tip"):
            assert all(len(v) == 5 for v in s[cfg]["change"][grp].values())
    assert len(s["flap_lag"]["inputs"]) == 4 and len(s["lag"]["inputs"]) == 2


def test_damper_variants():
    prob = load_config(ROOT / "problems" / "ch8_dampers.toml")
    cfg = prob.config
    lag = next(d for d in cfg["devices"] if d.name == "lag_damper")
    v = with_damper(prob, "lag_damper", alpha_deg=5.0, offset_chords=0.5, size=1.5).config
    new = next(d for d in v["devices"] if d.name == "lag_damper")
    assert new.alpha == pytest.approx(math.radians(5.0)) and new.offset == pytest.approx(0.5 * cfg["blade"].chord)
    assert new.damping == pytest.approx(1.5 * lag.damping)
    assert next(d for d in prob.config["devices"] if d.name == "lag_damper") == lag   # the original untouched
    # damper size: the first-lag modal damping ratio scales with C̄ (Table 8.1: 11 % at nominal)
    z0, z1 = damping_of(prob)["lag"], damping_of(with_damper(prob, "lag_damper", size=1.5))["lag"]
    assert z0 == pytest.approx(0.11, rel=1e-6) and z1 / z0 == pytest.approx(1.5, rel=1e-3)
    # attachment station: a node is inserted there for the lag damper; the flap damper stays at 0.2R
    for L in (0.15, 0.25):
        r = with_damper(prob, "lag_damper", radius=L).config
        nodes = r["blade"].props.nodes
        d = {x.name: x for x in r["devices"]}
        assert nodes[d["lag_damper"].node] == pytest.approx(L) and nodes[d["flap_damper"].node] == pytest.approx(0.2)
        assert nodes.size == cfg["blade"].props.nodes.size + 1 and r["blade"].fem.dofmap.n_elements == nodes.size - 1
        np.testing.assert_allclose(np.delete(nodes, d["lag_damper"].node), cfg["blade"].props.nodes)
        # a uniform blade split stays the same blade: rotating frequencies barely move (mesh effect only)
        f0 = rotating_modes(*_MK(cfg), cfg["blade"].fem.dofmap).select("2F/2L/2T").frequencies
        f1 = rotating_modes(*_MK(r), r["blade"].fem.dofmap).select("2F/2L/2T").frequencies
        np.testing.assert_allclose(f1, f0, rtol=2e-3)
        # the other damper keeps its nominal C̄ (sizing pinned, not redone on the new mesh)
        assert d["flap_damper"].damping == next(x for x in cfg["devices"] if x.name == "flap_damper").damping
    same = with_damper(prob, "lag_damper", radius=0.2).config
    np.testing.assert_array_equal(same["blade"].props.nodes, cfg["blade"].props.nodes)
    with pytest.raises(ValueError, match="inside the blade"):
        with_damper(prob, "lag_damper", radius=1.2)
    with pytest.raises(ValueError, match="no damper"):
        with_damper(prob, "nothing", size=1.0)


def _MK(cfg):
    M, _, K = total_matrices(cfg["blade"].fem, cfg["devices"])
    return M, K


def test_md_table_escapes_pipes():
    t = md_table(["a", "|x|"], [[1, "p|q"]])
    assert t.splitlines()[0] == "| a | \\|x\\| |" and "p\\|q" in t


def _limit_check(L, elements=16):
    cfg = load_config(LIMITS, elements=elements, mode_set="2F/2L/2T")
    sa = rotor(cfg, case("ocp", FLAP_LAG, L))
    tm = run_case(sa, case("tmatrix_scaled", FLAP_LAG, L), print)
    oc = run_case(sa, case("ocp", FLAP_LAG, L), print)
    assert oc.Jz <= tm.Jz * (1 + 1e-6), (L, oc.Jz, tm.Jz)
    assert oc.Jz < 100.0
    psi = np.linspace(0.0, 2 * np.pi, 20001)
    peaks = []
    for c in sa.cr.controls:
        ratio = 1.0 + c.evaluate(oc.inputs[c.name], psi, 2 * np.pi)       # C(ψ)/C̄
        assert ratio.min() >= 1.0 - L - 1e-7 and ratio.max() <= 1.0 + L + 1e-7, c.name
        peaks.append(np.max(np.abs(ratio - 1.0)))
    return max(peaks), oc, tm


def test_ocp_beats_scaled_tmatrix_and_holds_a_tight_limit_on_a_dense_grid():
    peak, oc, tm = _limit_check(0.3)
    # ±30 % binds (the unconstrained optimum modulates the lag damper by ~80 %): the optimum sits on it
    assert peak == pytest.approx(0.3, abs=1e-4)
    assert tm.response_solves >= 9


@pytest.mark.slow
@pytest.mark.parametrize("L", [0.2, 0.6, 1.0])
def test_ocp_beats_scaled_tmatrix_at_other_limits(L):
    _limit_check(L, elements=24)
