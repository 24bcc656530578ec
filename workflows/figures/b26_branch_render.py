"""Figure: pyvista render of the buckled B = 26 dome — the last traced state of its n = 2 branch
(coupled harmonics 0, 2, 4), revolved over the full turn from the harmonic series and coloured by
how far each point of the outer surface lies from the axis compared with the mean over the turn
(the two lobes of the n = 2 buckle) — beside the pressure–volume path: the axisymmetric dome,
the branch, and the rendered state. Run under xvfb-run.

Reads results/studies/b26_branch/{buckled_surface.npz, path.csv, summary.json} and
results/snap_through/B26/path.csv; writes results/studies/b26_branch_render.png.
"""

from __future__ import annotations

import numpy as np

from workflows.figures.style import SMALL, figure_cli, plt, save
from workflows.run.output import RESULTS, read_csv, read_json

SRC = RESULTS / "studies" / "b26_branch"
FIELD = "deviation_mm"


def surface_grid(pos: np.ndarray):
    """A pyvista StructuredGrid of an (n_theta, n_points, 3) surface in (x, y, z), y the axis —
    turned so that the axis is z for the camera — with the radial deviation from the θ-mean."""
    import pyvista as pv

    x, y, z = pos[..., 0], pos[..., 1], pos[..., 2]
    r = np.hypot(x, z)
    dev = r - r.mean(axis=0, keepdims=True)
    grid = pv.StructuredGrid(x, -z, y)
    grid.point_data[FIELD] = dev.ravel(order="F")
    return grid


def main() -> None:
    import pyvista as pv

    pv.OFF_SCREEN = True
    files = [SRC / "buckled_surface.npz", SRC / "path.csv", SRC / "summary.json",
             RESULTS / "snap_through" / "B26" / "path.csv"]
    data = np.load(files[0])
    outer, inner = surface_grid(data["outer"]), surface_grid(data["inner"])
    top = float(np.max(np.abs(outer.point_data[FIELD])))
    clim = (-top, top)
    plotter = pv.Plotter(window_size=(900, 800), off_screen=True)
    plotter.set_background("white")
    plotter.add_mesh(outer, scalars=FIELD, cmap="coolwarm", clim=clim, smooth_shading=True, show_scalar_bar=False,
                     specular=0.2, ambient=0.35, diffuse=0.75)
    plotter.add_mesh(inner, color=(0.75, 0.75, 0.75), smooth_shading=True)
    plotter.enable_parallel_projection()
    centre = np.asarray(outer.center)
    plotter.camera_position = [tuple(centre + np.array([120.0, -150.0, 110.0])), tuple(centre), (0, 0, 1)]
    plotter.camera.parallel_scale = 0.62 * float(np.ptp(np.asarray(outer.points)[:, 0]))
    image = np.asarray(plotter.screenshot(return_img=True))
    plotter.close()

    rows = [r for r in read_csv(files[1]) if r["variant"] == "default"]
    summary = read_json(files[2])
    run = next(r for r in summary["runs"] if r["variant"] == "default")
    axis = read_csv(files[3])
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(13, 5.4), gridspec_kw={"width_ratios": [1.1, 1.0]})
    a1.imshow(image)
    a1.set_axis_off()
    a1.set_title(f"buckled B = 26 dome: p = {float(data['p_kPa']):.3f} kPa, ΔV = {float(data['dV_ml']):.2f} ml, "
                 f"n = 2 amplitude {float(data['amp2_mm']):.2f} mm", fontsize=SMALL + 1)
    from matplotlib.colors import Normalize

    fig.colorbar(plt.cm.ScalarMappable(norm=Normalize(*clim), cmap="coolwarm"), ax=a1, fraction=0.04, pad=0.01,
                 label="outer surface: distance from the axis − its mean over the turn (mm)")
    a2.plot([r["dV_ml"] for r in axis], [r["p_kPa"] for r in axis], "-", color="0.6", label="axisymmetric path")
    on = [r for r in rows if r["phase"] == "branch"]
    bif = run["bifurcation"]
    a2.plot([bif["dV_ml"]] + [r["dV_ml"] for r in on], [bif["p_kPa"]] + [r["p_kPa"] for r in on], "o-", color="C3",
            ms=3, label="n = 2 branch")
    a2.plot(bif["dV_ml"], bif["p_kPa"], "*", color="C3", ms=13, label=f"bifurcation {bif['p_kPa']:.3f} kPa")
    a2.plot(float(data["dV_ml"]), float(data["p_kPa"]), "s", color="k", ms=8, mfc="none", label="rendered state")
    a2.set_xlim(0, 8)
    a2.set_ylim(0, 11)
    a2.set_xlabel("cavity volume change ΔV (ml)")
    a2.set_ylabel("cavity pressure p (kPa)")
    a2.legend(fontsize=SMALL)
    a2.set_title("the branch beside the axisymmetric path")
    save(fig, RESULTS / "studies" / "b26_branch_render.png", files)


if __name__ == "__main__":
    figure_cli(main, __doc__)
