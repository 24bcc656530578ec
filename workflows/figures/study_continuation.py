"""Figure: what each setting of the path follower costs and what it gets right — one panel per
setting swept around the defaults (workflows.studies.continuation): the Newton iterations of the
whole path (bars: the thesis' three domes stacked; the coarse B = 22 mesh of the tests as a
diamond) and the worst relative error of any critical point of any dome (line, right axis,
against the fine references). The default is the darker bar; hatched bars fail the choice rule
(a run that did not complete, or an error above 1e-5).

Reads results/studies/continuation/{runs.csv, summary.json}; writes results/studies/continuation.png.
"""

from __future__ import annotations

from workflows.figures.style import figure_cli, plt, save
from workflows.run.output import RESULTS, read_csv, read_json

DIR = RESULTS / "studies" / "continuation"
DOMES = ("B18", "B22", "B26")
COLORS = {"B18": "C0", "B22": "C1", "B26": "C2"}
TITLES = {"path_tolerance": "path tolerance (predictor error / step)", "turn_deg": "turn per step (°)",
          "step_max": "largest step (scaled arc length)", "tolerance": "Newton tolerance (× f_ref)",
          "predictor": "predictor", "psi": "ψ (weight of |Δu|)", "step": "first step",
          "locate_extrema": "extrema solved for"}


def main() -> None:
    rows = read_csv(DIR / "runs.csv")
    summary = read_json(DIR / "summary.json")
    choice, limit = summary["choice"], summary["admissible_error"]
    fig, axes = plt.subplots(2, 4, figsize=(13, 6.2))
    for ax, (name, c) in zip(axes.flat, choice.items()):
        labels = [str(x["value"]) for x in c["candidates"]]
        errors = []
        for i, cand in enumerate(c["candidates"]):
            sel = [r for r in rows if (r["setting"] == name and str(r["value"]) == str(cand["value"]))
                   or (r["setting"] == "default" and str(cand["value"]) == str(c["default"]))]
            bottom = 0
            is_default = str(cand["value"]) == str(c["default"])
            for dome in DOMES:
                its = sum(r["newton_its"] for r in sel if r["case"] == dome)
                ax.bar(i, its, bottom=bottom, color=COLORS[dome], alpha=0.95 if is_default else 0.45,
                       hatch=None if cand["admissible"] else "///", edgecolor="k" if is_default else "0.35",
                       linewidth=1.0 if is_default else 0.0,
                       label=dome if (i == 0 and ax is axes.flat[0]) else None)
                bottom += its
            coarse = [r["newton_its"] for r in sel if r["case"] == "B22_coarse"]
            if coarse:
                ax.plot(i, coarse[0], "kD", ms=4, label="B22, 1×12 mesh" if (i == 0 and ax is axes.flat[0]) else None)
            errors.append(max((r["max_error"] for r in sel if r["max_error"] != ""), default=None))
        ax.set_xticks(range(len(labels)), labels)
        ax.set_title(TITLES.get(name, name), fontsize=9)
        ax.set_ylabel("Newton iterations (path)" if ax in axes[:, 0] else "")
        twin = ax.twinx()
        twin.semilogy(range(len(labels)), [e if e else float("nan") for e in errors], "k.-", lw=0.8)
        twin.axhline(limit, color="r", lw=0.6, ls=":")
        twin.set_ylim(1e-13, 1e-1)
        twin.grid(False)
        if ax in axes[:, -1]:
            twin.set_ylabel("worst error of a critical point")
        else:
            twin.set_yticklabels([])
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=4, fontsize=9)
    fig.suptitle("Path-follower settings, one at a time around the defaults (darker bar): Newton iterations "
                 f"to the stop depth and the worst critical-point error (red: the {limit:g} limit)", fontsize=10)
    save(fig, RESULTS / "studies" / "continuation.png", [DIR / "runs.csv", DIR / "summary.json"])


if __name__ == "__main__":
    figure_cli(main, __doc__)
