"""IPOPT through CasADi ``nlpsol``: options, statistics, and a clear error on non-convergence.

Rules from DESIGN.md / research/ocp_anchors.md §4.2: always ``expand=True`` (SX virtual machine);
MUMPS and SPRAL both ship with the CasADi wheel, neither is uniformly better (MUMPS can be
pathologically slow on Legendre grids), so the linear solver is an option and a failed solve is
retried once with the other one; HSL solvers are used only when ``ipopt.hsllib`` is given.
A solve that ends in any status but ``Solve_Succeeded`` (or, when allowed,
``Solved_To_Acceptable_Level``) raises :class:`SolveError` with status, iterations and residuals.
A solve interrupted by Ctrl-C or SIGTERM (or ending in IPOPT's ``User_Requested_Stop``) raises
:class:`~.interrupt.Interrupted` at once: no fallback retry, no :class:`SolveError`.
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass, field, asdict

import casadi as ca
import numpy as np

from .interrupt import Interrupted, watch

__all__ = ["IpoptOptions", "SolverStats", "SolveError", "NlpSolver"]

#: IPOPT options of a solve started from a previous solution with its multipliers
WARM_START = {"warm_start_init_point": "yes", "warm_start_bound_push": 1e-9, "warm_start_mult_bound_push": 1e-9,
              "mu_init": 1e-6}

LINEAR_SOLVERS = ("mumps", "spral", "ma27", "ma57", "ma86", "ma97")
DERIVATIVES = ("auto", "graph", "nodes", "compiled")
METHODS = ("auto", "ipopt", "reduced")


@dataclass
class IpoptOptions:
    """The IPOPT settings a study may change (everything else is IPOPT's default).

    Attributes
    ----------
    linear_solver : str
        ``"mumps"`` or ``"spral"`` (in the wheel); HSL names need ``hsllib``.
    tol : float
        IPOPT's overall NLP tolerance (on the scaled problem).
    max_iter : int
    print_level : int
        0 (silent) … 5 (IPOPT default).
    accept_acceptable : bool
        Treat ``Solved_To_Acceptable_Level`` as converged (it is reported either way).
    fallback : bool
        Retry a failed solve once with the other of MUMPS/SPRAL.
    hsllib : str or None
        Path of a licensed ``libcoinhsl.so``; default from ``$PERIODIC_OCP_HSLLIB``.
    expand : bool
        Expand the NLP into one SX graph (fast evaluation, but the symbolic Jacobian and Hessian of
        the whole graph are built up front).  Measured on the 6-mode rotor response (108 nodes):
        build 35 s expanded against 1.5 s not expanded (the mapped per-element SX function keeps
        its own derivatives), at 0.35 s against 0.18 s per IPOPT iteration; so small problems
        expand and the rotor does not.
    derivatives : str
        How the NLP's constraint Jacobian and Lagrangian Hessian are evaluated when the NLP maps a
        node function (:mod:`.node_derivatives`) and is not expanded: ``"graph"`` (CasADi's AD of
        the whole NLP graph), ``"nodes"`` (explicit per-node SX Jacobian/Hessian blocks, virtual
        machine), ``"compiled"`` (the same blocks compiled to C once per model and cached on disk,
        :mod:`.compiled`; the virtual machine when no compiler works) or ``"auto"``: ``"compiled"``
        when a C compiler is found and ``$PERIODIC_OCP_COMPILE`` is not ``0`` (compiling in the
        background on a cache miss), else ``"nodes"``.  Measured in one process on the Ch. 8
        flap + lag OCP (10 modes, 48 elements, 12 iterations): IPOPT's function evaluations
        10.4 s (graph), 2.8 s (nodes), 1.15 s (compiled, -O1); the solve 13.9, 6.0, 4.2 s.
    compile_flags : str
        Optimisation flags of that compilation.
    newton : bool
        Solve a square problem (zero objective, every constraint an equality or switched off, as many
        equalities as free variables: the periodic response with every input fixed) by Newton's
        method with a kept LU factorisation (:mod:`.newton`), falling back to IPOPT when it does not
        converge.  The same root as IPOPT's to its tolerance; measured on the Ch. 8 rotor (10 modes,
        48 elements): see ``scripts/bench_ocp.py``.
    method : str
        How an OCP with an objective is solved: ``"ipopt"``, ``"reduced"`` (the reduced-space SQP of
        :mod:`.reduced_sqp` when every free variable but the control coefficients is fixed by as many
        equality rows — the joint trim + response OCP — IPOPT otherwise and as its fallback) or
        ``"auto"`` (= ``"reduced"``).  The same KKT point; measured on the Ch. 8 flap + lag OCP:
        ``scripts/bench_ocp.py``.
    extra : dict
        Raw ``ipopt.*`` options (keys without the ``ipopt.`` prefix).
    """

    linear_solver: str = "mumps"
    tol: float = 1e-9
    max_iter: int = 500
    print_level: int = 0
    accept_acceptable: bool = False
    fallback: bool = True
    expand: bool = True
    hsllib: str | None = field(default_factory=lambda: os.environ.get("PERIODIC_OCP_HSLLIB"))
    derivatives: str = "auto"
    compile_flags: str = "-O1"
    newton: bool = True
    method: str = "auto"
    extra: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.linear_solver not in LINEAR_SOLVERS:
            raise ValueError(f"linear_solver must be one of {LINEAR_SOLVERS}, got {self.linear_solver!r}")
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}, got {self.method!r}")
        if self.derivatives not in DERIVATIVES:
            raise ValueError(f"derivatives must be one of {DERIVATIVES}, got {self.derivatives!r}")
        if self.linear_solver.startswith("ma") and not self.hsllib:
            raise ValueError(f"linear_solver {self.linear_solver!r} needs an HSL library: set "
                             "hsllib or $PERIODIC_OCP_HSLLIB (HSL is not in the CasADi wheel)")

    def nlpsol_options(self, linear_solver: str | None = None) -> dict:
        opts = {
            "expand": self.expand,
            "print_time": False,
            "ipopt.linear_solver": linear_solver or self.linear_solver,
            "ipopt.tol": self.tol,
            "ipopt.max_iter": self.max_iter,
            "ipopt.print_level": self.print_level,
            "ipopt.sb": "yes",
        }
        if (linear_solver or self.linear_solver) == "mumps":
            # METIS ordering.  Measured on the node-lifted Legendre KKT systems of the rotor
            # (10 modes, 144 nodes): the default (auto) took 1.34 s for a 4-iteration response solve
            # (AMD 0.17 s, METIS 0.24 s) and 8.6 s for a 3-iteration coupled trim (AMD 7.1 s,
            # METIS 1.7 s, SPRAL 3.1 s)
            opts["ipopt.mumps_pivot_order"] = 5
        if self.hsllib:
            opts["ipopt.hsllib"] = self.hsllib
        opts.update({f"ipopt.{k}": v for k, v in self.extra.items()})
        return opts


@dataclass
class SolverStats:
    """What a solve did: IPOPT status, iterations, residuals, wall times."""

    status: str
    success: bool
    iterations: int
    objective: float
    primal_infeasibility: float
    dual_infeasibility: float
    wall_time_s: float
    linear_solver: str
    build_time_s: float = 0.0

    def to_dict(self) -> dict:
        return asdict(self)


class SolveError(RuntimeError):
    """IPOPT did not converge; carries the :class:`SolverStats` of the failed attempt(s)."""

    def __init__(self, what: str, stats: SolverStats, attempts: list[SolverStats] | None = None, x=None):
        self.stats = stats
        self.x = x  #: the last iterate (diagnostics only; never a result)
        self.attempts = attempts or [stats]
        tries = "; ".join(
            f"{s.linear_solver}: {s.status} after {s.iterations} iterations "
            f"(primal infeasibility {s.primal_infeasibility:.2e}, dual {s.dual_infeasibility:.2e})"
            for s in self.attempts)
        super().__init__(f"{what}: {tries}")

    def __reduce__(self):
        """Picklable (a failed case in a worker process reaches the parent as this error): the
        message, ``stats`` and ``attempts``; the last iterate and a subclass's other fields are dropped."""
        return _restore_solve_error, (type(self), self.args, self.stats, self.attempts)


