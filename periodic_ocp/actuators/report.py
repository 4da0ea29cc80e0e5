"""``periodic-ocp actuator DATA.toml --out DIR``: identify the actuator, draw its loops, write the
identified measures (``measures.json``) and a short ``summary.md``.

Figures (axes in V and deg): ``major_loop.png`` (reference, identified Preisach, surrogate),
``minor_loops.png`` (quasi-static minor loops inside the major loop), ``rate_loops.png`` (major
loops at 1, 2, 4, 5/rev: reference, dynamic Preisach, surrogate).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .data import identify, load_actuator_data, sine_loop
from .dynamic import grid_convergence

__all__ = ["run"]


def _plot(path, curves, title):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    for u, d, kw in curves:
        ax.plot(np.r_[u, u[:1]], np.r_[d, d[:1]], **kw)
    ax.set_xlabel("stack voltage u [V]")
    ax.set_ylabel("flap angle δ [deg]")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def run(path, out) -> dict:
    """Identify the actuator of data file ``path`` and write figures and measures into ``out``."""
    data = load_actuator_data(path)
    ident = identify(data)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    ref, static, dyn = data.reference, ident.static, ident.dynamic
    n, lo, hi = data.samples, data.u_min, data.u_max
    amp, mid = 0.5 * (hi - lo), 0.5 * (hi + lo)
    psi, u = sine_loop(amp, mid, 1, n)
    truth = ref.static_model()
    # loop width of the reference, in fractions of the stroke
    g = truth.periodic_output(u)
    half = n // 2
    up = np.interp(u[half:][::-1], u[:half + 1], g[:half + 1])
    width = float(np.max(g[half:][::-1] - up)) / static.stroke
    _plot(out / "major_loop.png", [
        (u, g, dict(color="k", lw=2, label="reference (quasi-static)")),
        (u, static.periodic_output(u), dict(color="C0", ls="--", label="identified Preisach μ0")),
        (u, ident.surrogate_static.periodic_output(u)[0], dict(color="C3", ls=":", label="Bouc–Wen surrogate")),
    ], "Quasi-static major loop")
    minor = []
    for (a, m), c in zip([(85, 65), (40, 75), (25, 110), (25, 20), (15, 60)], ["k", "C0", "C1", "C2", "C4"]):
        _, um = sine_loop(a, m, 1, n)
        minor.append((um, static.periodic_output(um), dict(color=c, label=f"Preisach {m - a:.0f}–{m + a:.0f} V")))
        minor.append((um, ident.surrogate_static.periodic_output(um)[0], dict(color=c, ls=":", lw=1)))
    _plot(out / "minor_loops.png", minor, "Quasi-static minor loops (dotted: surrogate)")
    rate = []
    for h, c in zip([1, 2, 4, 5], ["C0", "C1", "C2", "C3"]):
        _, uh = sine_loop(amp, mid, h, n)
        rate.append((uh, ref.periodic_response(uh), dict(color=c, lw=2, alpha=0.5, label=f"reference {h}/rev")))
        rate.append((uh, dyn.periodic_output(uh), dict(color=c, ls="--", label=f"dynamic Preisach {h}/rev")))
        rate.append((uh, ident.surrogate_dynamic.periodic_output(uh)[0], dict(color=c, ls=":", lw=1)))
    _plot(out / "rate_loops.png", rate, f"Loops at 1, 2, 4, 5/rev, {data.omega * 60 / (2 * np.pi):.0f} rpm (dotted: surrogate)")
    conv = grid_convergence(dyn, lambda p: mid - amp * np.cos(5 * p))
    m = dict(ident.measures)
    m.update({"name": data.name, "source": data.source, "u_min_V": lo, "u_max_V": hi,
              "reference_loop_width_of_stroke": width, "periodic_solve_grid_convergence_5rev": conv})
    (out / "measures.json").write_text(json.dumps(m, indent=2) + "\n")
    fit = max(r["dynamic_error_of_stroke"] for r in m["fitted_loops"])
    held = max(r["dynamic_error_of_stroke"] for r in m["held_out_loops"])
    lines = [f"# Actuator {data.name}", "",
             f"- stroke {m['stroke_deg']:.3f} deg, reference loop width {100 * width:.1f} % of stroke",
             f"- dynamic Preisach (Eq. 4), worst loop error: fitted {100 * fit:.2f} %, held-out {100 * held:.2f} % of stroke",
             f"- surrogate worst loop error: dynamic {100 * m['surrogate_max_error_of_stroke']['dynamic']:.2f} %, "
             f"static {100 * m['surrogate_max_error_of_stroke']['static']:.2f} % of stroke",
             "", "| harmonic | loop [V] | held out | dyn. Preisach err % | static err % |", "|---|---|---|---|---|"]
    for r in m["fitted_loops"] + [dict(x, held_out=True) for x in m["held_out_loops"]]:
        lines.append(f"| {r['harmonic']} | {r['mean_V'] - r['amplitude_V']:.0f}–{r['mean_V'] + r['amplitude_V']:.0f} | "
                     f"{'yes' if r.get('held_out') else 'no'} | {100 * r['dynamic_error_of_stroke']:.2f} | "
                     f"{100 * r['static_error_of_stroke']:.2f} |")
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    return {"kind": "actuator", "problem": data.source, "stroke_deg": m["stroke_deg"],
            "fitted_max_error_of_stroke": fit, "held_out_max_error_of_stroke": held,
            "surrogate_max_error_of_stroke": m["surrogate_max_error_of_stroke"],
            "files": sorted(p.name for p in out.iterdir())}
