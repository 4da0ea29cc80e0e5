"""Command line: ``periodic-ocp run [PROBLEM] --out DIR`` and ``periodic-ocp modes PROBLEM --out DIR``.

Exit status: 0 success; 2 a bad problem file or bad arguments (one line on stderr naming the key);
3 a solver that did not converge (status, iterations and residual on stderr); 130 / 143 stopped by
Ctrl-C / SIGTERM (finished cases are kept, a second run resumes); 1 any other failure (one line;
``--debug`` shows the traceback).
"""
from __future__ import annotations

import argparse
import importlib
import inspect
import json
import signal
import sys
import time
from pathlib import Path

from .config import ConfigError, Table, load_problem, problem_from_dict
from .studies.output import json_default

#: study kind -> "module:function"; each function is ``run(problem: Table, out: Path, log) -> dict``.
STUDIES = {
    "isolator": "periodic_ocp.studies.isolator:run",
    "modes": "periodic_ocp.studies.modes:run",
    "rotor": "periodic_ocp.studies.rotor:run",
    "semi_active": "periodic_ocp.studies.semi_active:run",
    "flap_control": "periodic_ocp.studies.flap:run",
}
STUDIES["flap_placement"] = "periodic_ocp.studies.flap_placement:run"


def default_problem() -> Table:
    """The built-in default problem: the Ch. 9 semi-active isolator study."""
    from .studies.isolator import default_problem_dict

    return problem_from_dict(default_problem_dict(), "<built-in default: ch9 isolator>")


def _runner(kind: str):
    module, func = STUDIES[kind].split(":")
    return getattr(importlib.import_module(module), func)


def _kind(problem: Table, allowed) -> str:
    return problem.str("kind", choices=allowed)


def _write_summary(out: Path, summary: dict) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    path = out / "summary.json"
    path.write_text(json.dumps(summary, indent=2, default=json_default) + "\n")
    return path


def _log(msg: str) -> None:
    print(msg, flush=True)


def _run(problem: Table, out: Path, kind: str, workers: int | None = None) -> int:
    t0 = time.perf_counter()
    kw = {} if workers is None else {"workers": workers}   # studies with a process pool take --workers
    summary = _runner(kind)(problem, out, _log, **kw)
    summary.setdefault("kind", kind)
    summary.setdefault("problem", problem.source)
    summary["wall_time_total_s"] = time.perf_counter() - t0
    path = _write_summary(out, summary)
    _log(f"wrote {path}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="periodic-ocp", description=__doc__.splitlines()[0])
    parser.add_argument("--debug", action="store_true", help="show the traceback of an unexpected error")
    sub = parser.add_subparsers(dest="command", required=True)
    p_run = sub.add_parser("run", help="solve a problem file (default: the built-in Ch. 9 isolator study)")
    p_run.add_argument("problem", nargs="?", help="TOML problem file")
    p_run.add_argument("--out", default="results/run", help="output directory (default: results/run)")
    p_run.add_argument("--workers", type=int, default=None,
                       help="process-pool size of studies that sweep points (flap_placement)")
    p_modes = sub.add_parser("modes", help="rotating natural frequencies and mode shapes of a blade")
    p_modes.add_argument("problem", help="TOML problem file with a [blade] description")
    p_modes.add_argument("--out", default="results/modes", help="output directory (default: results/modes)")
    p_act = sub.add_parser("actuator", help="identify a piezo-stack actuator and draw its hysteresis loops")
    p_act.add_argument("problem", help="actuator data file, e.g. problems/data/actuator_apa.toml")
    p_act.add_argument("--out", default="results/actuator", help="output directory (default: results/actuator)")
    args = parser.parse_args(argv)

    from .core import interrupt
    from .core.solver import SolveError

    saved = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    interrupt.install()
    try:
        if args.command == "run":
            problem = load_problem(args.problem) if args.problem else default_problem()
            kind = _kind(problem, [k for k in STUDIES])
            if args.workers is not None and args.workers < 1:
                parser.error(f"--workers must be >= 1, got {args.workers}")
            if args.workers is not None and "workers" not in inspect.signature(_runner(kind)).parameters:
                parser.error(f"--workers: kind {kind!r} runs its cases in one process (the non-gradient "
                             "search's processes are the problem file's [[cases]] workers key)")
            return _run(problem, Path(args.out), kind, args.workers)
        if args.command == "actuator":
            from .actuators.report import run as run_actuator

            _log(f"wrote {_write_summary(Path(args.out), run_actuator(args.problem, args.out))}")
            return 0
        problem = load_problem(args.problem)
        if "kind" in problem:
            _kind(problem, ["modes", "rotor"])
        return _run(problem, Path(args.out), "modes")
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except SolveError as exc:
        print(f"solver failed: {exc}", file=sys.stderr)
        return 3
    except KeyboardInterrupt as exc:
        status = interrupt.exit_status(exc)
        print(f"interrupted ({signal.Signals(status - 128).name})", file=sys.stderr)
        return status
    except Exception as exc:  # anything else: one line (the traceback with --debug), never a silent number
        if args.debug:
            raise
        msg = str(exc).splitlines()[0] if str(exc) else ""
        print(f"error: {type(exc).__name__}: {msg} (run with --debug for the traceback)", file=sys.stderr)
        return 1
    finally:
        for s, h in saved.items():
            signal.signal(s, h)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
