"""Figure: speed against accuracy of P_cr over the method axes — element and formulation (mixed
P2+/P1ᵈⁱˢᶜ, Taylor–Hood P2/P1 and P3/P2, penalty P2 and P1), the penalty's κ/μ, and the control
(arc length, volume, pressure) — every point a real run (workflows.studies.pcr_methods), error against the
finest mesh-study run of the specimen. Runs whose path has no pressure maximum are drawn at the
lower bound of their error (the highest pressure traced) with an arrow up. Times are the process
CPU time of each run (`cpu_s`: one run per point, steadier than its wall time on shared cores).

Reads results/studies/pcr_methods/study.csv; writes results/studies/pcr_methods.png.
"""

from __future__ import annotations

from matplotlib.ticker import LogLocator, NullFormatter, ScalarFormatter

from workflows.figures.style import figure_cli, plt, save
from workflows.run.output import RESULTS, read_csv

CSV = RESULTS / "studies" / "pcr_methods" / "study.csv"
# one colour and marker per family; families not listed here get the next of FALLBACK
STYLE = {
    "mixed P2+/P1disc (default)": ("C0", "o"),
    "mixed Taylor–Hood P2/P1": ("C1", "s"),
    "mixed Taylor–Hood P3/P2": ("C2", "D"),
    "penalty P2": ("C3", "v"),
    "penalty P1": ("C4", "^"),
    "penalty P1 refined (κ/μ=1000)": ("C5", "<"),
    "volume control (P2+/P1disc)": ("C6", "P"),
    "pressure control (P2+/P1disc)": ("C7", "X"),
}
FALLBACK = [("C8", "h"), ("C9", "*"), ("k", "p")]
FLOOR = 1e-4   # % : errors below this are drawn at it


def _style(family: str, seen: dict):
    if family not in STYLE and family not in seen:
        seen[family] = FALLBACK[len(seen) % len(FALLBACK)]
    return STYLE.get(family) or seen[family]


def _short(r: dict) -> str:
    """The point's annotation: what distinguishes it inside its family."""
    text = ""
    if r["kappa_over_mu"] != "":
        text = f"κ/μ={r['kappa_over_mu']:g}"
    if r["family"].startswith("penalty P1 refined"):
        text = f"{r['n_thickness']}×{r['n_meridian']}"
    if r["status"] not in ("complete", "limit_point", "volume_limit"):
        text += f" ({r['status'].replace('_', ' ')}" + (" after P_cr)" if r["p_cr_kPa"] != "" else ")")
    return text.strip()


def pareto(ax, rows: list[dict], case: str, seen: dict) -> None:
    sub = [r for r in rows if r["specimen"] == case]
    for family in dict.fromkeys(r["family"] for r in sub):
        color, marker = _style(family, seen)
        fam = [r for r in sub if r["family"] == family]
        pts = [r for r in fam if r["rel_error"] != ""]
        if pts:
            ax.loglog([r["cpu_s"] for r in pts], [max(100 * r["rel_error"], FLOOR) for r in pts], marker,
                      color=color, ls="-" if len(pts) > 1 else "none", lw=0.7, ms=6, label=family)
        bounds = [r for r in fam if r["rel_error"] == "" and r["rel_error_lower_bound"] != ""]
        for r in bounds:
            y = 100 * r["rel_error_lower_bound"]
            ax.loglog([r["cpu_s"]], [y], marker, color=color, mfc="none", ms=7,
                      label=None if pts else family)
            ax.annotate("", (r["cpu_s"], 2.2 * y), (r["cpu_s"], y), arrowprops={"arrowstyle": "->", "color": color})
            ax.set_ylim(top=max(ax.get_ylim()[1], 3.0 * y))
        for r in fam:
            if r["rel_error"] == "" and r["rel_error_lower_bound"] == "":   # failed without a P_cr: listed only
                ax.annotate(f"{r['label']}: {r['status']}", (0.02, 0.02), xycoords="axes fraction", fontsize=8)
                continue
            y = 100 * (r["rel_error"] if r["rel_error"] != "" else r["rel_error_lower_bound"])
            if _short(r):
                ax.annotate(_short(r), (r["cpu_s"], max(y, FLOOR)), fontsize=8, textcoords="offset points",
                            xytext=(4, 2), color=color)
    ref = sub[0]["p_ref_kPa"] if sub else float("nan")
    ax.axhline(0.5, color="r", ls=":", lw=0.8, label="0.5 %")
    ax.xaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set(xlabel="CPU time of the run to just past P$_{cr}$ (s, warm, one core)",
           ylabel="|P$_{cr}$ − P$_{ref}$| / P$_{ref}$ (%)")
    ax.set_title(f"dome {case}: P$_{{cr}}$ by method (P$_{{ref}}$ {ref:.4f} kPa: finest mesh-study run)", fontsize=8.5)


