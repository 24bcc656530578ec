"""Speed against accuracy of the dome's critical pressure over the method axes (the mesh axis is
charted by `snap_through_studies mesh`): element degree and formulation, the penalty's κ/μ, and
the control.

    python -m workflows.studies.pcr_methods                    # B22 and B26 (about 25 s on one core)
    python -m workflows.studies.pcr_methods --specimens B22 [--quiet]

Every point is a real run of workflows.snap_through on the default graded mesh (2 × 24) unless its
label says otherwise, timed around the whole run (meshing, set-up, the path to just past P_cr, its
result files) at the first stop that reaches P_cr: `cpu_s`, the process CPU time (what the figure
plots: steadier than the wall time when other jobs share the cores), and `wall_s`
(time.perf_counter; with `--repeats` above 1, the fastest of that many identical runs and its CPU
time; `wall_all_attempts_s` adds the shallower stops tried before). The default is one run per
point: the conclusions rest on the errors (identical in every repeat) and on factors of 2 and more
in time between methods, not on the last tens of percent of a time (two sessions of the whole study
on the shared machine, one at the best of 2, gave CPU times 0.57–0.95× each other's, run by run).
Warm: before the timed runs every distinct set of forms (energy, κ/μ, degree, pressure element) is
compiled by a throw-away run on a 1 × 12 mesh, whose time is reported separately (`warmup_s`: FFCx
compilation when its disk cache is cold; the first one also pays the process's start-up of gmsh,
MUMPS and the form loader).

    (a) formulation: mixed P2+bubble/P1ᵈⁱˢᶜ (the default), Taylor–Hood P2/P1 and P3/P2, and the
        displacement-only penalty energy `neo_hookean_nearly_incompressible` in P2 and P1;
    (b) penalty against mixed: κ/μ = 10, 100, 1000, 10000 in P1 and P2 (and P1 at κ/μ = 1000 on
        two refined meshes: does the locking go away?);
    (c) control on the default element and mesh: arc length, volume control, pressure control.
        Pressure control cannot pass the maximum: its P_cr is its last converged pressure (the
        path's highest), since no extremum lies inside its traced path for locate_extrema.

Error = |P_cr − P_ref| / P_ref with P_ref the finest run of the specimen's default family in
results/snap_through/mesh_study/study.csv (or, if that file lacks it, our own 6 × 72 run). A run
stops at a pole depth just past P_cr; if its path has no pressure maximum by then (the locked P1
runs are much stiffer), it is re-run with the next stop of STOP_LADDER, down to the scene's
default. Runs whose path has no maximum at all are recorded as `no_limit_point` with the highest
pressure traced (a lower bound of their P_cr), failed runs with their status and reason.

Writes results/studies/pcr_methods/{study.csv, summary.json (P_ref, P1 locking factors, times),
meta.json}; per-run folders under runs/ (not committed).
"""

from __future__ import annotations

import re
import time
from dataclasses import dataclass

from mpi4py import MPI

from parameters import ParameterError, check_positive_int
from scenes.dome import SPECIMENS, DomeParams
from workflows.run.cases import folder_for
from workflows.run.cli import Parser, integer, run_cli, say, validate_out, with_unit
from workflows.run.identity import RunIdentity
from workflows.run.output import ResultSet, read_csv, result_path, write_csv, write_json
from workflows.run.progress import teller
from workflows.run.provenance import write_meta
from workflows.snap_through import run

PENALTY = "neo_hookean_nearly_incompressible"
KAPPAS = (10.0, 100.0, 1000.0, 10000.0)
# Pole depths (fraction of the dome height below the base plane; negative: above it) at which a run
# stops, tried in turn until its path has passed the pressure maximum. P_cr lies at depth ≈ −0.81
# (B22) and ≈ −0.98 (B26, whose pole first rises) for the converged formulations.
STOP_LADDER = {"B18": (-0.7, -0.3, 0.25), "B22": (-0.7, -0.3, 0.25), "B26": (-0.9, -0.3, 0.25)}
WARMUP = {"n_thickness": 1, "n_meridian": 12, "max_steps": 2}      # the throw-away runs
REFERENCE_MESH = {"n_thickness": 6, "n_meridian": 72}               # own reference, if needed
COLUMNS = ["specimen", "family", "label", "formulation", "degree", "pressure_element", "energy", "kappa_over_mu",
           "control", "n_thickness", "n_meridian", "dofs", "stop_depth", "attempts", "steps", "p_cr_kPa",
           "p_cr_source", "p_max_traced_kPa", "p_ref_kPa", "rel_error", "rel_error_lower_bound", "wall_s",
           "cpu_s", "wall_all_attempts_s", "warmup_s", "min_J_path", "status", "detail"]


