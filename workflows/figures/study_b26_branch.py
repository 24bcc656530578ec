"""Figure: the B = 26 dome past its n = 2 bifurcation (issue 14, parts 2 and 3) — the pressure–
volume path of the axisymmetric dome beside the coupled-harmonics branch and the imperfect domes,
the n = 2 and n = 4 amplitudes along the branch, and the knock-down of the maximum pressure by
an n = 2 imperfection under either control, with the Koiter fit and the thesis' measurement.

Reads results/studies/b26_branch/{path.csv, summary.json}, results/studies/b26_imperfection/
{paths.csv, peaks.csv, summary.json} and results/snap_through/B26/path.csv; writes
results/studies/b26_branch.png.
"""

from __future__ import annotations

import numpy as np

from workflows.figures.style import SMALL, figure_cli, plt, save
from workflows.run.output import RESULTS, read_csv, read_json

SRC = RESULTS / "studies"


def main() -> None:
    files = {"branch": SRC / "b26_branch" / "path.csv", "branch_summary": SRC / "b26_branch" / "summary.json",
             "imp_paths": SRC / "b26_imperfection" / "paths.csv", "imp_peaks": SRC / "b26_imperfection" / "peaks.csv",
             "imp_summary": SRC / "b26_imperfection" / "summary.json",
             "axisymmetric": RESULTS / "snap_through" / "B26" / "path.csv"}
    branch = [r for r in read_csv(files["branch"]) if r["variant"] == "default"]
    bs = read_json(files["branch_summary"])
    imp = read_csv(files["imp_paths"])
    peaks = [r for r in read_csv(files["imp_peaks"]) if r["variant"] == "default"]
    isum = read_json(files["imp_summary"])
    axis = read_csv(files["axisymmetric"])
    default = next(r for r in bs["runs"] if r["variant"] == "default")
    bif = default["bifurcation"]
    measured = isum["measured_volume_kPa"]

    fig, (a1, a2, a3) = plt.subplots(1, 3, figsize=(16, 5.2))
    # (a) p–ΔV
    a1.plot([r["dV_ml"] for r in axis], [r["p_kPa"] for r in axis], "-", color="0.6", lw=1.5,
            label="axisymmetric dome (Scene S default)")
    on = [r for r in branch if r["phase"] == "branch"]
    pre = [r for r in branch if r["phase"] != "branch"]
    a1.plot([r["dV_ml"] for r in pre], [r["p_kPa"] for r in pre], "o", color="k", ms=3.5,
            label="coupled harmonics 0, 2, 4: axisymmetric states")
    a1.plot([bif["dV_ml"]] + [r["dV_ml"] for r in on], [bif["p_kPa"]] + [r["p_kPa"] for r in on], "o-", color="C3",
            ms=3.5, label="n = 2 branch (perfect dome)")
    a1.plot(bif["dV_ml"], bif["p_kPa"], "*", color="C3", ms=14, label=f"bifurcation {bif['p_kPa']:.3f} kPa")
    cmap = plt.get_cmap("viridis")
    amps = sorted({r["amplitude_over_t"] for r in imp})
    for k, a in enumerate(amps):
        rr = [r for r in imp if r["amplitude_over_t"] == a and r["variant"] == "default"]
        a1.plot([r["dV_ml"] for r in rr], [r["p_kPa"] for r in rr], "-", color=cmap(k / max(1, len(amps) - 1)), lw=1,
                label=f"imperfect, a = {a:g} t")
    a1.axhline(measured, color="C1", ls="--", lw=1, label=f"measured, volume control: {measured:.3f} kPa")
    if default["ended"] == "failed":
        last = on[-1]
        a1.plot(last["dV_ml"], last["p_kPa"], "x", color="C3", ms=10, mew=2)
        a1.annotate(f"branch stops: Newton fails\n(min det F = {last['min_J']:.2f} at the clamped corner)",
                    (last["dV_ml"], last["p_kPa"]), textcoords="offset points", xytext=(-30, -38), fontsize=SMALL,
                    color="C3")
    a1.set_xlim(0, max(6.0, 1.1 * max(r["dV_ml"] for r in on)))
    a1.set_ylim(0, 11)
    a1.set_xlabel("cavity volume change ΔV (ml)")
    a1.set_ylabel("cavity pressure p (kPa)")
    a1.set_title("B = 26: the axisymmetric path, the n = 2 branch and imperfect domes")
    a1.legend(fontsize=SMALL, loc="upper left")

    # (b) amplitudes along the branch
    a2.plot([r["dV_ml"] for r in on], [r["amp2_mm"] for r in on], "o-", color="C3", ms=3.5, label="n = 2")
    a2.plot([r["dV_ml"] for r in on], [r["amp4_mm"] for r in on], "s-", color="C0", ms=3.5, label="n = 4")
    a2b = a2.twinx()
    a2b.plot([r["dV_ml"] for r in on], [r["volume_unstable"] for r in on], "k:", lw=1)
    a2b.plot([r["dV_ml"] for r in on], [r["extra_pivots"] for r in on], "k--", lw=1)
    a2b.set_ylabel("unstable modes: volume control (dotted), pressure control (dashed)")
    a2b.set_ylim(-0.2, 3.2)
    a2.set_xlabel("cavity volume change ΔV (ml)")
    a2.set_ylabel("largest nodal |U$^n$| (mm)")
    a2.set_title("along the branch: harmonic amplitudes and stability")
    a2.legend(fontsize=SMALL, loc="upper left")

    # (c) knock-down
    a = np.array([r["amplitude_over_t"] for r in peaks])
    pp = np.array([np.nan if r["p_max_pressure_kPa"] in ("", None) else r["p_max_pressure_kPa"] for r in peaks])
    pv = np.array([np.nan if r["p_max_volume_kPa"] in ("", None) else r["p_max_volume_kPa"] for r in peaks])
    a3.semilogx(a, pp, "o-", color="C0", label="p$_{max}$, pressure control")
    a3.semilogx(a, pv, "s--", color="C2", mfc="none", ms=9, label="p$_{max}$, volume control")
    a3.axhline(bif["p_kPa"], color="C3", lw=1, label=f"perfect: bifurcation {bif['p_kPa']:.3f} kPa")
    a3.axhline(measured, color="C1", ls="--", lw=1, label=f"measured (volume control) {measured:.3f} kPa")
    ko = isum.get("koiter")
    if ko:
        xs = np.geomspace(a.min(), a.max(), 50)
        a3.semilogx(xs, bif["p_kPa"] * (1 - ko["coefficient"] * xs ** ko["exponent"]), ":", color="k",
                    label=f"1 − p/p$_c$ = {ko['coefficient']:.2f} (a/t)$^{{{ko['exponent']:.2f}}}$ "
                          f"(fit on a ≤ {max(ko['amplitudes']):g} t)")
    chk = isum["knockdown_check"]
    a3.plot(chk["amplitude_over_t"], chk["p_max_kPa"], "x", color="k", ms=9, mew=2,
            label=f"mesh ×2 at a = {chk['amplitude_over_t']:g} t ({100 * chk['rel_diff']:+.2f} %)")
    tr = isum.get("truncation_check")
    if tr:
        a3.plot([r["amplitude_over_t"] for r in tr["rows"]], [r["p_max_kPa"] for r in tr["rows"]], "^", color="C4", ms=8,
                label="harmonics 0–6 (" + ", ".join(f"{100 * r['rel_diff']:+.1f} %" for r in tr["rows"]) + ")")
    if isum.get("amplitude_for_measured"):
        a3.axvline(isum["amplitude_for_measured"], color="C1", lw=0.8, ls=":")
    a3.set_xlabel("n = 2 imperfection amplitude a / t")
    a3.set_ylabel("maximum pressure (kPa)")
    a3.set_title("imperfection sensitivity")
    a3.legend(fontsize=SMALL, loc="lower left")
    save(fig, SRC / "b26_branch.png", list(files.values()))


if __name__ == "__main__":
    figure_cli(main, __doc__)
