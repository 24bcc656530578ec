"""Figure: the B = 26 dome (issue 14, parts 1, 4, 5) — P_cr against the mesh for every corner
model tried, P_cr against the corner element alone, the pump at 400 ml/min, and the six measured
critical pressures beside the thesis' FE and ours.

Reads results/studies/b26_levels/{levels.csv, summary.json}, results/studies/b26_loading/summary.json
and results/studies/b26/{summary.json, measured_vs_model.csv}; writes results/studies/b26.png.
"""

from __future__ import annotations

import numpy as np

from workflows.figures.style import SMALL, figure_cli, plt, save
from workflows.run.output import RESULTS, read_csv, read_json

SRC = RESULTS / "studies"
LABELS = {"corner_t32": "corner elements ℓ = t/32 (0.11 mm), rest refined",
          "corner_t16": "corner elements ℓ = t/16 (0.22 mm), rest refined",
          "graded": "graded ×8 toward the corners (default family)",
          "uniform": "uniform (no corner grading)"}


def main() -> None:
    levels_csv = SRC / "b26_levels" / "levels.csv"
    table_csv = SRC / "b26" / "measured_vs_model.csv"
    summary_json = SRC / "b26" / "summary.json"
    rows = read_csv(levels_csv)
    table = read_csv(table_csv)
    summary = read_json(summary_json)
    conv = summary["p_cr_converged"]
    fig = plt.figure(figsize=(14, 9.6))
    grid = fig.add_gridspec(2, 3, height_ratios=[1.0, 1.05])
    a1, a2, a3 = (fig.add_subplot(grid[0, i]) for i in range(3))
    a4 = fig.add_subplot(grid[1, :])

    # (a) P_cr against the dofs, per model
    for i, model in enumerate(LABELS):
        fam = sorted((r for r in rows if r["specimen"] == "B26" and r["model"] == model and r["series"] == "refinement"),
                     key=lambda r: r["dofs"])
        if not fam:
            continue
        ok = [r for r in fam if r["p_cr_kPa"] not in ("", None)]
        a1.semilogx([r["dofs"] for r in ok], [r["p_cr_kPa"] for r in ok], "o-", color=f"C{i}", label=LABELS[model])
        for r in fam:
            if r["p_cr_kPa"] in ("", None):
                a1.plot(r["dofs"], 9.93, "x", color=f"C{i}", ms=9, mew=2)
                a1.annotate(f"{r['n_thickness']}×{r['n_meridian']}: fails before P_cr\nat {r['p_last_kPa']:.2f} kPa",
                            (r["dofs"], 9.93), textcoords="offset points", xytext=(-60, 8), fontsize=SMALL, color=f"C{i}")
            elif r["p_extra_pivot_before_p_cr_kPa"] not in ("", None):
                a1.annotate(f"extra pivot at {r['p_extra_pivot_before_p_cr_kPa']:.2f} kPa", (r["dofs"], r["p_cr_kPa"]),
                            textcoords="offset points", xytext=(-95, -4), fontsize=SMALL, color=f"C{i}")
    if conv.get("p_cr_finest_kPa"):
        p = conv["p_cr_finest_kPa"]
        tol = summary["tolerance"]
        a1.axhspan(p * (1 - tol), p * (1 + tol), color="0.88", zorder=0,
                   label=f"±{100 * tol:g} % about the reported value ({conv['model']}, {p:.3f} kPa)")
    ring, levels_named, all_incomplete = [], "", True
    for model, name in (("ring_cap", "ring under the cap"), ("ring_sandwich", "ring above and below")):
        fam = sorted((r for r in rows if r["specimen"] == "B26" and r["model"] == model and r["series"] == "refinement"),
                     key=lambda r: r["dofs"])
        if fam:
            ring.append(f"{name}: " + ", ".join("—" if r["p_cr_kPa"] in ("", None) else f"{r['p_cr_kPa']:.3f}"
                                              for r in fam) + " kPa")
            levels_named = ", ".join(f"{r['n_thickness']}×{r['n_meridian']}" for r in fam)
            all_incomplete = all_incomplete and all(r["status"] != "complete" for r in fam)
    if ring:
        note = f"({levels_named}{'; none reaches the stop depth' if all_incomplete else ''})"
        a1.text(0.02, 0.02, "the thesis' ring instead of the clamp, P$_{cr}$ off scale:\n" + "\n".join(ring) + "\n" + note,
                transform=a1.transAxes, fontsize=6.5, va="bottom", color="0.3")
    a1.set_xlabel("dofs")
    a1.set_ylabel("axisymmetric P$_{cr}$ (kPa)")
    a1.set_ylim(9.86, 10.1)
    a1.set_title("B = 26, clamped: P$_{cr}$ under refinement (n × 12n)", fontsize=9)
    a1.legend(fontsize=7, loc="upper left")

    # (b) the corner element alone, at 4 × 48
    sweep = sorted((r for r in rows if r["series"] == "corner_sweep"), key=lambda r: r["h_corner_mm"])
    ok = [r for r in sweep if r["p_cr_kPa"] not in ("", None)]
    a2.semilogx([r["h_corner_mm"] for r in ok], [r["p_cr_kPa"] for r in ok], "o-", color="k", label="P$_{cr}$")
    for r in sweep:
        if r["p_cr_kPa"] in ("", None):
            a2.plot(r["h_corner_mm"], 9.93, "x", color="C3", ms=9, mew=2)
            a2.annotate(f"fails at {r['p_last_kPa']:.2f} kPa", (r["h_corner_mm"], 9.93), textcoords="offset points",
                        xytext=(-10, 10), fontsize=SMALL, color="C3", rotation=60)
    trend = summary.get("corner_trend") or {}
    inc = trend.get("increment_per_halving_kPa")
    a2.set_xlabel("corner element h$_{corner}$ (mm)")
    a2.set_ylabel("P$_{cr}$ (kPa)")
    a2.set_ylim(9.9, 10.1)
    a2.set_title("4 × 48, corner refinement 1…32" + ("" if inc is None else
                 f": +{inc * 1e3:.0f} Pa per halving of h$_{{corner}}$"), fontsize=9)
    ax2 = a2.twinx()
    ax2.semilogx([r["h_corner_mm"] for r in sweep], [r["min_J_before_p_cr"] for r in sweep], "s--", color="C1",
                 ms=4, label="min det F before P$_{cr}$")
    ax2.set_ylabel("min det F up to P$_{cr}$ (or failure)", color="C1")
    ax2.set_ylim(0, 1)
    ax2.grid(False)

    # (c) the pump at 400 ml/min
    runs = summary["loading_rate"]
    names = [f"{r['specimen']}\n{r['n_thickness']}×{r['n_meridian']}\n{r['dt_s'] * 1e3:g} ms" for r in runs]
    x = np.arange(len(runs))
    series = [("p_max_over_p_cr", lambda v: abs(v - 1), "o", "C0", "|peak p / static P$_{cr}$ − 1|"),
              ("kinetic_to_p_max_over_strain", abs, "s", "C2", "max E$_{kin}$ up to the pressure maximum / E$_{strain}$(P$_{cr}$)"),
              ("peak_kinetic_over_strain", abs, "^", "C3", "max E$_{kin}$ over the run / E$_{strain}$(P$_{cr}$)")]
    for key, f, marker, color, label in series:
        xs = [i for i, r in enumerate(runs) if r.get(key) not in (None, "")]
        a3.semilogy(xs, [max(f(runs[i][key]), 1e-7) for i in xs], marker, color=color, ms=7, label=label, ls="none")
    a3.axhline(0.01, color="0.5", ls=":", lw=0.8)
    a3.set_xticks(x, names, fontsize=7.5)
    a3.set_ylim(1e-6, 2)
    a3.set_ylabel("ratio")
    a3.set_title("pump at 400 ml/min (the thesis' volume control), dry dome", fontsize=9)
    a3.legend(fontsize=7, loc="lower left")

    # (d) the table
    a4.axis("off")
    cols = ["specimen", "control", "measured", "thesis FE", "ours axisym.", "ours n ≥ 1 bif.", "PID set-point",
            "measured vs ours", "mechanism (our evidence)"]
    cells = []
    for r in table:
        def k(v):
            return "—" if v in ("", None) else f"{v:.3f}"
        cells.append([r["specimen"], r["control"], k(r["measured_kPa"]), k(r["thesis_fe_kPa"]),
                      k(r["ours_axisymmetric_kPa"]), k(r["ours_bifurcation_kPa"]), k(r["pid_setpoint_kPa"]),
                      f"{100 * r['difference_to_first_instability']:+.1f} %", _wrap(r["mechanism"], 95)])
    t = a4.table(cellText=cells, colLabels=cols, loc="upper center", cellLoc="left",
                 colWidths=[0.05, 0.055, 0.055, 0.055, 0.065, 0.07, 0.07, 0.08, 0.5])
    t.auto_set_font_size(False)
    t.set_fontsize(7.5)
    t.scale(1.0, 2.6)
    bif = summary.get("bifurcation") or {}
    a4.set_title("measured critical pressures (kPa; thesis Tables 6.2–6.4) beside ours. "
                 + (f"B = 26: n = {bif['n']} bifurcation at {bif['p_kPa']:.2f} kPa (harmonic study); " if bif else "")
                 + ("the branch after it is subcritical (b26_branch.png)" if (summary.get("branch") or {}).get("traced")
                    and summary["branch"].get("subcritical") else
                    "the branch after it is not traced, so whether the dome snaps there is unknown"), fontsize=9)
    fig.suptitle("the B = 26 dome: P$_{cr}$ under refinement, the loading rate, measured against modelled", fontsize=10)
    save(fig, RESULTS / "studies" / "b26.png", [levels_csv, summary_json, table_csv])


def _wrap(text: str, width: int) -> str:
    words, lines, line = text.split(), [], ""
    for w in words:
        if len(line) + len(w) + 1 > width:
            lines.append(line)
            line = w
        else:
            line = f"{line} {w}".strip()
    lines.append(line)
    return "\n".join(lines)


if __name__ == "__main__":
    figure_cli(main, __doc__)
