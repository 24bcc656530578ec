"""Model adequacy of the axisymmetric dome: does a non-axisymmetric mode come before the
axisymmetric limit point? A Fourier-harmonic stability check along the traced path.

    python -m workflows.harmonic_stability [--specimens B18,B22,B26] [--harmonics 0-8]

At every accepted arc-length step of each specimen's path (the default dome model), the Hessian
of the total potential for each circumferential wave number n is factorised
(solvers.harmonic_stability): its inertia counts the unstable harmonic-n modes and its eigenvalue
nearest zero, λ_n = ω_n² of the dry dome, is tracked (divided by its value in the unloaded state).
n = 0 must turn unstable exactly where the path's own inertia does (the pressure maximum): a
built-in check. Writes results/studies/harmonic_stability/{modes.csv, crossings.csv,
summary.json, meta.json}.
"""

from __future__ import annotations

import argparse
import time

from mpi4py import MPI

from geometry.dome import DomeMarker
from parameters import ParameterError
from solvers.arclength import PathFollower
from solvers.harmonic_stability import HarmonicStability, first_crossing
from workflows.cli import run_cli, say
from workflows.dome_scene import SPECIMENS, DomeParams, DomeScene, check_specimen
from workflows.output import results_dir, write_csv, write_json
from workflows.provenance import write_meta
from workflows.snap_through import KPA, ML, critical_points

MODE_COLUMNS = ["specimen", "mesh", "step", "s", "p_kPa", "dV_ml", "pole_depth", "n", "unstable", "lambda",
                "lambda_ratio", "lambda_2", "path_extra_pivots"]


def trace(specimen: str, harmonics: list[int], comm: MPI.Comm, refine: int = 1, until_all_crossed: bool = False,
          quiet: bool = True) -> tuple[list[dict], dict]:
    """The specimen's path with the harmonic analysis at every accepted state (and the unloaded
    one), on the default mesh or one `refine` times finer in both directions; with
    `until_all_crossed` the path stops once every harmonic has turned unstable (a mesh check
    needs no more)."""
    d = DomeParams()
    params = DomeParams(**check_specimen(specimen), n_thickness=d.n_thickness * refine,
                        n_meridian=d.n_meridian * refine)
    mesh = "default" if refine == 1 else f"refined x{refine}"
    scene = DomeScene(params, comm)
    hs = HarmonicStability(scene.solid, [(scene.pressure, scene.solid.ds(int(DomeMarker.OUTER)), -1.0)],
                           clamped=[DomeMarker.BASE], axis=DomeMarker.AXIS, prefix="hstab_")
    follower = PathFollower(scene.loaded_system(), params.continuation(), load_scale=scene.pressure_scale,
                            prefix="hpath_")
    rows: list[dict] = []
    reference: dict[int, float] = {}
    timing = {"analysis_s": 0.0}

    def analyse(record: dict) -> None:
        t0 = time.perf_counter()
        uz, _ = scene.pole_displacement()
        for n in harmonics:
            r = hs.analyse(n)
            # the lower of the two eigenvalues nearest zero: the lowest positive one while the
            # harmonic is stable, the negative one once it is not
            lam = r["eigenvalues"][0]
            reference.setdefault(n, lam)
            rows.append({"specimen": specimen, "mesh": mesh, "step": record["step"], "s": float(record["s"]),
                         "p_kPa": record["load"] * KPA, "dV_ml": (record["response"] - scene.V0) * ML,
                         "pole_depth": scene.pole_depth(uz), "n": n, "unstable": r["unstable"],
                         "lambda": lam, "lambda_ratio": lam / reference[n], "lambda_2": r["eigenvalues"][1],
                         "path_extra_pivots": record["extra_pivots"]})
        timing["analysis_s"] += time.perf_counter() - t0
        if not quiet:
            say(comm, f"  {specimen} step {record['step']:3d} p = {record['load'] * KPA:.3f} kPa  unstable: "
                      + " ".join(f"n{row['n']}:{row['unstable']}" for row in rows[-len(harmonics):]))

    t_start = time.perf_counter()
    follower.start()
    analyse({"step": 0, "s": 0.0, "load": 0.0, "response": scene.V0, "extra_pivots": 0})
    follower.on_accept = analyse
    crossed: set[int] = set()

    def stop(record: dict) -> str | None:
        crossed.update(r["n"] for r in rows[-len(harmonics):] if r["unstable"] > 0)
        if until_all_crossed and crossed >= set(harmonics):
            return "all_harmonics_crossed"
        return "pole_below_base" if rows[-1]["pole_depth"] >= params.stop_depth else None

    ended, failure = follower.run(stop)
    crit = critical_points(follower.state.history, scene.V0)
    info = {"specimen": specimen, "mesh": mesh, "ended": ended, "failure": None if failure is None else str(failure),
            "p_cr_kPa": crit["p_cr_kPa"], "dV_cr_ml": crit["dV_cr_ml"], "s_cr": crit["s_cr"], "steps": follower.state.step,
            "dofs_path": scene.num_dofs(), "dofs_harmonic": hs.space.dofmap.index_map.size_global
            * hs.space.dofmap.index_map_bs, "wall_s": round(time.perf_counter() - t_start, 2),
            "analysis_s": round(timing["analysis_s"], 2)}
    follower.destroy()
    hs.destroy()
    return rows, info


