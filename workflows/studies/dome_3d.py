"""A 3D check of the Fourier-harmonic prediction: the whole B = 26 dome in 3D (quadratic
tetrahedra, Taylor–Hood P2/P1, clamped base), traced by the same arc-length wrapper, counts the
negative pivots of its tangent along the path. Every non-axisymmetric harmonic n ≥ 1 is a pair
of modes (cos nθ, sin nθ) in 3D, so the count must rise by two where the 2D analysis
(workflows.studies.harmonic_stability) says a harmonic turns unstable.

    python -m workflows.studies.dome_3d [--specimen B26] [--h 1.75] [--max-steps 24]

About 4–11 minutes on one core at the default h = t/2 (52k dofs; 264–641 s on the 2-core machine, by the hour); it is not part of `make figures`
(`make check-3d`). Writes results/studies/dome_3d_check/{path.csv, summary.json, meta.json}.
A path that ends before its stop (the follower could not continue, or --max-steps was spent before
two harmonics turned unstable or the pressure fell) keeps what it traced and exits 3 with the
diagnosis on stderr.
"""

from __future__ import annotations

import time

from mpi4py import MPI

from parameters import ParameterError, Range, check
from scenes.dome import DomeParams, check_specimen
from scenes.dome_3d import Dome3DScene
from solvers.continuation import PathFollower
from scenes.dome import KPA, ML
from workflows.run.cases import folder_for
from workflows.run.cli import (Parser, RunFailed, apply_petsc_options, check_budget, check_interrupt, integer,
                               petsc_identity, real, run_cli, say, validate_out, with_unit)
from workflows.run.identity import RunIdentity
from workflows.run.output import ResultSet, read_csv, result_path, write_csv, write_json
from workflows.run.progress import teller
from workflows.run.provenance import write_meta

COLUMNS = ["step", "p_kPa", "dV_ml", "extra_pivots", "newton_its", "min_J", "wall_s"]


def brackets(rows: list[dict]) -> list[dict]:
    """Each rise of the negative-pivot count: between which accepted pressures it happened."""
    out = []
    for a, b in zip(rows, rows[1:]):
        if b["extra_pivots"] > a["extra_pivots"]:
            out.append({"from": a["extra_pivots"], "to": b["extra_pivots"], "p_before_kPa": a["p_kPa"],
                        "p_after_kPa": b["p_kPa"], "dV_before_ml": a["dV_ml"], "dV_after_ml": b["dV_ml"]})
    return out


def fourier_prediction(specimen: str) -> list[dict]:
    """The 2D analysis' first crossings of the specimen's default model, ordered by pressure."""
    path = result_path("studies", "harmonic_stability", "crossings.csv")
    if not path.exists():
        raise ParameterError("harmonic_stability", str(path), "the crossings of the Fourier-harmonic study "
                             "(run `python -m workflows.studies.harmonic_stability` first, or make check-3d)")
    rows = [r for r in read_csv(path) if r["specimen"] == specimen and r["model"] == "default"
            and r["bifurcates"] is True and int(r["n"]) > 0]
    return sorted(({"n": int(r["n"]), "p_kPa": r["p_kPa"]} for r in rows), key=lambda r: r["p_kPa"])


def unfinished(ended: str, failure, last: dict, max_steps: int, folder) -> str | None:
    """Why the path ended before its stop (the diagnosis for stderr: exit 3), or None if it
    reached it. `last` is the last accepted row of path.csv, `failure` the follower's
    ContinuationStopped when it could not continue."""
    if ended not in ("failed", "max_steps"):
        return None
    where = (f"step {last['step']} (p = {last['p_kPa']:.6g} kPa, ΔV = {last['dV_ml']:.6g} ml, "
             f"extra negative pivots {last['extra_pivots']})")
    kept = f"the traced part is in {folder}"
    if ended == "max_steps":
        return (f"the 3D path spent its max_steps = {max_steps} before its stop (two harmonics unstable, or past "
                f"the limit point): last {where}; {kept}; a larger --max-steps traces further")
    return f"the 3D path stopped at {where}; the follower's diagnosis: {failure}; {kept}"


PETSC_PREFIXES = ("dome3d_",)
# The 3D path's largest step: the check counts negative pivots between accepted states, so the
# steps must separate n = 2 and n = 3 (0.69 kPa apart on B = 26). At the scene's default step_max
# (4) one step went from 4.41 to 7.19 kPa and took all four pivots at once; at 0.5 a step is
# about 0.35 kPa (within the default 24 steps to past n = 3).
STEP_MAX_3D = 0.5
DOFS_AT_HALF_T = 51_845      # the B = 26 dome at h = t/2 (its committed run); dofs scale as h⁻³


def build_parser() -> Parser:
    parser = Parser("python -m workflows.studies.dome_3d", __doc__, PETSC_PREFIXES, budget=True)
    parser.add_argument("--specimen", default="B26", help="B18, B22 or B26 (default B26)")
    parser.add_argument("--h", type=real, default=None, help=with_unit("element size", "mm", "t/2"))
    parser.add_argument("--max-steps", type=integer, default=24, help=with_unit("path steps at most", "1", 24))
    parser.add_argument("--out", help="output folder (default results/studies/dome_3d_check)")
    parser.add_argument("--quiet", action="store_true", help="print only the results: the brackets of the pivot count and the final line")
    return parser


