"""Figure: the benchmarks (workflows.benchmarks.bench) — the domes' paths and the unfolding run against their
targets, each path's Newton iterations and factorisations, the time per Newton iteration against
the floor (one assembly + one LU solve of the same system, timed in the same run), and where one
B = 22 path spends its time.

Reads results/benchmarks/{snap_through,unfolding,profile_B22}.json; writes results/benchmarks/bench.png.
"""

from __future__ import annotations

from workflows.figures.style import figure_cli, plt, save
from workflows.run.output import RESULTS, read_json

DIR = RESULTS / "benchmarks"


def main() -> None:
    snap, unf, prof = (read_json(DIR / f"{n}.json") for n in ("snap_through", "unfolding", "profile_B22"))
    rows, targets = snap["specimens"], snap["targets"]
    labels = [r["case"] for r in rows]
    fig, axes = plt.subplots(1, 4, figsize=(15, 3.8), gridspec_kw={"width_ratios": [1.3, 1, 1, 1.1]})
    ax = axes[0]
    x = range(len(rows) + 1)
    walls = [r["path_s"] for r in rows] + [unf["wall_s"]]
    ax.bar(x, walls, color=["C0"] * len(rows) + ["C1"])
    # each target over its own bar (zorder: in front of it)
    bar_targets = {labels.index("B22"): (targets["B22_path_s"], "C0:", f"B22 path target {targets['B22_path_s']} s"),
                   len(rows): (targets["unfolding_s"], "k:", f"unfolding target {targets['unfolding_s']} s")}
    for i, (t, style, label) in bar_targets.items():
        ax.plot([i - 0.4, i + 0.4], [t, t], style, zorder=3, label=label)
    top = 1.2 * max(walls + [t for t, _, _ in bar_targets.values()])
    for i, w in enumerate(walls):
        t = bar_targets.get(i, (None,))[0]
        # above the bar, or above its target line where the line would cross the label
        y = t + 0.01 * top if t is not None and 0.0 <= t - w < 0.06 * top else w
        ax.text(i, y, f"{w:.2f} s", ha="center", va="bottom", fontsize=8)
    ax.set_ylim(0, top)
    ax.set_xticks(list(x), labels + ["unfolding\n(whole run)"])
    ax.set_ylabel("wall time, warm, one core (s)")
    ax.set_title(f"dome paths: {snap['three_paths_s']:.2f} s for all three (target {targets['three_paths_s']} s)",
                 fontsize=9)
    ax.legend(fontsize=8, loc="upper left")
    bx = axes[1]
    w = 0.27
    for k, (key, color, name) in enumerate((("steps", "0.6", "steps"), ("newton_its", "C0", "Newton iterations"),
                                            ("factorisations", "C2", "LDLᵀ factorisations"))):
        bx.bar([i + (k - 1) * w for i in range(len(rows))], [r[key] for r in rows], w, color=color, label=name)
    i22 = labels.index("B22")          # the target is B22's: drawn over its group of bars
    bx.plot([i22 - 1.5 * w, i22 + 1.5 * w], [targets["B22_newton_its"]] * 2, color="C0", ls=":", lw=1.2)
    bx.text(i22, targets["B22_newton_its"], f"B22 target {targets['B22_newton_its']} its", fontsize=8,
            ha="center", va="bottom")
    bx.set_xticks(range(len(rows)), labels)
    bx.set_title("work per path (extrema solved for included)", fontsize=9)
    bx.legend(fontsize=8, loc="upper left")
    cx = axes[2]
    ratios = [r["time_per_iteration_over_floor"] for r in rows]
    cx.bar(labels, ratios, color="0.5")
    for i, (r, row) in enumerate(zip(ratios, rows)):
        cx.text(i, r, f"{r:.2f}×\n({1e3 * row['time_per_iteration_s']:.1f} ms)", ha="center", va="bottom", fontsize=8)
    cx.set_ylim(0, 1.3 * max(ratios))
    cx.set_ylabel("time per Newton iteration / floor")
    cx.set_title("one iteration against one assembly + LU", fontsize=9)
    dx = axes[3]
    shares = prof["shares"]
    dx.barh(list(shares), [100 * v for v in shares.values()], color=["C0", "C2", "C4", "0.6"])
    for i, (g, v) in enumerate(shares.items()):
        dx.text(100 * v, i, f" {100 * v:.0f} % ({prof['seconds'][g]:.3f} s)", va="center", fontsize=8)
    dx.set_xlim(0, 100)
    dx.invert_yaxis()
    dx.set_xlabel("share of the profiled B22 path (%)")
    dx.set_title(f"where a B22 path goes ({prof['newton_its']} its, profiled)", fontsize=9)
    save(fig, DIR / "bench.png", [DIR / "snap_through.json", DIR / "unfolding.json", DIR / "profile_B22.json"])


if __name__ == "__main__":
    figure_cli(main, __doc__)
