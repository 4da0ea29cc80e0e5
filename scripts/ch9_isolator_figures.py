#!/usr/bin/env python
"""Regenerate Figs. 9.6–9.18 of seed 000 (semi-active isolator, Ch. 9) and a table of our numbers
beside the seed's.

Writes into ``--out`` (default ``results/ch9``): ``fig9_6.png`` … ``fig9_18.png``,
``controllers.md`` / ``controllers.csv`` (the comparison table), ``sweep.csv`` (the phase sweeps of
Figs. 9.14, 9.15, 9.18, one line per point as it finishes).  The tables are rewritten after every
section, so Ctrl-C leaves everything finished so far on disk.

Usage:  python scripts/ch9_isolator_figures.py [--out DIR] [--step DEG]
"""
from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from scipy.optimize import brentq  # noqa: E402

from periodic_ocp.control.isolator_loops import (adaptive_loop, closed_loop, cycle_amplitudes,  # noqa: E402
                                                 offline_tmatrix, open_loop, steady_state_plant)
from periodic_ocp.core.interrupt import exit_status, run_main  # noqa: E402
from periodic_ocp.control.tmatrix import (Identification, identify_by_perturbation,  # noqa: E402
                                          optimal_input, scale_to_limit, single_harmonic_peak,
                                          tmatrix_control)
from periodic_ocp.core.fourier import harmonics_from_samples  # noqa: E402
from periodic_ocp.isolator import (TABLE_9_1, harmonic_input, passive_transmissibility,  # noqa: E402
                                   periodic_steady_state, simulate)

from periodic_ocp.studies.report import save_figure, seed_tables  # noqa: E402

STIFF = TABLE_9_1
DAMP = TABLE_9_1.with_device("damper")
_SEED = seed_tables("ch9")    # problems/data/ch9_seed_tables.toml: §9.4.2.1, §9.4.2.2, §9.4.3.1
SEED_U = {d: np.array(_SEED["tmatrix_input"][d]) for d in ("stiffness", "damper")}
SEED_U_SCALED = np.array(_SEED["tmatrix_input_scaled"]["stiffness"])
SEED_CLOSED = {deg: np.array(_SEED["closed_loop_input"][f"phase_{deg}"]) for deg in (45, 90)}
COLUMNS = ["quantity", "source", "seed", "ours", "note"]


