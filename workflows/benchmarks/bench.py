"""Speed benchmarks, warm (every form compiled or loaded by a first, untimed run), with the floor
of one assembly of the tangent plus one LU factorisation and solve of the same system, timed in
the same process, and a profile of one B = 22 path.

    python -m workflows.benchmarks.bench [--repeat 3]   # → results/benchmarks/{snap_through,unfolding,profile_B22}.json

Per dome: the path (the follower from the unloaded state to the stop depth: what the targets
are about), the whole run as `workflows.snap_through` does it (scene built, result files
written, no fields or checkpoints), steps, Newton iterations (all: rejected attempts and the
located extrema included), LDLᵀ factorisations, time per iteration against the floor. The
default unfolding run (forward + 8 modes + collapse past t*_radial), timed alternately with the
previous default (workflows.studies.unfolding.benchmark). Targets (issue 10): the B = 22 path in
≤ 40 Newton iterations and ≤ 0.6 s, the three together ≤ 2.5 s; the default unfolding run ≤ 3 s.
Each time is the fastest of `repeat` runs (the machine is shared: the spread is written too).
"""

from __future__ import annotations

import cProfile
import os
import platform
import pstats
import tempfile
import time
from pathlib import Path

import ufl
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from mpi4py import MPI
from petsc4py import PETSc

from parameters import ParameterError
from scenes.dome import SPECIMENS, DomeParams
from scenes.shell import ShellParams
from workflows.run.cli import Parser, check_interrupt, integer, run_cli, say
from workflows.run.output import results_dir, write_json
from workflows.run.provenance import machine, versions, write_meta
from workflows.snap_through import run as run_dome
from workflows.studies.continuation import DomeBench
from workflows.studies.unfolding import benchmark as unfolding_benchmark

TARGETS = {"B22_path_s": 0.6, "B22_newton_its": 40, "three_paths_s": 2.5, "unfolding_s": 3.0}
# where the time of a path goes: cProfile's functions by what they do
PROFILE_GROUPS = {
    "assembly": ("assemble_matrix", "assemble_vector", "apply_lifting", "assemble_scalar", "_assemble"),
    "factorisation": ("method 'setUp' of 'petsc4py.PETSc.KSP'",),
    "back-substitution": ("method 'solve' of 'petsc4py.PETSc.KSP'",),
}


def floor(form_R, w, bcs, repeats: int = 5) -> float:
    """Seconds for one assembly of the tangent and residual plus one LU (MUMPS) factorise-and-solve."""
    J = fem.form(ufl.derivative(form_R, w))
    R = fem.form(form_R)
    A = fem_petsc.create_matrix(J)
    b = fem_petsc.create_vector(R)
    x = b.duplicate()
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        A.zeroEntries()
        fem_petsc.assemble_matrix(A, J, bcs=bcs)
        A.assemble()
        with b.localForm() as loc:
            loc.set(0.0)
        fem_petsc.assemble_vector(b, R)
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        ksp = PETSc.KSP().create(w.function_space.mesh.comm)
        ksp.setOperators(A)
        ksp.setType("preonly")
        ksp.getPC().setType("lu")
        ksp.getPC().setFactorSolverType("mumps")
        ksp.solve(b, x)
        ksp.destroy()
        best = min(best, time.perf_counter() - t0)
    for obj in (A, b, x):
        obj.destroy()
    return best


def profile_path(bench: DomeBench) -> dict:
    """Where one path's time goes: assembly, factorisation, back-substitution, the rest (Python,
    PETSc's own bookkeeping, the scene's outputs)."""
    prof = cProfile.Profile()
    prof.enable()
    run = bench.trace()
    prof.disable()
    stats = pstats.Stats(prof).stats
    total = sum(tt for (_, _, tt, _, _) in stats.values())
    groups = {g: 0.0 for g in PROFILE_GROUPS}
    for (filename, _, name), (_, _, tt, _, _) in stats.items():
        text = f"{filename}:{name}"
        for g, keys in PROFILE_GROUPS.items():
            if any(k in text for k in keys):
                groups[g] += tt
                break
    groups["python and the rest"] = total - sum(groups.values())
    return {"total_s": total, "seconds": groups, "shares": {g: v / total for g, v in groups.items()},
            "newton_its": run["newton_its"], "factorisations": run["factorisations"], "steps": run["steps"]}


