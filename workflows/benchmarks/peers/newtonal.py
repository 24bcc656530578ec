"""PETSc's own arc length, SNESNEWTONAL (PETSc ≥ 3.21), on one of our domes, at a fixed step.

petsc4py 3.22 has the solver type ('newtonal') but no binding of the two calls it needs,
SNESNewtonALSetFunction (the tangent load Q = −∂F/∂λ, state-dependent for our follower pressure)
and SNESNewtonALGetLoadParameter (λ inside the residual and Jacobian callbacks): both are called
here through ctypes on the same libpetsc petsc4py uses. The whole continuation runs inside one
SNESSolve; a monitor records every converged increment and ends the solve at our stop depth.

Its arc length is the plain 2-norm of the unknown with psisq λ², and PETSc 3.22 has no diagonal
scaling for it (SNESNewtonALSetDiagonalScaling came later). Over our mixed unknown the pressure
dofs in Pa would swamp the displacements in mm, so the peer solves for Y with w = D Y, D = 1 on
displacement dofs and μ on pressure dofs: F̃(Y) = D F(D Y), J̃ = D J D, Q̃ = D Q — the same
equations, measured as ours are. λ = p/λ_ref, psisq = |dY/dλ|₀² (load and unknown weigh alike at
the start) and step size h |dY/dλ|₀ √(2/3), so that the first step moves the load by h/√3, as ours
at step h.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import math
import time

from dolfinx.fem import petsc as fem_petsc
from mpi4py import MPI
from petsc4py import PETSc

from scenes.dome import DomeParams
from solvers.snes import assemble_load_vector, assemble_residual, assemble_tangent, set_options, unique_prefix
from workflows.benchmarks.peers.dome import DomePeerProblem
from workflows.benchmarks.peers.sampled import critical_points_sampled

NOTES = [
    "petsc4py 3.22 lacks SNESNewtonALSetFunction and SNESNewtonALGetLoadParameter: called through ctypes.",
    "SNESNEWTONAL's arc length is the plain 2-norm over all unknowns; the mixed pressure dofs are rescaled by μ "
    "(w = D Y) so that it measures the displacement in mm, not the pressure in Pa; 3.22 has no scaling hook.",
    "SNESNEWTONAL has a fixed step and no rollback; its critical points: the parabola through three samples.",
]

# petsc4py 3.22 has no DIVERGED_USER: any negative reason ends SNESNEWTONAL's loop
_STOP = getattr(PETSc.SNES.ConvergedReason, "DIVERGED_USER", PETSc.SNES.ConvergedReason.DIVERGED_FUNCTION_COUNT)
_FN = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p)


def _libpetsc():
    """The libpetsc that petsc4py loaded (its soname from the version)."""
    major, minor, _ = PETSc.Sys.getVersion()
    for name in (f"libpetsc_real.so.{major}.{minor}", ctypes.util.find_library("petsc_real") or "",
                 f"libpetsc.so.{major}.{minor}"):
        if not name:
            continue
        try:
            lib = ctypes.CDLL(name)
            lib.SNESNewtonALSetFunction
        except (OSError, AttributeError):
            continue
        lib.SNESNewtonALSetFunction.argtypes = [ctypes.c_void_p, _FN, ctypes.c_void_p]
        lib.SNESNewtonALGetLoadParameter.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_double)]
        lib.VecCopy.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
        return lib
    raise RuntimeError("no libpetsc with SNESNewtonALSetFunction found (PETSc >= 3.21 needed)")


def newtonal_dome(params: DomeParams, h: float, newton_tolerance: float, comm: MPI.Comm,
                  correction: str = "exact", max_steps: int = 2000) -> tuple[dict, list[dict]]:
    """Trace one dome with SNESNEWTONAL at a fixed step h; (record, path rows)."""
    lib = _libpetsc()
    prob = DomePeerProblem(params, comm)
    sc, s, load, lam_ref = prob.scene, prob.scene.solid, prob.load, prob.lam_ref
    A = fem_petsc.create_matrix(prob.K)
    F_work, q = fem_petsc.create_vector(prob.R), fem_petsc.create_vector(prob.R)
    D = F_work.duplicate()
    D.set(params.mu)
    D.getArray()[prob.displacement_dofs] = 1.0
    Y = s.w.x.petsc_vec.duplicate()
    Y.set(0.0)

    def parameter(snes) -> float:
        v = ctypes.c_double()
        lib.SNESNewtonALGetLoadParameter(snes.handle, ctypes.byref(v))
        return v.value

    def set_state(snes, Yv) -> None:
        load.value = parameter(snes) * lam_ref
        w = s.w.x.petsc_vec
        Yv.copy(w)
        w.pointwiseMult(w, D)
        s.w.x.scatter_forward()

    def residual(snes, Yv, F):
        set_state(snes, Yv)
        assemble_residual(F, prob.R, prob.K, sc.bcs, s.w.x.petsc_vec)
        F.pointwiseMult(F, D)

    def jacobian(snes, Yv, J, P):
        set_state(snes, Yv)
        assemble_tangent(J, prob.K, sc.bcs)
        J.diagonalScale(D, D)

    @_FN
    def tangent_load(snes_ptr, U_ptr, Q_ptr, ctx):
        # Q = −∂F/∂λ = λ_ref D ∂V/∂w at the state set by the last residual call (the same U)
        assemble_load_vector(prob.volume_gradient, sc.bcs, q)
        q.scale(lam_ref)
        q.pointwiseMult(q, D)
        return lib.VecCopy(q.handle, Q_ptr)

    # |dY/dλ|₀ with λ = p/λ_ref: the displacement part dominates (pressure dofs are /μ)
    dY = prob.norm_dw_dp * lam_ref
    f_ref = lam_ref * prob.norm_dV
    prefix = unique_prefix("peer_newtonal_")
    set_options(prefix, {"snes_type": "newtonal", "snes_newtonal_step_size": h * dY * math.sqrt(2.0 / 3.0),
                         "snes_newtonal_psisq": dY**2, "snes_newtonal_lambda_max": 1e6,
                         "snes_newtonal_max_continuation_steps": max_steps,
                         "snes_newtonal_correction_type": correction,
                         "snes_atol": newton_tolerance * f_ref, "snes_rtol": 0.0, "snes_stol": 0.0,
                         "snes_max_it": 12, "ksp_type": "preonly", "pc_type": "cholesky",
                         "pc_factor_mat_solver_type": "mumps"})
    snes = PETSc.SNES().create(comm)
    snes.setOptionsPrefix(prefix)
    snes.setFunction(residual, F_work)
    snes.setJacobian(jacobian, A, A)
    snes.setFromOptions()
    lib.SNESNewtonALSetFunction(snes.handle, tangent_load, None)
    rows = [prob.origin()]
    state = {"its": 0, "ended": "max_steps"}

    def monitor(snes_, it, fnorm):
        if snes_.getConvergedReason() <= 0 or it == state["its"]:
            return
        set_state(snes_, snes_.getSolution())
        rows.append(prob.row(len(rows), it - state["its"]))
        state["its"] = it
        if prob.deep_enough(rows[-1]):
            state["ended"] = "pole_below_base"
            snes_.setConvergedReason(_STOP)   # a negative reason ends the continuation

    snes.setMonitor(monitor)
    failure = None
    t0 = time.perf_counter()
    try:
        snes.solve(None, Y)
    except PETSc.Error as exc:
        failure = {"step": len(rows), "error": f"PETSc error {exc.ierr}"}
    wall = time.perf_counter() - t0
    reason = snes.getConvergedReason()
    if state["ended"] != "pole_below_base" and failure is None and reason < 0:
        failure = {"step": len(rows), "snes_reason": int(reason)}
    ended = state["ended"] if failure is None else "failed"
    total_its = snes.getIterationNumber()
    for obj in (snes, A, F_work, q, D, Y):
        obj.destroy()
    crit = critical_points_sampled([r["p_kPa"] for r in rows], [r["dV_ml"] for r in rows])
    record = {"solver": "PETSc SNESNEWTONAL", "config": f"h = {h:g}" + ("" if correction == "exact" else f" ({correction})"),
              "h": h, "correction": correction, "path_wall_s": wall, "steps": len(rows) - 1,
              "newton_its": int(total_its), "factorisations": int(total_its), "ended": ended, "failure": failure,
              "final_pole_depth": rows[-1]["pole_depth"], **crit}
    return record, rows
