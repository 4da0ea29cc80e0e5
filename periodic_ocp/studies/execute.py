"""The one execution loop of every study: :func:`run_tasks` runs ``fn(*args)`` for each task in this
process, on a local process pool, or on any :class:`concurrent.futures.Executor` (a
``dask.distributed`` client's ``Client.get_executor()``), and hands each outcome to ``on_done`` as it
finishes.  :func:`~.runner.run_cases` (JSON records) and :func:`~.sweep.run_sweep` (CSV rows) are
its two resumable front ends.

* An interrupt (Ctrl-C, SIGTERM, an interrupted IPOPT solve: :class:`~periodic_ocp.core.interrupt.
  Interrupted`) is never a failed task: futures are cancelled, the pool's worker processes are
  terminated (then killed), and the interrupt is re-raised within a second or two.
* A pool worker that dies (SIGKILL, a segfault in a native library) breaks the pool: the pool is
  replaced, and the tasks that were running are run again one at a time; a task that kills its
  worker when it runs alone is the culprit and gets the error ``worker died`` (the others their
  real result).  Local-pool workers ignore SIGINT (the main process decides and terminates them).
* ``timeout`` (seconds, local pool only; without ``executor`` it implies a pool of ``workers``
  processes): a task running longer is ``timed out after … s``; its worker is killed with the pool,
  which is replaced, and the other running tasks are started again.
"""
from __future__ import annotations

import os
import signal
import sys
import time
from concurrent.futures import FIRST_COMPLETED, Executor, ProcessPoolExecutor, as_completed, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Callable, Sequence

__all__ = ["run_tasks", "terminate_pool"]

_POLL_S = 0.2


def _worker_init() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)    # the main process handles Ctrl-C for the pool
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    # one compiled-loop thread per worker: the pool already uses the cores (the wake's Biot-Savart)
    if "numba" in sys.modules:
        sys.modules["numba"].set_num_threads(1)
    else:
        os.environ["NUMBA_NUM_THREADS"] = "1"


def _error(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}"[:300]


def terminate_pool(pool: ProcessPoolExecutor) -> None:
    """Cancel what is queued and end the pool's worker processes (SIGTERM, SIGKILL after 1 s)."""
    procs = list((getattr(pool, "_processes", None) or {}).values())
    for p in procs:
        if p.is_alive():
            p.terminate()
    deadline = time.monotonic() + 1.0
    for p in procs:
        p.join(max(0.0, deadline - time.monotonic()))
        if p.is_alive():
            p.kill()
            p.join(1.0)
    pool.shutdown(wait=False, cancel_futures=True)


def run_tasks(fn: Callable, tasks: Sequence[tuple], on_done: Callable[[int, object, str | None], None], *,
              executor: Executor | None = None, workers: int = 1, timeout: float | None = None,
              errors: str = "record") -> None:
    """Call ``on_done(i, result, error)`` once per task ``i`` (``error`` a one-line string or ``None``;
    with ``errors="raise"`` a failing task's exception is raised instead, after the pool is ended).

    ``fn`` and the tasks' arguments must pickle for a pool (a top-level function; spawn-safe).  An
    ``executor`` that is a :class:`ProcessPoolExecutor` has its workers terminated on an interrupt."""
    tasks = list(tasks)
    if not tasks:
        return
    raise_ = errors == "raise"
    if executor is not None:
        return _on_executor(fn, tasks, on_done, executor, raise_)
    if workers <= 1 and timeout is None:
        for i, args in enumerate(tasks):
            try:
                res, err = fn(*args), None
            except Exception as exc:   # recorded, not hidden; an interrupt is a BaseException
                if raise_:
                    raise
                res, err = None, _error(exc)
            on_done(i, res, err)
        return
    _on_local_pool(fn, tasks, on_done, max(1, min(workers, os.cpu_count() or 1)), timeout, raise_)


def _on_executor(fn, tasks, on_done, executor, raise_: bool) -> None:
    futures = {}
    try:
        futures = {executor.submit(fn, *args): i for i, args in enumerate(tasks)}
        for fut in as_completed(futures):
            try:
                res, err = fut.result(), None
            except KeyboardInterrupt:
                raise
            except Exception as exc:   # a failed task, or a worker the engine lost
                if raise_:
                    raise
                res, err = None, _error(exc)
            on_done(futures[fut], res, err)
    except BaseException:
        for fut in futures:
            fut.cancel()
        if isinstance(executor, ProcessPoolExecutor):
            terminate_pool(executor)
        raise


def _on_local_pool(fn, tasks, on_done, workers: int, timeout: float | None, raise_: bool) -> None:
    queue = list(range(len(tasks)))   # waiting, in order
    suspects: list = []               # running when a worker died: run again one at a time
    running: dict = {}                # future -> (task, start time)
    alone = False                     # the one running task is a suspect
    pool = ProcessPoolExecutor(max_workers=workers, initializer=_worker_init)
    try:
        while queue or suspects or running:
            broken: list = []
            pool_broken = False
            while len(running) < (1 if suspects or alone else workers) and (suspects or queue):
                source = suspects if suspects else queue
                i = source.pop(0)
                try:
                    running[pool.submit(fn, *tasks[i])] = (i, time.monotonic())
                except BrokenProcessPool:   # a worker died since the last look: not this task's doing
                    source.insert(0, i)
                    pool_broken = True
                    break
                alone = source is suspects
            done, _ = wait(running, timeout=_POLL_S, return_when=FIRST_COMPLETED) if running else ((), ())
            for fut in done:
                i, _ = running.pop(fut)
                try:
                    res, err = fut.result(), None
                except BrokenProcessPool:
                    broken.append(i)
                    continue
                except KeyboardInterrupt:
                    raise
                except Exception as exc:
                    if raise_:
                        raise
                    res, err = None, _error(exc)
                on_done(i, res, err)
            now = time.monotonic()
            late = [f for f, (_, t0) in running.items() if timeout is not None and now - t0 > timeout]
            if broken or late or pool_broken:
                for fut in late:
                    i, t0 = running.pop(fut)
                    on_done(i, None, f"timed out after {now - t0:.1f} s (limit {timeout:g} s)")
                others = [i for i, _ in running.values()]
                running.clear()
                terminate_pool(pool)
                pool = ProcessPoolExecutor(max_workers=workers, initializer=_worker_init)
                if broken and alone and len(broken + others) == 1:
                    on_done(broken[0], None, "worker died (its process ended while running this task)")
                elif broken or pool_broken:
                    suspects = sorted(set(suspects + broken + others))
                else:
                    queue[:0] = others
            if not running:
                alone = False
    except BaseException:
        terminate_pool(pool)
        raise
    pool.shutdown(wait=True)
