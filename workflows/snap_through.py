"""Scene S: the pressure–volume path of an elliptical dome through snap-through (and snap-back).

    python -m workflows.snap_through --specimen B22                       # the thesis' specimen 2
    python -m workflows.snap_through --A 22 --B 18 --t 3.5 --theta 65 --control arclength \\
        --energy neo_hookean_incompressible --mu 48e3 [--ring] [--resume]

writes results/snap_through/<case>/{path.csv, meridians.npz, summary.json, meta.json} and the
fields of every accepted state in <case>/fields/ (not committed; workflows.run.fields: displacement,
J, largest stretch, von Mises stress, pressure; --field-format vtk|vtx|xdmf, vtk by default).
`--control pressure` and `--control volume` stop where they must (the pressure maximum, the volume
maximum); that is reported, and the traced part written. PETSc options: -snap_snes_monitor, -snap_k_ksp_view, …
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from mpi4py import MPI

from forms.energies.base import energy_help
from forms.energies.checks import check_energy
from parameters import CoupledParameterError, ParameterError, echo, load_parameter_file
from scenes.dome import KPA, ML, DomeParams, DomeScene, MeridianRecorder, case_name, check_specimen
from scenes.dome_path import critical_points, energy_released
from scenes.dome_path import LEFT_BRANCH, SnapBranchCheck, checked_energy
from solvers.continuation import ContinuationStopped, PathFollower
from workflows.run.cases import Folder, folder_for, run_name
from workflows.run.checkpoint import Checkpoint, check_resumable, check_resume, finished_run
from workflows.run.cli import (Parser, RunFailed, add_settings, apply_petsc_options, check_budget,
                               check_interrupt, given_settings, merge_energy_params, petsc_identity, run_cli,
                               say, saying_file_energy_params, validate_out)
from workflows.run.fields import DEFAULT_FORMAT, FIELD_FORMATS, FORMAT_HELP, FieldOutput, format_identity, path_time
from workflows.run.identity import RunIdentity
from workflows.run.output import ResultSet, atomic_write, read_csv, read_finished, read_json, write_csv, write_json
from workflows.run.progress import Progress, teller
from workflows.run.provenance import relative, write_meta

PATH_COLUMNS = ["step", "s", "dV_ml", "p_kPa", "pole_uz_mm", "inner_pole_uz_mm", "pole_depth",
                "negative_pivots", "extra_pivots", "newton_its", "step_size", "rejected_attempts", "min_J",
                "dp_ds_kPa", "dV_ds_ml", "predictor_error", "turn_deg"]


def dome_identity(params: DomeParams, write_fields: bool = True, petsc: dict | None = None,
                  field_format: str = DEFAULT_FORMAT) -> RunIdentity:
    """What a dome run's numbers and files depend on (workflows.run.identity)."""
    outputs = {"fields": bool(write_fields), **format_identity(field_format, write_fields)}
    return RunIdentity("snap_through", {"dome": asdict(params), "outputs": outputs,
                                        "petsc": petsc_identity(petsc or {})})


def path_row(scene: DomeScene, record: dict) -> dict:
    """A row of path.csv: the follower's record of an accepted state in the dome's units, with
    the poles, the pole's depth and the smallest det F."""
    uz, uz_in = scene.pole_displacement()
    return {"step": record["step"], "s": record["s"], "dV_ml": (record["response"] - scene.V0) * ML,
            "p_kPa": record["load"] * KPA, "pole_uz_mm": uz, "inner_pole_uz_mm": uz_in,
            "pole_depth": scene.pole_depth(uz), "negative_pivots": record["negative_pivots"],
            "extra_pivots": record["extra_pivots"], "newton_its": record["newton_its"],
            "step_size": record["step_size"], "rejected_attempts": record["rejected_attempts"],
            "min_J": scene.solid.min_J(), "dp_ds_kPa": record["dload_ds"] * KPA,
            "dV_ds_ml": record["dresponse_ds"] * ML, "predictor_error": record["predictor_error"],
            "turn_deg": record["turn_deg"]}


