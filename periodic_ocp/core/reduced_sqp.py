"""Reduced-space SQP for OCPs whose inputs determine everything else (the joint trim + response OCP).

When every free variable of the NLP but the control coefficients ``c`` (a few harmonic
coefficients) is fixed by as many equality rows — the collocated periodic response, the Fourier
accumulators and the trim equations — the NLP ``min f(w) s.t. g_E(w) = 0, l ≤ g_I(w) ≤ u`` is the
problem in ``c`` alone, ``min F(c) = f(D(c), c)``, with the dependent variables ``D(c)`` given by
the implicit-function theorem.  Each iteration here (Nocedal & Wright, *Numerical Optimization*,
2006, §18.5 reduced-Hessian SQP, feasible-path variant):

1. ``D`` from the square solve ``g_E(D, c) = 0`` (:func:`~.newton.newton_square`, Broyden steps on a
   kept SuperLU factorisation, started from the first-order prediction ``D + Z Δc``);
2. the sensitivities ``Z = dD/dc = −J_D⁻¹ J_c`` and the equality multipliers
   ``J_Dᵀ λ = −(∇_D f + J_{I,D}ᵀ μ)`` (the adjoint) by solves with a factorisation at the accepted
   point (after a step below 1 % of the inputs the kept one, refined iteratively against the
   current Jacobian; a fresh factorisation when refinement stalls);
3. the reduced gradient ``∇F = ∇_c f + Zᵀ ∇_D f``, the exact reduced Hessian
   ``H_r = [Z; I]ᵀ ∇²_{ww} L(w, λ, μ) [Z; I]`` (the NLP's own Lagrangian Hessian), and the linearised
   inequality rows ``A = J_{I,c} + J_{I,D} Z``;
4. the dense QP ``min ½ dᵀ H_r d + ∇Fᵀ d`` s.t. the linearised rows and the coefficient bounds
   (CasADi's ``qpoases`` on a screened working set of the rows, :func:`_screened_qp`), an ℓ1-merit
   backtracking line search on re-solved responses.

It stops at a KKT point of the full NLP — stationarity of the reduced Lagrangian with the last
multipliers and complementarity (≤ ``tol``), or a Newton decrement ≤ ``decrement``, the rows met —
that passes a second-order check on the null space of the active rows; otherwise it reports
failure and the caller (:meth:`PeriodicOCP.solve`) solves with IPOPT.  A warm start with multipliers
at the last solve's point reuses its reduced Hessian and factors.
"""
from __future__ import annotations

import ctypes
import io
import os
import sys
from contextlib import contextmanager, redirect_stdout
from dataclasses import dataclass

import casadi as ca
import numpy as np
from scipy.sparse import csc_matrix

from .newton import newton_square, sparse_lu
from .numpy_call import as_csc

__all__ = ["ReducedInfo", "reduced_structure", "reduced_sqp"]


@dataclass
class ReducedInfo:
    """What :func:`reduced_sqp` did."""

    iterations: int
    response_solves: int
    factorizations: int
    stationarity: float      #: ‖∇F + Aᵀμ + μ_c‖∞ of the last QP (reduced KKT residual)
    infeasibility: float     #: largest violation of an inequality row or ‖g_E‖∞
    converged: bool
    message: str = ""


def reduced_structure(lbx, ubx, lbg, ubg, inputs: np.ndarray, input_rows=()):
    """``(ind, dep, eq, rest)`` index arrays when the free variables other than ``inputs`` are as
    many as the equality rows that involve them (the response is square given the inputs), else
    None.  ``input_rows``: rows that involve the inputs only (e.g. a zero-mean condition on a
    control); their equalities join the inequality rows ``rest`` as constraints of the QP."""
    inputs = np.asarray(inputs, int)
    free = np.nonzero(lbx != ubx)[0]
    ind = np.intersect1d(free, inputs)
    if ind.size == 0:
        return None
    dep = np.setdiff1d(free, ind)
    on_inputs = np.zeros(lbg.size, bool)
    on_inputs[np.asarray(input_rows, int)] = True
    is_eq = np.isfinite(lbg) & (lbg == ubg)
    eq = np.nonzero(is_eq & ~on_inputs)[0]
    rest = np.nonzero((np.isfinite(lbg) | np.isfinite(ubg)) & ~(is_eq & ~on_inputs))[0]
    if eq.size != dep.size:
        return None
    return ind, dep, eq, rest


