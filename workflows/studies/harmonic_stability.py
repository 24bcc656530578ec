"""Model adequacy of the axisymmetric dome: does a non-axisymmetric mode come before the
axisymmetric limit point? A Fourier-harmonic stability check along the traced path.

    python -m workflows.studies.harmonic_stability [--specimens B18,B22,B26] [--harmonics 0-8]

At every accepted arc-length step of each specimen's path (the default dome model), the Hessian
of the total potential for each circumferential wave number n is factorised
(solvers.harmonic_stability): its inertia counts the unstable harmonic-n modes and its eigenvalue
nearest zero, λ_n = ω_n² of the dry dome, is tracked (divided by its value in the unloaded state).
n = 0 must turn unstable exactly where the path's own inertia does (the pressure maximum): a
built-in check. Writes results/studies/harmonic_stability/{modes.csv, crossings.csv,
summary.json, meta.json}.
"""

from __future__ import annotations

import time

from mpi4py import MPI

from geometry.dome import DomeMarker
from parameters import ParameterError, check_choice
from scenes.dome import SPECIMENS, DomeParams, DomeScene, check_specimen
from scenes.dome import KPA, ML
from scenes.dome_path import critical_points
from solvers.harmonic_stability import HarmonicStability, first_instability
from workflows.run.cases import folder_for
from workflows.run.cli import Parser, apply_petsc_options, check_interrupt, petsc_identity, run_cli, say, validate_out
from workflows.run.identity import RunIdentity
from workflows.run.output import ResultSet, write_csv, write_json
from workflows.run.provenance import write_meta

MODE_COLUMNS = ["specimen", "model", "step", "s", "p_kPa", "dV_ml", "pole_depth", "n", "unstable", "lambda",
                "lambda_ratio", "lambda_2", "path_extra_pivots"]


# The model variants a check may use: the default mesh, one twice as fine, and the thesis' ring
# (tied under the cap, or also held below) on the ring runs' mesh (as the Makefile's ring runs).
VARIANTS = {
    "default": {},
    "refined": {"n_thickness": 2 * DomeParams.n_thickness, "n_meridian": 2 * DomeParams.n_meridian},
    "ring": {"ring": True, "n_thickness": 4, "n_meridian": 48, "max_steps": 150},
    "ring_sandwich": {"ring": True, "ring_support": "sandwich", "n_thickness": 4, "n_meridian": 48, "max_steps": 150},
}
STOPS = ("path", "all_crossed", "limit_point")
HARMONIC_STEP_MAX = 1.0    # the path step the harmonic check samples at (see trace)