def path_summary(case: str, params: DomeParams, scene: DomeScene, follower, crit: dict, energy, complete: bool,
                 wall: float, status: str) -> dict:
    """The headline of a traced path: the specimen, its critical points, the energy a snap
    releases, and what the path cost."""
    return {"case": case, "A_mm": params.A, "B_mm": params.B, "t_mm": params.t, "theta_deg": params.theta,
            **{k: crit[k] for k in ("p_cr_kPa", "dV_cr_ml", "snap_back", "dV_volume_max_ml", "p_min_after_snap_kPa")},
            "energy_released_mJ": energy, "energy_complete": complete, "dofs": scene.num_dofs(),
            "wall_s": round(wall, 3), "steps": follower.state.step, "newton_its": follower.state.newton_its,
            "factorisations": follower.factorisations, "rejected_steps": follower.state.rejected,
            "control": params.control, "ring": params.ring, "energy": params.energy, "status": status}


def run(params: DomeParams, comm: MPI.Comm = MPI.COMM_WORLD, out: Path | None = None, resume: bool = False,
        quiet: bool = False, write_fields: bool = True, checkpoint: bool = True, field_format: str = DEFAULT_FORMAT,
        identity: RunIdentity | None = None, observer=None) -> dict:
    """Trace one dome's path; write its result files into `out` (default: the case's folder,
    workflows.run.cases) as one result set; return the summary.

    `observer` (optional, e.g. the design atlas' harmonic check, workflows.studies.atlas_case):
    `observer.accepted(scene, row)` is called at every accepted state, and
    `observer.finish(scene, out, summary)` once the path's files are written, before the result set
    is committed (it may add files of its own to `out`, the staging folder). It changes nothing
    the run computes or writes."""
    t_start = time.perf_counter()
    identity = identity or dome_identity(params, write_fields, field_format=field_format)
    # an `out` is never another case's canonical folder (the checks of its contents are the command
    # line's: a study's own runs rewrite their scratch folders with other parameters on purpose)
    folder = folder_for("snap_through", identity, None if out is None else Path(out), resume=resume,
                        check_contents=False).path
    # its name whatever the folder: the canonical case's or the variant's (a study's own identity,
    # e.g. the atlas', has no variant names: its runs are named by their dome)
    case = folder.name if out is None else (run_name("snap_through", identity) if identity.scene == "snap_through"
                                            else case_name(params))
    if resume and finished_run(folder, identity):
        # nothing to continue: the finished set stays as it is (its fields too), its result is returned
        check_resumable(folder / "checkpoints", identity, comm, missing_ok=True)
        result = finished_result(folder, comm)
        tell = teller(quiet, comm)
        tell(f"nothing to resume: {result['case']} in {relative(folder)} is finished (status {result['status']}); "
             "rerun without --resume to compute it again")
        tell(summary_line(result))
        return result
    result_set = ResultSet(folder, identity, comm, resume=resume)
    out = result_set.path                  # everything is written into the staging folder, then swapped in
    if resume:
        check_resumable(out / "checkpoints", identity, comm)   # before any work: this run's, intact
    scene = DomeScene(params, comm)
    follower = scene.path_follower("snap_")
    meridians = MeridianRecorder(scene)
    ckpt = Checkpoint(out / "checkpoints", scene.solid.space, comm, identity) if (checkpoint or resume) else None
    rows: list[dict] = []
    # fields of every accepted state (workflows.run.fields); a resumed run writes a file of its own
    # (VTX and VTK cannot append to a closed file)
    progress = Progress(1.0, case, quiet, comm)
    tell = teller(quiet, comm)
    fields = (FieldOutput(scene.solid, out / "fields" / ("path_resumed" if resume else "path"), field_format,
                          stress_unit=("kPa", KPA), constants=("p_kPa", "dV_ml"), comm=comm)
              if write_fields else None)

    def on_accept(record: dict) -> None:
        row = path_row(scene, record)
        rows.append(row)
        if observer is not None:
            observer.accepted(scene, row)
        meridians.record()
        if fields is not None:
            fields.write(path_time(params.control, row), p_kPa=row["p_kPa"], dV_ml=row["dV_ml"])
        if ckpt is not None:
            arrays, scalars = follower.snapshot()
            if comm.rank == 0:
                m = meridians.arrays()
                arrays.update(meridian_outer=m["outer"], meridian_inner=m["inner"])
            # the follower's snapshot carries its state's counters; K's factorisations are the tangent's
            ckpt.save(arrays, {**scalars, "rows": rows, "factorisations": follower.factorisations})
        check_interrupt()   # a requested stop happens here, with the checkpoint of this step written
        progress.update(path_progress(params, row),
                        f"  step {row['step']:3d}  p = {row['p_kPa']:7.4f} kPa  ΔV = {row['dV_ml']:7.4f} ml  "
                        f"pole u_z = {row['pole_uz_mm']:8.3f} mm  its {row['newton_its']}  Δs {row['step_size']:.3f}"
                        f"  neg.piv. +{row['extra_pivots']}",
                        step=row["step"], p=f"{row['p_kPa']:.3f} kPa", dV=f"{row['dV_ml']:.2f} ml")

    follower.on_accept = on_accept
    if resume:
        arrays, saved = ckpt.load()
        follower.restore(arrays, saved)
        follower.tangent.factorisations = int(saved["factorisations"])    # the summary counts the whole path
        rows.extend(saved["rows"])
        meridians.restore(arrays)
        tell(f"resumed {case} at step {follower.state.step} (p = {follower.state.load * KPA:.4f} kPa)")
    else:
        meridians.record()   # the reference state as frame 0
        if fields is not None:
            fields.write(0.0, p_kPa=0.0, dV_ml=0.0)
        follower.start()
    branch = SnapBranchCheck(scene.geometry.height)   # stops where the path leaves the snap-through

    def deep_enough() -> bool:
        return rows[-1]["pole_depth"] >= params.stop_depth

    def stop(record: dict) -> str | None:
        if deep_enough():
            return "pole_below_base"
        return branch(rows)

    tell(f"{case}: {params.control} control, {scene.num_dofs()} dofs, energy {params.energy}")
    try:
        if resume and rows and deep_enough():
            ended, failure = "pole_below_base", None      # the checkpoint is a finished path's last state
        else:
            ended, failure = follower.run(stop)
    finally:
        progress.close()
        if fields is not None:
            # also when interrupted: VTK writes its .pvd on close, without it the states written
            # so far (kept for --resume beside the checkpoint) open as loose pieces only
            fields.close()
    wall = time.perf_counter() - t_start
    crit = critical_points(follower.records(), scene.V0, follower.state.extrema if follower.cfg.locate_extrema else None)
    energy, complete, energy_note = checked_energy(*energy_released(rows, crit, params.stop_depth))
    status, diagnosis = _status(params, ended, failure, branch.diagnosis, energy_note)
    if crit["snap_back"] is False and status != "complete":
        # no volume maximum on a path that stopped short (a control that cannot pass one, a
        # failure): not "no snap-back", unknown
        crit["snap_back"] = None
    summary = path_summary(case, params, scene, follower, crit, energy, complete, wall, status)
    write_csv(out / "path.csv", rows, PATH_COLUMNS, comm)
    if comm.rank == 0:
        with atomic_write(out / "meridians.npz", "wb") as fh:
            np.savez_compressed(fh, **meridians.arrays(), steps=np.arange(len(meridians.frames["outer"])))
    write_json(out / "summary.json", {**summary, "critical_points": crit, "located_extrema": follower.state.extrema,
                                      "ended": ended, "diagnosis": diagnosis}, comm)
    write_meta(out, params.as_dict(), wall, comm, mesh=scene.domain.description, dofs=scene.num_dofs(),
               results=summary)
    if observer is not None:
        observer.finish(scene, out, {**summary, "critical_points": crit, "diagnosis": diagnosis})
    result_set.commit()
    result = {**summary, "diagnosis": diagnosis, "critical_points": crit, "folder": str(folder),
              "last_row": rows[-1] if rows else None}
    tell(summary_line(result))
    follower.destroy()
    return result


