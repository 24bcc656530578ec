"""Peers side by side with ours, on the same meshes, spaces and forms, in one process: speed
against accuracy of the domes' critical points, and the unfolding's integrators.

    python -m workflows.benchmarks.peer_benchmark [--install-only] [--wheels DIR] [--specimens B18,B22,B26]
                                       [--h 0.1,0.2,0.4,0.8,1.6,3.2] [--newton 1e-5,1e-3,1e-2] [--repeat 3]
                                       [--no-unfolding] [--quiet]

(a) Domes. The reference of each dome is our finely traced path (workflows.studies.continuation's
    REFERENCE: Newton to 1e-10, extrema solved for to 1e-8). Then, every run a real one, to
    the stop depth, only the stepping timed (warm: a short untimed run of each solver first
    compiles or loads every form), each configuration `repeat` times interleaved with the others
    (the fastest counts):
    - ours at several settings along the front (OURS_FRONT, the defaults among them);
    - dolfiny 0.9.0's Crisfield at every fixed step h (workflows.benchmarks.peers.crisfield), and once with
      its default plain-dot arc length;
    - PETSc's own SNESNEWTONAL at every fixed step h (workflows.benchmarks.peers.newtonal), exact and once
      normal correction;
    each peer at every step h of `--h` and beyond it, doubling the step while the peer still completes
    the path at one of its tolerances (every fixed step that works, and the first that does not),
    and at every Newton tolerance of `--newton` (default: our follower's
    1e-5 and the 1e-3 and 1e-2 of our front's sketches). A peer's configuration is the pair: at a
    coarse step the sampling, not Newton, limits its accuracy, and a loose tolerance saves a quarter to a third
    of its iterations there, so comparing our loose sketches with the peer at our tight default
    would flatter ours.
    The error of P_cr and of ΔV at P_cr against the reference; per peer, at every accuracy one of
    its runs reaches, the fastest of its runs that reach it against the fastest of ours that do.
(b) Unfolding (default shell, one fixed Δt = 0.02 for both: ODEInt2 has no adaptive step):
    dolfiny's ODEInt2 (full Newton, and PETSc's lagged Jacobian) for as many steps as our run
    takes, against ours with its frozen tangent and full Newton (workflows.benchmarks.peers.odeint).

Writes results/benchmarks/peers/{front.csv, paths.csv, unfolding.csv, summary.json, meta.json}.
"""

from __future__ import annotations

import math
import os
import tempfile
import time
from importlib import metadata
from pathlib import Path
from typing import Callable

from mpi4py import MPI

from parameters import ParameterError
from scenes.dome import SPECIMENS, DomeParams, check_specimen
from scenes.shell import ShellParams
from workflows.benchmarks.peers import crisfield, newtonal, odeint
from workflows.benchmarks.peers.install import ensure_dolfiny, import_dolfiny
from workflows.run.cli import Parser, check_interrupt, integer, run_cli, say, with_unit
from workflows.run.output import begin_set, write_csv, write_json
from workflows.run.provenance import machine, versions, write_meta
from workflows.studies.continuation import REFERENCE, REFERENCE_EXTRA_DEPTH, DomeBench
from workflows.unfolding import CollapseSettings