def _restore_solve_error(cls, args, stats, attempts) -> SolveError:
    err = RuntimeError.__new__(cls)
    RuntimeError.__init__(err, *args)
    err.stats, err.attempts, err.x = stats, attempts, None
    return err


class NlpSolver:
    """A CasADi NLP with cached IPOPT instances (one per linear solver).

    Parameters
    ----------
    nlp : dict
        ``{"x": w, "f": f, "g": g}`` of CasADi MX/SX expressions.
    options : IpoptOptions
    name : str
        Used in error messages.
    """

    def __init__(self, nlp: dict, options: IpoptOptions | None = None, name: str = "nlp", node_call=None):
        self.nlp = nlp
        self.options = options or IpoptOptions()
        self.name = name
        self.node_call = node_call
        self._solvers: dict[tuple, ca.Function] = {}
        self.build_time_s = 0.0
        self.compile_info = None  #: what the compilation of the node functions did (or None)
        self._residuals = None    # (g, jac_g) functions of the square Newton solves
        self._reduced = None      # NumPy-buffered functions of the reduced-space SQP
        self.newton_cache: dict = {}  #: kept factorisations of the square solves, by structure

    def _derivative_options(self) -> tuple[dict, dict]:
        """The NLP given to nlpsol and the ``jac_g``/``hess_lag`` options (:mod:`.node_derivatives`)."""
        mode = self.options.derivatives
        if self.node_call is None or self.options.expand or mode == "graph":
            return self.nlp, {}
        compiled = mode == "compiled"
        if mode == "auto":
            from .compiled import compiler_available

            compiled = "background" if compiler_available() and os.environ.get("PERIODIC_OCP_COMPILE", "1") != "0" \
                else False
        d = self.node_call.derivatives(self.nlp, compiled=compiled, flags=self.options.compile_flags)
        self.compile_info = d["compile"]
        return d["nlp"], {"jac_g": d["jac_g"], "hess_lag": d["hess_lag"]}

    def _refresh(self) -> None:
        """Drop the IPOPT instances built on the virtual machine once a background compilation of
        their node functions has finished (they are rebuilt on the compiled library)."""
        info = self.compile_info
        if info is not None and info.pending and info.library and os.path.exists(info.library):
            self._solvers.clear()
            self._residuals = None
            self._reduced = None
            self.compile_info = None

    def residual_functions(self) -> tuple[ca.Function, ca.Function]:
        """``g(x, p)`` and ``jac_g(x, p) -> (g, ∂g/∂x)`` of the NLP (the explicit node derivatives when
        the NLP has them, else CasADi's AD of its graph), for :mod:`.newton`."""
        self._refresh()
        if self._residuals is None:
            nlp, fns = self._derivative_options()
            x, p = nlp["x"], nlp["p"]
            g = ca.Function("nlp_g", [x, p], [nlp["g"]])
            jac = fns.get("jac_g") or ca.Function("nlp_jac_g", [x, p], [nlp["g"], ca.jacobian(nlp["g"], x)])
            if self.options.expand:
                g, jac = g.expand(), jac.expand()
            self._residuals = (g, jac)
        return self._residuals

    def reduced_functions(self) -> dict:
        """NumPy-buffered ``g``, ``jac_g``, ``f_grad`` and ``hess_lag`` of the NLP for
        :func:`~.reduced_sqp.reduced_sqp` (the explicit node derivatives when the NLP has them)."""
        from .numpy_call import NumpyFunction

        self._refresh()
        if self._reduced is None:
            g, jac = self.residual_functions()
            nlp, fns = self._derivative_options()
            x, p = nlp["x"], nlp["p"]
            fg = ca.Function("nlp_f_grad", [x, p], [nlp["f"], ca.gradient(nlp["f"], x)])
            hess = fns.get("hess_lag")
            if hess is None:
                lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", nlp["g"].size1())
                hess = ca.Function("nlp_hess_l", [x, p, lam_f, lam_g],
                                   [ca.triu(ca.hessian(lam_f * nlp["f"] + ca.dot(lam_g, nlp["g"]), x)[0])])
            if self.options.expand:
                fg, hess = fg.expand(), hess.expand()
            self._reduced = {k: NumpyFunction(f) for k, f in
                             dict(g=g, jac_g=jac, f_grad=fg, hess_lag=hess).items()}
        return self._reduced

    def _solver(self, linear_solver: str, warm: bool) -> ca.Function:
        key = (linear_solver, warm)
        if key not in self._solvers:
            t0 = time.perf_counter()
            opts = self.options.nlpsol_options(linear_solver)
            nlp, fns = self._derivative_options()
            opts.update(fns)
            if warm:
                opts.update({f"ipopt.{k}": v for k, v in WARM_START.items()})
            self._solvers[key] = ca.nlpsol(self.name, "ipopt", nlp, opts)
            self.build_time_s += time.perf_counter() - t0
        return self._solvers[key]

    def solve(self, x0, lbx, ubx, lbg, ubg, lam_x0=None, lam_g0=None, p=None) -> tuple[dict, SolverStats]:
        """Solve; return ``(result, stats)`` or raise :class:`SolveError`."""
        warm = lam_x0 is not None and lam_g0 is not None
        self._refresh()
        order = [self.options.linear_solver]
        if self.options.fallback and self.options.linear_solver in ("mumps", "spral"):
            order.append("spral" if self.options.linear_solver == "mumps" else "mumps")
        attempts = []
        for ls in order:
            solver = self._solver(ls, warm)
            args = dict(x0=x0, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
            if p is not None:
                args["p"] = p
            if warm:
                args.update(lam_x0=lam_x0, lam_g0=lam_g0)
            t0 = time.perf_counter()
            with watch() as w:
                try:
                    res = solver(**args)
                except Exception as exc:
                    if w.signum is not None:
                        raise Interrupted(w.signum, f"{self.name}: interrupted") from exc
                    raise
            wall = time.perf_counter() - t0
            st = solver.stats()
            status = st.get("return_status", "unknown")
            if w.signum is not None or status == "User_Requested_Stop":
                raise Interrupted(w.signum or 2, f"{self.name}: interrupted ({status})")
            ok = status == "Solve_Succeeded" or (
                status == "Solved_To_Acceptable_Level" and self.options.accept_acceptable)
            it = st.get("iterations", {})
            pr = float(it["inf_pr"][-1]) if it and len(it.get("inf_pr", [])) else float("nan")
            du = float(it["inf_du"][-1]) if it and len(it.get("inf_du", [])) else float("nan")
            stats = SolverStats(status=status, success=ok, iterations=int(st.get("iter_count", -1)),
                                objective=float(res["f"]), primal_infeasibility=pr,
                                dual_infeasibility=du, wall_time_s=wall, linear_solver=ls,
                                build_time_s=self.build_time_s)
            attempts.append(stats)
            if ok:
                return res, stats
            if status in ("Invalid_Option", "Invalid_Problem_Definition"):
                break
        raise SolveError(self.name, attempts[-1], attempts, x=np.array(res["x"]).ravel())


def as_column(value, n: int, what: str) -> np.ndarray:
    """Broadcast a scalar or length-n array to a float column of length n."""
    arr = np.asarray(value, float).ravel()
    if arr.size == 1:
        arr = np.full(n, arr.item())
    if arr.size != n:
        raise ValueError(f"{what}: expected {n} values, got {arr.size}")
    return arr
