"""Figure: convergence of the FE collapse measures in Δt and mesh, both supports. The rim's
relaxation half time converges; t*_radial follows the slow mode's period T1, whose stiffness
sits at the edge of the small polar support and converges slowly with its resolution.

Reads results/unfolding/convergence/study.csv; writes results/unfolding/convergence.png.
"""

from __future__ import annotations

from workflows.figures.style import figure_cli, plt, save
from workflows.output import RESULTS, read_csv

MEASURES = [("t_star_radial", "t*_radial"), ("relaxation_half_time", "rim half time"), ("T1", "T$_1$ (modal)"),
            ("t_star_polar", "t*_polar (raw)")]


def main() -> None:
    d = RESULTS / "unfolding" / "convergence"
    rows = read_csv(d / "study.csv")
    fig, axs = plt.subplots(1, 2, figsize=(11, 4))
    for support, mk in (("paper", "o"), ("clamped", "s")):
        dt_rows = [r for r in rows if r["support"] == support and r["label"].startswith("dt")]
        mesh_rows = [r for r in rows if r["support"] == support and r["label"].startswith("mesh")]
        ref_dt, ref_mesh = dt_rows[-1], max(mesh_rows, key=lambda r: r["dofs"])
        for key, label in MEASURES:
            if not isinstance(ref_dt[key], float):
                continue
            axs[0].loglog([r["dt"] for r in dt_rows[:-1]],
                          [max(abs(r[key] / ref_dt[key] - 1), 1e-7) for r in dt_rows[:-1]], mk + "-", ms=4,
                          label=f"{support}: {label}")
            fam = [r for r in mesh_rows if r is not ref_mesh and isinstance(r[key], float)]
            axs[1].loglog([r["dofs"] for r in fam], [max(abs(r[key] / ref_mesh[key] - 1), 1e-7) for r in fam],
                          mk + "-", ms=4, label=f"{support}: {label}")
    for a in axs:
        a.axhline(5e-3, color="r", ls=":", lw=0.8, label="0.5 %")
        a.legend(fontsize=5.5, ncol=2)
        a.set_ylabel("relative difference to the finest run")
    axs[0].set(xlabel="Δt", title="time step (ρ∞ = 0.8, frozen tangent)")
    axs[1].set(xlabel="dofs", title="mesh (along the meridian, support and thickness)")
    save(fig, RESULTS / "unfolding" / "convergence.png", [d / "study.csv"])


if __name__ == "__main__":
    figure_cli(main, __doc__)
