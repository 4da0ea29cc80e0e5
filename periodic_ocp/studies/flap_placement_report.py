"""Markdown report and figures of the flap-placement study (seed 001, Tables 3–4, Eq. 17, Figs. 6–9, 14).

``write_report(summary, out)`` writes ``out/report.md`` and ``out/fig*.png`` from the summary of
:func:`periodic_ocp.studies.flap_placement.run`, the paper's numbers (``problems/data/
flap_placement_paper.toml``, every value cited there) beside ours.
"""
from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np

from ..core.response_surface import QuadraticSurface, coefficient_names
from .report import save_figure

__all__ = ["write_report", "PAPER_FILE"]

PAPER_FILE = Path(__file__).resolve().parents[2] / "problems" / "data" / "flap_placement_paper.toml"
NAMES = ("F_v", "F_p")


def _paper() -> dict:
    return tomllib.loads(PAPER_FILE.read_text())


def _t(header, rows) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return "\n".join(out + ["| " + " | ".join(str(c) for c in r) + " |" for r in rows])


def _f(v, nd=4) -> str:
    return "—" if v is None else f"{v:.{nd}f}"


def _ccd_table(s: dict, paper: dict, nm: str, tab: str) -> str:
    p = paper[tab]
    key_rsm, key_an = f"{nm}_rsm", f"{nm}_analysis"
    rows = []
    for i, c in enumerate(s["ccd"]):
        q = QuadraticSurface.from_dict({k: s["rsm"][nm][k] for k in coefficient_names(2)})
        r = float(q(np.array([c["x1"], c["x2"]])))
        rows.append([i + 1, f"{c['x1']:.3f}", f"{c['x2']:.3f}", f"{c['stations'][0]:.3f}", f"{c['stations'][1]:.3f}",
                     _f(r), _f(c[nm]), f"{c['error_percent'][nm]:.2f}",
                     _f(p[key_rsm][i]), _f(p[key_an][i]), f"{p['error_percent'][i]:.2f}"])
    return _t(["#", "x1", "x2", "inboard", "outboard", "RSM", "analysis", "error %", "paper RSM", "paper analysis",
               "paper error %"], rows)


def _coef_table(s: dict, paper: dict) -> str:
    rows = []
    for nm in NAMES:
        for k in coefficient_names(2):
            pc = s.get("paper_controller")
            rows.append([nm, k, _f(s["rsm"][nm][k]), _f(pc["rsm"][nm][k]) if pc else "—",
                         _f(paper["eq17"][nm][k])])
    main = "OCP" if s.get("controller", "ocp") == "ocp" else "T-matrix"
    return _t(["surface", "coefficient", f"ours ({main})", "ours (T-matrix, the paper's controller)", "Eq. 17"], rows)


def axis_ranges(coefs: dict, alpha: float = float(np.sqrt(2.0))) -> tuple[float, float]:
    """(range along x1 at x2 = 0, range along x2 at x1 = 0) of a quadratic surface over ±``alpha``
    (max − min of A_i x + A_ii x² on the axis): how sensitive it is to each flap inside the move limits."""
    out = []
    for a, aa in ((coefs["A1"], coefs["A11"]), (coefs["A2"], coefs["A22"])):
        xs = [-alpha, alpha] + ([-a / (2 * aa)] if aa and abs(a / (2 * aa)) < alpha else [])
        v = [a * x + aa * x * x for x in xs]
        out.append(float(max(v) - min(v)))
    return out[0], out[1]


def coefficient_discussion(ours: dict, paper: dict) -> list[str]:
    """Bullets comparing our surfaces with Eq. 17, computed from the coefficients: the signs that
    agree, the outboard/inboard sensitivity (:func:`axis_ranges`) and the curvature along x2."""
    lines = []
    for nm in NAMES:
        o, p = ours[nm], paper[nm]
        keys = [k for k in coefficient_names(2) if k != "A0"]
        differ = [k for k in keys if np.sign(o[k]) != np.sign(p[k])]
        (o1, o2), (p1, p2) = axis_ranges(o), axis_ranges(p)
        curv = lambda c: "concave" if c["A22"] < 0 else "convex"   # noqa: E731
        lines.append(
            f"- {nm}: {len(keys) - len(differ)} of {len(keys)} coefficient signs agree with Eq. 17"
            + (f" (differ: {', '.join(differ)})" if differ else "")
            + f"; over the move limits it varies {o2:.3f} along x2 and {o1:.3f} along x1 (Eq. 17: {p2:.3f} / "
            f"{p1:.3f}), so it is {'more' if o2 > o1 else 'less'} sensitive to the outboard flap "
            f"({'as in' if (o2 > o1) == (p2 > p1) else 'unlike'} the paper's Sec. VII conclusion 2); {curv(o)} along x2 "
            f"(A22 {o['A22']:+.4f}; Eq. 17 {p['A22']:+.4f}, {curv(p)}).")
    return lines


