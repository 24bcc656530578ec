"""Table 6.7 of the thesis with our FE columns added (CSV and Markdown), its bar chart (Fig 6.4)
and the relative errors against the simulated values (Fig 6.5).

Every bar is drawn from one `Column` — its values, label, colour and hatch together — so a column
left out of a panel (the reference of that panel) cannot shift the labels of the others, and a
column keeps its colour in every panel.

Reads results/snap_through/summary*.csv, analytic/equivalent_circle_zoelly.csv and (if present)
B22_ring_sandwich_fine/summary.json; writes results/snap_through/table_6_7.{csv,md},
table_6_7_bars.png, table_6_7_errors.png.
"""

from __future__ import annotations

import re
import textwrap
from dataclasses import dataclass, field

import numpy as np

from parameters.published import SPECIMENS, THESIS
from workflows.figures.style import SMALL, figure_cli, output_path, plt, save
from workflows.run.output import RESULTS, atomic_write, read_csv, write_csv, read_json
from workflows.run.provenance import relative

BASE = RESULTS / "snap_through"
THESIS_COLUMNS = [("simulated", "P$_{cr}^s$ thesis FE (Table 6.2)"),
                  ("measured_volume", "P$_{cr}^{mv}$ measured, volume control (Table 6.3)"),
                  ("measured_pressure", "P$_{cr}^{mp}$ measured, pressure control (Table 6.4)"),
                  ("analytical", "P$_{cr}^a$ Zoelly, thesis (Table 6.6)"),
                  ("empirical", "P$_{cr}^e$ empirical (eq. 6.3)")]
OURS = [  # (column, label, summary file)
    ("fe_clamped_kPa", "FE, clamped base", "summary.csv"),
    ("fe_ring_cap_kPa", "FE, ring tied under the cap", "summary_ring.csv"),
    ("fe_ring_sandwich_kPa", "FE, ring held above and below", "summary_ring_sandwich.csv"),
]
PALETTE = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22"]


@dataclass(frozen=True)
class Column:
    """One column of Table 6.7: what the bars of that column show and how they look."""

    key: str
    label: str
    ours: bool
    values: dict            # case → kPa (None: not computed)
    color: str = "k"
    note: str = ""          # a footnote mark and its text, when the values carry a caveat
    footnote: str = ""

    @property
    def legend(self) -> str:
        return self.label + (" (ours)" if self.ours else "") + self.note

    def style(self) -> dict:
        return {"color": self.color, "hatch": "//" if self.ours else None,
                "edgecolor": "k" if self.ours else "white", "lw": 0.4}


@dataclass
class Table:
    columns: list[Column]
    cases: list[str]
    sources: list = field(default_factory=list)

    def row(self, case: str) -> dict:
        return {"case": case, "B_mm": SPECIMENS[case]["B"], **{c.key: c.values.get(case) for c in self.columns}}


def sandwich_note() -> tuple[str, str, list]:
    """The mesh caveat of the sandwich column, from its refined B = 22 run (if made)."""
    fine = BASE / "B22_ring_sandwich_fine" / "summary.json"
    coarse = BASE / "B22_ring_sandwich" / "summary.json"
    if not (fine.exists() and coarse.exists()):
        return "", "", []
    f, c = (read_json(p) for p in (fine, coarse))
    if f.get("p_cr_kPa") is None or c.get("p_cr_kPa") is None:
        return "", "", []
    change = 100 * (f["p_cr_kPa"] - c["p_cr_kPa"]) / c["p_cr_kPa"]
    text = (f"† not mesh-converged: the limit point is a hinge at the inner edge of the held bottom face; with twice "
            f"the elements in each direction B = 22's P_cr is {f['p_cr_kPa']:.3f} kPa ({change:+.0f} %). After P_cr "
            f"every path of this variant retraces toward the unloaded dome instead of snapping through "
            f"(cut there: status {c['status']}).")
    return " †", text, [fine, coarse]


def table() -> Table:
    cases = list(SPECIMENS)
    cols = [Column(key, label, False, dict(THESIS[key])) for key, label in THESIS_COLUMNS]
    sources = [BASE / "analytic" / "equivalent_circle_zoelly.csv"]
    analytic = {r["case"]: r for r in read_csv(sources[0])}
    cols.append(Column("zoelly_E_stated_kPa", "Zoelly with the stated E = 0.144 MPa", True,
                       {c: analytic[c]["zoelly_E_stated_kPa"] for c in cases}))
    for key, label, name in OURS:
        path = BASE / name
        if not path.exists():
            continue
        sources.append(path)
        found = {r["case"].split("_")[0]: r for r in read_csv(path)}
        values = {c: (found.get(c, {}).get("p_cr_kPa") if found.get(c, {}).get("p_cr_kPa") != "" else None)
                  for c in cases}
        note, footnote, more = sandwich_note() if key == "fe_ring_sandwich_kPa" else ("", "", [])
        sources += more
        cols.append(Column(key, label, True, values, note=note, footnote=footnote))
    cols = [Column(**{**c.__dict__, "color": PALETTE[i % len(PALETTE)]}) for i, c in enumerate(cols)]
    return Table(cols, cases, sources)


