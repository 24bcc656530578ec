"""pyvista plumbing of the renders: read a field time series the workflows wrote (VTK, see
workflows.run.fields), revolve the deformed meridional section into a 3D solid with a cut, colour it
by a field, and compose the renders with matplotlib (titles, one colour bar, a scale bar) into a
figure saved with provenance by workflows.figures.style.save. Run under xvfb-run (Debian's VTK
has no off-screen EGL/OSMesa)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from workflows.run.provenance import relative


def read_series(pvd: Path):
    """(times, reader) of a .pvd written by workflows.run.fields."""
    import pyvista as pv

    if not Path(pvd).exists():
        raise FileNotFoundError(f"{relative(pvd)} is missing: the run must write VTK fields (--field-format vtk)")
    reader = pv.get_reader(str(pvd))
    return np.array(reader.time_values), reader


def state(reader, time: float):
    """The section grid at `time` (point data: the fields of workflows.run.fields)."""
    import pyvista as pv

    reader.set_active_time_value(time)
    block = reader.read()
    return block[0] if isinstance(block, pv.MultiBlock) else block


def revolved(grid, scalars: str, magnify: float = 1.0, angle: float = 270.0, resolution: int = 96):
    """The section deformed by `magnify` × its displacement, moved to the x–z plane (its y axis
    becomes z, the axis of revolution) and swept by `angle` about it: the cut faces show the
    wall coloured by `scalars`, the swept surfaces the values on the outer and inner surfaces."""
    g = grid.copy()
    u = np.asarray(g.point_data["displacement"])
    xy = np.asarray(g.points[:, :2]) + magnify * u[:, :2]
    g.points = np.column_stack([xy[:, 0], np.zeros(len(xy)), xy[:, 1]])
    surface = g.extract_surface(nonlinear_subdivision=2).triangulate()
    surface.set_active_scalars(scalars)
    return surface.extrude_rotate(resolution=resolution, angle=angle, capping=True, rotation_axis=(0, 0, 1))


def snapshot(mesh, scalars: str, clim: tuple[float, float], log: bool, camera, window=(900, 760),
             cmap: str = "viridis", parallel_scale: float | None = None) -> np.ndarray:
    """One off-screen render of `mesh` coloured by `scalars` (no text, no bar: the panel titles
    and the colour bar are drawn by matplotlib in `compose`), parallel projection so that a
    length in the plane of the screen has one scale; returns the RGB image."""
    import pyvista as pv

    plotter = pv.Plotter(window_size=window, off_screen=True)
    plotter.set_background("white")
    plotter.add_mesh(mesh, scalars=scalars, cmap=cmap, clim=clim, log_scale=log, smooth_shading=True,
                     show_scalar_bar=False, specular=0.2, ambient=0.35, diffuse=0.75)
    plotter.enable_parallel_projection()
    plotter.camera_position = camera
    if parallel_scale is not None:
        plotter.camera.parallel_scale = parallel_scale
    img = np.asarray(plotter.screenshot(return_img=True))
    plotter.close()
    return img


def compose(images: list[np.ndarray], titles: list[str], clim: tuple[float, float], log: bool, bar_label: str,
            mm_per_px: float | None = None, scale_mm: float | None = None, unit: str = "mm",
            cmap: str = "viridis", suptitle: str | None = None, caption: str | None = None):
    """The renders side by side with matplotlib titles, one shared colour bar and a scale bar
    (valid for lengths in the plane of the screen: the renders use a parallel projection)."""
    from matplotlib.colors import LogNorm, Normalize

    from workflows.figures.style import plt

    fig, axs = plt.subplots(1, len(images), figsize=(4.2 * len(images) + 1.2, 4.0))
    for ax, img, title in zip(axs, images, titles):
        ax.imshow(img)
        ax.set_title(title)
        ax.set_axis_off()
    if mm_per_px and scale_mm:
        ax = axs[0]
        h, w = images[0].shape[:2]
        px = scale_mm / mm_per_px
        x0, y0 = 0.06 * w, 0.93 * h
        ax.plot([x0, x0 + px], [y0, y0], "k-", lw=3, solid_capstyle="butt")
        ax.text(x0 + px / 2, y0 - 0.02 * h, f"{scale_mm:g} {unit}", ha="center", va="bottom")
    norm = LogNorm(*clim) if log else Normalize(*clim)
    bar = fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=cmap), ax=list(axs), fraction=0.025, pad=0.01,
                       label=bar_label)
    if log:   # label 1-2-5 steps inside the range, not only the decades
        ticks = [m * 10.0**e for e in range(int(np.floor(np.log10(clim[0]))), int(np.ceil(np.log10(clim[1]))) + 1)
                 for m in (1, 2, 5) if clim[0] <= m * 10.0**e <= clim[1]]
        bar.set_ticks(ticks, labels=[f"{t:g}" for t in ticks])
    if suptitle:
        fig.suptitle(suptitle)
    if caption:
        fig.text(0.01, 0.0, caption, fontsize=8, va="top")
    return fig