def _config_table(s: dict, paper: dict, key: str = "configurations") -> str:
    rows = []
    for lab, c in s[key].items():
        pc = paper["configurations"].get(lab, {})
        rows.append([lab, f"({c['stations'][0]:.4f}, {c['stations'][1]:.4f})", _f(c["F_v_rsm"]), _f(c.get("F_v")),
                     f"{c.get('F_v_error_percent', float('nan')):.2f}", _f(c["F_p_rsm"]), _f(c.get("F_p")),
                     f"{c.get('F_p_error_percent', float('nan')):.2f}",
                     f"({pc['stations'][0]:.3f}, {pc['stations'][1]:.3f})" if pc else "—",
                     _f(pc.get("F_v"), 3), _f(pc.get("F_p"), 3), _rule(c.get("rule", ""))])
    return _t(["config", "stations /R", "F_v RSM", "F_v analysis", "err %", "F_p RSM", "F_p analysis", "err %",
               "paper stations", "paper F_v", "paper F_p", "rule"], rows)


def _pair(r: dict) -> str:
    """``OCP (T-matrix)`` Jv/Jv0 of a speed-sweep row, or which failed (never a number)."""
    o, t = r["ocp"], r["tmatrix"]
    return ("failed" if "error" in o else f"{o['Jv_ratio']:.4f}") + " (" + ("failed" if "error" in t else f"{t['Jv_ratio']:.4f}") + ")"


def _rule(rule: str) -> str:
    """The summary's ``rule`` in a word: the paper's gap rule, our knee fallback or a minimum."""
    return "knee (no gap)" if rule.startswith("knee") else ("gap" if "gap" in rule else "minimum")


def _stationary_table(s: dict, paper: dict) -> str:
    rows = []
    for nm in NAMES:
        sp, pp = s["rsm"][nm]["stationary"], paper["stationary"][nm]
        hc = (s.get("hessian_check") or {}).get(nm)
        rows.append([nm, f"({sp['x'][0]:.3f}, {sp['x'][1]:.3f})", ", ".join(f"{v:.4f}" for v in sp["eigenvalues"]),
                     sp["kind"] + ("" if sp["inside"] else " (outside)"),
                     "—" if hc is None else ", ".join(f"{v:.4f}" for v in hc["eigenvalues_model"]),
                     "—" if hc is None else hc["kind_model"],
                     f"({pp['x'][0]:.3f}, {pp['x'][1]:.3f})", ", ".join(f"{v:.3f}" for v in pp["eigenvalues"]),
                     pp["kind"]])
    return _t(["surface", "x*", "RSM eigenvalues", "RSM verdict", "true-model FD eigenvalues", "true-model verdict",
               "paper x*", "paper eigenvalues", "paper verdict"], rows)


