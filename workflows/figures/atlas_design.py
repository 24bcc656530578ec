"""Figure: a design chart from the atlas: per opening angle θ, contours of P_cr (kPa, μ = 48 kPa)
over (B, t) in mm at A = 22 mm, with the regions to avoid hatched: snap-back, a non-axisymmetric
mode (or a local instability) before P_cr, no snap at all, and the geometry the thesis rejects.
A designer picks the contour of the target P_cr and reads (B, t, θ) anywhere on it outside the
hatching.

Reads results/atlas/atlas.csv; writes results/atlas/atlas_design.png.
"""

from __future__ import annotations

import numpy as np
from matplotlib.patches import Patch

from workflows.figures import atlas_maps as am
from workflows.figures.style import figure_cli, plt

LEVELS = [0.5, 1, 1.5, 2, 3, 4, 6, 8, 12, 16, 24, 32]


def main() -> None:
    rows, grid = am.load()
    A = float(rows[0]["A_mm"])
    fig, axes = am.panels(grid, height=3.4)
    bx, ty = am.edges(grid["B_over_A"]), am.edges(grid["t_over_A"])
    for k, th in enumerate(grid["theta_deg"]):
        ax = axes[0, k]
        kpa = am.field(rows, grid, th, lambda r: am.value(r, "p_cr_kPa"))
        ok = np.isfinite(kpa)
        if ok.sum() >= 4:
            levels = [lv for lv in LEVELS if np.nanmin(kpa) < lv < np.nanmax(kpa)]
            am.labelled_contours(ax, lambda: ax.contour(grid["B_over_A"], grid["t_over_A"],
                                                        np.ma.masked_invalid(np.log(kpa)), levels=np.log(levels),
                                                        colors="C0", linewidths=1.1),
                                 fmt=lambda v: f"{np.exp(v):.3g}", fontsize=am.SMALL)
        for r in rows:
            if float(r["theta_deg"]) != th or not am.traced(r):
                continue
            j, i = grid["B_over_A"].index(float(r["B_over_A"])), grid["t_over_A"].index(float(r["t_over_A"]))
            cell = dict(xy=(bx[j], ty[i]), width=bx[j + 1] - bx[j], height=ty[i + 1] - ty[i], lw=0)
            if r.get("first") in ("bifurcation", "local"):
                ax.add_patch(plt.Rectangle(**cell, facecolor="none", edgecolor="0.15", hatch="\\\\\\"))
            if r["snap_back"] is True:
                ax.add_patch(plt.Rectangle(**cell, facecolor="none", edgecolor="#de2d26", hatch="///"))
            elif r["snap_back"] in ("", None) and am.has_pcr(r):    # the path failed before it could show
                ax.add_patch(plt.Rectangle(**cell, facecolor="none", edgecolor="#756bb1", hatch=".."))
            if not am.has_pcr(r):
                ax.add_patch(plt.Rectangle(**cell, facecolor="#deebf7", edgecolor="none"))
        am.mark(ax, rows, grid, th, paths=False)
        sec = ax.secondary_xaxis("top", functions=(lambda x: x * A, lambda b: b / A))
        sec.set_xlabel("B (mm)", fontsize=am.SMALL)
        ax.set_title(f"θ = {th:g}°", pad=24)
    axes[0, -1].secondary_yaxis("right", functions=(lambda y: y * A, lambda t: t / A)).set_ylabel("t (mm)")
    handles = [Patch(facecolor="none", edgecolor="#de2d26", hatch="///", label="snap-back"),
               Patch(facecolor="none", edgecolor="#756bb1", hatch="..", label="snap-back unknown (path failed)"),
               Patch(facecolor="none", edgecolor="0.15", hatch="\\\\\\", label="non-axisymmetric or local "
                     "instability before P$_{cr}$"),
               Patch(facecolor="#deebf7", label="no pressure maximum (no snap)"),
               Patch(facecolor=am.REJECTED_COLOR, hatch="xx", edgecolor="0.6", label="rejected by the thesis"),
               plt.Line2D([], [], color="C0", label="P$_{cr}$ (kPa), μ = 48 kPa (scales with μ)")]
    fig.legend(handles=handles, loc="outside lower center", ncol=6, fontsize=am.SMALL + 0.5)
    am.finish(fig, "atlas_design", f"Design chart (A = {A:g} mm): pick the contour of your target P$_{{cr}}$, read (B, t) on it outside "
                 "the hatching, for the θ of the panel", paths=None)


if __name__ == "__main__":
    figure_cli(main, __doc__)