class Report:
    """Rows of the comparison table, rewritten to disk after every section."""

    def __init__(self, out: Path):
        self.out, self.rows, self.notes = out, [], []

    def add(self, quantity, source, seed, ours, note=""):
        self.rows.append(dict(quantity=quantity, source=source, seed=seed, ours=ours, note=note))

    def write(self, status: str):
        with open(self.out / "controllers.csv", "w", newline="") as f:
            w = csv.DictWriter(f, COLUMNS)
            w.writeheader()
            w.writerows(self.rows)
        lines = ["# Ch. 9 semi-active isolator: T-matrix controllers, ours beside seed 000", "",
                 f"Status: {status}.  Table 9.1 parameters; amplitudes of the support force Fs in "
                 "units of Fo; inputs u = u_2c cos 2Ωt + u_2s sin 2Ωt (Eq. 9.11a), |u| ≤ 1 (Eq. 9.9).",
                 "", "| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
        cell = lambda v: str(v).replace("|", "\\|")
        lines += ["| " + " | ".join(cell(r[c]) for c in COLUMNS) + " |" for r in self.rows]
        if self.notes:
            lines += ["", "## Notes", ""] + self.notes
        (self.out / "controllers.md").write_text("\n".join(lines) + "\n")


def fmt(u):
    return "(" + ", ".join(f"{v:.4f}" for v in np.atleast_1d(u)) + ")"


def pct(a):
    return f"{100 * a:.1f} %"


def ang(u):
    return float(np.degrees(np.arctan2(u[1], u[0])))


def steady(p, u, phase=0.0):
    return periodic_steady_state(p, harmonic_input(u[0], u[1], p.omega), phase=phase, n_samples=512)


def spectrum_bars(ax, ss, title):
    p = ss.params
    n = np.arange(5)
    Fc = harmonics_from_samples(p.disturbance(ss.t), list(n))
    Sc = harmonics_from_samples(ss.Fs, list(n))
    famp = [abs(Fc[0])] + [np.hypot(Fc[2 * k - 1], Fc[2 * k]) for k in n[1:]]
    samp = [abs(Sc[0])] + [np.hypot(Sc[2 * k - 1], Sc[2 * k]) for k in n[1:]]
    ax.bar(n - 0.18, np.array(famp) / p.F0, 0.36, label="F")
    ax.bar(n + 0.18, np.array(samp) / p.F0, 0.36, label="Fs")
    for k in (1, 3):
        ax.text(k + 0.18, samp[k] / p.F0 + 0.02, f"{samp[k] / p.F0:.2f}", ha="center")
    ax.set_xticks(n, ["0", "Ω", "2Ω", "3Ω", "4Ω"])
    ax.set_xlabel("frequency")
    ax.set_ylabel("amplitude / Fo [-]")
    ax.set_ylim(0, 1.1)
    ax.set_title(title)
    ax.legend()


def save(fig, out, name):
    save_figure(fig, out / name, 110)


def conformal_T(z0, u):
    """The rotation-scaling T (the structure of the exact Jacobian) with −T⁻¹ z0 = u."""
    Z, U = complex(z0[0], -z0[1]), complex(u[0], -u[1])
    G = -Z / U
    return np.array([[G.real, G.imag], [-G.imag, G.real]])


# -- sections -------------------------------------------------------------------------------------
def baseline(out, rep):
    ss = steady(STIFF, [0.0, 0.0])
    t, x, v, u, F, Fs = simulate(STIFF, 20 * STIFF.period, lambda t: 0.0)
    tc, a = cycle_amplitudes(t, Fs, STIFF)
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    ax[0].plot(t, F, label="F")
    ax[0].plot(t, Fs, label="Fs")
    ax[0].set_xlabel("time t [s]")
    ax[0].set_ylabel("force / Fo [-]")
    ax[0].set_title("Fig. 9.6a  baseline time history (from rest)")
    ax[0].legend()
    spectrum_bars(ax[1], ss, "Fig. 9.6b  baseline frequency content")
    save(fig, out, "fig9_6.png")
    a1 = ss.support_amplitudes()[1]
    rep.add("passive |Fs(Ω)|/Fo", "Fig. 9.6b", "0.41", f"{a1:.5f} (closed form "
            f"{passive_transmissibility(STIFF):.6f}; time domain, cycle 20: {a[-1]:.5f})")
    return a1


def open_loop_inputs(out, rep, passive):
    res = {}
    for p in (STIFF, DAMP):
        dev = p.device
        plant = steady_state_plant(p)
        r_raw = tmatrix_control(plant, np.zeros(2), 1e-4)
        r_sc = tmatrix_control(plant, np.zeros(2), 1e-4, peak=single_harmonic_peak, limit=1.0)
        res[dev] = (r_raw, r_sc)
        s_raw, s_sc = steady(p, r_raw.u).support_amplitudes(), steady(p, r_sc.u).support_amplitudes()
        s_seed = steady(p, SEED_U[dev]).support_amplitudes()
        src = "§9.4.2.1, Fig. 9.7" if dev == "stiffness" else "§9.4.2.2"
        rep.add(f"{dev}: unscaled T-matrix input (u_2c, u_2s)", src,
                fmt(SEED_U[dev]), fmt(r_raw.u),
                f"|u| {np.linalg.norm(SEED_U[dev]):.3f} vs {np.linalg.norm(r_raw.u):.3f}; angle "
                f"{ang(SEED_U[dev]):.2f}° vs {ang(r_raw.u):.2f}° (see T-matrix note)")
        if dev == "stiffness":
            rep.add("stiffness: unscaled |Fs(Ω)|, |Fs(3Ω)|", "Fig. 9.7", "9 %, 26 %",
                    f"{pct(s_raw[1])}, {pct(s_raw[3])}",
                    f"the seed's own input on our model: {pct(s_seed[1])}, {pct(s_seed[3])}")
            rep.add("stiffness: scaled input (u_2c, u_2s)", "§9.4.2.1, Fig. 9.8", fmt(SEED_U_SCALED),
                    fmt(r_sc.u), f"|u| = {np.linalg.norm(r_sc.u):.4f}")
            rep.add("stiffness: scaled |Fs(Ω)|, |Fs(3Ω)|", "Fig. 9.8", "28 %, 10 %",
                    f"{pct(s_sc[1])}, {pct(s_sc[3])}",
                    f"seed's scaled input on our model: "
                    f"{pct(steady(p, SEED_U_SCALED).support_amplitudes()[1])}, "
                    f"{pct(steady(p, SEED_U_SCALED).support_amplitudes()[3])}; "
                    f"reduction vs passive {100 * (1 - s_sc[1] / passive):.1f} % (seed 32 %)")
            for u, name, title in ((r_raw.u, "fig9_7.png", "Fig. 9.7  optimal stiffness input, no limit"),
                                   (r_sc.u, "fig9_8.png", "Fig. 9.8  optimal stiffness input, scaled down")):
                fig, ax = plt.subplots(figsize=(6, 4))
                spectrum_bars(ax, steady(p, u), f"{title}\nu = {fmt(u)}")
                save(fig, out, name)
        else:
            rep.add("damper: scaled |Fs(Ω)| and reduction vs passive", "§9.4.2.2, Fig. 9.10",
                    "≈ 29 % reduction", f"{pct(s_sc[1])} of Fo, {100 * (1 - s_sc[1] / passive):.1f} % "
                    "reduction", f"3Ω: {pct(s_sc[3])}; unscaled: {pct(s_raw[1])}, {pct(s_raw[3])}; "
                    f"seed's unscaled input on our model: {pct(s_seed[1])}, {pct(s_seed[3])}")
        rep.add(f"{dev}: T-matrix cost", "—", "—", f"{r_sc.n_evaluations} steady-state solves, "
                f"{1e3 * r_sc.wall_time:.0f} ms", "3 for identification, 1 verification")
    return res


def amplitude_vs_input(out, rep, res):
    """Figs. 9.9 / 9.10: |Fs(Ω)|, |Fs(3Ω)| against |u| by scaling down and by increasing W2."""
    for p, name, fig_no in ((STIFF, "fig9_9.png", "9.9"), (DAMP, "fig9_10.png", "9.10")):
        r_raw = res[p.device][0]
        T, z0, u_opt = r_raw.T, r_raw.z0, r_raw.u
        umax = np.linalg.norm(u_opt)
        s = np.linspace(0, umax, 29)
        a_sc = np.array([[steady(p, u_opt * k / umax).support_amplitudes()[n] for n in (1, 3)] for k in s])
        # W2 = w I: |u(w)| = umax / (1 + w / σ²) for the conformal T; pick w to span the same range
        sig2 = np.linalg.svd(T, compute_uv=False).mean() ** 2
        w = sig2 * (umax / np.linspace(umax / 28, umax, 15)[::-1] - 1.0)
        uw = [optimal_input(T, z0, 1.0, wi) for wi in w]
        nw = np.array([np.linalg.norm(u) for u in uw])
        a_w = np.array([[steady(p, u).support_amplitudes()[n] for n in (1, 3)] for u in uw])
        a_sc_at_w = np.array([[steady(p, u_opt * k / umax).support_amplitudes()[n] for n in (1, 3)]
                              for k in nw])
        diff = float(np.abs(a_w - a_sc_at_w).max())
        fig, ax = plt.subplots(figsize=(7, 4.5))
        ax.plot(s, a_sc[:, 0], "C0-", label="Fs at Ω, scaling down (Eq. 9.10)")
        ax.plot(s, a_sc[:, 1], "C1-", label="Fs at 3Ω, scaling down")
        ax.plot(nw, a_w[:, 0], "C0o", mfc="none", label="Fs at Ω, increasing W2")
        ax.plot(nw, a_w[:, 1], "C1s", mfc="none", label="Fs at 3Ω, increasing W2")
        ax.axvspan(1.0, umax, color="0.9", zorder=0)
        ax.text(1.05, 0.43, "“active” (|u| > 1)")
        ratio, sym = (p.K1_ratio, "K") if p.device == "stiffness" else (p.C1_ratio, "C")
        ax.axvline(1 / ratio, color="0.5", ls=":")
        ax.text(1 / ratio + 0.03, 0.02, f"{sym} < 0 beyond |u| = 1/{ratio:g}", fontsize=8)
        ax.set_xlabel("input amplitude |u_2Ω| = √(u_2c² + u_2s²) [-]")
        ax.set_ylabel("|Fs| / Fo [-]")
        ax.set_ylim(0, 0.47)
        ax.set_title(f"Fig. {fig_no}  support force vs {p.device} modulation amplitude")
        ax.legend(fontsize=8)
        save(fig, out, name)
        rep.add(f"{p.device}: scaling down vs increasing W2", f"Fig. {fig_no}",
                "identical curves" if p.device == "stiffness" else "—",
                f"max |difference| {diff:.1e} Fo", "T is a rotation-scaling (conformal), so T̄(W2) z0 "
                "stays parallel to T̄ z0 and both methods give the same inputs")
        if p.device == "stiffness":
            i1 = np.argmin(abs(s - 1.0))
            rep.add("stiffness: reduction vs |u| in the semi-active range", "Fig. 9.9",
                    "linear, up to 32 %", f"{100 * (1 - a_sc[i1, 0] / a_sc[0, 0]):.1f} % at |u| = "
                    f"{s[i1]:.2f}", "near-linear decrease of Fs(Ω), increase of Fs(3Ω)")


def closed_loop_cases(out, rep):
    ident = offline_tmatrix(STIFF)
    seedT = conformal_T(ident.z0, SEED_U["stiffness"])
    ident_seed = Identification(T=seedT, z0=ident.z0, u0=np.zeros(2), delta=np.zeros(2),
                                n_evaluations=0, wall_time=0.0)
    rot = np.degrees(np.angle(complex(seedT[0, 0], -seedT[1, 0]) / complex(ident.T[0, 0], -ident.T[1, 0])))
    gain = np.linalg.norm(seedT[:, 0]) / np.linalg.norm(ident.T[:, 0])
    dist = []
    for deg, fig_no in ((45, "9.12"), (90, "9.13")):
        ph = np.radians(deg)
        cl, ol = closed_loop(STIFF, ph, ident=ident), open_loop(STIFF, ph, ident=ident)
        cs = closed_loop(STIFF, ph, ident=ident_seed)
        dist.append(float(np.linalg.norm(cs.u_final - SEED_CLOSED[deg])))
        if deg == 45:
            fig, ax = plt.subplots(figsize=(9, 4))
            ax.plot(cl.t, cl.F, lw=0.8, label="F")
            ax.plot(cl.t, cl.Fs, lw=0.8, label="Fs")
            ax.axvline(cl.t_change, color="k", ls=":")
            ax.set_xlabel("time t [s]")
            ax.set_ylabel("force / Fo [-]")
            ax.set_title("Fig. 9.11  closed loop, stiffness device, phase change φ = 45° at t = 10π s")
            ax.legend()
            save(fig, out, "fig9_11.png")
        fig, ax = plt.subplots(figsize=(8, 4))
        for r, lab in ((ol, "open loop"), (cl, "closed loop")):
            ax.plot(*r.cycle_amplitudes(), "o-", ms=3, label=lab)
        ax.axhline(passive_transmissibility(STIFF), color="0.5", ls="--", label="passive")
        ax.axvline(cl.t_change, color="k", ls=":")
        ax.set_xlabel("time t [s] (end of each disturbance cycle)")
        ax.set_ylabel("|Fs(Ω)| / Fo [-]")
        ax.set_ylim(0, 0.65)
        ax.set_title(f"Fig. {fig_no}  stiffness device, phase change φ = {deg}° at t = 10π s")
        ax.legend()
        save(fig, out, f"fig{fig_no.replace('.', '_')}.png")
        rep.add(f"closed-loop input after φ = {deg}°", "§9.4.3.1", fmt(SEED_CLOSED[deg]),
                fmt(cl.u_final), f"|Fs(Ω)| {pct(cl.steady_amplitude)} (open loop "
                f"{pct(ol.steady_amplitude)}); with the seed-consistent T: {fmt(cs.u_final)}"
                + ("" if cl.settled and cs.settled else " — NOT SETTLED"))
    rep.notes.append(
        f"- **Seed-consistent T.** The exact Jacobian T at u = 0 is a rotation-scaling matrix. The "
        f"rotation-scaling T that reproduces the seed's unscaled input is rotated {rot:.2f}° from it and "
        f"{100 * (gain - 1):.1f} % larger. With that T our closed loop reproduces the seed's "
        f"post-change inputs to {max(dist):.4f} (table), against "
        f"{max(np.linalg.norm(closed_loop(STIFF, np.radians(d), ident=ident).u_final - SEED_CLOSED[d]) for d in (45, 90)):.3f} "
        f"with the exact T. So the seed's closed-loop numbers follow from its "
        f"off-line T, which is {rot:.1f}° off the exact Jacobian.")


def sweeps(out, rep, step, passive):
    phases = np.arange(-90, 90 + 1e-9, step)
    ident = {p.device: offline_tmatrix(p) for p in (STIFF, DAMP)}
    rows = []
    path = out / "sweep.csv"
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["phase_deg", "device", "open_loop", "closed_loop", "adaptive", "open_loop_exact",
                    "settled"])
        for k, deg in enumerate(phases):
            ph = np.radians(deg)
            t0 = time.perf_counter()
            for p in (STIFF, DAMP):
                ol = open_loop(p, ph, ident=ident[p.device])
                cl = closed_loop(p, ph, ident=ident[p.device])
                ad = adaptive_loop(p, ph) if p.device == "stiffness" else None
                exact = np.hypot(*steady_state_plant(p, ph)(ol.u_final)) / p.F0
                ok = ol.settled and cl.settled and (ad is None or ad.settled)
                row = [deg, p.device, ol.steady_amplitude, cl.steady_amplitude,
                       np.nan if ad is None else ad.steady_amplitude, exact, ok]
                rows.append(row)
                w.writerow(row)
            f.flush()
            s, d = rows[-2], rows[-1]
            print(f"  [{k + 1:2d}/{len(phases)}] φ = {deg:+5.0f}°  stiffness: open {s[2]:.3f} closed "
                  f"{s[3]:.3f} adaptive {s[4]:.3f} | damper: open {d[2]:.3f} closed {d[3]:.3f}  "
                  f"({time.perf_counter() - t0:.1f} s){'' if s[6] and d[6] else '  NOT SETTLED'}",
                  flush=True)
    R = {dev: np.array([r[:1] + r[2:6] for r in rows if r[1] == dev], float) for dev in ("stiffness", "damper")}
    unsettled = [(r[0], r[1]) for r in rows if not r[6]]
    for dev, fig_no, with_ad in (("stiffness", "9.14", False), ("damper", "9.15", False),
                                 ("stiffness", "9.18", True)):
        A = R[dev]
        fig, ax = plt.subplots(figsize=(7, 4.5))
        ax.plot(A[:, 0], A[:, 1], "s-", label="open loop")
        ax.plot(A[:, 0], A[:, 2], "o-", label="closed loop")
        if with_ad:
            ax.plot(A[:, 0], A[:, 3], "^-", label="closed-loop adaptive")
        ax.axhline(passive, color="0.5", ls="--", label="passive (no control)")
        ax.set_xlabel("disturbance phase change φ [deg]")
        ax.set_ylabel("steady-state |Fs(Ω)| / Fo [-]")
        ax.set_xticks(np.arange(-90, 91, 30))
        ax.set_ylim(0, 0.7)
        ax.set_title(f"Fig. {fig_no}  {dev} device, steady state after the phase change")
        ax.legend()
        save(fig, out, f"fig{fig_no.replace('.', '_')}.png")
    err = max(float(np.abs(R[d][:, 1] - R[d][:, 4]).max()) for d in R)
    for dev, fig_no in (("stiffness", "9.14"), ("damper", "9.15")):
        p = STIFF if dev == "stiffness" else DAMP
        u = scale_to_limit(optimal_input(ident[dev].T, ident[dev].z0), single_harmonic_peak, 1.0)
        g = lambda d: np.hypot(*steady_state_plant(p, np.radians(d))(u)) - passive
        lo, hi = brentq(g, -90, 0, xtol=1e-6), brentq(g, 0, 90, xtol=1e-6)
        A = R[dev]
        rep.add(f"{dev}: open loop worse than passive beyond", f"Fig. {fig_no}", "±40°",
                f"{lo:+.1f}° / {hi:+.1f}°", "crossing of the exact steady state, brentq")
        rep.add(f"{dev}: closed loop at φ = ±90° (worst)", f"Fig. {fig_no}", "mild degradation",
                f"{pct(A[0, 2])} / {pct(A[-1, 2])}", f"before the change {pct(A[np.argmin(abs(A[:, 0])), 2])}")
    A = R["stiffness"]
    pre = A[np.argmin(abs(A[:, 0])), 3]
    rep.add("adaptive: worst steady state over φ = −90…90°", "Fig. 9.18", "fully retains effectiveness",
            f"{pct(np.nanmax(A[:, 3]))} (φ = 0: {pct(pre)})", f"{len(A)} phases, step {step}°")
    rep.add("time-domain open loop vs exact steady state", "check", "—", f"max |diff| {err:.1e} Fo",
            "after 30 cycles, same u")
    if unsettled:
        rep.notes.append(f"- NOT SETTLED at the end of the run: {unsettled}")