# ours along the front, from the most accurate to the fastest (the defaults among them). The loose
# settings abandon a corrector whose residual grows 3× beyond its first (divergence_factor): a step
# too long for Newton diverges from its first iteration, and PETSc's 1e4 spends 4-6 iterations on it
# (the accepted steps of these settings on the three domes are the same either way)
FAIL_FAST = {"divergence_factor": 3.0}
OURS_FRONT = {
    "defaults": {},
    "Newton 1e-9": {"tolerance": 1e-9},
    "path tolerance 0.05": {"path_tolerance": 0.05},
    "one solve per extremum": {"extremum_tolerance": 0.5, "extremum_newton_tolerance": 1e-5},
    "extrema by Hermite only": {"locate_extrema": False},
    "quick look: Hermite only, path tolerance 0.4, steps ≤ 8, Newton 1e-4, divergence 3×":
        {"locate_extrema": False, "path_tolerance": 0.4, "step_max": 8.0, "tolerance": 1e-4, **FAIL_FAST},
    # the sketches: the accuracy of the peers' coarsest steps (1e-3 on P_cr), at the fewest iterations
    "sketch: Hermite only, path tolerance 0.8, steps ≤ 12, Newton 1e-3, divergence 3×":
        {"locate_extrema": False, "path_tolerance": 0.8, "step_max": 12.0, "tolerance": 1e-3, **FAIL_FAST},
    "sketch, turns ≤ 35°: Hermite only, path tolerance 0.6, steps ≤ 12, Newton 1e-3, divergence 3×":
        {"locate_extrema": False, "path_tolerance": 0.6, "step_max": 12.0, "tolerance": 1e-3, "turn_deg": 35.0,
         "max_turn_deg": 60.0, **FAIL_FAST},
    # the accuracy of the peers' coarsest step (1e-2 on P_cr) in the fewest factorisations: the first
    # step long (7, past B = 18's limit point), Newton loose (each step costs 2-3 iterations however
    # tight: the predictor's distance, not the tolerance, sets the count)
    "coarse sketch: Hermite only, first step 7, path tolerance 0.9, turns ≤ 25°, steps ≤ 10, Newton 1e-2, "
    "divergence 3×":
        {"locate_extrema": False, "step": 7.0, "step_max": 10.0, "path_tolerance": 0.9, "turn_deg": 25.0,
         "max_turn_deg": 56.25, "tolerance": 1e-2, **FAIL_FAST},
}
ERRORS = ("p_cr_kPa", "dV_cr_ml")
# the smallest ratio is also given over the accuracies at least this fine (of P_cr or of ΔV at P_cr):
# the coarsest peer runs miss P_cr by per cent, ΔV_cr by tens of per cent
ACCURATE = 1e-3
# the peers' steps double beyond the --h grid while they complete the path, up to this step (many
# times the whole path's scaled length)
EXTEND_MAX = 100.0


def _rel(a, b):
    return None if a is None or b is None else abs(a / b - 1.0)


def speedups(ours: list[dict], peer: list[dict], key: str) -> list[dict]:
    """At every accuracy a completed peer run reaches (its error of `key`), the fastest peer run
    reaching it against the fastest of ours reaching it."""
    done = lambda runs: [r for r in runs if r["ended"] == "pole_below_base" and r[f"error_{key}"] is not None]  # noqa: E731
    out = []
    for d in sorted(done(peer), key=lambda r: r[f"error_{key}"]):
        e = d[f"error_{key}"]
        t_peer = min(r["path_wall_s"] for r in done(peer) if r[f"error_{key}"] <= e)
        mine = [r["path_wall_s"] for r in done(ours) if r[f"error_{key}"] <= e]
        t_ours = min(mine) if mine else None
        out.append({"accuracy": e, "peer_config": d["config"], "peer_fastest_s": t_peer, "ours_fastest_s": t_ours,
                    "ratio_peer_over_ours": None if t_ours is None else t_peer / t_ours})
    return out


def steps_beyond(h_last: float, completed: bool, completes: Callable[[float], bool],
                 limit: float = EXTEND_MAX) -> list[float]:
    """The steps tried beyond a grid whose largest step h_last did (`completed`) or did not complete
    the path: doubling while `completes(h)` (which runs the peer at h) says the last one did, up to
    `limit`; the first step that fails is among them."""
    tried = []
    h = h_last
    while completed and 2.0 * h <= limit:
        h *= 2.0
        tried.append(h)
        completed = completes(h)
    return tried


def _at_tolerance(tol: float, default: float, run: tuple[dict, list]) -> tuple[dict, list]:
    """A peer's (record, rows) labelled with its Newton tolerance (the label unchanged at our default)."""
    record, rows = run
    record["newton_tolerance"] = tol
    if tol != default:
        record["config"] += f", Newton {tol:g}"
    return record, rows


