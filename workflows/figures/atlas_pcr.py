"""Figure: the atlas' critical pressure P_cr/μ over (B/A, t/A), one map per opening angle θ, with
contours of P_cr in kPa at μ = 48 kPa.

Reads results/atlas/atlas.csv; writes results/atlas/atlas_pcr.png.
"""

from __future__ import annotations

import matplotlib.colors as mcolors
import numpy as np

from workflows.figures import atlas_maps as am
from workflows.figures.style import figure_cli


def main() -> None:
    rows, grid = am.load()
    # the colour scale spans the 1st to 99th percentile (one path, B14_t4.375_th45, turns at its start:
    # its "P_cr" of 241 kPa at ΔV ≈ 0 is off the scale, marked ○ as cut)
    finite = [am.value(r, "p_cr_over_mu") for r in rows if am.has_pcr(r)]
    norm = mcolors.LogNorm(*np.percentile(finite, [1, 99]))
    fig, axes = am.panels(grid)
    for k, th in enumerate(grid["theta_deg"]):
        ax = axes[0, k]
        z = am.field(rows, grid, th, lambda r: am.value(r, "p_cr_over_mu"))
        mesh = am.cell_mesh(ax, grid, z, cmap="viridis", norm=norm)
        kpa = am.field(rows, grid, th, lambda r: am.value(r, "p_cr_kPa"))
        if np.isfinite(kpa).sum() >= 4:
            levels = [lv for lv in (0.5, 1, 2, 4, 8, 16, 32) if np.nanmin(kpa) < lv < np.nanmax(kpa)]
            am.labelled_contours(ax, lambda: ax.contour(grid["B_over_A"], grid["t_over_A"], np.ma.masked_invalid(kpa),
                                                        levels=levels, colors="w", linewidths=0.8),
                                 fmt="%g kPa", fontsize=am.SMALL)
        # no limit point at all (the pressure rises until the pole passes the base plane)
        for r in rows:
            if float(r["theta_deg"]) == th and am.traced(r) and not np.isfinite(am.value(r, "p_cr_kPa")):
                ax.plot(float(r["B_over_A"]), float(r["t_over_A"]), "o", mfc="none", mec="r", ms=8, mew=1.2)
        am.mark(ax, rows, grid, th)
    fig.colorbar(mesh, ax=axes[0, -1], label="P$_{cr}$ / μ", extend="both")
    am.finish(fig, "atlas_pcr", "Critical pressure of the clamped neo-Hookean domes (A = 22 mm, μ = 48 kPa): P$_{cr}$/μ, contours "
                 "in kPa; red ○: no pressure maximum (no snap-through)", paths=True)


if __name__ == "__main__":
    figure_cli(main, __doc__)
