"""The common flow of the Ch. 6 / Ch. 7 study scripts (``scripts/ch6_dual_spring.py``,
``scripts/ch7_single_spring.py``): command-line options, development overrides (coarser grid, fewer
generations) kept apart from full runs, the Markdown report rewritten after every step, and the
parameter sweeps of the flexure-stiffness and advance-ratio figures.

A run writes to ``--out``: ``tables.md`` (every table, the seed's numbers beside ours),
``summary.csv`` (one row per input set), ``<problem>/cases/*.json`` (one record per case, resumable),
``sweep_<name>.csv`` (one row per point, resumable), and the PNG figures.  Ctrl-C keeps all of it.
"""
from __future__ import annotations

import argparse
import csv
import hashlib
import json
import sys
import time
from pathlib import Path

from .stiffness_report import (InputSet, bar_figure, hub_table, inputs_table, methods_table, set_records,
                               summary_rows, summary_table, sweep_figure)
from .stiffness_study import jz_against, load_config, problem_dict
from ..core.interrupt import exit_status
from .sweep import run_sweep

__all__ = ["add_arguments", "prepare", "Report", "run_param_sweep", "sweep_section", "run_report"]


def add_arguments(ap: argparse.ArgumentParser, out_default: str) -> None:
    ap.add_argument("--out", type=Path, default=Path(out_default), help=f"output directory (default {out_default})")
    ap.add_argument("--n-elements", type=int, default=0,
                    help="development: collocation elements instead of the problem files' (e.g. 24)")
    ap.add_argument("--generations", type=int, default=0, help="development: generations of every non-gradient case")
    ap.add_argument("--only", nargs="*", default=None, help="run only these input sets (case-name prefixes)")
    ap.add_argument("--no-cases", action="store_true", help="run no optimisation case (tables from the finished ones)")
    ap.add_argument("--no-sweeps", action="store_true", help="run no sweep point (figures from the finished ones)")
    ap.add_argument("--sweep-elements", type=int, default=0, help="collocation elements of the sweeps (default: the files')")
    ap.add_argument("--workers", type=int, default=1, help="processes for the sweeps (default 1; the machine is shared)")


def prepare(problem: Path, args, out: Path) -> dict:
    """The problem's configuration with the development overrides; refuses to mix a run with
    different overrides into an output directory that already holds cases of another setting."""
    changes = {}
    if args.n_elements:
        changes["grid.n_elements"] = args.n_elements
    if args.generations:
        for name, c in problem_dict(problem).get("cases", {}).items():
            if c.get("method") == "ga":
                changes[f"cases.{name}.generations"] = args.generations
    content = json.dumps(problem_dict(problem), sort_keys=True)  # comments and layout do not count
    fp = dict(problem=str(problem), sha1=hashlib.sha1(content.encode()).hexdigest(), changes=changes)
    out.mkdir(parents=True, exist_ok=True)
    f = out / "run_settings.json"
    if f.exists():
        old = json.loads(f.read_text())
        if old != fp:
            raise SystemExit(f"{out} holds cases run with other settings ({old['changes']}, problem sha1 "
                             f"{old['sha1'][:8]}); use another --out or delete {out}")
    else:
        f.write_text(json.dumps(fp, indent=1))
    _provenance(out)
    return load_config(problem, changes)


def _provenance(out: Path) -> None:
    """Append the library's git state to ``out/provenance.json`` (the working tree may be shared)."""
    import subprocess

    root = Path(__file__).resolve().parents[2]

    def git(*a):
        try:
            return subprocess.run(["git", "-C", str(root), *a], capture_output=True, text=True, timeout=20).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            return ""

    f = out / "provenance.json"
    runs = json.loads(f.read_text()) if f.exists() else []
    runs.append(dict(started=time.strftime("%Y-%m-%d %H:%M:%S"), head=git("rev-parse", "HEAD"),
                     modified=git("status", "--porcelain", "--", "periodic_ocp").splitlines()))
    f.write_text(json.dumps(runs, indent=1))


