"""Figure: the energy a pressure-held snap releases, ∫ (P_cr − p) dV from the limit point along
the path until it regains P_cr (the drop of U − P_cr V between the two equal-pressure states), for
each specimen; where the traced path ends first (the pole below the base plane), the bar is the
part up to the stop depth — a lower bound — and is hatched.

Reads results/snap_through/{B18,B22,B26}/; writes results/snap_through/energy_released.png.
"""

from __future__ import annotations

import numpy as np

from parameters.published import SPECIMENS
from workflows.figures.snap_paths import COLORS, dense_path, load
from workflows.figures.style import figure_cli, plt, save
from workflows.run.output import RESULTS, read_json


def main() -> None:
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.3), gridspec_kw={"width_ratios": [1.4, 1]})
    sources = []
    energies = []
    for case in SPECIMENS:
        rows, s, d = load(case)
        sources += [d / "summary.json", d / "path.csv", d / "meta.json"]
        cp = s["critical_points"]
        stop_depth = read_json(d / "meta.json")["parameters"]["stop_depth"]
        path = dense_path(rows)
        V, P = path["dV_ml"], path["p_kPa"]
        ax.plot(V, P, "-", color=COLORS[case], lw=1.4, label=case.replace("B", "B = ") + " mm")
        # the area the bar measures: from P_cr to where p regains it, or to the stop depth
        after = path["s"] > cp["s_cr"]
        Va = np.concatenate([[cp["dV_cr_ml"]], V[after]])
        Pa = np.concatenate([[cp["p_cr_kPa"]], P[after]])
        deep = np.concatenate([[False], path["pole_depth"][after] >= stop_depth])
        regained = np.flatnonzero(Pa >= cp["p_cr_kPa"])
        ends = [regained[1] + 1] if len(regained) > 1 else []
        ends += [int(np.argmax(deep)) + 1] if deep.any() else []
        stop = min(ends, default=len(Va))
        # the region between the path and the line p = P_cr, closed along that line: its signed area is
        # ∫ (P_cr − p) dV (a snap-back loop, traversed back in ΔV, counts negative: it is not filled twice)
        ax.fill(np.concatenate([Va[:stop], [Va[stop - 1]]]), np.concatenate([Pa[:stop], [cp["p_cr_kPa"]]]),
                color=COLORS[case], alpha=0.25, lw=0)
        ax.plot([cp["dV_cr_ml"], Va[stop - 1]], [cp["p_cr_kPa"]] * 2, ":", color=COLORS[case], lw=0.8)
        if s["energy_released_mJ"] is not None:   # not reported when the path left the snap branch
            energies.append((case, s["energy_released_mJ"], s["energy_complete"]))
    ax.set_xlabel("ΔV (ml)")
    ax.set_ylabel("p (kPa)")
    ax.set_title("area between P$_{cr}$ (dotted) and the path after the snap (1 kPa·ml = 1 mJ)")
    ax.legend(loc="lower right")   # below the paths: the region above them is the area
    x = np.arange(len(energies))
    bx.bar(x, [e[1] for e in energies], color=[COLORS[e[0]] for e in energies],
           hatch=[None if e[2] else "//" for e in energies], edgecolor="k", lw=0.4)
    for i, e in enumerate(energies):
        bx.annotate(f"{e[1]:.1f}{'' if e[2] else ' (≥)'}", (i, e[1]), xytext=(0, 2), textcoords="offset points",
                    ha="center", va="bottom", fontsize=8)
    if energies:   # room above the tallest bar for its label
        bx.set_ylim(0, 1.08 * max(e[1] for e in energies))
    bx.set_xticks(x, [e[0].replace("B", "B = ") for e in energies])
    bx.set_ylabel("energy released at a pressure-held snap (mJ)")
    bx.set_title("hatched: up to the stop depth, before regaining P$_{cr}$ (lower bound)")
    save(fig, RESULTS / "snap_through" / "energy_released.png", sources)


if __name__ == "__main__":
    figure_cli(main, __doc__)
