"""Figure: convergence of the unfolding's headlines — the first polar crossing t*_polar, the rim's
relaxation half time, t*_radial, the slow mode's period T1 and the forward rim u_Θ — in every
discretisation parameter. Three panels refine one parameter at a time from the default (elements
through the thickness, elements along the meridian with the polar support, the adaptive step's
error tolerance), the fourth the reference family, all three together, against its Richardson
extrapolation (the reference of every error here). At a fixed tolerance the adaptive step's
sequence changes with the mesh, so a finer mesh can show a larger time error (the meridian panel).

Reads results/unfolding/convergence/study.csv and results/unfolding/reference/{static.csv,
dynamic.csv, reference.json}; writes results/unfolding/convergence.png.
"""

from __future__ import annotations

from workflows.figures.style import figure_cli, plt, save
from workflows.run.output import RESULTS, read_csv, read_json

HEADLINES = [("t_star_polar", "t*_polar", "o"), ("relaxation_half_time", "rim half time", "s"),
             ("t_star_radial", "t*_radial", "^"), ("T1", "T$_1$", "D"), ("rim_u_theta_forward", "forward rim u$_Θ$", "v")]
FLOOR = 1e-6   # errors below this are drawn at it (a log axis)


def _err(value, ref):
    return max(abs(value / ref - 1), FLOOR) * 100


def main() -> None:
    d, rd = RESULTS / "unfolding" / "convergence", RESULTS / "unfolding" / "reference"
    rows = read_csv(d / "study.csv")
    ref = read_json(rd / "reference.json")
    static, dynamic = read_csv(rd / "static.csv"), read_csv(rd / "dynamic.csv")
    refs = {k: ref["headlines"][k]["reference"] for k, _, _ in HEADLINES}
    default = next(r for r in rows if r["label"] == "default")
    fig, axs = plt.subplots(1, 4, figsize=(17, 4.2))
    directions = [("n_thickness", "elements through the thickness", "n_thickness"),
                  ("n_meridian", "elements along the meridian (support scaled with it)", "n_meridian"),
                  ("tol", "local error tolerance of the adaptive step", "tol")]
    for ax, (param, title, prefix) in zip(axs, directions):
        fam = sorted([default] + [r for r in rows if r["label"].startswith(prefix + " ")], key=lambda r: r[param])
        for key, label, mk in HEADLINES:
            pts = [(r[param], _err(r[key], refs[key])) for r in fam if isinstance(r[key], float)]
            ax.loglog([p[0] for p in pts], [p[1] for p in pts], mk + "-", ms=4, label=label)
        ax.axvline(default[param], color="0.6", lw=0.8, ls="--", label="default")
        ax.axhline(0.5, color="r", ls=":", lw=0.8, label="0.5 %")
        ax.set(xlabel=param, ylabel="|value / reference − 1| (%)", title=title)
        ticks = sorted({r[param] for r in fam})
        ax.set_xticks(ticks, [f"{t:g}" for t in ticks])
        ax.minorticks_off()
        if param == "tol":
            ax.invert_xaxis()
    axs[0].legend(fontsize=7)
    ax = axs[3]
    for i, (key, label, mk) in enumerate(HEADLINES):
        seq = static if key in ("T1", "rim_u_theta_forward") else dynamic
        h = ref["headlines"][key]
        q = h.get("observed_order")
        if q is not None:   # every level against the extrapolation
            pts, tag = seq, f" (Richardson, order {q:.2f})"
        else:               # the finest level is the reference: the others against it, and its uncertainty
            pts, tag = seq[:-1], " (finest level; ○ its last change)"
            ax.loglog([seq[-1]["dofs"]], [100 * h["uncertainty"] / abs(refs[key])], mk, mfc="none", color=f"C{i}", ms=6)
        ax.loglog([r["dofs"] for r in pts], [_err(r[key], refs[key]) for r in pts], mk + "-", ms=4, color=f"C{i}",
                  label=label + tag)
    ax.axhline(0.5, color="r", ls=":", lw=0.8)
    fam = ref["family"]
    ax.set(xlabel="dofs", ylabel="|value / reference − 1| (%)",
           title=f"all together (bump {fam['bump']:g}; tol ÷ 8 per level)")
    ax.legend(fontsize=6.5, loc="lower left")
    save(fig, RESULTS / "unfolding" / "convergence.png",
         [d / "study.csv", rd / "static.csv", rd / "dynamic.csv", rd / "reference.json"])


if __name__ == "__main__":
    figure_cli(main, __doc__)