class Report:
    """Markdown sections and summary rows, rewritten to disk after every addition."""

    def __init__(self, out: Path, title: str, preamble: list[str]):
        self.out, self.title, self.preamble = out, title, preamble
        self.sections: list[list[str]] = []
        self.rows: list[dict] = []
        self.status = "running"

    def add(self, lines: list[str]) -> None:
        self.sections.append(lines)
        self.write()

    def add_sets(self, sets: list[InputSet], records: dict, figures: dict, fig_dir: Path, caption_suffix: str,
                 group: str = "") -> None:
        """One section per input set (inputs, methods, hub loads, its bar figure) and its summary row.
        ``figures``: {set name: (figure file stem, seed figure id)}; ``group`` prefixes the set names in
        the summary (e.g. "App. I")."""
        for s in sets:
            recs = set_records(s, records)
            if not recs:
                continue
            lines = [f"### {s.title}", "", f"Seed: {s.source}. {s.note}".rstrip(), ""]
            if s.name in figures:
                stem, fig_id = figures[s.name]
                cap = f"{fig_id} ({s.title}); ours: {caption_suffix}"
                p = bar_figure(fig_dir / f"{stem}.png", s, recs, cap)
                lines += [f"![{fig_id}]({p.name})", "", f"*{p.name}*: {cap}", ""]
            lines += ["Device inputs ΔK_n sin(nψ + φ_n): amplitude [% of the nominal stiffness] / phase [deg]", ""]
            lines += inputs_table(s, recs) + [""]
            lines += ["Performance: Jz (baseline = 100), Ju = 100 Wu uᵀu, wall time of the whole case (T-matrix "
                      "start included), response solves (trimmed periodic solves with the inputs fixed)", ""]
            lines += methods_table(s, recs) + [""]
            lines += ["4/rev vibratory hub loads [% Fz0 (forces), % Mz0 (moments)] and (in brackets) % of our "
                      "uncontrolled rotor", ""]
            lines += hub_table(s, recs) + [""]
            self.sections.append(lines)
            for row in summary_rows([s], records):
                row["set"] = f"{group}: {row['set']}" if group else row["set"]
                self.rows.append(row)
        self.write()

    def write(self) -> None:
        lines = [f"# {self.title}", "", f"Status: {self.status}.", ""] + self.preamble + [""]
        if self.rows:
            lines += ["## Summary: OCP beside the T-matrix controller and the non-gradient search", "",
                      "Jz with J = Jz + Ju in brackets; the OCP minimises J, so J is the like-for-like measure "
                      "(equal to Jz where Wu = 0).  Times are wall-clock seconds on the shared 2-core machine; "
                      "solves are trimmed periodic-response solves.", ""]
            lines += summary_table(self.rows) + [""]
        for sec in self.sections:
            lines += sec + [""]
        (self.out / "tables.md").write_text("\n".join(lines) + "\n")
        if self.rows:
            first = ["set", "source", "seed_Jz"]
            keys = first + sorted({k for r in self.rows for k in r} - set(first))
            with open(self.out / "summary.csv", "w", newline="") as f:
                w = csv.DictWriter(f, keys)
                w.writeheader()
                w.writerows(self.rows)


def run_param_sweep(problem: Path, param: str, values, args, csv_path: Path, *, inputs="flap+lag",
                    harmonics="2,3", Wu=1.0, log=print) -> list[dict]:
    """The sweep of one parameter (root-element fraction factor or mu) through :func:`run_sweep`."""
    pts = [dict(problem=str(problem), param=param, value=float(v), inputs=inputs, harmonics=harmonics, Wu=float(Wu),
                n_elements=int(args.sweep_elements or args.n_elements or 0)) for v in values]
    from .stiffness_study import sweep_point

    if args.no_sweeps:  # only what a previous run finished
        from .sweep import read_rows

        done = {float(r["value"]): r for r in read_rows(csv_path)}
        return [done[p["value"]] for p in pts if p["value"] in done]
    return run_sweep(pts, sweep_point, csv_path, workers=args.workers, log=log)


