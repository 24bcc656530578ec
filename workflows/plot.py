"""Plot the runs you made, overlaid, to a file you name.

    python -m workflows.plot RUN_DIR [RUN_DIR …] -o FILE [--x COLUMN] [--y COLUMN[,COLUMN…]] [--label NAME …]

A RUN_DIR is a folder a workflow wrote (its --out, or a case under results/), or one of its CSV
files. What is drawn depends on what the folder holds:

    path.csv (snap_through, dome_3d_check)   the P–ΔV path: p (kPa) against ΔV (ml), P_cr marked
                                             (summary.json), where the path ended and why
    path.csv (sphere_inflation)              p/μ against the inner stretch λ_a
    timeseries.csv (unfolding, dynamic_snap) the signals against time: the rim displacements of
                                             the unfolding, or the pole displacement and the
                                             pressure of a dynamic snap, one panel each

Runs of different kinds get panels of their own. --x/--y choose other columns of the CSV (one
panel per --y column); the legend names each run by its folder, or by --label. The file's suffix
picks the format (.png, .pdf, .svg).

Examples:
    python -m workflows.snap_through --specimen B22 --out runs/b22 --energy mooney_rivlin
    python -m workflows.plot results/snap_through/B22 runs/b22 -o b22_vs_mr.png
    python -m workflows.plot results/unfolding/paper results/unfolding/clamped -o collapse.pdf
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from parameters import ParameterError
from workflows.run.cli import Parser, run_cli
from workflows.run.output import read_csv

# (file, the columns that identify the kind, x, default y columns, axis labels)
KINDS = [
    ("path.csv", {"dV_ml", "p_kPa"}, "dV_ml", ["p_kPa"]),
    ("path.csv", {"lambda_a_fe", "p"}, "lambda_a_fe", ["p"]),
    ("timeseries.csv", {"t", "rim_u_theta", "rim_u_R_inner"}, "t", ["rim_u_theta", "rim_u_R_inner"]),
    ("timeseries.csv", {"t_s", "pole_uz_mm", "p_kPa"}, "t_s", ["pole_uz_mm", "p_kPa"]),
]
LABELS = {"dV_ml": "cavity volume change ΔV (ml)", "p_kPa": "cavity pressure p (kPa)", "p": "pressure p / μ",
          "lambda_a_fe": "inner stretch λ$_a$", "t": "t (units of γ)", "t_s": "t (s)",
          "rim_u_theta": "rim meridional displacement u$_Θ$ (mean, units of R$_I$)",
          "rim_u_R_inner": "radial displacement at (R$_I$, Θ$_{op}$) (units of R$_I$)",
          "pole_uz_mm": "outer pole u$_z$ (mm)", "pole_depth": "pole depth below the base plane / height",
          "min_J": "smallest det F", "s": "arc length s"}


@dataclass
class Run:
    label: str
    csv: Path
    x: str
    ys: list[str]
    rows: list[dict]
    summary: dict = field(default_factory=dict)

    @property
    def kind(self) -> tuple[str, ...]:
        return (self.x, *self.ys)


def load_run(path: str, label: str | None, x: str | None, ys: list[str] | None) -> Run:
    p = Path(path)
    if p.is_dir():
        found = [p / name for name in ("path.csv", "timeseries.csv") if (p / name).exists()]
        if not found:
            raise ParameterError("RUN_DIR", path, "a folder with a path.csv or timeseries.csv (a workflow's --out)",
                                 "plot")
        csv = found[0]
    elif p.suffix == ".csv" and p.exists():
        csv = p
    else:
        raise ParameterError("RUN_DIR", path, "an existing run folder or CSV file", "plot")
    rows = read_csv(csv)
    if not rows:
        raise ParameterError("RUN_DIR", path, "a run with at least one recorded state", "plot")
    columns = set(rows[0])
    kx, kys = next(((kx, kys) for name, need, kx, kys in KINDS if name == csv.name and need <= columns),
                   (list(rows[0])[0], [c for c in list(rows[0])[1:2]]))
    x = x or kx
    ys = ys or kys
    for c in [x, *ys]:
        if c not in columns:
            raise ParameterError("--x/--y", c, f"a column of {csv}: " + ", ".join(rows[0]), "plot")
    summary = {}
    if (csv.parent / "summary.json").exists():
        summary = json.loads((csv.parent / "summary.json").read_text())
    name = label or (csv.parent.name if csv.parent.name not in ("", ".") else csv.stem)
    return Run(name, csv, x, list(ys), rows, summary)


def draw(runs: list[Run]):
    from workflows.figures.style import plt

    kinds = list(dict.fromkeys(r.kind for r in runs))
    panels = [(kind, y) for kind in kinds for y in kind[1:]]
    fig, axes = plt.subplots(1, len(panels), figsize=(5.2 * len(panels), 4.2), squeeze=False)
    for ax, (kind, y) in zip(axes[0], panels):
        x = kind[0]
        for i, run in enumerate(r for r in runs if r.kind == kind):
            c = f"C{i % 10}"
            # (the unfolding's energies are in every 10th row: the empty cells between are skipped)
            xs = [row[x] for row in run.rows if row[x] != "" and row[y] != ""]
            vs = [row[y] for row in run.rows if row[x] != "" and row[y] != ""]
            if x == "dV_ml" and y == "p_kPa":   # paths start at the unloaded state
                xs, vs = [0.0] + xs, [0.0] + vs
            ax.plot(xs, vs, "-", color=c, lw=1.4, label=run.label)
            mark_path(ax, run, x, y, c)
        ax.set_xlabel(LABELS.get(x, x))
        ax.set_ylabel(LABELS.get(y, y))
        ax.legend(loc="best")
    return fig


def mark_path(ax, run: Run, x: str, y: str, color: str) -> None:
    """P_cr and the path's end (when it did not end as planned) on a P–ΔV panel."""
    s = run.summary
    if not (x == "dV_ml" and y == "p_kPa") or not s:
        return
    cp = s.get("critical_points") or {}
    if cp.get("p_cr_kPa") is not None:
        ax.plot(cp["dV_cr_ml"], cp["p_cr_kPa"], "o", color=color, ms=5)
        ax.annotate(f"P$_{{cr}}$ = {cp['p_cr_kPa']:.3f}", (cp["dV_cr_ml"], cp["p_cr_kPa"]), xytext=(5, 5),
                    textcoords="offset points", fontsize=8, color=color)
    if s.get("status") not in (None, "complete"):
        end = run.rows[-1]
        ax.plot(end[x], end[y], "x", color=color, ms=8, mew=2)
        ax.annotate(s["status"], (end[x], end[y]), xytext=(5, -12), textcoords="offset points", fontsize=8,
                    color=color)


