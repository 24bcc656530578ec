"""Figure: pyvista render of the opened shell (paper support) at release, while the rim's
elastic relaxation (the first state written after it), half-way to the radial collapse time and at it (t*_radial), revolved
and cut open by 90°, the displacement magnified (the factor is on the figure: the strains are
~1e-4), coloured by the von Mises stress in units of μ0 with one log colour bar: the released rim
unloads within ~0.1 γ, then the whole shell swings in its slow, quasi-rigid axial mode with
little stress. Run under xvfb-run.

Reads results/unfolding/paper/{fields/collapse.pvd, summary.json} (the run writes VTK fields:
--field-format vtk); writes results/unfolding/render.png.
"""

from __future__ import annotations

import numpy as np

from workflows.figures.render import compose, read_series, revolved, snapshot, state
from workflows.figures.style import figure_cli, save
from workflows.run.output import RESULTS, read_json

FIELD = "von_mises_mu0"


def nice_below(x: float) -> float:
    """The largest 1, 2 or 5 × 10^k not above x."""
    e = np.floor(np.log10(x))
    return float(max(m * 10**e for m in (1, 2, 5) if m * 10**e <= x))


def main(case: str = "paper") -> None:
    import pyvista as pv

    pv.OFF_SCREEN = True
    d = RESULTS / "unfolding" / case
    summary = read_json(d / "summary.json")
    pvd = d / "fields" / "collapse.pvd"
    times, reader = read_series(pvd)
    t_r = summary["t_star_radial"] or times[-1]
    # the rim relaxed: three of its half times after the release (u_Θ down to about an eighth; the
    # first state written after the release, t = 0.01 γ, still holds 92 % of it)
    half = summary.get("relaxation_half_time")
    wanted = {"released": 0.0, "rim relaxed (3 half times)": 3.0 * half if half else times[1],
              "half-way to t*$_{radial}$": 0.5 * t_r, "t*$_{radial}$": t_r}
    picked = {label: times[np.argmin(np.abs(times - t))] for label, t in wanted.items()}
    grids = {label: state(reader, t) for label, t in picked.items()}
    u_max = max(float(np.max(np.linalg.norm(g.point_data["displacement"], axis=1))) for g in grids.values())
    magnify = nice_below(0.1 / u_max)   # the largest displacement drawn as 5–10 % of R_I
    meshes = {label: revolved(g, FIELD, magnify=magnify) for label, g in grids.items()}
    top = max(float(np.max(m.point_data[FIELD])) for m in meshes.values())
    clim = (top * 1e-3, top)
    window = (800, 800)
    camera = [(3.2, -3.9, 1.6), (0, 0, 0), (0, 0, 1)]
    images = [snapshot(m, FIELD, clim, True, camera, window, parallel_scale=1.25) for m in meshes.values()]
    titles = [f"{label}: t = {t:.3g} γ" for label, t in picked.items()]
    fig = compose(images, titles, clim, True, "von Mises stress / μ0, log scale", mm_per_px=2 * 1.25 / window[1],
                  scale_mm=0.5, unit="R$_I$",
                  suptitle=f"opened shell, {case} support: displacement magnified {magnify:g}×, section cut open by 90°")
    save(fig, RESULTS / "unfolding" / "render.png", [pvd, d / "summary.json"])


if __name__ == "__main__":
    figure_cli(main, __doc__, cases=("case", "paper", "the unfolding case under results/unfolding/"))
