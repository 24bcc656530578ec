"""Figure: pyvista render of the revolved B = 22 dome before, at and after the snap (a 270° cut
so the wall shows). Run under xvfb-run (Debian's VTK has no off-screen EGL/OSMesa).

Reads results/snap_through/B22/{meridians.npz,path.csv,summary.json}; writes
results/snap_through/render_B22.png.
"""

from __future__ import annotations

import sys

import numpy as np

from workflows.figures.snap_meridians import critical_frame
from workflows.figures.snap_paths import load
from workflows.output import RESULTS, atomic_write, read_npz


def section_outline(outer: np.ndarray, inner: np.ndarray) -> np.ndarray:
    """The closed meridional outline of a wall: outer pole→base, (base,) inner base→pole, (axis)."""
    return np.vstack([outer, inner[::-1]])


def section_solid(outer: np.ndarray, inner: np.ndarray):
    """The section_outline revolved 270° about the axis (a pyvista solid, the cut shows the wall)."""
    import pyvista as pv

    ring = section_outline(outer, inner)
    pts = np.column_stack([ring[:, 0], np.zeros(len(ring)), ring[:, 1]])
    lines = np.hstack([[len(pts) + 1], np.arange(len(pts)), [0]])
    return pv.PolyData(pts, lines=lines).extrude_rotate(resolution=72, angle=270.0, capping=True)


def main(case: str = "B22") -> None:
    import pyvista as pv

    pv.OFF_SCREEN = True
    rows, s, d = load(case)
    m = read_npz(d / "meridians.npz")
    frames = {"before": 0, "at P$_{cr}$": critical_frame(rows, s["critical_points"]["s_cr"]),
              "after the snap": len(m["outer"]) - 1}
    plotter = pv.Plotter(shape=(1, 3), window_size=(1500, 520), off_screen=True)
    for i, (label, k) in enumerate(frames.items()):
        plotter.subplot(0, i)
        mesh = section_solid(m["outer"][k], m["inner"][k])
        plotter.add_mesh(mesh, color="#6baed6", smooth_shading=True, specular=0.3)
        p = 0.0 if k == 0 else rows[k - 1]["p_kPa"]
        v = 0.0 if k == 0 else rows[k - 1]["dV_ml"]
        plotter.add_text(f"{label.replace('$_{cr}$', '_cr')}: p = {p:.2f} kPa, dV = {v:.2f} ml", font_size=10)
        plotter.camera_position = [(60, -70, 45), (0, 0, 10), (0, 0, 1)]
    img = plotter.screenshot(return_img=True)
    plotter.close()
    import imageio.v3 as iio

    out = RESULTS / "snap_through" / f"render_{case}.png"
    with atomic_write(out, "wb") as fh:
        fh.write(iio.imwrite("<bytes>", img, extension=".png"))
    print(f"wrote {out}")


if __name__ == "__main__":
    main(*sys.argv[1:])