def crossings(rows: list[dict], harmonics: list[int], info: dict) -> list[dict]:
    """Per harmonic: the first loss of stability along the path, against the limit point."""
    out = []
    for n in harmonics:
        series = [r for r in rows if r["n"] == n]
        c = first_crossing(series, key="lambda", along="s")
        row = {"specimen": info["specimen"], "mesh": info["mesh"], "n": n, "bifurcates": c is not None,
               "p_kPa": None, "dV_ml": None, "pole_depth": None, "before_limit_point": None,
               "p_over_p_cr": None}
        if c is not None:
            # n = 0 under pressure control is the limit point itself
            # (a path stopped once all harmonics crossed, before any pressure maximum, is before it)
            before = None if n == 0 else (c["dV_ml"] < info["dV_cr_ml"] if info["dV_cr_ml"] is not None
                                          else info["ended"] == "all_harmonics_crossed")
            row.update(p_kPa=c["p_kPa"], dV_ml=c["dV_ml"], pole_depth=c["pole_depth"], before_limit_point=before,
                       p_over_p_cr=c["p_kPa"] / info["p_cr_kPa"] if info["p_cr_kPa"] else None)
        out.append(row)
    return out


def consistency(rows: list[dict]) -> dict:
    """n = 0 against the path's own inertia (the same physics, two independent assemblies)."""
    n0 = [r for r in rows if r["n"] == 0]
    mismatched = [r["step"] for r in n0 if r["unstable"] != r["path_extra_pivots"]]
    return {"n0_steps": len(n0), "n0_count_mismatches": mismatched}


def parse_harmonics(text: str) -> list[int]:
    try:
        if "-" in text:
            a, b = (int(v) for v in text.split("-"))
            values = list(range(a, b + 1))
        else:
            values = [int(v) for v in text.split(",")]
    except ValueError:
        raise ParameterError("harmonics", text, "a range like 0-8 or a list like 0,2,4") from None
    if not values or min(values) < 0 or max(values) > 64:
        raise ParameterError("harmonics", text, "wave numbers in [0, 64]")
    return values


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(prog="python -m workflows.harmonic_stability", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--specimens", default="B18,B22,B26")
    parser.add_argument("--harmonics", default="0-8", help="wave numbers, e.g. 0-8 or 0,2,4 (default 0-8)")
    parser.add_argument("--check", default="B26:2,3",
                        help="SPECIMEN:HARMONICS re-run on a mesh twice as fine in both directions, up to where "
                             "all of them have turned unstable (default B26:2,3; 'none' to skip)")
    parser.add_argument("--quiet", action="store_true")
    args, _ = parser.parse_known_args(argv)
    specimens = [check_specimen(s) and s for s in args.specimens.split(",")]
    harmonics = parse_harmonics(args.harmonics)
    comm = MPI.COMM_WORLD
    t0 = time.perf_counter()
    runs = [(sp, harmonics, 1) for sp in specimens]
    if args.check != "none":
        sp, _, hs = args.check.partition(":")
        runs.append((check_specimen(sp) and sp, parse_harmonics(hs or "2"), 2))
    all_rows, all_cross, infos = [], [], []
    for sp, harm, refine in runs:
        rows, info = trace(sp, harm, comm, refine=refine, until_all_crossed=refine > 1, quiet=args.quiet)
        info.update(consistency(rows))
        cross = crossings(rows, harm, info)
        all_rows += rows
        all_cross += cross
        infos.append(info)
        first = min((c for c in cross if c["bifurcates"] and c["n"] > 0), key=lambda c: c["dV_ml"], default=None)
        limit = ("not reached" if info["p_cr_kPa"] is None else
                 f"{info['p_cr_kPa']:.3f} kPa at ΔV = {info['dV_cr_ml']:.3f} ml")
        say(comm, f"{sp} ({info['mesh']} mesh): P_cr {limit}; first harmonic "
                  + ("none" if first is None else
                     f"n = {first['n']} at p = {first['p_kPa']:.3f} kPa, ΔV = {first['dV_ml']:.3f} ml "
                     f"({'before' if first['before_limit_point'] else 'after'} the limit point)")
                  + f"; n = 0 vs path inertia mismatches: {info['n0_count_mismatches']}; {info['wall_s']} s")
    out = results_dir("studies", "harmonic_stability", comm=comm)
    write_csv(out / "modes.csv", all_rows, MODE_COLUMNS, comm)
    write_csv(out / "crossings.csv", all_cross, list(all_cross[0]), comm)
    write_json(out / "summary.json", {"specimens": infos, "harmonics": harmonics, "crossings": all_cross}, comm)
    wall = time.perf_counter() - t0
    write_meta(out, {"specimens": specimens, "harmonics": harmonics, "check": args.check, "dome": DomeParams().as_dict(),
                     "specimen_geometry": {s: SPECIMENS[s] for s in specimens}}, wall, comm)


if __name__ == "__main__":
    run_cli(main)
