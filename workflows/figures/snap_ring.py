"""Figure: the ring-included variants against the clamped base for all three specimens, with
the thesis' simulated P_cr: the boundary condition at the base is what the scene needs most.

Reads results/snap_through/{case}, {case}_ring, {case}_ring_sandwich; writes
results/snap_through/ring_vs_clamped.png.
"""

from __future__ import annotations

from workflows.dome_scene import SPECIMENS, THESIS_P_CR_KPA
from workflows.figures.snap_paths import load
from workflows.figures.style import figure_cli, plt, save
from workflows.output import RESULTS

VARIANTS = [("", "clamped base (default)", "k", "-"), ("_ring", "ring tied under the cap", "C1", "--"),
            ("_ring_sandwich", "ring held above and below", "C2", "-.")]


def main() -> None:
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.9))
    sources = []
    for ax, case in zip(axes, SPECIMENS):
        for suffix, label, col, ls in VARIANTS:
            try:
                rows, s, d = load(case + suffix)
            except FileNotFoundError:
                continue
            sources.append(d / "path.csv")
            cp = s["critical_points"]
            ax.plot([0] + [r["dV_ml"] for r in rows], [0] + [r["p_kPa"] for r in rows], ls, color=col, lw=1.2,
                    label=f"{label}: P$_{{cr}}$ = {cp['p_cr_kPa']:.2f} kPa" if cp["p_cr_kPa"] else label)
            if cp["p_cr_kPa"]:
                ax.plot(cp["dV_cr_ml"], cp["p_cr_kPa"], "o", color=col, ms=4)
        ax.axhline(THESIS_P_CR_KPA[case], color="crimson", ls=":", lw=1,
                   label=f"thesis' FE: {THESIS_P_CR_KPA[case]:.3f} kPa")
        ax.set_title(case.replace("B", "B = ") + " mm", fontsize=9)
        ax.set_xlabel("ΔV (ml)")
        ax.legend(fontsize=6, loc="lower right")
    axes[0].set_ylabel("p (kPa)")
    save(fig, RESULTS / "snap_through" / "ring_vs_clamped.png", sources)


if __name__ == "__main__":
    figure_cli(main, __doc__)
