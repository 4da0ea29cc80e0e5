"""Classical Preisach model (flap paper Eq. 1): Everett output against brute-force relay switching,
the Preisach properties (Mayergoyz: wiping-out, congruency, return-point memory), periodicity."""
import numpy as np
import pytest

from periodic_ocp.actuators import PreisachModel, PreisachPlane, brute_force_output, forc_table, static_from_forcs


@pytest.fixture
def model():
    rng = np.random.default_rng(3)
    plane = PreisachPlane(np.sort(np.r_[-20.0, 150.0, rng.uniform(-20, 150, 9)]))
    rho = rng.uniform(0.1, 1.0, plane.n_cells)
    rho *= 8.0 / np.sum(rho * plane.areas)  # 8 deg stroke
    return PreisachModel(plane, rho, offset=-4.0)


def test_everett_output_equals_brute_force_relay_sum(model):
    rng = np.random.default_rng(7)
    u = np.clip(65 + np.cumsum(rng.normal(0, 25, 300)), -25, 160)  # also beyond the limits (clipped)
    y, _ = model.output(u)
    np.testing.assert_allclose(y, brute_force_output(model, u), rtol=0, atol=1e-12)


def test_everett_function_of_a_uniform_density_is_the_triangle_area(model):
    # closed form: E(α, β) = c (α − β)² / 2 for a uniform density c, on the non-uniform levels
    uniform = PreisachModel(model.plane, np.full(model.plane.n_cells, 0.3))
    a = np.array([120.3, 33.0, 150.0, 10.0, 40.0])
    b = np.array([10.7, 31.0, -20.0, 12.0, 40.0])
    np.testing.assert_allclose(uniform.everett(a, b), 0.3 * np.clip(a - b, 0, None) ** 2 / 2, rtol=1e-13)


def test_wiping_out(model):
    # maxima 100 and 80 (and the minima between) are erased by the larger maximum 120
    hist = np.r_[np.linspace(-20, 100, 13), np.linspace(100, 30, 8), np.linspace(30, 80, 6),
                 np.linspace(80, 50, 4), np.linspace(50, 120, 8)]
    _, T = model.output(hist)
    assert T == [-20.0, 120.0]
    future = np.linspace(120, 0, 13)
    y1, _ = model.output(future, state=T)
    y2, _ = model.output(future, state=model.output(np.linspace(-20, 120, 15))[1])
    np.testing.assert_allclose(y1, y2, atol=1e-13)


def test_return_point_memory(model):
    base = np.r_[np.linspace(-20, 130, 16), np.linspace(130, 40, 10)]
    minor = np.r_[np.linspace(40, 90, 6), np.linspace(90, 40, 6)]  # excursion and back to 40
    y0, T0 = model.output(base)
    y1, T1 = model.output(minor, state=T0)
    assert y1[-1] == pytest.approx(y0[-1], abs=1e-13) and T1 == T0
    cont = np.linspace(40, 110, 8)
    np.testing.assert_allclose(model.output(cont, state=T1)[0], model.output(cont, state=T0)[0], atol=1e-13)


def test_congruency_of_minor_loops(model):
    # the same minor loop 50 -> 90 -> 50 after two different histories: the loops differ by a constant
    loop = np.r_[np.linspace(50, 90, 9), np.linspace(90, 50, 9)]
    T_a = model.output(np.r_[np.linspace(-20, 140, 17), np.linspace(140, 50, 10)])[1]
    T_b = model.output(np.r_[np.linspace(-20, 100, 13), np.linspace(100, 10, 10), np.linspace(10, 95, 18),
                             np.linspace(95, 50, 10)])[1]
    ya, yb = model.output(loop, state=T_a)[0], model.output(loop, state=T_b)[0]
    shift = ya - yb
    assert np.ptp(shift) < 1e-12 and abs(shift[0]) > 1e-3  # congruent, not identical


def test_periodic_after_first_global_maximum(model):
    psi = 2 * np.pi * np.arange(128) / 128
    u = 70 + 45 * np.sin(2 * psi + 0.4) + 25 * np.cos(5 * psi)  # period: 128 samples
    rng = np.random.default_rng(1)
    pre = rng.uniform(0, 120, 20)  # arbitrary history that stays below the period's maximum
    y, _ = model.output(np.r_[pre, np.tile(u, 3)])
    first_max = pre.size + int(np.argmax(u))
    y = y[first_max:]
    per = 128
    np.testing.assert_allclose(y[per:2 * per], y[:per], atol=1e-13)
    ref = np.roll(model.periodic_output(u), -int(np.argmax(u)))
    np.testing.assert_allclose(y[:per], ref, atol=1e-13)


def test_forc_identification_recovers_a_piecewise_constant_measure(model):
    # Everett from FORCs on the model's own levels is exact for a piecewise-constant density
    Y = forc_table(lambda u: model.output(u)[0], model.plane.levels)
    ident, negative = static_from_forcs(Y, model.plane)
    assert negative == 0 and ident.offset == pytest.approx(model.offset, abs=1e-14)
    np.testing.assert_allclose(ident.density, model.density, rtol=1e-9)
