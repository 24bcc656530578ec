"""Shared plumbing of the atlas figures (workflows/figures/atlas_*.py): the table, its grid, and one
map panel per opening angle θ over (B/A, t/A), with the thesis' specimens starred and the domes
the thesis' constraints reject greyed out. Reads only results/atlas/atlas.csv."""

from __future__ import annotations

import numpy as np

from workflows.figures.style import SMALL, plt, save
from workflows.run.output import RESULTS, read_csv

REJECTED_COLOR = "0.85"


def table_path():
    return RESULTS / "atlas" / "atlas.csv"


def load() -> tuple[list[dict], dict]:
    """The atlas rows and the grid: sorted B/A, t/A and θ values."""
    rows = read_csv(table_path())
    grid = {k: sorted({float(r[k]) for r in rows}) for k in ("B_over_A", "t_over_A", "theta_deg")}
    return rows, grid


def value(row: dict, key: str) -> float:
    v = row.get(key, "")
    return float("nan") if v in ("", None) or isinstance(v, str) else float(v)


def traced(row: dict) -> bool:
    return row.get("dofs") not in ("", None)


def field(rows: list[dict], grid: dict, theta: float, fn) -> np.ndarray:
    """fn(row) on the (t/A, B/A) grid at opening angle θ (NaN where there is no row)."""
    out = np.full((len(grid["t_over_A"]), len(grid["B_over_A"])), np.nan)
    for r in rows:
        if float(r["theta_deg"]) == theta:
            i, j = grid["t_over_A"].index(float(r["t_over_A"])), grid["B_over_A"].index(float(r["B_over_A"]))
            out[i, j] = fn(r)
    return out


def edges(centres: list[float]) -> np.ndarray:
    c = np.asarray(centres, float)
    mid = 0.5 * (c[1:] + c[:-1])
    return np.concatenate([[c[0] - (mid[0] - c[0])], mid, [c[-1] + (c[-1] - mid[-1])]])


OVERLAP = 0.5    # a label is dropped when half of it (or of an earlier one) lies under the other


def _covered(a, b) -> float:
    """The share of the smaller of two boxes (display coordinates) that lies inside the other: a
    rotated label's box is larger than its text, so a corner touching is not yet an overlap."""
    w = min(a.x1, b.x1) - max(a.x0, b.x0)
    h = min(a.y1, b.y1) - max(a.y0, b.y0)
    if w <= 0 or h <= 0:
        return 0.0
    return w * h / max(min(a.width * a.height, b.width * b.height), 1e-12)


def labelled_contours(ax, contours, **label_kwargs):
    """contours() (the ContourSet of ax.contour(...)) labelled by clabel, without labels on top of
    one another: where two levels squeeze into one cell (16 and 32 kPa at θ = 45°, t/A ≥ 0.2)
    clabel puts both in the same place. Where that happens, a label that overlaps one before it
    is dropped and the set is drawn again with the others at the places clabel chose (inline:
    its lines break only where a label is)."""
    cs = contours()
    texts = ax.clabel(cs, **label_kwargs)
    renderer = ax.figure.canvas.get_renderer()
    kept, boxes = [], []
    for text in texts:
        box = text.get_window_extent(renderer)
        if not any(_covered(box, b) > OVERLAP for b in boxes):
            kept.append(text.get_position())
            boxes.append(box)
    if len(kept) == len(texts):
        return cs
    cs.remove()        # with its labels
    cs = contours()
    ax.clabel(cs, manual=kept, **label_kwargs)
    return cs


def panels(grid: dict, rows_of_panels: int = 1, height: float = 3.1, title: bool = True):
    """A figure with one column per θ (and `rows_of_panels` rows), shared axes."""
    n = len(grid["theta_deg"])
    fig, axes = plt.subplots(rows_of_panels, n, figsize=(2.75 * n + 1.2, height * rows_of_panels), sharex=True,
                             sharey=True, squeeze=False)
    for k, th in enumerate(grid["theta_deg"]):
        if title:
            axes[0, k].set_title(f"θ = {th:g}°")
        for ax in axes[:, k]:
            ax.grid(False)
        axes[-1, k].set_xlabel("B/A")
    for ax in axes[:, 0]:
        ax.set_ylabel("t/A")
    return fig, axes


def has_pcr(row: dict) -> bool:
    """A pressure maximum was located on the path."""
    return np.isfinite(value(row, "p_cr_kPa"))


def mark(ax, rows: list[dict], grid: dict, theta: float, paths: bool = True) -> None:
    """Grey cells for rejected domes (× the thesis' constraints), a star on each specimen, a cross
    on a case that failed to run, a small ring where the path turned back after its pressure
    maximum (left_snap_branch: the path was cut there) and a small triangle where the path
    failed after P_cr (its post-snap numbers are partial); `paths=False` leaves those two out."""
    bx, ty = edges(grid["B_over_A"]), edges(grid["t_over_A"])
    for r in rows:
        if float(r["theta_deg"]) != theta:
            continue
        j, i = grid["B_over_A"].index(float(r["B_over_A"])), grid["t_over_A"].index(float(r["t_over_A"]))
        x, y = float(r["B_over_A"]), float(r["t_over_A"])
        if r["status"] == "rejected":
            ax.add_patch(plt.Rectangle((bx[j], ty[i]), bx[j + 1] - bx[j], ty[i + 1] - ty[i], facecolor=REJECTED_COLOR,
                                       edgecolor="0.6", hatch="xx", lw=0))
        elif not traced(r):
            ax.plot(x, y, "kx", ms=7, mew=1.5)
        elif paths and r["status"] == "left_snap_branch":
            ax.plot(x, y, "o", mfc="none", mec="k", ms=4, mew=0.8, zorder=4)
        elif paths and r["status"] == "failed":
            ax.plot(x, y, "v", mfc="none", mec="k", ms=4, mew=0.8, zorder=4)
        if r.get("specimen"):
            ax.plot(x, y, "*", color="w", ms=13, mec="k", mew=0.8, zorder=5)
            ax.annotate(r["specimen"], (x, y), xytext=(0, 7), textcoords="offset points", ha="center",
                        fontsize=SMALL, zorder=6)
    ax.set_xlim(bx[0], bx[-1])
    ax.set_ylim(ty[0], ty[-1])


def cell_mesh(ax, grid: dict, values: np.ndarray, **kw):
    return ax.pcolormesh(edges(grid["B_over_A"]), edges(grid["t_over_A"]), np.ma.masked_invalid(values), **kw)


def legend_note(paths: bool = True) -> str:
    note = "grey ×: rejected by the thesis' constraints (A.27, base plane); ★: the thesis' specimens"
    if not paths:
        return note
    return (note + "; small ○: the path was cut where it turned back after P$_{cr}$ (left_snap_branch); "
            "small ▽: the path failed after P$_{cr}$")


def finish(fig, name: str, title: str, paths: bool | None = True, sources: tuple = ()) -> None:
    """Title the figure (with the key of the marks; paths as in `mark`, None: no key) and save it
    as results/atlas/<name>.png, naming the table (and `sources`) as its data."""
    fig.suptitle(title + ("" if paths is None else "\n" + legend_note(paths)), fontsize=SMALL + 1)
    save(fig, RESULTS / "atlas" / f"{name}.png", [table_path(), *sources])
