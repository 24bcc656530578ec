"""The thesis' future work: a time-dependent snap-through of the B = 22 dome, integrated with
generalized-α, under a pressure ramp and under a pump flow (prescribed volume rate).

    python -m workflows.studies.dynamic_snap [--cases ramp_slow,ramp_fast,pump] [--specimen B22]

The dome is the default Scene S model (mixed u–p, clamped base) with the silicone's density; the
cavity pressure is an unknown tied to the drive (solvers.cavity_dynamics; modified Newton, a kept
tangent: the same stopping test as full Newton, every summary number within 4e−7 relative of full
Newton's, and a third of its CPU time, measured on all four cases). Only the dome's own
inertia is modelled: the water's added mass is not (it would lengthen every time below; the
dry-dome numbers are a lower bound on the snap duration). Units: mm, Pa, g, s (forces µN).

Per case, results/studies/dynamic_snap/<case>/timeseries.csv (t, p, ΔV, pole displacement,
kinetic energy, energy balance) and one summary.json for all: the snap duration (the pole from
the quasi-static limit-point deflection to the base plane), the pressure overshoot (the applied
pressure when the pole passes the limit-point deflection, over P_cr; for the pump, the peak
cavity pressure over P_cr), peak kinetic energy, and the energy drift.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass

import numpy as np
import ufl
from mpi4py import MPI

from parameters import ParameterError, Range, check, check_choice
from scenes.dome import DomeParams, DomeScene, check_specimen
from scenes.dome import KPA, ML
from scenes.dome_path import critical_points
from scenes.dynamic_dome import DENSITY, DynamicDome
from solvers.cavity_dynamics import CavityTimeStepper, factorisation as stepper_factorisation
from solvers.continuation import PathFollower
from solvers.generalized_alpha import Scheme
from solvers.modes import factorisation as shift_invert_factorisation, natural_modes
from solvers.snes import SolverError
from solvers.time_series import first_crossing
from workflows.run.cases import folder_for
from workflows.run.cli import (Parser, apply_petsc_options, check_interrupt, petsc_identity, real, run_cli,
                               say, validate_out, with_unit)
from workflows.run.identity import RunIdentity
from workflows.run.output import ResultSet, write_csv, write_json
from workflows.run.provenance import write_meta

DRIVES = ("pressure_ramp", "pump")
COLUMNS = ["t_s", "p_kPa", "dV_ml", "pole_uz_mm", "pole_depth", "pole_v_mm_s", "kinetic_mJ", "strain_mJ",
           "work_mJ", "balance_mJ", "dt_s", "newton_its"]
MJ = 1e-6     # g·mm²/s² = nJ → mJ


@dataclass(frozen=True)
class DynamicCase:
    """One driven run. rate: kPa/s for a pressure ramp, ml/s for the pump."""

    name: str
    drive: str
    rate: float
    dt: float                 # s
    t_end: float              # s; the run also stops when the pole is stop_depth below the base
    rho_inf: float = 0.8

    def __post_init__(self):
        owner = f"dynamic_snap case {self.name}"
        check_choice("drive", self.drive, DRIVES, owner)
        check("rate", self.rate, Range.positive(), owner)
        check("dt", self.dt, Range.positive(), owner)
        check("t_end", self.t_end, Range.positive(), owner)
        check("rho_inf", self.rho_inf, Range.closed(0.0, 1.0), owner)


# Rates chosen against the dry dome's slowest axisymmetric period T0 ≈ 10 ms (B = 22, computed
# and written by the run): the slow ramp reaches P_cr in ~10 T0, the fast one in ~1 T0; the slow
# ramp is repeated with half the step as the accuracy check of the snap measures, and so is the
# pump (its pressure overshoot and kinetic energy are inertial effects of a few per cent and less).
CASES = {
    "ramp_slow": DynamicCase("ramp_slow", "pressure_ramp", rate=40.0, dt=2.5e-4, t_end=0.16),
    "ramp_slow_half_dt": DynamicCase("ramp_slow_half_dt", "pressure_ramp", rate=40.0, dt=1.25e-4, t_end=0.16),
    "ramp_fast": DynamicCase("ramp_fast", "pressure_ramp", rate=400.0, dt=1e-4, t_end=0.03),
    "pump": DynamicCase("pump", "pump", rate=15.0, dt=5e-4, t_end=0.3),
    "pump_half_dt": DynamicCase("pump_half_dt", "pump", rate=15.0, dt=2.5e-4, t_end=0.3),
}


def slowest_period(dyn: DynamicDome) -> float:
    """T0 = 2π/ω0 of the unloaded dome's slowest axisymmetric mode (dry; s)."""
    s = dyn.scene.solid
    static = ufl.derivative(s.stored_energy, s.w, ufl.TestFunction(s.space))
    (omega, _), *_ = natural_modes(static, s.w, dyn.inertia, dyn.scene.bcs, n=1, prefix="dynsnap_modes_")
    return 2 * math.pi / omega


