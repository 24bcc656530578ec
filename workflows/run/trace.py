"""The run of any PathScene: trace its load–response path and write it as one result set.

    main = path_cli("workflows.my_scene", __doc__, MyParams, MyScene)     # a whole CLI

`path_cli` makes the command line from the scene's parameter dataclass and the path settings
(parameters.declare), validates it completely before any work, and runs `trace`: the path from
the unloaded state under arc-length (or load, or response) control, each accepted state's row
(the follower's record and the scene's probes) in path.csv, the located extrema of the load and
the response in summary.json, provenance in meta.json. A path that fails before its end writes
what it traced and exits 3 with the diagnosis; a run never writes into a folder made with other
parameters (workflows.run.cases). This is the scaffold of a new scene (README, "Adding a scene");
the thesis' domes have their own richer run (workflows.snap_through).
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, fields
from pathlib import Path

from mpi4py import MPI

from scenes.base import LoadedScene
from solvers.continuation import ContinuationSettings, PathFollower
from workflows.run.cases import Folder, folder_for
from workflows.run.cli import (Parser, RunFailed, add_settings, apply_petsc_options, check_budget,
                               check_interrupt, energy_params_from, given_settings, petsc_identity, say,
                               validate_out)
from workflows.run.identity import RunIdentity
from workflows.run.output import ResultSet, write_csv, write_json
from workflows.run.provenance import write_meta

RECORD = ("step", "s", "load", "response", "dload_ds", "dresponse_ds", "newton_its", "negative_pivots",
          "extra_pivots", "step_size", "rejected_attempts")
COUNTS = ("step", "newton_its", "negative_pivots", "extra_pivots", "rejected_attempts")


def trace(scene: LoadedScene, settings: ContinuationSettings, folder: Path, identity: RunIdentity, prefix: str,
          quiet: bool = False) -> dict:
    """Trace `scene`'s path under `settings` into the result set at `folder` until scene.done(row)
    gives a reason or max_steps. Returns the summary (status "complete", "max_steps" or "failed")."""
    comm = scene.comm
    t0 = time.perf_counter()
    result_set = ResultSet(folder, identity, comm)
    follower = scene.path_follower(prefix, **asdict(settings))
    rows: list[dict] = []

    def on_accept(record: dict) -> None:
        rows.append({**{k: record[k] for k in RECORD}, **scene.probes()})
        check_interrupt(comm)
        if not quiet:
            probes = "  ".join(f"{k} = {v:.5g}" for k, v in scene.probes().items())
            say(comm, f"  step {record['step']:3d}  {scene.load_name} = {record['load']:.6g}  {probes}  "
                      f"its {record['newton_its']}  Δs {record['step_size']:.3g}")

    follower.on_accept = on_accept
    follower.start()
    rows.append({**{k: 0 if k in COUNTS else 0.0 for k in RECORD}, "response": follower.state.response,
                 **scene.probes()})
    ended, failure = follower.run(lambda record: scene.done(rows[-1]))
    wall = time.perf_counter() - t0
    status = "failed" if failure is not None else ("max_steps" if ended == "max_steps" else "complete")
    summary = {"status": status, "ended": ended, "steps": follower.state.step, "newton_its": follower.state.newton_its,
               "rejected_steps": follower.state.rejected, "dofs": scene.num_dofs(), "wall_s": round(wall, 3),
               "extrema": follower.state.extrema, "load": scene.load_name,
               "diagnosis": None if failure is None else failure.diagnosis}
    out = result_set.path
    write_csv(out / "path.csv", rows, list(rows[0]), comm)
    write_json(out / "summary.json", summary, comm)
    write_meta(out, {"scene": scene.params.as_dict() if hasattr(scene.params, "as_dict") else asdict(scene.params),
                     "path": asdict(settings)}, wall, comm, mesh=scene.domain.description, dofs=scene.num_dofs(),
               results={k: v for k, v in summary.items() if k != "extrema"})
    summary["folder"] = str(result_set.commit())
    follower.destroy()
    return summary


@dataclass(frozen=True)
class PathPlan:
    args: object
    params: object
    settings: ContinuationSettings
    identity: RunIdentity
    folder: Folder


def _mesh_fields(params) -> str:
    """The integer fields of a scene's parameters (its mesh counts), for a budget's refusal."""
    return ", ".join(f"{f.name} = {getattr(params, f.name)}" for f in fields(params)
                     if isinstance(getattr(params, f.name), int) and not isinstance(getattr(params, f.name), bool)
                     and f.name != "max_steps")


def path_cli(module: str, doc: str, params_class, scene_class):
    """The `main(argv)` of a PathScene's CLI `python -m <module>`: an option per declared field
    of `params_class` and of the path settings (a path setting the scene's parameters declare too,
    e.g. max_steps, is the scene's), PETSc options under -<name>_, --out, --quiet; and, if the
    parameters have an `energy_params` table (a field declared with option=False, as
    scenes.dome.DomeParams'), --energy-param NAME=VALUE into it."""
    name = module.rpartition(".")[2]
    own = tuple(f.name for f in fields(params_class))
    prefix = f"{name}_"
    workflow = module.removeprefix("workflows.")

    takes_energy_params = "energy_params" in own

    def build_parser() -> Parser:
        parser = Parser(f"python -m {module}", doc, (prefix,), budget=True)
        add_settings(parser, params_class)
        if takes_energy_params:
            parser.add_argument("--energy-param", action="append", default=[], metavar="NAME=VALUE[,VALUE]",
                                help="a further parameter of the energy, e.g. c1=0.8 and c2=0.2 with --energy "
                                     "mooney_rivlin (repeatable; the moduli together, as weights scaled to the "
                                     "scene's shear modulus)")
        add_settings(parser, ContinuationSettings, skip=own)
        parser.add_argument("--out", help=f"output folder (default results/{name}/<case>)")
        parser.add_argument("--quiet", action="store_true", help="print only the result line")
        return parser

    def plan(argv=None) -> PathPlan:
        args = build_parser().parse(argv)
        values = given_settings(args, params_class)
        if takes_energy_params and args.energy_param:
            values["energy_params"] = energy_params_from(args.energy_param)
        params = params_class(**values)
        settings = ContinuationSettings(**{**{f.name: getattr(params, f.name) for f in fields(params)
                                              if f.name in ContinuationSettings.__dataclass_fields__},
                                           **given_settings(args, ContinuationSettings, skip=own)})
        check_budget("max_steps", settings.max_steps, settings.max_steps, "path_steps", args.allow_large, "path steps")
        if hasattr(params, "estimated_dofs"):        # the mesh refused before it is built, if the scene can say
            check_budget("mesh", _mesh_fields(params), params.estimated_dofs(), "dofs", args.allow_large, "unknowns")
        identity = RunIdentity(name, {"scene": asdict(params), "path": asdict(settings),
                                      "petsc": petsc_identity(args.petsc)})
        return PathPlan(args, params, settings, identity, folder_for(workflow, identity, validate_out(args.out)))

    def main(argv=None) -> None:
        p = plan(argv)
        apply_petsc_options(p.args.petsc, [PathFollower.factorisation(prefix)])
        scene = scene_class(p.params, MPI.COMM_WORLD)
        # (a scene that cannot estimate its unknowns is held to the budget once it is built, before any solve)
        check_budget("mesh", _mesh_fields(p.params), scene.num_dofs(), "dofs", p.args.allow_large, "unknowns")
        summary = trace(scene, p.settings, p.folder.path, p.identity, prefix, p.args.quiet)
        extrema = ", ".join(f"{e['kind']} of the {e['of']} at {scene.load_name} = {e['load']:.6g}"
                            for e in summary["extrema"]) or "no extremum"
        ended = "" if summary["ended"] == summary["status"] else f" ({summary['ended']})"
        say(MPI.COMM_WORLD, f"{name}: {summary['status']}{ended}, {summary['steps']} steps, "
                            f"{extrema}; {summary['wall_s']:.1f} s → {summary['folder']}")
        if summary["status"] == "max_steps" and type(scene).done is not LoadedScene.done:
            # the scene says where its path ends, and the budget ran out before: as snap_through, exit 3
            raise RunFailed(f"the path of {name} spent its max_steps = {p.settings.max_steps} before its end "
                            f"(scene.done); the traced part is in {summary['folder']}")
        if summary["status"] == "failed":
            said = "; ".join(f"{k} = {v:.6g}" if isinstance(v, float) else f"{k} = {v}"
                             for k, v in summary["diagnosis"].items())
            raise RunFailed(f"the path of {name} could not continue after step {summary['steps']}: {said}; "
                            f"the traced part is in {summary['folder']}")

    main.plan, main.build_parser = plan, build_parser
    return main
