"""Verification scene: inflation of a thick incompressible neo-Hookean sphere (A/B = 0.9).

Axisymmetric quarter section (upper hemisphere, equator a symmetry plane), follower pressure on
the inner surface derived from the potential −p·V(u), load-stepped by pressure up to a fraction
of the closed-form pressure maximum, and compared with the closed form

    P = μ [2/λ_b + 1/(2λ_b⁴) − 2/λ_a − 1/(2λ_a⁴)],   λ_b³ = 1 + (λ_a³ − 1)(A/B)³.

The FE inner stretch λ_a is read from the cavity volume (V = 4/3 π a³), and also at the equator
and the pole (their difference measures how spherical the FE solution stays).

    python -m workflows.sphere_inflation [--n-thickness 4] [--refine 1,2,4,8]

The closed form is the incompressible neo-Hookean sphere's, so that is the one law it takes
(--energy neo_hookean_incompressible, its modulus --mu, no --energy-param): another law would be
loaded up to and compared with a curve not its own.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import asdict, replace

import numpy as np
from mpi4py import MPI

from forms.energies.base import make_energy
from forms.energies.checks import check_energy
from parameters import ParameterError
from scenes.sphere import ENERGY_ALLOWED, VERIFIED_ENERGY, InflatedSphere, InflationParams
from solvers.continuation import ContinuationSettings, PathFollower, locate_extrema
from solvers.snes import NonlinearProblem, SolverError, factorisation
from workflows.models import closed_forms
from workflows.run.cases import folder_for
from workflows.run.cli import (Parser, add_settings, apply_petsc_options, check_budget, check_interrupt,
                               given_settings, integer_list, petsc_identity, run_cli, validate_out)
from workflows.run.identity import RunIdentity
from workflows.run.output import ResultSet, write_csv
from workflows.run.provenance import write_meta


def run_pressure_control(params: InflationParams, comm: MPI.Comm = MPI.COMM_WORLD, progress: bool = True):
    """Step the pressure up to load_fraction·P_max; return rows of (p, λ_a FE, λ_a exact, errors)."""
    t0 = time.perf_counter()
    sphere = InflatedSphere(params, comm)
    lam_max, p_max = closed_forms.sphere_pressure_maximum(params.ratio, params.mu)
    problem = NonlinearProblem(sphere.residual, sphere.solid.w, sphere.bcs, prefix=sphere.prefix)
    rows = []
    loads = np.linspace(0.0, params.load_fraction * p_max, params.steps + 1)[1:]
    for step, p in enumerate(loads, start=1):
        sphere.pressure.value = p
        try:
            report = problem.solve()
        except SolverError as exc:
            raise exc.with_context(step=step, p=f"{p:.6g} ({p / p_max:.4f} P_max)", min_J=f"{sphere.solid.min_J():.6g}",
                                   last_good_state=f"step {step - 1} (p = {loads[step - 2] if step > 1 else 0.0:.6g}), "
                                                   "not saved: the verification reruns in seconds") from None
        lam_fe = sphere.inner_stretch_from_volume()
        lam_eq, lam_pole = sphere.inner_stretch_at_equator_and_pole()
        lam_exact = closed_forms.sphere_stretch_at_pressure(p, params.ratio, params.mu)
        p_exact = float(closed_forms.sphere_pressure(lam_fe, params.ratio, params.mu))
        rows.append({
            "step": step, "p": float(p), "p_over_pmax": float(p / p_max),
            "lambda_a_fe": lam_fe, "lambda_a_equator": lam_eq, "lambda_a_pole": lam_pole,
            "lambda_a_exact": lam_exact, "p_exact_at_fe_stretch": p_exact,
            "pressure_error": abs(p_exact - p) / p,
            "stretch_error": abs(lam_fe - lam_exact) / (lam_exact - 1.0),
            "newton_its": report.iterations,
        })
        if progress and comm.rank == 0:
            print(f"  step {step:2d}  p/Pmax = {p / p_max:.3f}  λa = {lam_fe:.6f} (exact {lam_exact:.6f})"
                  f"  error p {rows[-1]['pressure_error']:.2e}  its {report.iterations}", flush=True)
        check_interrupt(comm)
    problem.destroy()
    return {"rows": rows, "dofs": sphere.solid.num_dofs(), "lambda_max": lam_max, "p_max": p_max,
            "wall_s": time.perf_counter() - t0}


def run_continuation(params: InflationParams, control: str, comm: MPI.Comm = MPI.COMM_WORLD,
                     lambda_end: float = 2.0, step: float = 0.1, step_max: float = 0.5,
                     psi: float = ContinuationSettings.psi):
    """Trace the inflation curve through its pressure maximum with `volume` or `arclength`
    control (or fail at it with `pressure` control); returns the path, the located pressure
    maximum and, on failure, the solver's diagnosis."""
    t0 = time.perf_counter()
    sphere = InflatedSphere(params, comm, prefix=f"sphere_{control}_")
    settings = ContinuationSettings(control=control, step=step, step_max=step_max, max_steps=200, psi=psi)
    # the load scale: the closed-form pressure maximum
    follower = PathFollower(sphere.loaded_system(), settings, load_scale=sphere.load_scale,
                            prefix=f"sphere_{control}_path_")
    follower.start()
    rows = []

    def stop(record):
        lam = sphere.inner_stretch_from_volume()
        rows.append({**{k: record[k] for k in ("step", "s", "load", "response", "dload_ds", "dresponse_ds",
                                               "negative_pivots", "newton_its", "step_size")},
                     "lambda_a_fe": lam,
                     "p_exact_at_fe_stretch": float(closed_forms.sphere_pressure(lam, params.ratio, params.mu))})
        return "lambda_end" if lam >= lambda_end else None

    ended, failure = follower.run(stop)
    # the located maximum: λ_a at the maximum from the half volume interpolated there
    extrema = locate_extrema(follower.records(), "load", "dload_ds", {"response": ("response", "dresponse_ds")})
    maxima = [e for e in extrema if e["kind"] == "max"]
    located = None
    if maxima:
        m = maxima[0]
        located = {"p_max": m["load"], "lambda_max": float(np.cbrt(3.0 * m["response"] / (2.0 * np.pi)) / params.A)}
    follower.destroy()
    return {"rows": rows, "ended": ended, "failure": failure, "located_max": located,
            "load_scale": follower.lam_ref, "response_scale": follower.r_ref, "V0": sphere.V0,
            "wall_s": time.perf_counter() - t0, "dofs": sphere.solid.num_dofs()}


