"""The flap rotor with the free wake (issue 11; seed App. C.2, flap paper Sec. III.B "free wake").

Two pieces:

* **the flap's lift in the wake's bound circulation** — Kutta–Joukowski Γ = ½ U c ΔC_l of each flap's
  circulatory lift (:meth:`.flaps.FlapSet.loads` ``gamma``) at its Gauss points, averaged onto the
  wake's spanwise panels (:func:`flap_panel_circulation`): the degree-(n−1) Legendre interpolant of
  the n Gauss values integrated over each panel's overlap with the flap, divided by the panel width,
  so ∫Γ dx (the flap's share of thrust, :meth:`.wake.model.FreeWake.thrust_coefficient`) is kept
  whatever the panels.  :meth:`.flap_rotor.FlapRotor.extra_circulation` hands it to the coupling.
* **the solves with the wake frozen inside IPOPT and updated between them**
  (:func:`.wake.coupling.couple_free_wake`, as the semi-active rotor): the converged baseline
  (δ = 0) in :meth:`FlapRotor.baseline`, a fixed input on its own wake (:func:`evaluate_own_wake`)
  and the OCP re-solved between wake updates (:func:`solve_ocp_free_wake`).  The T-matrix controller
  is identified on the baseline's frozen wake (:meth:`FlapRotor.evaluate`) and its answer evaluated on
  its own wake; :func:`tmatrix_own_wake` identifies with every plant call on its own wake instead
  (measured on problems/flap_control_fw.toml: Jv/Jv0 0.765 against 0.724, at 5.5 times the cost).
"""
from __future__ import annotations

import time

import casadi as ca
import numpy as np

from .inflow import free_stream

__all__ = ["flap_point_circulation", "flap_panel_circulation", "evaluate_own_wake", "solve_ocp_free_wake",
           "tmatrix_own_wake", "restore_field"]


def _gamma_function(fr) -> ca.Function:
    """(ψ, x, ẋ, p) ↦ (Γ_f, x_f) of the flaps at their Gauss points (the rotor NLP's own expressions)."""
    nm, nz = fr.basis.n_modes, fr.inflow.n_states
    ne = fr._extra_states()
    npe = sum(q.size for q in fr._extra_params())
    t = ca.SX.sym("psi")
    x, xd = ca.SX.sym("x", 2 * nm + ne), ca.SX.sym("xd", 2 * nm + ne)
    p = ca.SX.sym("p", 6 + nz + npe)
    z, alpha_s = p[6:6 + nz], p[3]
    mu_x, _ = free_stream(fr.mu, alpha_s)
    extra, _ = fr._extra_loads(t, x[2 * nm:], xd[2 * nm:], p[6 + nz:])
    out = fr.model.evaluate(t, x[:nm], x[nm:2 * nm], xd[nm:2 * nm], ca.SX(0, 1), (p[0], p[1], p[2]), mu_x, 0.0,
                            lambda xs, ps: fr.inflow.local_inflow(z, xs, ps, fr.mu, alpha_s), extra=extra)
    return ca.Function("flap_circulation", [t, x, xd, p], [out["extra"]["gamma"], out["extra"]["gamma_x"]])


def flap_point_circulation(fr, sol, psi) -> tuple[np.ndarray, np.ndarray]:
    """Γ_f/(ΩR²) and the stations x/R of every flap Gauss point (flap-major), each (n_points, len(psi))."""
    if getattr(fr, "_gamma_fn", None) is None:
        fr._gamma_fn = _gamma_function(fr)
    psi = np.atleast_1d(np.asarray(psi, float))
    X, XD, P = sol.x(psi), sol.xdot(psi), sol.p
    g = np.empty((fr._gamma_fn.size1_out(0), psi.size))
    xs = np.empty_like(g)
    for i in range(psi.size):
        a, b = fr._gamma_fn(psi[i], X[:, i], XD[:, i], P)
        g[:, i], xs[:, i] = np.asarray(a).ravel(), np.asarray(b).ravel()
    return g, xs


def flap_panel_circulation(fr, sol, edges, psi) -> np.ndarray:
    """The flaps' Γ averaged over the wake panels between ``edges`` (n_panels + 1), (n_panels, len(psi));
    zero on panels no flap overlaps."""
    from numpy.polynomial import legendre as L

    edges = np.asarray(edges, float)
    g, xs = flap_point_circulation(fr, sol, psi)
    out = np.zeros((edges.size - 1, g.shape[1]))
    k = 0
    for f in fr.flap_list:
        n = f.section.n_gauss
        nodes = L.leggauss(n)[0]
        gj, xj = g[k:k + n], xs[k:k + n, 0]
        k += n
        h = (xj[-1] - xj[0]) / (nodes[-1] - nodes[0])      # half span (stations may be NLP variables)
        mid = float(np.mean(xj))
        anti = L.legint(L.legfit(nodes, gj, n - 1))          # ∫ Γ dg of the interpolant, per ψ column
        for p in range(edges.size - 1):
            lo, hi = max(edges[p], mid - h), min(edges[p + 1], mid + h)
            if hi > lo:
                a, b = (lo - mid) / h, (hi - mid) / h
                out[p] += h * (L.legval(b, anti) - L.legval(a, anti)) / (edges[p + 1] - edges[p])
    return out