def quasi_static_limit(scene: DomeScene) -> dict:
    """P_cr, ΔV_cr and the pole deflection there, from an arc-length run of the same scene (the
    reference the dynamics is measured against; the state is reset afterwards)."""
    follower = scene.path_follower("dynsnap_qs_")
    rows = []

    def on_accept(record):
        rows.append({"s": record["s"], "uz": scene.pole_displacement()[0], "p": record["load"]})
        check_interrupt(scene.comm)

    follower.on_accept = on_accept
    follower.start()
    follower.run(lambda rec: "past" if len(rows) > 3 and rows[-1]["p"] < 0.9 * max(r["p"] for r in rows) else None)
    crit = critical_points(follower.records(), scene.V0)
    follower.destroy()
    s_cr = crit["s_cr"]
    uz_cr = float(np.interp(s_cr, [r["s"] for r in rows], [r["uz"] for r in rows]))
    scene.reset()
    return {"p_cr_kPa": crit["p_cr_kPa"], "dV_cr_ml": crit["dV_cr_ml"], "pole_uz_cr_mm": uz_cr}


def run_case(scene: DomeScene, dyn: DynamicDome, case: DynamicCase, limit: dict, T0: float,
             comm: MPI.Comm, reuse_tangent: bool = True) -> tuple[list[dict], dict]:
    s = scene.solid
    V0 = scene.V0
    if case.drive == "pressure_ramp":
        rate = case.rate / KPA                                  # Pa/s
        drive = (1.0, 0.0, lambda t: rate * t)
    else:
        rate = case.rate / ML                                   # mm³/s
        drive = (0.0, 1.0, lambda t: V0 + rate * t)
    st = CavityTimeStepper(s.w, dyn.residual_at, dyn.inertia, dyn.volume, scene.bcs,
                           Scheme.generalized_alpha(case.rho_inf), case.dt, drive, stored_energy=dyn.stored_energy,
                           force_scale=dyn.force_scale(), prefix=f"dynsnap_{case.name}_", reuse_tangent=reuse_tangent)
    st.set_initial_state(None, 0.0)
    rows = [_row(st, scene, 0.0, 0, case.dt)]
    halvings, failure = 0, None
    t0, c0 = time.perf_counter(), time.process_time()
    while st.t < case.t_end - 1e-12:
        try:
            rep = st.step()
        except SolverError as exc:
            if halvings >= 5:
                failure = {"t_s": st.t, "dt_s": st.dt, "residuals": exc.residuals, "reason": exc.reason,
                           "min_J": s.min_J()}
                say(comm, f"  {case.name}: time step failed at t = {st.t:.5f} s after 5 halvings of Δt: "
                          f"residuals {[f'{r:.2e}' for r in exc.residuals[-4:]]}")
                break
            st.set_dt(st.dt / 2)
            halvings += 1
            continue
        if halvings and st.step_count % 8 == 0:     # recover the nominal step after a difficult stretch
            st.set_dt(min(case.dt, st.dt * 2))
            halvings = max(halvings - 1, 0)
        row = _row(st, scene, rows[-1]["pole_uz_mm"], rep.iterations, st.dt)
        rows.append(row)
        check_interrupt()
        if row["pole_depth"] >= scene.params.stop_depth:
            break
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    tangents = st.tangent_assemblies
    st.destroy()
    summary = {"case": case.name, **asdict(case), "steps": len(rows) - 1, "wall_s": round(wall, 2),
               "cpu_s": round(cpu, 2), "newton_its": int(sum(r["newton_its"] for r in rows)), "tangent_factorisations": tangents,
               "ended": "failed" if failure else ("pole_below_base" if rows[-1]["pole_depth"] >= scene.params.stop_depth
                                                  else "t_end"), "failure": failure,
               **measures(rows, limit, case, T0)}
    return rows, summary