def max_error(rows, key: str) -> float:
    return float(max(r[key] for r in rows))


PETSC_PREFIXES = ("sphere_",)


def build_parser() -> Parser:
    parser = Parser("python -m workflows.sphere_inflation", __doc__, PETSC_PREFIXES, budget=True,
                    epilog=f"strain energy: {ENERGY_ALLOWED}; its modulus is --mu.")
    add_settings(parser, InflationParams)
    # not offered (--help does not list it): the one law takes no further parameters; given, it is
    # refused with what is allowed instead of as an unknown option
    parser.add_argument("--energy-param", action="append", default=[], help=argparse.SUPPRESS)
    parser.add_argument("--refine", default="1,2,4,8",
                        help="mesh factors f of the refinement study (n_thickness = f, n_meridian = 4 f) [1] "
                             "(default 1,2,4,8)")
    parser.add_argument("--out", help="output folder (default results/verification/sphere_inflation)")
    return parser


def _parse(argv):
    args = build_parser().parse(argv)
    params = InflationParams(**given_settings(args, InflationParams))
    if args.energy_param:
        raise ParameterError("energy-param", " ".join(args.energy_param), f"none: {VERIFIED_ENERGY}, the one law of "
                             "the sphere inflation, has no further parameters (its modulus is --mu)")
    factors = integer_list(args.refine, "refine")
    identity = RunIdentity("sphere_inflation", {"sphere": asdict(params), "refine": factors,
                                                "petsc": petsc_identity(args.petsc)})
    return args, params, factors, identity


