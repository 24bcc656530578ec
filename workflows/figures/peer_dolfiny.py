"""Figure: the peer comparison with dolfiny 0.9.0 on the same meshes and forms — P–ΔV paths of
both (ours adaptive, dolfiny's Crisfield at a fixed step), wall times of every run, and the
unfolding traces of both generalized-α integrators with their difference.

Reads results/benchmarks/peer_dolfiny.json and peer_dolfiny/{paths,unfolding}.csv; writes
results/benchmarks/peer_dolfiny.png.
"""

from __future__ import annotations

import numpy as np

from workflows.figures.style import plt, save
from workflows.output import RESULTS, read_csv, read_json

COLORS = {"B18": "C2", "B22": "C0", "B26": "C1"}


def _curve(rows, solver, specimen, h=""):
    sel = [r for r in rows if r["solver"] == solver and r["specimen"] == specimen and r["h"] == h]
    return np.array([r["dV_ml"] for r in sel]), np.array([r["p_kPa"] for r in sel])


def paths_panel(ax, data, rows):
    for spec, d in data["dome"].items():
        c = COLORS.get(spec, "k")
        h = d["headline"]["h"]
        v, p = _curve(rows, "ours", spec)
        ax.plot(v, p, "-", color=c, lw=1.3, marker=".", ms=3, label=f"{spec} ours ({d['ours']['steps']} steps)")
        v, p = _curve(rows, "dolfiny", spec, h)
        ax.plot(v, p, "s", color=c, mfc="none", ms=3.5, mew=0.7,
                label=f"{spec} dolfiny Crisfield h = {h:g} ({d['headline']['dolfiny_steps']} steps)")
        ours = d["ours"]
        ax.plot(ours["dV_cr_ml"], ours["p_cr_kPa"], "*", color="k", ms=8)
        for r in d["dolfiny"]:
            if r["failure"] and r["inner"] == "displacement":
                v, p = _curve(rows, "dolfiny", spec, r["h"])
                ax.plot(v[-1], p[-1], "x", color="red", ms=8, mew=1.5)
                ax.annotate(f"h = {r['h']:g} fails\n(step {r['failure']['step']})", (v[-1], p[-1]),
                            textcoords="offset points", xytext=(-62, -14), fontsize=7, color="red")
    ax.set_xlabel("ΔV (ml)")
    ax.set_ylabel("cavity pressure p (kPa)")
    ax.set_title("P–ΔV on the same mesh and forms (★ our P_cr)", fontsize=9)
    ax.legend(fontsize=6.5, loc="lower right")


def dome_bars(ax, data):
    labels, walls, colors, texts, hatches = [], [], [], [], []
    for spec, d in data["dome"].items():
        labels.append(f"{spec}\nours")
        walls.append(d["ours"]["wall_s"])
        colors.append(COLORS.get(spec, "k"))
        texts.append(f"{d['ours']['steps']} st\n{d['ours']['newton_its_total']} its")
        hatches.append("")
        runs = sorted(d["dolfiny"], key=lambda r: (r["inner"] != "displacement", r["h"]))
        for r in runs:
            tag = f"h={r['h']:g}" if r["inner"] == "displacement" else f"h={r['h']:g}\nψ=1, all dofs"
            labels.append(f"{spec}\n{tag}")
            walls.append(r["wall_s"])
            colors.append("0.55")
            if r["failure"]:
                texts.append(f"fails at\nstep {r['failure']['step']}")
                hatches.append("///")
            else:
                texts.append(f"{r['steps']} st\n{r['newton_its_total']} its")
                hatches.append("")
    x = np.arange(len(walls))
    bars = ax.bar(x, walls, color=colors)
    for b, hatch in zip(bars, hatches):
        if hatch:
            b.set_hatch(hatch)
            b.set_facecolor("white")
            b.set_edgecolor("red")
    for i, (w, t) in enumerate(zip(walls, texts)):
        ax.text(i, w, t, ha="center", va="bottom", fontsize=5.5)
    ax.set_xticks(x, labels, fontsize=5.5)
    ax.set_ylabel("wall time, warm, 1 core (s)")
    ax.set_ylim(0, 1.25 * max(walls))
    ax.set_title("domes to 25 % below the base: ours (colour) vs dolfiny Crisfield at fixed h (grey)", fontsize=9)