def write_report(s: dict, out: Path) -> Path:
    out = Path(out)
    paper = _paper()
    figures(s, out)
    n_ccd = len(s["ccd"])
    ctl = "OCP" if s.get("controller", "ocp") == "ocp" else "T-matrix"
    pc = s.get("paper_controller")
    lines = [f"# {s.get('title', 'Flap placement')}", "",
             f"True model: {s['model']['mode_set']}, {s['model']['n_elements']}×{s['model']['degree']} Legendre "
             f"collocation, μ = {s['mu']}, actuator = {s['actuator']} (`[study] actuator`: \"linear\" = the deflection is "
             "the input; \"hysteresis\" = the voltage through the dynamic Preisach actuator, F_v and F_p from the "
             "exact re-evaluation).  At every point: the paper's T-matrix controller (Eq. 9–13)"
             + (" and the joint OCP seeded by it" if pc is not None else "") + f"; the surfaces below are the {ctl}'s.  "
             "F_v = Jv/Jv(initial), F_p = P_t/P_t(initial) "
             "(Eq. 7), each with its own controller's initial-configuration values.", "",
             f"Inflow: {s.get('inflow', 'drees')}"
             + (" (the paper's, Sec. III.B): per point the converged wake ↔ trim baseline (Jv0 on its own wake), "
                "T0 identified on that frozen wake, the answer's Jv and P_t on its own converged wake."
                if s.get("inflow") == "free_wake" else "."), "",
             f"**Timing**: the {n_ccd}-point CCD took {s['ccd_wall_time_s']:.0f} s wall on {s['workers']} worker(s) "
             f"(the paper: 9 × 48 min); the response-surface study {s['wall_time_s']:.0f} s with "
             f"{s['evaluations']} placement evaluations"
             + (f", the whole run {s['study_wall_time_s']:.0f} s" if s.get("study_wall_time_s") else "")
             + (f"; per CCD point (setup + controllers, as recorded): {sum(s['ccd_point_time_s']):.0f} s "
                f"summed, {max(s['ccd_point_time_s']):.0f} s at most" if s.get("ccd_point_time_s") else "")
             + " (a resumed run counts only what it computed).", "",
             f"## Table 3 layout: F_v ({ctl}) — ours beside the paper's", "", _ccd_table(s, paper, "F_v", "table3"), "",
             f"## Table 4 layout: F_p ({ctl})", "", _ccd_table(s, paper, "F_p", "table4"), ""]
    if pc is not None:
        lines += ["## The paper's controller (T-matrix): Table 3–4 layout", "",
                  _ccd_table(pc, paper, "F_v", "table3"), "", _ccd_table(pc, paper, "F_p", "table4"), ""]
    lines += _acceptance_lines(s) + _authority_lines(s) + _free_wake_lines(s)
    lines += ["## Surface coefficients beside Eq. 17", "", _coef_table(s, paper), "",
              "Fit errors over the nine points (mean / std, %): " + "; ".join(
                  f"{nm} {ctl} {s['rsm'][nm]['error_mean_percent']:.2f} / {s['rsm'][nm]['error_std_percent']:.2f}"
                  + ("" if pc is None else f", T-matrix {pc['rsm'][nm]['error_mean_percent']:.2f} / "
                                           f"{pc['rsm'][nm]['error_std_percent']:.2f}") for nm in NAMES)
              + " (paper Sec. VI.A: F_v 0.01 / 2.44, F_p 0.03 / 2.18).", "",
              "Differences from Eq. 17 (computed from the coefficients above):", "",
              *coefficient_discussion(s["rsm"], paper["eq17"]), "",
              "## Stationary points and the true model's Hessian (central differences)", "",
              _stationary_table(s, paper), "",
              f"## Configurations A, B, C re-evaluated with the true model ({ctl})", "", _config_table(s, paper), ""]
    if pc is not None:
        lines += ["T-matrix controller's surfaces:", "", _config_table(pc, paper), "",
                  f"Front gap of the OCP surfaces: {s['front_gap']}; of the T-matrix surfaces: {pc['front_gap']}.", ""]
    else:
        lines += [f"Front gap of the {ctl} surfaces: {s['front_gap']}.", ""]
    if s.get("direct"):
        lines += _direct_lines(s)
    for key, head in (("pareto", "## ε-constraint front on the true model, budgets between the RSM's F_p(B) and "
                                 "F_p(A) (min J s.t. P_t ≤ ε·P_t(initial), stations free; swept from A, B, C)"),
                      ("pareto_below_direct", "## ε-constraint front below the direct optimum's F_p (the active "
                                              "part of the true front; swept down from the direct optimum)")):
        if not s.get(key):
            continue

        def _st(p):
            return "—" if not p.get("stations") else f"({p['stations'][0]:.4f}, {p['stations'][1]:.4f})"

        def _ver(p):
            v = p.get("verification") or {}
            return "—" if "F_v" not in v else f"F_v {v['F_v']:.4f}, F_p {v['F_p']:.4f} ({v['status']})"

        lines += [head, "",
                  _t(["ε", "sweep", "F_v", "F_p", "F_J", "stations", "status", "FE fixed-placement re-solve",
                      "dominated by a CCD point"],
                     [[_f(p["epsilon"]), p.get("sweep"), _f(p.get("F_v")), _f(p.get("F_p")), _f(p.get("F_J")), _st(p),
                       p.get("status") if "error" not in p else p["error"][:80], _ver(p), p.get("dominated_by_ccd")]
                      for p in s[key]]), ""]
    if s.get("speed_sweep"):
        sw = s["speed_sweep"]
        mus = [r["mu"] for r in next(iter(sw["rows"].values()))]
        lines += ["## Forward-speed sweep (Fig. 14): Jv/Jv0 of the OCP (T-matrix)", "",
                  _t(["layout", "stations"] + [f"μ = {m:.2f}" for m in mus],
                     [[k, "(" + ", ".join(f"{v:.4f}" for v in sw["layouts"][k]) + ")"]
                      + [_pair(r) for r in rows] for k, rows in sw["rows"].items()]), ""]
        rel = sw.get("relative_to_initial") or []
        labs = [k for k in sw["rows"] if k != "initial"]
        if rel:
            lines += ["OCP of A, B, C over the initial layout's, Jv / P_t, beside the paper's Fig. 14 trend "
                      "(Sec. VI.D: A less vibration at every speed for 33–111 % more flap power; B almost "
                      "identical to the initial layout; C less vibration for a very low power penalty):", "",
                      _t(["μ"] + [f"{k}: Jv / P_t" for k in labs] + ["A as the paper?"],
                         [[f"{d['mu']:.2f}"] + [("failed" if "error" in d[k] else f"{d[k]['Jv']:.3f} / {d[k]['P_t']:.3f}")
                                                for k in labs]
                          + [d.get("A_as_paper")] for d in rel]), ""]
    lines += ["Figures: fig6_Fv.png, fig7_Fp.png (surfaces, cf. paper Figs. 6–7), fig9_pareto.png (fronts, "
              "cf. Figs. 8–9)" + (", fig14_speed.png" if s.get("speed_sweep") else "") + "."]
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path