def adaptive_cases(out, rep):
    for deg, fig_no in ((45, "9.16"), (90, "9.17")):
        ad = adaptive_loop(STIFF, np.radians(deg))
        tc, a = ad.cycle_amplitudes()
        fig, ax = plt.subplots(figsize=(8, 4))
        ax.plot(tc, a, "o-", ms=3, label="closed-loop adaptive")
        ax.axhline(passive_transmissibility(STIFF), color="0.5", ls="--", label="passive")
        ax.axvline(24 * np.pi, color="C2", ls=":", label="batch LS done, controller on (24π s)")
        ax.axvline(ad.t_change, color="k", ls=":", label="phase change (32π s)")
        ax.set_xlabel("time t [s] (end of each disturbance cycle)")
        ax.set_ylabel("|Fs(Ω)| / Fo [-]")
        ax.set_ylim(0, 0.65)
        ax.set_title(f"Fig. {fig_no}  adaptive controller, stiffness device, φ = {deg}°")
        ax.legend(fontsize=8)
        save(fig, out, f"fig{fig_no.replace('.', '_')}.png")
        before = a[int(round(ad.t_change / STIFF.period)) - 1]
        rep.add(f"adaptive: |Fs(Ω)| before / after φ = {deg}°", f"Fig. {fig_no}",
                "back to the pre-change level", f"{pct(before)} / {pct(ad.steady_amplitude)}",
                f"u = {fmt(ad.u_final)}; min λ = {np.nanmin(ad.forgetting):.2f}"
                + ("" if ad.settled else " — NOT SETTLED"))