def plan(argv=None):
    """The validated command line (nothing read or drawn)."""
    parser = Parser("python -m workflows.plot", __doc__)
    parser.add_argument("runs", nargs="+", metavar="RUN_DIR", help="run folders (or their CSV files)")
    parser.add_argument("-o", "--output", required=True, type=Path, metavar="FILE",
                        help="the figure to write (.png, .pdf or .svg)")
    parser.add_argument("--x", help="the column on the x axis (default: by kind)")
    parser.add_argument("--y", help="the column(s) on the y axis, comma-separated: one panel each")
    parser.add_argument("--label", action="append", help="a legend name per run, in order (repeatable)")
    args = parser.parse(argv)
    if args.output.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise ParameterError("output", str(args.output), "a .png, .pdf or .svg file")
    from workflows.figures.style import check_output

    check_output(args.output, is_file=True)     # (inside container/run, /tmp and ~ vanish with it)
    if args.label and len(args.label) != len(args.runs):
        raise ParameterError("label", f"{len(args.label)} labels", f"one per run ({len(args.runs)})")
    return args


def main(argv=None) -> None:
    args = plan(argv)
    labels = args.label or [None] * len(args.runs)
    ys = args.y.split(",") if args.y else None
    runs = [load_run(r, lab, args.x, ys) for r, lab in zip(args.runs, labels)]
    from workflows.figures.style import save

    save(draw(runs), args.output, [r.csv for r in runs])


if __name__ == "__main__":
    run_cli(main)
