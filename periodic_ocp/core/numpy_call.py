"""CasADi functions evaluated into preallocated NumPy buffers (no DM conversion of large outputs).

``Function.buffer()`` lets CasADi write the nonzeros of each output straight into NumPy memory; a
sparse output becomes a SciPy CSC matrix on the function's own (constant) sparsity, so a constraint
Jacobian of ~10⁶ nonzeros costs its evaluation only (converting the returned DM through
``nonzeros()``/``get_triplet()`` measured 0.07 s + 0.09 s for 6·10⁵ nonzeros).
"""
from __future__ import annotations

import casadi as ca
import numpy as np
from scipy.sparse import csc_matrix

__all__ = ["NumpyFunction", "as_csc"]


def as_csc(J) -> csc_matrix:
    """A sparse Jacobian as SciPy CSC: a :class:`NumpyFunction` output as it is, a CasADi DM by its
    triplets."""
    if isinstance(J, csc_matrix):
        return J
    r, c = J.sparsity().get_triplet()
    return csc_matrix((np.array(J.nonzeros()).ravel(), (np.asarray(r), np.asarray(c))), shape=J.shape)


class NumpyFunction:
    """``fn(*args)`` with dense inputs; returns dense outputs as 1-D arrays and sparse ones as CSC."""

    def __init__(self, fn: ca.Function):
        self.fn = fn
        self._buf, self._eval = fn.buffer()
        self._args = [np.zeros(fn.nnz_in(i)) for i in range(fn.n_in())]
        self._res = [np.zeros(fn.nnz_out(i)) for i in range(fn.n_out())]
        for i in range(fn.n_in()):
            if not fn.sparsity_in(i).is_dense():
                raise ValueError(f"{fn.name()}: input {i} is not dense")
            self._buf.set_arg(i, memoryview(self._args[i]))
        self._sparse = []
        for i in range(fn.n_out()):
            self._buf.set_res(i, memoryview(self._res[i]))
            sp = fn.sparsity_out(i)
            self._sparse.append(None if sp.is_dense() else
                                (np.array(sp.row(), np.int32), np.array(sp.colind(), np.int32), sp.shape))

    def __call__(self, *args):
        for a, v in zip(self._args, args):
            a[:] = np.ravel(np.asarray(v, float))
        self._eval()
        out = []
        for r, sp in zip(self._res, self._sparse):
            out.append(r.copy() if sp is None else csc_matrix((r.copy(), sp[0], sp[1]), shape=sp[2]))
        return out[0] if len(out) == 1 else tuple(out)
