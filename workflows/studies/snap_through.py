"""Scene S studies built on workflows.snap_through: the summary table and mesh independence.

    python -m workflows.studies.snap_through summary   # results/snap_through/summary.csv
    python -m workflows.studies.snap_through mesh      # results/snap_through/mesh_study/

`mesh` runs (a) the thesis' rule (B.1 specimen A = 22, B = 18, t = 2.5 mm, θ = 65°: element size
t_o / M with t_o = t/2, M = 2, 4, 8) with our default element, comparing the P–ΔV curves the way the
thesis does (max relative pressure difference at equal ΔV), and (b) our own refinement of P_cr for
the B = 22 specimen in two mesh families: structured quadrilaterals with Taylor–Hood (uniform: the
clamped-corner singularity makes P_cr converge at first order) and the default unstructured
triangles graded toward the base corners; the observed order of P_cr from successive levels.

Every run stops at a pole depth just past its P_cr (PAST_PCR; the rest of the path is not used:
(a) compares the curves on the rising branch, (b) compares P_cr), so `wall_s` is the time of a run
to just past P_cr. The path up to the stop is the full run's, step for step, so P_cr and ΔV_cr
are the full run's to the last digit. A run whose path has no P_cr by its stop is re-run to the
scene's default stop depth (and says so).
"""

from __future__ import annotations

import re
import time
from dataclasses import replace

import numpy as np
from mpi4py import MPI

from parameters import ParameterError
from parameters.published import MESH_STUDY_SPECIMEN, SPECIMENS
from workflows.run.cli import Parser, run_cli, say
from workflows.run.output import atomic_write, begin_set, read_csv, read_json, result_path, write_csv, write_json
from workflows.run.provenance import write_meta

# Pole depths (fraction of the dome height below the base plane; negative: above it) just past
# P_cr on every mesh of the study: P_cr lies at depth ≈ −0.76 (the B.1 specimen), −0.78 (B = 22),
# −0.65 (B = 18) and −0.98 (B = 26, whose pole first rises); the scene's default is 0.25.
PAST_PCR = {"thesis_rule": -0.7, "B18": -0.5, "B22": -0.7, "B26": -0.9}
SUMMARY_COLUMNS = ["case", "A_mm", "B_mm", "t_mm", "theta_deg", "p_cr_kPa", "dV_cr_ml", "snap_back",
                   "dV_volume_max_ml", "p_min_after_snap_kPa", "energy_released_mJ", "energy_complete", "dofs",
                   "wall_s", "steps", "status"]


def summary(cases=tuple(SPECIMENS), name: str = "summary.csv") -> list[dict]:
    """Collect results/snap_through/<case>/summary.json into one CSV (one row per case)."""
    rows = []
    for case in cases:
        path = result_path("snap_through", case, "summary.json")
        if not path.exists():
            raise ParameterError("case", case, f"a case with results ({path} is missing: run it first)")
        s = read_json(path)
        rows.append({k: ("" if s.get(k) is None else s.get(k)) for k in SUMMARY_COLUMNS})
    write_csv(result_path("snap_through", name), rows, SUMMARY_COLUMNS)
    return rows


def _curve_difference(fine: list[dict], coarse: list[dict]) -> float:
    """Max |p_coarse − p_fine| / max p_fine at equal ΔV on the rising branch up to P_cr (as in B.2)."""
    def rising(rows):
        out = []
        for r in rows:
            if out and r["p_kPa"] < out[-1][1]:
                break
            out.append((r["dV_ml"], r["p_kPa"]))
        return np.array(out)

    f, c = rising(fine), rising(coarse)
    v = np.linspace(0.0, min(f[-1, 0], c[-1, 0]), 200)
    pf, pc = np.interp(v, f[:, 0], f[:, 1]), np.interp(v, c[:, 0], c[:, 1])
    return float(np.max(np.abs(pc - pf)) / np.max(pf))


