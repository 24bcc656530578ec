"""Peer comparison with dolfiny 0.9.0 (PyPI; its release for dolfinx 0.9): the same scenes, meshes,
spaces and forms, solved by dolfiny's own algorithms and by ours, in one process on one machine.

    python -m workflows.peer_dolfiny [--install-only] [--wheels DIR] [--specimens B22,B26]
                                     [--h 0.2,0.4,0.8,1.6] [--no-unfolding] [--quiet]

dolfiny is not vendored. `ensure_dolfiny()` pip-installs the pins below with --no-deps into
~/.cache/softshell/peer/dolfiny-0.9.0 (SOFTSHELL_PEER_CACHE overrides the parent; container/run does
not pass it through, so `container/run env SOFTSHELL_PEER_CACHE=… python3 -m …`), once, and only
this module puts that directory on sys.path. Its other dependencies (dolfinx, ufl, basix, numpy,
petsc4py, mpi4py, cffi) come from the container, except numba, which dolfiny.localsolver imports
at module level and Debian 13's package list lacks here: numba and llvmlite are installed with it
unless the container already has numba. `--wheels DIR` installs offline from wheels fetched
elsewhere (`pip download --no-deps -d DIR ...`), for a container whose pip cannot reach PyPI.

(a) Dome (B22; B26 through its snap-back): DomeScene's mesh, unknown (mixed u–p), stored energy,
    cavity volume and supports; residual ∂(Π_int − p·V)/∂w with the load parameter λ = the
    scene's pressure Constant, traced by `dolfiny.continuation.Crisfield` around dolfiny's
    SNESBlockProblem (MUMPS Cholesky, the same Newton tolerance as ours, 1e-9 f_ref). Crisfield has
    a fixed arc length ds and no step control: it is run at several fixed steps h (in the scaled
    units of our path, ds = h |dw/dλ|₀ λ_ref) and reports how it fails where it fails. Its arc
    length is measured with an inner product over the displacement dofs only, with ψ from the
    initial tangent (a 45° start, as ours), through Crisfield's `inner` hook: the state mixes mm and
    Pa, and over all dofs the mixed pressure would dominate |Δx|; the plain-dot ψ = 1 default is
    run too. P_cr and the volume maximum are located by a parabola through the three samples
    around the extremum (the samples are equally spaced in arc length).
(b) Unfolding (default shell, a fixed Δt = 0.02 for both: dolfiny has no adaptive step; ρ∞ = 0.8):
    the forward picture by SNESBlockProblem, then
    `dolfiny.odeint.ODEInt2` (generalized-α from ρ∞, balance imposed at t_{n+1} with an auxiliary
    acceleration) for as many steps as our run takes, with dolfiny's full Newton and, as a second
    variant, with PETSc's persistent lagged Jacobian (our frozen tangent); our TimeStepper runs
    with its default frozen tangent and with full Newton.
(c) Our solvers on the same problems in the same process: workflows.snap_through.run and
    workflows.unfolding.run without fields, checkpoints or natural modes. A short untimed run of
    every solver first compiles (or loads) every form.

Writes results/benchmarks/peer_dolfiny.json and results/benchmarks/peer_dolfiny/{paths.csv,
unfolding.csv, meta.json}. Our runs' own result files go to results/benchmarks/peer_dolfiny/runs/ (not committed).
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import os
import shutil
import subprocess
import sys
import time
from importlib import metadata
from pathlib import Path

import numpy as np
import ufl
import ufl.algorithms
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from mpi4py import MPI
from petsc4py import PETSc

from parameters import ParameterError
from solvers.functionals import ScalarFunctional
from solvers.snes import DEFAULT_OPTIONS, set_options, unique_prefix
from workflows.cli import run_cli, say
from workflows.dome_scene import SPECIMENS, DomeParams, DomeScene, check_specimen
from workflows.output import RESULTS, read_csv, results_dir, write_csv, write_json
from workflows.provenance import machine, versions, write_meta
from workflows.shell_scene import ShellParams, ShellScene
from workflows.snap_through import run as run_dome
from solvers.generalized_alpha import FORCE_RTOL, STEPPER_NEWTON
from workflows.unfolding import (FORWARD_NEWTON, NEWTON, NEWTON_FIXED_STEP, CollapseSettings, RimSignals, measures,
                                 run as run_shell)

DOLFINY_PIN = "dolfiny==0.9.0"
NUMBA_PINS = ("numba==0.61.2", "llvmlite==0.44.0")   # the last numba for NumPy 2.2 (Debian 13) on Python 3.13
RUNS = RESULTS / "benchmarks" / "peer_dolfiny" / "runs"     # our runs' own files (not committed)
KPA, ML = 1e-3, 1e-3
HEADLINE_H = 0.4          # = our step_max: the step ours takes over most of the path
PEER_DT = 0.02            # the unfolding's common fixed step (dolfiny's ODEInt2 has no adaptive step)
DOME_NEWTON_TOL = 1e-9    # ours: ContinuationSettings.tolerance, on the residual relative to f_ref


NOTES = [
    "dolfiny 0.9.0 imports numba at module level (dolfiny.localsolver), although these runs use no LocalSolver.",
    "Crisfield.initialise(psi=...) in 0.9.0 assigns λ to psi; psi is set on the object after initialise.",
    "Crisfield has a fixed ds and no step control or rollback: a step whose Newton solve fails ends the run.",
    "inner='displacement': Crisfield's arc length over the displacement dofs only, psi from the unloaded "
    "tangent; inner='all': dolfiny's default plain dot over all dofs (mm and the mixed pressure in Pa), psi = 1.",
    "dolfiny's P_cr and volume maximum: parabola through the three samples around the extremum; ours: Hermite "
    "interpolation with the path tangents (solvers.arclength.locate_extrema).",
    "ODEInt2 imposes the balance at t_{n+1} with an auxiliary acceleration (Arnold-Brüls); our TimeStepper at "
    "the α-levels (Chung-Hulbert); same α_m, α_f, γ, β from ρ∞. Started from the released forward state with "
    "a_0 = -M⁻¹R(u_0) for both.",
    "dolfiny's ODEInt2 form: ufl.algorithms.expand_derivatives is applied before discretise_in_time (ufl.replace "
    "refuses unapplied derivatives).",
]


# --- installing dolfiny outside the repository ----------------------------------------------
def cache_dir() -> Path:
    parent = os.environ.get("SOFTSHELL_PEER_CACHE") or Path.home() / ".cache" / "softshell" / "peer"
    return Path(parent) / "dolfiny-0.9.0"


def ensure_dolfiny(wheels: str | None = None, comm: MPI.Comm = MPI.COMM_WORLD) -> Path:
    """pip install --no-deps --target <cache> dolfiny (+ numba if missing), once; returns the directory."""
    target = cache_dir()
    stamp = target / ".softshell-installed"
    if comm.rank == 0 and not (stamp.exists() and (target / "dolfiny" / "__init__.py").exists()):
        pins = [DOLFINY_PIN] + ([] if importlib.util.find_spec("numba") else list(NUMBA_PINS))
        staging = target.with_name(f"{target.name}.staging-{os.getpid()}")
        shutil.rmtree(staging, ignore_errors=True)
        cmd = [sys.executable, "-m", "pip", "install", "--no-deps", "--disable-pip-version-check",
               "--root-user-action=ignore", "--target", str(staging), *pins]
        cmd += ["--no-index", "--find-links", str(Path(wheels).resolve())] if wheels else ["--retries", "1",
                                                                                            "--timeout", "30"]
        print("installing " + " ".join(pins) + f" into {target}", flush=True)
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            shutil.rmtree(staging, ignore_errors=True)
            tail = "\n".join((proc.stderr or proc.stdout).strip().splitlines()[-4:])
            raise SystemExit(f"error: could not install dolfiny (exit {proc.returncode}):\n  {' '.join(cmd)}\n{tail}\n"
                             f"If this container cannot reach PyPI: `pip download --no-deps --only-binary=:all: "
                             f"--python-version 3.13 --platform manylinux2014_x86_64 -d DIR {' '.join(pins)}` "
                             f"where it can, then --wheels DIR.")
        shutil.rmtree(target, ignore_errors=True)
        target.parent.mkdir(parents=True, exist_ok=True)
        os.replace(staging, target)
        stamp.write_text("\n".join(pins) + "\n")
    comm.barrier()
    return target


def import_dolfiny(target: Path):
    """Import dolfiny from the cache directory, its console output captured (kept for diagnoses)."""
    if str(target) not in sys.path:
        sys.path.insert(0, str(target))
    import dolfiny
    import dolfiny.continuation
    import dolfiny.odeint
    import dolfiny.snesblockproblem

    log: list[str] = []

    def capture(message, *args, **kwargs):
        log.append(str(message))
        del log[:-12]

    dolfiny.continuation.pprint = capture       # Crisfield prints one line per Newton iteration
    dolfiny.snesblockproblem.pprint = capture   # status() prints the failure reason
    dolfiny.peer_log = log
    return dolfiny


def _options(prefix_name: str, options: dict) -> str:
    prefix = unique_prefix(prefix_name)
    set_options(prefix, options)
    return prefix


def _quiet(problem) -> None:
    problem.verbose = dict(snes=False, ksp=False)


def _destroy(problem) -> None:
    for obj in (problem.snes, problem.J, problem.F, problem.x):
        obj.destroy()


# --- (a) the dome: dolfiny's Crisfield -------------------------------------------------------
def _extremum(y: list[float], i: int, others: list[list[float]] = ()) -> tuple[float, list[float]]:
    """Vertex of the parabola through samples i−1, i, i+1 (equally spaced), and the others there."""
    b, c = (y[i + 1] - y[i - 1]) / 2, (y[i + 1] - 2 * y[i] + y[i - 1]) / 2
    tau = -b / (2 * c) if c else 0.0
    tau = min(1.0, max(-1.0, tau))
    at = lambda z: z[i] + (z[i + 1] - z[i - 1]) / 2 * tau + (z[i + 1] - 2 * z[i] + z[i - 1]) / 2 * tau**2  # noqa: E731
    return at(y), [at(z) for z in others]


def _first_local(y: list[float], kind: str, start: int = 1) -> int | None:
    for i in range(max(start, 1), len(y) - 1):
        if (kind == "max" and y[i] >= y[i - 1] and y[i] > y[i + 1]) or \
           (kind == "min" and y[i] <= y[i - 1] and y[i] < y[i + 1]):
            return i
    return None


def critical_points_sampled(p: list[float], dv: list[float]) -> dict:
    """P_cr (first pressure maximum), the first volume maximum after it (snap-back), the first
    pressure minimum after P_cr, from samples equally spaced along the path (origin included)."""
    out = {"p_cr_kPa": None, "dV_cr_ml": None, "p_cr_sampled_kPa": None, "passed_limit_point": False,
           "snap_back": False, "dV_volume_max_ml": None, "p_at_volume_max_kPa": None, "p_min_after_snap_kPa": None}
    i = _first_local(p, "max")
    if i is None:
        return out
    pc, (vc,) = _extremum(p, i, [dv])
    out.update(p_cr_kPa=pc, dV_cr_ml=vc, p_cr_sampled_kPa=max(p[: i + 2]), passed_limit_point=True)
    j = _first_local(dv, "max", i)
    if j is not None:
        vm, (pm,) = _extremum(dv, j, [p])
        out.update(snap_back=True, dV_volume_max_ml=vm, p_at_volume_max_kPa=pm)
    k = _first_local(p, "min", i + 1)
    if k is not None:
        out["p_min_after_snap_kPa"] = _extremum(p, k)[0]
    return out


def dolfiny_dome(dolfiny, specimen: str, h: float, inner_kind: str, comm: MPI.Comm, max_steps: int = 600) -> dict:
    """Trace one dome with dolfiny's Crisfield at a fixed step; returns the record and its path."""
    t0 = time.perf_counter()
    params = DomeParams(**check_specimen(specimen))
    scene = DomeScene(params, comm)
    s, lam = scene.solid, scene.pressure
    R = ufl.derivative(s.stored_energy - lam * scene.volume_form, s.w, s.dw)
    V = s.space
    n_own = V.dofmap.index_map.size_local * V.dofmap.index_map_bs
    mask = np.ones(n_own)
    if inner_kind == "displacement":
        _, umap = V.sub(0).collapse()
        umap = np.asarray(umap)
        mask[:] = 0.0
        mask[umap[umap < n_own]] = 1.0

    def inner(a, b):
        return comm.allreduce(float(np.dot(a.array_r * mask, b.array_r)), op=MPI.SUM)

    # the unloaded tangent: |dw/dλ|₀ = |K⁻¹ ∂V/∂w| and |∂F/∂λ| = |∂V/∂w| (bc rows zero), as ours starts
    K = fem_petsc.assemble_matrix(fem.form(ufl.derivative(R, s.w)), bcs=scene.bcs)
    K.assemble()
    dV = fem_petsc.assemble_vector(fem.form(ufl.derivative(scene.volume_form, s.w, s.dw)))
    dV.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    fem_petsc.set_bc(dV, scene.bcs, alpha=0.0)
    ksp = PETSc.KSP().create(comm)
    ksp.setOperators(K)
    ksp.setType("preonly")
    ksp.getPC().setType("lu")
    ksp.getPC().setFactorSolverType("mumps")
    dw = dV.duplicate()
    ksp.solve(dV, dw)
    lam_ref = scene.pressure_scale
    norm_dw, norm_dF = math.sqrt(inner(dw, dw)), math.sqrt(inner(dV, dV))
    f_ref = lam_ref * dV.norm()
    if inner_kind == "displacement":
        psi = norm_dw / norm_dF                       # load and displacement weigh equally at the start
        ds = h * lam_ref * norm_dw                    # then Δλ = h λ_ref / √2 per step, as ours at step h
    else:
        psi = 1.0                                     # dolfiny's default
        ds = h * lam_ref * math.sqrt((norm_dw**2 + norm_dF**2) / 2.0)
    for obj in (K, dV, dw, ksp):
        obj.destroy()

    prefix = _options("peer_dome_", {"snes_type": "newtonls", "snes_linesearch_type": "basic",
                                     "snes_atol": DOME_NEWTON_TOL * f_ref, "snes_rtol": 0.0, "snes_stol": 0.0,
                                     "snes_max_it": 12, "ksp_type": "preonly", "pc_type": "cholesky",
                                     "pc_factor_mat_solver_type": "mumps", "mat_mumps_icntl_13": 1})
    problem = dolfiny.snesblockproblem.SNESBlockProblem([R], [s.w], scene.bcs, prefix=prefix)
    _quiet(problem)
    cont = dolfiny.continuation.Crisfield(problem, lam, inner=inner)
    cont.initialise(ds=ds, λ=0.0)
    cont.psi = psi                # (initialise(psi=…) in 0.9.0 assigns λ to psi)
    setup = time.perf_counter() - t0
    rows = [{"step": 0, "dV_ml": 0.0, "p_kPa": 0.0, "pole_depth": scene.pole_depth(0.0), "newton_its": 0,
             "min_J": 1.0, "negative_pivots": None}]
    ended, failure = "max_steps", None
    t1 = time.perf_counter()
    for step in range(1, max_steps + 1):
        try:
            cont.solve_step()
        except RuntimeError as exc:
            its = problem.snes.getIterationNumber()
            norms = [float(np.linalg.norm(problem.norm_r[k])) for k in sorted(problem.norm_r)]
            failure = {"step": step, "error": str(exc), "load_kPa": float(lam.value) * KPA,
                       "snes_reason": int(problem.snes.getConvergedReason()), "newton_its": its,
                       "residual_history": norms[: its + 1], "atol": DOME_NEWTON_TOL * f_ref,
                       "last_messages": list(dolfiny.peer_log[-4:])}
            ended = "failed"
            break
        uz, _ = scene.pole_displacement()
        factor = problem.snes.getKSP().getPC().getFactorMatrix()
        rows.append({"step": step, "dV_ml": (scene.cavity_volume() - scene.V0) * ML, "p_kPa": float(lam.value) * KPA,
                     "pole_depth": scene.pole_depth(uz), "newton_its": problem.snes.getIterationNumber(),
                     "min_J": s.min_J(), "negative_pivots": int(factor.getMumpsInfog(12))})
        if rows[-1]["pole_depth"] >= params.stop_depth:
            ended = "pole_below_base"
            break
        if rows[-1]["p_kPa"] < 0.0:
            ended = "reversed"      # the root selection turned the path back through zero load
            break
    solve = time.perf_counter() - t1
    _destroy(problem)
    crit = critical_points_sampled([r["p_kPa"] for r in rows], [r["dV_ml"] for r in rows])
    pivots = [r["negative_pivots"] for r in rows[1:]]
    its = [r["newton_its"] for r in rows[1:]]
    record = {"solver": "dolfiny", "specimen": specimen, "h": h, "inner": inner_kind, "ds": ds, "psi": psi,
              "dofs": scene.num_dofs(),
              "wall_s": setup + solve, "setup_s": setup, "solve_s": solve, "steps": len(rows) - 1,
              "newton_its_total": int(sum(its)), "newton_its_mean": float(np.mean(its)) if its else 0.0,
              "ended": ended, "failure": failure, "final_pole_depth": rows[-1]["pole_depth"],
              "negative_pivots_start": pivots[0] if pivots else None,
              "negative_pivots_max": max(pivots) if pivots else None, **crit}
    return record, rows


