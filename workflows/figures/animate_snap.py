"""Animation: snap-through of the B = 22 dome — left the meridional section (filled between the
inner and outer surface, mirrored about the axis), right the P–ΔV path with a moving marker and
P_cr marked. Frames are interpolated evenly in the path's arc length s between the accepted
steps; the animation pauses at P_cr and at the end.

    python -m workflows.figures.animate_snap [B22]

Reads results/snap_through/B22/{meridians.npz,path.csv,summary.json}; writes
results/snap_through/snap_B22.gif (through workflows.figures.gif).
"""

from __future__ import annotations

import time

import numpy as np

from workflows.figures.gif import Blit, save_gif
from workflows.figures.snap_paths import COLORS, load
from workflows.figures.snap_render import section_outline
from workflows.figures.style import figure_cli, plt
from workflows.run.output import RESULTS, read_npz

FRAMES = 110             # interpolated frames along the path (plus the state at P_cr)
FRAME_MS = 60            # display time of a frame; the frame at P_cr and the last one are held longer
HOLD_MS = 1200
DPI = 100


def interpolate(s_nodes: np.ndarray, values: np.ndarray, s: float) -> np.ndarray:
    """Linear interpolation in s of per-step arrays values[k] (k = 0 … len(s_nodes) − 1)."""
    k = int(np.clip(np.searchsorted(s_nodes, s) - 1, 0, len(s_nodes) - 2))
    w = (s - s_nodes[k]) / (s_nodes[k + 1] - s_nodes[k])
    return (1 - w) * values[k] + w * values[k + 1]


def main(case: str = "B22") -> None:
    t0 = time.perf_counter()
    rows, summary, d = load(case)
    m = read_npz(d / "meridians.npz")
    outer, inner = m["outer"].astype(float), m["inner"].astype(float)
    # frame k of meridians.npz is accepted step k (0: the reference state)
    s_nodes = np.array([0.0] + [r["s"] for r in rows])
    V = np.array([0.0] + [r["dV_ml"] for r in rows])
    P = np.array([0.0] + [r["p_kPa"] for r in rows])
    assert len(s_nodes) == len(outer), "meridians.npz and path.csv disagree on the number of steps"
    cp = summary["critical_points"]
    s_cr = cp["s_cr"]
    samples = np.union1d(np.linspace(0.0, s_nodes[-1], FRAMES), [s_cr])

    color = COLORS.get(case, "#3182bd")
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9.6, 4.0), dpi=DPI, gridspec_kw={"width_ratios": [1.25, 1]})
    ref = section_outline(m["reference_outer"], m["reference_inner"])
    for sign in (1, -1):
        ax.plot(sign * ref[:, 0], ref[:, 1], "-", color="0.6", lw=0.7)
    halves = [ax.fill(sign * ref[:, 0], ref[:, 1], color=color, alpha=0.85, ec="k", lw=0.6)[0]
              for sign in (1, -1)]
    base = m["reference_outer"][-1, 1]
    ax.axhline(base, color="gray", lw=0.6, ls="--")
    ax.axvline(0.0, color="gray", lw=0.5, ls="-.")
    allx = np.concatenate([outer[..., 0].ravel(), inner[..., 0].ravel()])
    ally = np.concatenate([outer[..., 1].ravel(), inner[..., 1].ravel()])
    pad = 1.5
    ax.set_xlim(-allx.max() - pad, allx.max() + pad)
    ax.set_ylim(ally.min() - pad, ally.max() + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(f"{case.replace('B', 'B = ')} mm dome, clamped base (gray: reference, dashed: base plane)",
                 fontsize=8)

    bx.plot(V, P, "-", color="0.75", lw=1.2)
    traced, = bx.plot([], [], "-", color=color, lw=1.8)
    marker, = bx.plot([], [], "o", color=color, mec="k", ms=7, zorder=6)
    bx.plot(cp["dV_cr_ml"], cp["p_cr_kPa"], "o", color="crimson", ms=5, zorder=5)
    bx.axhline(cp["p_cr_kPa"], color="crimson", ls=":", lw=0.9)
    bx.annotate(f"P$_{{cr}}$ = {cp['p_cr_kPa']:.2f} kPa", (cp["dV_cr_ml"], cp["p_cr_kPa"]),
                textcoords="offset points", xytext=(6, 5), fontsize=8, color="crimson")
    bx.set_xlabel("cavity volume change ΔV (ml)")
    bx.set_ylabel("pressure p (kPa)")
    bx.set_title("arc-length path (neo-Hookean μ = 48 kPa)", fontsize=8)
    label = bx.text(0.97, 0.04, "", transform=bx.transAxes, ha="right", va="bottom", fontsize=8)
    blit = Blit(fig, [*halves, traced, marker, label])

    frames, durations = [], []
    for s in samples:
        sec = section_outline(interpolate(s_nodes, outer, s), interpolate(s_nodes, inner, s))
        for sign, half in zip((1, -1), halves):
            half.set_xy(np.column_stack([sign * sec[:, 0], sec[:, 1]]))
        at_cr = bool(np.isclose(s, s_cr))
        # at P_cr the located limit point itself (the path between steps is not linear there)
        if at_cr:
            v, p = cp["dV_cr_ml"], cp["p_cr_kPa"]
        else:
            v, p = interpolate(s_nodes, V, s), interpolate(s_nodes, P, s)
        upto = s_nodes < s
        traced.set_data(np.append(V[upto], v), np.append(P[upto], p))
        marker.set_data([v], [p])
        marker.set_color("crimson" if at_cr else color)
        label.set_text(("at P$_{cr}$: " if at_cr else "") + f"p = {p:.2f} kPa, ΔV = {v:.2f} ml")
        frames.append(blit.frame())
        durations.append(HOLD_MS if at_cr or s == samples[-1] else FRAME_MS)
    plt.close(fig)
    save_gif(frames, RESULTS / "snap_through" / f"snap_{case}.gif",
             [d / "meridians.npz", d / "path.csv", d / "summary.json"], durations)
    print(f"  {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    figure_cli(main, __doc__, cases=("case", "B22", "the dome case under results/snap_through/"), suffixes=(".gif",))
