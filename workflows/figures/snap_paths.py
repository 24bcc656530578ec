"""Figure: P–ΔV paths of the thesis' three specimens to past inversion, critical points marked
(thesis Fig 6.1 / 3.4), and the pole displacement along the same paths.

Reads results/snap_through/{B18,B22,B26}/{path.csv,summary.json}; writes
results/snap_through/pv_paths.png.
"""

from __future__ import annotations

import numpy as np

from parameters.published import SPECIMENS, THESIS_P_CR_KPA
from workflows.figures.style import figure_cli, plt, save
from workflows.run.output import RESULTS, read_csv, read_json

COLORS = {"B18": "#9ecae1", "B22": "#3182bd", "B26": "#08306b"}


def load(case: str):
    d = RESULTS / "snap_through" / case
    return read_csv(d / "path.csv"), read_json(d / "summary.json"), d


def dense_path(rows: list[dict], per_step: int = 24) -> dict[str, np.ndarray]:
    """The path between its accepted states as the follower has it, from the unloaded state:
    p and ΔV cubic Hermite in s through the recorded tangents (the curve on which P_cr, the
    volume maximum and the released energy are located — a long step drawn as a straight line
    would pass below its own P_cr), the pole displacement and depth shape-preserving cubics in s
    (their tangents are not recorded). The first step starts from the origin on the secant."""
    s = np.array([0.0] + [r["s"] for r in rows])
    out = {"s": np.concatenate([np.linspace(a, b, per_step, endpoint=False) for a, b in zip(s, s[1:])] + [s[-1:]])}
    for key, slope in (("p_kPa", "dp_ds_kPa"), ("dV_ml", "dV_ds_ml")):
        y = np.array([0.0] + [r[key] for r in rows])
        dy = np.array([y[1] / s[1]] + [r[slope] for r in rows])
        k = np.clip(np.searchsorted(s, out["s"], side="right") - 1, 0, len(s) - 2)
        h = s[k + 1] - s[k]
        t = (out["s"] - s[k]) / h
        h00, h10, h01, h11 = 2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t, -2 * t**3 + 3 * t**2, t**3 - t**2
        out[key] = h00 * y[k] + h10 * h * dy[k] + h01 * y[k + 1] + h11 * h * dy[k + 1]
    from scipy.interpolate import PchipInterpolator   # here: six figures import this module for COLORS/load

    # unloaded: no displacement, the pole one dome height above the base plane (depth −1)
    for key, unloaded in (("pole_uz_mm", 0.0), ("pole_depth", -1.0)):
        y = np.array([unloaded] + [r[key] for r in rows])
        out[key] = PchipInterpolator(s, y)(out["s"])
    return out


def main() -> None:
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.6))
    sources = []
    for case in SPECIMENS:
        rows, s, d = load(case)
        sources += [d / "path.csv", d / "summary.json"]
        c = COLORS[case]
        path = dense_path(rows)
        V, P = path["dV_ml"], path["p_kPa"]
        ax.plot(V, P, "-", color=c, lw=1.6, label=f"{case.replace('B', 'B = ')} mm")
        bx.plot(-path["pole_uz_mm"], P, "-", color=c, lw=1.6)
        cp = s["critical_points"]
        ax.plot(cp["dV_cr_ml"], cp["p_cr_kPa"], "o", color="crimson", ms=5, zorder=5)
        ax.annotate(f"{cp['p_cr_kPa']:.2f}", (cp["dV_cr_ml"], cp["p_cr_kPa"]), textcoords="offset points",
                    xytext=(4, 4), fontsize=8, color="crimson")
        if cp["snap_back"]:
            ax.plot(cp["dV_volume_max_ml"], cp["p_at_volume_max_kPa"], "s", mfc="none", color="darkorange", ms=6)
        ax.axhline(THESIS_P_CR_KPA[case], color=c, ls=":", lw=0.9)
        if s["status"] != "complete":
            ax.plot(V[-1], P[-1], "x", color="k")
    ax.plot([], [], "o", color="crimson", label="P$_{cr}$ (FE)")
    ax.plot([], [], "s", mfc="none", color="darkorange", label="volume maximum (snap-back)")
    ax.plot([], [], ":", color="gray", label="thesis' simulated P$_{cr}$ (Table 6.2)")
    ax.set_xlabel("cavity volume change ΔV (ml)")
    ax.set_ylabel("pressure p (kPa)")
    ax.set_title("arc-length paths (clamped base, neo-Hookean μ = 48 kPa)")
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=6)
    bx.set_xlabel("downward pole displacement −u$_z$ (mm)")
    bx.set_ylabel("pressure p (kPa)")
    bx.set_title("pole displacement; paths end with the pole below the base plane")
    save(fig, RESULTS / "snap_through" / "pv_paths.png", sources)


if __name__ == "__main__":
    figure_cli(main, __doc__)
