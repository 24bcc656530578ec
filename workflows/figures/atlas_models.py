"""Figure: the thesis' closed-form estimates as error maps against the atlas' P_cr: its empirical
law P = C1 (t/R_ic)² sin²θ_ic + C2 fitted, as the thesis did, on specimens 1–2 (here on the atlas'
own B18 and B22), and Zoelly's pressure 2E/√(3(1−ν²)) (t/R)² on the equivalent circle (E = 3μ),
both from workflows.models.thesis (columns of the table).

Reads results/atlas/atlas.csv; writes results/atlas/atlas_models.png.
"""

from __future__ import annotations

import matplotlib.colors as mcolors
import numpy as np

from workflows.figures import atlas_maps as am
from workflows.figures.style import figure_cli
from workflows.run.output import RESULTS, read_json

MODELS = [("p_empirical_kPa", "empirical law (6.3),\nfitted on the atlas' B18, B22"),
          ("p_zoelly_kPa", "Zoelly on the\nequivalent circle, E = 3μ")]


def main() -> None:
    rows, grid = am.load()
    summary = read_json(RESULTS / "atlas" / "summary.json")
    fig, axes = am.panels(grid, rows_of_panels=len(MODELS), height=2.9)
    norm = mcolors.TwoSlopeNorm(vmin=-1.0, vcenter=0.0, vmax=2.0)
    for m, (key, label) in enumerate(MODELS):
        for k, th in enumerate(grid["theta_deg"]):
            ax = axes[m, k]
            err = am.field(rows, grid, th, lambda r: am.value(r, key) / am.value(r, "p_cr_kPa") - 1.0)
            mesh = am.cell_mesh(ax, grid, np.clip(err, -1.0, 2.0), cmap="PuOr_r", norm=norm)
            if np.isfinite(err).sum() >= 4:
                am.labelled_contours(ax, lambda: ax.contour(grid["B_over_A"], grid["t_over_A"], np.ma.masked_invalid(err),
                                                            levels=[-0.2, 0.2], colors="k", linewidths=0.8,
                                                            linestyles=["--", "-"]),
                                     fmt=lambda v: f"{100 * v:+.0f} %", fontsize=am.SMALL)
            am.mark(ax, rows, grid, th)
        e = summary.get("error_empirical" if key == "p_empirical_kPa" else "error_zoelly") or {}
        axes[m, 0].set_ylabel(f"{label}\nmedian |error| {100 * e.get('median', np.nan):.0f} %, ±20 %: "
                              f"{100 * e.get('share_within_20pc', np.nan):.0f} %\nt/A", fontsize=am.SMALL)
    fig.colorbar(mesh, ax=axes[:, -1], label="estimate / atlas P$_{cr}$ − 1 (clipped to [−1, 2])")
    am.finish(fig, "atlas_models", "The thesis' closed forms against the atlas' P$_{cr}$ (dashed/solid: −20 %/+20 %; statistics over "
                 "every dome with a P$_{cr}$)", paths=True, sources=(RESULTS / "atlas" / "summary.json",))


if __name__ == "__main__":
    figure_cli(main, __doc__)
