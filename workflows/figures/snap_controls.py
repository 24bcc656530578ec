"""Figure: pressure control, volume control and arc length on the B = 26 dome, as real runs:
pressure control stops at the pressure maximum, volume control at the volume maximum
(snap-back), arc length passes both (the thesis' schematic Fig 2.4/2.5 made real).

Reads results/snap_through/{B26,B26_pressure,B26_volume}/; writes
results/snap_through/controls_B26.png.
"""

from __future__ import annotations

from workflows.figures.snap_paths import dense_path, load
from workflows.figures.style import figure_cli, plt, save
from workflows.run.output import RESULTS


def main(case: str = "B26") -> None:
    fig, ax = plt.subplots(figsize=(7.6, 5.0))
    rows, s, d = load(case)
    sources = [d / "path.csv"]
    path = dense_path(rows)
    ax.plot(path["dV_ml"], path["p_kPa"], "-", color="0.55", lw=2.5,
            label="arc length: the whole path", zorder=1)
    styles = {"pressure": ("C3", "o", "pressure control"), "volume": ("C0", "s", "volume control")}
    for control, (col, mk, label) in styles.items():
        rows_c, s_c, d_c = load(f"{case}_{control}")
        sources.append(d_c / "path.csv")
        V, P = [r["dV_ml"] for r in rows_c], [r["p_kPa"] for r in rows_c]
        ax.plot(V, P, mk, color=col, ms=3.5, mfc="none", label=f"{label}: {len(rows_c)} steps", zorder=3)
        ax.plot(V[-1], P[-1], "x", color=col, ms=10, mew=2, zorder=4)
        why = "pressure maximum" if control == "pressure" else "volume maximum"
        ax.annotate(f"{label} stops at the {why}\n(step below {s_c['diagnosis']['step_min']:g}: "
                    f"{s_c['diagnosis']['last_reason']})", (V[-1], P[-1]), textcoords="axes fraction",
                    # the right half of the plane below P_cr is empty: the texts go there
                    xytext=(0.5, 0.8 if control == "pressure" else 0.64), fontsize=8,
                    color=col, arrowprops={"arrowstyle": "->", "color": col, "lw": 0.6})
    cp = s["critical_points"]
    # what the experiment does at the limit points: a dynamic jump
    ax.annotate("", xy=(6.6, cp["p_cr_kPa"]), xytext=(cp["dV_cr_ml"], cp["p_cr_kPa"]),
                arrowprops={"arrowstyle": "->", "color": "C3", "ls": "--", "lw": 0.8})
    ax.text(5.0, cp["p_cr_kPa"] + 0.25, "snap-through (pressure held)", color="C3", fontsize=8)
    if cp["snap_back"]:
        ax.annotate("", xy=(cp["dV_volume_max_ml"], 2.3), xytext=(cp["dV_volume_max_ml"], cp["p_at_volume_max_kPa"]),
                    arrowprops={"arrowstyle": "->", "color": "C0", "ls": "--", "lw": 0.8})
        ax.text(cp["dV_volume_max_ml"] + 0.1, 4.5, "snap-back\n(volume held)", color="C0", fontsize=8)
    ax.set_xlabel("cavity volume change ΔV (ml)")
    ax.set_ylabel("pressure p (kPa)")
    ax.set_title(f"{case.replace('B', 'B = ')} mm dome: three controls, the same equilibria", )
    ax.legend(loc="lower right")
    ax.set_xlim(left=0)
    save(fig, RESULTS / "snap_through" / f"controls_{case}.png", sources)


if __name__ == "__main__":
    figure_cli(main, __doc__, cases=("case", "B26", "the specimen whose three control runs are drawn"))
