"""Figure: deformed meridians along each specimen's path (outer and inner surfaces), coloured by
the position on the path, the critical state in red.

Reads results/snap_through/{B18,B22,B26}/{meridians.npz,path.csv,summary.json}; writes
results/snap_through/meridians.png.
"""

from __future__ import annotations

import numpy as np

from parameters.published import SPECIMENS
from workflows.figures.snap_paths import load
from workflows.figures.style import figure_cli, plt, save
from workflows.run.output import RESULTS, read_npz


def critical_frame(rows, s_cr: float) -> int:
    """Frame index (0 = reference) of the accepted step nearest to the located P_cr."""
    return 1 + int(np.argmin([abs(r["s"] - s_cr) for r in rows]))


def main() -> None:
    fig, axes = plt.subplots(1, 3, figsize=(12, 4.6), sharey=False)
    sources = []
    for ax, case in zip(axes, SPECIMENS):
        rows, s, d = load(case)
        m = read_npz(d / "meridians.npz")
        sources.append(d / "meridians.npz")
        n = len(m["outer"])
        cmap = plt.get_cmap("viridis")
        for k in np.unique(np.linspace(0, n - 1, 12).astype(int)):
            col = cmap(k / max(n - 1, 1))
            for part, ls in (("outer", "-"), ("inner", "-")):
                xy = m[part][k]
                ax.plot(xy[:, 0], xy[:, 1], ls, color=col, lw=0.8)
                ax.plot(-xy[:, 0], xy[:, 1], ls, color=col, lw=0.8)
        kc = critical_frame(rows, s["critical_points"]["s_cr"])
        for part in ("outer", "inner"):
            xy = m[part][kc]
            ax.plot(xy[:, 0], xy[:, 1], "-", color="crimson", lw=1.4)
            ax.plot(-xy[:, 0], xy[:, 1], "-", color="crimson", lw=1.4)
        ax.axhline(m["reference_outer"][-1, 1], color="gray", lw=0.6, ls="--")
        ax.set_aspect("equal")
        ax.set_title(f"{case.replace('B', 'B = ')} mm: {n - 1} steps, red = P$_{{cr}}$, dashed: base plane")
        ax.set_xlabel("x (mm)")
    axes[0].set_ylabel("y (mm)")
    sm = plt.cm.ScalarMappable(cmap="viridis")
    fig.colorbar(sm, ax=axes, shrink=0.5, location="bottom", aspect=40,
                 label="fraction of the path's steps (0: unloaded, 1: the end, the pole past the base plane)")
    save(fig, RESULTS / "snap_through" / "meridians.png", sources)


if __name__ == "__main__":
    figure_cli(main, __doc__)
