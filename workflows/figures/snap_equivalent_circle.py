"""Figure: the thesis' equivalent circles (Fig 5.2, Table 6.5) and its analytical estimates:
Zoelly with the stated E and with the E that reproduces Table 6.6, and the empirical law fitted on
specimens 1–2 predicting 3, beside our FE P_cr.

Reads results/snap_through/analytic/{equivalent_circle_zoelly.csv,summary.json} and
results/snap_through/summary.csv; writes results/snap_through/equivalent_circle.png.
"""

from __future__ import annotations

import numpy as np

from geometry.dome_shape import ellipse_segment
from parameters.published import THESIS
from workflows.figures.style import figure_cli, plt, save
from workflows.run.output import RESULTS, read_csv, read_json


def main() -> None:
    base = RESULTS / "snap_through"
    rows = read_csv(base / "analytic" / "equivalent_circle_zoelly.csv")
    s = read_json(base / "analytic" / "summary.json")
    fe = {r["case"]: r for r in read_csv(base / "summary.csv")}
    fig, axd = plt.subplot_mosaic([["B18", "B22", "B26"], ["bars", "bars", "bars"]], figsize=(12, 7.4),
                                  height_ratios=[1, 1.5])
    for ax, r in zip([axd["B18"], axd["B22"], axd["B26"]], rows):
        for angle, ls in (("parametric", "-"), ("polar", ":")):
            x, y = ellipse_segment(r["A_mm"], r["B_mm"], r["theta_deg"], angle)
            ax.plot(x, y, ls, color="C1", lw=2 if angle == "parametric" else 1,
                    label=f"ellipse, ±θ {angle}")
        R, th = r["R_parametric_mm"], np.radians(r["theta_ic_parametric_deg"])
        d = r["delta_parametric_mm"]
        t = np.linspace(-th, th, 200)
        ax.plot(R * np.sin(t), d + R * np.cos(t), "--", color="C0", label="equivalent circle (fitted over ±θ parametric)")
        ax.set_aspect("equal")
        ax.set_title(f"B = {r['B_mm']:g} mm: R = {R:.2f} mm, θ$_{{ic}}$ = {r['theta_ic_parametric_deg']:.2f}°\n"
                     f"(thesis Table 6.5: R = {r['R_thesis_mm']:.2f}, θ$_{{ic}}$ = {r['theta_ic_thesis_deg']:.2f}°)")
        ax.set_xlabel("x (mm)")
    axd["B18"].set_ylabel("y (mm)")
    fig.legend(*axd["B18"].get_legend_handles_labels(), loc="outside upper center", ncol=3)   # off the arcs
    ax = axd["bars"]
    x = np.arange(3)
    series = [("zoelly_E_stated_kPa", f"Zoelly, E = {s['E_stated_Pa'] / 1e6:.3f} MPa (as stated)"),
              ("zoelly_E_table_kPa", f"Zoelly, E = {s['E_reproducing_table_6_6_Pa'] / 1e6:.3f} MPa (reproduces 6.6)"),
              ("empirical_kPa", f"empirical, C1 = {s['C1_Pa']:.0f}, C2 = {s['C2_Pa']:.1f} Pa (fit on 1–2)")]
    for i, (k, label) in enumerate(series):
        ax.bar(x + (i - 1.5) * 0.2, [r[k] for r in rows], 0.2, label=label)
    ax.bar(x + 1.5 * 0.2, [fe[r["case"]]["p_cr_kPa"] for r in rows], 0.2, label="our FE (clamped, μ = 48 kPa)",
           hatch="//", edgecolor="k", lw=0.4)
    ax.plot(x - 0.1, [THESIS["analytical"][r["case"]] for r in rows], "k_", ms=14, mew=2, label="thesis Table 6.6")
    ax.set_xticks(x, [f"B = {r['B_mm']:g}" for r in rows])
    ax.set_ylabel("P$_{cr}$ (kPa)")
    ax.set_title("analytical estimates against our FE")
    ax.legend(loc="upper left")
    save(fig, base / "equivalent_circle.png", [base / "analytic" / "equivalent_circle_zoelly.csv", base / "summary.csv"])


if __name__ == "__main__":
    figure_cli(main, __doc__)