def kappa_panel(ax, rows: list[dict], case: str, seen: dict) -> None:
    """(b): P_cr / P_ref against κ/μ for the penalty families, the mixed results as lines."""
    sub = [r for r in rows if r["specimen"] == case]
    for family in ("penalty P2", "penalty P1"):
        color, marker = _style(family, seen)
        fam = sorted((r for r in sub if r["family"] == family), key=lambda r: r["kappa_over_mu"])
        pts = [r for r in fam if r["p_cr_kPa"] != ""]
        ax.loglog([r["kappa_over_mu"] for r in pts], [r["p_cr_kPa"] / r["p_ref_kPa"] for r in pts], marker + "-",
                  color=color, lw=0.8, label=f"{family} (default mesh)")
        for r in fam:
            value = r["p_cr_kPa"] if r["p_cr_kPa"] != "" else r["p_max_traced_kPa"]
            if value == "":
                continue
            if r["p_cr_kPa"] == "":
                y = r["p_max_traced_kPa"] / r["p_ref_kPa"]
                ax.loglog([r["kappa_over_mu"]], [y], marker, color=color, mfc="none", ms=7)
                ax.annotate("", (r["kappa_over_mu"], 1.3 * y), (r["kappa_over_mu"], y),
                            arrowprops={"arrowstyle": "->", "color": color})
                ax.annotate("no pressure max:\nhighest p traced", (r["kappa_over_mu"], y), fontsize=8, color=color,
                            ha="right", textcoords="offset points", xytext=(-6, -2))
                ax.set_ylim(top=max(ax.get_ylim()[1], 1.4 * y))
            ax.annotate(f"{r['cpu_s']:.2f} s", (r["kappa_over_mu"], value / r["p_ref_kPa"]), fontsize=8,
                        textcoords="offset points", xytext=(4, -8), color=color)
    for family, ls in (("mixed P2+/P1disc (default)", "-"), ("mixed Taylor–Hood P2/P1", "--")):
        r = next((r for r in sub if r["family"] == family and r["control"] == "arclength" and r["p_cr_kPa"] != ""),
                 None)
        if r:
            ax.axhline(r["p_cr_kPa"] / r["p_ref_kPa"], color=_style(family, seen)[0], ls=ls, lw=0.9,
                       label=f"{family}: {r['p_cr_kPa']:.4f} kPa, {r['cpu_s']:.2f} s")
    ax.axhline(1.0, color="k", lw=0.5)
    ax.yaxis.set_major_formatter(ScalarFormatter())
    ax.yaxis.set_minor_formatter(NullFormatter())
    ax.set_yticks([t for t in (0.9, 1, 1.5, 2, 3, 5, 8, 12, 20) if t <= ax.get_ylim()[1]])
    ax.set(xlabel="κ/μ of the penalty U(J) = κ/2 (ln J)²", ylabel="P$_{cr}$ / P$_{ref}$ (CPU time beside)",
           title=f"dome {case}: penalty against mixed, default mesh")
    ax.title.set_fontsize(8.5)
    ax.legend(loc="center left", bbox_to_anchor=(0.0, 0.55))   # the left middle is empty; the upper right holds a note


def main() -> None:
    rows = read_csv(CSV)
    cases = list(dict.fromkeys(r["specimen"] for r in rows))
    with_kappa = [c for c in cases if sum(r["specimen"] == c and r["family"] == "penalty P1" for r in rows) > 1]
    n = len(cases) + len(with_kappa)
    fig, axs = plt.subplots(1, n, figsize=(5.2 * n, 4.8), squeeze=False)
    seen: dict = {}
    for ax, case in zip(axs[0], cases):
        pareto(ax, rows, case, seen)
    handles = {}
    for ax in axs[0][:len(cases)]:      # one legend for the Pareto panels, below them
        for h, label in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(label, h)
    fig.legend(handles.values(), handles.keys(), loc="outside lower center", ncol=5)
    for ax, case in zip(axs[0][len(cases):], with_kappa):
        kappa_panel(ax, rows, case, seen)
    save(fig, RESULTS / "studies" / "pcr_methods.png", [CSV])


if __name__ == "__main__":
    figure_cli(main, __doc__)
