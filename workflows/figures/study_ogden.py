"""Figure: how far P_cr moves across plausible second-order Ogden sets with μ0 = 48 kPa (the
thesis' fitted values are lost), beside the thesis' simulated values.

Reads results/studies/ogden/table.csv; writes results/studies/ogden.png.
"""

from __future__ import annotations

import numpy as np

from parameters.published import SPECIMENS, THESIS_P_CR_KPA
from workflows.figures.style import figure_cli, plt, save
from workflows.run.output import RESULTS, read_csv


def main() -> None:
    rows = read_csv(RESULTS / "studies" / "ogden" / "table.csv")
    sets = list(dict.fromkeys(r["set"] for r in rows))
    fig, ax = plt.subplots(figsize=(9, 4))
    x = np.arange(len(SPECIMENS))
    w = 0.8 / (len(sets) + 1)
    for i, name in enumerate(sets):
        vals = [next((r["p_cr_kPa"] for r in rows if r["set"] == name and r["case"] == c), np.nan) for c in SPECIMENS]
        vals = [v if isinstance(v, float) else np.nan for v in vals]
        ax.bar(x + (i - len(sets) / 2) * w, vals, w, label=name)
    ax.bar(x + (len(sets) / 2) * w, [THESIS_P_CR_KPA[c] for c in SPECIMENS], w, color="k", label="thesis FE (Table 6.2)")
    ax.set_xticks(x, [c.replace("B", "B = ") for c in SPECIMENS])
    ax.set_ylabel("P$_{cr}$ (kPa), clamped base")
    ax.set_title("second-order Ogden sets, μ0 = Σμ$_k$ = 48 kPa", fontsize=9)
    ax.legend(fontsize=8)
    save(fig, RESULTS / "studies" / "ogden.png", [RESULTS / "studies" / "ogden" / "table.csv"])


if __name__ == "__main__":
    figure_cli(main, __doc__)