@dataclass(frozen=True)
class Method:
    family: str
    label: str
    fields: dict          # DomeParams fields beyond the specimen's geometry


def _penalty(degree: int, kappa: float, **mesh) -> dict:
    return {"energy": PENALTY, "energy_params": {"kappa_over_mu": kappa}, "degree": degree, **mesh}


def methods(case: str) -> list[Method]:
    """The runs of one specimen: the full set for B22, the key members of each family otherwise."""
    full = case == "B22"
    out = [Method("mixed P2+/P1disc (default)", "P2+/P1disc mixed, arc length", {}),
           Method("mixed Taylor–Hood P2/P1", "P2/P1 Taylor–Hood", {"pressure_element": "continuous"}),
           Method("mixed Taylor–Hood P3/P2", "P3/P2 Taylor–Hood", {"pressure_element": "continuous", "degree": 3})]
    for degree in (2, 1):
        for kappa in (KAPPAS if full else (1000.0,)):
            out.append(Method(f"penalty P{degree}", f"P{degree} penalty κ/μ={kappa:g}", _penalty(degree, kappa)))
    if full:
        for n in (4, 8):
            out.append(Method("penalty P1 refined (κ/μ=1000)", f"P1 penalty κ/μ=1000, {n}×{12 * n}",
                              _penalty(1, 1000.0, n_thickness=n, n_meridian=12 * n)))
    out += [Method("volume control (P2+/P1disc)", "P2+/P1disc mixed, volume control", {"control": "volume"}),
            Method("pressure control (P2+/P1disc)", "P2+/P1disc mixed, pressure control", {"control": "pressure"})]
    return out


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9.=+-]+", "_", text.replace("κ/μ", "k")).strip("_")


def _form_key(fields: dict) -> tuple:
    """What decides the compiled forms (the mesh and the control do not)."""
    d = DomeParams()
    return (fields.get("energy", d.energy), tuple(sorted(fields.get("energy_params", {}).items())),
            fields.get("degree", d.degree), fields.get("pressure_element", d.pressure_element))


def reference(case: str, out, comm) -> tuple[float, str]:
    """P_ref of a specimen: the finest default-family run of the mesh study, else our own run."""
    path = result_path("snap_through", "mesh_study", "study.csv")
    study = "graded_triangles_default" + ("" if case == "B22" else f"_{case}")
    if path.exists():
        fam = [r for r in read_csv(path) if r["study"] == study and isinstance(r["p_cr_kPa"], float)]
        if fam:
            best = max(fam, key=lambda r: r["dofs"])
            return best["p_cr_kPa"], (f"mesh_study/study.csv {best['label']} ({best['n_thickness']}×"
                                      f"{best['n_meridian']}, {best['dofs']} dofs)")
    params = DomeParams(**SPECIMENS[case], **REFERENCE_MESH)
    s = run(params, comm, out / "runs" / f"{case}_reference", quiet=True, write_fields=False, checkpoint=False)
    if s["p_cr_kPa"] is None:
        raise RuntimeError(f"the reference run of {case} found no P_cr (status {s['status']})")
    return s["p_cr_kPa"], f"own run {REFERENCE_MESH['n_thickness']}×{REFERENCE_MESH['n_meridian']} ({s['dofs']} dofs)"


