"""Figures 11–13 of the flap paper on our model: flap inputs, flap motion, 4/rev hub loads vs baseline.

Runs problems/flap_control.toml (T-matrix, OCP, free OCP on one model; or reads a previous
``--summary``), writes results/flap_control/{summary.json, fig11_inputs.png, fig12_flap_motion.png,
fig13_hub_loads.png, aero_model_check.json}.  The aero check evaluates the T-matrix inputs with the
quasi-steady and the unsteady (indicial) flap aerodynamics (issue 8: the quasi-steady form stays the
default only if the 4/rev hub loads change by less than 5 %).
Usage: python scripts/flap_control.py [--out results/flap_control] [--summary FILE] [--no-aero-check]
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from periodic_ocp.config import load_problem  # noqa: E402
from periodic_ocp.rotor.hub_loads import HUB_COMPONENTS  # noqa: E402
from periodic_ocp.studies.output import json_default  # noqa: E402
from periodic_ocp.studies.report import save_figure  # noqa: E402


def figures(summary: dict, out: Path) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cases = summary["cases"]
    names = list(cases)
    files = []
    # Fig. 11: harmonic amplitudes of each flap's input
    nf = len(cases[names[0]]["flaps"])
    fig, axes = plt.subplots(1, nf, figsize=(5 * nf, 3.6), squeeze=False)
    for j in range(nf):
        ax = axes[0, j]
        labels = None
        for k, name in enumerate(names):
            h = cases[name]["flaps"][j]["delta_harmonics"]
            labels = [f"{n}{cs}" for n in h for cs in ("c", "s")]
            vals = [v for n in h for v in h[n]]
            ax.bar(np.arange(len(vals)) + 0.8 * k / len(names), vals, width=0.8 / len(names), label=name)
            ax.set_xticks(np.arange(len(vals)) + 0.4 - 0.4 / len(names), labels, fontsize=7)
        ax.set_title(f"flap {cases[names[0]]['flaps'][j]['name']} at {cases[names[0]]['flaps'][j]['station']} R")
        ax.set_ylabel("δ harmonic [deg]")
        ax.axhline(0, color="k", lw=0.5)
    axes[0, 0].legend(fontsize=8)
    p = out / "fig11_inputs.png"
    save_figure(fig, p, dpi=120)
    files.append(p.name)
    # Fig. 12: flap motion over one revolution
    psi = np.linspace(0, 2 * np.pi, 721)
    fig, axes = plt.subplots(1, nf, figsize=(5 * nf, 3.4), squeeze=False)
    for j in range(nf):
        ax = axes[0, j]
        for name in names:
            h = cases[name]["flaps"][j]["delta_harmonics"]
            d = sum(c * np.cos(int(n) * psi) + s * np.sin(int(n) * psi) for n, (c, s) in h.items())
            ax.plot(np.degrees(psi), d, label=name)
        ax.axhline(4.0, color="r", ls=":", lw=0.8)
        ax.axhline(-4.0, color="r", ls=":", lw=0.8)
        ax.set_xlabel("ψ [deg]")
        ax.set_ylabel("δ [deg]")
        ax.set_title(f"flap {cases[names[0]]['flaps'][j]['name']}")
    axes[0, 0].legend(fontsize=8)
    p = out / "fig12_flap_motion.png"
    save_figure(fig, p, dpi=120)
    files.append(p.name)
    # Fig. 13: 4/rev hub loads per component vs baseline
    fig, ax = plt.subplots(figsize=(7, 3.6))
    base = dict(zip(cases[names[0]]["hub_4p"], cases[names[0]]["baseline_hub_Np_amp"]))
    series = [("baseline", base)] + [(n, cases[n]["hub_4p"]) for n in names]
    for k, (lab, h) in enumerate(series):
        ax.bar(np.arange(6) + 0.8 * k / len(series), [h[c] for c in HUB_COMPONENTS], width=0.8 / len(series), label=lab)
    ax.set_xticks(np.arange(6) + 0.4 - 0.4 / len(series), HUB_COMPONENTS)
    ax.set_yscale("log")
    ax.set_ylabel("4/rev amplitude [m0Ω²R², m0Ω²R³]")
    ax.legend(fontsize=8)
    p = out / "fig13_hub_loads.png"
    save_figure(fig, p, dpi=120)
    files.append(p.name)
    return files


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "flap_control")
    ap.add_argument("--problem", type=Path, default=ROOT / "problems" / "flap_control.toml")
    ap.add_argument("--summary", type=Path, default=None, help="plot a previous summary.json instead of solving")
    ap.add_argument("--no-aero-check", action="store_true")
    a = ap.parse_args(argv)
    a.out.mkdir(parents=True, exist_ok=True)
    if a.summary:
        summary = json.loads(a.summary.read_text())
    else:
        from periodic_ocp.studies.flap import run

        summary = run(load_problem(a.problem), a.out, print)
        (a.out / "summary.json").write_text(json.dumps(summary, indent=2, default=json_default) + "\n")
    print("figures:", ", ".join(figures(summary, a.out)))
    tm = next((c for c in summary["cases"].values() if c["method"] == "tmatrix"), None)
    if tm is not None and not a.no_aero_check:
        from periodic_ocp.rotor.flap_cases import compare_aero_models
        from periodic_ocp.rotor.flap_config import read_control, read_flaps
        from periodic_ocp.studies.rotor import read_rotor_model

        pr = load_problem(a.problem)
        model = read_rotor_model(pr)
        flaps = read_flaps(pr.table("flaps"))
        control = read_control(pr.table("control", {}), len(flaps))
        u = np.radians([v for f in tm["flaps"] for n in f["delta_harmonics"] for v in f["delta_harmonics"][n]])
        chk = compare_aero_models(model, flaps, control, summary.get("mu", 0.3), u)
        (a.out / "aero_model_check.json").write_text(json.dumps(chk, indent=2, default=json_default) + "\n")
        print(f"unsteady vs quasi-steady flap aerodynamics at the T-matrix inputs: 4/rev hub loads change by "
              f"{chk['max_change_percent_of_own']:.2f} % (largest component, of its own amplitude), "
              f"{chk['max_change_percent_of_baseline']:.2f} % of its baseline amplitude")


if __name__ == "__main__":
    import sys as _sys

    from periodic_ocp.core.interrupt import run_main

    _sys.exit(run_main(main))  # Ctrl-C / SIGTERM: one line, exit 130 / 143