def _parse(argv):
    args = build_parser().parse(argv)
    geometry = check_specimen(args.specimen)
    params = DomeParams(**geometry, pressure_element="continuous", max_steps=args.max_steps)
    h = args.h if args.h is not None else params.t / 2
    h = check("h", h, Range(params.t / 8, params.t * 4, True, True), "dome_3d")
    identity = RunIdentity("dome_3d_check", {"dome": params.as_dict(), "h": h, "petsc": petsc_identity(args.petsc)})
    return args, params, h, identity


def identity_for(argv) -> RunIdentity:
    return _parse(argv)[3]


def plan(argv=None):
    """The validated command line, within the budget, and its folder (nothing written)."""
    args, params, h, identity = _parse(argv)
    check_budget("h", h, DOFS_AT_HALF_T * (params.t / 2 / h) ** 3, "dofs_3d", args.allow_large, "unknowns")
    check_budget("max_steps", params.max_steps, params.max_steps, "path_steps", args.allow_large, "path steps")
    fourier_prediction(args.specimen)       # the 2D study it checks must be there (before any meshing)
    return args, params, h, identity, folder_for("studies.dome_3d", identity, validate_out(args.out))


def main(argv=None) -> None:
    args, params, h, identity, folder = plan(argv)
    apply_petsc_options(args.petsc, [PathFollower.factorisation("dome3d_")])
    comm = MPI.COMM_WORLD
    result_set = ResultSet(folder.path, identity, comm)
    t0 = time.perf_counter()
    scene = Dome3DScene(params, h, comm)
    solid, domain = scene.solid, scene.domain
    follower = scene.path_follower("dome3d_", step_max=STEP_MAX_3D, step=min(params.step, STEP_MAX_3D))
    follower.start()
    V0 = follower.state.response
    rows = [{"step": 0, "p_kPa": 0.0, "dV_ml": 0.0, "extra_pivots": 0, "newton_its": 0, "min_J": 1.0,
             "wall_s": time.perf_counter() - t0}]
    prediction = fourier_prediction(args.specimen)
    tell = teller(args.quiet, comm)      # --quiet: only the result line (as the other path CLIs)
    tell(f"{args.specimen} in 3D: {solid.num_dofs()} dofs, h = {h:g} mm; Fourier prediction: "
         + ", ".join(f"n = {c['n']} at {c['p_kPa']:.3f} kPa" for c in prediction[:3]))

    def on_accept(record: dict) -> None:
        rows.append({"step": record["step"], "p_kPa": record["load"] * KPA, "dV_ml": (record["response"] - V0) * ML,
                     "extra_pivots": record["extra_pivots"], "newton_its": record["newton_its"],
                     "min_J": solid.min_J(), "wall_s": time.perf_counter() - t0})
        check_interrupt(comm)
        r = rows[-1]
        tell(f"  step {r['step']:3d}  p = {r['p_kPa']:.4f} kPa  extra negative pivots {r['extra_pivots']}  "
             f"its {r['newton_its']}  {r['wall_s']:.0f} s")

    follower.on_accept = on_accept
    # stop once the two lowest harmonics (two pairs of modes) have turned unstable, or the pressure falls
    ended, failure = follower.run(lambda rec: "two_harmonics_unstable" if rec["extra_pivots"] >= 4
                                  else ("past_limit_point" if rec["dload_ds"] < 0 else None))
    follower.destroy()
    wall = time.perf_counter() - t0
    found = brackets(rows)
    for b in found:   # the k-th harmonic to turn unstable takes the count to 2k (a cos/sin pair)
        b["predicted"] = [{**c, "inside": b["p_before_kPa"] <= c["p_kPa"] <= b["p_after_kPa"]}
                          for k, c in enumerate(prediction, start=1) if b["from"] < 2 * k <= b["to"]]
    summary = {"specimen": args.specimen, "h_mm": h, "dofs": solid.num_dofs(), "steps": follower.state.step,
               "ended": ended, "failure": None if failure is None else str(failure), "brackets": found,
               "fourier_prediction": prediction, "wall_s": round(wall, 1)}
    out = result_set.path
    write_csv(out / "path.csv", rows, COLUMNS, comm)
    write_json(out / "summary.json", summary, comm)
    write_meta(out, {**params.as_dict(), "h": h, "step_max": STEP_MAX_3D, "element": "Taylor–Hood P2/P1 tetrahedra"}, wall, comm,
               mesh=domain.description, dofs=solid.num_dofs(), results=summary)
    out = result_set.commit()
    for b in found:       # the check's answer: printed under --quiet too
        said = ", ".join(f"n = {c['n']} at {c['p_kPa']:.3f} kPa" for c in b["predicted"]) or "none"
        say(comm, f"negative pivots {b['from']} → {b['to']} between {b['p_before_kPa']:.3f} and "
                  f"{b['p_after_kPa']:.3f} kPa (Fourier prediction: {said})")
    say(comm, f"{ended}, {follower.state.step} steps, {wall:.0f} s → {out}")
    # committed above: a path that ended before its stop keeps what it traced, and says so loudly
    problem = unfinished(ended, failure, rows[-1], params.max_steps, out)
    if problem:
        raise RunFailed(problem)


if __name__ == "__main__":
    run_cli(main)