def finished_result(folder: Path, comm: MPI.Comm = MPI.COMM_WORLD) -> dict:
    """What run() returned for the finished run in `folder`, read back from its result set."""
    def read(folder: Path) -> dict:
        rows = read_csv(folder / "path.csv")
        return {**read_json(folder / "summary.json"), "folder": str(folder), "last_row": rows[-1] if rows else None}

    return read_finished(folder, read, comm)


def _k(v):
    return "—" if v is None else f"{v:.4f}"


def summary_line(result: dict) -> str:
    """What run() returned, in one line."""
    crit, diagnosis = result["critical_points"], result["diagnosis"]
    if crit["p_cr_kPa"] is None and diagnosis and "p_highest_converged_kPa" in diagnosis:
        where = (f"P_cr ≥ {_k(diagnosis['p_highest_converged_kPa'])} kPa (the highest pressure it converged at; "
                 "pressure control cannot pass the maximum)")
    else:
        where = f"P_cr = {_k(crit['p_cr_kPa'])} kPa at ΔV = {_k(crit['dV_cr_ml'])} ml"
    snap_back = {True: "yes", False: "no", None: "not reached"}[crit["snap_back"]]
    return (f"{result['case']}: {result['status']}; {where}, snap-back: {snap_back}, "
            f"{result['steps']} steps, {result['wall_s']:.1f} s → {relative(Path(result['folder']))}")