def _acceptance_lines(s: dict) -> list:
    """The placement issue's acceptance items as measured (studies.flap_placement.acceptance)."""
    a = s.get("acceptance")
    if not a:
        return []
    rows = [[f"RSM reproduces the nine points within ±{a['band_percent']:g} % ({nm})",
             f"largest error {a[f'rsm_max_error_percent_{nm}']:.2f} %", a[f"rsm_within_band_{nm}"]] for nm in NAMES]
    if "direct_le_best_ccd" in a:
        rows += [["direct optimum (FE re-solve) ≤ best CCD point, by F_J",
                  f"{_f(a['direct_F_J_verified'])} vs {_f(a['best_ccd_F_J'])}", a["direct_le_best_ccd"]],
                 ["direct optimum (FE re-solve) ≤ configuration A, by F_J",
                  f"{_f(a['direct_F_J_verified'])} vs {_f(a['A_F_J'])}", a["direct_le_A"]]]
    if "front_points" in a:
        rows.append(["ε-front points verified / undominated by a CCD point",
                     f"{a['front_verified']} / {a['front_undominated']} of {a['front_points']}",
                     a["front_all_verified_undominated"]])
    if a.get("ccd_within_time") is not None:
        rows.append(["nine-point design under 10 min (this run; resumed points count 0)",
                     f"{a['ccd_wall_time_s']:.0f} s wall", a["ccd_within_time"]])
    return ["## Acceptance (placement issue), as measured", "", _t(["item", "measured", "met"], rows), ""]


