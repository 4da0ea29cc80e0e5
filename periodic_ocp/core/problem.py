"""The periodic optimal-control NLP: collocation, Fourier accumulators, controls, parameters.

A :class:`PeriodicOCP` is declared from

* an implicit residual ``r(t, x, x', u, p) = 0`` (a CasADi ``Function``, SX-expandable), so that
  second-order systems ``M q'' + C(t) q' + K(t) q = F`` need no mass-matrix inverse;
* optional outputs ``y(t, x, x', u, p)`` whose Fourier coefficients are wanted (hub loads, the
  support force …) — registered with :meth:`PeriodicOCP.add_harmonics`;
* controls (:mod:`periodic_ocp.core.controls`), linear in their decision variables;
* global parameters (trim, inflow …) with bounds;
* an objective and constraints written on a :class:`Symbols` object (harmonic coefficients,
  parameters, control variables);
* path constraints ``g(t, x, x', u, p)`` imposed at every collocation point.

Transcription (research/ocp_anchors.md §4.2, §8): the per-element residuals, end value and Fourier
contributions are one SX ``Function`` mapped over the elements; periodicity is folded into the last
continuity equation; Fourier coefficients are lifted as running-sum accumulator variables (banded
Jacobian, sparse Hessian); ``nlpsol(..., expand=True)``.

A solve with inputs fixed (the periodic response of the controllers and the search) uses the same
transcription without those inputs' path rows (:meth:`Transcription.without`); control path bounds
may be given per solve (``solve(control_bounds=...)``) on the same NLP.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import casadi as ca
import numpy as np

from .collocation import CollocationGrid
from .controls import FreeControl, HarmonicControl
from .fourier import FourierProjection, coefficient_labels
from .newton import newton_square, square_structure
from .node_derivatives import NodeCall
from .solver import IpoptOptions, NlpSolver, SolveError, SolverStats, as_column

__all__ = ["Parameter", "PeriodicOCP", "Symbols", "Solution"]

#: ‖g − b‖∞ at which a square (periodic-response) solve by Newton's method stops.  Measured on the
#: Ch. 8 rotor (10 modes): a root to 1e-10 moves Jz by 5e-10 relative from the root to 1e-13, IPOPT's
#: default tolerance by up to 2.7e-8 (IPOPT at tol 1e-12 agrees with the 1e-13 root to 1e-12);
#: 1e-12 keeps answers that reach a root along different paths (another kept factorisation) equal
#: to ~1e-11 relative
NEWTON_TOL = 1e-12


#: Inputs above which an OCP with inequality rows goes to IPOPT rather than the reduced SQP.  Measured
#: on the Ch. 8 rotor: the 8-coefficient flap + lag OCP 0.48 s reduced vs 1.64 s IPOPT; its
#: 32-coefficient variant (ocp_free: 11 240 sampled path rows, hundreds of them active over the
#: saturated arcs — a degenerate active set for the dense QP) 23.7 s reduced (19 iterations) vs 8.1 s
#: IPOPT (38).  Box bounds alone (the isolator's free-form controls) keep the reduced SQP.
REDUCED_MAX_INPUTS = 16


@dataclass
class Parameter:
    """A global decision variable (vector) of the periodic problem.

    ``input``: an input of the optimisation like a control's coefficients (e.g. the flap harmonics of
    the rotor, the flap stations), held by no equation; the reduced-space SQP
    (:mod:`.reduced_sqp`) optimises the inputs with everything else a function of them.
    """

    name: str
    size: int = 1
    lower: float | np.ndarray = -np.inf
    upper: float | np.ndarray = np.inf
    initial: float | np.ndarray = 0.0
    input: bool = False


@dataclass
class _Harmonics:
    name: str
    outputs: list
    harmonics: list
    projection: FourierProjection
    offset: int  # into the accumulator vector

    @property
    def size(self) -> int:
        return len(self.outputs) * self.projection.n_coef


@dataclass
class _Constraint:
    name: str
    fn: Callable
    lower: object
    upper: object
    size: int = 0


@dataclass
class _PathConstraint:
    name: str
    fn: ca.Function
    lower: np.ndarray
    upper: np.ndarray


class Symbols:
    """Symbolic quantities available to objectives and constraints.

    ``coef[name]`` is a (n_outputs, n_coef) matrix of Fourier coefficients of a registered harmonic
    set; ``p[name]`` a parameter; ``c[name]`` the decision variables of a control; ``q[name]`` a
    problem datum fixed per solve (:meth:`PeriodicOCP.add_data`); ``X0``/``Xc`` the element-start
    and collocation states.
    """

    def __init__(self):
        self.coef: dict[str, ca.MX] = {}
        self.p: dict[str, ca.MX] = {}
        self.c: dict[str, ca.MX] = {}
        self.q: dict[str, ca.MX] = {}
        self.X0 = None
        self.Xc = None


@dataclass
class Transcription:
    """The NLP a :class:`PeriodicOCP` transcribes its declared problem into (built once, reused by
    every solve): the CasADi NLP ``{x, f, g, p}``, variable bounds ``lbx``/``ubx``, constraint bounds
    ``lbg``/``ubg``, the slices of each variable block (``wsl``: "X0", "Xc", "XD" (if lifted), "U", "Y", "A",
    "p:NAME", "c:NAME") and constraint group (``gsl``), the number of Fourier accumulators ``nA``, the
    output rows they project, the per-node function, and the IPOPT instances per option set."""

    nlp: dict
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    gsl: dict
    wsl: dict
    nA: int
    out_rows: list
    node: ca.Function
    transcription_time_s: float
    node_call: object = None  # NodeCall: the per-node function and its call (explicit derivatives)
    solvers: dict = field(default_factory=dict)
    solver: object = None
    jac_g: ca.Function | None = None
    groups: list = field(default_factory=list)  # (name, expression) of every constraint group, in order
    variants: dict = field(default_factory=dict)  # dropped groups -> (nlp, kept rows, NodeCall)
    fourier: object = None  # the sparse node-output -> accumulator map (PeriodicOCP._fourier_matrix)

    def without(self, drop: tuple) -> tuple[dict, np.ndarray, object]:
        """The NLP without the constraint groups ``drop`` (e.g. the path rows of fixed inputs, which a
        periodic-response solve would otherwise carry as unbounded inequalities with slacks), the
        indices of the kept rows in the full ``g`` and its own :class:`NodeCall` (its explicit
        derivatives belong to that NLP; the node blocks and compiled library are shared)."""
        if drop not in self.variants:
            kept = [(nm, e) for nm, e in self.groups if nm not in drop]
            rows = np.concatenate([np.arange(self.gsl[nm].start, self.gsl[nm].stop) for nm, _ in kept])
            nc = self.node_call
            call = None if nc is None else NodeCall(nc.fn, nc.inputs, nc.outputs)
            self.variants[drop] = (dict(self.nlp, g=ca.vertcat(*[e for _, e in kept])), rows, call)
        return self.variants[drop]


class PeriodicOCP:
    """Periodic boundary-value / optimal-control problem on one period.

    Parameters
    ----------
    grid : CollocationGrid
    n_states : int
    residual : casadi.Function
        ``(t, x, xdot, u, p) -> r`` with ``r`` of size ``n_states``.
    controls : list of HarmonicControl / FreeControl
        In the order of ``u``.
    params : list of Parameter
        In the order of ``p`` (concatenated).
    outputs : casadi.Function, optional
        ``(t, x, xdot, u, p) -> y``.
    output_names : list of str, optional
    name : str
    """

    def __init__(self, grid: CollocationGrid, n_states: int, residual: ca.Function, *,
                 controls=(), params=(), outputs: ca.Function | None = None,
                 output_names=None, name: str = "periodic_ocp"):
        self.grid = grid
        self.nx = int(n_states)
        self.residual = residual
        self.controls = list(controls)
        for c in self.controls:
            if isinstance(c, FreeControl):
                c.bind(grid)
        names = [c.name for c in self.controls]
        if len(set(names)) != len(names):
            raise ValueError(f"control names must be distinct: {names}")
        self.params = list(params)
        self.np = int(sum(p.size for p in self.params))
        self.nu = len(self.controls)
        self.outputs = outputs
        self.ny = 0 if outputs is None else int(outputs.size1_out(0))
        self.output_names = list(output_names) if output_names else [f"y{i}" for i in range(self.ny)]
        self.name = name
        self._harm: list[_Harmonics] = []
        self._constraints: list[_Constraint] = []
        self._path: list[_PathConstraint] = []
        self._objective: Callable | None = None
        self._data: dict[str, tuple] = {}
        self._built = None
        #: lift the state derivatives at the collocation points as variables tied by linear rows
        #: (False: the node's x' is the collocation polynomial's derivative, a linear map of the
        #: element's states).  Measured on the Ch. 8 flap + lag OCP (10 modes, 48 elements): without
        #: the lift 5871 instead of 8751 variables, MUMPS factors with 1.72M instead of 1.89M entries
        #: and 4400 instead of 6600 delayed pivots, IPOPT's linear algebra 10 % faster; the same 12
        #: iterations and Jz (scripts/bench_ocp.py).
        self.lift_derivatives = False
        self._check_signature()

    # -- declaration -----------------------------------------------------------------------
    def _check_signature(self):
        f = self.residual
        if f.n_in() != 5:
            raise ValueError("residual must take (t, x, xdot, u, p)")
        sizes = [f.size1_in(i) * f.size2_in(i) for i in range(5)]
        expect = [1, self.nx, self.nx, self.nu, self.np]
        for what, s, e in zip(("t", "x", "xdot", "u", "p"), sizes, expect):
            if s != e and not (e == 0 and s <= 1):
                raise ValueError(f"residual input {what!r} has size {s}, expected {e}")
        if f.size1_out(0) * f.size2_out(0) != self.nx:
            raise ValueError(f"residual output has size {f.size1_out(0)}, expected {self.nx}")

    def _output_index(self, o) -> int:
        if isinstance(o, str):
            if o not in self.output_names:
                raise ValueError(f"unknown output {o!r}; have {self.output_names}")
            return self.output_names.index(o)
        if not 0 <= int(o) < self.ny:
            raise ValueError(f"output index {o} out of range 0..{self.ny - 1}")
        return int(o)

    def add_harmonics(self, name: str, harmonics, outputs=None, exact: bool = True) -> None:
        """Lift the Fourier coefficients of ``outputs`` (names or indices; default all) for use as
        ``sym.coef[name]`` (rows: outputs, columns: :func:`coefficient_labels` of ``harmonics``)."""
        if self.outputs is None:
            raise ValueError("add_harmonics needs an outputs function")
        idx = [self._output_index(o) for o in (outputs if outputs is not None else range(self.ny))]
        offset = sum(h.size for h in self._harm)
        proj = FourierProjection(self.grid, harmonics, exact=exact)
        self._harm.append(_Harmonics(name, idx, list(harmonics), proj, offset))
        self._built = None

    def add_data(self, name: str, size: int, default) -> None:
        """A datum of the objective/constraints given at each solve (``solve(data={name: value})``),
        e.g. normalising weights, so changing it needs no new NLP."""
        self._data[name] = (int(size), as_column(default, int(size), name))
        self._built = None

    def set_data(self, name: str, value) -> None:
        """Change the value a datum takes when ``solve`` is not given it — the NLP is not rebuilt
        (e.g. an inflow field updated between solves)."""
        if name not in self._data:
            raise KeyError(f"unknown problem data {name!r}")
        n = self._data[name][0]
        self._data[name] = (n, as_column(value, n, name))

    def set_objective(self, fn: Callable[[Symbols], ca.MX]) -> None:
        """``fn(sym) -> scalar``; default is 0 (a pure periodic response / feasibility problem)."""
        self._objective = fn
        self._built = None

    def add_constraint(self, name: str, fn: Callable[[Symbols], ca.MX], lower=0.0, upper=0.0) -> None:
        """``lower ≤ fn(sym) ≤ upper`` (a named group; groups can be switched off per solve)."""
        self._constraints.append(_Constraint(name, fn, lower, upper))
        self._built = None

    def add_path_constraint(self, name: str, fn: ca.Function, lower, upper) -> None:
        """``lower ≤ fn(t, x, xdot, u, p) ≤ upper`` at every collocation point."""
        n = fn.size1_out(0)
        self._path.append(_PathConstraint(name, fn, as_column(lower, n, name), as_column(upper, n, name)))
        self._built = None

    # -- transcription ---------------------------------------------------------------------
    def _harmonic_outputs(self) -> list[int]:
        """Output rows that some harmonic set needs (lifted as node variables)."""
        rows = sorted({i for h in self._harm for i in h.outputs})
        return rows

    def _node_function(self) -> ca.Function:
        """Per collocation point: residual, the lifted outputs, path constraints (one SX Function)."""
        nx, nu, npar = self.nx, self.nu, self.np
        t, x, xd = ca.SX.sym("t"), ca.SX.sym("x", nx), ca.SX.sym("xd", nx)
        u, p = ca.SX.sym("u", nu), ca.SX.sym("p", npar)
        outs = [self.residual(t, x, xd, u, p)]
        rows = self._harmonic_outputs()
        if rows:
            y = self.outputs(t, x, xd, u, p)
            outs.append(ca.vertcat(*[y[i] for i in rows]))
        else:
            outs.append(ca.SX(0, 1))
        outs.append(ca.vertcat(*[pc.fn(t, x, xd, u, p) for pc in self._path]) if self._path else ca.SX(0, 1))
        outs = ca.cse(outs)  # residual and outputs are separate calls: share their common subexpressions
        return ca.Function("node", [t, x, xd, u, p], outs, ["t", "x", "xd", "u", "p"], ["res", "y", "path"])

    def _fourier_matrix(self, rows: list[int]) -> np.ndarray:
        """Sparse map L with vec(contrib) = L vec(Y): per element k, the block of every harmonic set
        (column-major (n_out, n_coef)) is Σ_j W_k[c, j] Y[out, k d + j] (exact node projection)."""
        from scipy.sparse import coo_matrix

        g = self.grid
        N, d = g.n_elements, g.degree
        nA = sum(h.size for h in self._harm)
        ny = len(rows)
        r_idx, c_idx, vals = [], [], []
        for h in self._harm:
            W = h.projection.element_node_weights()  # (N, nc, d)
            n_out = len(h.outputs)
            for a, out in enumerate(h.outputs):
                ry = rows.index(out)
                for c in range(h.projection.n_coef):
                    for k in range(N):
                        for j in range(d):
                            r_idx.append(k * nA + h.offset + a + c * n_out)
                            c_idx.append((k * d + j) * ny + ry)
                            vals.append(W[k, c, j])
        return coo_matrix((vals, (r_idx, c_idx)), shape=(nA * N, ny * N * d)).tocsc()

    def build(self) -> None:
        """Transcribe to an NLP (done automatically by :meth:`solve`).

        Every nonlinear constraint is local to one collocation point: the controls and the outputs
        of the harmonic sets are lifted as node variables tied to the states and control
        coefficients by linear equations; the state derivatives are the collocation polynomial's
        (a linear map of the element's states), or lifted too with :attr:`lift_derivatives`.  The
        node inputs are affine in the primal vector, so the explicit per-node derivatives
        (:mod:`.node_derivatives`) map each node's Jacobian and Hessian block through that map.
        """
        t0 = time.perf_counter()
        g, nx, nu = self.grid, self.nx, self.nu
        N, d = g.n_elements, g.degree
        nn = N * d
        rows = self._harmonic_outputs()
        ny = len(rows)
        X0 = ca.MX.sym("X0", nx, N)
        Xc = ca.MX.sym("Xc", nx, nn)
        Yn = ca.MX.sym("Y", ny, nn)
        Un = ca.MX.sym("U", nu, nn)
        nA = sum(h.size for h in self._harm)
        A = ca.MX.sym("A", nA, N)
        P = [ca.MX.sym(p.name, p.size) for p in self.params]
        Cv = [ca.MX.sym(c.name, c.n_params) for c in self.controls]
        pvec = ca.vertcat(*P) if P else ca.MX(0, 1)

        # linear maps of the collocation polynomial (sparse constants)
        from scipy.sparse import coo_matrix, kron, eye

        C, D = g.C, g.D
        E0 = kron(eye(N), C[0:1, :]) / g.h                  # (N, nn): X0 part of the derivative
        Ec = kron(eye(N), C[1:, :]) / g.h                   # (nn, nn)
        shift = coo_matrix((np.ones(N), (np.arange(N), (np.arange(N) + 1) % N)), shape=(N, N))
        F0 = shift * D[0]                                    # (N, N): X0_k -> column k+1
        Fc = kron(eye(N), D[1:, None]) @ shift               # (nn, N)

        def sp(M):
            M = M.tocsc() if hasattr(M, "tocsc") else coo_matrix(M).tocsc()
            M.sort_indices()
            return ca.DM(ca.Sparsity(M.shape[0], M.shape[1], M.indptr.tolist(), M.indices.tolist()), M.data.tolist())

        # state derivatives at the collocation points: lifted variables tied by linear rows, or the
        # collocation polynomial's derivative itself (smaller KKT system, denser node Jacobian rows)
        XDlin = ca.mtimes(X0, sp(E0)) + ca.mtimes(Xc, sp(Ec))
        XD = ca.MX.sym("XD", nx, nn) if self.lift_derivatives else XDlin
        node_fn = self._node_function()
        node = node_fn.map(nn)
        res, yfun, path = node(ca.DM(g.t_nodes).T, Xc, XD, Un, pvec)
        node_call = NodeCall(node_fn, [ca.DM(g.t_nodes).T, Xc, XD, Un, pvec], [res, yfun, path])

        groups = []  # (name, expr, lb, ub)
        groups.append(("collocation", ca.vec(res), 0.0, 0.0))
        if self.lift_derivatives:
            groups.append(("derivative", ca.vec(XD - XDlin), 0.0, 0.0))
        groups.append(("continuity", ca.vec(ca.mtimes(X0, sp(F0)) + ca.mtimes(Xc, sp(Fc)) - X0), 0.0, 0.0))
        if ny:
            groups.append(("outputs", ca.vec(Yn - yfun), 0.0, 0.0))
        if nu:
            Urows = [ca.mtimes(ca.DM(c.node_matrix(g)), cv).T for c, cv in zip(self.controls, Cv)]
            groups.append(("controls", ca.vec(Un - ca.vertcat(*Urows)), 0.0, 0.0))
        L = None
        if nA:
            L = self._fourier_matrix(rows)
            contrib = ca.reshape(ca.mtimes(sp(L), ca.vec(Yn)), nA, N)
            Aprev = ca.horzcat(ca.MX.zeros(nA, 1), A[:, :-1])
            groups.append(("fourier", ca.vec(A - Aprev - contrib), 0.0, 0.0))
        for c, cv in zip(self.controls, Cv):
            pc = c.path_constraint(g)
            if pc is not None:
                G, lb, ub = pc
                groups.append((f"path:{c.name}", ca.mtimes(ca.DM(G), cv), lb, ub))
        if self._path:
            lb = np.tile(np.concatenate([pc.lower for pc in self._path]), nn)
            ub = np.tile(np.concatenate([pc.upper for pc in self._path]), nn)
            groups.append(("path", ca.vec(path), lb, ub))

        sym = Symbols()
        sym.X0, sym.Xc = X0, Xc
        for h in self._harm:
            block = A[h.offset:h.offset + h.size, N - 1]
            sym.coef[h.name] = ca.reshape(block, len(h.outputs), h.projection.n_coef)
        sym.p = {p.name: s for p, s in zip(self.params, P)}
        sym.c = {c.name: s for c, s in zip(self.controls, Cv)}
        sym.q = {name: ca.MX.sym(name, size) for name, (size, _) in self._data.items()}
        for con in self._constraints:
            expr = ca.vec(con.fn(sym))
            con.size = expr.size1()
            groups.append((f"user:{con.name}", expr, as_column(con.lower, con.size, con.name),
                           as_column(con.upper, con.size, con.name)))

        # the objective enters multiplied by an NLP parameter, so that the same NLP also serves as a
        # pure feasibility (square periodic-response) problem with ``solve(objective_weight=0)``
        w_obj = ca.MX.sym("objective_weight")
        f = w_obj * (self._objective(sym) if self._objective is not None else ca.MX(0))
        pnlp = ca.vertcat(w_obj, *sym.q.values())
        lifted = ["XD"] if self.lift_derivatives else []
        names = ["X0", "Xc"] + lifted + ["Y", "U", "A"] + [f"p:{p.name}" for p in self.params] \
            + [f"c:{c.name}" for c in self.controls]
        w_parts = [ca.vec(X0), ca.vec(Xc)] + [ca.vec(XD)] * len(lifted) + [ca.vec(Yn), ca.vec(Un), ca.vec(A)] + P + Cv
        w = ca.vertcat(*w_parts)
        gexpr = ca.vertcat(*[e for _, e, _, _ in groups])
        slices, off = {}, 0
        lbg, ubg = [], []
        for nm, e, lb, ub in groups:
            n = e.size1()
            slices[nm] = slice(off, off + n)
            lbg.append(as_column(lb, n, nm))
            ubg.append(as_column(ub, n, nm))
            off += n
        wsl, off = {}, 0
        for nm, part in zip(names, w_parts):
            n = part.numel()
            wsl[nm] = slice(off, off + n)
            off += n
        lbx = np.full(off, -np.inf)
        ubx = np.full(off, np.inf)
        for p in self.params:
            lbx[wsl[f"p:{p.name}"]] = as_column(p.lower, p.size, p.name)
            ubx[wsl[f"p:{p.name}"]] = as_column(p.upper, p.size, p.name)
        for c in self.controls:
            lo, hi = c.param_bounds()
            lbx[wsl[f"c:{c.name}"]] = lo
            ubx[wsl[f"c:{c.name}"]] = hi
        self._built = Transcription(
            nlp={"x": w, "f": f, "g": gexpr, "p": pnlp}, lbx=lbx, ubx=ubx,
            lbg=np.concatenate(lbg), ubg=np.concatenate(ubg), gsl=slices, wsl=wsl, nA=nA,
            out_rows=rows, node=node, node_call=node_call, transcription_time_s=time.perf_counter() - t0,
            groups=[(nm, e) for nm, e, _, _ in groups], fourier=L)

    # -- solving ---------------------------------------------------------------------------
    def _initial_w(self, initial) -> np.ndarray:
        b = self._built
        g = self.grid
        w = np.zeros(b.lbx.size)
        for p in self.params:
            w[b.wsl[f"p:{p.name}"]] = as_column(p.initial, p.size, p.name)
        for c in self.controls:
            w[b.wsl[f"c:{c.name}"]] = c.initial
        if initial is None:
            return w
        if isinstance(initial, Solution):
            same = initial.grid == g and initial._w is not None and initial._w.size == w.size
            if same:
                return initial._w.copy()
            X0 = initial.x(g.t_start)
            Xc = initial.x(g.t_nodes)
            for p in self.params:
                if p.name in initial.params:
                    w[b.wsl[f"p:{p.name}"]] = initial.params[p.name]
            for c in self.controls:
                if c.name in initial.controls and isinstance(c, HarmonicControl):
                    w[b.wsl[f"c:{c.name}"]] = initial.controls[c.name]
        elif callable(initial):
            X0 = np.stack([np.asarray(initial(t), float).ravel() for t in g.t_start], axis=1)
            Xc = np.stack([np.asarray(initial(t), float).ravel() for t in g.t_nodes], axis=1)
        else:
            raise TypeError("initial must be None, a Solution or a callable t -> x")
        w[b.wsl["X0"]] = X0.ravel(order="F")
        w[b.wsl["Xc"]] = Xc.ravel(order="F")
        self._fill_lifted(w)
        return w

    def _fill_lifted(self, w: np.ndarray) -> None:
        """Set the lifted node variables (derivatives, controls, outputs) and the Fourier
        accumulators consistently with the states, parameters and control coefficients in ``w``."""
        b = self._built
        g, nx, N = self.grid, self.nx, self.grid.n_elements
        X0 = w[b.wsl["X0"]].reshape(nx, N, order="F")
        Xc = w[b.wsl["Xc"]].reshape(nx, N * g.degree, order="F")
        Z = np.concatenate([X0[:, :, None], Xc.reshape(nx, N, g.degree)], axis=2)  # (nx, N, d+1)
        XD = np.einsum("xkr,rj->xkj", Z, g.C).reshape(nx, -1) / g.h
        if "XD" in b.wsl:
            w[b.wsl["XD"]] = XD.ravel(order="F")
        U = np.zeros((self.nu, g.n_nodes))
        for i, c in enumerate(self.controls):
            U[i] = c.node_matrix(g) @ w[b.wsl[f"c:{c.name}"]]
        w[b.wsl["U"]] = U.ravel(order="F")
        pvec = np.concatenate([w[b.wsl[f"p:{p.name}"]] for p in self.params]) if self.params else np.zeros(0)
        if b.out_rows:
            _, Y, _ = b.node(g.t_nodes[None, :], Xc, XD, U, pvec)
            Y = np.array(Y)
            w[b.wsl["Y"]] = Y.ravel(order="F")
            L = b.fourier if b.fourier is not None else self._fourier_matrix(b.out_rows)
            contrib = (L @ Y.ravel(order="F")).reshape(b.nA, N, order="F")
            w[b.wsl["A"]] = np.cumsum(contrib, axis=1).ravel(order="F")

    def solve(self, *, initial=None, fix_params: dict | None = None, fix_controls: dict | None = None,
              disable: tuple = (), options: IpoptOptions | None = None, warm_multipliers: bool = False,
              path_tol: float = 1e-7, objective_weight: float = 1.0, data: dict | None = None,
              control_bounds: dict | None = None) -> "Solution":
        """Solve the NLP and return a :class:`Solution` (or raise :class:`SolveError`).

        Parameters
        ----------
        initial : Solution, callable or None
            Warm start: a previous solution (same grid: the whole primal vector; otherwise its
            interpolated states) or ``t -> x``.
        fix_params, fix_controls : dict
            Values that hold the named parameters / control variables fixed (e.g. frozen trim, or the
            inputs of a T-matrix perturbation); a problem with everything fixed but the states is the
            square periodic-response solve.
        disable : tuple of str
            Names of constraint groups (``add_constraint``) to switch off, e.g. the trim equations
            when the trim is fixed.
        options : IpoptOptions
        warm_multipliers : bool
            Also reuse the multipliers of ``initial`` (IPOPT warm-start mode).
        data : dict
            Values of the problem data declared with :meth:`add_data` (default: their defaults).
        objective_weight : float
            Multiplies the objective (0: a feasibility solve, e.g. the periodic response with every
            input fixed, whatever objective the problem carries).
        control_bounds : dict
            ``{name: (lower, upper)}``: path bounds of bounded harmonic controls for this solve instead
            of their declared ones (the same NLP: only its constraint bounds change, so a sweep of
            device limits re-solves one problem, warm with ``initial``/``warm_multipliers``).
        path_tol : float
            Allowed violation of a control's path bound on a dense check grid (IPOPT itself relaxes
            bounds by ~1e-8, its ``bound_relax_factor``); a worse violation raises SolveError.
        """
        if self._built is None:
            self.build()
        b = self._built
        options = options or IpoptOptions()
        # a given input is evaluated, not constrained: its path rows would only make the problem
        # infeasible when the input touches its limit, so the NLP is solved without them
        drop = tuple(sorted(f"path:{n}" for n in (fix_controls or {}) if f"path:{n}" in b.gsl))
        nlp, rows, call = b.without(drop) if drop else (b.nlp, None, b.node_call)
        key = (repr(options), drop)
        if key not in b.solvers:
            b.solvers[key] = NlpSolver(nlp, options, self.name, node_call=call)
        b.solver = b.solvers[key]
        lbx, ubx = b.lbx.copy(), b.ubx.copy()
        lbg, ubg = b.lbg.copy(), b.ubg.copy()
        w0 = self._initial_w(initial)
        fixed = [("p", "parameter", k, v) for k, v in (fix_params or {}).items()] + \
                [("c", "control", k, v) for k, v in (fix_controls or {}).items()]
        for prefix, what, name, val in fixed:
            sl = b.wsl.get(f"{prefix}:{name}")
            if sl is None:
                raise KeyError(f"unknown {what} {name!r}")
            lbx[sl] = ubx[sl] = w0[sl] = as_column(val, sl.stop - sl.start, name)
        if fix_params or fix_controls:
            self._fill_lifted(w0)
        rebounded = self._rebound(control_bounds or {}, lbg, ubg)
        for name in disable:
            sl = b.gsl.get(f"user:{name}")
            if sl is None:
                raise KeyError(f"unknown constraint group {name!r}")
            lbg[sl], ubg[sl] = -np.inf, np.inf
        w0 = np.clip(w0, lbx, ubx)
        lam_x0 = lam_g0 = None
        if warm_multipliers and isinstance(initial, Solution) and initial._lam_g is not None \
                and initial._lam_g.size == lbg.size and initial._w.size == w0.size:
            lam_x0, lam_g0 = initial._lam_x, initial._lam_g
        data = data or {}
        unknown = set(data) - set(self._data)
        if unknown:
            raise KeyError(f"unknown problem data {sorted(unknown)}")
        pvals = [objective_weight] + [v for name, (n, d) in self._data.items()
                                      for v in (as_column(data[name], n, name) if name in data else d)]
        if rows is not None:
            lbg, ubg = lbg[rows], ubg[rows]
            lam_g0 = None if lam_g0 is None else lam_g0[rows]
        res = None
        if options.newton and objective_weight == 0 and lam_g0 is None:
            res, stats = self._solve_square(b.solver, w0, lbx, ubx, lbg, ubg, pvals)
        elif options.method != "ipopt" and objective_weight != 0:
            res, stats = self._solve_reduced(b.solver, w0, lbx, ubx, lbg, ubg, pvals,
                                             lam_x0, lam_g0, options.max_iter)
        if res is None:
            res, stats = b.solver.solve(w0, lbx, ubx, lbg, ubg, lam_x0, lam_g0, p=pvals)
        if rows is not None:  # multipliers of the full g (zero on the dropped rows)
            lam = np.zeros(b.lbg.size)
            lam[rows] = np.array(res["lam_g"]).ravel()
            res = dict(res, lam_g=lam)
        sol = self._solution(res, stats, objective_weight)
        worst = max([c.max_violation(sol.controls[c.name], self.grid.period)
                     for c in (rebounded.get(c.name, c) for c in self.controls)
                     if c.bounded and c.name not in (fix_controls or {})] + [0.0])
        if worst > path_tol:
            bad = SolverStats(**{**stats.to_dict(), "status": f"Path_Bound_Violated({worst:.2e})",
                                 "success": False})
            raise SolveError(f"{self.name}: control bound violated between samples", bad)
        return sol

    @staticmethod
    def _structure_cache(solver: NlpSolver, tag: str, *indices: np.ndarray) -> dict:
        """The kept factorisation (and QP solvers) of one NLP structure on ``solver``, keyed by
        ``tag`` and the index arrays that fix the structure (free variables, equality rows)."""
        import hashlib

        key = tag + ":" + hashlib.sha1(b"|".join(np.asarray(i).tobytes() for i in indices)).hexdigest()
        return solver.newton_cache.setdefault(key, {})

    @staticmethod
    def _solve_square(solver: NlpSolver, w0, lbx, ubx, lbg, ubg, p) -> tuple:
        """``(result, stats)`` of a square solve by :func:`~.newton.newton_square` with the
        factorisation kept per structure (free variables, equality rows) on ``solver``, or
        ``(None, None)`` when the problem is not square or Newton's method does not converge."""
        st = square_structure(lbx, ubx, lbg, ubg)
        if st is None:
            return None, None
        free, eq = st
        cache = PeriodicOCP._structure_cache(solver, "square", free, eq)
        g, jac = solver.residual_functions()
        t0 = time.perf_counter()
        w, info = newton_square(g, jac, w0, p, free, eq, lbg[eq], lbx, ubx, cache, tol=NEWTON_TOL)
        if w is None:
            return None, None
        stats = SolverStats(status="Solve_Succeeded", success=True, iterations=info.iterations, objective=0.0,
                            primal_infeasibility=info.residual, dual_infeasibility=0.0,
                            wall_time_s=time.perf_counter() - t0,
                            linear_solver=f"newton (SuperLU, {info.factorizations} factorisations)",
                            build_time_s=solver.build_time_s)
        return dict(x=w, f=0.0, lam_x=np.zeros(w.size), lam_g=np.zeros(lbg.size)), stats

    def _solve_reduced(self, solver: NlpSolver, w0, lbx, ubx, lbg, ubg, p, lam_x0=None, lam_g0=None,
                       max_iter: int = 50) -> tuple:
        """``(result, stats)`` of the OCP by :func:`~.reduced_sqp.reduced_sqp` (the inputs: the free
        control coefficients and input parameters), or ``(None, None)`` when the problem is not of that form or the
        reduced SQP does not converge (the caller then solves with IPOPT)."""
        from .reduced_sqp import reduced_sqp

        b = self._built
        blocks = [f"c:{c.name}" for c in self.controls] + [f"p:{q.name}" for q in self.params if q.input]
        if not blocks:
            return None, None
        inputs = np.concatenate([np.arange(b.wsl[k].start, b.wsl[k].stop) for k in blocks])
        rows = np.isfinite(lbg) & (lbg != ubg) | (np.isinf(lbg) & np.isfinite(ubg))
        if inputs.size > REDUCED_MAX_INPUTS and np.any(rows):
            return None, None
        cache = self._structure_cache(solver, "reduced", np.nonzero(lbx != ubx)[0],
                                      np.nonzero(np.isfinite(lbg) & (lbg == ubg))[0])
        t0 = time.perf_counter()
        try:
            res, info = reduced_sqp(solver.reduced_functions(), w0, np.asarray(p, float), inputs, lbx, ubx,
                                    lbg, ubg, cache, lam_x0=lam_x0, lam_g0=lam_g0, max_iter=min(max_iter, 50))
        except np.linalg.LinAlgError:
            return None, None
        if res is None:
            return None, None
        stats = SolverStats(status="Solve_Succeeded", success=True, iterations=info.iterations,
                            objective=float(res["f"]), primal_infeasibility=info.infeasibility,
                            dual_infeasibility=info.stationarity, wall_time_s=time.perf_counter() - t0,
                            linear_solver=f"reduced SQP ({info.response_solves} response solves, "
                                          f"{info.factorizations} SuperLU factorisations)",
                            build_time_s=solver.build_time_s)
        return res, stats

    def _rebound(self, bounds: dict, lbg: np.ndarray, ubg: np.ndarray) -> dict:
        """Set the path rows of ``bounds`` = {control: (lower, upper)} in ``lbg``/``ubg``; return the
        re-bounded copies of those controls (for the dense post-solve check)."""
        from dataclasses import replace

        out = {}
        for name, lim in bounds.items():
            c = next((c for c in self.controls if c.name == name), None)
            if c is None:
                raise KeyError(f"control_bounds: unknown control {name!r}")
            sl = self._built.gsl.get(f"path:{name}")
            if not isinstance(c, HarmonicControl) or sl is None:
                raise ValueError(f"control_bounds: {name!r} is not a harmonic control declared with path bounds")
            lo, hi = (float(v) for v in lim)
            c2 = replace(c, lower=lo, upper=hi, initial=c.initial.copy())
            pc = c2.path_constraint(self.grid)
            if pc is None:
                lbg[sl], ubg[sl] = -np.inf, np.inf
            else:
                lbg[sl], ubg[sl] = pc[1], pc[2]
            out[name] = c2
        return out

    def sensitivity(self, sol: "Solution", of: str, wrt, implicit_params=(), constraints=()) -> np.ndarray:
        """Exact derivative of a harmonic set with respect to control variables / parameters.

        By the implicit-function theorem on the periodic solution: the unknowns are the states, the
        Fourier accumulators and the ``implicit_params`` (e.g. trim, held by the ``constraints``
        groups, e.g. the trim equations); ``wrt`` names controls or parameters that are varied.
        Returns ``d coef[of] / d wrt`` of shape (n_outputs, n_coef, n_wrt) — the analytical
        T-matrix of the seeds' controller (Eq. 3.3, 9.6).
        """
        if self._built is None:
            self.build()
        b = self._built
        if b.jac_g is None:
            b.jac_g = ca.Function("jac_g", [b.nlp["x"]], [ca.jacobian(b.nlp["g"], b.nlp["x"])])
        from scipy.sparse.linalg import splu

        from .numpy_call import as_csc

        J = as_csc(b.jac_g(sol._w))
        wsl, gsl = b.wsl, b.gsl

        def idx(sl):
            return np.arange(sl.start, sl.stop)

        def var(name):
            for key in (f"c:{name}", f"p:{name}"):
                if key in wsl:
                    return idx(wsl[key])
            raise KeyError(f"unknown control or parameter {name!r}")

        dep = np.concatenate([idx(wsl[k]) for k in ("X0", "Xc", "XD", "Y", "U", "A") if k in wsl]
                             + [idx(wsl[f"p:{p}"]) for p in implicit_params])
        ind = np.concatenate([var(n) for n in wrt])
        rows = np.concatenate([idx(gsl[k]) for k in ("collocation", "derivative", "continuity", "outputs",
                                                     "controls", "fourier") if k in gsl]
                              + [idx(gsl[f"user:{k}"]) for k in constraints])
        if rows.size != dep.size:
            raise ValueError(f"sensitivity system is not square: {rows.size} equations, {dep.size} unknowns")
        Jd = J[rows][:, dep].tocsc()
        Ji = J[rows][:, ind].toarray()
        dW = -splu(Jd).solve(Ji)
        h = next(h for h in self._harm if h.name == of)
        N = self.grid.n_elements
        nA = b.nA
        a_start = wsl["A"].start
        # accumulator layout: A is (nA, N) column-major; final column N-1
        pos = {v: i for i, v in enumerate(dep)}
        sel = [pos[a_start + (N - 1) * nA + h.offset + i] for i in range(h.size)]
        return dW[sel].reshape(len(h.outputs), h.projection.n_coef, -1, order="F")

    def _solution(self, res, stats: SolverStats, objective_weight: float = 1.0) -> "Solution":
        b = self._built
        w = np.array(res["x"]).ravel()
        g, nx, N = self.grid, self.nx, self.grid.n_elements
        X0 = w[b.wsl["X0"]].reshape(nx, N, order="F")
        Xc = w[b.wsl["Xc"]].reshape(nx, N * g.degree, order="F")
        A = w[b.wsl["A"]].reshape(b.nA, N, order="F") if b.nA else np.zeros((0, N))
        coef = {h.name: A[h.offset:h.offset + h.size, -1].reshape(len(h.outputs), -1, order="F")
                for h in self._harm}
        params = {p.name: w[b.wsl[f"p:{p.name}"]].copy() for p in self.params}
        controls = {c.name: w[b.wsl[f"c:{c.name}"]].copy() for c in self.controls}
        return Solution(problem=self, grid=g, X0=X0, Xc=Xc, params=params, controls=controls,
                        coef=coef, objective=float(res["f"]) / objective_weight if objective_weight else 0.0,
                        stats=stats, _w=w,
                        _lam_x=np.array(res["lam_x"]).ravel(), _lam_g=np.array(res["lam_g"]).ravel())


