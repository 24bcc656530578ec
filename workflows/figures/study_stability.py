"""Figure: integrators where they fail or differ, each a real run — the released shell (rim
meridional displacement and total energy) with Newmark, generalized-α for ρ∞ = 1, 0.8, 0.5, 0 and
backward Euler; Newmark against generalized-α after a step-size change; explicit central
differences just below and just above the critical step (SDOF). Pressure and volume control
failing at their limit points are in results/snap_through/controls_B26.png.

Reads results/studies/stability/series.csv; writes results/studies/stability.png.
"""

from __future__ import annotations

import numpy as np

from workflows.figures.style import figure_cli, plt, save
from workflows.run.output import RESULTS, read_csv


def main() -> None:
    d = RESULTS / "studies" / "stability"
    rows = read_csv(d / "series.csv")
    runs = list(dict.fromkeys(r["run"] for r in rows))
    series = {k: [r for r in rows if r["run"] == k] for k in runs}
    fig, grid = plt.subplots(2, 2, figsize=(13, 8.4))
    axs = grid.flat
    family = [k for k in runs if ("→" not in k and "central" not in k)]
    for k in family:
        s = series[k]
        axs[0].plot([r["t"] for r in s], [r["rim_u_theta"] for r in s], lw=0.9, label=k)
        axs[1].plot([r["t"] for r in s], [r["energy"] / s[0]["energy"] for r in s], lw=1.0, label=k)
    axs[0].set(xlabel="t (γ)", ylabel="rim mean u$_Θ$", title="released shell, Δt = 0.02")
    axs[1].set(xlabel="t (γ)", ylabel="E(t) / E(0)", title="numerical dissipation of the high modes")
    for k in [k for k in runs if "→" in k]:
        s = [r for r in series[k] if r["t"] >= 0.8]
        axs[2].plot([r["t"] for r in s], [r["rim_u_theta"] for r in s], lw=0.8, label=k)
    axs[2].axvline(1.0, color="k", ls=":", lw=0.8)
    axs[2].set(xlabel="t (γ)", ylabel="rim mean u$_Θ$", title="after a step change: Newmark keeps the noise")
    for k in [k for k in runs if "central" in k]:
        s = series[k]
        axs[3].semilogy([r["t"] for r in s], np.maximum(np.abs([r["rim_u_theta"] for r in s]), 1e-16), lw=0.9, label=k)
    axs[3].set(xlabel="t (SDOF oscillator)", ylabel="|u|", title="explicit central differences around Δt$_{crit}$ = 2/ω")
    # the first two panels show the same runs: one legend for both, between them and the panels below
    axs[0].legend(loc="upper right", title="both upper panels", title_fontsize=8)
    axs[2].legend(loc="lower left")
    axs[3].legend(loc="upper left")
    save(fig, RESULTS / "studies" / "stability.png", [d / "series.csv"])


if __name__ == "__main__":
    figure_cli(main, __doc__)
