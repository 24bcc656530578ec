"""Scene S: the pressure–volume path of an elliptical dome through snap-through (and snap-back).

    python -m workflows.snap_through --specimen B22                       # the thesis' specimen 2
    python -m workflows.snap_through --A 22 --B 18 --t 3.5 --theta 65 --control arclength \\
        --energy neo_hookean_incompressible --mu 48e3 [--ring] [--resume]

writes results/snap_through/<case>/{path.csv, meridians.npz, summary.json, meta.json} and the
fields of every accepted state in <case>/fields/ (not committed; workflows.fields: displacement,
J, largest stretch, von Mises stress, pressure; --field-format vtx|vtk|xdmf). `--control pressure` and
`--control volume` stop where they must (the pressure maximum, the volume maximum); that is
reported, and the traced part written. PETSc options: -snap_snes_monitor, -snap_k_ksp_view, …
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np
from scipy.optimize import brentq
from mpi4py import MPI

from geometry.dome import DomeMarker
from parameters import ParameterError, load_parameter_file
from solvers.continuation import ContinuationStopped, locate_extrema
from solvers.continuation.path import hermite, hermite_slope
from solvers.functionals import BoundaryValues
from workflows.checkpoint import Checkpoint
from workflows.cli import check_interrupt, run_cli, say
from workflows.dome_scene import DomeParams, DomeScene, case_name, check_specimen
from workflows.branch_checks import LEFT_BRANCH, SnapBranchCheck, checked_energy
from workflows.fields import FIELD_FORMATS, FieldOutput, path_time
from workflows.output import atomic_write, results_dir, write_csv, write_json
from workflows.progress import Progress, teller
from workflows.provenance import relative, write_meta

KPA, ML, MJ = 1e-3, 1e-3, 1e-6          # Pa → kPa, mm³ → ml, Pa·mm³ (nJ) → mJ
PATH_COLUMNS = ["step", "s", "dV_ml", "p_kPa", "pole_uz_mm", "inner_pole_uz_mm", "pole_depth",
                "negative_pivots", "extra_pivots", "newton_its", "step_size", "rejected_attempts", "min_J",
                "dp_ds_kPa", "dV_ds_ml", "predictor_error", "turn_deg"]


class MeridianRecorder:
    """Current coordinates of the outer and inner surfaces at every accepted step (rank 0)."""

    def __init__(self, scene: DomeScene):
        self.scene = scene
        V = scene.solid.displacement().function_space
        # ordered along the meridian by the polar angle about the ellipse centre
        polar = lambda x: np.arctan2(x[:, 0], x[:, 1])  # noqa: E731
        self.surfaces = {name: BoundaryValues(V, scene.domain.facet_tags, marker, order_by=polar)
                         for name, marker in (("outer", DomeMarker.OUTER), ("inner", DomeMarker.INNER))}
        self.frames = {"outer": [], "inner": []}

    def record(self) -> None:
        u = self.scene.solid.displacement()
        for name, surface in self.surfaces.items():
            values = surface(u)
            if self.scene.comm.rank == 0:
                self.frames[name].append((surface.coordinates + values).astype(np.float32))

    def arrays(self) -> dict:
        if self.scene.comm.rank != 0:
            return {}
        return {"reference_outer": self.surfaces["outer"].coordinates,
                "reference_inner": self.surfaces["inner"].coordinates,
                "outer": np.array(self.frames["outer"]), "inner": np.array(self.frames["inner"])}

    def restore(self, arrays: dict) -> None:
        if self.scene.comm.rank == 0 and "meridian_outer" in arrays:
            self.frames = {"outer": list(arrays["meridian_outer"]), "inner": list(arrays["meridian_inner"])}


def critical_points(history: list[dict], V0: float, located: list[dict] | None = None) -> dict:
    """P_cr (first pressure maximum), the first volume maximum after it (snap-back), the first
    pressure minimum after the snap: the follower's located extrema (`state.extrema`, solved for),
    or else the Hermite interpolant between accepted steps (solvers.continuation)."""
    if located is not None:
        p_ext = [e for e in located if e["of"] == "load"]
        v_ext = [e for e in located if e["of"] == "response"]
    else:
        p_ext = locate_extrema(history, "load", "dload_ds", {"response": ("response", "dresponse_ds")})
        v_ext = locate_extrema(history, "response", "dresponse_ds", {"load": ("load", "dload_ds")})
    out = {"p_cr_kPa": None, "dV_cr_ml": None, "s_cr": None, "snap_back": False, "dV_volume_max_ml": None,
           "p_at_volume_max_kPa": None, "p_min_after_snap_kPa": None, "dV_at_p_min_ml": None}
    pmax = next((e for e in p_ext if e["kind"] == "max"), None)
    if pmax is None:
        return out
    out.update(p_cr_kPa=pmax["load"] * KPA, dV_cr_ml=(pmax["response"] - V0) * ML, s_cr=pmax["s"])
    vmax = next((e for e in v_ext if e["kind"] == "max" and e["s"] > pmax["s"] - 1e-12), None)
    if vmax is not None:
        out.update(snap_back=True, dV_volume_max_ml=(vmax["response"] - V0) * ML,
                   p_at_volume_max_kPa=vmax["load"] * KPA)
    pmin = next((e for e in p_ext if e["kind"] == "min" and e["s"] > pmax["s"]), None)
    if pmin is not None:
        out.update(p_min_after_snap_kPa=pmin["load"] * KPA, dV_at_p_min_ml=(pmin["response"] - V0) * ML)
    return out


def energy_released(rows: list[dict], crit: dict) -> tuple[float | None, bool]:
    """Energy a pressure-controlled snap at P_cr releases: ∫ (P_cr − p) dV along the path from
    the limit point to where the path regains P_cr (the equal-pressure state on the far branch),
    i.e. the drop of U − P_cr·V between the two states, in mJ. Returns (value, complete); when the
    traced path ends before regaining P_cr the value is the part traced (a lower bound).

    Between accepted steps p(s) and ΔV(s) are the cubic Hermite interpolants of the values and
    the path tangents (dp/ds, dΔV/ds) at both ends, so the integral is exact to O(Δs⁴) however
    long the steps: 3-point Gauss per step integrates (P_cr − p) dΔV/ds, a quintic, exactly."""
    if crit["p_cr_kPa"] is None:
        return None, False
    pcr, s_cr = crit["p_cr_kPa"], crit["s_cr"]
    total, complete, below = 0.0, False, False
    for a, b in zip(rows, rows[1:]):
        if b["s"] <= s_cr:
            continue
        h = b["s"] - a["s"]
        coef_p = (a["p_kPa"], b["p_kPa"], h * a["dp_ds_kPa"], h * b["dp_ds_kPa"])
        coef_v = (a["dV_ml"], b["dV_ml"], h * a["dV_ds_ml"], h * b["dV_ds_ml"])
        lo, hi = (max(a["s"], s_cr) - a["s"]) / h, 1.0
        # where p comes back up to P_cr inside this step (after having been below it)
        grid = np.linspace(lo, hi, 33)
        over = [hermite(*coef_p, t) >= pcr for t in grid]
        for k in range(1, len(grid)):
            below = below or not over[k]
            if below and over[k] and not over[k - 1]:
                hi = brentq(lambda t: hermite(*coef_p, t) - pcr, grid[k - 1], grid[k], xtol=1e-14)
                complete = True
                break
        x, w = np.polynomial.legendre.leggauss(3)
        t = lo + (hi - lo) * (x + 1) / 2
        integrand = [(pcr - hermite(*coef_p, ti)) * hermite_slope(*coef_v, ti) for ti in t]
        total += (hi - lo) / 2 * float(np.dot(w, integrand))
        if complete:
            break
    return total, complete      # kPa · ml = 1e3 Pa · 1e-6 m³ = 1 mJ


def run(params: DomeParams, comm: MPI.Comm = MPI.COMM_WORLD, out: Path | None = None, resume: bool = False,
        quiet: bool = False, write_fields: bool = True, checkpoint: bool = True, field_format: str = "vtx") -> dict:
    """Trace one dome's path; write its result files into `out`; return the summary."""
    t_start = time.perf_counter()
    case = case_name(params)
    out = out or results_dir("snap_through", case, comm=comm)
    scene = DomeScene(params, comm)
    follower = scene.path_follower("snap_")
    meridians = MeridianRecorder(scene)
    ckpt = Checkpoint(out / "checkpoints", scene.solid.space, comm) if (checkpoint or resume) else None
    rows: list[dict] = []
    # fields of every accepted state (workflows.fields); a resumed run writes a file of its own
    # (VTX and VTK cannot append to a closed file)
    progress = Progress(1.0, case, quiet, comm)
    tell = teller(quiet, comm)
    fields = (FieldOutput(scene.solid, out / "fields" / ("path_resumed" if resume else "path"), field_format,
                          stress_unit=("kPa", KPA), constants=("p_kPa", "dV_ml"), comm=comm)
              if write_fields else None)

    def scene_row(record: dict) -> dict:
        uz, uz_in = scene.pole_displacement()
        return {"step": record["step"], "s": record["s"], "dV_ml": (record["response"] - scene.V0) * ML,
                "p_kPa": record["load"] * KPA, "pole_uz_mm": uz, "inner_pole_uz_mm": uz_in,
                "pole_depth": scene.pole_depth(uz), "negative_pivots": record["negative_pivots"],
                "extra_pivots": record["extra_pivots"], "newton_its": record["newton_its"],
                "step_size": record["step_size"], "rejected_attempts": record["rejected_attempts"],
                "min_J": scene.solid.min_J(), "dp_ds_kPa": record["dload_ds"] * KPA,
                "dV_ds_ml": record["dresponse_ds"] * ML, "predictor_error": record["predictor_error"],
                "turn_deg": record["turn_deg"]}

    def on_accept(record: dict) -> None:
        row = scene_row(record)
        rows.append(row)
        meridians.record()
        if fields is not None:
            fields.write(path_time(params.control, row), p_kPa=row["p_kPa"], dV_ml=row["dV_ml"])
        if ckpt is not None:
            arrays, scalars = follower.snapshot()
            if comm.rank == 0:
                m = meridians.arrays()
                arrays.update(meridian_outer=m["outer"], meridian_inner=m["inner"])
            ckpt.save(arrays, {**scalars, "rows": rows})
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
        rows.extend(saved["rows"])
        meridians.restore(arrays)
        tell(f"resumed {case} at step {follower.state.step} (p = {follower.state.load * KPA:.4f} kPa)")
    else:
        meridians.record()   # the reference state as frame 0
        if fields is not None:
            fields.write(0.0, p_kPa=0.0, dV_ml=0.0)
        follower.start()
    branch = SnapBranchCheck(scene.geometry.height)   # stops where the path leaves the snap-through

    def stop(record: dict) -> str | None:
        if rows[-1]["pole_depth"] >= params.stop_depth:
            return "pole_below_base"
        return branch(rows)

    tell(f"{case}: {params.control} control, {scene.num_dofs()} dofs, energy {params.energy}")
    ended, failure = follower.run(stop)
    progress.close()
    if fields is not None:
        fields.close()
    wall = time.perf_counter() - t_start
    crit = critical_points(follower.state.history, scene.V0, follower.state.extrema if follower.cfg.locate_extrema else None)
    energy, complete, energy_note = checked_energy(*energy_released(rows, crit))
    status, diagnosis = _status(params, ended, failure, branch.diagnosis, energy_note)
    summary = {"case": case, "A_mm": params.A, "B_mm": params.B, "t_mm": params.t, "theta_deg": params.theta,
               **{k: crit[k] for k in ("p_cr_kPa", "dV_cr_ml", "snap_back", "dV_volume_max_ml",
                                       "p_min_after_snap_kPa")},
               "energy_released_mJ": energy, "energy_complete": complete, "dofs": scene.num_dofs(),
               "wall_s": round(wall, 3), "steps": follower.state.step, "newton_its": follower.state.newton_its,
               "factorisations": follower.factorisations, "rejected_steps": follower.state.rejected,
               "control": params.control, "ring": params.ring, "energy": params.energy, "status": status}
    write_csv(out / "path.csv", rows, PATH_COLUMNS, comm)
    if comm.rank == 0:
        with atomic_write(out / "meridians.npz", "wb") as fh:
            np.savez_compressed(fh, **meridians.arrays(), steps=np.arange(len(meridians.frames["outer"])))
    write_json(out / "summary.json", {**summary, "critical_points": crit, "located_extrema": follower.state.extrema,
                                      "ended": ended, "diagnosis": diagnosis}, comm)
    write_meta(out, params.as_dict(), wall, comm, mesh=scene.domain.description, dofs=scene.num_dofs(),
               results=summary)
    tell(summary_line(summary, crit, wall, out))
    follower.destroy()
    return {**summary, "diagnosis": diagnosis, "critical_points": crit}


