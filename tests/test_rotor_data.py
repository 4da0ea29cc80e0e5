"""Table H.1 data: internal consistency of the seed's numbers and the problem-file reader."""
import dataclasses
import math
from pathlib import Path

import casadi as ca
import pytest

from periodic_ocp.config import ConfigError, load_problem, problem_from_dict
from periodic_ocp.rotor.rotor_data import TABLE_H1, RotorData, RotorDataError, read_rotor_data

DATA_FILE = Path(__file__).resolve().parents[1] / "problems" / "data" / "rotor_table_h1.toml"
D = TABLE_H1


def test_solidity_from_chord_matches_table():
    # σ = Nc/(πR) with c/R = 0.08 (Table H.1) against the printed σ = 0.1: the table rounds it.
    assert D.geometric_solidity == pytest.approx(4 * 0.08 / math.pi)
    assert D.geometric_solidity == pytest.approx(0.1, rel=0.02)


def test_sea_level_density_is_consistent_with_lock_number():
    # γ = ρacR⁴/I_b with I_b = m0R³/3  ⇒  ρ = γ m0/(3 a c R), c = 0.08 R in ft:
    rho = 6.34 * 0.135 / (3 * 5.73 * (0.08 * 16.2) * 16.2)
    assert D.air_density_from_lock == pytest.approx(rho, rel=1e-12)
    assert D.air_density_from_lock == pytest.approx(0.002377, rel=0.005)   # ISA sea level


def test_weight_coefficient_matches_ct_over_sigma():
    # C_T/σ · σ · ρπR²(ΩR)² ≈ W: the rotor of Table H.1 is sized for its weight at sea level.
    thrust = 0.07 * 0.1 * 0.002377 * math.pi * 16.2**2 * (40.1234 * 16.2) ** 2
    assert thrust == pytest.approx(5800.0, rel=0.002)
    # the same through the nondimensional model (ρ̄ from γ and σ): within the table's 2 % rounding
    assert D.c_w / D.solidity == pytest.approx(D.ct_over_sigma, rel=0.02)


def test_units_and_nondimensional_factors():
    assert D.force_unit_lb == pytest.approx(57040, rel=1e-3)            # RECONSTRUCTED_DATA.md
    assert D.moment_unit_ftlb == pytest.approx(D.force_unit_lb * 16.2)
    assert D.weight == pytest.approx(5800 / (0.135 * 40.1234**2 * 16.2**2))
    assert D.tip_speed_ft_s == pytest.approx(650.0, abs=0.1)
    assert D.tip_mach == pytest.approx(650.0 / 1116.4, rel=1e-4)
    assert D.rho_c_R_over_m0 == pytest.approx(6.34 / (3 * 5.73))
    assert D.ct_per_force == pytest.approx(3 * 5.73 * 0.1 / (6.34 * 4))   # C_T = T̄·3aσ/(γN)
    # the three readings of ρπR²/m0 (σ, c/R, ISA density) agree to the table's 2 %
    for alt in (D.rho_bar_dimensional, 6.34 * math.pi / (3 * 5.73 * 0.08)):
        assert D.rho_bar == pytest.approx(alt, rel=0.02)
    # q̄(μ) = ½ρV²πR²/(m0Ω²R²) for V = μΩR, in pounds: ½ρV²πR² (ISA) within 2 %
    mu = 0.3
    q_lb = 0.5 * 0.002377 * (mu * 650.0) ** 2 * math.pi * 16.2**2
    assert D.dynamic_pressure(mu) * D.force_unit_lb == pytest.approx(q_lb, rel=0.02)
    x = ca.SX.sym("mu")
    assert float(ca.Function("q", [x], [D.dynamic_pressure(x)])(mu)) == pytest.approx(D.dynamic_pressure(mu))


def test_tail_rotor_factors():
    # R_tr = R/5 and Ω_tr = 5Ω: the tail rotor has the main rotor's tip speed
    assert D.tr_tip_speed == pytest.approx(1.0, abs=1e-12)
    assert D.tr_advance_ratio(0.3) == pytest.approx(0.3)
    T_lb = 250.0
    ct = T_lb / (0.002377 * math.pi * 3.24**2 * (5 * 40.1234 * 3.24) ** 2)
    assert (T_lb / D.force_unit_lb) * D.tr_ct_per_force == pytest.approx(ct, rel=0.02)


def test_data_file_reproduces_table_h1():
    problem = load_problem(DATA_FILE)
    assert read_rotor_data(problem) == TABLE_H1
    # every line of the data file that sets a value cites its source
    for line in DATA_FILE.read_text(encoding="utf-8").splitlines():
        if "=" in line and not line.lstrip().startswith("#"):
            assert "Table H.1" in line or "assumption" in line, line


def test_problem_file_includes_the_data(tmp_path):
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "rotor_table_h1.toml").write_text(DATA_FILE.read_text(encoding="utf-8"),
                                                           encoding="utf-8")
    (tmp_path / "p.toml").write_text('include = ["data/rotor_table_h1.toml"]\n'
                                     '[fuselage]\nf_over_A = 0.012\n', encoding="utf-8")
    d = read_rotor_data(load_problem(tmp_path / "p.toml"))
    assert d.f_over_A == 0.012 and d.weight_lb == 5800.0 and d.lock_number == 6.34


def test_missing_tables_take_table_h1_values():
    assert read_rotor_data(problem_from_dict({})) == TABLE_H1


@pytest.mark.parametrize("tables, fragment", [
    ({"rotor": {"lock_numbr": 6.0}}, "rotor.lock_numbr: unknown key"),
    ({"rotor": {"solidity": 1.5}}, "rotor.solidity: must be < 1"),
    ({"rotor": {"n_blades": 1}}, "rotor.n_blades: must be >= 2"),
    ({"rotor": {"n_blades": 4.0}}, "rotor.n_blades: expected an integer"),
    ({"tail_rotor": {"radius_ft": -3.0}}, "tail_rotor.radius_ft: must be > 0"),
    ({"fuselage": {"weight_lb": "heavy"}}, "fuselage.weight_lb: expected a number"),
    ({"air": {"density_slug_ft3": 0}}, "air.density_slug_ft3: must be > 0"),
    ({"horizontal_tail": {"incidence_deg": 45}}, "horizontal_tail.incidence_deg: must be <= 30"),
    ({"rotor": {"flap_frequencies": [1.1, -3]}}, "rotor.flap_frequencies[1]: must be > 0"),
    ({"rotor": 3}, "rotor: expected a table"),
])
def test_bad_problem_data_gives_one_line_error(tables, fragment):
    with pytest.raises(ConfigError) as err:
        read_rotor_data(problem_from_dict(tables, "p.toml"))
    msg = str(err.value)
    assert fragment in msg and "\n" not in msg and msg.startswith("p.toml: ")


def test_direct_construction_validates():
    with pytest.raises(RotorDataError, match="solidity"):
        RotorData(solidity=0.0)
    with pytest.raises(RotorDataError, match="weight_lb"):
        dataclasses.replace(TABLE_H1, weight_lb=float("nan"))
    with pytest.raises(dataclasses.FrozenInstanceError):
        TABLE_H1.weight_lb = 1.0