def restore_field(fr, r) -> None:
    """Put the wake field a FlapResult was solved with back into the NLP (free wake only)."""
    if fr.free_wake:
        fr.set_inflow_field(np.asarray(r.rotor.solution.params["inflow"], float))


def evaluate_own_wake(fr, u, frozen=None):
    """The trimmed response to the fixed input ``u`` with *its own* converged wake, started from
    ``frozen`` (the answer on the baseline's frozen wake, solved here if not given) and the baseline's
    wake geometry.  Returns the FlapResult (``info["free_wake"]``: outer iterations, Jv on the
    baseline's frozen wake and on the own wake)."""
    from .wake.coupling import couple_free_wake

    t0 = time.perf_counter()
    frozen = frozen or fr.evaluate(u)
    fix = fr._fixed(u)
    c = couple_free_wake(fr, lambda init: fr.solve_trim(initial=init, fix_params=fix, disable=fr._limit_groups(),
                                                        options=fr.response_options),
                         initial=frozen.rotor, initial_wake=fr._baseline_wake, log=fr.log, **fr.wake_coupling)
    r = fr.flap_result(c.result, u, time.perf_counter() - t0, solves=frozen.response_solves + c.outer_iterations)
    r.info["free_wake"] = dict(c.summary(), Jv_baseline_wake=frozen.Jv, Jv_own_wake=r.Jv)
    return r


def solve_ocp_free_wake(fr, seed=None, **kw):
    """:meth:`FlapRotor.solve_ocp` with the wake frozen inside IPOPT (first solve on the baseline's
    wake), then the wake updated between OCP solves, each warm-started from the last, until the
    inflow and the 4/rev hub loads change by < the coupling tolerance.  ``info["free_wake"]``: the
    coupling summary and the IPOPT iterations of every solve."""
    from .wake.coupling import couple_free_wake

    t0 = time.perf_counter()
    fr.baseline()
    fr.freeze_baseline_wake()
    last = [fr.solve_ocp(seed, **kw)]
    iters = [last[0].info["iterations"]]

    def solve(start):
        r = fr.solve_ocp(initial=start or last[-1].rotor.solution, **kw)
        last.append(r)
        iters.append(r.info["iterations"])
        return r.rotor

    c = couple_free_wake(fr, solve, initial=last[0].rotor, initial_wake=fr._baseline_wake, log=fr.log,
                         **fr.wake_coupling)
    r = last[-1]
    assert r.rotor is c.result
    r.wall_time_s = time.perf_counter() - t0
    r.response_solves += last[0].response_solves
    r.info.update(iterations=int(sum(iters)),
                  free_wake=dict(c.summary(), ipopt_iterations=iters, Jv_first_solve_baseline_wake=last[0].Jv))
    return r


def tmatrix_own_wake(fr, *, delta: float, iterations: int = 3):
    """The paper's T-matrix controller (:meth:`FlapRotor.tmatrix`'s settings: T₀ about zero input,
    Eq. 13, Eq. 12 iterated with the same T₀, scaled to the δ limit) with *every* plant evaluation on
    its own converged wake (:func:`evaluate_own_wake`: the paper's aeroelastic analysis has its free
    wake inside each call), instead of the baseline's frozen wake.  Returns the FlapResult of the
    answer (``info["free_wake"]`` of its own coupling, ``info["outer_iterations_total"]`` over all
    plant calls)."""
    from ..control.tmatrix import tmatrix_control

    t0 = time.perf_counter()
    fr.baseline()
    cache = {}

    def result(u):
        key = tuple(np.round(u, 15))
        if key not in cache:
            cache[key] = evaluate_own_wake(fr, u)
        return cache[key]

    W = fr.objective
    peak, limit = fr._tmatrix_peak()
    tm = tmatrix_control(lambda u: result(u).Z, np.zeros(fr.n_inputs), delta, W.w_z * np.eye(12),
                         np.diag(W.input_weights), peak=peak, limit=limit, iterations=max(1, iterations),
                         relinearise=False)
    r = result(tm.u)
    out = fr.flap_result(r.rotor, tm.u, time.perf_counter() - t0, solves=len(cache), method="tmatrix_own_wake",
                         scale=tm.scale, history=[dict(Jv=float(result(u).Jv)) for u in tm.history])
    out.info["free_wake"] = r.info["free_wake"]
    out.info["outer_iterations_total"] = int(sum(c.info["free_wake"]["outer_iterations"] for c in cache.values()))
    return out
