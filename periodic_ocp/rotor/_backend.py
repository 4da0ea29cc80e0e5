"""Pick NumPy or CasADi for the physics kernels of :mod:`periodic_ocp.rotor`.

The inflow, hub-load, vehicle-trim and rotor-data kernels are written once and evaluated either on
numbers (NumPy floats/arrays: initial guesses, reports, tests) or on CasADi ``SX``/``MX`` symbols
(the collocation NLP, which IPOPT differentiates).  :func:`backend` returns a namespace of the
elementary functions for the type of its arguments, so a kernel never branches (a Python ``if``) on a
symbolic value; every expression built through it is smooth wherever it is defined.

* NumPy: functions broadcast; :meth:`vec` stacks components along a new first axis, so a "vector"
  of array-valued components has shape ``(3, ...)``.
* CasADi: components are scalar expressions (or column vectors); :meth:`vec` is ``vertcat``.
"""
from __future__ import annotations

from types import SimpleNamespace

import casadi as ca
import numpy as np

__all__ = ["is_casadi", "backend", "component"]

_CASADI_TYPES = (ca.SX, ca.MX, ca.DM)


def is_casadi(*args) -> bool:
    """True when any argument (or any item of a list/tuple argument) is a CasADi SX, MX or DM."""
    for a in args:
        if isinstance(a, _CASADI_TYPES):
            return True
        if isinstance(a, (list, tuple)) and is_casadi(*a):
            return True
    return False


def _np_vec(*components):
    return np.stack(np.broadcast_arrays(*[np.asarray(c, float) for c in components]))


def _ca_vec(*components):
    return ca.vertcat(*components)


def _np_mat(rows):
    return np.array([[np.asarray(v, float) for v in row] for row in rows])


def _ca_mat(rows):
    return ca.vertcat(*[ca.horzcat(*row) for row in rows])


def _ca_cross(a, b):
    return ca.vertcat(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _np_matvec(A, v):
    return np.einsum("ij...,j...->i...", np.asarray(A), np.asarray(v))


_NUMPY = SimpleNamespace(name="numpy", sin=np.sin, cos=np.cos, tan=np.tan, sqrt=np.sqrt,
                         atan=np.arctan, atan2=np.arctan2, fabs=np.abs, vec=_np_vec, mat=_np_mat,
                         matvec=_np_matvec, cross=lambda a, b: np.cross(a, b, axis=0))
_CASADI = SimpleNamespace(name="casadi", sin=ca.sin, cos=ca.cos, tan=ca.tan, sqrt=ca.sqrt,
                          atan=ca.atan, atan2=ca.atan2, fabs=ca.fabs, vec=_ca_vec, mat=_ca_mat,
                          matvec=ca.mtimes, cross=_ca_cross)


def backend(*args) -> SimpleNamespace:
    """The CasADi namespace if any argument is a CasADi object, else the NumPy one."""
    return _CASADI if is_casadi(*args) else _NUMPY


def component(v, i: int):
    """Component ``i`` of a 3-vector given as a list/tuple, a NumPy array (first axis) or a CasADi
    column/row vector."""
    if isinstance(v, (list, tuple)):
        return v[i]
    if isinstance(v, _CASADI_TYPES):
        return v[i]
    return np.asarray(v, float)[i]