def _authority_lines(s: dict) -> list:
    """Peak |δ| per flap at each CCD point against the deflection limit: a hard bound of the
    controllers (``delta_bound``), or only the actuator authority the unconstrained Eq. 9 answers are
    checked against."""
    act, c = s.get("ccd_actuation"), s.get("control")
    if not act or not c:
        return []
    lim = c["delta_limit_deg"]
    volts = any("voltage_V" in v for a in act for v in a.values())
    how = ("the voltage through the exact actuator, an answer outside the voltage authority scaled into it "
           "(T-matrix); δ is bounded by the actuator's stroke" if volts else
           f"a hard bound |δ| ≤ {lim}° of the OCP and the T-matrix scaling" if c["delta_bound"] else
           f"no hard bound (the paper's unconstrained Eq. 9 controller, β = {', '.join(f'{b:g}' for b in c['beta'])}); "
           f"{lim}° is the actuator authority the answers are checked against")
    rows = []
    for i, a in enumerate(act):
        cells = [i + 1]
        for m in ("ocp", "tmatrix"):
            pk = a.get(m, {}).get("delta_peak_deg")
            cells.append("—" if pk is None else " / ".join(f"{v:.2f}" for v in pk))
        if volts:
            vr = a.get("tmatrix", {}).get("voltage_V")
            cells.append("—" if vr is None else " / ".join(f"{lo:.0f}..{hi:.0f}" for lo, hi in vr))
        r = a.get("ocp", {}).get("P_t_smooth_over_exact")
        cells.append("—" if r is None else f"{r:.5f}")
        worst = max(max(v["delta_peak_deg"]) for v in a.values())
        cells.append("beyond" if worst > lim + 0.01 else ("at the limit" if worst >= lim - 0.01 else "within"))
        rows.append(cells)
    return ["## Flap authority at the CCD points (peak |δ| inboard / outboard, deg)", "",
            f"Deflection: {how}.", "", _t(["#", "OCP", "T-matrix"] + (["T-matrix voltage range [V]"] if volts else [])
                 + ["OCP: smooth-max P_t / Eq. 7", f"vs {lim}°"], rows), ""]


def _free_wake_lines(s: dict) -> list:
    """Outer wake ↔ trim iterations per CCD point and configuration (free wake only), with Jv/Jv0 of
    the answer on the baseline's frozen wake (where T0 was identified) beside its own wake's."""
    fw = s.get("ccd_free_wake")
    if not fw:
        return []
    rows = [[i + 1] + _fw_cells(p) for i, p in enumerate(fw)]
    rows += [[k] + _fw_cells(c["free_wake"]) for k, c in s.get("configurations", {}).items() if c.get("free_wake")]
    return ["## Free wake: outer iterations per point (baseline / answer on its own wake)", "",
            _t(["point", "controller", "baseline outer", "baseline start", "answer outer", "Jv/Jv0 frozen baseline wake",
                "Jv/Jv0 own wake"], rows), ""]


def _fw_cells(p: dict) -> list:
    m, d = next(iter(p.items()))
    return [m, d["baseline_outer_iterations"], d.get("baseline_start", "cold"), d["outer_iterations"],
            _f(d["Jv_ratio_frozen_wake"]),
            _f(d["Jv_ratio_own_wake"])]


def _direct_lines(s: dict) -> list:
    d = s["direct"]
    v = d.get("verification") or {}
    g = d.get("gradient_check") or {}
    best = int(np.argmin(s["ccd_objective"])) if s.get("ccd_objective") else None
    rows = [["direct NLP (smooth spanwise basis)", f"({d['stations'][0]:.4f}, {d['stations'][1]:.4f})",
             _f(d["F_J"]), _f(d["F_v"]), _f(d["F_p"]), d["status"]]]
    if v:
        rows.append(["  re-solved: FE fixed-placement OCP", "same", _f(v["F_J"]), _f(v["F_v"]), _f(v["F_p"]), v["status"]])
    if best is not None:
        c = s["ccd"][best]
        rows.append([f"best CCD point (#{best + 1}) by J", f"({c['stations'][0]:.4f}, {c['stations'][1]:.4f})",
                     _f(s["ccd_objective"][best]), _f(c["F_v"]), _f(c["F_p"]), "—"])
    out = ["## Direct NLP: the stations as variables (min J = Jv + β|u|², Eq. 9)", "",
           "F_J = J/J(initial), the OCP's own objective (the OCP minimises J = (1 − Σβ) Jv + Σβ|u|², not Jv "
           "alone, so F_v of the OCP is not a pure vibration measure).", "",
           _t(["design", "stations /R", "F_J", "F_v", "F_p", "status"], rows), ""]
    if "gradient_multiplier" in g:
        out += [f"Gradient check of d(J*/Jv0)/dx at the optimum: IPOPT multipliers of the fixed stations "
                f"{['%.5g' % x for x in g['gradient_multiplier']]} vs central differences (h = {g['step']} R) "
                f"{['%.5g' % x for x in g['gradient_fd']]} (relative difference {g['rel_diff']:.2e}).", ""]
    elif g:
        out += [f"Gradient check failed: {g.get('error')}", ""]
    return out


