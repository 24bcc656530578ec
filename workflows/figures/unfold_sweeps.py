"""Figure: collapse times against μ_r, ν and thickness (paper Figs 11–13), FE (radial t*, the
rim's relaxation half time) beside the paper's model (printed and linear readings, radial).

Reads results/unfolding/sweeps/study.csv and results/unfolding/paper_model/; writes
results/unfolding/sweeps.png.
"""

from __future__ import annotations

from workflows.figures.style import figure_cli, plt, save
from workflows.run.output import RESULTS, read_csv


def main() -> None:
    sw, pm = RESULTS / "unfolding" / "sweeps", RESULTS / "unfolding" / "paper_model"
    rows = read_csv(sw / "study.csv")
    model = {"mu_r": read_csv(pm / "fig11_t_star_vs_mu.csv"), "nu": read_csv(pm / "fig12_t_star_vs_nu.csv"),
             "thickness": read_csv(pm / "fig13_t_star_vs_thickness.csv")}
    xkey = {"mu_r": "mu_r", "nu": "nu", "thickness": "thickness"}
    fig, axs = plt.subplots(1, 3, figsize=(13, 4.6))
    for a, (par, label) in zip(axs, (("mu_r", "μ$_r$ = μ / 20 MPa (Fig 11)"), ("nu", "ν (Fig 12)"),
                                      ("thickness", "thickness Y$_O$ − Y$_I$ (Fig 13)"))):
        sub = [r for r in rows if r["parameter"] == par]
        x = [r["value"] for r in sub]
        a.plot(x, [r["t_star_radial"] for r in sub], "o-", color="C0", label="FE: radial t* (≈ T$_1$/4)")
        a.plot(x, [r["relaxation_half_time"] for r in sub], "s-", color="C1", label="FE: rim relaxation half time")
        m = model[par]
        mx = [r[xkey[par]] for r in m]
        a.plot(mx, [r["t_star_polar_printed"] for r in m], "k--", label="paper model, printed (N = 200)")
        a.plot(mx, [r["t_star_polar_linear"] for r in m], "k-.", label="paper model, linear reading")
        a.plot(mx, [r["t_star_radial"] for r in m], "k:", label="paper model, radial")
        a.set(xlabel=label, ylabel="t* (units of γ)", yscale="log")
    # one legend for the three panels, below them (in a panel it would sit on the FE points)
    fig.legend(*axs[0].get_legend_handles_labels(), loc="outside lower center", ncol=5)
    fig.suptitle("FE and the paper's collapse times against the material and the thickness: the FE's radial t* "
                 "lies 2–3 orders above the paper's models;\nthe FE rim's half time lies near the paper's radial reading")
    save(fig, RESULTS / "unfolding" / "sweeps.png", [sw / "study.csv", pm / "summary.json"])


if __name__ == "__main__":
    figure_cli(main, __doc__)