def path_progress(params: DomeParams, row: dict) -> float:
    """How far a path is, in [0, 1]: toward the pole depth that ends it (from −1, the unloaded
    pole, to stop_depth) or through the step budget, whichever is further."""
    depth = (row["pole_depth"] + 1.0) / (params.stop_depth + 1.0)
    return min(1.0, max(depth, row["step"] / params.max_steps))


def _status(params: DomeParams, ended: str, failure: ContinuationStopped | None, branch: dict | None = None,
            energy_note: str | None = None) -> tuple[str, dict | None]:
    """How the run ended, in words: a control failing where it must is an expected outcome; a
    path leaving the snap-through branch is cut there (scenes.dome_path)."""
    notes = {"energy_note": energy_note} if energy_note else {}
    if failure is None:
        if ended == LEFT_BRANCH:
            return LEFT_BRANCH, {**branch, **notes}
        return ("complete" if ended != "max_steps" else "max_steps"), (notes or None)
    diag = {**failure.diagnosis, **notes}
    if params.control == "pressure":
        # P_cr itself is not on this path (no step passes it to bracket it): its highest converged
        # pressure is a lower bound, the closer the smaller the last steps (step_min)
        return "limit_point", {**diag, "p_highest_converged_kPa": diag["load"] * KPA,
                               "meaning": "pressure control cannot pass the pressure maximum "
                                          "(the dome snaps through): the path ends there, as it must"}
    if params.control == "volume":
        return "volume_limit", {**diag, "meaning": "volume control cannot pass a volume maximum (snap-back), "
                                                   "or failed elsewhere: see last_reason"}
    if str(diag.get("last_reason", "")).startswith("inadmissible state"):
        return "inverted_element", {**diag, "meaning": "every step from the last state inverts an element "
                                                       "(det F ≤ 0): the traced part is written"}
    return "failed", {**diag, "meaning": "arc-length continuation failed; the traced part is written"}


PETSC_PREFIXES = ("snap_",)   # the path's SNES (snap_snes_…) and its factorisation of K (snap_k_…)