def trace(specimen: str, harmonics: list[int], comm: MPI.Comm, variant: str = "default", stop_at: str = "path",
          quiet: bool = True, step_max: float | None = None) -> tuple[list[dict], dict]:
    """The specimen's path with the harmonic analysis at every accepted state (and the unloaded
    one), for a model `variant`; `stop_at`: the whole path (to the scene's stop depth), until
    every harmonic has turned unstable (a mesh check needs no more), or just past the pressure
    maximum (is any harmonic first?)."""
    check_choice("variant", variant, tuple(VARIANTS), "harmonic_stability")
    check_choice("stop_at", stop_at, STOPS, "harmonic_stability")
    params = DomeParams(**check_specimen(specimen), **VARIANTS[variant])
    scene = DomeScene(params, comm)
    hs = HarmonicStability(scene.solid, [(scene.pressure, scene.solid.ds(int(DomeMarker.OUTER)), -1.0)],
                           clamped=scene.clamped, axis=DomeMarker.AXIS, prefix="hstab_")
    # the harmonics' eigenvalues are sampled at the accepted states and their zeros found between
    # them linearly: the path's own step control does not see them (B26's n = 2 zero: 5.493 kPa at
    # the default step_max 4, 5.580 at 1, 5.582 at 0.5)
    step_max = HARMONIC_STEP_MAX if step_max is None else step_max
    follower = scene.path_follower("hpath_", step_max=step_max, step=min(params.step, step_max))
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
            rows.append({"specimen": specimen, "model": variant, "step": record["step"], "s": float(record["s"]),
                         "p_kPa": record["load"] * KPA, "dV_ml": (record["response"] - scene.V0) * ML,
                         "pole_depth": scene.pole_depth(uz), "n": n, "unstable": r["unstable"],
                         "lambda": lam, "lambda_ratio": lam / reference[n], "lambda_2": r["eigenvalues"][1],
                         "path_extra_pivots": record["extra_pivots"]})
        timing["analysis_s"] += time.perf_counter() - t0
        check_interrupt(comm)     # a requested stop happens here, between two accepted steps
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
        if stop_at == "all_crossed" and crossed >= set(harmonics):
            return "all_harmonics_crossed"
        if stop_at == "limit_point" and record["dload_ds"] < 0:
            return "past_limit_point"
        return "pole_below_base" if rows[-1]["pole_depth"] >= params.stop_depth else None

    ended, failure = follower.run(stop)
    crit = critical_points(follower.state.history, scene.V0, follower.state.extrema if follower.cfg.locate_extrema else None)
    info = {"specimen": specimen, "model": variant, "ended": ended, "failure": None if failure is None else str(failure),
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
        c = first_instability(series)
        row = {"specimen": info["specimen"], "model": info["model"], "n": n, "bifurcates": c is not None,
               "p_kPa": None, "dV_ml": None, "pole_depth": None, "before_limit_point": None,
               "p_over_p_cr": None}
        if c is not None:
            # n = 0 under pressure control is the limit point itself
            # (a path stopped once all harmonics crossed, before any pressure maximum, is before it)
            before = None if n == 0 else (c["s"] < info["s_cr"] if info["s_cr"] is not None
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


DEFAULT_CHECKS = "B26:2,3:refined;B26:1-4:ring_sandwich;B26:1-4:ring;B22:1-4:ring_sandwich"


def parse_checks(text: str) -> list[tuple]:
    """'B26:2,3:refined;…' → [(specimen, harmonics, variant, stop_at), …]."""
    if text == "none":
        return []
    runs = []
    for item in text.split(";"):
        parts = item.split(":")
        if len(parts) != 3:
            raise ParameterError("checks", item, "SPECIMEN:HARMONICS:VARIANT, e.g. B26:2,3:refined")
        sp, harm, variant = parts
        check_specimen(sp)
        check_choice("check variant", variant, tuple(v for v in VARIANTS if v != "default"), "harmonic_stability")
        runs.append((sp, parse_harmonics(harm), variant, "all_crossed" if variant == "refined" else "limit_point"))
    return runs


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


PETSC_PREFIXES = ("hpath_", "hstab_")   # the path's SNES and K, the harmonic Hessians' factorisation


def build_parser() -> Parser:
    parser = Parser("python -m workflows.studies.harmonic_stability", __doc__, PETSC_PREFIXES)
    parser.add_argument("--specimens", default="B18,B22,B26", help="comma-separated, of B18, B22, B26")
    parser.add_argument("--harmonics", default="0-8", help="wave numbers, e.g. 0-8 or 0,2,4 (default 0-8)")
    parser.add_argument("--checks", default=DEFAULT_CHECKS,
                        help="SPECIMEN:HARMONICS:VARIANT[;…] further runs: 'refined' (a mesh twice as fine, up to "
                             "where all harmonics have turned unstable) or 'ring'/'ring_sandwich' (the thesis' "
                             f"ring, up to just past its pressure maximum); default {DEFAULT_CHECKS!r}; 'none' to skip")
    parser.add_argument("--out", help="output folder (default results/studies/harmonic_stability)")
    parser.add_argument("--quiet", action="store_true")
    return parser


def _parse(argv):
    args = build_parser().parse(argv)
    specimens = [check_specimen(s) and s for s in args.specimens.split(",")]
    harmonics = parse_harmonics(args.harmonics)
    checks = parse_checks(args.checks)
    identity = RunIdentity("harmonic_stability", {"specimens": specimens, "harmonics": harmonics,
                                                  "checks": [list(c) for c in checks],
                                                  "petsc": petsc_identity(args.petsc)})
    return args, specimens, harmonics, checks, identity


def identity_for(argv) -> RunIdentity:
    return _parse(argv)[4]


def plan(argv=None):
    """The validated command line and its folder (nothing written)."""
    args, specimens, harmonics, checks, identity = _parse(argv)
    return args, specimens, harmonics, checks, identity, folder_for("studies.harmonic_stability", identity,
                                                                    validate_out(args.out))


def main(argv=None) -> None:
    args, specimens, harmonics, checks, identity, folder = plan(argv)
    apply_petsc_options(args.petsc)
    comm = MPI.COMM_WORLD
    result_set = ResultSet(folder.path, identity, comm)
    t0 = time.perf_counter()
    runs = [(sp, harmonics, "default", "path") for sp in specimens] + checks
    all_rows, all_cross, infos = [], [], []
    for sp, harm, variant, stop_at in runs:
        rows, info = trace(sp, harm, comm, variant=variant, stop_at=stop_at, quiet=args.quiet)
        info.update(consistency(rows))
        cross = crossings(rows, harm, info)
        all_rows += rows
        all_cross += cross
        infos.append(info)
        first = min((c for c in cross if c["bifurcates"] and c["n"] > 0), key=lambda c: c["dV_ml"], default=None)
        limit = ("not reached" if info["p_cr_kPa"] is None else
                 f"{info['p_cr_kPa']:.3f} kPa at ΔV = {info['dV_cr_ml']:.3f} ml")
        say(comm, f"{sp} ({info['model']} model): P_cr {limit}; first harmonic "
                  + ("none" if first is None else
                     f"n = {first['n']} at p = {first['p_kPa']:.3f} kPa, ΔV = {first['dV_ml']:.3f} ml "
                     f"({'before' if first['before_limit_point'] else 'after'} the limit point)")
                  + f"; n = 0 vs path inertia mismatches: {info['n0_count_mismatches']}; path {info['ended']}"
                  + (f" ({info['failure']})" if info["failure"] else "") + f"; {info['wall_s']} s")
    out = result_set.path
    write_csv(out / "modes.csv", all_rows, MODE_COLUMNS, comm)
    write_csv(out / "crossings.csv", all_cross, list(all_cross[0]), comm)
    write_json(out / "summary.json", {"specimens": infos, "harmonics": harmonics, "crossings": all_cross}, comm)
    wall = time.perf_counter() - t0
    write_meta(out, {"specimens": specimens, "harmonics": harmonics, "checks": args.checks, "variants": VARIANTS, "dome": DomeParams().as_dict(),
                     "specimen_geometry": {s: SPECIMENS[s] for s in specimens}}, wall, comm)
    result_set.commit()


if __name__ == "__main__":
    run_cli(main)
