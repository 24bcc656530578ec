"""Figure: where the atlas' domes snap back, and how deep the pressure falls after the snap: per
opening angle θ, the kind of path over (B/A, t/A) (snap-back: the volume turns back after P_cr;
snap-through without it; a path that failed before it could show; no pressure maximum at all) and the pressure minimum after the snap
relative to P_cr.

Reads results/atlas/atlas.csv; writes results/atlas/atlas_snap_back.png.
"""

from __future__ import annotations

import matplotlib.colors as mcolors
import numpy as np
from matplotlib.patches import Patch

from workflows.figures import atlas_maps as am
from workflows.figures.style import figure_cli

KINDS = [("no pressure maximum (no snap)", "#bdd7e7"), ("snaps, no snap-back", "#6baed6"),
         ("snaps with snap-back", "#de2d26"), ("snaps; the path failed before a snap-back could show", "#9e9ac8")]


def kind(r: dict) -> float:
    if not am.traced(r):
        return np.nan
    if not np.isfinite(am.value(r, "p_cr_kPa")):
        return 0
    # snap_back empty (null): the path stopped short of where it would show (workflows.snap_through)
    return 2 if r["snap_back"] is True else 1 if r["snap_back"] is False else 3


def main() -> None:
    rows, grid = am.load()
    fig, axes = am.panels(grid, rows_of_panels=2, height=2.9)
    cmap = mcolors.ListedColormap([c for _, c in KINDS])
    norm = mcolors.BoundaryNorm([-0.5, 0.5, 1.5, 2.5, 3.5], cmap.N)
    ratios = {th: am.field(rows, grid, th, lambda r: am.value(r, "p_min_after_snap_kPa") / am.value(r, "p_cr_kPa"))
              for th in grid["theta_deg"]}
    lowest = np.nanmin([np.nanmin(f) if np.isfinite(f).any() else 1.0 for f in ratios.values()])
    # p_min > 0 on every traced dome so far: 0 (falls to zero) white to 1 (barely dips) dark; a
    # minimum below zero (suction) would get the blue half of a diverging scale
    if lowest < 0.0:
        ratio_cmap, ratio_norm = "RdBu_r", mcolors.TwoSlopeNorm(vmin=lowest, vcenter=0.0, vmax=1.0)
    else:
        ratio_cmap, ratio_norm = "Reds", mcolors.Normalize(vmin=0.0, vmax=1.0)
    for k, th in enumerate(grid["theta_deg"]):
        am.cell_mesh(axes[0, k], grid, am.field(rows, grid, th, kind), cmap=cmap, norm=norm)
        am.mark(axes[0, k], rows, grid, th, paths=False)
        mesh = am.cell_mesh(axes[1, k], grid, ratios[th], cmap=ratio_cmap, norm=ratio_norm)
        am.mark(axes[1, k], rows, grid, th, paths=False)
    fig.legend(handles=[Patch(color=c, label=t) for t, c in KINDS], loc="outside lower center", ncol=4, fontsize=am.SMALL + 0.5)
    fig.colorbar(mesh, ax=axes[1, -1], label="p$_{min}$ after the snap / P$_{cr}$")
    am.finish(fig, "atlas_snap_back", "Snap-back (top: the kind of path) and the pressure minimum after the snap "
                               "(bottom: 1, the pressure barely dips; 0, it falls to zero; blank: no minimum on "
                               "the traced path)", paths=False)


if __name__ == "__main__":
    figure_cli(main, __doc__)
