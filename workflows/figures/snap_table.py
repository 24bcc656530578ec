"""Table 6.7 of the thesis with our FE columns added (CSV and Markdown), its bar chart (Fig 6.4)
and the relative errors against the simulated values (Fig 6.5).

Reads results/snap_through/summary*.csv and analytic/equivalent_circle_zoelly.csv; writes
results/snap_through/table_6_7.{csv,md}, table_6_7_bars.png, table_6_7_errors.png.
"""

from __future__ import annotations

import numpy as np

from workflows.dome_scene import SPECIMENS
from workflows.figures.style import plt, save
from workflows.output import RESULTS, atomic_write, read_csv, write_csv
from workflows.thesis_models import THESIS

OURS = [  # (column, label, summary file)
    ("fe_clamped_kPa", "FE, clamped base (ours)", "summary.csv"),
    ("fe_ring_cap_kPa", "FE, ring tied under the cap (ours)", "summary_ring.csv"),
    ("fe_ring_sandwich_kPa", "FE, ring held above and below (ours)", "summary_ring_sandwich.csv"),
]
THESIS_COLUMNS = [("simulated", "P_cr^s thesis FE (Table 6.2)"), ("measured_volume", "P_cr^mv measured, volume control"),
                  ("measured_pressure", "P_cr^mp measured, pressure control"),
                  ("analytical", "P_cr^a Zoelly (Table 6.6)"), ("empirical", "P_cr^e empirical (6.3)")]


def table() -> tuple[list[dict], list[tuple[str, str]], list]:
    base = RESULTS / "snap_through"
    rows = [{"case": c, "B_mm": SPECIMENS[c]["B"]} for c in SPECIMENS]
    cols, sources = [], []
    for key, label in THESIS_COLUMNS:
        for r in rows:
            r[key] = THESIS[key][r["case"]]
        cols.append((key, label))
    analytic = {r["case"]: r for r in read_csv(base / "analytic" / "equivalent_circle_zoelly.csv")}
    for r in rows:
        r["zoelly_E_stated_kPa"] = analytic[r["case"]]["zoelly_E_stated_kPa"]
    cols.append(("zoelly_E_stated_kPa", "Zoelly with the stated E = 0.144 MPa (ours)"))
    for key, label, name in OURS:
        path = base / name
        if not path.exists():
            continue
        sources.append(path)
        found = {r["case"].split("_")[0]: r for r in read_csv(path)}
        for r in rows:
            v = found.get(r["case"], {}).get("p_cr_kPa", "")
            r[key] = v if v != "" else None
        cols.append((key, label))
    return rows, cols, sources


def main() -> None:
    rows, cols, sources = table()
    base = RESULTS / "snap_through"
    write_csv(base / "table_6_7.csv", [{k: ("" if v is None else v) for k, v in r.items()} for r in rows])
    md = ["| specimen | " + " | ".join(label for _, label in cols) + " |",
          "|---|" + "---|" * len(cols)]
    for r in rows:
        md.append(f"| B = {r['B_mm']:g} mm | " + " | ".join("—" if r[k] is None else f"{r[k]:.3f}" for k, _ in cols) + " |")
    md.append("")
    md.append("Critical pressures in kPa. Thesis columns are its own numbers; 'ours' are computed by the code "
              "in this repository (neo-Hookean, μ = 48 kPa).")
    with atomic_write(base / "table_6_7.md") as fh:
        fh.write("\n".join(md) + "\n")
    print(f"wrote {base / 'table_6_7.md'}")

    # bar chart (Fig 6.4)
    fig, ax = plt.subplots(figsize=(9, 3.8))
    x = np.arange(len(rows))
    w = 0.8 / len(cols)
    for i, (k, label) in enumerate(cols):
        vals = [np.nan if r[k] is None else r[k] for r in rows]
        ax.bar(x + (i - len(cols) / 2 + 0.5) * w, vals, w, label=label,
               hatch="//" if "ours" in label else None, edgecolor="white" if "ours" not in label else "k", lw=0.4)
    ax.set_xticks(x, [f"B = {r['B_mm']:g} mm" for r in rows])
    ax.set_ylabel("P$_{cr}$ (kPa)")
    ax.set_title("critical pressure by method (thesis Fig 6.4 with our columns, hatched)", fontsize=9)
    ax.legend(fontsize=6, ncol=2, loc="upper left")
    save(fig, base / "table_6_7_bars.png", sources)

    # relative errors against the thesis' simulated values (Fig 6.5) and against ours
    fig, axs = plt.subplots(1, 2, figsize=(10, 3.6), sharey=True)
    for ax, ref_key, title in ((axs[0], "simulated", "relative to the thesis' FE (Fig 6.5)"),
                               (axs[1], "fe_clamped_kPa", "relative to our FE (clamped base)")):
        if ref_key not in rows[0] or rows[0][ref_key] is None:
            continue
        for i, (k, label) in enumerate(cols):
            if k == ref_key:
                continue
            err = [np.nan if r[k] is None else 100 * abs(r[k] - r[ref_key]) / r[ref_key] for r in rows]
            ax.bar(x + (i - len(cols) / 2 + 0.5) * w, err, w, label=label, hatch="//" if "ours" in label else None)
        ax.set_xticks(x, [f"B = {r['B_mm']:g}" for r in rows])
        ax.set_yscale("log")
        ax.set_title(title, fontsize=9)
    axs[0].set_ylabel("|P − P$_{ref}$| / P$_{ref}$ (%)")
    axs[1].legend(fontsize=6, loc="upper left")
    save(fig, base / "table_6_7_errors.png", sources)


if __name__ == "__main__":
    main()