def dome_benchmarks(comm: MPI.Comm, repeat: int, tmp: Path, log) -> tuple[list[dict], dict]:
    rows, profile = [], None
    for case, g in SPECIMENS.items():
        p = DomeParams(**g)
        bench = DomeBench(case, comm)
        bench.trace(max_steps=2)
        runs = [bench.trace() for _ in range(repeat)]
        path = min(runs, key=lambda r: r["path_wall_s"])
        run_dome(p, comm, tmp / f"warm_{case}", quiet=True, write_fields=False, checkpoint=False)
        whole = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            run_dome(p, comm, tmp / case, quiet=True, write_fields=False, checkpoint=False)
            whole.append(time.perf_counter() - t0)
        sc = bench.scene
        f = floor(ufl.derivative(sc.solid.stored_energy - sc.pressure * sc.volume_form, sc.solid.w, sc.solid.dw),
                  sc.solid.w, sc.bcs)
        per_it = path["path_wall_s"] / max(path["newton_its"], 1)
        rows.append({"case": case, "dofs": sc.num_dofs(), "path_s": path["path_wall_s"],
                     "path_s_runs": [r["path_wall_s"] for r in runs], "whole_run_s": min(whole), "whole_run_s_runs": whole,
                     "steps": path["steps"], "newton_its": path["newton_its"], "factorisations": path["factorisations"],
                     "rejected": path["rejected"], "p_cr_kPa": path["p_cr_kPa"],
                     "floor_assemble_plus_lu_s": f, "time_per_iteration_s": per_it,
                     "time_per_iteration_over_floor": per_it / f, "path_over_floor": path["path_wall_s"] / f})
        log(f"  {case}: path {path['path_wall_s']:.3f} s ({path['steps']} steps, {path['newton_its']} its, "
            f"{path['factorisations']} factorisations), whole run {min(whole):.2f} s, floor {1e3 * f:.1f} ms, "
            f"{per_it / f:.2f} floors per iteration")
        if case == "B22":
            profile = profile_path(bench)
        check_interrupt(comm)
    return rows, profile


def plan(argv=None):
    """The command line (validated, nothing run)."""
    parser = Parser("python -m workflows.benchmarks.bench", __doc__)
    parser.add_argument("--repeat", type=integer, default=3, help="runs of each benchmark, the fastest counts "
                                                                  "(an integer >= 1; default 3)")
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse(argv)
    if args.repeat < 1:
        raise ParameterError("repeat", args.repeat, "an integer >= 1")
    return args


def main(argv=None) -> None:
    args = plan(argv)
    comm = MPI.COMM_WORLD
    log = (lambda m: None) if args.quiet else (lambda m: say(comm, m))
    t_start = time.perf_counter()
    out = results_dir("benchmarks", comm=comm)
    env = {"machine": machine(comm), "versions": versions(), "python": platform.python_version(),
           "omp_num_threads": os.environ.get("OMP_NUM_THREADS", ""), "loadavg_start": os.getloadavg()}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        dome_rows, profile = dome_benchmarks(comm, args.repeat, tmp, log)
        shell = ShellParams()
        shell_bench = unfolding_benchmark(comm, tmp, floor, repeats=args.repeat)
    three = sum(r["path_s"] for r in dome_rows)
    b22 = next(r for r in dome_rows if r["case"] == "B22")
    snap = {"specimens": dome_rows, "three_paths_s": three, "three_whole_runs_s": sum(r["whole_run_s"] for r in dome_rows),
            "targets": TARGETS, "met": {"B22_path_s": b22["path_s"] <= TARGETS["B22_path_s"],
                                        "B22_newton_its": b22["newton_its"] <= TARGETS["B22_newton_its"],
                                        "three_paths_s": three <= TARGETS["three_paths_s"]}, **env}
    wall_u = shell_bench["default"]["wall_s"]
    unfold = {**shell_bench["default"], "previous_default": shell_bench["previous_default"],
              "ratio_default_over_previous": shell_bench["ratio_default_over_previous"],
              "ratios_per_repeat": shell_bench["ratios_per_repeat"], "target_s": TARGETS["unfolding_s"],
              "met": wall_u <= TARGETS["unfolding_s"], **env}
    env["loadavg_end"] = os.getloadavg()
    write_json(out / "snap_through.json", snap, comm)
    write_json(out / "unfolding.json", unfold, comm)
    write_json(out / "profile_B22.json", {**profile, **env}, comm)
    write_meta(out, {"specimens": SPECIMENS, "shell": shell.as_dict(), "repeat": args.repeat},
               time.perf_counter() - t_start, comm)
    say(comm, f"benchmarks: three dome paths {three:.2f} s (B22 {b22['path_s']:.3f} s, {b22['newton_its']} its), "
              f"unfolding {wall_u:.2f} s → {out}")


if __name__ == "__main__":
    run_cli(main)