def mesh_study(comm: MPI.Comm = MPI.COMM_WORLD) -> None:
    # here, not at the top: `summary` (three steps of make figures) only reads JSON, and the scene
    # (gmsh, scipy.optimize) costs ~1 s of CPU to import
    from scenes.dome import DomeParams
    from workflows.snap_through import run

    t0 = time.perf_counter()
    result_set = begin_set("snap_through", "mesh_study", comm=comm)
    out = result_set.path
    rows = []

    def one(study, label, params, past_pcr):
        stop = past_pcr
        s = run(replace(params, stop_depth=stop), comm, out / "runs" / label, quiet=True, write_fields=False,
                checkpoint=False)
        if s["p_cr_kPa"] is None:
            stop = params.stop_depth
            say(comm, f"  {label}: no P_cr before the pole is {past_pcr:g} of the height below the base plane; "
                      f"re-run to {params.stop_depth:g}")
            s = run(params, comm, out / "runs" / label, quiet=True, write_fields=False, checkpoint=False)
            if s["p_cr_kPa"] is None:
                raise RuntimeError(f"mesh study run {label} found no P_cr (status {s['status']})")
        path = read_csv(out / "runs" / label / "path.csv") if comm.rank == 0 else []
        row = {"study": study, "label": label, "n_thickness": params.n_thickness, "n_meridian": params.n_meridian,
               "cell": params.cell, "pressure_element": params.pressure_element,
               "corner_refinement": params.corner_refinement, "dofs": s["dofs"], "p_cr_kPa": s["p_cr_kPa"],
               "dV_cr_ml": s["dV_cr_ml"], "wall_s": s["wall_s"], "stop_depth": stop,
               "status": s["status"]}
        rows.append(row)
        say(comm, f"  {label}: {s['dofs']} dofs, P_cr = {s['p_cr_kPa']:.5f} kPa, {s['wall_s']:.1f} s")
        return path

    # (a) the thesis' rule M = 2, 4, 8 on its B.1 specimen (uniform element size t/(2M))
    g = MESH_STUDY_SPECIMEN
    length = DomeParams(**g).geometry.meridian_length()
    curves = {}
    for M in (2, 4, 8):
        h = g["t"] / (2 * M)
        p = DomeParams(**g, n_thickness=2 * M, n_meridian=int(np.ceil(length / h)), corner_refinement=1.0)
        curves[M] = one("thesis_rule", f"M{M}", p, PAST_PCR["thesis_rule"])
    if comm.rank == 0:
        for M in (2, 4):
            rows[[r["label"] for r in rows].index(f"M{M}")]["max_curve_difference_to_M8"] = \
                _curve_difference(curves[8], curves[M])
    # (b) our refinement of P_cr, B = 22, two families
    b22 = SPECIMENS["B22"]
    for n in (2, 4, 6, 8, 12):
        one("structured_quads_taylor_hood", f"quadTH_{n}", DomeParams(
            **b22, cell="quadrilateral", pressure_element="continuous", corner_refinement=1.0,
            n_thickness=n, n_meridian=12 * n), PAST_PCR["B22"])
    for n in (1, 2, 3, 4, 6):
        one("graded_triangles_default", f"triDC_{n}", DomeParams(**b22, n_thickness=n, n_meridian=12 * n),
            PAST_PCR["B22"])
    # the default family for the other two specimens: is the default mesh within 0.5 % there too?
    for case in ("B18", "B26"):
        for n in (1, 2, 3):
            one(f"graded_triangles_default_{case}", f"triDC_{case}_{n}",
                DomeParams(**SPECIMENS[case], n_thickness=n, n_meridian=12 * n), PAST_PCR[case])
    # observed order and error against the finest run of each family
    orders = {}
    for study in ("structured_quads_taylor_hood", "graded_triangles_default", "graded_triangles_default_B18",
                  "graded_triangles_default_B26"):
        fam = [r for r in rows if r["study"] == study]
        ref = fam[-1]["p_cr_kPa"]
        for r in fam:
            r["rel_diff_to_finest"] = abs(r["p_cr_kPa"] - ref) / ref
        h = np.array([1.0 / r["n_thickness"] for r in fam])
        p = np.array([r["p_cr_kPa"] for r in fam])
        # three-level estimate from the last three levels (non-uniform ratios: solve for q)
        q = _observed_order(h[-3:], p[-3:])
        orders[study] = q
        for r in fam:
            r["observed_order"] = q
    write_csv(out / "study.csv", rows, comm=comm)
    table = ["| specimen | mesh | dofs | P_cr (kPa) | vs finest of its family |", "|---|---|---|---|---|"]
    for r in rows:
        if r["study"].startswith("graded_triangles_default"):
            case = r["study"].rsplit("_", 1)[-1] if r["study"] != "graded_triangles_default" else "B22"
            table.append(f"| {case} | {r['n_thickness']} × {r['n_meridian']}{' (default)' if r['n_thickness'] == 2 else ''}"
                         f" | {r['dofs']} | {r['p_cr_kPa']:.4f} | {100 * r['rel_diff_to_finest']:.3f} % |")
    if comm.rank == 0:
        with atomic_write(out / "p_cr_table.md") as fh:
            fh.write("\n".join(table) + "\n")
    # the thesis-rule curves in one small file (the per-run folders under runs/ are not committed)
    write_csv(out / "thesis_rule_curves.csv", [{"M": M, "dV_ml": r["dV_ml"], "p_kPa": r["p_kPa"]}
                                               for M, path in curves.items() for r in path], comm=comm)
    write_json(out / "orders.json", orders, comm)
    write_meta(out, {"thesis_rule_specimen": g, "refinement_specimen": b22}, time.perf_counter() - t0, comm,
               results={"orders": orders})
    out = result_set.commit()
    say(comm, f"mesh study: observed orders {orders} → {out}")


