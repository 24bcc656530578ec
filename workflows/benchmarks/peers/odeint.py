"""dolfiny's ODEInt2 (generalized-α from ρ∞, balance imposed at t_{n+1} with an auxiliary
acceleration, Arnold–Brüls) on our unfolding shell, beside our TimeStepper (balance at the
α-levels, Chung–Hulbert; the same α_m, α_f, γ, β from ρ∞), both released from the same forward
state with a_0 = −M⁻¹R(u_0). dolfiny runs with its full Newton and, as a second variant, with
PETSc's persistent lagged Jacobian (our frozen tangent); its form gets
ufl.algorithms.expand_derivatives before discretise_in_time (ufl.replace refuses unapplied
derivatives)."""

from __future__ import annotations

import time

import numpy as np
import ufl
import ufl.algorithms
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from mpi4py import MPI
from petsc4py import PETSc

from forms.functionals import ScalarFunctional
from scenes.shell import ShellParams, ShellScene
from scenes.shell import RimSignals
from solvers.generalized_alpha import FORCE_RTOL, STEPPER_NEWTON
from solvers.snes import DEFAULT_OPTIONS, set_options, unique_prefix
from workflows.run.output import read_csv
from workflows.unfolding import FORWARD_NEWTON, CollapseSettings, collapse_newton, measures, run as run_shell

PEER_DT = 0.02            # the common fixed step of the comparison (ODEInt2 has no adaptive step)

NOTES = [
    "ODEInt2 imposes the balance at t_{n+1} with an auxiliary acceleration (Arnold-Brüls); our TimeStepper at "
    "the α-levels (Chung-Hulbert); same α_m, α_f, γ, β from ρ∞. Started from the released forward state with "
    "a_0 = -M⁻¹R(u_0) for both.",
    "dolfiny's ODEInt2 form: ufl.algorithms.expand_derivatives is applied before discretise_in_time (ufl.replace "
    "refuses unapplied derivatives).",
]


def _options(prefix_name: str, options: dict) -> str:
    prefix = unique_prefix(prefix_name)
    set_options(prefix, options)
    return prefix


def _quiet(problem) -> None:
    problem.verbose = dict(snes=False, ksp=False)


def _destroy(problem) -> None:
    for obj in (problem.snes, problem.J, problem.F, problem.x):
        obj.destroy()


def _unfolding_row(t: float, its: int, kinetic, strain, signals: RimSignals) -> dict:
    """One row of dolfiny's collapse, with the same signals and rates as ours (so that the
    crossings are located the same way: Hermite in time with dolfiny's own velocity)."""
    k, e = kinetic(), strain()
    return {"t": t, **signals(), "kinetic": k, "strain": e, "total": k + e, "newton_its": its}


