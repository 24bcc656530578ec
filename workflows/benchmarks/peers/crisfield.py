"""dolfiny's Crisfield arc length (`dolfiny.continuation.Crisfield` around its SNESBlockProblem,
MUMPS Cholesky, our Newton tolerance) on one of our domes, at a fixed step.

Crisfield has a fixed arc length ds and no step control or rollback: it is run at several steps
h (in the scaled units of our path: the first step moves the load as ours at step h) and reports
how it fails where it fails. Its arc length is measured over the displacement dofs only
(`inner="displacement"`, through its `inner` hook), with ψ from the unloaded tangent so that load
and displacement weigh alike at the start; `inner="all"` is dolfiny's default plain dot over all
dofs (mm and the mixed pressure in Pa) with ψ = 1. Its critical points come from the samples
(workflows.benchmarks.peers.sampled).
"""

from __future__ import annotations

import math
import time

import numpy as np
from mpi4py import MPI

from scenes.dome import DomeParams
from solvers.snes import set_options, unique_prefix
from workflows.benchmarks.peers.dome import DomePeerProblem
from workflows.benchmarks.peers.sampled import critical_points_sampled

NOTES = [
    "dolfiny 0.9.0 imports numba at module level (dolfiny.localsolver), although these runs use no LocalSolver.",
    "Crisfield.initialise(psi=...) in 0.9.0 assigns λ to psi; psi is set on the object after initialise.",
    "Crisfield has a fixed ds and no step control or rollback: a step whose Newton solve fails ends the run.",
    "inner='displacement': Crisfield's arc length over the displacement dofs only, psi from the unloaded "
    "tangent; inner='all': dolfiny's default plain dot over all dofs (mm and the mixed pressure in Pa), psi = 1.",
    "dolfiny's critical points: the parabola through the three samples around each extremum.",
]


def crisfield_dome(dolfiny, params: DomeParams, h: float, inner_kind: str, newton_tolerance: float,
                   comm: MPI.Comm, max_steps: int = 2000) -> tuple[dict, list[dict]]:
    """Trace one dome with Crisfield at a fixed step h; (record, path rows). Only the stepping
    loop is timed (`path_wall_s`), as for ours."""
    prob = DomePeerProblem(params, comm)
    sc, lam = prob.scene, prob.load
    mask = np.zeros(sc.solid.w.x.petsc_vec.getLocalSize())
    mask[prob.displacement_dofs] = 1.0
    if inner_kind == "all":
        mask[:] = 1.0

    def inner(a, b):
        return comm.allreduce(float(np.dot(a.array_r * mask, b.array_r)), op=MPI.SUM)

    if inner_kind == "displacement":
        psi = prob.norm_dw_dp / prob.norm_dV        # load and displacement weigh alike at the start
        ds = h * prob.lam_ref * prob.norm_dw_dp * math.sqrt(2.0 / 3.0)
    else:
        psi = 1.0                                   # dolfiny's default
        ds = h * prob.lam_ref * math.sqrt((prob.norm_dw_dp**2 + prob.norm_dV**2) / 2.0)
    f_ref = prob.lam_ref * prob.norm_dV
    prefix = unique_prefix("peer_crisfield_")
    set_options(prefix, {"snes_type": "newtonls", "snes_linesearch_type": "basic",
                         "snes_atol": newton_tolerance * f_ref, "snes_rtol": 0.0, "snes_stol": 0.0,
                         "snes_max_it": 12, "ksp_type": "preonly", "pc_type": "cholesky",
                         "pc_factor_mat_solver_type": "mumps", "mat_mumps_icntl_13": 1})
    problem = dolfiny.snesblockproblem.SNESBlockProblem([prob.residual], [sc.solid.w], sc.bcs, prefix=prefix)
    problem.verbose = dict(snes=False, ksp=False)
    cont = dolfiny.continuation.Crisfield(problem, lam, inner=inner)
    cont.initialise(ds=ds, λ=0.0)
    cont.psi = psi                # (initialise(psi=…) in 0.9.0 assigns λ to psi)
    rows = [prob.origin()]
    ended, failure = "max_steps", None
    t0 = time.perf_counter()
    for step in range(1, max_steps + 1):
        try:
            cont.solve_step()
        except RuntimeError as exc:
            its = problem.snes.getIterationNumber()
            failure = {"step": step, "error": str(exc).splitlines()[0][:200], "load_kPa": float(lam.value) * 1e-3,
                       "snes_reason": int(problem.snes.getConvergedReason()), "newton_its": its}
            ended = "failed"
            break
        rows.append(prob.row(step, problem.snes.getIterationNumber()))
        if prob.deep_enough(rows[-1]):
            ended = "pole_below_base"
            break
        if rows[-1]["p_kPa"] < 0.0:
            ended = "reversed"      # the root selection turned the path back through zero load
            break
    wall = time.perf_counter() - t0
    for obj in (problem.snes, problem.J, problem.F, problem.x):
        obj.destroy()
    crit = critical_points_sampled([r["p_kPa"] for r in rows], [r["dV_ml"] for r in rows])
    its = [r["newton_its"] for r in rows[1:]]
    record = {"solver": "dolfiny Crisfield", "config": f"h = {h:g}" + ("" if inner_kind == "displacement" else
                                                                        " (plain dot over all dofs)"),
              "h": h, "inner": inner_kind, "ds": ds, "psi": psi, "path_wall_s": wall, "steps": len(rows) - 1,
              "newton_its": int(sum(its)), "factorisations": int(sum(its)), "ended": ended, "failure": failure,
              "final_pole_depth": rows[-1]["pole_depth"], **crit}
    return record, rows