def tmatrix_study(rep):
    """Why the seed's T differs from the exact Jacobian: δ, and transient-polluted measurements."""
    lines = ["- **Where the seed's T-matrix input comes from.** The exact Jacobian at u = 0 gives "
             "|u| = 2|Ko+iΩCo||Ko−mΩ²+iΩCo|/(K1 mΩ²) = 2.840 (stiffness). Identification on the "
             "exact steady state (u_2c, u_2s; |u|; angle):"]
    for p in (STIFF, DAMP):
        plant = steady_state_plant(p)
        parts = []
        for d in (1e-4, 0.5, 1.0, -0.5, -1.0):
            r = identify_by_perturbation(plant, np.zeros(2), d)
            u = optimal_input(r.T, r.z0)
            parts.append(f"δ = {d:g}: {fmt(u)}, {np.linalg.norm(u):.3f}, {ang(u):.1f}°")
        su = SEED_U[p.device]
        lines.append(f"  - {p.device}: " + "; ".join(parts) + f". Seed: {fmt(su)}, "
                     f"{np.linalg.norm(su):.3f}, {ang(su):.1f}°.")
    lines.append("  - No δ reproduces the seed: δ > 0 turns the input away from the seed's angle, "
                 "δ < 0 turns it towards it, but by < 1° at δ = −1. For a square T, u = −T⁻¹z0 does "
                 "not change under any invertible linear measurement map, so a phase lag or gain in the "
                 "T/F unit cannot explain it either.")
    # transient-polluted time-domain identification from rest (the seed's 6-cycle steps)
    M, d, best = 64, 1e-3, {}
    for p in (STIFF, DAMP):
        H = [simulate(p, 12 * p.period, harmonic_input(u[0], u[1], p.omega), n_out_per_period=M,
                      rtol=1e-10, atol=1e-12)[5] for u in ([0, 0], [d, 0], [0, d])]
        res = []
        for N in range(2, 13):
            for k in range(1, N + 1):
                z = [harmonics_from_samples(F[(N - k) * M:N * M].reshape(k, M).mean(0), [1]) for F in H]
                T = np.column_stack([(z[1] - z[0]) / d, (z[2] - z[0]) / d])
                u = np.linalg.solve(T, -z[0])
                res.append((float(np.linalg.norm(u - SEED_U[p.device])), N, k, u))
        res.sort(key=lambda r: r[0])
        last6 = next(r for r in res if r[1] == 6 and r[2] == 1)
        best[p.device] = res[0]
        lines.append(f"  - {p.device}, time-domain identification from rest (δ = {d:g}, z by DFT over "
                     f"cycles N−k+1…N): last cycle of a 6-cycle step gives {fmt(last6[3])} (distance "
                     f"{last6[0]:.3f} from the seed). The closest window, N = {res[0][1]}, k = {res[0][2]}, "
                     f"gives {fmt(res[0][3])} (distance {res[0][0]:.3f}). The exact Jacobian is "
                     f"{np.linalg.norm(optimal_input(offline_tmatrix(p).T, offline_tmatrix(p).z0) - SEED_U[p.device]):.3f} away.")
    same = best["stiffness"][1:3] == best["damper"][1:3]
    wins = ", ".join(f"{dev}: cycles {b[1] - b[2] + 1}–{b[1]}" for dev, b in best.items())
    lines.append("  - Conclusion: transient-polluted time-domain measurements move the identified input by "
                 f"the right amount. An average over the cycles after the first ({wins}) lands within "
                 f"{max(b[0] for b in best.values()):.3f} of the seed's numbers for both devices, "
                 + ("with the same window for both." if same else "but not with the same window for "
                    "both devices, so the seed's exact procedure cannot be pinned down."))
    u = SEED_U["stiffness"]
    Fs = simulate(STIFF, 12 * STIFF.period, harmonic_input(u[0], u[1], STIFF.omega), n_out_per_period=M,
                  rtol=1e-10, atol=1e-12)[5]
    amp = {N: [np.hypot(*harmonics_from_samples(Fs[(N - 1) * M:N * M], [n])) for n in (1, 3)]
           for N in range(5, 11)}
    ss = steady(STIFF, u).support_amplitudes()
    lines.append("  - The seed's 9 %/26 % (Fig. 9.7) lie below what its own input gives on the exact plant "
                 f"({pct(ss[1])}/{pct(ss[3])}). The last-cycle DFT N cycles after start-up with that input: "
                 + ", ".join(f"N = {N}: {pct(a[0])}/{pct(a[1])}" for N, a in amp.items())
                 + f". Within 1 point of the seed's values at N = "
                 + (", ".join(str(N) for N, a in amp.items() if abs(a[0] - 0.09) < 0.01 and abs(a[1] - 0.26) < 0.01) or "none")
                 + ": a not-yet-steady measurement can give them, but need not.")
    rep.notes.extend(lines)


