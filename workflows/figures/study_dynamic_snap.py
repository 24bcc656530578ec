"""Figure: the dynamic snap-through of the B = 22 dome (generalized-α) under a pressure ramp and a
pump flow: pole displacement and kinetic energy against time, and the dynamic p–ΔV trajectories
on the quasi-static arc-length path.

Reads results/studies/dynamic_snap/{summary.json, <case>/timeseries.csv} and
results/snap_through/<specimen>/path.csv; writes results/studies/dynamic_snap.png.
"""

from __future__ import annotations

from workflows.figures.style import figure_cli, plt, save
from workflows.run.output import RESULTS, read_csv, read_json

SRC = RESULTS / "studies" / "dynamic_snap"


def _t_ref(case: dict) -> float:
    """The time at which the quasi-static drive reaches the limit point."""
    return case.get("t_quasi_static_p_cr_s") or case["t_quasi_static_dV_cr_s"]


def main() -> None:
    summary = read_json(SRC / "summary.json")
    qs = summary["quasi_static"]
    path_csv = RESULTS / "snap_through" / summary["specimen"] / "path.csv"
    path = read_csv(path_csv)
    fig, (a1, a2, a3) = plt.subplots(1, 3, figsize=(14, 4.9))
    for i, case in enumerate(summary["cases"]):
        rows = read_csv(SRC / case["name"] / "timeseries.csv")
        tr = _t_ref(case)
        t = [r["t_s"] / tr for r in rows]
        rate = f"{case['rate']:g} kPa/s" if case["drive"] == "pressure_ramp" else f"{case['rate']:g} ml/s"
        label = f"{case['drive'].replace('_', ' ')} {rate}, Δt = {case['dt'] * 1e3:g} ms"
        a1.plot(t, [r["pole_uz_mm"] for r in rows], color=f"C{i}", label=label)
        a2.semilogy(t, [max(r["kinetic_mJ"], 1e-12) for r in rows], color=f"C{i}", label=label)
        a3.plot([r["dV_ml"] for r in rows], [r["p_kPa"] for r in rows], color=f"C{i}", label=label, lw=1.2)
        if case["snap_duration_s"] is not None:
            t0, t1 = case["t_pass_limit_deflection_s"] / tr, case["t_pole_at_base_s"] / tr
            a1.axvspan(t0, t1, color=f"C{i}", alpha=0.12)
            a1.annotate(f"{case['snap_duration_s'] * 1e3:.1f} ms", (t1, qs["pole_uz_cr_mm"] * 1.5), color=f"C{i}",
                        fontsize=8)
    a1.axhline(qs["pole_uz_cr_mm"], color="k", ls=":", lw=0.8, label="quasi-static limit-point deflection")
    a1.axvline(1.0, color="0.6", lw=0.6)
    a1.set_xlabel("t / (time the quasi-static drive reaches the limit point)")
    a1.set_ylabel("outer pole u$_z$ (mm)")

    a1.set_title(f"snap (shaded: limit deflection → base plane); T0 = {summary['T0_s'] * 1e3:.1f} ms dry", fontsize=9)
    a2.axvline(1.0, color="0.6", lw=0.6)
    a2.set_xlabel("t / (time to the limit point, quasi-static)")
    a2.set_ylabel("kinetic energy (mJ)")
    a2.set_ylim(bottom=1e-6)
    a2.set_title("kinetic energy", fontsize=9)
    a3.plot([r["dV_ml"] for r in path], [r["p_kPa"] for r in path], "k--", lw=1.5, label="quasi-static (arc length)")
    a3.axhline(qs["p_cr_kPa"], color="r", ls=":", lw=0.8, label=f"P$_{{cr}}$ = {qs['p_cr_kPa']:.3f} kPa")
    a3.set_xlabel("ΔV (ml)")
    a3.set_ylabel("p (kPa)")
    a3.set_xlim(0, max(r["dV_ml"] for r in path))
    a3.set_ylim(0, qs["p_cr_kPa"] * 1.3)
    # one legend for all panels, below them (in the panels it would cover the ends of the snaps)
    handles = {}
    for ax in (a1, a3):
        for h, label in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(label, h)
    fig.legend(handles.values(), handles.keys(), loc="outside lower center", ncol=4)
    a3.set_title("dynamic trajectories on the quasi-static path", fontsize=9)
    fig.suptitle(f"dynamic snap-through of {summary['specimen'].replace('B', 'B = ')} (generalized-α, "
                 f"ρ = {summary['density_g_mm3'] * 1e3:.1f} g/cm³, dome inertia only: no added water mass)", fontsize=10)
    save(fig, RESULTS / "studies" / "dynamic_snap.png", [SRC / "summary.json", path_csv])


if __name__ == "__main__":
    figure_cli(main, __doc__)
