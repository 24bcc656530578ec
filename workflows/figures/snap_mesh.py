"""Figure: mesh independence. Left: the thesis' rule (B.1 specimen, element size t_o/M,
M = 2, 4, 8) — P–ΔV curves to just past P_cr (the runs stop there) and their differences to M = 8
on the rising branch (thesis Fig B.2). Right: our
refinement of P_cr (B = 22) in two mesh families, error against the finest run of each, with the
observed order.

Reads results/snap_through/mesh_study/{study.csv,orders.json,runs/*/path.csv}; writes
results/snap_through/mesh_study.png.
"""

from __future__ import annotations

import numpy as np

from workflows.figures.style import figure_cli, plt, save
from workflows.run.output import RESULTS, read_csv, read_json


def main() -> None:
    base = RESULTS / "snap_through" / "mesh_study"
    rows = read_csv(base / "study.csv")
    orders = read_json(base / "orders.json")
    fig, (ax, bx, cx) = plt.subplots(1, 3, figsize=(13, 4.6))
    sources = [base / "study.csv"]
    curves = {}
    all_curves = read_csv(base / "thesis_rule_curves.csv")
    sources.append(base / "thesis_rule_curves.csv")
    for r in rows:
        if r["study"] != "thesis_rule":
            continue
        path = [c for c in all_curves if f"M{c['M']}" == r["label"]]
        curves[r["label"]] = path
        ax.plot([0] + [p["dV_ml"] for p in path], [0] + [p["p_kPa"] for p in path], "-", lw=1,
                label=f"{r['label']}: {r['n_thickness']} × {r['n_meridian']}, {r['dofs']} dofs")
    ax.set_xlabel("ΔV (ml)")
    ax.set_ylabel("p (kPa)")
    ax.set_title("thesis' rule h = t$_o$/M on its B.1 specimen (t = 2.5 mm)", )
    ax.legend(title="the three curves coincide", title_fontsize=8)
    fine = curves["M8"]
    for label in ("M2", "M4"):
        c = curves[label]
        v = np.linspace(0, min(fine[-1]["dV_ml"], c[-1]["dV_ml"]), 300)

        def interp(path):
            V = np.array([p["dV_ml"] for p in path])
            P = np.array([p["p_kPa"] for p in path])
            # along the path ΔV is not monotone after a snap-back: compare on the rising part
            k = int(np.argmax(P))
            return np.interp(v, V[: k + 1], P[: k + 1], right=np.nan)

        diff = 100 * np.abs(interp(c) - interp(fine)) / np.nanmax(interp(fine))
        bx.plot(v, diff, label=f"M8 − {label} (thesis: {'2.2' if label == 'M4' else '3.1'} % max)")
    bx.set_yscale("log")
    bx.set_xlabel("ΔV (ml), up to P$_{cr}$")
    bx.set_ylabel("|Δp| / max p (%)")
    bx.set_title("curve differences to the finest (thesis Fig B.2, right)")
    bx.legend(loc="lower right")
    for study, label, mk in (("structured_quads_taylor_hood", "structured Q2/Q1 (Taylor–Hood), uniform", "s--"),
                             ("graded_triangles_default", "default: P2+/P1$^{disc}$ triangles, graded", "o-")):
        fam = [r for r in rows if r["study"] == study][:-1]
        q = orders.get(study)
        cx.loglog([r["dofs"] for r in fam], [max(r["rel_diff_to_finest"], 1e-9) * 100 for r in fam], mk,
                  label=f"{label} (order {q:.2f} in h)" if q else label)
    default = next(r for r in rows if r["label"] == "triDC_2")
    cx.plot(default["dofs"], default["rel_diff_to_finest"] * 100, "*", ms=12, color="crimson", label="the default mesh")
    cx.axhline(0.5, color="r", ls=":", lw=0.8, label="0.5 %")
    cx.set_xlabel("dofs")
    cx.set_ylabel("|P$_{cr}$ − P$_{cr}$(finest)| / P$_{cr}$ (%)")
    cx.set_title("our refinement, B = 22: the clamped corner limits the order")
    cx.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16))   # below the panel, off the points
    save(fig, RESULTS / "snap_through" / "mesh_study.png", sources)


if __name__ == "__main__":
    figure_cli(main, __doc__)