def sweep_section(rows: list[dict], nominal_value: float, xlabel: str, fig_path: Path, fig_id: str, caption: str,
                  seed_marks: dict | None, seed_text: str) -> list[str]:
    """Figure and table of a sweep, every Jz against the nominal point's baseline (Jz = 100 there)."""
    good = [r for r in rows if not r.get("error")]
    bad = [r for r in rows if r.get("error")]
    nom = next((r for r in good if abs(float(r["value"]) - nominal_value) < 1e-9), None)
    lines = [f"### {fig_id}: {caption}", ""]
    if nom is None:
        return lines + ["(the nominal point has not finished; no normalisation)", ""]
    xs = [float(r["value"]) for r in good]
    un = [jz_against(r, "base", nom) for r in good]
    oc = [jz_against(r, "ocp", nom) for r in good]
    tm = [jz_against(r, "tm", nom) for r in good]
    ju = [float(r["ocp_Ju"]) for r in good]
    curves = {"uncontrolled": un, "OCP, 2,3/rev flap + lag": oc, "T-matrix, scaled": tm, "Ju (OCP)": ju}
    sweep_figure(fig_path, xs, curves, xlabel, f"{fig_id}: {caption}", seed_marks)
    lines += [f"![{fig_id}]({fig_path.name})", "", f"*{fig_path.name}*: {fig_id}, {caption}. Seed: {seed_text}", "",
              f"| {xlabel} | Jz uncontrolled | Jz OCP | Jz T-matrix | OCP / uncontrolled [%] | Ju (OCP) | J OCP | "
              "J T-matrix | OCP s | T-matrix s / solves | OCP inputs |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r, x, u, o, t in zip(good, xs, un, oc, tm):
        lines.append(f"| {x:g} | {u:.1f} | {o:.1f} | {t:.1f} | {100 * o / u:.1f} | {float(r['ocp_Ju']):.2f} | "
                     f"{float(r['ocp_J']):.2f} | {float(r['tm_J']):.2f} | {float(r['ocp_s']):.1f} | "
                     f"{float(r['tm_s']):.1f} / {int(float(r['tm_solves']))} | {r['ocp_inputs']} |")
    lines += ["", "Jz columns: against the nominal point's uncontrolled 4/rev hub loads (nondimensional), as the "
                  "seed normalises its figures; J columns: the point's own objective (its own baseline = 100)."]
    for r in bad:
        lines.append(f"- {xlabel} = {r['value']}: **failed** — {r['error']}")
    return lines + [""]


def log_to_stdout(msg: str) -> None:
    print(msg, flush=True)


def timed(label: str, fn, *a, **k):
    t0 = time.perf_counter()
    out = fn(*a, **k)
    print(f"{label}: {time.perf_counter() - t0:.0f} s", flush=True)
    return out


def run_report(report: Report, steps, args, out: Path) -> int:
    """Run a script's ``steps()`` (adding sections to ``report``), mark and write the report; Ctrl-C
    keeps what finished.  Returns the exit status (0, or 130/143 when stopped by Ctrl-C/SIGTERM)."""
    try:
        steps()
        report.status = ("complete" if not (args.no_cases or args.no_sweeps)
                         else "regenerated from the finished cases and points")
        report.write()
    except KeyboardInterrupt as exc:
        interrupted(report)
        return exit_status(exc)
    print(f"wrote {out / 'tables.md'}")
    return 0


def interrupted(report: Report) -> None:
    report.status = "interrupted (Ctrl-C): the sections below are what finished"
    report.write()
    print("interrupted; finished cases and sweep points are kept", file=sys.stderr)
