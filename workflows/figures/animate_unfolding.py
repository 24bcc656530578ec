"""Animation: the opened shell (paper support) unfolding after its rim is released — left the
meridional section with the displacement magnified (the factor printed on the frame; strains
are ~1e−4), mirrored about the axis, the reference in gray; right the rim's displacements
against time with moving markers and the collapse times marked.

    python -m workflows.figures.animate_unfolding

Reads results/unfolding/paper/{frames.npz,timeseries.csv,summary.json} (frames.npz is written
by `python -m workflows.unfolding --frames 100`); writes results/unfolding/unfolding.gif.
"""

from __future__ import annotations

import math
import time

import numpy as np

from workflows.figures.animate_snap import DPI
from workflows.figures.gif import Blit, save_gif
from workflows.figures.snap_render import section_outline
from workflows.figures.style import figure_cli, plt
from workflows.figures.unfold_collapse import load
from workflows.run.output import RESULTS, read_npz

FRAME_MS = 80
HOLD_MS = 1200
SHOWN = 0.12             # the largest displacement drawn, as a fraction of the inner radius


def magnification(u_max: float, R: float) -> float:
    """The largest of 1, 2, 5 × 10^k that draws u_max as at most SHOWN · R."""
    target = SHOWN * R / u_max
    k = math.floor(math.log10(target))
    return max(f * 10.0**k for f in (1, 2, 5) if f * 10.0**k <= target)


def main(case: str = "paper") -> None:
    t0 = time.perf_counter()
    ts, summary, _modes, d = load(case)
    m = read_npz(d / "frames.npz")
    X_out, X_in = m["reference_outer"], m["reference_inner"]
    U_out, U_in, t_frames = m["u_outer"].astype(float), m["u_inner"].astype(float), m["t"]
    R_I = float(np.linalg.norm(X_in, axis=1).mean())
    scale = magnification(float(max(np.abs(U_out).max(), np.abs(U_in).max())), R_I)

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9.6, 4.4), dpi=DPI, gridspec_kw={"width_ratios": [1, 1.15]})
    ref = section_outline(X_out, X_in)
    for sign in (1, -1):
        ax.plot(sign * ref[:, 0], ref[:, 1], "-", color="0.6", lw=0.7)
    halves = [ax.fill(sign * ref[:, 0], ref[:, 1], color="#3182bd", ec="#08306b", lw=0.8)[0]
              for sign in (1, -1)]
    ax.axvline(0.0, color="gray", lw=0.5, ls="-.")
    lim = 1.0 + (X_out.max() - 1.0) + 1.5 * SHOWN * R_I
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.set_xlabel("r / R$_I$")
    ax.set_ylabel("z / R$_I$")
    ax.set_title("opened shell, rim released (gray: reference)", fontsize=8)
    ax.text(0.5, 0.53, f"displacement × {scale:g}", transform=ax.transAxes, ha="center", fontsize=9,
            color="crimson")
    clock = ax.text(0.5, 0.45, "", transform=ax.transAxes, ha="center", fontsize=9)

    t = np.array([r["t"] for r in ts])
    traces = {"rim_u_R_inner": ("C0", "u$_R$ at the inner rim corner", "t_star_radial", "t*$_{radial}$"),
              "rim_u_theta": ("C1", "rim mean u$_Θ$", "t_star_polar", "t*$_{polar}$")}
    markers = {}
    for key, (col, lab, tkey, tlab) in traces.items():
        y = np.array([r[key] for r in ts]) * 1e5
        bx.plot(t, y, "-", color=col, lw=1.1, label=lab)
        markers[key] = (bx.plot([], [], "o", color=col, mec="k", ms=6, zorder=6)[0], y)
        if summary.get(tkey) is not None:
            bx.axvline(summary[tkey], color=col, ls=":", lw=0.9)
            bx.annotate(f"{tlab} = {summary[tkey]:.2f}", (summary[tkey], bx.get_ylim()[1]),
                        textcoords="offset points", xytext=(-3, -10), ha="right", fontsize=8, color=col)
    bx.axhline(0.0, color="k", lw=0.5)
    cursor = bx.axvline(0.0, color="0.5", lw=0.6)
    bx.set_xlabel("t (units of γ)")
    bx.set_ylabel("displacement (10$^{-5}$ R$_I$)")
    bx.set_title(f"rim displacements ({case} support, generalized-α ρ$_∞$ = {summary['rho_inf']:g})",
                 fontsize=8)
    bx.legend(fontsize=8, loc="upper right", bbox_to_anchor=(1.0, 0.9))
    blit = Blit(fig, [*halves, *(line for line, _ in markers.values()), cursor, clock])

    frames, durations = [], []
    for k, tk in enumerate(t_frames):
        sec = section_outline(X_out + scale * U_out[k], X_in + scale * U_in[k])
        for sign, half in zip((1, -1), halves):
            half.set_xy(np.column_stack([sign * sec[:, 0], sec[:, 1]]))
        for line, y in markers.values():
            line.set_data([tk], [np.interp(tk, t, y)])
        cursor.set_xdata([tk, tk])
        clock.set_text(f"t = {tk:5.2f} γ")
        frames.append(blit.frame())
        durations.append(HOLD_MS if k in (0, len(t_frames) - 1) else FRAME_MS)
    plt.close(fig)
    save_gif(frames, RESULTS / "unfolding" / "unfolding.gif",
             [d / "frames.npz", d / "timeseries.csv", d / "summary.json"], durations)
    print(f"  {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    figure_cli(main, __doc__, cases=("case", "paper", "the unfolding case under results/unfolding/"), suffixes=(".gif",))