def measure(case: str, method: Method, p_ref: float, out, comm, repeats: int = 1) -> dict:
    """One method on one specimen: run with the shallowest stop that passes P_cr; its row. The
    wall time is the best of `repeats` identical runs (the results are bit-identical)."""
    p0 = DomeParams(**SPECIMENS[case], **method.fields)
    mixed = p0.make_energy().incompressible
    row = {"specimen": case, "family": method.family, "label": method.label,
           "formulation": "mixed" if mixed else "penalty", "degree": p0.degree,
           "pressure_element": p0.pressure_element if mixed else "",
           "energy": p0.energy, "kappa_over_mu": p0.energy_params.get("kappa_over_mu", ""), "control": p0.control,
           "n_thickness": p0.n_thickness, "n_meridian": p0.n_meridian, "p_ref_kPa": p_ref}
    folder = out / "runs" / _slug(f"{case}_{method.label}")

    def timed(params):
        t0, c0 = time.perf_counter(), time.process_time()
        s = run(params, comm, folder, quiet=True, write_fields=False, checkpoint=False)
        return s, time.perf_counter() - t0, time.process_time() - c0

    ladder = STOP_LADDER[case]
    wall_attempts = 0.0
    for attempt, depth in enumerate(ladder, start=1):
        params = DomeParams(**SPECIMENS[case], **method.fields, stop_depth=depth)
        t0 = time.perf_counter()
        try:
            s, wall, cpu = timed(params)
        except Exception as exc:    # recorded, not hidden: the study goes on with the other methods
            row.update(stop_depth=depth, attempts=attempt, wall_s=time.perf_counter() - t0, status="error",
                       detail=f"{type(exc).__name__}: {exc}"[:300], p_cr_source="none")
            return row
        wall_attempts += wall
        if s["p_cr_kPa"] is not None or s["status"] != "complete" or attempt == len(ladder):
            break
    for _ in range(repeats - 1):
        _, w, c = timed(params)
        wall, cpu = min((wall, cpu), (w, c))
    path = comm.bcast(read_csv(folder / "path.csv") if comm.rank == 0 else [], root=0)
    p_max = max((r["p_kPa"] for r in path), default=None)
    p_cr, source, status = s["p_cr_kPa"], "critical_points (Hermite, between steps)", s["status"]
    if p_cr is None and status == "limit_point":
        p_cr, source = p_max, "last converged pressure (pressure control)"
    elif p_cr is None:
        source = "none"
        if status == "complete":
            status = "no_limit_point"
    diag = s.get("diagnosis") or {}
    detail = diag.get("last_reason", "")
    if status == "no_limit_point":
        detail = f"no pressure maximum before the pole is {depth:g} of the height below the base plane"
    elif status == "failed" and p_cr is not None:
        detail = f"failed after P_cr: {detail}"
    bound = "" if (p_cr is not None or p_max is None or p_max <= p_ref) else (p_max - p_ref) / p_ref
    row.update(dofs=s["dofs"], stop_depth=depth, attempts=attempt, steps=s["steps"],
               p_cr_kPa="" if p_cr is None else p_cr, p_cr_source=source,
               p_max_traced_kPa="" if p_max is None else p_max,
               rel_error="" if p_cr is None else abs(p_cr - p_ref) / p_ref, rel_error_lower_bound=bound,
               wall_s=wall, cpu_s=cpu, wall_all_attempts_s=wall_attempts,
               min_J_path=min((r["min_J"] for r in path), default=""), status=status, detail=detail)
    return row


def warm_up(method_lists, out, comm) -> dict:
    """One throw-away run per distinct set of forms (JIT compilation is not timed with the points)."""
    times = {}
    for ms in method_lists:
        for m in ms:
            key = _form_key(m.fields)
            if key in times:
                continue
            fields = {k: v for k, v in m.fields.items() if k not in ("n_thickness", "n_meridian", "control")}
            params = DomeParams(**SPECIMENS["B22"], **fields, **WARMUP)
            t0 = time.perf_counter()
            try:
                run(params, comm, out / "runs" / _slug(f"warmup_{m.label}"), quiet=True, write_fields=False,
                    checkpoint=False)
            except Exception as exc:   # the timed run will fail the same way and be recorded
                say(comm, f"  warm-up of {m.label} failed: {exc}")
            times[key] = time.perf_counter() - t0
    return times


def study_identity(cases: tuple[str, ...], repeats: int) -> RunIdentity:
    return RunIdentity("pcr_methods", {"specimens": list(cases), "repeats": repeats})


def study(cases: tuple[str, ...], repeats: int = 1, comm: MPI.Comm = MPI.COMM_WORLD, folder=None,
          quiet: bool = False) -> list[dict]:
    """Every method on every specimen; `quiet` drops the progress lines (the table at the end stays)."""
    t_start = time.perf_counter()
    tell = teller(quiet, comm)
    identity = study_identity(cases, repeats)
    folder = folder or folder_for("studies.pcr_methods", identity).path
    result_set = ResultSet(folder, identity, comm)
    out = result_set.path
    plan = {case: methods(case) for case in cases}
    tell(f"pcr_methods: warming up {len({_form_key(m.fields) for ms in plan.values() for m in ms})} form sets")
    warm = warm_up(plan.values(), out, comm)
    refs, rows = {}, []
    for case, ms in plan.items():
        refs[case] = reference(case, out, comm)
        tell(f"{case}: P_ref = {refs[case][0]:.5f} kPa ({refs[case][1]})")
        for m in ms:
            row = measure(case, m, refs[case][0], out, comm, repeats)
            row["warmup_s"] = warm[_form_key(m.fields)]
            rows.append(row)
            err = f"{100 * row['rel_error']:.3g} %" if row.get("rel_error", "") != "" else "—"
            tell(f"  {m.label:40s} P_cr = {_num(row.get('p_cr_kPa'))} kPa  error {err:>9s}  "
                 f"{row['wall_s']:6.2f} s  {row['status']}")
    wall = time.perf_counter() - t_start
    write_csv(out / "study.csv", rows, COLUMNS, comm)
    results = {case: {"p_ref_kPa": refs[case][0], "p_ref_source": refs[case][1]} for case in cases}
    for case in cases:
        for r in rows:
            if r["specimen"] != case or r["family"] != "penalty P1":
                continue
            if r["p_cr_kPa"] != "":
                results[case][f"P1_locking_factor_kappa{r['kappa_over_mu']:g}"] = r["p_cr_kPa"] / refs[case][0]
            elif r.get("p_max_traced_kPa", "") != "":   # no maximum: the highest pressure traced bounds it
                results[case][f"P1_locking_factor_kappa{r['kappa_over_mu']:g}_lower_bound"] = \
                    r["p_max_traced_kPa"] / refs[case][0]
    timed = sum(r["wall_s"] for r in rows)
    results["timed_runs_s"] = timed
    results["warmup_s"] = sum(warm.values())
    write_meta(out, {"specimens": list(cases), "repeats": repeats, "stop_ladder": {c: STOP_LADDER[c] for c in cases},
                     "kappas": KAPPAS, "warmup_mesh": WARMUP,
                     "runs": {f"{c}: {m.label}": DomeParams(**SPECIMENS[c], **m.fields).as_dict()
                              for c, ms in plan.items() for m in ms}},
               wall, comm, results=results)
    write_json(out / "summary.json", {**results, "total_s": wall}, comm)
    result_set.commit()
    _print_summary(rows, refs, wall, timed, sum(warm.values()), comm, folder)
    return rows


