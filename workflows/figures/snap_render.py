"""Figure: pyvista render of the revolved B = 22 dome on its way up (½ P_cr), at P_cr and after
the snap (the end of the path), cut open by 90° so the wall shows, coloured by the von Mises
stress with one colour bar for the three panels: the stress concentrates in the bending zone
that moves from the clamped base toward the pole as the dome inverts. Run under xvfb-run.

Reads results/snap_through/B22/{fields/path.pvd, path.csv, summary.json} (the run writes VTK
fields: --field-format vtk) and the section meridians for the helpers below (shared with the
animation); writes results/snap_through/render_B22.png.
"""

from __future__ import annotations

import numpy as np

from workflows.figures.render import compose, read_series, revolved, snapshot, state
from workflows.figures.snap_paths import load
from workflows.figures.style import figure_cli, save
from workflows.run.output import RESULTS

FIELD, FIELD_TITLE = "von_mises_kPa", "von Mises stress (kPa)"


def section_outline(outer: np.ndarray, inner: np.ndarray) -> np.ndarray:
    """The closed meridional outline of a wall: outer pole→base, (base,) inner base→pole, (axis)."""
    return np.vstack([outer, inner[::-1]])


def chosen_states(rows: list[dict], summary: dict, times: np.ndarray) -> dict:
    """label → (time of the field state, its row): on the way up at half P_cr, at the accepted
    state nearest P_cr, and the last state of the path."""
    cp = summary["critical_points"]
    up = [r for r in rows if r["s"] <= cp["s_cr"]]
    half = min(up, key=lambda r: abs(r["p_kPa"] - 0.5 * cp["p_cr_kPa"]))
    at = min(rows, key=lambda r: abs(r["s"] - cp["s_cr"]))
    picked = {"on the way up": half, "at P_cr": at, "after the snap": rows[-1]}
    return {label: (times[np.argmin(np.abs(times - r["s"]))], r) for label, r in picked.items()}


def main(case: str = "B22") -> None:
    import pyvista as pv

    pv.OFF_SCREEN = True
    rows, summary, d = load(case)
    pvd = d / "fields" / "path.pvd"
    times, reader = read_series(pvd)
    states = chosen_states(rows, summary, times)
    meshes = {label: revolved(state(reader, t), FIELD) for label, (t, _) in states.items()}
    top = max(float(np.max(m.point_data[FIELD])) for m in meshes.values())
    clim = (1.0, top)   # log scale: the stress grows 20-fold along the path and stays readable in every panel
    half_height = 0.55 * 2 * max(float(np.max(np.abs(m.points[:, 0]))) for m in meshes.values())
    window = (900, 760)
    camera = [(70, -85, 55), (0, 0, 12), (0, 0, 1)]
    images = [snapshot(m, FIELD, clim, True, camera, window, parallel_scale=half_height) for m in meshes.values()]
    titles = [f"{label.replace('P_cr', 'P$_{cr}$')}: p = {states[label][1]['p_kPa']:.2f} kPa, "
              f"ΔV = {states[label][1]['dV_ml']:.2f} ml" for label in meshes]
    fig = compose(images, titles, clim, True, FIELD_TITLE + ", log scale", mm_per_px=2 * half_height / window[1],
                  scale_mm=10.0, suptitle=f"{case.replace('B', 'B = ')} mm dome, revolved section cut open by 90°")
    save(fig, RESULTS / "snap_through" / f"render_{case}.png", [pvd, d / "path.csv", d / "summary.json"])


if __name__ == "__main__":
    figure_cli(main, __doc__, cases=("case", "B22", "the dome case under results/snap_through/"))
