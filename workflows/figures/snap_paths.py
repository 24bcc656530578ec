"""Figure: P–ΔV paths of the thesis' three specimens to past inversion, critical points marked
(thesis Fig 6.1 / 3.4), and the pole displacement along the same paths.

Reads results/snap_through/{B18,B22,B26}/{path.csv,summary.json}; writes
results/snap_through/pv_paths.png.
"""

from __future__ import annotations

from parameters.published import SPECIMENS, THESIS_P_CR_KPA
from workflows.figures.style import figure_cli, plt, save
from workflows.run.output import RESULTS, read_csv, read_json

COLORS = {"B18": "#9ecae1", "B22": "#3182bd", "B26": "#08306b"}


def load(case: str):
    d = RESULTS / "snap_through" / case
    return read_csv(d / "path.csv"), read_json(d / "summary.json"), d


def main() -> None:
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.6))
    sources = []
    for case in SPECIMENS:
        rows, s, d = load(case)
        sources += [d / "path.csv", d / "summary.json"]
        c = COLORS[case]
        V = [0.0] + [r["dV_ml"] for r in rows]
        P = [0.0] + [r["p_kPa"] for r in rows]
        ax.plot(V, P, "-", color=c, lw=1.6, label=f"{case.replace('B', 'B = ')} mm")
        bx.plot([0.0] + [-r["pole_uz_mm"] for r in rows], P, "-", color=c, lw=1.6)
        cp = s["critical_points"]
        ax.plot(cp["dV_cr_ml"], cp["p_cr_kPa"], "o", color="crimson", ms=5, zorder=5)
        ax.annotate(f"{cp['p_cr_kPa']:.2f}", (cp["dV_cr_ml"], cp["p_cr_kPa"]), textcoords="offset points",
                    xytext=(4, 4), fontsize=8, color="crimson")
        if cp["snap_back"]:
            ax.plot(cp["dV_volume_max_ml"], cp["p_at_volume_max_kPa"], "s", mfc="none", color="darkorange", ms=6)
        ax.axhline(THESIS_P_CR_KPA[case], color=c, ls=":", lw=0.9)
        if s["status"] != "complete":
            ax.plot(V[-1], P[-1], "x", color="k")
    ax.plot([], [], "o", color="crimson", label="P$_{cr}$ (FE)")
    ax.plot([], [], "s", mfc="none", color="darkorange", label="volume maximum (snap-back)")
    ax.plot([], [], ":", color="gray", label="thesis' simulated P$_{cr}$ (Table 6.2)")
    ax.set_xlabel("cavity volume change ΔV (ml)")
    ax.set_ylabel("pressure p (kPa)")
    ax.set_title("arc-length paths (clamped base, neo-Hookean μ = 48 kPa)")
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=6)
    bx.set_xlabel("downward pole displacement −u$_z$ (mm)")
    bx.set_ylabel("pressure p (kPa)")
    bx.set_title("pole displacement; paths end with the pole below the base plane")
    save(fig, RESULTS / "snap_through" / "pv_paths.png", sources)


if __name__ == "__main__":
    figure_cli(main, __doc__)
