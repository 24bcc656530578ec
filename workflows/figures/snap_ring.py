"""Figure: the ring-included variants against the clamped base for all three specimens, with
the thesis' simulated P_cr: the boundary condition at the base is what the scene needs most.
Paths that leave the snap-through are cut there (✕, scenes.dome_path): every path of the
ring held above and below turns back toward the unloaded dome after its P_cr; its B = 22 run on a
mesh twice as fine (thin dotted) shows that P_cr moves with the mesh.

Reads results/snap_through/{case}, {case}_ring, {case}_ring_sandwich, B22_ring_sandwich_fine;
writes results/snap_through/ring_vs_clamped.png.
"""

from __future__ import annotations

from parameters.published import SPECIMENS, THESIS_P_CR_KPA
from workflows.figures.snap_paths import dense_path, load
from workflows.figures.style import figure_cli, plt, save
from workflows.run.output import RESULTS

VARIANTS = [("", "clamped base (default)", "k", "-", 1.3), ("_ring", "ring tied under the cap", "C1", "--", 1.3),
            ("_ring_sandwich", "ring held above and below", "C2", "-.", 1.3),
            ("_ring_sandwich_fine", "ring held above and below, mesh 2× finer", "C2", ":", 1.0)]


def main() -> None:
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.6))
    sources = []
    for ax, case in zip(axes, SPECIMENS):
        for suffix, label, col, ls, lw in VARIANTS:
            try:
                rows, s, d = load(case + suffix)
            except FileNotFoundError:
                continue
            sources.append(d / "path.csv")
            cp = s["critical_points"]
            path = dense_path(rows)
            V, P = path["dV_ml"], path["p_kPa"]
            ax.plot(V, P, ls, color=col, lw=lw,
                    label=f"{label}: P$_{{cr}}$ = {cp['p_cr_kPa']:.2f} kPa" if cp["p_cr_kPa"] else label)
            if cp["p_cr_kPa"]:
                ax.plot(cp["dV_cr_ml"], cp["p_cr_kPa"], "o", color=col, ms=4)
            if s["status"] == "left_snap_branch":
                ax.plot(V[-1], P[-1], "x", color=col, ms=8, mew=2)
        ax.axhline(THESIS_P_CR_KPA[case], color="crimson", ls=":", lw=1,
                   label=f"thesis' FE: {THESIS_P_CR_KPA[case]:.3f} kPa")
        ax.plot([], [], "x", color="0.3", ms=8, mew=2, label="cut: the path left the snap-through")
        ax.set_title(case.replace("B", "B = ") + " mm")
        ax.set_xlabel("ΔV (ml)")
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.15), fontsize=8)   # below: the paths fill the panel
    axes[0].set_ylabel("p (kPa)")
    save(fig, RESULTS / "snap_through" / "ring_vs_clamped.png", sources)


if __name__ == "__main__":
    figure_cli(main, __doc__)
