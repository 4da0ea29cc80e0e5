"""Ctrl-C and SIGTERM as one exception, :class:`Interrupted`, that no solver, retry or sweep swallows.

:func:`install` makes SIGINT and SIGTERM raise :class:`Interrupted` (a :class:`KeyboardInterrupt`, so
``except Exception`` never catches it) carrying the signal; :func:`exit_status` is then 130 (SIGINT)
or 143 (SIGTERM), the shell's 128 + signal number.  :func:`run_main` does both for a script's
``main()``.

Inside a native solve the Python handler runs from CasADi's interrupt check, and CasADi turns the
exception into an IPOPT status (``NonIpopt_Exception_Thrown``, or ``User_Requested_Stop``) instead of
raising it.  :func:`watch` records a signal that arrives during such a call, so
:mod:`periodic_ocp.core.solver` can raise :class:`Interrupted` after it — never a retry with the other
linear solver, never an error row.
"""
from __future__ import annotations

import contextlib
import signal
import sys
import threading

__all__ = ["Interrupted", "install", "exit_status", "run_main", "watch", "INTERRUPT_STATUSES"]

#: IPOPT return statuses an interrupted solve ends with (CasADi 3.6: a Python exception raised by a
#: signal handler during the solve is reported as NonIpopt_Exception_Thrown)
INTERRUPT_STATUSES = ("User_Requested_Stop", "NonIpopt_Exception_Thrown")

_last: list = []   # signals received by the handlers of this module (the last one decides the status)


class Interrupted(KeyboardInterrupt):
    """Ctrl-C (SIGINT) or SIGTERM: stop, keep what finished, exit 128 + ``signum``."""

    def __init__(self, signum: int = signal.SIGINT, what: str = ""):
        self.signum = int(signum)
        super().__init__(what or signal.Signals(self.signum).name)


def _handler(signum, frame):
    _last.append(signum)
    raise Interrupted(signum)


def install() -> None:
    """SIGINT and SIGTERM raise :class:`Interrupted` in the main thread (no-op in other threads)."""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, _handler)
        signal.signal(signal.SIGTERM, _handler)


def exit_status(exc: BaseException | None = None) -> int:
    """128 + the signal of ``exc`` (or of the last signal received); 130 for a plain Ctrl-C."""
    signum = getattr(exc, "signum", None) or (_last[-1] if _last else signal.SIGINT)
    return 128 + int(signum)


def run_main(main, argv=None) -> int:
    """``sys.exit(run_main(main))`` for a script: handlers installed, an interrupt is one line on
    stderr and exit 130/143 (a ``main`` that catches the interrupt itself returns its own status)."""
    install()
    try:
        return main(argv)
    except KeyboardInterrupt as exc:
        print(f"interrupted ({signal.Signals(exit_status(exc) - 128).name})", file=sys.stderr)
        return exit_status(exc)


class _Watch:
    signum: int | None = None


@contextlib.contextmanager
def watch():
    """Record SIGINT/SIGTERM arriving during a native call (``w.signum``); the previous Python
    handler still runs.  Handlers that are not Python callables (SIG_DFL, SIG_IGN) are left alone."""
    w = _Watch()
    if threading.current_thread() is not threading.main_thread():
        yield w
        return
    saved = {}
    for s in (signal.SIGINT, signal.SIGTERM):
        prev = signal.getsignal(s)
        if callable(prev):
            saved[s] = prev

            def h(signum, frame, prev=prev):
                w.signum = signum
                prev(signum, frame)
            signal.signal(s, h)
    try:
        yield w
    finally:
        for s, prev in saved.items():
            signal.signal(s, prev)
