"""Constraint Jacobian and Lagrangian Hessian of the collocation NLP from per-node SX blocks.

CasADi differentiates an MX graph that maps one SX node function over the grid by mapping the
node's *forward/reverse derivative functions*, whose seeds are symbolic: for the 10-mode rotor that
is 491k instructions per node for the Jacobian (36 directions) and 829k for the Hessian (25
directions over one adjoint), against 124k and 226k for the SX Jacobian and Hessian of the same
node, whose unit seeds CasADi folds away (measured, see ``scripts/bench_ocp.py``).

Here every nonlinear constraint of the NLP is an affine image of the node outputs
``o_k = [res; y; path](t_k, z_k)`` with ``z_k = (x_k, x'_k, u_k, p) = S_k w`` a constant linear map
of the primal vector ``w`` (a selection of lifted variables, or the collocation derivative of the
element's states: this is how :meth:`PeriodicOCP.build` transcribes them), so

    g(w) = G(w, O),        O = [o_1 … o_n],   G affine in O with constant ∂G/∂O = D,
    ∂g/∂w = ∂G/∂w + D · blkdiag_k(∂o_k/∂z_k) · S_k,
    ∇²L   = ∇²_w(σ f + λᵀ G)|_O  +  Σ_k S_kᵀ ∇²_z(μ_kᵀ o_k) S_k,     μ = Dᵀ λ,

where the first parts hold only the small user constraints (trim, inflow) and the objective (built
by CasADi on the graph with O symbolic) and the node blocks come from one SX function each
(:func:`node_block_functions`), mapped over the nodes and scattered by constant sparse matrices.
The node functions may be replaced by compiled ones (:mod:`.compiled`).
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
from scipy.sparse import coo_matrix

__all__ = ["NodeCall", "node_block_functions", "explicit_derivatives"]


@dataclass
class NodeCall:
    """The mapped node function of an NLP: the SX node function, its call inputs (a DM row of
    times and MX selections of ``w``) and the MX outputs of the call.  :meth:`derivatives` builds
    (once per mode) the explicit derivative functions of :func:`explicit_derivatives`."""

    fn: ca.Function
    inputs: list
    outputs: list
    cache: dict = field(default_factory=dict, repr=False)

    def derivatives(self, nlp: dict, compiled: str | bool = False, flags: str = "-O1") -> dict:
        """``{"jac_g", "hess_lag", "nlp", "compile"}``; ``compiled`` (True or ``"background"``) loads
        the node functions from C compiled with ``flags`` (cached on disk, :mod:`.compiled`),
        falling back to the SX virtual machine when that fails (``compile`` tells what happened);
        ``"background"`` compiles on a cache miss in a detached process and meanwhile uses the
        virtual machine: call again once ``compile.library`` exists."""
        key = (compiled, flags)
        d = self.cache.get(key)
        if d is not None and d["compile"] is not None and d["compile"].pending \
                and os.path.exists(d["compile"].library):
            del self.cache[key]  # the background compilation has finished
        if key not in self.cache:
            t0 = time.perf_counter()
            if "blocks" not in self.cache:
                self.cache["blocks"] = node_block_functions(self.fn)
            blocks = self.cache["blocks"]
            functions, info = None, None
            if compiled:
                from .compiled import compile_functions

                # adj1_node: CasADi's reverse mode of the compiled node (only the final multiplier
                # evaluation of nlpsol needs it)
                functions, info = compile_functions(
                    [blocks[k] for k in ("node", "node_jac", "node_hess")] + [self.fn.reverse(1)], flags=flags,
                    background=compiled == "background", key=blocks["key"])
            d = explicit_derivatives(nlp, self, blocks, functions)
            d["compile"] = info
            d["build_time_s"] = time.perf_counter() - t0
            self.cache[key] = d
        return self.cache[key]


_BLOCKS: dict = {}  # node_block_functions of this process, by the node function's serialisation


def node_block_functions(fn: ca.Function) -> dict:
    """SX functions of one node ``(t, x, xd, u, p)``: ``node_jac -> (o, nz of ∂o/∂z)`` and
    ``node_hess(…, mu) -> nz of triu ∇²_z(muᵀ o)``, with their sparsity patterns (z = x, xd, u, p).
    Built once per process for equal node functions (e.g. every NLP of one rotor model)."""
    ser = fn.serialize()
    if ser in _BLOCKS:
        return _BLOCKS[ser]
    if len(_BLOCKS) >= 8:
        _BLOCKS.pop(next(iter(_BLOCKS)))
    _BLOCKS[ser] = out = _node_blocks(fn, ser)
    return out


def _node_blocks(fn: ca.Function, ser: str) -> dict:
    ins = fn.sx_in()
    z = ca.vertcat(*ins[1:])
    o = ca.vertcat(*fn.call(ins))
    J = ca.jacobian(o, z)
    mu = ca.SX.sym("mu", o.numel())
    H = ca.triu(ca.hessian(ca.dot(mu, o), z)[0])
    names = fn.name_in()
    jac = ca.Function("node_jac", ins, [o, ca.vertcat(*J.nonzeros()) if J.nnz() else ca.SX(0, 1)],
                      names, ["o", "jac"])
    hess = ca.Function("node_hess", ins + [mu], [ca.vertcat(*H.nonzeros()) if H.nnz() else ca.SX(0, 1)],
                       names + ["mu"], ["hess"])
    # the node function determines the others: its serialisation (plus this recipe's version) keys
    # the compiled library
    key = b"node_blocks/1:" + ser.encode()
    return dict(node=fn, node_jac=jac, node_hess=hess, jac_sp=J.sparsity(), hess_sp=H.sparsity(),
                n_out=o.numel(), n_z=z.numel(), key=key)


def _scatter(rows, cols, shape, weights=None, sources=None, n_sources=None):
    """Sparsity of the triplets (duplicates summed) and the matrix taking the source values to its
    nonzeros (CCS order): triplet i adds ``weights[i] * value[sources[i]]`` (default weight 1, source
    i)."""
    rows, cols = np.asarray(rows, int), np.asarray(cols, int)
    weights = np.ones(rows.size) if weights is None else np.asarray(weights, float)
    sources = np.arange(rows.size) if sources is None else np.asarray(sources, int)
    n_sources = rows.size if n_sources is None else int(n_sources)
    pat = coo_matrix((np.ones(rows.size), (rows, cols)), shape=shape).tocsc()
    pat.sum_duplicates()
    pat.sort_indices()
    sp = ca.Sparsity(shape[0], shape[1], pat.indptr.tolist(), pat.indices.tolist())
    # position of every triplet among the nonzeros: CCS order is (column, row) lexicographic
    key = cols * shape[0] + rows
    pkey = np.repeat(np.arange(shape[1]), np.diff(pat.indptr)) * shape[0] + pat.indices
    pos = np.searchsorted(pkey, key)
    S = coo_matrix((weights, (pos, sources)), shape=(pat.nnz, n_sources)).tocsc()
    S.sum_duplicates()
    S.sort_indices()
    Sdm = ca.DM(ca.Sparsity(S.shape[0], S.shape[1], S.indptr.tolist(), S.indices.tolist()), S.data.tolist())
    return sp, Sdm


def _linear_map(exprs, w):
    """``(A, b)`` with ``vec(exprs) = A w + b`` (scipy CSR ``A``); raises unless every entry is affine
    in ``w`` (a selection of one entry, or a linear combination such as the collocation derivative)."""
    from scipy.sparse import csr_matrix

    e = ca.vertcat(*[ca.vec(x) for x in exprs])
    if e.numel() == 0:
        return csr_matrix((0, w.numel())), np.zeros(0)
    Jx = ca.jacobian(e, w)
    if ca.depends_on(Jx, w):
        raise ValueError("node inputs are not affine in the primal vector")
    Jd = ca.Function("lin_jac", [w], [Jx, e])
    J0, e0 = Jd(np.zeros(w.numel()))
    r, c = J0.sparsity().get_triplet()
    A = csr_matrix((np.array(J0.nonzeros()), (np.asarray(r, int), np.asarray(c, int))), shape=J0.shape)
    A.sort_indices()
    return A, np.array(e0).ravel()


def _expand_rows(S, zrows):
    """For every entry of ``zrows`` (rows of the CSR matrix ``S``): (triplet number, column, value) of
    each nonzero of that row, concatenated."""
    cnt = np.diff(S.indptr)[zrows]
    src = np.repeat(np.arange(zrows.size), cnt)
    start = np.repeat(S.indptr[zrows] - np.concatenate([[0], np.cumsum(cnt)[:-1]]), cnt)
    k = np.arange(src.size) + start
    return src, S.indices[k], S.data[k]


def _node_input_map(zin, w, nn: int, nz: int):
    """The constant sparse map ``S`` (nz nn × nw, CSR) with ``z_k = S[k nz:(k+1) nz] w`` for every node
    ``k`` (z = the node's inputs after ``t``): per-node inputs are (n_i, nn) matrices, a global input
    (the parameters) is one column shared by every node."""
    from scipy.sparse import coo_matrix as coo

    rows, cols, vals = [], [], []
    r0 = 0
    for inp in zin:
        m = inp.size1()
        if m == 0:
            continue
        A, _ = _linear_map([inp], w)
        A = A.tocoo()
        if inp.size2() == nn:  # entry (i, k) of the input is row i + m k of vec(inp)
            i, k = A.row % m, A.row // m
            rows.append(k * nz + r0 + i)
            cols.append(A.col)
            vals.append(A.data)
        else:  # global: the same rows at every node
            for k in range(nn):
                rows.append(k * nz + r0 + A.row)
                cols.append(A.col)
                vals.append(A.data)
        r0 += m
    S = coo((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(nz * nn, w.numel())).tocsr()
    S.sum_duplicates()
    S.sort_indices()
    return S


def explicit_derivatives(nlp: dict, call: NodeCall, blocks: dict, functions: dict | None = None) -> dict:
    """``jac_g`` and ``hess_lag`` functions of ``nlp`` for :func:`casadi.nlpsol` (options of the same
    names), and an ``nlp`` whose constraints evaluate the node outputs through ``functions``.

    Parameters
    ----------
    nlp : dict
        ``{"x", "f", "g", "p"}`` (MX) containing the call of ``call``.
    call : NodeCall
    blocks : dict from :func:`node_block_functions`
    functions : dict, optional
        Replacements (e.g. compiled) for ``node``, ``node_jac`` and ``node_hess`` with the same
        signatures; default the SX functions of ``blocks``.
    """
    fns = {k: blocks[k] for k in ("node", "node_jac", "node_hess")}
    fns.update(functions or {})
    w, p = nlp["x"], nlp["p"]
    nw = w.numel()
    T = call.inputs[0]
    zin = call.inputs[1:]
    nn = int(T.numel())
    no, nz = blocks["n_out"], blocks["n_z"]
    sizes = [o.size1() for o in call.outputs]
    Os = ca.MX.sym("O", no, nn)
    parts, off = [], 0
    for s in sizes:
        parts.append(Os[off:off + s, :])
        off += s
    g_O = ca.graph_substitute(nlp["g"], list(call.outputs), parts)
    f_O = ca.graph_substitute(nlp["f"], list(call.outputs), parts)
    vO = ca.vec(Os)
    if ca.depends_on(f_O, vO) or any(ca.which_depends(g_O, ca.vertcat(vO, w), 2, True)[:no * nn]):
        raise ValueError("the NLP is not affine in the node outputs")

    # every node's z = (x, xd, u, p) as a constant linear map of w: a selection of lifted variables,
    # or a combination (the collocation derivative of the element's states, controls of their
    # coefficients)
    S = _node_input_map(zin, w, nn, nz)
    zin_mx = list(zin)

    # Jacobian: dg/dw = dG/dw + D blkdiag(do_k/dz_k) S
    D = ca.jacobian(g_O, vO)
    Dfun = ca.Function("D", [w, Os, p], [D])
    Dnum = Dfun(np.zeros(nw), np.zeros((no, nn)), np.zeros(p.numel()))
    jr, jc = blocks["jac_sp"].get_triplet()
    jr, jc = np.asarray(jr, int), np.asarray(jc, int)
    nj = jr.size
    rows = (jr[None, :] + no * np.arange(nn)[:, None]).ravel()
    zcol = (jc[None, :] + nz * np.arange(nn)[:, None]).ravel()
    src, cols, vals = _expand_rows(S, zcol)
    spJO, SJ = _scatter(rows[src], cols, (no * nn, nw), vals, src, nj * nn)
    o_map, jnz = fns["node_jac"].map(nn)(T, *zin_mx)
    JO = ca.MX(spJO, ca.mtimes(SJ, ca.vec(jnz)))
    g_eval = ca.substitute(g_O, Os, o_map)
    J = ca.jacobian(g_O, w) + ca.mtimes(ca.DM(Dnum), JO)
    jac_g = ca.Function("nlp_jac_g", [w, p], [g_eval, J], ["x", "p"], ["g", "jac_g_x"])

    # Hessian of the Lagrangian: graph part with O fixed + Σ_k S_kᵀ H_k S_k with mu = D' lam; the
    # node blocks are upper triangles h_ab (a ≤ b): H_w[c1, c2] gets S[a, c1] S[b, c2] h_ab, and
    # its mirror S[b, c1] S[a, c2] h_ab when a ≠ b; only the upper triangle of H_w is kept
    lam_f = ca.MX.sym("lam_f")
    lam_g = ca.MX.sym("lam_g", g_O.numel())
    H_rest = ca.triu(ca.hessian(lam_f * f_O + ca.dot(lam_g, g_O), w)[0])
    mu = ca.reshape(ca.mtimes(ca.DM(Dnum).T, lam_g), no, nn)
    hr, hc = blocks["hess_sp"].get_triplet()
    hr, hc = np.asarray(hr, int), np.asarray(hc, int)
    nh = hr.size
    za = (hr[None, :] + nz * np.arange(nn)[:, None]).ravel()
    zb = (hc[None, :] + nz * np.arange(nn)[:, None]).ravel()
    na, nb = np.diff(S.indptr)[za], np.diff(S.indptr)[zb]
    npair = na * nb
    t = np.repeat(np.arange(za.size), npair)
    q = np.arange(t.size) - np.repeat(np.concatenate([[0], np.cumsum(npair)[:-1]]), npair)
    ka = S.indptr[za[t]] + q // nb[t]
    kb = S.indptr[zb[t]] + q % nb[t]
    c1, c2, v = S.indices[ka], S.indices[kb], S.data[ka] * S.data[kb]
    off_diag = za[t] != zb[t]
    r_all = np.concatenate([c1, c2[off_diag]])
    c_all = np.concatenate([c2, c1[off_diag]])
    v_all = np.concatenate([v, v[off_diag]])
    t_all = np.concatenate([t, t[off_diag]])
    keep = r_all <= c_all
    spHO, SH = _scatter(r_all[keep], c_all[keep], (nw, nw), v_all[keep], t_all[keep], nh * nn)
    hnz = fns["node_hess"].map(nn)(T, *zin_mx, mu)
    HO = ca.MX(spHO, ca.mtimes(SH, ca.vec(hnz)))
    # the node blocks do not depend on the (symbolic) O; H_rest neither
    H_rest = ca.substitute(H_rest, Os, ca.DM.zeros(no, nn))
    hess = ca.Function("nlp_hess_l", [w, p, lam_f, lam_g], [H_rest + HO],
                       ["x", "p", "lam_f", "lam_g"], ["hess_gamma_x_x"])
    outs = fns["node"].map(nn)(T, *zin_mx)
    O_eval = ca.vertcat(*outs) if isinstance(outs, (list, tuple)) else outs
    return dict(jac_g=jac_g, hess_lag=hess, nlp=dict(nlp, g=ca.substitute(g_O, Os, O_eval)))
