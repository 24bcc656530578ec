"""Figure: pieces of the paper's model without an FE counterpart: det M(K) (Fig 2), the radial
terms of the rim condition (Fig 3), the polar collapse under grid refinement for the printed and
the linear readings of (164)–(165) (Fig 10: 0.0096 is a coarse-grid value), and the radial
collapse (Fig 15) and the mass during the collapse (Fig 14).

Reads results/unfolding/paper_model/; writes results/unfolding/model_only.png.
"""

from __future__ import annotations

from workflows.figures.style import figure_cli, plt, save
from workflows.run.output import RESULTS, read_csv, read_json


def main() -> None:
    pm = RESULTS / "unfolding" / "paper_model"
    s = read_json(pm / "summary.json")
    f2, f3 = read_csv(pm / "fig02_detM.csv"), read_csv(pm / "fig03_radial_terms.csv")
    f10, f15 = read_csv(pm / "fig10_polar_collapse_readings.csv"), read_csv(pm / "fig15_radial_collapse.csv")
    f14 = read_csv(pm / "fig14_mass_collapse.csv")
    fig, axs = plt.subplots(2, 3, figsize=(14, 8))
    axs = axs.flat
    axs[0].plot([r["K"] for r in f2], [r["det_M_real"] for r in f2])
    axs[0].set(xlabel="K", ylabel="det M(K)", title="Fig 2: zeros at K = 0 and 9β/2")
    axs[1].plot([r["Y"] for r in f3], [r["radial_terms"] for r in f3])
    axs[1].axhline(2e-4, color="crimson", ls=":", label="the load p̂ = 2e−4")
    axs[1].set(xlabel="Y", ylabel="(4β+2)εf/Y + 2βε ∂f/∂Y", title="Fig 3: not small against p̂", yscale="log")
    axs[1].legend(loc="lower left")
    axs[1].set_xticks([1.0, 1.005, 1.01, 1.015, 1.02], ["1", "1.005", "1.01", "1.015", "1.02"])
    for reading, ls in (("printed", "-"), ("linear", "--")):
        for n in sorted({r["n_theta"] for r in f10 if r["reading"] == reading}):
            sub = [r for r in f10 if r["reading"] == reading and r["n_theta"] == n]
            axs[2].plot([r["t_hat"] for r in sub], [r["eps_h_rim"] for r in sub], ls, lw=0.8,
                        label=f"{reading}, N = {n}")
    axs[2].axvline(0.0096, color="crimson", ls=":", label="paper t* = 0.0096")
    axs[2].set(xlabel="t̂", ylabel="ε h(Θ$_{op}$, t̂)", title="Fig 10: polar collapse under refinement", xscale="log")
    axs[2].legend(loc="lower left", ncol=2)
    axs[3].plot([r["t_hat"] for r in f15], [r["eps_j_rim_inner"] for r in f15])
    axs[3].axvline(s["t_star_radial"], color="k", ls="--", label=f"model t* = {s['t_star_radial']:.4f}")
    axs[3].axvline(0.09, color="crimson", ls=":", label="paper t* ≈ 0.09")
    axs[3].set(xlabel="t̂", ylabel="ε j(Y$_I$, Θ$_{op}$, t̂)", title="Fig 15: radial collapse")
    axs[3].legend(loc="upper right")
    # 1 − m/m0 (the FE's Lagrangian mass is exact at all times: 0, not drawable on a log axis)
    for reading, ls in (("printed", "-"), ("linear", "--")):
        sub = [r for r in f14 if r["reading"] == reading]
        axs[4].semilogy([r["t_hat"] for r in sub], [abs(1.0 - r["m_over_m0_current_element"]) for r in sub], ls,
                        label=f"paper's model ({reading} polar reading)")
    axs[4].set(xlabel="t̂", ylabel="|1 − m / m$_0$|", title="Fig 14: mass lost during the collapse\n"
                                                             "(the FE's mass is exact at all times)")
    axs[4].legend(loc="lower right")
    axs[5].set_axis_off()
    save(fig, RESULTS / "unfolding" / "model_only.png", [pm / "summary.json"])


if __name__ == "__main__":
    figure_cli(main, __doc__)
