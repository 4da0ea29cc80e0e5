"""IPOPT options from a problem file checked against IPOPT's own option list before any solve.

The list is IPOPT's documentation of the linked library (``print_options_documentation``, read once
per process from a one-variable solve): every option's name, and for a numeric option its bounds
(strict or not), for a string option its possible values (``*``: any string).  A bad key, type, value
or range is a :class:`ValueError` whose message starts with the key.
"""
from __future__ import annotations

import contextlib
import io
import math
import os
import re
import sys
import tempfile
from dataclasses import dataclass
from functools import lru_cache

__all__ = ["IpoptOption", "ipopt_options", "check_ipopt_option", "OCP_COLD_START"]

#: IPOPT options of a cold optimal-control solve with many inactive path inequalities (the rotor's
#: device limits: 2108 samples per device).  Adaptive μ: 12 instead of 15 iterations on the Ch. 8
#: flap + lag OCP.  Bound multipliers μ-based (z = μ_init/s) with μ_init = 1e-4 instead of z = 1:
#: the slacks of the inactive samples start near complementarity instead of at s z ≈ 0.8 —
#: measured from the trimmed baseline at the limits ±80/79/60/40 %: 10, 10, 11, 14 iterations
#: instead of 13, 13, 14, 16, Jz within 1e-9 (μ_init = 1e-6: 38 iterations but Jz moved 1.3e-6 at
#: ±60 %; monotone μ: 15 at ±80 %; MUMPS scaling/ordering options and min_refinement_steps: no change
#: beyond the noise of the shared machine).  Warm starts use :data:`.solver.WARM_START` instead.
OCP_COLD_START = {"mu_strategy": "adaptive", "bound_mult_init_method": "mu-based", "mu_init": 1e-4}

_NUM = re.compile(r"^(\w+)\s+(\S+)\s+(<=?)\s+\(\s*(\S+)\)\s+(<=?)\s+(\S+)\s*$")
_STR = re.compile(r'^(\w+)\s+\("(.*)"\)\s*$')
_VAL = re.compile(r"^\s{4}- (\S+)")


@dataclass(frozen=True)
class IpoptOption:
    name: str
    kind: str                 # "number" or "string"
    default: object
    lower: float = -math.inf
    upper: float = math.inf
    lower_strict: bool = False
    upper_strict: bool = False
    values: tuple = ()        # possible strings ("*" = any)


def _num(s: str) -> float:
    return {"+inf": math.inf, "-inf": -math.inf, "inf": math.inf}.get(s, None) if "inf" in s else float(s)


def _documentation() -> str:
    """IPOPT's option documentation: CasADi writes IPOPT's console output to Python's ``sys.stdout``
    (captured here); a C-level write to file descriptor 1 is captured too."""
    import casadi as ca

    x = ca.MX.sym("x")
    buf = io.StringIO()
    sys.stdout.flush()
    saved = os.dup(1)
    with tempfile.TemporaryFile() as f:
        os.dup2(f.fileno(), 1)
        try:
            with contextlib.redirect_stdout(buf):
                s = ca.nlpsol("doc", "ipopt", {"x": x, "f": x**2},
                              {"ipopt.print_options_documentation": "yes", "ipopt.print_advanced_options": "yes",
                               "ipopt.sb": "yes", "print_time": False})
                s(x0=1.0)
        finally:
            os.dup2(saved, 1)
            os.close(saved)
        f.seek(0)
        return buf.getvalue() + f.read().decode("utf-8", "replace")


@lru_cache(maxsize=1)
def ipopt_options() -> dict:
    """{name: IpoptOption} of the linked IPOPT."""
    out: dict = {}
    current = None
    for line in _documentation().splitlines():
        m = _NUM.match(line)
        if m:
            name, lo, lop, d, hip, hi = m.groups()
            out[name] = IpoptOption(name, "number", float(d), _num(lo), _num(hi), lop == "<", hip == "<")
            current = None
            continue
        m = _STR.match(line)
        if m:
            current = out[m.group(1)] = IpoptOption(m.group(1), "string", m.group(2))
            continue
        m = _VAL.match(line)
        if m and current is not None:
            current = out[current.name] = IpoptOption(current.name, "string", current.default,
                                                      values=current.values + (m.group(1),))
    return out


def check_ipopt_option(key: str, value) -> None:
    """Raise ``ValueError("KEY: …")`` unless ``value`` is valid for IPOPT option ``key``."""
    opts = ipopt_options()
    if not opts:  # the documentation could not be read: leave the check to IPOPT itself
        return
    o = opts.get(key)
    if o is None:
        close = [k for k in opts if k.startswith(key[:4])][:3]
        raise ValueError(f"{key}: not an IPOPT option" + (f" (did you mean {', '.join(close)}?)" if close else ""))
    if o.kind == "number":
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"{key}: IPOPT expects a number, got {value!r}")
        if (value < o.lower or (o.lower_strict and value == o.lower)
                or value > o.upper or (o.upper_strict and value == o.upper)):
            lo = f"{o.lower:g} {'<' if o.lower_strict else '<='} " if math.isfinite(o.lower) else ""
            hi = f" {'<' if o.upper_strict else '<='} {o.upper:g}" if math.isfinite(o.upper) else ""
            raise ValueError(f"{key}: must satisfy {lo}{key}{hi}, got {value!r}")
        return
    if not isinstance(value, str):
        raise ValueError(f"{key}: IPOPT expects a string, got {value!r}")
    if o.values and "*" not in o.values and value not in o.values:
        raise ValueError(f"{key}: must be one of {', '.join(o.values)}, got {value!r}")
