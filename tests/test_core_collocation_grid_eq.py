"""Two grids built alike compare equal (the derived arrays follow from the fields)."""

from periodic_ocp.core.collocation import CollocationGrid


def test_equal_grids_are_equal_and_distinct_ones_differ():
    a, b = CollocationGrid(8, 3, "legendre"), CollocationGrid(8, 3, "legendre")
    assert a is not b and a == b and hash(a) == hash(b)
    assert a != CollocationGrid(8, 3, "radau") and a != CollocationGrid(9, 3, "legendre")
