"""Figure: the FE collapse of the opened shell (both supports) — the rim's meridional and radial
displacements against time with the paper's reported collapse times, the short-time relaxation,
and the modal content of the forward state (why the response is not the paper's simple harmonic
motion).

Reads results/unfolding/{paper,clamped}/ and results/unfolding/paper_model/ (if present); writes
results/unfolding/collapse.png.
"""

from __future__ import annotations

from parameters.published import PAPER
from workflows.figures.style import figure_cli, plt, save
from workflows.run.output import RESULTS, read_csv, read_json


def load(case):
    d = RESULTS / "unfolding" / case
    return read_csv(d / "timeseries.csv"), read_json(d / "summary.json"), read_csv(d / "modes.csv"), d


def main() -> None:
    fig, axs = plt.subplots(2, 2, figsize=(12, 8))
    sources = []
    model = RESULTS / "unfolding" / "paper_model"
    for case, col in (("paper", "C0"), ("clamped", "C1")):
        ts, s, modes, d = load(case)
        sources += [d / "timeseries.csv", d / "summary.json"]
        t = [r["t"] for r in ts]
        axs[0, 0].plot(t, [r["rim_u_theta"] for r in ts], "-", color=col, lw=0.9,
                       label=f"FE, {case} support: rim mean u$_Θ$")
        axs[0, 0].plot(t, [r["rim_u_theta_elastic"] for r in ts], ":", color=col, lw=0.9,
                       label="  … without the axial translation of the pole")
        axs[0, 1].plot(t, [r["rim_u_R_inner"] for r in ts], "-", color=col, lw=0.9,
                       label=f"FE, {case}: u$_R$(R$_I$, Θ$_{{op}}$), t* = {s['t_star_radial']:.2f}")
        short = [r for r in ts if r["t"] <= 0.6]
        axs[1, 0].plot([r["t"] for r in short], [r["rim_u_theta"] / ts[0]["rim_u_theta"] for r in short], "-",
                       color=col, label=f"FE {case}: half time {s['relaxation_half_time']:.4f}")
        axs[1, 1].semilogy([m["period"] for m in modes], [max(m["energy_share"], 1e-12) for m in modes], "o-",
                           color=col, ms=4, label=f"{case}: T$_1$ = {modes[0]['period']:.1f}")
    if (model / "fig10_polar_collapse.csv").exists():
        rows = read_csv(model / "fig10_polar_collapse.csv")
        keys = [k for k in rows[0] if k != "t_hat"]
        # the paper's model falls from +ε g to −ε g within t < 0.01: drawn at its own scale only in the
        # zoom (normalised by its value at release); on the 15 γ axis it would be a vertical line
        # ten times taller than the FE signal
        y = [r[keys[0]] for r in rows]
        axs[1, 0].plot([r["t_hat"] for r in rows], [v / y[0] for v in y], "k--", lw=1,
                       label="paper's model ε h(Θ$_{op}$, t)")
        sources.append(model / "fig10_polar_collapse.csv")
    for ax in (axs[0, 0], axs[1, 0]):
        ax.axvline(PAPER["t_star_polar"], color="crimson", ls=":", lw=1, label=f"paper t* = {PAPER['t_star_polar']}")
    axs[0, 1].axvline(PAPER["t_star_radial"], color="crimson", ls=":", lw=1, label=f"paper radial t* ≈ {PAPER['t_star_radial']}")
    axs[0, 0].set_title("rim meridional displacement (the paper's t* at the left edge; its model: below)")
    axs[0, 1].set_title("radial displacement at the inner rim corner")
    axs[1, 0].set_title("first 0.6 γ: the rim's elastic relaxation against the paper's model")
    axs[1, 1].set_title("modal content of the forward state (mass-norm share)")
    axs[0, 0].set_ylabel("u$_Θ$ (units of R$_I$)")
    axs[0, 1].set_ylabel("u$_R$ (units of R$_I$)")
    axs[1, 1].set_ylabel("share of the forward state")
    for ax in axs.flat:
        ax.legend(loc="lower right" if ax is axs[1, 1] else "upper right")   # where each panel is empty
    for ax in (axs[0, 0], axs[0, 1], axs[1, 0]):
        ax.set_xlabel("t (units of γ)")
    axs[1, 1].set_xlabel("natural period (units of γ)")
    axs[1, 0].set_ylabel("u$_Θ$(t) / u$_Θ$(0)")
    save(fig, RESULTS / "unfolding" / "collapse.png", sources)


if __name__ == "__main__":
    figure_cli(main, __doc__)