def _row(st: CavityTimeStepper, scene: DomeScene, uz_before: float, its: int, dt: float) -> dict:
    uz, _ = scene.pole_displacement()
    e = st.energies()
    vz = 0.0 if st.step_count == 0 else (uz - uz_before) / dt
    return {"t_s": st.t, "p_kPa": st.p * KPA, "dV_ml": (st.volume - scene.V0) * ML, "pole_uz_mm": uz,
            "pole_depth": scene.pole_depth(uz), "pole_v_mm_s": vz, "kinetic_mJ": e["kinetic"] * MJ,
            "strain_mJ": e["strain"] * MJ, "work_mJ": e["external_work"] * MJ, "balance_mJ": e["total"] * MJ,
            "dt_s": dt, "newton_its": its}


def measures(rows: list[dict], limit: dict, case: DynamicCase, T0: float) -> dict:
    """Snap duration, overshoot and the energy balance of one time series."""
    t = np.array([r["t_s"] for r in rows])
    uz = np.array([r["pole_uz_mm"] for r in rows])
    depth = np.array([r["pole_depth"] for r in rows])
    p = np.array([r["p_kPa"] for r in rows])
    ke = np.array([r["kinetic_mJ"] for r in rows])
    pcr, uz_cr = limit["p_cr_kPa"], limit["pole_uz_cr_mm"]

    t_cr = first_crossing(t, uz, uz_cr)       # the pole passes the limit-point deflection (uz < 0 downwards)
    t_base = first_crossing(t, depth, 0.0)    # the pole reaches the base plane
    travel = None if (t_cr is None or t_base is None) else t_base - t_cr
    out = {"T0_s": T0, "t_pass_limit_deflection_s": t_cr, "t_pole_at_base_s": t_base,
           "limit_to_base_s": travel,
           # a snap is the dynamic jump of the pressure ramp; the pump drives the dome past the
           # limit point quasi-statically (no volume maximum for B = 22), so it has no snap duration
           "snap_duration_s": travel if case.drive == "pressure_ramp" else None,
           "peak_kinetic_mJ": float(ke.max()), "t_peak_kinetic_s": float(t[int(ke.argmax())]),
           "max_p_kPa": float(p.max()), "max_p_over_p_cr": float(p.max() / pcr),
           "energy_drift_mJ": float(max(abs(r["balance_mJ"]) for r in rows)),
           "max_work_mJ": float(max(abs(r["work_mJ"]) for r in rows))}
    out["limit_to_base_T0"] = None if travel is None else travel / T0
    if case.drive == "pressure_ramp":
        out["t_quasi_static_p_cr_s"] = pcr / case.rate
        out["p_at_limit_deflection_over_p_cr"] = None if t_cr is None else case.rate * t_cr / pcr
        out["p_at_peak_kinetic_over_p_cr"] = float(case.rate * out["t_peak_kinetic_s"] / pcr)
    else:
        out["t_quasi_static_dV_cr_s"] = limit["dV_cr_ml"] / case.rate
    return out


PETSC_PREFIXES = ("dynsnap_",)   # the quasi-static path (dynsnap_qs_), modes, each case's steps (dynsnap_<case>_)