def ours_dome(specimen: str, comm: MPI.Comm, quiet: bool, warm: bool = False) -> tuple[dict, list[dict]]:
    params = DomeParams(**check_specimen(specimen), **({"max_steps": 2} if warm else {}))
    out = RUNS / (f"warm_{specimen}" if warm else f"ours_{specimen}")
    t0 = time.perf_counter()
    summary = run_dome(params, comm, out, quiet=True, write_fields=False, checkpoint=False)
    wall = time.perf_counter() - t0
    rows = read_csv(out / "path.csv") if comm.rank == 0 else []
    rows = comm.bcast(rows, root=0)
    its = [r["newton_its"] for r in rows]
    record = {"solver": "ours", "specimen": specimen, "wall_s": wall, "steps": summary["steps"], "dofs": summary["dofs"],
              "newton_its_total": int(sum(its)), "newton_its_mean": float(np.mean(its)) if its else 0.0,
              "rejected_attempts": int(sum(r["rejected_attempts"] for r in rows)),
              "ended": summary["status"], "final_pole_depth": rows[-1]["pole_depth"] if rows else None,
              "passed_limit_point": summary["p_cr_kPa"] is not None,
              **{k: summary[k] for k in ("p_cr_kPa", "dV_cr_ml", "snap_back", "dV_volume_max_ml", "p_min_after_snap_kPa")},
              "negative_pivots_extra_max": max((r["extra_pivots"] for r in rows), default=None)}
    path = [{"step": 0, "dV_ml": 0.0, "p_kPa": 0.0, "pole_depth": None, "newton_its": 0}] + \
           [{k: r[k] for k in ("step", "dV_ml", "p_kPa", "pole_depth", "newton_its")} for r in rows]
    return record, path