class _Factor:
    """Solves with J_D by a kept LU factorisation, iteratively refined against the current J_D."""

    def __init__(self, cache: dict):
        self.cache = cache
        self.factorizations = 0

    def refactor(self, JD: csc_matrix):
        self.factorizations += 1
        self.cache["lu"] = sparse_lu(JD)

    def solve(self, JD: csc_matrix, rhs: np.ndarray, trans: bool = False, tol: float = 1e-12,
              max_steps: int = 8, rate: float = 0.25) -> np.ndarray:
        op = JD.T if trans else JD
        t = "T" if trans else "N"
        if self.cache.get("lu") is None:
            self.refactor(JD)
        for attempt in range(2):
            lu = self.cache["lu"]
            x = lu.solve(rhs, trans=t)
            scale = max(np.max(np.abs(rhs)), 1e-300)
            prev = np.inf
            for _ in range(max_steps):
                r = rhs - op @ x
                err = np.max(np.abs(r)) / scale
                if err <= tol:
                    return x
                if err > rate * prev:   # slow refinement: the kept factors are too far from J_D
                    break
                prev = err
                x = x + lu.solve(r, trans=t)
            if attempt == 0:
                self.refactor(JD)
        r = rhs - op @ x
        if np.max(np.abs(r)) / scale > 1e-9:
            raise np.linalg.LinAlgError("reduced SQP: the response Jacobian is singular")
        return x


_LIBC = ctypes.CDLL(None)


@contextmanager
def _quiet_stdout():
    """Silence stdout around a QP: qpOASES prints its copyright banner at the first solve of each
    instance, whatever its print level (through CasADi's output stream, which the Python module sends
    to ``sys.stdout``; file descriptor 1 as well, for C code writing there)."""
    sys.stdout.flush()
    fd = os.dup(1)
    try:
        with open(os.devnull, "w") as null, redirect_stdout(io.StringIO()):
            os.dup2(null.fileno(), 1)
            yield
    finally:
        _LIBC.fflush(None)   # C's buffered output goes to /dev/null, not to the restored stdout
        os.dup2(fd, 1)
        os.close(fd)


def _qp_solver(nI: int, nA: int, cache: dict):
    """The dense QP solver of one structure.  qpOASES: on the Duffing test problem (4 coefficients,
    tightened path rows of near-parallel samples) it meets the bound rows exactly and the SQP
    converges in 2 iterations to the optimum of IPOPT without bound relaxation (3e-13); DAQP returned
    ascent steps there (line search failure) and HiGHS violated the rows by 1e-10."""
    key = ("qp", nI, nA)
    if key not in cache:
        opts = {"error_on_fail": False, "printLevel": "none", "sparse": False}
        with _quiet_stdout():
            cache[key] = ca.conic("reduced_qp", "qpoases",
                                  {"h": ca.Sparsity.dense(nI, nI), "a": ca.Sparsity.dense(nA, nI)}, opts)
    return cache[key]


def _complementarity(mu, g, lb, ub, mu_c, c, lbc, ubc) -> float:
    """max |μ|·(distance to the bound the sign of μ makes active) over the rows and the coefficient
    bounds (CasADi's convention: μ > 0 at an upper bound, μ < 0 at a lower one); ∞ for a multiplier
    on an infinite bound."""
    worst = 0.0
    for m, v, lo, hi in ((mu, g, lb, ub), (mu_c, c, lbc, ubc)):
        up, dn = m > 0, m < 0
        dist = np.zeros(m.size)
        dist[up] = hi[up] - v[up]
        dist[dn] = v[dn] - lo[dn]
        if np.any(up | dn):
            worst = max(worst, float(np.max(np.abs(m[up | dn]) * np.abs(dist[up | dn]))))
    return worst