def dome_front(case: str, dolfiny, steps_h: list[float], newton: list[float], repeat: int, comm: MPI.Comm,
               log) -> tuple[dict, list, list]:
    params = DomeParams(**check_specimen(case))
    tol = params.continuation().tolerance
    bench = DomeBench(case, comm)
    # warm-up: every solver's forms compiled or loaded before anything is timed
    bench.trace(max_steps=2)
    crisfield.crisfield_dome(dolfiny, params, 0.4, "displacement", tol, comm, max_steps=1)
    newtonal.newtonal_dome(params, 0.4, tol, comm, max_steps=1)
    ref = bench.trace(extra_depth=REFERENCE_EXTRA_DEPTH, **REFERENCE)
    log(f"{case}: reference P_cr = {ref['p_cr_kPa']:.7f} kPa, ΔV_cr = {ref['dV_cr_ml']:.7f} ml")
    best: dict[tuple, dict] = {}
    traced: dict[tuple, list] = {}      # the accepted points of each configuration's fastest run

    def keep(key, record, rows=None):
        if key not in best or record["path_wall_s"] < best[key]["path_wall_s"]:
            best[key] = record
            if rows is not None:
                traced[key] = rows

    peers = {"crisfield": lambda h, t: crisfield.crisfield_dome(dolfiny, params, h, "displacement", t, comm),
             "newtonal": lambda h, t: newtonal.newtonal_dome(params, h, t, comm)}
    peer_steps = {name: list(steps_h) for name in peers}

    def completed(name: str, h: float) -> bool:
        """Whether the peer's fastest run at step h completed the path at one of the tolerances."""
        return any(best[(name, h, t)]["ended"] == "pole_below_base" for t in newton)

    def run_peer(name: str, h: float) -> bool:
        """The peer at step h and every Newton tolerance; whether one of them completed the path."""
        for t in newton:
            keep((name, h, t), *_at_tolerance(t, tol, peers[name](h, t)))
        return completed(name, h)

    for rep in range(repeat):
        for name, settings in OURS_FRONT.items():
            rows_ours: list = []
            r = bench.trace(path=rows_ours, **settings)
            keep(("ours", name), {"solver": "ours", "config": name, **r}, rows_ours)
        for h in steps_h:
            for name in peers:
                run_peer(name, h)
        for name in peers:
            for h in peer_steps[name][len(steps_h):]:
                run_peer(name, h)
        if rep == 0:
            # every fixed step that works: beyond the grid the step doubles while the peer still
            # completes the path at one of its tolerances (a grid ending where a peer still works
            # would leave out its cheapest runs)
            for name in peers:
                h = max(steps_h)
                peer_steps[name] += steps_beyond(h, completed(name, h), lambda h, name=name: run_peer(name, h))
            keep(("crisfield all", 0.4), *crisfield.crisfield_dome(dolfiny, params, 0.4, "all", tol, comm))
            keep(("newtonal normal", 0.4), *newtonal.newtonal_dome(params, 0.4, tol, comm, correction="normal"))
    rows = []
    for record in best.values():
        row = {"case": case, **{k: v for k, v in record.items() if not isinstance(v, dict)},
               "failure": "" if not record.get("failure") else str(record["failure"])}
        for k in ERRORS:
            row[f"error_{k}"] = _rel(record.get(k), ref[k])
        rows.append(row)
        log(f"  {case} {row['solver']} {row['config']}: {row['path_wall_s']:.3f} s, {row['steps']} steps, "
            f"{row['newton_its']} its, {row['ended']}, error P_cr {row['error_p_cr_kPa']}")
    ours = [r for r in rows if r["solver"] == "ours"]
    result = {"reference": {k: ref[k] for k in ("p_cr_kPa", "dV_cr_ml", "dV_volume_max_ml", "steps")},
              "at_defaults": next(r for r in ours if r["config"] == "defaults")}
    for peer, name in (("dolfiny Crisfield", "crisfield"), ("PETSc SNESNEWTONAL", "newtonal")):
        theirs = [r for r in rows if r["solver"] == peer and r.get("inner", "displacement") == "displacement"
                  and r.get("correction", "exact") == "exact"]
        entry = {k: speedups(ours, theirs, k) for k in ERRORS}
        ratios = [x["ratio_peer_over_ours"] for k in ERRORS for x in entry[k]]
        entry["min_ratio"] = min((x for x in ratios if x is not None), default=None)
        entry["min_ratio_accurate"] = min((x["ratio_peer_over_ours"] for k in ERRORS for x in entry[k]
                                          if x["ratio_peer_over_ours"] is not None and x["accuracy"] <= ACCURATE),
                                         default=None)
        entry["accurate_means_errors_at_most"] = ACCURATE
        entry["peer_completed_runs"] = sum(r["ended"] == "pole_below_base" for r in theirs)
        entry["peer_failed_runs"] = [r["config"] for r in theirs if r["ended"] != "pole_below_base"]
        entry["steps_h"] = peer_steps[name]
        result[peer] = entry
    paths = [{"case": case, "solver": best[k]["solver"], "config": best[k]["config"], "h": best[k].get("h", ""),
              "newton_tolerance": best[k].get("newton_tolerance", ""), **point}
             for k, points in traced.items() for point in points]
    return result, rows, paths


