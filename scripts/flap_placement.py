"""The flap-placement study on the true flap rotor (seed 001, Sec. V-VI): the nine-point CCD with the
paper's T-matrix controller and the joint OCP per point, the surfaces (Eq. 15-16) beside Eq. 17,
A/B/C re-evaluated (Tables 3-4 layout), the true model's Hessian at the stationary points, the
direct NLP with the stations free and the epsilon-constraint front — through the one study pipeline
(kind = "flap_placement", resumable records in OUT/cases).

Writes OUT/summary.json, OUT/report.md and the figures.  Run::

    OMP_NUM_THREADS=1 python scripts/flap_placement.py [--workers 2] [--out results/flap_placement] [--quick]

``--quick``: a coarse model (2F/1L/1T, 12 elements) to try the pipeline in a few minutes.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from periodic_ocp.studies.flap_placement import run  # noqa: E402
from periodic_ocp.studies.output import json_default  # noqa: E402
from periodic_ocp.studies.problem import RotorProblem  # noqa: E402

QUICK = {"grid.n_elements": 12, "model.mode_set": "2F/1L/1T"}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", type=Path, default=ROOT / "problems" / "flap_placement.toml")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "flap_placement")
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args(argv)
    if a.workers is not None and a.workers < 1:
        ap.error("--workers must be >= 1")
    rp = RotorProblem.load(a.problem, QUICK if a.quick else None)
    s = run(rp, a.out, lambda m: print(m, flush=True), workers=a.workers)
    (a.out / "summary.json").write_text(json.dumps(s, indent=2, default=json_default) + "\n")
    print(f"wrote {a.out / 'summary.json'} and {a.out / 'report.md'}")
    return 0


if __name__ == "__main__":
    import sys as _sys

    from periodic_ocp.core.interrupt import run_main

    _sys.exit(run_main(main))  # Ctrl-C / SIGTERM: one line, exit 130 / 143
