"""Figure: the atlas' phase diagram of what comes first along the axisymmetric path: the
axisymmetric limit point (P_cr: the dome snaps as the model says), a non-axisymmetric bifurcation
of wave number n (it buckles into n lobes before that), or a local instability (every harmonic
at once, where det F collapses at the clamped corner); and, where a bifurcation comes first, its
pressure against P_cr.

Reads results/atlas/atlas.csv; writes results/atlas/atlas_phase.png.
"""

from __future__ import annotations

import matplotlib.colors as mcolors
import numpy as np
from matplotlib.patches import Patch

from workflows.figures import atlas_maps as am
from workflows.figures.style import figure_cli

# 0: limit point first, 1…8: harmonic n first, 9: local, 10: neither within the checked path,
# 11: a harmonic together with the limit point (within 1 % of P_cr: not resolved by the path)
COLORS = ["#e8e8e8", "#fdae61", "#f46d43", "#d73027", "#a50026", "#762a83", "#9970ab", "#c2a5cf", "#e7d4e8",
          "#1a9850", "#ffffbf", "#9ecae1"]


def code(r: dict) -> float:
    if not am.traced(r):
        return np.nan
    first = r.get("first")
    if first == "bifurcation":
        return float(r["bif_n"])
    return {"limit_point": 0.0, "local": 9.0, "none": 10.0, "with_limit_point": 11.0}.get(first, np.nan)


def main() -> None:
    rows, grid = am.load()
    fig, axes = am.panels(grid, rows_of_panels=2, height=2.9)
    cmap = mcolors.ListedColormap(COLORS)
    norm = mcolors.BoundaryNorm(np.arange(-0.5, 12.0), cmap.N)
    for k, th in enumerate(grid["theta_deg"]):
        ax = axes[0, k]
        am.cell_mesh(ax, grid, am.field(rows, grid, th, code), cmap=cmap, norm=norm)
        for r in rows:
            if float(r["theta_deg"]) == th and r.get("first") in ("bifurcation", "with_limit_point"):
                ax.text(float(r["B_over_A"]), float(r["t_over_A"]), f"{r['bif_n']}", ha="center", va="center",
                        fontsize=am.SMALL, color="w" if int(r["bif_n"]) in (3, 4, 5) and r["first"] == "bifurcation" else "k")
        am.mark(ax, rows, grid, th, paths=False)

        def ratio(r):
            if r.get("first") not in ("bifurcation", "local"):
                return np.nan
            p_cr = am.value(r, "p_cr_kPa")
            return am.value(r, "bif_p_kPa") / p_cr if np.isfinite(p_cr) else np.nan
        mesh = am.cell_mesh(axes[1, k], grid, am.field(rows, grid, th, ratio), cmap="magma", vmin=0.0, vmax=1.0)
        am.mark(axes[1, k], rows, grid, th, paths=False)
    present = sorted({int(code(r)) for r in rows if np.isfinite(code(r))})
    labels = {0: "limit point first (axisymmetric snap)", 9: "local instability first (all n at once)",
              10: "neither on the checked path", 11: "a harmonic with the limit point (within 1 % of P$_{cr}$)"}
    handles = [Patch(color=COLORS[c], label=labels.get(c, f"harmonic n = {c} first")) for c in present]
    fig.legend(handles=handles, loc="outside lower center", ncol=4, fontsize=am.SMALL + 0.5)
    fig.colorbar(mesh, ax=axes[1, -1], label="p at the bifurcation / P$_{cr}$")
    am.finish(fig, "atlas_phase", "What comes first along the axisymmetric path (top; the digit: the wave number n of the first "
                 "unstable harmonic) and how early (bottom: its pressure over P$_{cr}$; blank: the limit point "
                 "comes first)", paths=False)


if __name__ == "__main__":
    figure_cli(main, __doc__)
