"""The non-gradient search of the seed (§3.1.2: a genetic algorithm, population 20) on any objective
``J(u)``: scipy's differential evolution, the same for every plant.

Candidates are mapped by ``transform`` before evaluation (e.g. scaled down to the device limits,
as the seed scales its inputs); a candidate whose evaluation raises one of ``failures`` (a plant
solve that did not converge) scores ``penalty``.  The uncontrolled input u = 0 is in the initial
population, so the search never ends above it.  The result is a
:class:`scipy.optimize.OptimizeResult` with ``x`` (the best *transformed* input seen), ``fun``,
``nfev`` (successful evaluations), ``nit``, ``population``, ``status``, ``success``, ``message``.

``workers``: a map callable ``(func, iterable) -> values`` (e.g. ``Executor.map`` of a process pool)
that evaluates a whole generation at once — scipy's ``workers=``, which needs the population updated
once per generation ("deferred") instead of after every member ("immediate", the serial default):
the two are different searches, each reproducible from its seed.  ``func`` is then sent to the
workers, so ``J`` and ``transform`` must be picklable.
"""
from __future__ import annotations

import math
from typing import Callable

import numpy as np
from scipy.optimize import OptimizeResult, differential_evolution

__all__ = ["nongradient_search"]


def nongradient_search(J: Callable, n: int, bound: float, *, population: int = 20, generations: int = 50,
                       seed: int = 0, transform: Callable | None = None, failures: tuple = (),
                       penalty: float = 1e6, progress: Callable | None = None,
                       workers: Callable | None = None) -> OptimizeResult:
    """Minimise ``J(transform(u))`` over the box ``|u_i| ≤ bound`` by differential evolution with
    about ``population`` members (``popsize`` = ⌈population / n⌉ per dimension) for ``generations``
    (the seed's non-gradient search, §3.1.2).

    Parameters
    ----------
    J : callable
        Objective ``u (n,) -> float`` (e.g. Jz + Ju of a trimmed response, Eq. 3.4).
    n : int
        Number of inputs.
    bound : float
        Box half-width on each input.
    population, generations : int
        Population size (seed: 20) and generations.
    seed : int
        Random seed.
    transform : callable, optional
        Candidate map before evaluation (e.g. scaling to the device limits).
    failures : tuple of exception types
        Evaluations raising these score ``penalty`` (a plant solve that did not converge).
    penalty : float
        Score of a failed evaluation.
    progress : callable, optional
        Receives one line per generation.
    workers : callable, optional
        A ``map``-like callable evaluating each generation's members (e.g. a process pool's
        ``map``); ``None``: serial, member by member (scipy's immediate updating).

    Returns
    -------
    scipy.optimize.OptimizeResult
        ``x`` (best transformed input), ``fun``, ``nfev`` (successful evaluations), ``nit``,
        ``population``, ``success``, ``message``.

    Examples
    --------
    >>> import numpy as np, periodic_ocp as po
    >>> r = po.nongradient_search(lambda u: float(np.sum((u - 0.3) ** 2)), 2, 1.0, generations=60)
    >>> r.success, np.allclose(r.x, 0.3, atol=0.05)
    (True, True)
    """
    if n < 1 or not (bound > 0 and np.isfinite(bound)):
        raise ValueError(f"need n >= 1 and a positive finite bound, got n = {n}, bound = {bound}")
    tf = transform or _identity
    count = [0]
    best = [np.inf, None]

    def f(u):
        u = tf(np.asarray(u))
        try:
            val = J(u)
        except failures:
            return penalty
        count[0] += 1
        if val < best[0]:
            best[0], best[1] = val, u.copy()
        return val

    def cb(xk, convergence=None):
        if progress:
            progress(f"generation: best J = {best[0]:.3f} after {count[0]} response solves")

    popsize = max(1, math.ceil(population / n))
    kw = {}
    if workers is not None:
        fp = _Penalised(J, tf, tuple(failures), penalty)

        def mapper(func, xs):  # evaluate in the workers, keep the books here
            xs = [np.asarray(x) for x in xs]
            vals = list(workers(func, xs))
            for x, (val, ok) in zip(xs, vals):
                if ok:
                    count[0] += 1
                    if val < best[0]:
                        best[0], best[1] = val, tf(x).copy()
            return [v for v, _ in vals]

        f, kw = fp, dict(workers=mapper, updating="deferred")
    r = differential_evolution(f, [(-bound, bound)] * n, popsize=popsize, maxiter=generations, seed=seed,
                               polish=False, tol=1e-6, callback=cb, init="latinhypercube", x0=np.zeros(n), **kw)
    x = best[1] if best[1] is not None else tf(r.x)
    return OptimizeResult(x=x, fun=best[0], nfev=count[0], nit=int(r.nit), population=popsize * n,
                          status=0 if best[1] is not None else 2, success=best[1] is not None,
                          message=r.message if best[1] is not None else "every candidate failed")


class _Penalised:
    """``u -> (J(transform(u)), True)``, or ``(penalty, False)`` when the evaluation raises one of
    ``failures`` (picklable when ``J`` and ``transform`` are: it runs in the workers)."""

    def __init__(self, J, transform, failures, penalty):
        self.J, self.transform, self.failures, self.penalty = J, transform, failures, penalty

    def __call__(self, u):
        try:
            return float(self.J(self.transform(np.asarray(u)))), True
        except self.failures:
            return self.penalty, False


def _identity(u):
    return u
