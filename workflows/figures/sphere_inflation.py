"""Figure: the FE inflation curve of the thick sphere on the closed form, and its convergence.

Reads results/verification/sphere_inflation/{path,refinement}.csv; writes
results/verification/sphere_inflation.png.
"""

from __future__ import annotations

import numpy as np

from workflows.figures.style import figure_cli, load_meta, plt, save
from workflows.models import closed_forms
from workflows.run.output import RESULTS, read_csv


def main() -> None:
    data = RESULTS / "verification" / "sphere_inflation"
    rows, refinement = read_csv(data / "path.csv"), read_csv(data / "refinement.csv")
    params = load_meta(data)["parameters"]["sphere_inflation"]
    ratio, mu = params["ratio"], params["mu"]
    lam_max, p_max = closed_forms.sphere_pressure_maximum(ratio, mu)

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 3.9), gridspec_kw={"width_ratios": [1.3, 1]})
    lam = np.linspace(1.0, 2.6, 400)
    ax.plot(lam, closed_forms.sphere_pressure(lam, ratio, mu) / mu, "k-", lw=1, label="closed form")
    ax.plot([r["lambda_a_fe"] for r in rows], [r["p"] / mu for r in rows], "o", ms=4, mfc="none",
            color="C0", label=f"FE, pressure control ({params['n_thickness']}×{params['n_meridian']} Q2/Q1)")
    ax.plot([lam_max], [p_max / mu], "kx", ms=7)
    ax.annotate(f"$P_{{max}}$ = {p_max / mu:.4f} μ at λ$_a$ = {lam_max:.3f}", (lam_max, p_max / mu),
                textcoords="offset points", xytext=(8, -16))
    ax.set_xlabel("inner stretch λ$_a$")
    ax.set_ylabel("pressure P / μ")
    ax.set_title(f"thick neo-Hookean sphere, A/B = {ratio:g}")
    ax.legend(loc="lower right")

    h = np.array([r["h"] for r in refinement])
    n = [r["n_thickness"] for r in refinement]
    for key, label, style in (("max_pressure_error", "max |P_FE − P(λ_FE)| / P", "o-"),
                              ("max_stretch_error", "max |λ_FE − λ(P)| / (λ(P) − 1)", "s--")):
        err = np.array([r[key] for r in refinement])
        bx.loglog(h, err, style, ms=4, label=label)
    slope = np.polyfit(np.log(h), np.log([r["max_pressure_error"] for r in refinement]), 1)[0]
    bx.axhline(5e-3, color="r", lw=0.8, ls=":", label="0.5 % target")
    bx.set_xticks(h, [f"{a}×{r['n_meridian']}" for a, r in zip(n, refinement)])
    bx.minorticks_off()
    bx.set_xlabel("mesh: elements through the wall × along the meridian")
    bx.set_ylabel("relative error along the path")
    bx.set_title(f"mesh refinement: observed order {slope:.2f}")
    bx.legend(loc="lower right")
    save(fig, RESULTS / "verification" / "sphere_inflation.png", [data / "path.csv", data / "refinement.csv"])


if __name__ == "__main__":
    figure_cli(main, __doc__)