def unfolding_peer(dolfiny, comm: MPI.Comm, log) -> tuple[dict, list[dict]]:
    with tempfile.TemporaryDirectory() as tmp:     # our runs' own result files: scratch
        return _unfolding_peer(dolfiny, comm, log, Path(comm.bcast(tmp, root=0)))


def _unfolding_peer(dolfiny, comm: MPI.Comm, log, runs: Path) -> tuple[dict, list[dict]]:
    shell = ShellParams()
    dt = odeint.PEER_DT            # one fixed step for both: dolfiny's ODEInt2 has no adaptive step
    warm = CollapseSettings(fields_every=0, dt=dt, t_end=2 * dt)
    odeint.ours_unfolding(shell, warm, comm, runs / "warm")
    odeint.dolfiny_unfolding(dolfiny, shell, warm, 2, False, comm)
    st = CollapseSettings(fields_every=0, dt=dt)
    ours, ours_rows = odeint.ours_unfolding(shell, st, comm, runs / "ours_frozen")
    ours_full, _ = odeint.ours_unfolding(shell, CollapseSettings(fields_every=0, dt=dt, reuse_tangent=False), comm,
                                         runs / "ours_full")
    theirs, their_rows = odeint.dolfiny_unfolding(dolfiny, shell, st, ours["steps"], False, comm)
    lagged, lag_rows = odeint.dolfiny_unfolding(dolfiny, shell, st, ours["steps"], True, comm)
    log(f"unfolding: ours {ours['wall_s']:.2f} s (frozen), {ours_full['wall_s']:.2f} s (full Newton); dolfiny "
        f"{theirs['wall_s']:.2f} s (full Newton), {lagged['wall_s']:.2f} s (lagged Jacobian)")
    result = {"dt": st.dt, "rho_inf": st.rho_inf, "dofs": ours["dofs"], "ours": ours, "ours_full_newton": ours_full,
              "dolfiny": theirs, "dolfiny_lagged_jacobian": lagged,
              "agreement_dolfiny_vs_ours": odeint.agreement(ours_rows, their_rows),
              "agreement_dolfiny_lagged_vs_ours": odeint.agreement(ours_rows, lag_rows),
              "ratio_ours_over_dolfiny": ours["wall_s"] / theirs["wall_s"],
              "ratio_full_newton_ours_over_dolfiny": ours_full["wall_s"] / theirs["wall_s"],
              "ratio_frozen_ours_over_dolfiny_lagged": ours["wall_s"] / lagged["wall_s"]}
    cols = ("t", "rim_u_theta", "rim_u_R_inner", "pole_u_z", "total", "newton_its")
    traces = [{"solver": "ours", **{k: r[k] for k in cols}} for r in ours_rows] + \
             [{"solver": "dolfiny", **{k: r[k] for k in cols}} for r in their_rows]
    return result, traces


def _numbers(text: str, name: str, low: float, high: float) -> list[float]:
    allowed = f"numbers in [{low:g}, {high:g}] separated by commas"
    try:
        values = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise ParameterError(name, text, allowed) from None
    if not values or any(not (low <= v <= high and math.isfinite(v)) for v in values):
        raise ParameterError(name, text, allowed)
    return values


