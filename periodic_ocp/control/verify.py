"""One check of any controller's or optimiser's answer on independent paths (DESIGN.md, "What done
means"): each check recomputes the answer's outputs another way, and the answer is verified when
every check agrees within ``tol`` and the device limits hold on a dense grid.

``checks`` maps a name to a callable returning ``(z, extra)``: the outputs on that path (``None`` when
the path failed; ``extra`` then says why) and a dict of diagnostics merged into the result.  The
agreement is ``{name}_rel_diff = max|z − z_answer| / max|z_answer|``.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

__all__ = ["verify"]


def verify(z_answer, checks: dict[str, Callable], *, violation: float = 0.0, tol: float = 0.01,
           limit_tol: float = 1e-6) -> dict:
    """``{name}_rel_diff`` per check, ``max_limit_violation``, the checks' diagnostics, ``verified``.

    Parameters
    ----------
    z_answer : array_like
        The answer's outputs (e.g. the OCP's hub-load harmonics).
    checks : dict of str to callable
        ``name -> check()`` returning ``(z, extra)``: the outputs recomputed on an independent path
        (``None`` if that path failed) and a dict of diagnostics.
    violation : float
        Largest device-limit violation of the answer on a dense grid.
    tol : float
        Relative agreement needed of every check.
    limit_tol : float
        Allowed limit violation.

    Returns
    -------
    dict
        ``{name}_rel_diff`` = max|z − z_answer| / max|z_answer| per check, ``max_limit_violation``, the
        diagnostics, and ``verified`` (every check within ``tol`` and the limits held).

    Examples
    --------
    >>> import numpy as np, periodic_ocp as po
    >>> z = np.array([1.0, -2.0])
    >>> po.verify(z, {"shooting": lambda: (z * (1 + 1e-4), {"iterations": 2})})["verified"]
    True
    """
    z0 = np.asarray(z_answer, float)
    scale = float(np.max(np.abs(z0)))
    if not scale > 0:
        raise ValueError("the answer's outputs are all zero: a relative check is undefined")
    out: dict = {"max_limit_violation": float(violation)}
    ok = violation <= limit_tol
    for name, check in checks.items():
        z, extra = check()
        if z is not None:
            out[f"{name}_rel_diff"] = float(np.max(np.abs(np.asarray(z, float) - z0)) / scale)
            ok = ok and out[f"{name}_rel_diff"] < tol
        else:
            ok = False
        out.update(extra)
    out["verified"] = bool(ok)
    return out