def ocp_cases(out, rep):
    """The periodic OCP of problems/ch9_isolator.toml beside the scaled T-matrix (same |u| ≤ 1)."""
    from periodic_ocp.config import load_problem
    from periodic_ocp.studies.isolator import run as run_study

    problem = Path(__file__).resolve().parent.parent / "problems" / "ch9_isolator.toml"
    summary = run_study(load_problem(problem), out / "ocp", lambda msg: print("      " + msg, flush=True))
    cases = summary["cases"]
    for name, c in cases.items():
        if not c["method"].startswith("ocp"):
            continue
        ref = cases.get(f"{c['device']}_tmatrix_scaled")
        lim = "no limit" if c["limit"] is None else f"|u| ≤ {c['limit']:g}"
        kind = "2Ω harmonics" if c["method"] == "ocp_harmonic" else (
            "free-form, zero mean" if "zero_mean" in name else "free-form")
        seed = (f"scaled T-matrix: Ω {pct(ref['support_amplitude']['1'])}, RMS {ref['support_rms']:.4f} Fo"
                if ref and c["limit"] is not None else "—")
        note = ""
        if name in summary["comparison"]:
            cmp_ = summary["comparison"][name]
            note = (f"{cmp_['first_harmonic_reduction_percent']:.1f} % lower |Fs(Ω)|, "
                    f"{cmp_['rms_reduction_percent']:.1f} % lower RMS than the scaled T-matrix; "
                    f"verified by re-simulation to {100 * c['verification']['rel_diff_harmonics']:.2g} %")
        rep.add(f"OCP {c['device']}, {kind}, objective {c['objective']}, {lim}", "ours (no seed figure)",
                seed, f"Ω {pct(c['support_amplitude']['1'])}, 3Ω {pct(c['support_amplitude']['3'])}, "
                f"RMS {c['support_rms']:.4f} Fo", note)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=Path("results/ch9"), help="output directory")
    ap.add_argument("--step", type=float, default=10.0, help="phase-sweep step [deg] (default 10)")
    a = ap.parse_args(argv)
    if not (0 < a.step <= 90) or (180 / a.step) % 1:
        ap.error("--step must divide 180 and lie in (0, 90]")
    a.out.mkdir(parents=True, exist_ok=True)
    rep = Report(a.out)
    t0 = time.perf_counter()
    sections = ["baseline (Fig. 9.6)", "open-loop inputs (Figs. 9.7, 9.8)", "amplitude vs input (Figs. 9.9, 9.10)",
                "closed loop φ = 45°, 90° (Figs. 9.11–9.13)", "adaptive φ = 45°, 90° (Figs. 9.16, 9.17)",
                f"phase sweeps, step {a.step:g}° (Figs. 9.14, 9.15, 9.18)", "T-matrix identification study",
                "periodic optimal control (problems/ch9_isolator.toml)"]
    try:
        state = {}
        for i, name in enumerate(sections):
            ts = time.perf_counter()
            print(f"[{i + 1}/{len(sections)}] {name}", flush=True)
            if i == 0:
                state["passive"] = baseline(a.out, rep)
            elif i == 1:
                state["res"] = open_loop_inputs(a.out, rep, state["passive"])
            elif i == 2:
                amplitude_vs_input(a.out, rep, state["res"])
            elif i == 3:
                closed_loop_cases(a.out, rep)
            elif i == 4:
                adaptive_cases(a.out, rep)
            elif i == 5:
                sweeps(a.out, rep, a.step, state["passive"])
            elif i == 6:
                tmatrix_study(rep)
            else:
                ocp_cases(a.out, rep)
            rep.write(f"partial, {i + 1} of {len(sections)} sections done")
            print(f"      done in {time.perf_counter() - ts:.1f} s", flush=True)
    except KeyboardInterrupt as exc:
        rep.write("INTERRUPTED — finished sections only")
        print(f"\ninterrupted; finished results are in {a.out}/", file=sys.stderr)
        return exit_status(exc)
    rep.write(f"complete ({time.perf_counter() - t0:.0f} s)")
    print(f"wrote {a.out}/controllers.md, controllers.csv, sweep.csv and figures "
          f"({time.perf_counter() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(run_main(main))
