"""Figure: the energy a pressure-held snap releases across the atlas (the area between P_cr and
the path after it, workflows.snap_through), per opening angle θ over (B/A, t/A); a dot marks a
lower bound (the traced path ends before the pressure regains P_cr), and the energy per unit of
cavity volume change at P_cr, P_cr-independent of scale, below.

Reads results/atlas/atlas.csv; writes results/atlas/atlas_energy.png.
"""

from __future__ import annotations

import matplotlib.colors as mcolors
import numpy as np

from workflows.figures import atlas_maps as am
from workflows.figures.style import figure_cli


def main() -> None:
    rows, grid = am.load()
    e = [am.value(r, "energy_released_mJ") for r in rows]
    finite = [v for v in e if np.isfinite(v) and v > 0]
    # from a thousandth of a millijoule up (smaller releases, down to 1e-10 mJ, are drawn at its colour)
    norm = mcolors.LogNorm(max(min(finite), 1e-3), max(finite))
    fig, axes = am.panels(grid, rows_of_panels=2, height=2.9)
    for k, th in enumerate(grid["theta_deg"]):
        ax = axes[0, k]
        energy = am.field(rows, grid, th, lambda r: am.value(r, "energy_released_mJ"))
        mesh = am.cell_mesh(ax, grid, np.clip(energy, norm.vmin, None), cmap="inferno", norm=norm)
        for r in rows:
            if float(r["theta_deg"]) == th and np.isfinite(am.value(r, "energy_released_mJ")) \
                    and r["energy_complete"] is not True:
                ax.plot(float(r["B_over_A"]), float(r["t_over_A"]), "o", color="c", ms=4)
        am.mark(ax, rows, grid, th, paths=False)
        # the released energy over P_cr ΔV_cr (mJ = kPa · ml): how much of the work done up to P_cr comes back
        share = am.field(rows, grid, th, lambda r: am.value(r, "energy_released_mJ")
                         / (am.value(r, "p_cr_kPa") * am.value(r, "dV_cr_ml")))
        mesh2 = am.cell_mesh(axes[1, k], grid, share, cmap="cividis", vmin=0.0)
        am.mark(axes[1, k], rows, grid, th, paths=False)
    fig.colorbar(mesh, ax=axes[0, -1], label="energy released (mJ)", extend="min")
    fig.colorbar(mesh2, ax=axes[1, -1], label="energy released / (P$_{cr}$ ΔV$_{cr}$)")
    am.finish(fig, "atlas_energy", "Energy a pressure-held snap releases (top; cyan dot: a lower bound, the area up to the stop depth, "
                 "reached before the pressure regains P$_{cr}$; blank: no snap or no energy below the limit point's "
                 "potential) and "
                 "relative to P$_{cr}$ ΔV$_{cr}$ (bottom)", paths=False)


if __name__ == "__main__":
    figure_cli(main, __doc__)
