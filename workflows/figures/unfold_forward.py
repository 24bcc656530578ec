"""Figure: the forward picture, FE beside the paper's asymptotics (paper Figs 4–9):
εg(Θ), θ(Θ) − Θ, y(Y, Θ_op) − Y, y(Y_O, Θ) − Y_O, the rim thickness against p̂, and m/m0 against p̂.

Reads results/unfolding/forward/ and results/unfolding/paper_model/; writes
results/unfolding/forward.png.
"""

from __future__ import annotations

from workflows.figures.style import figure_cli, plt, save
from workflows.output import RESULTS, read_csv


ELASTIC = {"lw": 1.2, "label": "FE without the axial translation of the pole"}


def main() -> None:
    fe, pm = RESULTS / "unfolding" / "forward", RESULTS / "unfolding" / "paper_model"
    mer, outer = read_csv(fe / "meridian.csv"), read_csv(fe / "outer_surface.csv")
    thick, sweep = read_csv(fe / "thickness_profile.csv"), read_csv(fe / "load_sweep.csv")
    f4, f5, f6 = read_csv(pm / "fig04_eps_g.csv"), read_csv(pm / "fig05_theta.csv"), read_csv(pm / "fig06_y_rim.csv")
    f7, f8, f9 = read_csv(pm / "fig07_y_outer.csv"), read_csv(pm / "fig08_thickness.csv"), read_csv(pm / "fig09_mass_forward.csv")
    fig, axs = plt.subplots(2, 3, figsize=(13, 7))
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
    a = axs[1, 0]
    a.plot([r["Theta"] for r in outer], [r["y_outer_fe"] - 1.02 for r in outer], **kw_fe)
    a.plot([r["Theta"] for r in outer], [r["y_outer_fe_elastic"] - 1.02 for r in outer], ":", color="C0", **ELASTIC)
    a.plot([r["Theta"] for r in f7], [r["y_Y_O"] - 1.02 for r in f7], **kw_pm)
    a.set(xlabel="Θ", ylabel="y(Y$_O$, Θ) − Y$_O$", title="Fig 7: outer radius along the meridian")
    a.set_yscale("symlog", linthresh=1e-5)
    a = axs[1, 1]
    a.plot([r["p_hat"] for r in sweep], [r["thickness_fe"] for r in sweep], "o-", ms=3, **kw_fe)
    a.plot([r["p_hat"] for r in f8], [r["rim_thickness"] for r in f8], **kw_pm)
    a.set(xlabel="p̂", ylabel="y(Y$_O$,Θ$_{op}$) − y(Y$_I$,Θ$_{op}$)", title="Fig 8: rim thickness")
    a.ticklabel_format(axis="x", style="sci", scilimits=(0, 0))
    a = axs[1, 2]
    a.plot([r["p_hat"] for r in sweep], [r["mass_ratio_lagrangian_fe"] for r in sweep], "o-", ms=3, color="C0",
           label="FE: exactly 1 (Lagrangian mesh)")
    a.plot([r["p_hat"] for r in sweep], [r["mass_ratio_paper_measure_fe"] for r in sweep], "s:", ms=3, color="C2",
           label="FE field, the paper's linearised-J measure")
    a.plot([r["p_hat"] for r in f9], [r["m_over_m0_current_element"] for r in f9], **kw_pm)
    a.axhline(0.994, color="crimson", ls=":", lw=0.8, label="paper: 0.6 % loss")
    a.set(xlabel="p̂", ylabel="m / m$_0$", title="Fig 9: mass")
    a.ticklabel_format(axis="x", style="sci", scilimits=(0, 0))
    for a in axs.flat:
        a.legend(fontsize=7.5)
    save(fig, RESULTS / "unfolding" / "forward.png", [fe / "meridian.csv", pm / "summary.json"])


if __name__ == "__main__":
    figure_cli(main, __doc__)
