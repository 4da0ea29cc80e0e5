"""The ``[placement]`` table of a placement problem file (seed 001 Sec. V–VI), validated.

::

    [placement]
    lower = [0.59, 0.77]      # move limits, fraction of R (Table 2)
    upper = [0.71, 0.89]
    alpha = "rotatable"       # or a number; "rotatable" = (2^k)^(1/4) = √2 for k = 2 (printed 1.414)
    centre_points = 1         # deterministic analysis: one (Sec. V.A)
    grid = 401                # exhaustive-search grid points per variable
    region = "box"            # Eq. 14's independent bounds (the paper's); or "circle"
    epsilon_points = 12       # ε-constraint front: budgets spread between F_p(B) and F_p(A)
    fd_step = 0.25            # scaled step of the finite-difference Hessian check

Every key has the default shown except ``lower``/``upper``.  Errors are one line naming the key
(:class:`periodic_ocp.config.ConfigError`).
"""
from __future__ import annotations

from dataclasses import dataclass

from ..config import Table
from ..core.response_surface import MoveLimits, rotatable_alpha

__all__ = ["PlacementSettings", "read_placement"]


@dataclass(frozen=True)
class PlacementSettings:
    limits: MoveLimits
    centre_points: int
    grid: int
    region: str
    epsilon_points: int
    fd_step: float


def read_placement(t: Table) -> PlacementSettings:
    """Read and check a ``[placement]`` table (calls ``t.done()``)."""
    lower = t.floats("lower", min_length=1, gt=0.0, lt=1.0)
    upper = t.floats("upper", length=len(lower), gt=0.0, le=1.0)
    for i, (lo, up) in enumerate(zip(lower, upper)):
        if not up > lo:
            raise t.error(f"upper[{i}]", f"must exceed lower[{i}] = {lo}, got {up}")
    if isinstance(t.to_dict().get("alpha", "rotatable"), str):
        t.str("alpha", "rotatable", choices=("rotatable",))
        alpha = rotatable_alpha(len(lower))
    else:
        alpha = t.float("alpha", gt=0.0)
    s = PlacementSettings(
        limits=MoveLimits(tuple(lower), tuple(upper), alpha),
        centre_points=t.int("centre_points", 1, ge=1),
        grid=t.int("grid", 401, ge=11),
        region=t.str("region", "box", choices=("box", "circle")),
        epsilon_points=t.int("epsilon_points", 12, ge=2),
        fd_step=t.float("fd_step", 0.25, gt=0.0, le=1.0),
    )
    t.done()
    return s