def relative_errors(tab: Table, ref_key: str) -> list[tuple[Column, list[float]]]:
    """(column, |P − P_ref| / P_ref in % per case) for every column but the reference."""
    ref = next(c for c in tab.columns if c.key == ref_key)
    out = []
    for col in tab.columns:
        if col.key == ref_key:
            continue
        out.append((col, [np.nan if col.values.get(k) is None or ref.values.get(k) is None
                          else 100 * abs(col.values[k] - ref.values[k]) / ref.values[k] for k in tab.cases]))
    return out


def grouped_bars(ax, series: list[tuple[Column, list[float]]], cases: list[str]) -> None:
    """One group per case, one bar per series; each bar container labelled by its own column."""
    x = np.arange(len(cases))
    w = 0.84 / len(series)
    for i, (col, values) in enumerate(series):
        ax.bar(x + (i - len(series) / 2 + 0.5) * w, values, w, label=col.legend, **col.style())
    ax.set_xticks(x, [f"B = {SPECIMENS[c]['B']:g} mm" for c in cases])


def draw_bars(tab: Table):
    fig, ax = plt.subplots(figsize=(11, 4.6))
    grouped_bars(ax, [(c, [np.nan if c.values.get(k) is None else c.values[k] for k in tab.cases])
                      for c in tab.columns], tab.cases)
    ax.set_ylabel("P$_{cr}$ (kPa)")
    ax.set_title("critical pressure by method: the thesis' columns (plain) and ours (hatched)")
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=3)
    return fig


ERROR_PANELS = (("simulated", "against the thesis' FE (its Fig 6.5)"), ("fe_clamped_kPa", "against our FE, clamped base"))


def draw_errors(tab: Table, panels=ERROR_PANELS):
    fig, axs = plt.subplots(1, len(panels), figsize=(12, 4.8), sharey=True)
    for ax, (ref_key, title) in zip(axs, panels):
        grouped_bars(ax, relative_errors(tab, ref_key), tab.cases)
        ax.set_yscale("log")
        ax.set_title(title)
    axs[0].set_ylabel("|P$_{cr}$ − P$_{ref}$| / P$_{ref}$ (%)")
    # one legend for both panels, every column once, in the table's order and colours
    handles = {}
    for ax in axs:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(lab, h)
    order = [c.legend for c in tab.columns if c.legend in handles]
    fig.legend([handles[k] for k in order], order, loc="outside lower center", ncol=3)
    return fig


def plain(label: str) -> str:
    """A legend label without mathtext: P$_{cr}^{mv}$ → P_cr^mv."""
    return re.sub(r"\$_\{(\w+)\}\^\{?(\w+)\}?\$", r"_\1^\2", label)


def write_tables(tab: Table) -> None:
    rows = [tab.row(c) for c in tab.cases]
    write_csv(output_path(BASE / "table_6_7.csv"), [{k: ("" if v is None else v) for k, v in r.items()} for r in rows])
    md = ["| specimen | " + " | ".join(plain(c.legend) for c in tab.columns) + " |",
          "|---|" + "---|" * len(tab.columns)]
    for r in rows:
        md.append(f"| B = {r['B_mm']:g} mm | " + " | ".join("—" if r[c.key] is None else f"{r[c.key]:.3f}"
                                                           for c in tab.columns) + " |")
    md += ["", "Critical pressures in kPa. Thesis columns are its own numbers; 'ours' are computed by the code "
           "in this repository (neo-Hookean, μ = 48 kPa)."]
    md += [c.footnote for c in tab.columns if c.footnote]
    path = output_path(BASE / "table_6_7.md")
    with atomic_write(path) as fh:
        fh.write("\n".join(md) + "\n")
    print(f"wrote {relative(path)}")


def main() -> None:
    tab = table()
    write_tables(tab)
    notes = "\n".join(textwrap.fill(c.footnote, 150) for c in tab.columns if c.footnote)
    for fig, name in ((draw_bars(tab), "table_6_7_bars.png"), (draw_errors(tab), "table_6_7_errors.png")):
        if notes:
            fig.suptitle(notes, fontsize=SMALL + 0.5)   # above the panels: the legend holds the bottom
        save(fig, BASE / name, tab.sources)


if __name__ == "__main__":
    figure_cli(main, __doc__, several=True)
