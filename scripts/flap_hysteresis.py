"""The three-actuator comparison of issue 9 (flap paper Sec. II/VI: "hysteresis changes both the
vibration reduction and the flap power"): no hysteresis, static and dynamic Preisach, each for the
T-matrix controller (identified through the exact actuator) and the OCP (through the smooth surrogate),
every answer re-evaluated with the exact actuator.

Runs problems/flap_hysteresis.toml through the study pipeline (resumable: ``--out`` keeps the case
records) and writes ``--out``/{summary.json, records.csv, comparison.md}.
Usage: python scripts/flap_hysteresis.py [--problem FILE] [--out results/flap_hysteresis]
       [--set model.mode_set=2F/1L/1T --set grid.n_elements=8]   (a small model for a quick look)
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from periodic_ocp.studies.output import json_default  # noqa: E402
from periodic_ocp.studies.problem import RotorProblem  # noqa: E402
from periodic_ocp.studies.record import write_csv  # noqa: E402
from periodic_ocp.studies.report import md_table  # noqa: E402
from periodic_ocp.studies.runner import run_cases  # noqa: E402


def _value(text: str):
    for conv in (int, float):
        try:
            return conv(text)
        except ValueError:
            pass
    return text


def comparison_table(records: dict) -> str:
    """Jv/Jv0 (exact and surrogate), flap power and peak voltage per actuator and method."""
    rows = []
    for r in records.values():
        peak_V = max(max(v["max_V"], -v["min_V"]) for v in r.voltage)
        sur = "" if r.Jv_surrogate is None else f"{r.Jv_surrogate / r.Jv_baseline:.4f}"
        rows.append([r.actuator, r.method, f"{r.Jv / r.Jv_baseline:.4f}", sur, f"{r.flap_power['P_t_W']:.3f}",
                     f"{peak_V:.1f}", " / ".join(f"{v['steady_V']:.2f}" for v in r.voltage),
                     f"{max(f['delta_peak_deg'] for f in r.flaps):.2f}", r.response_solves, f"{r.wall_time_s:.1f}"])
    return md_table(["actuator", "method", "Jv/Jv0 (exact)", "Jv/Jv0 (surrogate)", "P_t [W]", "peak |u| [V]",
                     "DC bias [V]", "peak δ [deg]", "response solves", "wall [s]"], rows)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", type=Path, default=ROOT / "problems" / "flap_hysteresis.toml")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "flap_hysteresis")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="dotted-key override")
    a = ap.parse_args(argv)
    over = {k: _value(v) for k, v in (s.split("=", 1) for s in a.set)}
    problem = RotorProblem.load(a.problem, over or None)
    records = run_cases(problem, out=a.out, errors="raise")
    write_csv(records, a.out / "records.csv")
    (a.out / "summary.json").write_text(json.dumps({k: r.to_dict() for k, r in records.items()}, indent=1,
                                                   default=json_default) + "\n")
    table = comparison_table(records)
    (a.out / "comparison.md").write_text(f"# Three actuators ({problem.source})\n\n{table}\n")
    print(table)


if __name__ == "__main__":
    import sys as _sys

    from periodic_ocp.core.interrupt import run_main

    _sys.exit(run_main(main))  # Ctrl-C / SIGTERM: one line, exit 130 / 143