def dolfiny_unfolding(dolfiny, params: ShellParams, settings: CollapseSettings, steps: int, lagged: bool,
                      comm: MPI.Comm) -> tuple[dict, list[dict]]:
    """Forward picture and collapse with dolfiny (SNESBlockProblem, ODEInt2) for `steps` steps."""
    t0 = time.perf_counter()
    scene = ShellScene(params, comm)
    s = scene.solid
    newton = {**DEFAULT_OPTIONS, **FORWARD_NEWTON}      # the same Newton as our forward solve
    scene.rim_load.value = 1.0
    fwd = dolfiny.snesblockproblem.SNESBlockProblem([scene.residual], [s.w], scene.bcs,
                                                    prefix=_options("peer_fwd_", newton))
    _quiet(fwd)
    fwd.solve()
    fwd.status(error_on_failure=True)
    forward_row = {"rim_u_theta": scene.rim_meridional(), "rim_u_R_mean": scene.rim_radial_mean(), **scene.probes(),
                   "newton_its": fwd.snes.getIterationNumber()}
    _destroy(fwd)
    scene.rim_load.value = 0.0
    V = s.space
    # the same Newton as our fixed step: full steps, its LU (workflows.unfolding.collapse_newton), rtol, stol,
    # atol = FORCE_RTOL × ‖R(u_0)‖
    r0 = fem_petsc.assemble_vector(fem.form(scene.residual))
    r0.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    fem_petsc.set_bc(r0, scene.bcs, alpha=0.0)
    peer_newton = {**DEFAULT_OPTIONS, **STEPPER_NEWTON, **collapse_newton(comm, fixed_step=True),
                   "snes_atol": FORCE_RTOL * r0.norm()}
    r0.destroy()
    v, a = fem.Function(V, name="velocity"), fem.Function(V, name="acceleration")
    # released from rest: a_0 = −M⁻¹ R(u_0), needed for second order (dolfiny's demos start at rest, a_0 = 0)
    M = fem_petsc.assemble_matrix(fem.form(scene.inertia(ufl.TrialFunction(V), s.dw)), bcs=scene.bcs)
    M.assemble()
    b = fem_petsc.assemble_vector(fem.form(scene.residual))
    b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    fem_petsc.set_bc(b, scene.bcs, alpha=0.0)
    b.scale(-1.0)
    ksp = PETSc.KSP().create(comm)
    ksp.setOperators(M)
    ksp.setType("preonly")
    ksp.getPC().setType("lu")
    ksp.getPC().setFactorSolverType("mumps")
    ksp.solve(b, a.x.petsc_vec)
    a.x.scatter_forward()
    for obj in (M, b, ksp):
        obj.destroy()
    t = fem.Constant(s.mesh, PETSc.ScalarType(0.0))
    dt = fem.Constant(s.mesh, PETSc.ScalarType(settings.dt))
    ode = dolfiny.odeint.ODEInt2(t=t, dt=dt, x=s.w, xt=v, xtt=a, rho=settings.rho_inf)
    # dolfiny substitutes the rates by ufl.replace, which needs the derivatives applied first
    form = ufl.algorithms.expand_derivatives(scene.inertia(a, s.dw) + scene.residual)
    form = ode.discretise_in_time(form)
    collapse_opts = dict(peer_newton)
    if lagged:
        collapse_opts.update({"snes_lag_jacobian": -2, "snes_lag_jacobian_persists": True})
    problem = dolfiny.snesblockproblem.SNESBlockProblem([form], [s.w], scene.bcs,
                                                        prefix=_options("peer_collapse_", collapse_opts))
    _quiet(problem)
    kinetic = ScalarFunctional(scene.kinetic(v), comm)
    strain = ScalarFunctional(s.stored_energy, comm)
    signals = RimSignals(scene, v)
    rows = [_unfolding_row(0.0, 0, kinetic, strain, signals)]
    failure = None
    t_solve = t_update = 0.0
    for n in range(steps):
        ode.stage()
        t1 = time.perf_counter()
        problem.solve()
        t2 = time.perf_counter()
        if problem.status() < 0:
            failure = {"step": n + 1, "t": float(t.value), "snes_reason": int(problem.snes.getConvergedReason())}
            break
        ode.update()
        t_solve, t_update = t_solve + t2 - t1, t_update + time.perf_counter() - t2
        rows.append(_unfolding_row(float(t.value), problem.snes.getIterationNumber(), kinetic, strain, signals))
    wall = time.perf_counter() - t0
    _destroy(problem)
    signals.destroy()
    m = measures(rows, forward_row, [])
    record = {"solver": "dolfiny", "integrator": "ODEInt2", "jacobian": "lagged (persistent)" if lagged else "full Newton",
              "wall_s": wall, "snes_solves_s": t_solve, "odeint_update_s": t_update, "steps": len(rows) - 1,
              "t_simulated": rows[-1]["t"], "failure": failure,
              "newton_its_mean": float(np.mean([r["newton_its"] for r in rows[1:]])) if len(rows) > 1 else 0.0,
              **{k: m[k] for k in ("t_star_polar", "t_star_radial", "t_star_polar_elastic", "relaxation_half_time",
                                   "energy_drift")}, "forward": forward_row}
    return record, rows


def ours_unfolding(params: ShellParams, settings: CollapseSettings, comm: MPI.Comm, out) -> tuple[dict, list[dict]]:
    """Our run of the same collapse (no fields, checkpoints or natural modes), its files in `out`."""
    t0 = time.perf_counter()
    summary = run_shell(params, settings, comm, out, quiet=True, modes=0, checkpoint_every=10**9)
    wall = time.perf_counter() - t0
    rows = read_csv(out / "timeseries.csv") if comm.rank == 0 else []
    rows = comm.bcast(rows, root=0)
    record = {"solver": "ours", "integrator": "TimeStepper (generalized-α, balance at the α-levels)",
              "jacobian": "frozen tangent" if settings.reuse_tangent else "full Newton", "wall_s": wall,
              **{k: summary[k] for k in ("steps", "t_simulated", "newton_its_mean", "t_star_polar", "t_star_radial",
                                         "t_star_polar_elastic", "relaxation_half_time", "energy_drift", "forward",
                                         "dofs")}}
    return record, rows


def agreement(ours: list[dict], theirs: list[dict]) -> dict:
    n = min(len(ours), len(theirs))
    out = {"steps_compared": n - 1}
    for key in ("rim_u_theta", "rim_u_R_inner", "pole_u_z"):
        a = np.array([r[key] for r in ours[:n]])
        b = np.array([r[key] for r in theirs[:n]])
        out[f"max_diff_{key}_rel"] = float(np.max(np.abs(a - b)) / np.max(np.abs(a)))
    return out
