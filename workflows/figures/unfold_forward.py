"""Figure: the forward picture, FE beside the paper's asymptotics (paper Figs 4–9):
εg(Θ), θ(Θ) − Θ, y(Y, Θ_op) − Y, y(Y_O, Θ) − Y_O, the relative change of the rim's thickness
against p̂, and the mass lost 1 − m/m0 against p̂ (log scales: the FE and the model differ by
orders of magnitude, and the FE's Lagrangian mass is exact).

Reads results/unfolding/forward/ and results/unfolding/paper_model/; writes
results/unfolding/forward.png.
"""

from __future__ import annotations

from workflows.figures.style import figure_cli, plt, save
from workflows.run.output import RESULTS, read_csv


ELASTIC = {"lw": 1.2, "label": "FE without the axial translation of the pole"}


def main() -> None:
    fe, pm = RESULTS / "unfolding" / "forward", RESULTS / "unfolding" / "paper_model"
    mer, outer = read_csv(fe / "meridian.csv"), read_csv(fe / "outer_surface.csv")
    thick, sweep = read_csv(fe / "thickness_profile.csv"), read_csv(fe / "load_sweep.csv")
    f4, f5, f6 = read_csv(pm / "fig04_eps_g.csv"), read_csv(pm / "fig05_theta.csv"), read_csv(pm / "fig06_y_rim.csv")
    f7, f8, f9 = read_csv(pm / "fig07_y_outer.csv"), read_csv(pm / "fig08_thickness.csv"), read_csv(pm / "fig09_mass_forward.csv")
    fig, axs = plt.subplots(2, 3, figsize=(14, 8))
    kw_fe, kw_pm = {"color": "C0", "lw": 1.4, "label": "FE (paper support)"}, {"color": "k", "ls": "--", "lw": 1,
                                                                                 "label": "paper's model"}
    a = axs[0, 0]
    a.plot([r["Theta"] for r in mer], [r["eps_g_fe"] for r in mer], **kw_fe)
    a.plot([r["Theta"] for r in mer], [r["eps_g_fe_elastic"] for r in mer], ":", color="C0", **ELASTIC)
    a.plot([r["Theta"] for r in f4], [r["eps_g"] for r in f4], **kw_pm)
    a.set(xlabel="Θ", ylabel="ε g(Θ) (meridional rotation)", title="Fig 4: angular perturbation")
    a = axs[0, 1]
    a.plot([r["Theta"] for r in mer], [r["theta_fe"] - r["Theta"] for r in mer], **kw_fe)
    a.plot([r["Theta"] for r in mer], [r["eps_g_fe_elastic"] for r in mer], ":", color="C0", **ELASTIC)
    a.plot([r["Theta"] for r in f5], [r["theta"] - r["Theta"] for r in f5], **kw_pm)
    a.set(xlabel="Θ", ylabel="θ(Θ) − Θ", title="Fig 5: θ(Θ) (shown as θ − Θ)")
    a = axs[0, 2]
    a.plot([r["Y"] for r in thick], [r["y_fe"] - r["Y"] for r in thick], **kw_fe)
    a.plot([r["Y"] for r in f6], [r["y_Theta_op"] - r["Y"] for r in f6], **kw_pm)
    a.set(xlabel="Y", ylabel="y(Y, Θ$_{op}$) − Y", title="Fig 6: radius across the wall at the rim", yscale="log")
    # both move the rim's wall almost rigidly outward (flat lines); what differs is by how much
    ratio = (f6[len(f6) // 2]["y_Theta_op"] - f6[len(f6) // 2]["Y"]) / (thick[len(thick) // 2]["y_fe"] - thick[len(thick) // 2]["Y"])
    a.text(0.5, 0.4, f"both nearly rigid across the wall;\nthe paper's model moves it {ratio:.0f}× as far",
           transform=a.transAxes, ha="center", va="center")
    a.set_xticks([1.0, 1.005, 1.01, 1.015, 1.02], ["1", "1.005", "1.01", "1.015", "1.02"])
    a.legend(loc="lower right", bbox_to_anchor=(1.0, 0.12))   # between the two lines
    a = axs[1, 0]
    a.plot([r["Theta"] for r in outer], [r["y_outer_fe"] - 1.02 for r in outer], **kw_fe)
    a.plot([r["Theta"] for r in outer], [r["y_outer_fe_elastic"] - 1.02 for r in outer], ":", color="C0", **ELASTIC)
    a.plot([r["Theta"] for r in f7], [r["y_Y_O"] - 1.02 for r in f7], **kw_pm)
    a.set(xlabel="Θ", ylabel="y(Y$_O$, Θ) − Y$_O$", title="Fig 7: outer radius along the meridian")
    a.set_yscale("symlog", linthresh=1e-5)
    a = axs[1, 1]
    # the change of the rim's thickness, relative: both grow in proportion to p̂, of opposite sign
    h0 = sweep[0]["thickness_fe"]
    fe_change = [(r["p_hat"], (r["thickness_fe"] - h0) / h0) for r in sweep[1:]]
    pm_change = [(r["p_hat"], (r["rim_thickness"] - f8[0]["rim_thickness"]) / f8[0]["rim_thickness"]) for r in f8[1:]]
    a.loglog([p for p, _ in fe_change], [abs(c) for _, c in fe_change], "o-", ms=3, color="C0",
             label=f"FE: {'thickens' if fe_change[-1][1] > 0 else 'thins'} by {abs(fe_change[-1][1]):.1e} at p̂ = "
                   f"{fe_change[-1][0]:g}")
    a.loglog([p for p, _ in pm_change], [abs(c) for _, c in pm_change], "k--", lw=1,
             label=f"paper's model: {'thickens' if pm_change[-1][1] > 0 else 'thins'} by {abs(pm_change[-1][1]):.1e}")
    a.set(xlabel="p̂", ylabel="|Δ thickness| / thickness at the rim", title="Fig 8: rim thickness (its change)")
    a = axs[1, 2]
    # 1 − m/m0: the FE's Lagrangian mass is exact (0, not drawable on a log axis: said in the legend)
    a.loglog([r["p_hat"] for r in sweep[1:]], [abs(1.0 - r["mass_ratio_paper_measure_fe"]) for r in sweep[1:]], "s:",
             ms=3, color="C2", label="FE, the paper's linearised-J measure\n(the FE's own mass is exact)")
    a.loglog([r["p_hat"] for r in f9[1:]], [abs(1.0 - r["m_over_m0_current_element"]) for r in f9[1:]], **kw_pm)
    a.axhline(0.006, color="crimson", ls=":", lw=0.8, label="the paper's text: 0.6 % loss")
    a.set(xlabel="p̂", ylabel="1 − m / m$_0$", title="Fig 9: mass lost")
    a.set_ylim(top=0.05)
    a.legend(loc="upper left", bbox_to_anchor=(0.0, 0.9))   # below the 0.6 % line, above the curves
    for a in (axs[0, 0], axs[0, 1], axs[1, 0], axs[1, 1]):
        a.legend(loc="best")
    save(fig, RESULTS / "unfolding" / "forward.png", [fe / "meridian.csv", pm / "summary.json"])


if __name__ == "__main__":
    figure_cli(main, __doc__)
