"""Figure: the unfolding integrators side by side (workflows.benchmarks.peer_benchmark, part b) — wall times
of ours (frozen tangent, full Newton) and dolfiny's ODEInt2 (full Newton, lagged Jacobian) for
the same collapse, the traces of both, and their difference.

Reads results/benchmarks/peers/{summary.json, unfolding.csv}; writes
results/benchmarks/peer_unfolding.png.
"""

from __future__ import annotations

import numpy as np

from workflows.figures.style import figure_cli, plt, save
from workflows.run.output import RESULTS, read_csv, read_json

DIR = RESULTS / "benchmarks" / "peers"


def unfolding_bars(ax, u):
    runs = [("ours\nfrozen tangent", u["ours"], "C0"), ("ours\nfull Newton", u["ours_full_newton"], "C0"),
            ("dolfiny\nfull Newton", u["dolfiny"], "0.55"), ("dolfiny\nlagged Jacobian", u["dolfiny_lagged_jacobian"], "0.55")]
    x = np.arange(len(runs))
    walls = [r["wall_s"] for _, r, _ in runs]
    ax.bar(x, walls, color=[c for *_, c in runs])
    for i, (_, r, _) in enumerate(runs):
        ax.text(i, r["wall_s"], f"{r['wall_s']:.1f} s\n{r['steps']} steps", ha="center", va="bottom", fontsize=8)
    ax.set_xticks(x, [lab for lab, *_ in runs], fontsize=8)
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
    ax.legend(fontsize=8)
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
    cx.legend(fontsize=8)


def main() -> None:
    summary = read_json(DIR / "summary.json")
    u = summary["unfolding"]
    traces = read_csv(DIR / "unfolding.csv")
    fig, axes = plt.subplots(1, 4, figsize=(17, 3.9))
    unfolding_bars(axes[0], u)
    trace_panels(axes[1], axes[2], axes[3], u, traces)
    v = summary["versions"]
    fig.suptitle(f"the unfolding: ours against dolfiny {v['dolfiny']}'s ODEInt2 (dolfinx {v['dolfinx']}), same scene, "
                 f"one process, one core", fontsize=10)
    save(fig, RESULTS / "benchmarks" / "peer_unfolding.png", [DIR / "summary.json", DIR / "unfolding.csv"])


if __name__ == "__main__":
    figure_cli(main, __doc__)