def _observed_order(h: np.ndarray, p: np.ndarray) -> float | None:
    """q from three levels p_i = p* + C h_i^q (bisection on the ratio of differences)."""
    target = (p[1] - p[0]) / (p[2] - p[1])
    f = lambda q: (h[1] ** q - h[0] ** q) / (h[2] ** q - h[1] ** q) - target  # noqa: E731
    lo, hi = 0.05, 8.0
    if not np.isfinite(target) or f(lo) * f(hi) > 0:
        return None   # not in the asymptotic range: no order to report
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(lo) * f(mid) > 0 else (lo, mid)
    return 0.5 * (lo + hi)


def plan(argv=None):
    """The validated command line (nothing written)."""
    parser = Parser("python -m workflows.studies.snap_through", __doc__)
    parser.add_argument("study", choices=["summary", "mesh"])
    parser.add_argument("--cases", default=",".join(SPECIMENS), help="for summary: cases to collect")
    parser.add_argument("--name", default="summary.csv", help="for summary: output file name")
    args = parser.parse(argv)
    if not re.fullmatch(r"[A-Za-z0-9_.+-]+\.csv", args.name) or args.name.startswith("."):
        raise ParameterError("name", args.name, "a file name ending in .csv (letters, digits, _ . + -)")
    cases = [c for c in args.cases.split(",") if c]
    bad = next((c for c in cases if not re.fullmatch(r"[A-Za-z0-9_.+-]+", c) or c.startswith(".")), None)
    if not cases or bad is not None:
        raise ParameterError("cases", bad or args.cases, "case folder names separated by commas")
    return args


def main(argv=None) -> None:
    args = plan(argv)
    if args.study == "summary":
        rows = summary(tuple(c for c in args.cases.split(",") if c), args.name)
        say(MPI.COMM_WORLD, "\n".join(f"{r['case']}: P_cr = {r['p_cr_kPa']} kPa" for r in rows))
    else:
        mesh_study()


if __name__ == "__main__":
    run_cli(main)