# --- (b) the unfolding: dolfiny's ODEInt2 ---------------------------------------------------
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
    scene.load_scale.value = 1.0
    fwd = dolfiny.snesblockproblem.SNESBlockProblem([scene.residual], [s.w], scene.bcs,
                                                    prefix=_options("peer_fwd_", newton))
    _quiet(fwd)
    fwd.solve()
    fwd.status(error_on_failure=True)
    forward_row = {"rim_u_theta": scene.rim_meridional(), "rim_u_R_mean": scene.rim_radial_mean(), **scene.probes(),
                   "newton_its": fwd.snes.getIterationNumber()}
    _destroy(fwd)
    scene.load_scale.value = 0.0
    V = s.space
    # the same Newton as our fixed step: full steps, MUMPS LU, rtol, stol, atol = FORCE_RTOL × ‖R(u_0)‖
    r0 = fem_petsc.assemble_vector(fem.form(scene.residual))
    r0.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    fem_petsc.set_bc(r0, scene.bcs, alpha=0.0)
    collapse_newton = {**DEFAULT_OPTIONS, **STEPPER_NEWTON, **NEWTON, **NEWTON_FIXED_STEP,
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
    collapse_opts = dict(collapse_newton)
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


def ours_unfolding(params: ShellParams, settings: CollapseSettings, comm: MPI.Comm, tag: str) -> tuple[dict, list[dict]]:
    out = RUNS / f"ours_unfolding_{tag}"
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


def _agreement(ours: list[dict], theirs: list[dict]) -> dict:
    n = min(len(ours), len(theirs))
    out = {"steps_compared": n - 1}
    for key in ("rim_u_theta", "rim_u_R_inner", "pole_u_z"):
        a = np.array([r[key] for r in ours[:n]])
        b = np.array([r[key] for r in theirs[:n]])
        out[f"max_diff_{key}_rel"] = float(np.max(np.abs(a - b)) / np.max(np.abs(a)))
    return out


def _rel(a, b):
    return None if a is None or b is None else (a - b) / b


# --- the run ---------------------------------------------------------------------------------
def main(argv=None) -> None:
    parser = argparse.ArgumentParser(prog="python -m workflows.peer_dolfiny", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--install-only", action="store_true", help="install dolfiny into the cache and stop")
    parser.add_argument("--wheels", help="install offline from the wheels in this directory")
    parser.add_argument("--specimens", default="B22,B26")
    parser.add_argument("--h", default="0.2,0.4,0.8,1.6", help="fixed Crisfield steps (scaled), comma-separated")
    parser.add_argument("--repeat", type=int, default=2, help="runs of each dome headline pair (the fastest counts)")
    parser.add_argument("--no-unfolding", action="store_true")
    parser.add_argument("--quiet", action="store_true")
    args, _petsc = parser.parse_known_args(argv)
    comm = MPI.COMM_WORLD
    target = ensure_dolfiny(args.wheels, comm)
    if args.install_only:
        say(comm, f"dolfiny {DOLFINY_PIN.split('==')[1]} ready in {target}")
        return
    specimens = [s.strip() for s in args.specimens.split(",") if s.strip()]
    for s in specimens:
        check_specimen(s)
    try:
        steps_h = [float(x) for x in args.h.split(",")]
    except ValueError:
        raise ParameterError("h", args.h, "numbers separated by commas") from None
    if not steps_h or any(not (x > 0 and math.isfinite(x)) for x in steps_h):
        raise ParameterError("h", args.h, "positive numbers")
    if args.repeat < 1:
        raise ParameterError("repeat", args.repeat, "a positive integer")
    if HEADLINE_H not in steps_h:
        steps_h.append(HEADLINE_H)
    t_start = time.perf_counter()
    dolfiny = import_dolfiny(target)
    log = (lambda m: None) if args.quiet else (lambda m: say(comm, m))
    load0 = os.getloadavg()

    # warm-up: every form compiled (or loaded from the FFCx cache) before anything is timed
    for s in specimens:
        ours_dome(s, comm, True, warm=True)
        dolfiny_dome(dolfiny, s, HEADLINE_H, "displacement", comm, max_steps=1)
        dolfiny_dome(dolfiny, s, HEADLINE_H, "all", comm, max_steps=1)
    shell = ShellParams()
    if not args.no_unfolding:
        warm = CollapseSettings(fields_every=0, dt=PEER_DT, t_end=2 * PEER_DT)
        ours_unfolding(shell, warm, comm, "warm")
        dolfiny_unfolding(dolfiny, shell, warm, 2, False, comm)

    dome, paths = {}, []
    for s in specimens:
        # the headline pair (ours, dolfiny at h = HEADLINE_H) alternately, `repeat` times: the fastest of each
        pair = [(ours_dome(s, comm, True), dolfiny_dome(dolfiny, s, HEADLINE_H, "displacement", comm))
                for _ in range(args.repeat)]
        (ours, ours_path), _ = min(pair, key=lambda x: x[0][0]["wall_s"])
        _, head_run = min(pair, key=lambda x: x[1][0]["wall_s"])
        ours["wall_s_runs"] = [x[0][0]["wall_s"] for x in pair]
        head_run[0]["wall_s_runs"] = [x[1][0]["wall_s"] for x in pair]
        log(f"{s} ours: {ours['wall_s']:.2f} s, {ours['steps']} steps, P_cr = {ours['p_cr_kPa']:.4f} kPa, "
            f"snap-back {ours['snap_back']}")
        paths += [{"solver": "ours", "specimen": s, "h": "", **r} for r in ours_path]
        runs = []
        for inner_kind, hs in (("displacement", steps_h), ("all", [HEADLINE_H])):
            for h in hs:
                if inner_kind == "displacement" and h == HEADLINE_H:
                    rec, rows = head_run
                else:
                    rec, rows = dolfiny_dome(dolfiny, s, h, inner_kind, comm)
                rec["p_cr_rel_to_ours"] = _rel(rec["p_cr_kPa"], ours["p_cr_kPa"])
                rec["dV_volume_max_rel_to_ours"] = _rel(rec["dV_volume_max_ml"], ours["dV_volume_max_ml"])
                runs.append(rec)
                if inner_kind == "displacement":
                    paths += [{"solver": "dolfiny", "specimen": s, "h": h, **{k: r[k] for k in
                              ("step", "dV_ml", "p_kPa", "pole_depth", "newton_its")}} for r in rows]
                why = f", failed at step {rec['failure']['step']}" if rec["failure"] else ""
                log(f"{s} dolfiny h = {h:g} ({inner_kind}): {rec['wall_s']:.2f} s, {rec['steps']} steps, "
                    f"P_cr = {rec['p_cr_kPa'] if rec['p_cr_kPa'] is None else round(rec['p_cr_kPa'], 4)} kPa, "
                    f"snap-back {rec['snap_back']}, {rec['ended']}{why}")
        head = next(r for r in runs if r["h"] == HEADLINE_H and r["inner"] == "displacement")
        dome[s] = {"ours": ours, "dolfiny": runs,
                   "headline": {"h": HEADLINE_H, "ours_s": ours["wall_s"], "dolfiny_s": head["wall_s"],
                                "ratio_ours_over_dolfiny": ours["wall_s"] / head["wall_s"],
                                "ours_steps": ours["steps"], "dolfiny_steps": head["steps"],
                                "ours_newton_its": ours["newton_its_total"], "dolfiny_newton_its": head["newton_its_total"],
                                "ours_p_cr_kPa": ours["p_cr_kPa"], "dolfiny_p_cr_kPa": head["p_cr_kPa"],
                                "ours_snap_back": ours["snap_back"], "dolfiny_snap_back": head["snap_back"],
                                "dolfiny_ended": head["ended"],
                                "largest_h_passing": max((r["h"] for r in runs if r["inner"] == "displacement"
                                                          and r["ended"] == "pole_below_base"), default=None)}}

    unfolding, traces = None, []
    if not args.no_unfolding:
        st = CollapseSettings(fields_every=0, dt=PEER_DT)
        ours_u, ours_rows = ours_unfolding(shell, st, comm, "frozen")
        log(f"unfolding ours (frozen tangent): {ours_u['wall_s']:.2f} s, {ours_u['steps']} steps")
        ours_full, _ = ours_unfolding(shell, CollapseSettings(fields_every=0, dt=PEER_DT, reuse_tangent=False), comm,
                                      "full")
        log(f"unfolding ours (full Newton): {ours_full['wall_s']:.2f} s")
        theirs, their_rows = dolfiny_unfolding(dolfiny, shell, st, ours_u["steps"], False, comm)
        log(f"unfolding dolfiny (full Newton): {theirs['wall_s']:.2f} s")
        lagged, lag_rows = dolfiny_unfolding(dolfiny, shell, st, ours_u["steps"], True, comm)
        log(f"unfolding dolfiny (lagged Jacobian): {lagged['wall_s']:.2f} s")
        unfolding = {"dt": st.dt, "rho_inf": st.rho_inf, "dofs": ours_u["dofs"], "ours": ours_u, "ours_full_newton": ours_full,
                     "dolfiny": theirs, "dolfiny_lagged_jacobian": lagged,
                     "agreement_dolfiny_vs_ours": _agreement(ours_rows, their_rows),
                     "agreement_dolfiny_lagged_vs_ours": _agreement(ours_rows, lag_rows),
                     "ratio_ours_over_dolfiny": ours_u["wall_s"] / theirs["wall_s"],
                     "ratio_full_newton_ours_over_dolfiny": ours_full["wall_s"] / theirs["wall_s"],
                     "ratio_frozen_ours_over_dolfiny_lagged": ours_u["wall_s"] / lagged["wall_s"]}
        cols = ("t", "rim_u_theta", "rim_u_R_inner", "pole_u_z", "total", "newton_its")
        traces = [{"solver": "ours", **{k: r[k] for k in cols}} for r in ours_rows] + \
                 [{"solver": "dolfiny", **{k: r[k] for k in cols}} for r in their_rows]

    wall = time.perf_counter() - t_start
    out = results_dir("benchmarks", comm=comm)
    sub = results_dir("benchmarks", "peer_dolfiny", comm=comm)
    env = {"machine": machine(comm), "versions": {**versions(), "dolfiny": metadata.version("dolfiny"),
                                                  "numba": metadata.version("numba")},
           "dolfiny_install": {"dir": str(target), "pins": (target / ".softshell-installed").read_text().split()},
           "loadavg_start": load0, "loadavg_end": os.getloadavg()}
    result = {"dome": dome, "unfolding": unfolding, "wall_s": wall, **env, "notes": NOTES,
              "timing": "warm (every form compiled or loaded by an untimed short run first), one process, "
                        "OMP_NUM_THREADS=" + os.environ.get("OMP_NUM_THREADS", "") + "; both walls include the "
                        "scene (mesh) build; ours also writes its small result files"}
    write_json(out / "peer_dolfiny.json", result, comm)
    write_csv(sub / "paths.csv", paths, ["solver", "specimen", "h", "step", "dV_ml", "p_kPa", "pole_depth", "newton_its"],
              comm)
    if traces:
        write_csv(sub / "unfolding.csv", traces, comm=comm)
    headline = {s: d["headline"] for s, d in dome.items()}
    if unfolding:
        headline["unfolding"] = {k: unfolding[k] for k in ("ratio_ours_over_dolfiny", "ratio_full_newton_ours_over_dolfiny",
                                                           "ratio_frozen_ours_over_dolfiny_lagged")}
    write_meta(sub, {"specimens": {s: SPECIMENS[s] for s in specimens}, "h": steps_h, "headline_h": HEADLINE_H,
                     "dome_newton_tolerance": DOME_NEWTON_TOL, "shell": shell.as_dict(),
                     "collapse": {"dt": CollapseSettings().dt, "rho_inf": CollapseSettings().rho_inf}},
               wall, comm, results=headline, dolfiny=env["dolfiny_install"])
    say(comm, f"peer comparison: {wall:.1f} s → {out / 'peer_dolfiny.json'}")


if __name__ == "__main__":
    run_cli(main)
