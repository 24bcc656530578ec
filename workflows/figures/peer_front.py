"""Figure: speed against accuracy of the domes' critical points, ours beside dolfiny's Crisfield
and PETSc's SNESNEWTONAL on the same meshes and forms (workflows.benchmarks.peer_benchmark) — per dome, the
traced paths (ours at its defaults, the peers at h = 1.6 and our default Newton tolerance), then
the error of P_cr and of ΔV at P_cr against the path's wall time, every point a real run to the
stop depth: the peers' runs joined per Newton tolerance (solid: our default, dashed and dotted:
looser), labelled with h at the tightest; runs that failed are crosses on the top edge. The
title of each column gives the smallest ratio of the peers' fastest run to ours at an accuracy
the peer reaches, and in brackets over the accuracies of 1e-3 or finer only.

Reads results/benchmarks/peers/{front.csv, paths.csv, summary.json}; writes
results/benchmarks/peer_front.png.
"""

from __future__ import annotations

from workflows.figures.style import figure_cli, plt, save
from workflows.run.output import RESULTS, read_csv, read_json

DIR = RESULTS / "benchmarks" / "peers"
SOLVERS = {"ours": ("C0", "o", "ours (adaptive step; extrema solved for or by Hermite)"),
           "dolfiny Crisfield": ("C1", "s", "dolfiny 0.9 Crisfield (fixed h)"),
           "PETSc SNESNEWTONAL": ("C2", "^", "PETSc 3.22 SNESNEWTONAL (fixed h)")}
ERRORS = {"p_cr_kPa": "relative error of P$_{cr}$", "dV_cr_ml": "relative error of ΔV at P$_{cr}$"}
FAILED_Y = 3e-1         # where a failed run is drawn
FLOOR = 1e-13           # errors below this are drawn at it
PATH_H = 1.6
LINES = ("-", "--", ":")   # the peers' Newton tolerances, tightest first


def _traced(paths: list[dict], case: str, solver: str) -> list[dict]:
    """The points of ours at its defaults, or of a peer at h = PATH_H and its tightest Newton tolerance."""
    mine = [p for p in paths if p["case"] == case and p["solver"] == solver]
    if solver == "ours":
        return [p for p in mine if p["config"] == "defaults"]
    mine = [p for p in mine if p["h"] == PATH_H and p["newton_tolerance"] != ""]
    tightest = min((p["newton_tolerance"] for p in mine), default=None)
    return [p for p in mine if p["newton_tolerance"] == tightest]


def _paths(ax, paths: list[dict], case: str) -> None:
    for solver, (color, marker, label) in SOLVERS.items():
        pts = _traced(paths, case, solver)
        if pts:
            ax.plot([p["dV_ml"] for p in pts], [p["p_kPa"] for p in pts], "-", color=color, marker=marker,
                    ms=3.5, lw=0.8, mfc="none" if solver != "ours" else color,
                    label=f"{label.split(' (')[0]}{'' if solver == 'ours' else f' h = {PATH_H}'}: {len(pts) - 1} steps")
    ax.set_xlabel("ΔV (ml)")
    ax.set_ylabel("p (kPa)")
    ax.legend(fontsize=8, loc="lower right")


def line_styles(rows: list[dict]) -> dict[float, str]:
    """The line style of each Newton tolerance the peers ran at, tightest first (one map for the
    curves of every panel and for the legend)."""
    tolerances = sorted({r["newton_tolerance"] for r in rows if r.get("newton_tolerance", "") != ""})
    return {t: LINES[min(i, len(LINES) - 1)] for i, t in enumerate(tolerances)}


def _front(ax, rows: list[dict], case: str, key: str, styles: dict[float, str]) -> None:
    tightest = min(styles, default=None)
    for solver, (color, marker, label) in SOLVERS.items():
        sel = [r for r in rows if r["case"] == case and r["solver"] == solver
               and r.get("inner", "") in ("", "displacement") and r.get("correction", "") in ("", "exact")]
        ok = [r for r in sel if r["ended"] == "pole_below_base" and r[f"error_{key}"] != ""]
        # ours: the points of its front; a peer: one curve per Newton tolerance, the tightest labelled with h
        groups = [(None, ok, "none")] if solver == "ours" else \
            [(t, [r for r in ok if r.get("newton_tolerance") == t], ls) for t, ls in styles.items()]
        for tol, runs, ls in groups:
            runs = sorted(runs, key=lambda r: r["path_wall_s"])
            main_curve = tol in (None, tightest)
            ax.loglog([r["path_wall_s"] for r in runs], [max(r[f"error_{key}"], FLOOR) for r in runs], marker,
                      color=color, ms=5.5 if main_curve else 4.0, ls=ls, lw=0.6, mfc=color if main_curve else "none",
                      label=label if main_curve and runs else None)
            if tol is None or not main_curve:
                continue
            # the two peers' runs at one h often lie together: one labels above its point, the other below
            offset = (3, -10) if solver == "PETSc SNESNEWTONAL" else (3, 3)
            for r in runs:
                ax.annotate(r["config"].replace("h = ", ""), (r["path_wall_s"], max(r[f"error_{key}"], FLOOR)),
                            fontsize=8, color=color, xytext=offset, textcoords="offset points",
                            # legible where the other tolerances' curves pass under the label
                            bbox={"boxstyle": "round,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.75})
        bad = [r for r in sel if r["ended"] != "pole_below_base"]
        ax.plot([r["path_wall_s"] for r in bad], [FAILED_Y] * len(bad), "x", color=color, ms=7, mew=1.5)
    ax.set_ylim(FLOOR / 3, 1.0)
    ax.set_xlabel("wall time of the path (s)")
    ax.set_ylabel(ERRORS[key])


def _ratio_line(peer: str, entry: dict) -> str:
    """A peer's smallest ratio at every accuracy it reaches, and at the fine ones only."""
    name = peer.split()[-1]
    if not entry["min_ratio"]:
        return f"{name}: —"
    fine = entry.get("min_ratio_accurate")
    return f"{name} ≥ {entry['min_ratio']:.1f}×" + (
        f" (errors ≤ {entry['accurate_means_errors_at_most']:g}: ≥ {fine:.1f}×)" if fine else "")


def main() -> None:
    rows, paths = read_csv(DIR / "front.csv"), read_csv(DIR / "paths.csv")
    summary = read_json(DIR / "summary.json")
    cases = list(summary["domes"])
    styles = line_styles(rows)
    fig, axes = plt.subplots(3, len(cases), figsize=(4.6 * len(cases), 11), squeeze=False)
    for j, case in enumerate(cases):
        d = summary["domes"][case]
        ratios = "\n".join(_ratio_line(p, d[p]) for p in ("dolfiny Crisfield", "PETSc SNESNEWTONAL"))
        axes[0, j].set_title(f"{case}: peer's fastest / ours at its accuracy\n{ratios}", fontsize=9)
        _paths(axes[0, j], paths, case)
        for i, key in enumerate(ERRORS, start=1):
            _front(axes[i, j], rows, case, key, styles)
    axes[1, 0].plot([], [], "x", color="0.3", ms=7, mew=1.5, label="failed before the stop depth (drawn at the top)")
    for tol, ls in styles.items():
        axes[1, 0].plot([], [], ls=ls, color="0.3", lw=0.8, label=f"peer at Newton {tol:g}")
    axes[1, 0].legend(fontsize=8, loc="lower left")
    save(fig, RESULTS / "benchmarks" / "peer_front.png", [DIR / "front.csv", DIR / "paths.csv", DIR / "summary.json"])


if __name__ == "__main__":
    figure_cli(main, __doc__)
