"""Figure: speed against accuracy, every point a real run — P_cr of the B = 22 dome over mesh
families (structured Q2/Q1 Taylor–Hood vs the default graded P2+/P1ᵈⁱˢᶜ), and the unfolding's
t*_radial and rim half time over model fidelity and Δt (nonlinear gen-α with full Newton or a
frozen tangent, linearised gen-α, modal superposition), error against the reference of each.

Reads results/snap_through/mesh_study/study.csv and results/studies/fidelity/study.csv; writes
results/studies/pareto.png.
"""

from __future__ import annotations

from workflows.figures.style import figure_cli, plt, save
from workflows.output import RESULTS, read_csv


def main() -> None:
    mesh = read_csv(RESULTS / "snap_through" / "mesh_study" / "study.csv")
    fid = read_csv(RESULTS / "studies" / "fidelity" / "study.csv")
    fig, axs = plt.subplots(1, 3, figsize=(15, 4.2))
    ref = max((r for r in mesh if r["study"] == "graded_triangles_default"), key=lambda r: r["dofs"])["p_cr_kPa"]
    for study, label, mk in (("structured_quads_taylor_hood", "structured Q2/Q1 Taylor–Hood", "s--"),
                             ("graded_triangles_default", "graded P2+/P1ᵈⁱˢᶜ (default family)", "o-")):
        fam = [r for r in mesh if r["study"] == study and r["p_cr_kPa"] != ref]   # the reference is not a point
        axs[0].loglog([r["wall_s"] for r in fam], [max(abs(r["p_cr_kPa"] / ref - 1), 1e-6) * 100 for r in fam], mk,
                      label=label)
        for r in fam:
            axs[0].annotate(f"{r['n_thickness']}×{r['n_meridian']}", (r["wall_s"], max(abs(r["p_cr_kPa"] / ref - 1), 1e-6) * 100),
                            fontsize=5, textcoords="offset points", xytext=(3, 2))
    axs[0].axhline(0.5, color="r", ls=":", lw=0.8, label="0.5 %")
    axs[0].set(xlabel="wall time of the whole path (s)", ylabel="|P$_{cr}$ − P$_{cr}$,ref| / P$_{cr}$,ref (%)",
               title=f"dome B = 22: P_cr (ref. {ref:.4f} kPa, finest graded mesh)")
    axs[0].legend(fontsize=7)
    groups = [("nonlinear gen-α, full Newton", "o-"), ("nonlinear gen-α, frozen tangent", "s-"),
              ("linearised gen-α", "^-"), ("modal superposition", "D-")]
    for ax, key, title in ((axs[1], "t_star_radial_error", "unfolding: t*_radial"),
                           (axs[2], "relaxation_half_time_error", "unfolding: the rim's half time")):
        for prefix, mk in groups:
            sub = [r for r in fid if r["model"].startswith(prefix) and isinstance(r[key], float)]
            if sub:
                ax.loglog([r["wall_s"] for r in sub], [max(r[key], 1e-7) * 100 for r in sub], mk, label=prefix)
        ax.axhline(0.5, color="r", ls=":", lw=0.8)
        ax.set(xlabel="wall time (s)", ylabel="error against the reference (%)",
               title=f"{title} (ref. full Newton, Δt = 0.005)")
        ax.legend(fontsize=6)
    save(fig, RESULTS / "studies" / "pareto.png",
         [RESULTS / "snap_through" / "mesh_study" / "study.csv", RESULTS / "studies" / "fidelity" / "study.csv"])


if __name__ == "__main__":
    figure_cli(main, __doc__)
