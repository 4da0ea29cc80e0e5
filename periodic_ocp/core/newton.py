"""Square periodic-response solves by Newton's method with a reused sparse LU factorisation.

A solve with every input fixed and a zero objective (the plant evaluation of the T-matrix controller
and of the non-gradient search) is a square nonlinear system ``g_E(w_F) = b_E``: the equality rows
``E`` of the NLP in its free variables ``F``.  IPOPT solves it in 2–3 interior-point iterations but
pays a fill-reducing ordering, a multiplier initialisation and a factorisation of the whole KKT
matrix per iteration (0.32–0.41 s CPU on the 10-mode Ch. 8 rotor, 48 elements; here 0.07 s: one
SuperLU factorisation costs 0.09 s, a step 0.004 s).  Here the Jacobian ``A = ∂g_E/∂w_F``
is factored once (SuperLU, :func:`sparse_lu`) and kept: every solve of the same structure (the
next plant evaluation) takes Broyden steps on that factorisation (superlinear, one sparse
triangular solve per step) and refactors at the current iterate only when a step does not reduce
the residual.  A root is accepted at ``‖g_E − b_E‖∞ ≤ tol``; no convergence (or a root outside
the free variables' bounds) returns ``None`` and the caller solves with IPOPT.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import csc_matrix
from scipy.sparse.linalg import splu

from .numpy_call import as_csc

__all__ = ["NewtonInfo", "square_structure", "newton_square", "sparse_lu"]

#: SuperLU options of :func:`sparse_lu`.  Measured on the Ch. 8 response Jacobian (10 modes, 48
#: elements: n = 5863, 1.3e5 nonzeros, 7.7e5 in the factors, the same for every setting): COLAMD with
#: scipy's default supernode relaxation 0.094 s per factorisation and 0.0095 s per 8-column solve;
#: relax = 1 0.035 s and 0.0048 s; relax = 4 0.06 s, relax = 16 0.20 s (panel size 4–24: no effect);
#: MMD on AᵀA 0.078 s; a pivot threshold below 1 only adds fill (0.01: 1.17e6 entries)
SPLU_OPTIONS = dict(permc_spec="COLAMD", relax=1, panel_size=8)


def sparse_lu(M: csc_matrix):
    """SuperLU factorisation of a square sparse matrix with :data:`SPLU_OPTIONS`."""
    return splu(M, **SPLU_OPTIONS)


@dataclass
class NewtonInfo:
    """What :func:`newton_square` did."""

    iterations: int
    residual: float           #: ‖g_E − b_E‖∞ at the returned point
    factorizations: int       #: LU factorisations in this solve (0: the kept one served)
    converged: bool


def square_structure(lbx, ubx, lbg, ubg):
    """``(free, eq)`` index arrays if the problem is square — every constraint row either an equality
    or switched off (both bounds infinite) and as many equalities as free variables — else None."""
    free = np.nonzero(lbx != ubx)[0]
    eq_mask = np.isfinite(lbg) & (lbg == ubg)
    off = ~np.isfinite(lbg) & ~np.isfinite(ubg)
    if not np.all(eq_mask | off):
        return None
    eq = np.nonzero(eq_mask)[0]
    if eq.size != free.size or free.size == 0:
        return None
    return free, eq


def _submatrix(J, eq, free) -> csc_matrix:
    return as_csc(J)[eq][:, free].tocsc()


def newton_square(g_fn, jac_fn, w0, p, free, eq, rhs, lbx, ubx, cache: dict, *, tol: float = 1e-10,
                  max_iter: int = 40, max_factorizations: int = 4):
    """Solve ``g(w)[eq] = rhs`` for ``w[free]`` from ``w0``; ``(w, info)`` or ``(None, info)``.

    ``g_fn(w, p) -> g`` and ``jac_fn(w, p) -> (g, ∂g/∂w)`` are CasADi functions (or their
    :class:`~.numpy_call.NumpyFunction` wrappers); ``cache`` holds the
    kept factorisation (key ``"lu"``) between calls of one structure.  Steps: Broyden's method on
    the kept factorisation ``B0`` (Kelley, *Iterative Methods for Linear and Nonlinear Equations*,
    1995, Alg. ``brsol`` with full steps: ``z = −B0⁻¹F``, ``z += s_{j+1} s_jᵀz/‖s_j‖²``,
    ``s_{n+1} = z/(1 − s_nᵀz/‖s_n‖²)``), restarted on a fresh factorisation at the current iterate
    when a step does not reduce ``‖F‖∞``.
    """
    w = np.array(w0, float)
    x = w[free].copy()
    nfact = 0
    info = NewtonInfo(0, np.inf, 0, False)

    def F(x):
        w[free] = x
        return np.array(g_fn(w, p)).ravel()[eq] - rhs

    def factor(x):
        nonlocal nfact
        w[free] = x
        _, J = jac_fn(w, p)
        nfact += 1
        try:
            cache["lu"] = sparse_lu(_submatrix(J, eq, free))
        except RuntimeError:  # singular
            cache["lu"] = None
        return cache["lu"]

    lu = cache.get("lu") or factor(x)
    if lu is None:
        return None, info
    f = F(x)
    r = float(np.max(np.abs(f)))
    steps: list = []
    for it in range(max_iter + 1):
        info = NewtonInfo(it, r, nfact, False)
        if not np.isfinite(r):
            return None, info
        if r <= tol:
            break
        if it == max_iter:
            return None, info
        z = -lu.solve(f)
        for j in range(len(steps) - 1):
            sj = steps[j]
            z += steps[j + 1] * (sj @ z) / (sj @ sj)
        if steps:
            sn = steps[-1]
            den = 1.0 - (sn @ z) / (sn @ sn)
            if abs(den) < 1e-12:
                return None, info
            z /= den
        x_new = x + z
        f_new = F(x_new)
        r_new = float(np.max(np.abs(f_new)))
        if not r_new < r:  # no decrease: restart from a fresh factorisation here
            if nfact >= max_factorizations:
                return None, info
            lu = factor(x)
            if lu is None:
                return None, info
            steps = []   # f is still F(x): the rejected step did not move x
            continue
        x, f, r = x_new, f_new, r_new
        steps.append(z)
    w[free] = x
    if np.any(x < lbx[free]) or np.any(x > ubx[free]):
        return None, info
    info.converged = True
    return w, info