def unfolding_bars(ax, u):
    runs = [("ours\nfrozen tangent", u["ours"], "C0"), ("ours\nfull Newton", u["ours_full_newton"], "C0"),
            ("dolfiny\nfull Newton", u["dolfiny"], "0.55"), ("dolfiny\nlagged Jacobian", u["dolfiny_lagged_jacobian"], "0.55")]
    x = np.arange(len(runs))
    walls = [r["wall_s"] for _, r, _ in runs]
    ax.bar(x, walls, color=[c for *_, c in runs])
    for i, (_, r, _) in enumerate(runs):
        ax.text(i, r["wall_s"], f"{r['wall_s']:.1f} s\n{r['steps']} steps", ha="center", va="bottom", fontsize=7)
    ax.set_xticks(x, [lab for lab, *_ in runs], fontsize=7)
    ax.set_ylim(0, 1.2 * max(walls))
    ax.set_ylabel("wall time, warm, 1 core (s)")
    ax.set_title(f"unfolding: forward + collapse to {u['ours']['t_simulated']:.2f} γ (Δt = {u['dt']:g}, "
                 f"ρ∞ = {u['rho_inf']:g})", fontsize=9)


def _series(rows, solver, key):
    sel = [r for r in rows if r["solver"] == solver]
    return np.array([r["t"] for r in sel]), np.array([r[key] for r in sel])


def trace_panels(ax, bx, cx, u, rows):
    for key, color, name in (("rim_u_theta", "C0", "rim u_Θ (mean)"), ("rim_u_R_inner", "C3", "u_R at (R_I, Θ_op)")):
        t, y = _series(rows, "ours", key)
        t2, y2 = _series(rows, "dolfiny", key)
        for axis in (ax, bx):
            axis.plot(t, y / abs(y[0]), "-", color=color, lw=1.0, label=f"{name}, ours")
            axis.plot(t2, y2 / abs(y[0]), "--", color="k", lw=0.7, label=f"{name}, dolfiny" if axis is ax else None)
        n = min(len(y), len(y2))
        cx.semilogy(t[1:n], np.abs(y2[1:n] - y[1:n]) / np.max(np.abs(y)) + 1e-16, color=color, lw=0.8, label=name)
    o, d = u["ours"], u["dolfiny"]
    ax.axvline(o["t_star_radial"], color="C3", ls=":", lw=0.8)
    ax.set_xlabel("t (γ)")
    ax.set_ylabel("displacement / its value at release")
    ax.set_title(f"collapse traces: t*_radial ours {o['t_star_radial']:.4f}, dolfiny {d['t_star_radial']:.4f} γ",
                 fontsize=9)
    ax.legend(fontsize=6.5)
    bx.set_xlim(0, 0.4)
    bx.axhline(0.5, color="0.6", lw=0.6)
    bx.set_xlabel("t (γ)")
    bx.set_title(f"the first 0.4 γ: rim half time ours {o['relaxation_half_time']:.6f}, dolfiny "
                 f"{d['relaxation_half_time']:.6f} γ", fontsize=9)
    cx.set_xlabel("t (γ)")
    cx.set_ylabel("|dolfiny − ours| / max |ours|")
    a = u["agreement_dolfiny_vs_ours"]
    cx.set_title(f"difference of the two integrators (max {a['max_diff_rim_u_theta_rel']:.1e} rim u_Θ, "
                 f"{a['max_diff_rim_u_R_inner_rel']:.1e} u_R)", fontsize=9)
    cx.legend(fontsize=7)


def main() -> None:
    d = RESULTS / "benchmarks"
    data = read_json(d / "peer_dolfiny.json")
    sources = [d / "peer_dolfiny.json", d / "peer_dolfiny" / "paths.csv"]
    rows = read_csv(d / "peer_dolfiny" / "paths.csv")
    for r in rows:
        r["h"] = "" if r["h"] == "" else float(r["h"])
    u = data.get("unfolding")
    fig, axes = plt.subplots(2, 3, figsize=(15, 8))
    paths_panel(axes[0, 0], data, rows)
    dome_bars(axes[0, 1], data)
    if u:
        unfolding_bars(axes[0, 2], u)
        traces = read_csv(d / "peer_dolfiny" / "unfolding.csv")
        sources.append(d / "peer_dolfiny" / "unfolding.csv")
        trace_panels(axes[1, 0], axes[1, 1], axes[1, 2], u, traces)
    else:
        for ax in (axes[0, 2], *axes[1]):
            ax.set_visible(False)
    v = data["versions"]
    fig.suptitle(f"peer comparison: ours vs dolfiny {v['dolfiny']} (dolfinx {v['dolfinx']}), same scenes, one "
                 f"process, one core", fontsize=10)
    save(fig, d / "peer_dolfiny.png", sources)


if __name__ == "__main__":
    main()
