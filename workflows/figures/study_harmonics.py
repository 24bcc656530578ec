"""Figure: non-axisymmetric stability of the domes along their axisymmetric paths — the lowest
eigenvalue of each Fourier harmonic n (ω_n² of the dry dome, over its unloaded value) against
the path's arc length, sampled at the path's steps and its limit point, each harmonic up to its
first zero (solved for: the dots), and where each harmonic first bifurcates on the P–ΔV path.

Reads results/studies/harmonic_stability/{modes.csv, crossings.csv, summary.json}; writes
results/studies/harmonic_stability.png.
"""

from __future__ import annotations

import numpy as np

from parameters.published import THESIS_P_CR_KPA
from workflows.figures.style import figure_cli, plt, save
from workflows.run.output import RESULTS, read_csv, read_json

SRC = RESULTS / "studies" / "harmonic_stability"


def _path(rows: list[dict], specimen: str, model: str) -> list[dict]:
    """The model's sampled states (every analysed state once, whichever harmonics it has), by arc length."""
    by_s = {r["s"]: r for r in rows if r["specimen"] == specimen and r["model"] == model}
    return [by_s[s] for s in sorted(by_s)]


def main() -> None:
    all_rows = read_csv(SRC / "modes.csv")
    rows = [r for r in all_rows if r["model"] == "default"]
    cross = read_csv(SRC / "crossings.csv")
    info = {(s["specimen"], s["model"]): s for s in read_json(SRC / "summary.json")["specimens"]}
    specimens = list(dict.fromkeys(r["specimen"] for r in rows))
    harmonics = sorted({int(r["n"]) for r in rows})
    cmap = plt.get_cmap("viridis")
    fig, axes = plt.subplots(1, len(specimens) + 1, figsize=(4.2 * (len(specimens) + 1), 4.6))
    for ax, sp in zip(axes, specimens):
        s_cr = info[(sp, "default")]["s_cr"]
        for n in harmonics:
            color = "k" if n == 0 else cmap(n / max(harmonics))
            series = sorted((r for r in rows if r["specimen"] == sp and int(r["n"]) == n
                             and r["lambda_ratio"] not in (None, "")), key=lambda r: r["s"])   # "": inertia only
            ax.plot([r["s"] / s_cr for r in series], [r["lambda_ratio"] for r in series],
                    color=color, lw=1.8 if n == 0 else 1.1, ls="--" if n == 0 else "-", label=f"n = {n}")
            for c in cross:
                if c["specimen"] == sp and c["model"] == "default" and int(c["n"]) == n and c["bifurcates"] is True:
                    ax.plot(c["s"] / s_cr, 0.0, "o", color=color, ms=4, zorder=3)
        ax.axhline(0.0, color="0.5", lw=0.6)
        ax.axvline(1.0, color="r", ls=":", lw=1)
        ax.set_ylim(-0.3, 1.6)
        ax.set_xlabel("path arc length / arc length at P$_{cr}$")
        ax.set_title(f"{sp.replace('B', 'B = ')}: P$_{{cr}}$ = {info[(sp, 'default')]['p_cr_kPa']:.2f} kPa (red)",
                     fontsize=9)
    axes[0].set_ylabel("λ$_n$ / λ$_n$(0)  (ω$_n^2$ of the dry dome)")
    axes[0].plot([], [], "ko", ms=4, label="first zero (solved for)")
    axes[1].legend(*axes[0].get_legend_handles_labels(), ncol=5, loc="upper center", bbox_to_anchor=(0.5, -0.16))
    # the P–ΔV paths with the first bifurcation of every harmonic n ≥ 1
    ax = axes[-1]
    for i, sp in enumerate(specimens):
        path = _path(rows, sp, "default")
        line, = ax.plot([r["dV_ml"] for r in path], [r["p_kPa"] for r in path], label=sp, color=f"C{i}")
        ax.axhline(THESIS_P_CR_KPA[sp], color=line.get_color(), ls=":", lw=0.8)
        # the thesis' ring variants, traced to just past their own pressure maximum
        for model in sorted({r["model"] for r in all_rows if r["specimen"] == sp} - {"default", "refined"}):
            vpath = _path(all_rows, sp, model)
            ax.plot([r["dV_ml"] for r in vpath], [r["p_kPa"] for r in vpath], "--", color=line.get_color(), lw=1,
                    label=f"{sp}, {model.replace('_', ' ')} (to past its P$_{{cr}}$)")
        for c in cross:
            if c["specimen"] == sp and c["bifurcates"] is True and int(c["n"]) > 0:
                marker = {"default": "o", "refined": "x"}.get(c["model"], "+")
                ax.plot(c["dV_ml"], c["p_kPa"], marker, color=line.get_color(), ms=6)
                firsts = [d for d in cross if d["specimen"] == sp and d["model"] == c["model"]
                          and d["bifurcates"] is True and int(d["n"]) > 0]
                if c["model"] == "default" or c is min(firsts, key=lambda d: d["dV_ml"]):
                    ax.annotate(f"n={c['n']}", (c["dV_ml"], c["p_kPa"]), fontsize=8, xytext=(3, -8),
                                textcoords="offset points")
    ax.plot([], [], "ko", ms=4, label="first bifurcation of harmonic n")
    ax.plot([], [], "kx", ms=4, label="same, mesh 2× finer")
    ax.plot([], [], "k+", ms=5, label="same, ring variant")
    ax.plot([], [], "k:", lw=0.8, label="thesis FE P$_{cr}$ (Table 6.2)")
    ax.set_xlabel("ΔV (ml)")
    ax.set_ylabel("p (kPa)")
    ax.set_xlim(left=0)
    ax.set_ylim(0, np.nanmax([r["p_kPa"] for r in rows]) * 1.05)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2)   # below: the paths fill the panel
    ax.set_title("axisymmetric paths, where symmetry breaks", fontsize=9)
    save(fig, RESULTS / "studies" / "harmonic_stability.png", [SRC / "modes.csv", SRC / "crossings.csv"])


if __name__ == "__main__":
    figure_cli(main, __doc__)