def figures(s: dict, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..core.response_surface import MoveLimits

    paper = _paper()
    m = paper["move_limits"]
    lim = MoveLimits(tuple(m["lower"]), tuple(m["upper"]), float(np.sqrt(2.0)))
    g = np.linspace(-lim.alpha, lim.alpha, 121)
    P = np.stack(np.meshgrid(g, g), axis=-1)
    R = lim.to_physical(P)
    X = np.array([[c["x1"], c["x2"]] for c in s["ccd"]])
    St = lim.to_physical(X)
    for nm, fname in (("F_v", "fig6_Fv.png"), ("F_p", "fig7_Fp.png")):
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
        ours = "ours (OCP)" if s.get("controller", "ocp") == "ocp" else "ours (T-matrix)"
        for ax, (lab, coefs) in zip(axes, ((ours, s["rsm"][nm]), ("paper Eq. 17", paper["eq17"][nm]))):
            q = QuadraticSurface.from_dict({k: coefs[k] for k in coefficient_names(2)})
            cs = ax.contourf(R[..., 0], R[..., 1], q(P), levels=20, cmap="viridis")
            fig.colorbar(cs, ax=ax)
            ax.plot(St[:, 0], St[:, 1], "ks", ms=4)
            if lab.startswith("ours"):
                for k, c in s["configurations"].items():
                    ax.plot(*c["stations"], "wo", mfc="none", mew=2)
                    ax.annotate(k, c["stations"], color="w", xytext=(5, 5), textcoords="offset points")
            ax.set_title(f"{nm}: {lab}")
            ax.set_xlabel("inboard r/R")
            ax.set_ylabel("outboard r/R")
        save_figure(fig, out / fname, dpi=110)
    fig, ax = plt.subplots(figsize=(6, 5))
    fr = s["front"]
    ctl = "OCP" if s.get("controller", "ocp") == "ocp" else "T-matrix"
    ax.plot([p["F_v"] for p in fr], [p["F_p"] for p in fr], "r.", ms=2, label=f"RSM Pareto front ({ctl} surfaces)")
    ax.plot([c["F_v"] for c in s["ccd"]], [c["F_p"] for c in s["ccd"]], "ks", ms=5, label="CCD points (true model)")
    for k, c in s["configurations"].items():
        if "F_v" in c:
            ax.plot(c["F_v"], c["F_p"], "bo", mfc="none", ms=8)
            ax.annotate(k, (c["F_v"], c["F_p"]), xytext=(5, 4), textcoords="offset points")
    ok = [p for p in (s.get("pareto") or []) + (s.get("pareto_below_direct") or []) if "F_v" in p]
    if ok:
        ok = sorted(ok, key=lambda p: p["F_p"])
        ax.plot([p["F_v"] for p in ok], [p["F_p"] for p in ok], "g^-", ms=6, label="ε-constraint (true model)")
    if s.get("direct") and s["direct"].get("F_v") is not None:
        ax.plot(s["direct"]["F_v"], s["direct"]["F_p"], "m*", ms=12, label="direct NLP (stations free)")
    ax.set_xlabel("F_v")
    ax.set_ylabel("F_p")
    ax.set_title("Criterion space and fronts, cf. paper Figs. 8–9")
    ax.legend(fontsize=7)
    save_figure(fig, out / "fig9_pareto.png", dpi=110)
    if s.get("speed_sweep"):
        sw = s["speed_sweep"]
        fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4.2))
        for k, rows in sw["rows"].items():
            ok = [r for r in rows if "error" not in r["ocp"]]
            ax.plot([r["mu"] for r in ok], [100 * (1 - r["ocp"]["Jv_ratio"]) for r in ok], "o-", label=f"{k} (OCP)")
            bx.plot([r["mu"] for r in ok], [r["ocp"]["P_t_W"] for r in ok], "o-", label=f"{k} (OCP)")
        ax.set_xlabel("μ")
        ax.set_ylabel("vibration reduction 100 (1 − Jv/Jv0) [%]")
        ax.set_title("cf. paper Fig. 14 (vibration)")
        bx.set_xlabel("μ")
        bx.set_ylabel("flap power P_t [W]")
        bx.set_title("cf. paper Fig. 14 (flap power)")
        ax.legend(fontsize=8)
        save_figure(fig, out / "fig14_speed.png", dpi=110)