def _k(v):
    return "—" if v is None else f"{v:.4f}"


def summary_line(summary: dict, crit: dict, wall: float, out: Path) -> str:
    return (f"{summary['case']}: {summary['status']}; P_cr = {_k(crit['p_cr_kPa'])} kPa at ΔV = "
            f"{_k(crit['dV_cr_ml'])} ml, snap-back: {crit['snap_back']}, {summary['steps']} steps, {wall:.1f} s → "
            f"{relative(out)}")


def path_progress(params: DomeParams, row: dict) -> float:
    """How far a path is, in [0, 1]: toward the pole depth that ends it (from −1, the unloaded
    pole, to stop_depth) or through the step budget, whichever is further."""
    depth = (row["pole_depth"] + 1.0) / (params.stop_depth + 1.0)
    return min(1.0, max(depth, row["step"] / params.max_steps))


def _status(params: DomeParams, ended: str, failure: ContinuationStopped | None, branch: dict | None = None,
            energy_note: str | None = None) -> tuple[str, dict | None]:
    """How the run ended, in words: a control failing where it must is an expected outcome; a
    path leaving the snap-through branch is cut there (workflows.branch_checks)."""
    notes = {"energy_note": energy_note} if energy_note else {}
    if failure is None:
        if ended == LEFT_BRANCH:
            return LEFT_BRANCH, {**branch, **notes}
        return ("complete" if ended != "max_steps" else "max_steps"), (notes or None)
    diag = {**failure.diagnosis, **notes}
    if params.control == "pressure":
        return "limit_point", {**diag, "meaning": "pressure control cannot pass the pressure maximum "
                                                  "(the dome snaps through): the path ends there, as it must"}
    if params.control == "volume":
        return "volume_limit", {**diag, "meaning": "volume control cannot pass a volume maximum (snap-back), "
                                                   "or failed elsewhere: see last_reason"}
    if str(diag.get("last_reason", "")).startswith("inadmissible state"):
        return "inverted_element", {**diag, "meaning": "every step from the last state inverts an element "
                                                       "(det F ≤ 0): the traced part is written"}
    return "failed", {**diag, "meaning": "arc-length continuation failed; the traced part is written"}