def build_parser() -> Parser:
    parser = Parser("python -m workflows.studies.dynamic_snap", __doc__, PETSC_PREFIXES)
    parser.add_argument("--specimen", default="B22", help="B18, B22 or B26 (default B22)")
    parser.add_argument("--cases", default=",".join(CASES), help="of " + ", ".join(CASES))
    parser.add_argument("--density", type=real, default=DENSITY, help=with_unit("density of the dome", "g/mm³",
                                                                                DENSITY))
    parser.add_argument("--out", help="output folder (default results/studies/dynamic_snap)")
    parser.add_argument("--quiet", action="store_true")
    return parser


def _parse(argv):
    args = build_parser().parse(argv)
    geometry = check_specimen(args.specimen)
    names = args.cases.split(",")
    for n in names:
        if n not in CASES:
            raise ParameterError("cases", n, "one of " + ", ".join(CASES))
    if len(set(names)) < len(names):
        raise ParameterError("cases", args.cases, "each case once")
    check("density", args.density, Range(1e-9, 1.0, True, True), "dynamic_snap")
    identity = RunIdentity("dynamic_snap", {"specimen": args.specimen, "cases": names, "density": args.density,
                                            "petsc": petsc_identity(args.petsc)})
    return args, geometry, names, identity


def identity_for(argv) -> RunIdentity:
    return _parse(argv)[3]


def plan(argv=None):
    """The validated command line and its folder (nothing written)."""
    args, geometry, names, identity = _parse(argv)
    return args, geometry, names, identity, folder_for("studies.dynamic_snap", identity, validate_out(args.out))


def main(argv=None) -> None:
    args, geometry, names, identity, folder = plan(argv)
    # the quasi-static path's K, the modes' shift-and-invert and each case's stepper
    apply_petsc_options(args.petsc, [PathFollower.factorisation("dynsnap_qs_"),
                                     shift_invert_factorisation("dynsnap_modes_"),
                                     *(stepper_factorisation(f"dynsnap_{n}_") for n in names)])
    comm = MPI.COMM_WORLD
    result_set = ResultSet(folder.path, identity, comm)
    t_start = time.perf_counter()
    params = DomeParams(**geometry)
    scene = DomeScene(params, comm)
    dyn = DynamicDome(scene, args.density)
    T0 = slowest_period(dyn)
    limit = quasi_static_limit(scene)
    say(comm, f"{args.specimen}: T0 = {T0 * 1e3:.2f} ms (dry), P_cr = {limit['p_cr_kPa']:.4f} kPa, "
              f"pole deflection there {limit['pole_uz_cr_mm']:.3f} mm")
    out = result_set.path
    summaries = []
    for name in names:
        rows, summ = run_case(scene, dyn, CASES[name], limit, T0, comm)
        scene.reset()
        write_csv(out / name / "timeseries.csv", rows, COLUMNS, comm)
        summaries.append(summ)
        say(comm, f"  {name}: {summ['ended']} after {summ['steps']} steps, {summ['wall_s']} s; limit deflection "
                  f"to base plane {_fmt(summ['limit_to_base_s'], 1e3)} ms ({_fmt(summ['limit_to_base_T0'])} T0); "
                  f"max p / P_cr = "
                  f"{summ['max_p_over_p_cr']:.4f}; peak E_kin = {summ['peak_kinetic_mJ']:.4g} mJ; "
                  f"energy drift {summ['energy_drift_mJ']:.2e} mJ ({summ['energy_drift_mJ'] / summ['max_work_mJ']:.1e} of the "
                  f"work, {summ['max_work_mJ']:.3g} mJ)")
    wall = time.perf_counter() - t_start
    write_json(out / "summary.json", {"specimen": args.specimen, "density_g_mm3": args.density, "T0_s": T0,
                                      "quasi_static": limit, "cases": summaries}, comm)
    write_meta(out, {"specimen": args.specimen, "density_g_mm3": args.density, "dome": params.as_dict(),
                     "cases": {n: asdict(CASES[n]) for n in names}}, wall, comm, dofs=scene.num_dofs())
    result_set.commit()


def _fmt(v, scale=1.0):
    return "—" if v is None else f"{v * scale:.3f}"


if __name__ == "__main__":
    run_cli(main)
