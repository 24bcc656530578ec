"""Speed benchmarks (warm: every form compiled by a first, untimed run), with the bare floor of
one assembly plus one LU solve of the same system timed in the same process.

    python -m workflows.bench            # → results/benchmarks/{snap_through,unfolding}.json, bench.png

Targets (issue notes): the B = 22 dome from zero to past inversion ≤ 4 s on one core, all three
specimens ≤ 15 s; the default unfolding run (forward + 8 modes + collapse past t*_radial) ≤ 3 s,
timed alternately with the previous default (workflows.unfolding_studies.benchmark).
"""

from __future__ import annotations

import os
import platform
import tempfile
import time
from pathlib import Path

import ufl
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from mpi4py import MPI
from petsc4py import PETSc

from workflows.cli import run_cli, say
from workflows.dome_scene import SPECIMENS, DomeParams, DomeScene
from workflows.output import results_dir, write_json
from workflows.provenance import machine, versions, write_meta
from workflows.shell_scene import ShellParams
from workflows.snap_through import run as run_dome
from workflows.unfolding_studies import benchmark as unfolding_benchmark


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


def main(argv=None) -> None:
    comm = MPI.COMM_WORLD
    t_start = time.perf_counter()
    out = results_dir("benchmarks", comm=comm)
    env = {"machine": machine(comm), "versions": versions(), "python": platform.python_version(),
           "omp_num_threads": os.environ.get("OMP_NUM_THREADS", "")}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        dome_rows = []
        for case, g in SPECIMENS.items():
            p = DomeParams(**g)
            run_dome(p, comm, tmp / f"warm_{case}", quiet=True, write_fields=False, checkpoint=False)   # warm-up
            t0 = time.perf_counter()
            s = run_dome(p, comm, tmp / case, quiet=True, write_fields=False, checkpoint=False)
            wall = time.perf_counter() - t0
            t0 = time.perf_counter()
            run_dome(p, comm, tmp / f"ck_{case}", quiet=True, write_fields=True, checkpoint=True)
            wall_io = time.perf_counter() - t0
            scene = DomeScene(p, comm)
            R = ufl.derivative(scene.solid.stored_energy - scene.pressure * scene.volume_form, scene.solid.w,
                               scene.solid.dw)
            f = floor(R, scene.solid.w, scene.bcs)
            dome_rows.append({"case": case, "wall_s": wall, "wall_with_checkpoints_and_fields_s": wall_io,
                              "steps": s["steps"], "dofs": s["dofs"], "p_cr_kPa": s["p_cr_kPa"],
                              "floor_assemble_plus_lu_s": f, "ratio_to_floor": wall / f,
                              "floor_per_step": wall / f / max(s["steps"], 1)})
            say(comm, f"  {case}: {wall:.2f} s ({s['steps']} steps, {s['dofs']} dofs), floor {1e3 * f:.1f} ms")
        shell = ShellParams()
        shell_bench = unfolding_benchmark(comm, tmp, floor)
    snap = {"specimens": dome_rows, "all_three_s": sum(r["wall_s"] for r in dome_rows),
            "targets": {"B22_s": 4.0, "all_three_s": 15.0}, **env}
    wall_u = shell_bench["default"]["wall_s"]
    unfold = {**shell_bench["default"], "previous_default": shell_bench["previous_default"],
              "ratio_default_over_previous": shell_bench["ratio_default_over_previous"],
              "ratios_per_repeat": shell_bench["ratios_per_repeat"], "target_s": 3.0, **env}
    write_json(out / "snap_through.json", snap, comm)
    write_json(out / "unfolding.json", unfold, comm)
    write_meta(out, {"specimens": SPECIMENS, "shell": shell.as_dict()}, time.perf_counter() - t_start, comm)
    say(comm, f"benchmarks: domes {snap['all_three_s']:.2f} s (B22 {dome_rows[1]['wall_s']:.2f} s), unfolding "
              f"{wall_u:.2f} s → {out}")


if __name__ == "__main__":
    run_cli(main)