def plan(argv=None):
    """The validated command line (nothing installed, run or written): (args, specimens, steps)."""
    parser = Parser("python -m workflows.benchmarks.peer_benchmark", __doc__, ("peer_",))
    parser.add_argument("--install-only", action="store_true", help="install dolfiny into the cache and stop")
    parser.add_argument("--wheels", help="install dolfiny offline from the wheels in this directory")
    parser.add_argument("--specimens", default=",".join(SPECIMENS), help="comma-separated, of "
                        + ", ".join(SPECIMENS) + " (default: all three)")
    parser.add_argument("--h", default="0.1,0.2,0.4,0.8,1.6,3.2",
                        help="the peers' fixed steps, comma-separated [1: the scaled arc length of ours]; beyond the "
                             "largest, the step doubles while the peer completes the path "
                             "(default 0.1,0.2,0.4,0.8,1.6,3.2)")
    parser.add_argument("--newton", default="1e-5,1e-3,1e-2",
                        help="the peers' Newton tolerances, comma-separated [1: relative to the reference load, "
                             "as ours] (default 1e-5,1e-3,1e-2)")
    parser.add_argument("--repeat", type=integer, default=3,
                        help=with_unit("runs of every configuration (the fastest counts)", "1", 3))
    parser.add_argument("--no-unfolding", action="store_true")
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse(argv)
    specimens = [s.strip() for s in args.specimens.split(",") if s.strip()]
    if not specimens:
        raise ParameterError("specimens", args.specimens, "some of " + ", ".join(SPECIMENS))
    for s in specimens:
        check_specimen(s)
    steps_h = _numbers(args.h, "h", 0.01, 10.0)
    newton = _numbers(args.newton, "newton", 1e-12, 0.1)
    if not 1 <= args.repeat <= 20:
        raise ParameterError("repeat", args.repeat, "an integer in [1, 20]")
    return args, specimens, steps_h, newton


def main(argv=None) -> None:
    args, specimens, steps_h, newton = plan(argv)
    comm = MPI.COMM_WORLD
    target = ensure_dolfiny(args.wheels, comm)
    if args.install_only:
        say(comm, f"dolfiny ready in {target}")
        return
    t_start = time.perf_counter()
    dolfiny = import_dolfiny(target)
    log = (lambda m: None) if args.quiet else (lambda m: say(comm, m))
    load0 = os.getloadavg()
    domes, front, paths = {}, [], []
    for case in specimens:
        domes[case], rows, p = dome_front(case, dolfiny, steps_h, newton, args.repeat, comm, log)
        front += rows
        paths += p
        check_interrupt(comm)
    unfolding, traces = (None, []) if args.no_unfolding else unfolding_peer(dolfiny, comm, log)
    wall = time.perf_counter() - t_start
    result_set = begin_set("benchmarks", "peers", comm=comm)
    out = result_set.path
    env = {"machine": machine(comm), "versions": {**versions(), "dolfiny": metadata.version("dolfiny")},
           "loadavg_start": load0, "loadavg_end": os.getloadavg(),
           "timing": "warm, one process, OMP_NUM_THREADS=" + os.environ.get("OMP_NUM_THREADS", "") +
                     "; the domes' walls are the stepping only (no scene build), each the fastest of "
                     f"{args.repeat} interleaved runs"}
    summary = {"domes": domes, "unfolding": unfolding, "wall_s": wall, **env,
               "notes": crisfield.NOTES + newtonal.NOTES + odeint.NOTES}
    write_json(out / "summary.json", summary, comm)
    write_csv(out / "front.csv", front, comm=comm)
    write_csv(out / "paths.csv", paths, comm=comm)
    if traces:
        write_csv(out / "unfolding.csv", traces, comm=comm)
    headline = {c: {p: d[p]["min_ratio"] for p in ("dolfiny Crisfield", "PETSc SNESNEWTONAL")} for c, d in domes.items()}
    write_meta(out, {"specimens": {s: SPECIMENS[s] for s in specimens}, "h": steps_h, "newton": newton,
                     "repeat": args.repeat,
                     "ours_front": OURS_FRONT, "reference": REFERENCE}, wall, comm, results=headline)
    out = result_set.commit()
    say(comm, f"peer benchmark: {wall:.1f} s → {out}; smallest peer/ours ratio per dome: {headline}")


if __name__ == "__main__":
    run_cli(main)
