"""The design atlas of the elliptical domes (Scene S), run on Dask: for each (B/A, t/A, θ) of a grid,
P_cr, snap-back, the energy a snap releases and whether a non-axisymmetric mode comes first.

    python -m workflows.studies.atlas                          # the committed atlas (make atlas)
    python -m workflows.studies.atlas --workers 4              # a LocalCluster of 4 processes
    python -m workflows.studies.atlas --scheduler tcp://host:8786   # a running Dask cluster
    python -m workflows.studies.atlas --B 18,22 --t 3.5 --theta 65 --set n_meridian=12 --out runs/a

Every case is one Dask task (workflows.studies.atlas_case.run_case), run in one of the cluster's
worker processes (one thread each: never beside another case), with dolfinx on MPI.COMM_SELF: the axisymmetric path of workflows.snap_through (the Scene S
defaults, no fields, no checkpoints) and the harmonic check n = 1…8 up to just past P_cr. A case
writes results/atlas/cases/<case>/ (summary.json, path.csv, harmonic.json, harmonic_checks.csv,
meta.json, manifest.json) as one result set whose manifest carries the case's run identity; a
rerun skips every case whose folder holds its own identity computed by the same code (code.json:
the hashes of the modules it ran and the library versions), so a killed sweep resumes where it
stopped and a change of the solvers reruns what it touches. A case that raises is recorded (status failed, its message) and the sweep goes on; Dask
retries it (`--retries`) and restarts a worker that dies. Geometry the thesis' constraints reject
(the dome's validation, A.27 and the ring's thickness limit, geometry.dome_shape) is recorded as
rejected with the reason, not run. Writes results/atlas/{atlas.csv, summary.json, meta.json,
sweeps.csv} (and atlas.parquet where pyarrow is installed; Debian 13 does not package it).
SIGINT/SIGTERM stop the sweep at the next finished case (exit 130, the table written with the
cases still to run as `pending`).
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from dataclasses import fields as dc_fields
from pathlib import Path

from geometry.dome_shape import assembly_points
from parameters import ParameterError
from parameters.published import SPECIMENS, THESIS, THESIS_MU0_PA, THESIS_NU
from scenes.dome import DomeParams
from workflows.run.cli import Parser, integer, interrupt_requested, real, run_cli, say, validate_out
from workflows.run.identity import RunIdentity, code_difference
from workflows.run.output import MANIFEST, read_json, result_path, write_csv, write_json
from workflows.run.provenance import write_meta
from workflows.studies.atlas_case import CHECK_DEFAULTS, case_identity, run_case

A_MM = 22.0
# the grid: B/A 0.64…1.36 (9), t/A 0.080…0.239 (5), θ 45…85° (5): 225 domes, 31 of which the thesis'
# constraints reject; the thesis' specimens (B = 18, 22, 26 mm,
# t = 3.5 mm, θ = 65°) are grid points
GRID = {"B": [14.0, 16.0, 18.0, 20.0, 22.0, 24.0, 26.0, 28.0, 30.0],
        "t": [1.75, 2.625, 3.5, 4.375, 5.25],
        "theta": [45.0, 55.0, 65.0, 75.0, 85.0]}

COLUMNS = ["case", "specimen", "A_mm", "B_mm", "t_mm", "theta_deg", "B_over_A", "t_over_A", "status", "message",
           "p_cr_kPa", "p_cr_over_mu", "dV_cr_ml", "snap_back", "dV_volume_max_ml", "p_min_after_snap_kPa",
           "energy_released_mJ", "energy_complete", "first", "bif_n", "bif_p_kPa", "bif_dV_ml", "bif_tied",
           "bif_min_J", "harmonic_to_dV_ml", "dofs", "steps", "wall_s", "harmonic_wall_s", "factorisations",
           "R_ic_mm", "theta_ic_deg", "p_zoelly_kPa", "p_empirical_kPa", "p_empirical_thesis_kPa", "fingerprint"]
SUMMARY_KEYS = ("p_cr_kPa", "dV_cr_ml", "snap_back", "dV_volume_max_ml", "p_min_after_snap_kPa",
                "energy_released_mJ", "energy_complete", "dofs", "steps", "wall_s", "status")


# --- the grid -------------------------------------------------------------------------------------
def case_name(B: float, t: float, theta: float) -> str:
    return f"B{B:g}_t{t:g}_th{theta:g}"


def specimen_of(A: float, B: float, t: float, theta: float) -> str:
    return next((k for k, v in SPECIMENS.items() if v == {"A": A, "B": B, "t": t, "theta": theta}), "")


def rejection(values: dict) -> str | None:
    """Why the thesis' constraints reject a dome (one line), or None: the dome's own validation
    (the base plane must cut the inner surface, thickness limits: scenes.dome.DomeParams) and the
    assembly's (A.27: θ_i < θ_o and y2 < y3, and the ring below the base must still cut the inner
    surface: geometry.dome_shape.assembly_points)."""
    try:
        DomeParams(**values)
        assembly_points(values["A"], values["B"], values["t"], values["theta"])
    except ParameterError as exc:
        return str(exc)
    return None


def plan_cases(grid: dict, A: float, settings: dict, check: dict) -> list[dict]:
    """Every grid point as a spec: {'case', 'params', 'check', 'identity'} or, rejected, 'rejected'."""
    specs = []
    for B in grid["B"]:
        for t in grid["t"]:
            for theta in grid["theta"]:
                values = {"A": A, "B": B, "t": t, "theta": theta, **settings}
                spec = {"case": case_name(B, t, theta), "geometry": {"A": A, "B": B, "t": t, "theta": theta},
                        "check": dict(check)}
                reason = rejection(values)
                if reason is not None:
                    spec["rejected"] = reason
                else:
                    params = DomeParams(**values)
                    spec["params"] = params.as_dict()
                    spec["fingerprint"] = case_identity(params, check).fingerprint
                specs.append(spec)
    return specs


def finished(folder: Path, fingerprint: str) -> bool:
    """Whether `folder` holds a complete case of this identity (its result set's manifest)."""
    try:
        manifest = json.loads((folder / MANIFEST).read_text())
    except (OSError, ValueError):
        return False
    files = set(manifest.get("files", {}))
    if manifest.get("fingerprint") != fingerprint or not {"harmonic.json", "code.json"} <= files:
        return False
    # the same parameters computed by other code are stale, not finished (the fingerprint
    # holds the parameters only)
    return code_difference(json.loads((folder / "code.json").read_text())) is None


# --- the table ------------------------------------------------------------------------------------
def case_row(spec: dict, root: Path) -> dict:
    """The atlas row of a finished case, from its folder's files (verified by its manifest)."""
    folder = root / "cases" / spec["case"]
    s = read_json(folder / "summary.json")
    h = read_json(folder / "harmonic.json")
    diag = s.get("diagnosis") or {}
    parts = [str(diag[k]) for k in ("meaning", "last_reason", "rule") if diag.get(k)]
    message = "" if s["status"] == "complete" else ("; ".join(parts) or s["status"])[:400]
    row = {k: s[k] for k in SUMMARY_KEYS}
    row.update(message=message, first=which_first(h, s), bif_n=h["bif_n"], bif_p_kPa=h["bif_p_kPa"], bif_dV_ml=h["bif_dV_ml"],
               bif_tied=" ".join(str(n) for n in h["bif_tied"]), bif_min_J=h["bif_min_J"],
               harmonic_to_dV_ml=h["harmonic_to_dV_ml"],
               harmonic_wall_s=h["harmonic_wall_s"], factorisations=h["factorisations"])
    mu = spec["params"]["mu"]
    row["p_cr_over_mu"] = None if s["p_cr_kPa"] is None else s["p_cr_kPa"] * 1e3 / mu
    return row


# a bifurcation found within this fraction of P_cr below it, between the two accepted states that
# bracket the limit point, is not resolved from the limit point by the path: "with_limit_point"
WITH_LIMIT = 0.01


def which_first(h: dict, s: dict) -> str:
    """The harmonic check's verdict (limit_point, bifurcation, local, none), with a bifurcation less
    than WITH_LIMIT below P_cr called with_limit_point: it and the limit point coincide at the path's
    resolution (the n = 1 crossings of the thick domes lie within 0.1 % of P_cr)."""
    if h["first"] == "bifurcation" and s["p_cr_kPa"] is not None and h["bif_p_kPa"] >= (1 - WITH_LIMIT) * s["p_cr_kPa"]:
        return "with_limit_point"
    return h["first"]


def base_row(spec: dict) -> dict:
    g = spec["geometry"]
    return {"case": spec["case"], "specimen": specimen_of(g["A"], g["B"], g["t"], g["theta"]), "A_mm": g["A"],
            "B_mm": g["B"], "t_mm": g["t"], "theta_deg": g["theta"], "B_over_A": g["B"] / g["A"],
            "t_over_A": g["t"] / g["A"], "fingerprint": spec.get("fingerprint", "")[:16]}


def estimates(rows: list[dict], mu: float) -> None:
    """The thesis' estimates beside each row (workflows.models.thesis): the equivalent circle
    (parametric angle, as its script), Zoelly with E = 2μ(1 + ν), and the empirical law
    P = C1 (t/R_ic)² sin²θ_ic + C2 fitted, as the thesis did, on specimens 1–2 — here on the
    atlas' own P_cr of B18 and B22 (and, as published, on the thesis' measurements)."""
    from workflows.models.thesis import empirical_x, equivalent_circle, fit_empirical, zoelly

    E = 2.0 * mu * (1.0 + THESIS_NU)
    xs = {}
    for r in rows:
        if r["status"] == "rejected":
            continue
        c = equivalent_circle(r["A_mm"], r["B_mm"], r["theta_deg"], "parametric")
        r["R_ic_mm"], r["theta_ic_deg"] = c["R_mm"], c["theta_ic_deg"]
        r["p_zoelly_kPa"] = zoelly(E, r["t_mm"], c["R_mm"]) * 1e-3
        xs[r["case"]] = empirical_x(r["t_mm"], c["R_mm"], c["theta_ic_deg"])
    by_specimen = {r["specimen"]: r for r in rows if r["specimen"]}
    fits = {}
    if all(by_specimen.get(s, {}).get("p_cr_kPa") not in (None, "") for s in ("B18", "B22")):
        x1, x2 = xs[by_specimen["B18"]["case"]], xs[by_specimen["B22"]["case"]]
        fits["p_empirical_kPa"] = fit_empirical(x1, x2, by_specimen["B18"]["p_cr_kPa"] * 1e3,
                                                by_specimen["B22"]["p_cr_kPa"] * 1e3)
    if "B18" in by_specimen and "B22" in by_specimen and by_specimen["B18"]["case"] in xs:
        x1, x2 = xs[by_specimen["B18"]["case"]], xs[by_specimen["B22"]["case"]]
        fits["p_empirical_thesis_kPa"] = fit_empirical(x1, x2, THESIS["measured_volume"]["B18"] * 1e3,
                                                       THESIS["measured_volume"]["B22"] * 1e3)
    for r in rows:
        for key, (c1, c2) in fits.items():
            if r["case"] in xs:
                r[key] = (c1 * xs[r["case"]] + c2) * 1e-3
    return {key: {"C1_Pa": c1, "C2_Pa": c2} for key, (c1, c2) in fits.items()}


def table(specs: list[dict], root: Path, failures: dict) -> tuple[list[dict], dict]:
    rows = []
    for spec in specs:
        row = base_row(spec)
        if "rejected" in spec:
            row.update(status="rejected", message=spec["rejected"])
        elif finished(root / "cases" / spec["case"], spec["fingerprint"]):
            row.update(case_row(spec, root))
        elif spec["case"] in failures:
            row.update(status="failed", message="the task raised " + failures[spec["case"]])
        else:
            row.update(status="pending", message="not run yet (the sweep was interrupted)")
        rows.append(row)
    mu = next((s["params"]["mu"] for s in specs if "params" in s), THESIS_MU0_PA)
    fits = estimates(rows, mu)
    return rows, fits


def headline(rows: list[dict], fits: dict, wall_s: float, workers: int) -> dict:
    run = [r for r in rows if r.get("dofs") not in (None, "")]          # traced (whatever their status)
    with_pcr = [r for r in run if r.get("p_cr_kPa") not in (None, "")]
    bif = [r for r in run if r.get("first") == "bifurcation"]

    def err(key):
        e = [abs(r[key] / r["p_cr_kPa"] - 1.0) for r in with_pcr if r.get(key) not in (None, "")]
        if not e:
            return None
        e.sort()
        return {"median": e[len(e) // 2], "max": e[-1], "share_within_20pc": sum(x <= 0.2 for x in e) / len(e)}

    return {"cases": len(rows), "run": len(run), "rejected": sum(r["status"] == "rejected" for r in rows),
            "failed": sum(r["status"] == "failed" and r not in run for r in rows), "pending": sum(r["status"] == "pending" for r in rows),
            "statuses": {s: sum(r["status"] == s for r in rows) for s in sorted({r["status"] for r in rows})},
            "with_p_cr": len(with_pcr), "snap_back": sum(bool(r.get("snap_back")) for r in run),
            "no_limit_point": sum(r.get("p_cr_kPa") in (None, "") for r in run),
            "bifurcation_first": len(bif), "bifurcation_first_share": len(bif) / len(run) if run else None,
            "local_first": sum(r.get("first") == "local" for r in run),
            "with_limit_point": sum(r.get("first") == "with_limit_point" for r in run),
            "instability_first_share": (len(bif) + sum(r.get("first") == "local" for r in run)) / len(run) if run else None,
            "bifurcation_first_n": {str(n): sum(r["bif_n"] == n for r in bif) for n in sorted({r["bif_n"] for r in bif})},
            "empirical_fit": fits, "error_empirical": err("p_empirical_kPa"),
            "error_empirical_thesis_constants": err("p_empirical_thesis_kPa"), "error_zoelly": err("p_zoelly_kPa"),
            "sweep_wall_s": round(wall_s, 1), "workers": workers,
            "case_wall_s_sum": round(sum(float(r["wall_s"]) + float(r["harmonic_wall_s"]) for r in run), 1),
            "path_wall_s_mean": (sum(float(r["wall_s"]) for r in run) / len(run)) if run else None,
            "harmonic_wall_s_mean": (sum(float(r["harmonic_wall_s"]) for r in run) / len(run)) if run else None}


def write_table(root: Path, rows: list[dict], summary: dict, parameters: dict) -> None:
    root.mkdir(parents=True, exist_ok=True)
    write_csv(root / "atlas.csv", rows, COLUMNS)
    try:
        import pyarrow
        import pyarrow.parquet as pq
    except ImportError:
        summary["parquet"] = "not written: pyarrow is not installed (Debian 13 does not package it)"
    else:
        cols = {c: [None if r.get(c) in ("",) else r.get(c) for r in rows] for c in COLUMNS}
        pq.write_table(pyarrow.table(cols), root / "atlas.parquet")
        summary["parquet"] = "atlas.parquet"
    write_json(root / "summary.json", summary)
    identity = RunIdentity("atlas", parameters)
    write_meta(root, parameters, summary["sweep_wall_s"], results=summary, identity=identity.as_dict())


SWEEP_COLUMNS = ["utc", "cases", "ran", "skipped", "failed", "interrupted", "wall_s", "workers", "scheduler"]


def log_sweep(root: Path, entry: dict) -> dict:
    """Append a sweep that ran cases (`entry`; None for one that only reassembled the table) to
    results/atlas/sweeps.csv: what each ran and what it took, so that the table's reassembly keeps
    the record of the sweep that traced the cases; returns the last sweep that ran every traced
    case from nothing, and the count."""
    import csv

    path = root / "sweeps.csv"
    log = list(csv.DictReader(path.open())) if path.exists() else []
    if entry is not None:
        log.append(entry)
        write_csv(path, log, SWEEP_COLUMNS)
    full = [r for r in log if int(r["skipped"]) == 0 and int(r["ran"]) > 0 and str(r["interrupted"]) in ("False", "false")]
    last = full[-1] if full else None
    return {"count": len(log), "from_nothing": None if last is None else
            {"utc": last["utc"], "ran": int(last["ran"]), "wall_s": float(last["wall_s"]), "workers": int(last["workers"])}}


# --- the sweep ------------------------------------------------------------------------------------
def make_client(scheduler: str | None, workers: int):
    """A Dask client: on the running cluster at `scheduler`, or on a LocalCluster of `workers`
    processes with one thread each (every case a process of its own: dolfinx on COMM_SELF)."""
    import logging

    from distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler), None
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                           silence_logs=logging.ERROR)
    return Client(cluster), cluster


def sweep(specs: list[dict], root: Path, scheduler: str | None = None, workers: int | None = None,
          retries: int = 1, quiet: bool = False, task=run_case, parameters: dict | None = None) -> dict:
    """Run every pending case of `specs` on Dask, write the table; returns the headline numbers
    (with 'ran', the cases run now, and 'skipped', those found finished)."""
    from distributed import as_completed
    from tqdm import tqdm

    t0 = time.perf_counter()
    workers = workers or os.cpu_count() or 1
    todo = [s for s in specs if "params" in s and not finished(root / "cases" / s["case"], s["fingerprint"])]
    runnable = [s for s in specs if "params" in s]
    failures: dict[str, str] = {}
    ran = 0
    if not quiet:
        say_line(f"atlas: {len(specs)} cases, {len(specs) - len(runnable)} rejected by the thesis' constraints, "
                 f"{len(runnable) - len(todo)} already finished, {len(todo)} to run "
                 + (f"on {scheduler}" if scheduler else f"on a LocalCluster of {workers} processes"))
    interrupted = False
    if todo:
        client, cluster = make_client(scheduler, workers)
        if scheduler:          # a running cluster: its own workers (as many as it has now)
            workers = len(client.scheduler_info().get("workers", {})) or workers
        try:
            # the largest meshes first (Dask's priorities): the sweep does not end waiting on one long case
            futures = [client.submit(task, {k: s[k] for k in ("case", "params", "check")}, str(root), retries=retries,
                                     key=f"atlas-{s['case']}-{s['fingerprint'][:12]}", pure=False,
                                     priority=int(DomeParams(**s["params"]).estimated_dofs())) for s in todo]
            names = {f.key: s["case"] for f, s in zip(futures, todo)}
            bar = tqdm(total=len(futures), desc="atlas", unit="case", disable=quiet, file=sys.stderr,
                       mininterval=1.0 if sys.stderr.isatty() else 30.0, smoothing=0.1)
            try:
                for future in as_completed(futures):
                    case = names[future.key]
                    if future.status != "finished":      # raised (after its retries), or cancelled
                        exc = future.exception() if future.status == "error" else None
                        text = f"{type(exc).__name__}: {exc}" if exc is not None else f"the task was {future.status}"
                        failures[case] = (text.splitlines() or [text])[0][:500]
                        bar.write(f"atlas: {case} failed: {failures[case]}")
                    else:
                        r = future.result()
                        ran += 1
                        bar.set_postfix_str(f"{case}: {r['status']}, P_cr {_kpa(r['p_cr_kPa'])}, first {r['first']}",
                                            refresh=False)
                    bar.update(1)
                    if interrupt_requested(_self_comm()):     # SIGINT/SIGTERM: stop at this case
                        raise KeyboardInterrupt
            except KeyboardInterrupt:
                interrupted = True
            finally:
                bar.close()
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    rows, fits = table(specs, root, failures)
    summary = headline(rows, fits, time.perf_counter() - t0, workers)
    summary.update(ran=ran, skipped=len(runnable) - len(todo), interrupted=interrupted)
    summary["sweeps"] = log_sweep(root, None if not todo else {"utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                                         "cases": len(specs), "ran": ran, "skipped": summary["skipped"],
                                         "failed": len(failures), "interrupted": interrupted,
                                         "wall_s": summary["sweep_wall_s"], "workers": workers,
                                         "scheduler": scheduler or "LocalCluster"})
    write_table(root, rows, summary, parameters or {"cases": [s["case"] for s in specs]})
    if interrupted:
        raise KeyboardInterrupt(f"the atlas was interrupted after {ran} cases; a rerun resumes")
    return summary


def say_line(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def _kpa(v) -> str:
    return "—" if v is None else f"{v:.3f} kPa"


# --- the command line -----------------------------------------------------------------------------
def _floats(text: str, name: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise ParameterError(name, text, "comma-separated numbers, e.g. 18,22,26") from None
    if not values or any(not math.isfinite(v) for v in values):
        raise ParameterError(name, text, "comma-separated finite numbers")
    return values


GRID_FIELDS = ("A", "B", "t", "theta")


def _settings(items: list[str]) -> dict:
    """--set NAME=VALUE: a DomeParams field other than the grid's, typed like its default."""
    kinds = {f.name: f for f in dc_fields(DomeParams)}
    out = {}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep or name not in kinds or name in GRID_FIELDS or name == "energy_params":
            allowed = ", ".join(k for k in kinds if k not in GRID_FIELDS and k != "energy_params")
            raise ParameterError("set", item, f"NAME=VALUE with NAME one of {allowed}")
        default = getattr(DomeParams(), name)
        try:
            if isinstance(default, bool):
                if text not in ("true", "false"):
                    raise ValueError
                value = text == "true"
            else:
                value = type(default)(text)
        except ValueError:
            raise ParameterError(name, text, f"a {type(default).__name__}") from None
        out[name] = value
    return out


def _harmonics(text: str) -> list[int]:
    from workflows.studies.harmonic_stability import parse_harmonics

    values = parse_harmonics(text)
    if 0 in values:
        raise ParameterError("harmonics", text, "wave numbers ≥ 1 (n = 0 is the path's own inertia: its limit point)")
    return values


def build_parser() -> Parser:
    g = GRID
    parser = Parser("python -m workflows.studies.atlas", __doc__)
    parser.add_argument("--A", type=real, default=A_MM, help=f"semi-axis A of every dome [mm] (default {A_MM:g})")
    parser.add_argument("--B", default=",".join(f"{v:g}" for v in g["B"]), help="semi-axes B [mm], comma-separated")
    parser.add_argument("--t", default=",".join(f"{v:g}" for v in g["t"]), help="wall thicknesses [mm], comma-separated")
    parser.add_argument("--theta", default=",".join(f"{v:g}" for v in g["theta"]),
                        help="opening angles [°], comma-separated")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="a DomeParams setting for every case (repeatable), e.g. n_meridian=12; default: the "
                             "Scene S defaults")
    parser.add_argument("--harmonics", default="1-8", help="wave numbers checked (default 1-8)")
    parser.add_argument("--margin", type=real, default=CHECK_DEFAULTS["margin"],
                        help="the harmonic check looks up to ΔV = (1 + margin) ΔV_cr past the limit point [1] "
                             f"(default {CHECK_DEFAULTS['margin']:g})")
    parser.add_argument("--coarse-states", type=integer, default=CHECK_DEFAULTS["coarse_states"],
                        help="states of the coarse harmonic scan below the limit point, before bisection [1] "
                             f"(default {CHECK_DEFAULTS['coarse_states']})")
    parser.add_argument("--post-states", type=integer, default=CHECK_DEFAULTS["post_states"],
                        help="states of the coarse harmonic scan past the limit point [1] "
                             f"(default {CHECK_DEFAULTS['post_states']})")
    parser.add_argument("--workers", type=integer, default=None,
                        help="LocalCluster processes [1] (default: the machine's cores)")
    parser.add_argument("--scheduler", help="address of a running Dask scheduler (tcp://host:8786) instead of a "
                                            "LocalCluster")
    parser.add_argument("--retries", type=integer, default=1, help="Dask retries of a case that raises [1] (default 1)")
    parser.add_argument("--out", help="the atlas folder (default results/atlas)")
    parser.add_argument("--quiet", action="store_true")
    return parser


def plan(argv=None):
    """The validated command line: (args, specs, root, parameters); nothing run or written."""
    args = build_parser().parse(argv)
    grid = {"B": _floats(args.B, "B"), "t": _floats(args.t, "t"), "theta": _floats(args.theta, "theta")}
    settings = _settings(args.set)
    DomeParams(**settings)                               # a setting no dome takes is refused here
    if not 0.0 <= args.margin <= 5.0:
        raise ParameterError("margin", args.margin, "a number in [0, 5]")
    for name in ("coarse_states", "post_states"):
        if getattr(args, name) < 1:
            raise ParameterError(name.replace("_", "-"), getattr(args, name), "an integer ≥ 1")
    if args.workers is not None and args.workers < 1:
        raise ParameterError("workers", args.workers, "an integer ≥ 1")
    if args.retries < 0:
        raise ParameterError("retries", args.retries, "an integer ≥ 0")
    check = {"harmonics": _harmonics(args.harmonics), "margin": args.margin, "coarse_states": args.coarse_states,
             "post_states": args.post_states}
    specs = plan_cases(grid, args.A, settings, check)
    root = validate_out(args.out) or result_path("atlas")
    parameters = {"A_mm": args.A, "grid": grid, "settings": settings, "check": check,
                  "dome_defaults": DomeParams(**settings).as_dict()}
    return args, specs, root, parameters


def main(argv=None) -> None:
    args, specs, root, parameters = plan(argv)
    summary = sweep(specs, root, args.scheduler, args.workers, args.retries, args.quiet, parameters=parameters)
    say(_comm(), f"atlas: {summary['cases']} cases ({summary['run']} run, {summary['rejected']} rejected, "
                 f"{summary['failed']} failed; {summary['ran']} ran now, {summary['skipped']} were finished) in "
                 f"{summary['sweep_wall_s']:.0f} s; a non-axisymmetric mode comes first in {summary['bifurcation_first']}, "
                 f"a local instability in {summary['local_first']} "
                 f"→ {root / 'atlas.csv'}")


def _comm():
    from mpi4py import MPI

    return MPI.COMM_WORLD


def _self_comm():
    from mpi4py import MPI

    return MPI.COMM_SELF


if __name__ == "__main__":
    run_cli(main)