def parse_args(argv=None):
    parser = argparse.ArgumentParser(prog="python -m workflows.snap_through", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    d = DomeParams()
    parser.add_argument("--specimen", help="B18, B22 or B26 (thesis Table 6.1); overrides --A --B --t --theta")
    parser.add_argument("--params", help="a .json/.toml file of DomeParams fields")
    for name in ("A", "B", "t", "theta", "mu", "step", "step_max", "psi", "stop_depth", "grading"):
        parser.add_argument(f"--{name.replace('_', '-')}", type=float, default=None,
                            help=f"default {getattr(d, name)}")
    for name in ("n_thickness", "n_meridian", "degree", "max_steps"):
        parser.add_argument(f"--{name.replace('_', '-')}", type=int, default=None, help=f"default {getattr(d, name)}")
    parser.add_argument("--control", default=None, help="pressure, volume or arclength (default arclength)")
    parser.add_argument("--energy", default=None, help=f"a registered strain energy (default {d.energy})")
    parser.add_argument("--energy-param", action="append", default=[], metavar="NAME=VALUE[,VALUE]",
                        help="a further parameter of the energy, e.g. alpha=1.3,5.0 (repeatable)")
    parser.add_argument("--cell", default=None, help="quadrilateral or triangle")
    parser.add_argument("--pressure-element", default=None, help="discontinuous (default) or continuous (Taylor–Hood)")
    parser.add_argument("--ring-support", default=None, help="with --ring: cap (default) or sandwich")
    parser.add_argument("--corner-refinement", type=float, default=None, help=f"default {d.corner_refinement}")
    parser.add_argument("--ring", action="store_true", help="the thesis' ring under the rigid cap, not a clamped base")
    parser.add_argument("--resume", action="store_true", help="continue from the case's last checkpoint")
    parser.add_argument("--out", help="output directory (default results/snap_through/<case>)")
    parser.add_argument("--no-fields", action="store_true", help="skip the field output")
    parser.add_argument("--field-format", default="vtx", choices=FIELD_FORMATS,
                        help="vtx (ADIOS2, ParaView; default), vtk (.pvd: ParaView and pyvista) or xdmf (ParaView)")
    parser.add_argument("--quiet", action="store_true")
    parser.add_argument("--accept-failure", action="store_true",
                        help="exit 0 even if the path fails after its first critical point (the results are "
                             "written and marked status=failed); for sensitivity runs")
    args, _petsc = parser.parse_known_args(argv)
    return args


def params_from_args(args) -> DomeParams:
    values: dict = {}
    if args.params:
        values.update(load_parameter_file(args.params))
    if args.specimen:
        values.update(check_specimen(args.specimen))
    for key in ("A", "B", "t", "theta", "mu", "step", "step_max", "psi", "stop_depth", "grading", "n_thickness",
                "n_meridian", "degree", "max_steps", "control", "energy", "cell", "pressure_element", "ring_support",
                "corner_refinement"):
        v = getattr(args, key)
        if v is not None:
            values[key] = v
    if args.ring:
        values["ring"] = True
    if args.energy_param:
        values["energy_params"] = dict(_parse_energy_param(e) for e in args.energy_param)
    unknown = sorted(set(values) - set(DomeParams.__dataclass_fields__))
    if unknown:
        raise ParameterError(unknown[0], values[unknown[0]], "a field of DomeParams: "
                             + ", ".join(DomeParams.__dataclass_fields__))
    return DomeParams(**values)


def _parse_energy_param(text: str):
    name, sep, value = text.partition("=")
    if not sep or not name:
        raise ParameterError("energy-param", text, "NAME=VALUE or NAME=V1,V2,…")
    try:
        numbers = [float(v) for v in value.split(",")]
    except ValueError:
        raise ParameterError(f"energy-param {name}", value, "numbers separated by commas") from None
    if any(not math.isfinite(x) for x in numbers):
        raise ParameterError(f"energy-param {name}", value, "finite numbers")
    return name, tuple(numbers) if "," in value else numbers[0]


def main(argv=None) -> None:
    args = parse_args(argv)
    params = params_from_args(args)
    out = Path(args.out) if args.out else None
    summary = run(params, MPI.COMM_WORLD, out, resume=args.resume, quiet=args.quiet, write_fields=not args.no_fields,
                  field_format=args.field_format)
    if args.quiet:   # run() printed nothing: the result in one line
        say(MPI.COMM_WORLD, summary_line(summary, summary["critical_points"], summary["wall_s"], out or results_dir(
            "snap_through", summary["case"])))
    if summary["status"] in ("failed", "inverted_element") and not (args.accept_failure and summary["p_cr_kPa"] is not None):
        raise SystemExit(3)


if __name__ == "__main__":
    run_cli(main)