def identity_for(argv) -> RunIdentity:
    return _parse(argv)[3]


def _dofs(n_thickness: int, n_meridian: int, degree: int = 2) -> float:
    return 2.0 * (degree * n_thickness + 1) * (degree * n_meridian + 1) + (n_thickness + 1) * (n_meridian + 1)


def plan(argv=None):
    """(args, params, refinement factors, identity, folder): validated, nothing written."""
    args, params, factors, identity = _parse(argv)
    largest = max([_dofs(params.n_thickness, params.n_meridian, params.degree)]
                  + [_dofs(f, 4 * f, params.degree) for f in factors])
    check_budget("refine" if factors and largest > _dofs(params.n_thickness, params.n_meridian) else "n_meridian",
                 args.refine if largest > _dofs(params.n_thickness, params.n_meridian) else params.n_meridian,
                 largest, "dofs", args.allow_large, "unknowns")
    check_budget("steps", params.steps, params.steps, "path_steps", args.allow_large, "load steps")
    folder = folder_for("sphere_inflation", identity, validate_out(args.out))
    check_energy(make_energy(params.energy, shear_modulus=params.mu), "sphere_inflation")
    return args, params, factors, identity, folder


def main(argv=None) -> None:
    args, params, factors, identity, folder = plan(argv)
    apply_petsc_options(args.petsc, [factorisation("sphere_")])     # run_pressure_control's (the sphere's)
    comm = MPI.COMM_WORLD
    t0 = time.perf_counter()
    result_set = ResultSet(folder.path, identity, comm)
    out = result_set.path
    if comm.rank == 0:
        print(f"sphere inflation, default mesh {params.n_thickness}×{params.n_meridian}:", flush=True)
    result = run_pressure_control(params, comm)
    refinement = []
    for f in factors:
        p_f = replace(params, n_thickness=f, n_meridian=4 * f)
        if comm.rank == 0:
            print(f"refinement {p_f.n_thickness}×{p_f.n_meridian}:", flush=True)
        r = run_pressure_control(p_f, comm, progress=False)
        refinement.append({"n_thickness": p_f.n_thickness, "n_meridian": p_f.n_meridian, "dofs": r["dofs"],
                           "h": (params.B - params.A) / p_f.n_thickness,
                           "max_pressure_error": max_error(r["rows"], "pressure_error"),
                           "max_stretch_error": max_error(r["rows"], "stretch_error"),
                           "final_pressure_error": r["rows"][-1]["pressure_error"],
                           "wall_s": r["wall_s"]})
        if comm.rank == 0:
            print(f"  dofs {r['dofs']}: max pressure error {refinement[-1]['max_pressure_error']:.2e}", flush=True)
    write_csv(out / "path.csv", result["rows"], comm=comm)
    write_csv(out / "refinement.csv", refinement, comm=comm)
    summary = {"dofs": result["dofs"], "p_max_exact": result["p_max"], "lambda_max_exact": result["lambda_max"],
               "max_pressure_error": max_error(result["rows"], "pressure_error"),
               "max_stretch_error": max_error(result["rows"], "stretch_error"),
               "solve_wall_s": result["wall_s"]}
    write_meta(out, {"sphere_inflation": asdict(params), "refine_factors": factors},
               time.perf_counter() - t0, comm, results={"sphere_inflation": summary})
    result_set.commit()
    if comm.rank == 0:
        print(f"max pressure error {summary['max_pressure_error']:.3e}, max stretch error "
              f"{summary['max_stretch_error']:.3e} ({result['dofs']} dofs) → {folder.path}")


if __name__ == "__main__":
    run_cli(main)