def _negative_curvature(Hr, A, mu, mu_c, rtol: float = 1e-8) -> bool:
    """Second-order check: the reduced Hessian on the null space of the active rows (nonzero
    multipliers of the QP rows and of the coefficient bounds) has a negative eigenvalue."""
    from scipy.linalg import null_space

    act = [A[np.abs(mu) > 0]] + [np.eye(Hr.shape[0])[np.abs(mu_c) > 0]]
    Aa = np.vstack(act)
    N = null_space(Aa) if Aa.shape[0] else np.eye(Hr.shape[0])
    if N.shape[1] == 0:
        return False
    ev = np.linalg.eigvalsh(N.T @ Hr @ N)
    return bool(ev[0] < -rtol * max(np.max(np.abs(ev)), 1e-300))


def _screened_qp(H, g, A, lba, uba, lbx, ubx, cache: dict, active=None, tol: float = 1e-12):
    """The dense QP ``min ½dᵀHd + gᵀd, lba ≤ A d ≤ uba, lbx ≤ d ≤ ubx`` on a working set of rows.

    The path rows of a harmonic control are thousands of near-parallel samples (4216 on the Ch. 8
    OCP, 11 240 on its 32-coefficient variant) of which a few are active: the QP is solved on the
    rows nearest to their bounds in the step's space (slack / row norm, at least 64, with the rows
    active in ``active``), the solution checked against every row, the violated ones added and the
    working set doubled until none is violated — then it is the solution of the full QP (a relaxation
    whose solution is feasible).  Returns ``(d, lam_a (all rows), lam_x, ok)``."""
    m, n = A.shape
    norm = np.maximum(np.linalg.norm(A, axis=1), 1e-300)
    slack = np.minimum(np.where(np.isfinite(uba), uba, np.inf), np.where(np.isfinite(lba), -lba, np.inf)) / norm
    order = np.argsort(slack)
    k = min(m, 64)
    work = set(order[:k].tolist())
    if active is not None:
        work |= set(np.nonzero(np.abs(active) > 0)[0].tolist())
    while True:
        rows = np.array(sorted(work), int)
        size = min(m, 1 << int(np.ceil(np.log2(max(rows.size, 1)))))   # a few cached QP sizes
        pad = size - rows.size
        Aw = np.vstack([A[rows], np.zeros((pad, n))])
        lw = np.concatenate([lba[rows], np.full(pad, -np.inf)])
        uw = np.concatenate([uba[rows], np.full(pad, np.inf)])
        qp = _qp_solver(n, size, cache)
        with _quiet_stdout():
            sol = qp(h=H, g=g, a=Aw, lba=lw, uba=uw, lbx=lbx, ubx=ubx)
        ok = bool(qp.stats().get("success", True))
        d = np.asarray(sol["x"], float).ravel()
        Ad = A @ d
        viol = np.maximum(Ad - uba, lba - Ad) / norm
        bad = np.nonzero(viol > tol * (1.0 + np.max(np.abs(d), initial=0.0)))[0]
        if bad.size == 0 or rows.size == m or not ok:
            lam = np.zeros(m)
            lam[rows] = np.asarray(sol["lam_a"], float).ravel()[:rows.size]
            return d, lam, np.asarray(sol["lam_x"], float).ravel(), ok
        # the violated rows (worst first) and as many of the nearest others again
        add = bad[np.argsort(-viol[bad])]
        work |= set(add.tolist())
        work |= set(order[:min(m, 2 * len(work))].tolist())