def build_parser() -> Parser:
    parser = Parser("python -m workflows.snap_through", __doc__, PETSC_PREFIXES, budget=True,
                    epilog=energy_help("Pa"))
    parser.add_argument("--specimen", help="B18, B22 or B26 (thesis Table 6.1): sets A, B, t, theta "
                                           "(an explicit --A, --B, --t or --theta then overrides that value; "
                                           "a --params file setting one of them to another value is refused)")
    parser.add_argument("--params", help="a .json/.toml file of DomeParams fields (flat; energy_params a table)")
    add_settings(parser, DomeParams)
    parser.add_argument("--energy-param", action="append", default=[], metavar="NAME=VALUE[,VALUE]",
                        help="a further parameter of the energy, e.g. alpha=1.3,5.0 with --energy ogden "
                             "(repeatable; units below)")
    parser.add_argument("--resume", action="store_true", help="continue from the case's last checkpoint (refused "
                                                              "unless it is this run's, intact)")
    parser.add_argument("--out", help="output folder (default results/snap_through/<case>: the canonical case's "
                                      "folder for its own parameters, else <case>_<differences>_<hash>)")
    parser.add_argument("--no-fields", action="store_true", help="skip the field output")
    parser.add_argument("--field-format", default=DEFAULT_FORMAT, choices=FIELD_FORMATS, help=FORMAT_HELP)
    parser.add_argument("--quiet", action="store_true")
    parser.add_argument("--accept-failure", action="store_true",
                        help="exit 0 even if the path fails or spends its max_steps after its first critical point "
                             "(the results are written and marked status=failed or max_steps); for sensitivity runs")
    return parser


def parse_args(argv=None):
    return build_parser().parse(argv)


def params_from_args(args) -> DomeParams:
    """The run's parameters: the parameter file's, then the specimen's geometry (a value the file
    sets differently is refused, unless the command line sets it too), then the command line's."""
    values: dict = {}
    rank: dict = {}        # how explicitly each value was given: 2 the command line, 1 a file or --specimen
    if args.params:
        data = load_parameter_file(args.params)
        unknown = [k for k in data if k not in DomeParams.__dataclass_fields__]
        if unknown:       # a flat file of DomeParams fields: anything else is refused, never ignored
            raise ParameterError(unknown[0], data[unknown[0]], "a field of DomeParams (the file is flat): "
                                 + ", ".join(DomeParams.__dataclass_fields__))
        values.update(data)
        rank.update(dict.fromkeys(data, 1))
    cli = given_settings(args, DomeParams)
    if args.specimen:
        specimen = check_specimen(args.specimen)
        for name, value in specimen.items():
            if name in values and name not in cli and values[name] != value:
                raise ParameterError(name, values[name], f"one value of {name}: the parameter file {args.params} sets "
                                     f"{name} = {echo(values[name])}, --specimen {args.specimen} sets {name} = "
                                     f"{echo(value)} (drop one, or give --{name}, which overrides both)")
        values.update(specimen)
        rank.update(dict.fromkeys(specimen, 1))
    values.update(cli)
    rank.update(dict.fromkeys(cli, 2))
    from_file = merge_energy_params(values, data if args.params else {}, cli, args.energy_param, DomeParams.energy)
    try:
        with saying_file_energy_params(args.params, from_file, "snap_through"):
            return DomeParams(**values)
    except CoupledParameterError as err:
        # a rule over several parameters names the one given most explicitly (the command line's over
        # a file's or the specimen's over a default), when only one of them was
        raise err.naming_given(rank) from None


@dataclass(frozen=True)
class Plan:
    """A validated command line: what to run and where (nothing has been written)."""

    args: object
    params: DomeParams
    identity: RunIdentity
    folder: Folder


def _parse(argv):
    args = parse_args(argv)
    params = params_from_args(args)
    return args, params, dome_identity(params, not args.no_fields, args.petsc, args.field_format)