@dataclass
class Solution:
    """A converged periodic solution.

    Attributes
    ----------
    X0, Xc : ndarray
        Element-start states (nx, N) and collocation states (nx, N d).
    params, controls : dict of ndarray
        Parameter values and control decision variables.
    coef : dict of ndarray
        Lifted Fourier coefficients of the registered harmonic sets, (n_outputs, n_coef).
    objective : float
    stats : SolverStats
    """

    problem: PeriodicOCP
    grid: CollocationGrid
    X0: np.ndarray
    Xc: np.ndarray
    params: dict
    controls: dict
    coef: dict
    objective: float
    stats: SolverStats
    _w: np.ndarray | None = field(default=None, repr=False)
    _lam_x: np.ndarray | None = field(default=None, repr=False)
    _lam_g: np.ndarray | None = field(default=None, repr=False)

    def x(self, t) -> np.ndarray:
        """States at times ``t`` (nx, len(t)) from the collocation polynomials."""
        return self.grid.interpolate(self.X0, self.Xc, t)

    def xdot(self, t) -> np.ndarray:
        return self.grid.interpolate(self.X0, self.Xc, t, derivative=True)

    def u(self, t) -> np.ndarray:
        """Controls at times ``t`` (nu, len(t))."""
        t = np.atleast_1d(t)
        rows = [c.evaluate(self.controls[c.name], t, self.grid.period) for c in self.problem.controls]
        return np.stack(rows) if rows else np.zeros((0, t.size))

    @property
    def p(self) -> np.ndarray:
        vals = [np.atleast_1d(self.params[p.name]) for p in self.problem.params]
        return np.concatenate(vals) if vals else np.zeros(0)

    def y(self, t) -> np.ndarray:
        """Outputs at times ``t`` (ny, len(t)), from the polynomial states and their derivatives."""
        pb = self.problem
        if pb.outputs is None:
            raise ValueError("problem has no outputs")
        t = np.atleast_1d(np.asarray(t, float))
        f = pb.outputs.map(t.size)
        out = f(ca.DM(t).T, self.x(t), self.xdot(t), self.u(t) if pb.nu else ca.DM(0, t.size),
                ca.repmat(ca.DM(self.p), 1, t.size))
        return np.array(out)

    def harmonics(self, name: str) -> tuple[np.ndarray, list]:
        """Coefficients of a registered harmonic set and their labels."""
        h = next(h for h in self.problem._harm if h.name == name)
        return self.coef[name], coefficient_labels(h.harmonics)
