"""Figure: wall time of each benchmarked run against its target and against the floor (one
assembly + one LU solve of the same system).

Reads results/benchmarks/{snap_through,unfolding}.json; writes results/benchmarks/bench.png.
"""

from __future__ import annotations

import json

from workflows.figures.style import plt, save
from workflows.output import RESULTS


def main() -> None:
    d = RESULTS / "benchmarks"
    with open(d / "snap_through.json") as fh:
        snap = json.load(fh)
    with open(d / "unfolding.json") as fh:
        unf = json.load(fh)
    labels = [r["case"] for r in snap["specimens"]] + ["unfolding"]
    walls = [r["wall_s"] for r in snap["specimens"]] + [unf["wall_s"]]
    floors = [r["floor_assemble_plus_lu_s"] for r in snap["specimens"]] + [unf["floor_assemble_plus_lu_s"]]
    steps = [r["steps"] for r in snap["specimens"]] + [unf["steps"]]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 3.6))
    ax.bar(labels, walls, color=["C0"] * 3 + ["C1"])
    ax.axhline(snap["targets"]["B22_s"], color="C0", ls=":", label="target B22: 4 s")
    ax.axhline(unf["target_s"], color="C1", ls=":", label=f"target unfolding: {unf['target_s']:g} s")
    for i, (w, n) in enumerate(zip(walls, steps)):
        ax.text(i, w, f"{w:.2f} s\n{n} steps", ha="center", va="bottom", fontsize=7)
    ax.set_ylabel("wall time, warm, 1 core (s)")
    ax.set_title(f"full runs (all three domes {snap['all_three_s']:.1f} s; target 15 s)", fontsize=9)
    ax.legend(fontsize=7)
    bx.bar(labels, [w / f for w, f in zip(walls, floors)], color="0.5")
    for i, (w, f, n) in enumerate(zip(walls, floors, steps)):
        bx.text(i, w / f, f"{w / f:.0f}× floor\n({w / f / n:.1f}× per step)", ha="center", va="bottom", fontsize=7)
    bx.set_ylabel("wall time / (one assembly + one LU solve)")
    bx.set_title("ours against the bare floor of the same system", fontsize=9)
    save(fig, d / "bench.png", [d / "snap_through.json", d / "unfolding.json"])


if __name__ == "__main__":
    main()