def identity_for(argv) -> RunIdentity:
    """The identity of the run a command line asks for (workflows.run.cases: the canonical cases)."""
    return _parse(argv)[2]


def plan(argv=None) -> Plan:
    """Parse and validate a command line completely, without meshing, solving or writing."""
    args, params, identity = _parse(argv)
    mesh = f"t = {params.t:g} mm, n_thickness = {params.n_thickness}, n_meridian = {params.n_meridian}, " \
           f"degree {params.degree}"
    check_budget("mesh", mesh, params.estimated_dofs(), "dofs", args.allow_large, "unknowns")
    check_budget("max_steps", params.max_steps, params.max_steps, "path_steps", args.allow_large, "path steps")
    folder = folder_for("snap_through", identity, validate_out(args.out), resume=args.resume)
    if args.resume:
        check_resume(folder.path, identity)       # (a finished run: run() then changes nothing)
    check_energy(params.make_energy(), "snap_through")     # a law written wrong is refused here, not by Newton
    return Plan(args, params, identity, folder)


def failure_message(summary: dict) -> str:
    """The diagnosis of a path that did not reach its end, for stderr: where it stopped (step,
    pressure, volume), why (SNES reason and residual history, or the step budget), min det F, and
    where the traced part and the last converged state are."""
    d = summary.get("diagnosis") or {}
    last = summary.get("last_row") or {"step": 0, "p_kPa": 0.0, "dV_ml": 0.0, "min_J": None, "step_size": 0.0,
                                       "newton_its": 0, "rejected_attempts": 0}
    where = (f"step {last['step']} (p = {last['p_kPa']:.6g} kPa, ΔV = {last['dV_ml']:.6g} ml)")
    kept = (f"The traced part is written to {summary.get('folder')} (status {summary.get('status')}); " +
            (f"the last converged state ({where}) is kept in its checkpoints/." if last["step"] else
             "it failed at the first step, from the unloaded state: there is nothing to resume."))
    if summary.get("status") == "max_steps":
        return (f"{summary.get('control')} control used its whole budget of {summary.get('steps')} path steps "
                f"(max_steps) before its end (the pole below the base plane): last {where}, step size "
                f"{last.get('step_size', 0.0):.3g}, {last.get('newton_its')} Newton iterations, "
                f"{last.get('rejected_attempts')} rejected attempts; min det F = {last.get('min_J', 0.0):.4g}; "
                f"P_cr {'not reached' if summary.get('p_cr_kPa') is None else 'reached'}. {kept}")
    hist = ", ".join(f"{r:.3e}" for r in d.get("residual_history", [])) or "none"
    min_j = d.get("min_J")
    return (f"{summary.get('control')} control could not continue beyond {where}: the step was cut below its "
            f"floor {d.get('step_min', 0.0):.3g} after {d.get('attempts')} attempts; last attempt: "
            f"{d.get('last_reason')}; residual history [{hist}]; min det F = "
            f"{'—' if min_j is None else f'{min_j:.4g}'}; negative pivots {d.get('negative_pivots')} "
            f"(+{d.get('extra_pivots')} beyond the unloaded dome's, whose mixed pressure has its own). {kept}")


def main(argv=None) -> None:
    p = plan(argv)
    apply_petsc_options(p.args.petsc, [PathFollower.factorisation("snap_")])
    args = p.args
    summary = run(p.params, MPI.COMM_WORLD, p.folder.path if args.out else None, resume=args.resume, quiet=args.quiet,
                  write_fields=not args.no_fields, field_format=args.field_format, identity=p.identity)
    if args.quiet:   # run() printed nothing: the result in one line
        say(MPI.COMM_WORLD, summary_line(summary))
    incomplete = summary["status"] in ("failed", "max_steps", "inverted_element")
    if incomplete and not (args.accept_failure and summary["p_cr_kPa"] is not None):
        raise RunFailed(failure_message(summary))


if __name__ == "__main__":
    run_cli(main)