def reduced_sqp(fns: dict, w0, p, inputs, lbx, ubx, lbg, ubg, cache: dict, *, tol: float = 1e-9,
                max_iter: int = 50, newton_tol: float = 1e-12, lam_x0=None, lam_g0=None,
                decrement: float = 1e-12):
    """Solve the NLP by reduced-space SQP from ``w0``; ``(result, info)``, ``result`` None on failure.

    ``fns``: functions (CasADi, or :class:`~.numpy_call.NumpyFunction`) ``g(w, p)``,
    ``jac_g(w, p) -> (g, ∂g/∂w)``, ``f_grad(w, p) -> (f, ∇f)``, ``hess_lag(w, p, σ, λ) -> triu ∇²L``.
    ``inputs``: indices of the control coefficients in ``w``.  ``cache`` keeps the factorisation and
    the QP solver between calls of one structure.  ``tol``: reduced KKT residual relative to
    ``max(1, |f|)``.  ``lam_x0``/``lam_g0``: multipliers of a neighbouring solution (a warm start
    that is already optimal then stops after one Jacobian, without a QP).
    """
    g_fn, jac_fn, fg_fn, hess_fn = fns["g"], fns["jac_g"], fns["f_grad"], fns["hess_lag"]
    if "input_rows" not in cache:
        # rows with no structural entry in a dependent column involve the inputs only
        _, J0 = jac_fn(np.clip(np.array(w0, float), lbx, ubx), p)
        J0 = as_csc(J0)
        dep0 = np.setdiff1d(np.nonzero(lbx != ubx)[0], np.asarray(inputs, int))
        involved = np.zeros(J0.shape[0], bool)
        involved[J0[:, dep0].indices] = True
        cache["input_rows"] = np.nonzero(~involved)[0]
    st = reduced_structure(lbx, ubx, lbg, ubg, inputs, cache["input_rows"])
    if st is None:
        return None, ReducedInfo(0, 0, 0, np.inf, np.inf, False, "not a reduced (square given the inputs) problem")
    I, D, E, Q = st
    nI = I.size
    fac = _Factor(cache)
    rhs_E = lbg[E]
    lbQ, ubQ = lbg[Q], ubg[Q]
    solves = [0]

    def response(w_start):
        solves[0] += 1
        w, _ = newton_square(g_fn, jac_fn, w_start, p, D, E, rhs_E, lbx, ubx, cache, tol=newton_tol)
        return w

    def violation(gq):
        return float(max(np.max(gq - ubQ, initial=0.0), np.max(lbQ - gq, initial=0.0)))

    def dense(v):
        return np.asarray(v, float).ravel()

    w = np.clip(np.array(w0, float), lbx, ubx)
    info = ReducedInfo(0, 0, 0, np.inf, np.inf, False)
    w = response(w)
    if w is None:
        return None, ReducedInfo(0, 1, fac.factorizations, np.inf, np.inf, False, "response solve failed")
    nu = 0.0          # ℓ1 penalty of the inequality rows
    mu = np.zeros(Q.size) if lam_g0 is None else np.asarray(lam_g0, float)[Q].copy()
    W = np.zeros((w.size, nI))
    W[I, np.arange(nI)] = 1.0
    lam = np.zeros(lbg.size)
    mu_c = np.zeros(nI) if lam_x0 is None else np.asarray(lam_x0, float)[I].copy()
    Hr = Hinv = None   # the last reduced Hessian and its inverse (none before the first QP)
    last_step = np.inf
    # a warm start (multipliers given) from the solution of the last solve of this structure: its
    # factors and reduced Hessian serve the first iteration (a re-solve after a small change of a
    # bound or a datum)
    kept = cache.get("last")
    kept = kept if (lam_g0 is not None and kept is not None and kept[0].shape == w.shape
                    and np.max(np.abs(kept[0] - w)) <= 1e-9 * (1.0 + np.max(np.abs(w)))) else None
    if kept is not None:
        last_step = 0.0
    for it in range(max_iter + 1):
        gv, J = jac_fn(w, p)
        gv = dense(gv)
        J = as_csc(J)
        JE = J[E]
        JD = JE[:, D].tocsc()
        if last_step > 1e-2 * (1.0 + np.max(np.abs(w[I]))):
            # at the accepted point: exact sensitivities now, Newton's start next; after a short
            # step (the convergence check of quadratic convergence) the kept factors, refined, serve
            fac.refactor(JD)
        f, gf = fg_fn(w, p)
        f, gf = float(dense(f)[0]), dense(gf)
        Z = -fac.solve(JD, JE[:, I].toarray())
        JQ = J[Q]
        JQD = JQ[:, D]
        A = JQ[:, I].toarray() + JQD @ Z
        gr = gf[I] + Z.T @ gf[D]
        gq = gv[Q]
        viol = violation(gq)
        scale = max(1.0, abs(f))
        # KKT of the NLP at w with the last multipliers (before a Hessian is evaluated): the QP's
        # multipliers are sign-feasible and its active rows hold at w (linear rows exactly)
        kkt = float(np.max(np.abs(gr + A.T @ mu + mu_c), initial=0.0))
        # complementarity: a multiplier only on a row (or coefficient bound) that is active at w — a
        # warm start whose bounds moved (a wider device limit) leaves the old multipliers on rows that
        # are now slack
        comp = _complementarity(mu, gq, lbQ, ubQ, mu_c, w[I], lbx[I], ubx[I])
        kkt = max(kkt, comp)
        info = ReducedInfo(it, solves[0], fac.factorizations, kkt, viol, False)
        # or the Newton decrement ½ rᵀ H_r⁻¹ r of the last reduced Hessian (Boyd & Vandenberghe,
        # Convex Optimization, §9.5.1: the objective's distance to the optimum of the local model)
        # below ``decrement`` relative to |f| — one Jacobian and factorisation fewer under
        # quadratic convergence
        r = gr + A.T @ mu + mu_c
        dec = 0.5 * float(r @ Hinv @ r) if it > 0 else np.inf
        # (at the start only with given multipliers: no curvature is known there yet)
        if viol <= 1e-8 and (kkt <= tol * scale or dec <= decrement * scale) and (it > 0 or lam_g0 is not None):
            if it > 0 and _negative_curvature(Hr, A, mu, mu_c):
                # a stationary point that is not a minimum (a saddle of a nonconvex problem): IPOPT,
                # whose inertia-corrected steps leave it, solves the problem instead
                info.message = "stationary point with negative reduced curvature"
                return None, info
            info.converged = True
            break
        if it == max_iter:
            info.message = "iteration limit"
            return None, info
        W[D] = Z
        if it == 0 and kept is not None:
            Hr = kept[1]    # a warm start at the point of the last solve: its reduced Hessian
        else:
            lam[:] = 0.0
            lam[Q] = mu
            lam[E] = -fac.solve(JD, gf[D] + JQD.T @ mu, trans=True)
            Hu = hess_fn(w, p, 1.0, lam)
            Hu = as_csc(Hu)
            S = W.T @ (Hu @ W)
            Hr = S + S.T - (W * Hu.diagonal()[:, None]).T @ W
        ev, V = np.linalg.eigh(0.5 * (Hr + Hr.T))
        floor = 1e-8 * max(np.max(np.abs(ev)), 1e-12)
        Hr_pd = (V * np.maximum(ev, floor)) @ V.T
        Hinv = (V / np.maximum(ev, floor)) @ V.T
        d, mu_new, mu_c, qp_ok = _screened_qp(Hr_pd, gr, A, lbQ - gq, ubQ - gq, lbx[I] - w[I], ubx[I] - w[I],
                                              cache, active=mu)
        if not qp_ok or not np.all(np.isfinite(d)):
            info = ReducedInfo(it, solves[0], fac.factorizations, np.inf, viol, False, "QP failed")
            return None, info
        nu = max(nu, 1.5 * float(np.max(np.abs(mu_new), initial=0.0)))
        phi = f + nu * viol
        slope = gr @ d - nu * viol
        alpha = 1.0
        while True:
            w_try = w + alpha * (W @ d)   # first-order prediction of the response: Newton's start
            w_new = response(w_try)
            if w_new is not None:
                f_new = float(dense(fg_fn(w_new, p)[0])[0])
                phi_new = f_new + nu * violation(dense(g_fn(w_new, p))[Q])
                if phi_new <= phi + 1e-4 * alpha * min(slope, 0.0) or abs(phi_new - phi) <= 1e-14 * scale:
                    break
            alpha *= 0.5
            if alpha < 1e-6:
                info.message = "line search failed"
                return None, info
        w, mu = w_new, mu_new
        last_step = alpha * float(np.max(np.abs(d), initial=0.0))
    # multipliers of the full NLP: λ_E by the adjoint at the final point, μ on the inequality rows,
    # the bound multipliers of the coefficients from the last QP
    lam[:] = 0.0
    lam[Q] = mu
    lam[E] = -fac.solve(JD, gf[D] + JQD.T @ mu, trans=True)
    # bound multipliers from the full KKT condition ∇f + Jᵀλ + λ_x = 0: the QP's on the inputs, ~0 on
    # the dependent variables, and those of fixed variables (e.g. the sensitivity of the optimum to
    # a parameter held fixed)
    lam_x = -(gf + J.T @ lam)
    lam_x[D] = 0.0
    if Hr is not None:
        cache["last"] = (w.copy(), Hr)
    info.iterations = it
    info.response_solves = solves[0]
    info.factorizations = fac.factorizations
    return dict(x=w, f=f, lam_x=lam_x, lam_g=lam.copy()), info