def _num(v, fmt="{:.4f}"):
    return "—" if v in (None, "") else fmt.format(v)


def _print_summary(rows, refs, wall, timed, warm, comm, folder) -> None:
    lines = ["", "| specimen | method | dofs | P_cr (kPa) | error | wall (s) | CPU (s) | status |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r.get("rel_error", "") != "":
            err = f"{100 * r['rel_error']:.3g} %"
        elif r.get("rel_error_lower_bound", "") != "":
            err = f"> {100 * r['rel_error_lower_bound']:.3g} %"
        else:
            err = "—"
        p = _num(r.get("p_cr_kPa"))
        if p == "—" and r.get("p_max_traced_kPa", "") != "":
            p = f"> {r['p_max_traced_kPa']:.4f}"
        lines.append(f"| {r['specimen']} | {r['label']} | {r.get('dofs', '')} | {p} | {err} | {r['wall_s']:.2f} | "
                     f"{_num(r.get('cpu_s'), '{:.2f}')} | {r['status']} |")
    lines.append("")
    lines += [f"P_ref {c} = {v[0]:.5f} kPa ({v[1]})" for c, v in refs.items()]
    lines.append(f"total {wall:.1f} s (timed runs {timed:.1f} s, warm-ups {warm:.1f} s) → "
                 f"{folder}")
    say(comm, "\n".join(lines))


def build_parser() -> Parser:
    parser = Parser("python -m workflows.studies.pcr_methods", __doc__)
    parser.add_argument("--specimens", default="B22,B26", help="comma-separated: B18, B22, B26 (default B22,B26)")
    parser.add_argument("--repeats", type=integer, default=1,
                        help=with_unit("timed runs per point, the fastest kept", "1", 1))
    parser.add_argument("--out", help="output folder (default results/studies/pcr_methods)")
    # only what is printed: not part of the study's identity (study_identity), so --quiet is the same case
    parser.add_argument("--quiet", action="store_true", help="no progress lines: only the table of results")
    return parser


def _parse(argv):
    args = build_parser().parse(argv)
    check_positive_int("repeats", args.repeats, "pcr_methods")
    if args.repeats > 20:
        raise ParameterError("repeats", args.repeats, "at most 20", "pcr_methods")
    cases = tuple(c for c in args.specimens.split(",") if c)
    for c in cases:
        if c not in SPECIMENS:
            raise ParameterError("specimens", c, "one of " + ", ".join(SPECIMENS))
    if not cases or len(set(cases)) < len(cases):
        raise ParameterError("specimens", args.specimens, "some of " + ", ".join(SPECIMENS) + ", each once")
    return args, cases, study_identity(cases, args.repeats)


def identity_for(argv) -> RunIdentity:
    return _parse(argv)[2]


def plan(argv=None):
    """The validated command line and its folder (nothing written)."""
    args, cases, identity = _parse(argv)
    return args, cases, identity, folder_for("studies.pcr_methods", identity, validate_out(args.out))


def main(argv=None) -> None:
    args, cases, identity, folder = plan(argv)
    study(cases, args.repeats, folder=folder.path, quiet=args.quiet)


if __name__ == "__main__":
    run_cli(main)
