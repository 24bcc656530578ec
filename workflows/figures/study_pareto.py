"""Figure: speed against accuracy, every point a real run — P_cr of the B = 22 dome over mesh
families (structured Q2/Q1 Taylor–Hood vs the default graded P2+/P1ᵈⁱˢᶜ); the unfolding over
its three discretisation parameters (elements through the thickness, along the meridian, the
adaptive step's tolerance): the worst of its five headline errors against the CPU time of the
whole run (forward, 8 modes, collapse) relative to the default's in the same study (the
convergence study and the history's ρ∞ runs are made at different times, on a machine whose speed
varies 2–3× by the hour: only ratios within one run compare); and over model fidelity at the
default discretisation (frozen tangent, full Newton, linearised, modal superposition). Errors
against each headline's converged reference (results/unfolding/reference).

Reads results/snap_through/mesh_study/study.csv, results/unfolding/convergence/study.csv,
results/unfolding/history/study.csv (ρ∞ and the previous default, built with the reference) and
results/studies/fidelity/study.csv; writes results/studies/pareto.png.
"""

from __future__ import annotations

import math

from workflows.figures.style import figure_cli, plt, save
from workflows.run.output import RESULTS, read_csv


def _plain_ticks(ax) -> None:
    """Seconds as plain numbers on a log axis (not 2×10⁰)."""
    from matplotlib.ticker import FormatStrFormatter

    ax.xaxis.set_major_formatter(FormatStrFormatter("%g"))
    ax.xaxis.set_minor_formatter(FormatStrFormatter("%g"))
    ax.tick_params(axis="x", which="minor", labelsize=6)


def main() -> None:
    mesh = read_csv(RESULTS / "snap_through" / "mesh_study" / "study.csv")
    fid = read_csv(RESULTS / "studies" / "fidelity" / "study.csv")
    conv = read_csv(RESULTS / "unfolding" / "convergence" / "study.csv")
    history = read_csv(RESULTS / "unfolding" / "history" / "study.csv")
    # each study's points in units of its own default run's CPU time
    for runs in (conv, history):
        base = next(r for r in runs if r["label"] == "default")["cpu_s"]
        for r in runs:
            r["cost"] = r["cpu_s"] / base
    history = [r for r in history if r["label"] != "default"]
    fig, axs = plt.subplots(1, 3, figsize=(15, 4.2))
    ref = max((r for r in mesh if r["study"] == "graded_triangles_default"), key=lambda r: r["dofs"])["p_cr_kPa"]
    for study, label, mk in (("structured_quads_taylor_hood", "structured Q2/Q1 Taylor–Hood", "s--"),
                             ("graded_triangles_default", "graded P2+/P1ᵈⁱˢᶜ (default family)", "o-")):
        fam = [r for r in mesh if r["study"] == study and r["p_cr_kPa"] != ref]   # the reference is not a point
        axs[0].loglog([r["wall_s"] for r in fam], [max(abs(r["p_cr_kPa"] / ref - 1), 1e-6) * 100 for r in fam], mk,
                      label=label)
        for r in fam:
            axs[0].annotate(f"{r['n_thickness']}×{r['n_meridian']}", (r["wall_s"], max(abs(r["p_cr_kPa"] / ref - 1), 1e-6) * 100),
                            fontsize=5, textcoords="offset points", xytext=(3, 2))
    axs[0].axhline(0.5, color="r", ls=":", lw=0.8, label="0.5 %")
    axs[0].set(xlabel="wall time of the run to just past P$_{cr}$ (s)", ylabel="|P$_{cr}$ − P$_{cr}$,ref| / P$_{cr}$,ref (%)",
               title=f"dome B = 22: P_cr (ref. {ref:.4f} kPa, finest graded mesh)")
    axs[0].legend(fontsize=7)
    # the unfolding over its discretisation: worst headline error against cost
    ax = axs[1]
    families = [("n_thickness", "thickness elements (others default)", "o-"),
                ("n_meridian", "meridian elements (others default)", "s-"),
                ("tol ", "tolerance (others default)", "^-"), ("front", "other thickness × tolerance", "D"),
                ("rho_inf", "ρ∞ (others default)", "P"), ("previous", "previous default mesh (uniform 2×96)", "X")]
    labelled = []     # (log10 cpu, log10 error) of the points labelled so far
    for prefix, label, mk in families:
        fam = sorted((r for r in conv + history if r["label"].startswith(prefix) and isinstance(r["worst_error"], float)),
                     key=lambda r: r["cost"])
        ax.loglog([r["cost"] for r in fam], [100 * r["worst_error"] for r in fam], mk, ms=4, lw=0.8, label=label)
        for r in fam:
            step = f"Δt {r['dt']:g}" if isinstance(r["dt"], float) else f"{r['tol']:g}"
            tag = f"ρ∞ {r['rho_inf']:g}" if prefix == "rho_inf" else f"{r['n_thickness']}×{r['n_meridian']}, {step}"
            at = (math.log10(r["cost"]), math.log10(100 * r["worst_error"]))
            # runs that land together (ρ∞ 0.65 and tol 4e-3 miss the same crossing): one label a line lower
            below = sum(abs(at[0] - x) < 0.05 and abs(at[1] - y) < 0.08 for x, y in labelled)
            labelled.append(at)
            ax.annotate(tag, (r["cost"], 100 * r["worst_error"]),
                        fontsize=4.5, textcoords="offset points", xytext=(3, 2 - 6 * below))
    d = next(r for r in conv if r["label"] == "default")
    ax.loglog([1.0], [100 * d["worst_error"]], "k*", ms=11,
              label=f"default ({d['n_thickness']}×{d['n_meridian']}, tol {d['tol']:g}): {d['cpu_s']:.2f} s in this study")
    ax.axhline(0.5, color="r", ls=":", lw=0.8, label="0.5 %")
    ax.set(xlabel="CPU time of the run (forward, 8 modes, collapse) / the default's in the same study",
           ylabel="worst of the five headline errors (%)",
           title="unfolding: mesh × thickness × tolerance")
    ax.legend(fontsize=6)
    _plain_ticks(ax)
    # model fidelity at the default discretisation
    ax = axs[2]
    keys = [("t_star_radial_error", "t*_radial", "o"), ("relaxation_half_time_error", "rim half time", "s"),
            ("t_star_polar_error", "t*_polar", "^")]
    models = list(dict.fromkeys(r["model"] for r in fid))
    for i, model in enumerate(models):
        r = next(x for x in fid if x["model"] == model)
        for key, label, mk in keys:
            if isinstance(r[key], float):
                ax.loglog([r["cpu_s"]], [max(r[key], 1e-7) * 100], mk, color=f"C{i}", ms=5,
                          label=model if key == keys[0][0] else None)
    ax.axhline(0.5, color="r", ls=":", lw=0.8)
    ax.set(xlabel="CPU time of the collapse (s)", ylabel="error against the reference (%)",
           title="unfolding: model fidelity (○ t*_radial, □ half time, △ t*_polar)")
    ax.legend(fontsize=6)
    save(fig, RESULTS / "studies" / "pareto.png",
         [RESULTS / "snap_through" / "mesh_study" / "study.csv", RESULTS / "unfolding" / "convergence" / "study.csv",
          RESULTS / "unfolding" / "history" / "study.csv", RESULTS / "studies" / "fidelity" / "study.csv"])


if __name__ == "__main__":
    figure_cli(main, __doc__)
