"""Issue 14, parts 1, 4 and 5: the B = 26 dome's critical pressure under mesh refinement, the
loading rate of the thesis' volume-controlled tests, and the measured critical pressures against
the models.

    python -m workflows.studies.b26 levels    # results/studies/b26_levels/   (~9 min on one core)
    python -m workflows.studies.b26 loading   # results/studies/b26_loading/  (~8 min on one core)
    python -m workflows.studies.b26 table     # results/studies/b26/ (seconds: reads the two above and
                                              #   results/studies/harmonic_stability)

`levels` traces the axisymmetric clamped dome (the default Scene S model: DomeParams defaults but
for the mesh, the step and the stop depth) on refinement families that refine every mesh parameter
together (n_thickness = n, n_meridian = 12 n: the element size min(t/n, meridian/12n) shrinks as 1/n):

  graded      the default family: elements graded down by corner_refinement = 8 toward both base
              corners, so the corner elements shrink with the mesh;
  uniform     corner_refinement = 1: one element size everywhere;
  corner_t32  the corner elements held at ℓ = t/32 (0.11 mm) while everything else is refined;
  corner_t16  the same with ℓ = t/16;
  ring_cap, ring_sandwich   the thesis' ring instead of the clamped cut (held under the cap; also
              from below): the specimen's own support, to see whether it converges where the clamp
              does not (its mesh is uniform: h everywhere),

plus, at 4 × 48, a sweep of the corner refinement alone (1 … 32), and a step check (step_max and
path_tolerance halved) on three levels. Every path records P_cr (the located pressure maximum),
how it ended, the smallest det F before P_cr and where it is, and the pressure at which the tangent
gains an extra negative pivot clearly before P_cr (an axisymmetric bifurcation ahead of the limit
point). What it found (results/studies/b26_levels/): the clamped inner base corner (the free inner
surface meeting the clamped base cut) is where det F falls, at the quadrature point nearest to it;
P_cr rises with every halving of the corner element alone, and with corner elements below about
0.05 mm the path meets a singular point at the corner before P_cr (an extra pivot, or Newton
failing), at a pressure that falls as the corner is refined further. The clamped sharp corner has
no mesh limit; with the corner held at a fixed ℓ the rest of the mesh converges P_cr, and the
dependence on ℓ is reported beside it. The study's stop depth is STOP_DEPTH (the pole 15 % of the
dome height below the base plane: well past the snap) rather than the scene's 0.25: on the inverted
dome, at a pole depth of ≈ 0.22 and p ≈ 2.10 kPa, the path turns sharply (> 45° in one step, an
extra pivot on the meshes that pass it) and 4 × 48 stalls there in both the graded and the uniform
family, long after P_cr and with no bearing on it.

`loading` runs the dry dome's generalized-α dynamics (workflows.studies.dynamic_snap,
solvers.cavity_dynamics) under the thesis' pump, 400 ml/min = 6.667 ml/s, for each specimen on
the default mesh, with a step check (dt halved) and a mesh check (1 × 12 against 2 × 24) on B = 26,
and measures whether the test is quasi-static: the peak cavity pressure over the same mesh's
static P_cr, and the peak kinetic energy up to the pressure maximum and over the whole run
against the strain energy stored at the limit point.

`table` writes measured_vs_model.csv and summary.json: the six measured critical pressures
(parameters.published.THESIS, the thesis' Tables 6.3–6.4) beside its FE (Table 6.2), our
converged axisymmetric P_cr and our n = 2 bifurcation (read from the committed harmonic study),
the PID set-point rule of the pressure-controlled tests (120 % of the lowest predicted critical
pressure: of its FE and its volume-controlled measurement), and the mechanism our evidence
assigns. The post-bifurcation branch (issue 14 part 2) and the imperfection sensitivity (part 3)
come from workflows.studies.b26_branch (results/studies/b26_branch, b26_imperfection,
b26_branch_3d), read here when present; summary.json says `branch.traced = false` when not.
"""

from __future__ import annotations

import time
import basix
import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI

from parameters import ParameterError
from parameters.published import SPECIMENS, THESIS
from workflows.run.cli import Parser, check_interrupt, run_cli, say
from workflows.run.identity import RunIdentity
from workflows.run.output import begin_set, read_csv, read_json, result_path, write_csv, write_json
from workflows.run.provenance import write_meta

PARTS = ("levels", "loading", "table")
STOP_DEPTH = 0.15
PIVOT_MARGIN = 0.005        # an extra pivot this far below P_cr is not the limit point's own
TOLERANCE = 0.005            # the issue's 0.5 % on P_cr across refinement levels
# model → how its corner elements are set: a fixed corner_refinement (h / h_corner), or a fixed
# corner element size ℓ_c = t / k ("corner_t32": ℓ_c = t/32) while the rest of the mesh is refined
# ring_cap / ring_sandwich: the thesis' ring instead of the clamped cut (scenes.dome, ring = true;
# its mesh is uniform), held under the cap, or under the cap and from below
MODELS = {"corner_t32": ("length", 32.0), "corner_t16": ("length", 16.0), "graded": ("ratio", 8.0),
          "uniform": ("ratio", 1.0), "ring_cap": ("ring", "cap"), "ring_sandwich": ("ring", "sandwich")}
PREFERRED = ("corner_t32", "corner_t16", "uniform", "graded")   # the table's P_cr: the first that converged
# (specimen, model) → refinement levels n (n_thickness = n, n_meridian = 12 n)
LEVELS = {("B26", "corner_t32"): (2, 3, 4, 6, 8, 12), ("B26", "corner_t16"): (2, 4, 8),
          ("B26", "graded"): (2, 3, 4, 6, 8), ("B26", "uniform"): (2, 4, 6, 8, 12),
          ("B26", "ring_cap"): (2, 4, 8), ("B26", "ring_sandwich"): (2, 4, 8),
          ("B22", "corner_t32"): (2, 4, 8), ("B22", "graded"): (2, 4), ("B22", "uniform"): (4, 8),
          ("B18", "corner_t32"): (2, 4, 8), ("B18", "graded"): (2, 4), ("B18", "uniform"): (4, 8)}
CORNER_SWEEP = (1.0, 2.0, 4.0, 8.0, 16.0, 32.0)     # at 4 × 48, B = 26
STEP_CHECKS = (("corner_t32", 8), ("graded", 6), ("uniform", 8))     # B = 26: step_max and path_tolerance halved
DEFAULT_STEP = {"step_max": 4.0, "path_tolerance": 0.2}
HALF_STEP = {"step_max": 2.0, "path_tolerance": 0.1}
PUMP_ML_S = 400.0 / 60.0     # the thesis' pump at 12 V: 400 ml/min
PUMP_DT = 5e-4               # s (the dry B = 22 dome's slowest period is 9.7 ms)
PUMP_T_END = 1.0             # s; a run stops earlier once the pole reaches the base plane
LEVEL_COLUMNS = ["specimen", "model", "series", "n_thickness", "n_meridian", "corner_refinement", "h_corner_mm",
                 "step_max", "path_tolerance", "dofs", "p_cr_kPa", "dV_cr_ml", "status", "pole_depth_reached",
                 "p_last_kPa", "reason", "min_J_before_p_cr", "min_J_x_mm", "min_J_y_mm",
                 "min_J_from_inner_corner_mm", "p_extra_pivot_before_p_cr_kPa", "steps", "wall_s"]


# --- part 1: refinement levels ---------------------------------------------------------------

def dome_params(specimen: str, model: str, n: int, corner_refinement: float | None = None, step_max: float = 4.0):
    from scenes.dome import DomeParams

    geometry = DomeParams(**SPECIMENS[specimen]).geometry
    t = SPECIMENS[specimen]["t"]
    h = min(t / n, geometry.meridian_length() / (12 * n))       # the scene's element size (scenes.dome)
    kind, value = MODELS[model]
    if kind == "ring":
        return DomeParams(**SPECIMENS[specimen], n_thickness=n, n_meridian=12 * n, corner_refinement=1.0, ring=True,
                          ring_support=value, step_max=step_max, stop_depth=STOP_DEPTH)
    cr = corner_refinement if corner_refinement is not None else (value if kind == "ratio" else h / (t / value))
    return DomeParams(**SPECIMENS[specimen], n_thickness=n, n_meridian=12 * n, corner_refinement=max(1.0, cr),
                      step_max=step_max, stop_depth=STOP_DEPTH)


def trace_level(specimen: str, model: str, n: int, series: str, comm: MPI.Comm, corner_refinement=None,
                step: dict = DEFAULT_STEP) -> dict:
    """One axisymmetric path to STOP_DEPTH: P_cr, how it ended, and what the corner does before P_cr."""
    from scenes.dome import KPA, ML, DomeScene
    from scenes.dome_path import SnapBranchCheck, critical_points

    t0 = time.perf_counter()
    params = dome_params(specimen, model, n, corner_refinement, step["step_max"])
    scene = DomeScene(params, comm)
    mesh, solid, g = scene.domain.mesh, scene.solid, scene.geometry
    points, _ = basix.make_quadrature(mesh.basix_cell(), solid.quadrature_degree)
    cells = np.arange(mesh.topology.index_map(mesh.topology.dim).size_local, dtype=np.int32)
    J_at = fem.Expression(solid.kinematics.J, points)
    X = fem.Expression(ufl.SpatialCoordinate(mesh), points).eval(mesh, cells).reshape(len(cells), len(points), -1)
    follower = scene.path_follower("b26_", path_tolerance=step["path_tolerance"])
    rows, worst = [], {"J": np.inf, "x": None, "y": None}
    base_pivots = {}
    extra_pivot_p = []

    def on_accept(record):
        uz, _ = scene.pole_displacement()
        row = {"step": record["step"], "p_kPa": record["load"] * KPA, "dV_ml": (record["response"] - scene.V0) * ML,
               "pole_uz_mm": uz, "pole_depth": scene.pole_depth(uz), "dp_ds_kPa": record["dload_ds"] * KPA}
        rows.append(row)
        past = any(r["dp_ds_kPa"] < 0 for r in rows[1:])
        if not past:
            J = J_at.eval(mesh, cells).reshape(len(cells), len(points))
            k = np.unravel_index(np.argmin(J), J.shape) if J.size else None
            local = (float(J[k]), float(X[k][0]), float(X[k][1])) if k is not None else (np.inf, 0.0, 0.0)
            best = min(comm.allgather(local))
            if best[0] < worst["J"]:
                worst.update(J=best[0], x=best[1], y=best[2])
            pivots = record["negative_pivots"]
            base_pivots.setdefault("n", pivots)
            if pivots > base_pivots["n"] and not extra_pivot_p:
                extra_pivot_p.append(row["p_kPa"])
        check_interrupt(comm)

    follower.on_accept = on_accept
    follower.start()
    branch = SnapBranchCheck(g.height)

    def stop(record):
        if rows[-1]["pole_depth"] >= STOP_DEPTH:
            return "pole_below_base"
        return branch(rows)

    ended, failure = follower.run(stop)
    crit = critical_points(follower.state.history, scene.V0, follower.state.extrema)
    follower.destroy()
    p_cr = crit["p_cr_kPa"]
    # the limit point itself adds one pivot as p turns down (at the step next to P_cr); one more,
    # clearly below P_cr, is an axisymmetric bifurcation ahead of it
    extra = [p for p in extra_pivot_p if p_cr is None or p < (1 - PIVOT_MARGIN) * p_cr]
    if failure is None:
        status = "complete" if ended == "pole_below_base" else ended
    else:
        status = "failed_after_p_cr" if p_cr is not None else "failed_before_p_cr"
    reason = "" if failure is None else str(failure.diagnosis.get("last_reason", ""))
    h = min(params.t / n, g.meridian_length() / (12 * n))
    dist = (None if worst["x"] is None else
            float(np.hypot(worst["x"] - g.x_base_inner, worst["y"] - g.y_base)))
    return {"specimen": specimen, "model": model, "series": series, "n_thickness": n, "n_meridian": 12 * n,
            "corner_refinement": params.corner_refinement, "h_corner_mm": h / params.corner_refinement,
            "step_max": step["step_max"], "path_tolerance": step["path_tolerance"], "dofs": scene.num_dofs(),
            "p_cr_kPa": p_cr, "dV_cr_ml": crit["dV_cr_ml"], "status": status,
            "pole_depth_reached": max(r["pole_depth"] for r in rows) if rows else None,
            "p_last_kPa": rows[-1]["p_kPa"] if rows else None, "reason": reason,
            "min_J_before_p_cr": None if worst["x"] is None else worst["J"], "min_J_x_mm": worst["x"],
            "min_J_y_mm": worst["y"], "min_J_from_inner_corner_mm": dist,
            "p_extra_pivot_before_p_cr_kPa": extra[0] if extra else None,
            "steps": len(rows), "wall_s": round(time.perf_counter() - t0, 2)}


def family_check(rows: list[dict], specimen: str, model: str, levels_needed: int) -> dict:
    """The refinement verdict of one family (default step): the finest `levels_needed` levels that
    reached STOP_DEPTH and their spread. Converged: the spread is within TOLERANCE, every finer
    level also reached STOP_DEPTH, and the levels are settling — the last change is smaller than
    the one before it — or their whole spread is within TOLERANCE / 5 (noise). A family whose P_cr
    keeps climbing by the same step, or whose finer meshes fail, is not converged, whatever its spread."""
    fam = sorted((r for r in rows if r["specimen"] == specimen and r["model"] == model and r["series"] == "refinement"),
                 key=lambda r: r["dofs"])
    complete = [r for r in fam if r["status"] == "complete" and r["p_cr_kPa"] not in (None, "")]
    use = complete[-levels_needed:]
    values = [r["p_cr_kPa"] for r in use]
    spread = (max(values) - min(values)) / values[-1] if len(values) >= 2 else None
    finer = [r for r in fam if use and r["dofs"] > use[-1]["dofs"]]
    increments = [b - a for a, b in zip(values, values[1:])]
    settling = (abs(increments[-1]) < abs(increments[-2]) if len(increments) >= 2
                else spread is not None and spread <= TOLERANCE / 5)
    converged = bool(len(use) >= levels_needed and spread is not None and spread <= TOLERANCE and not finer
                     and (settling or spread <= TOLERANCE / 5))
    return {"specimen": specimen, "model": model, "levels": [f"{r['n_thickness']}x{r['n_meridian']}" for r in use],
            "p_cr_kPa": values, "spread": spread, "increments_kPa": increments, "settling": bool(settling),
            "p_cr_finest_kPa": values[-1] if values else None, "converged": converged,
            "finer_levels_not_complete": [{"level": f"{r['n_thickness']}x{r['n_meridian']}", "status": r["status"],
                                           "p_last_kPa": r["p_last_kPa"]} for r in finer]}


def corner_trend(rows: list[dict]) -> dict:
    """How P_cr moves with the corner element alone (the sweep at 4 × 48): the mean change per
    halving of h_corner over the paths that passed P_cr, and the smallest h_corner that did."""
    sweep = sorted((r for r in rows if r["series"] == "corner_sweep"), key=lambda r: -r["h_corner_mm"])
    ok = [r for r in sweep if r["p_cr_kPa"] not in (None, "")]
    steps = [(b["p_cr_kPa"] - a["p_cr_kPa"]) / np.log2(a["h_corner_mm"] / b["h_corner_mm"]) for a, b in zip(ok, ok[1:])]
    failed = [r for r in sweep if r["p_cr_kPa"] in (None, "")]
    return {"increment_per_halving_kPa": float(np.mean(steps)) if steps else None,
            "increments_kPa": steps, "smallest_h_corner_passing_mm": ok[-1]["h_corner_mm"] if ok else None,
            "largest_h_corner_failing_mm": failed[0]["h_corner_mm"] if failed else None,
            "failures": [{"h_corner_mm": r["h_corner_mm"], "p_last_kPa": r["p_last_kPa"], "reason": r["reason"]}
                         for r in failed]}


def run_levels(comm: MPI.Comm, quiet: bool = False) -> None:
    t0 = time.perf_counter()
    result_set = begin_set("studies", "b26_levels", comm=comm,
                           identity=RunIdentity("studies.b26/levels", {"levels": {f"{s}/{m}": list(v) for (s, m), v in LEVELS.items()},
                                                                        "sweep": list(CORNER_SWEEP), "stop_depth": STOP_DEPTH}))
    out = result_set.path
    rows = []

    def one(*args, **kw):
        r = trace_level(*args, comm=comm, **kw)
        rows.append(r)
        if not quiet:
            say(comm, f"  {r['specimen']} {r['model']} {r['series']} {r['n_thickness']}x{r['n_meridian']} "
                      f"cr={r['corner_refinement']:g} step_max={r['step_max']:g}: {r['dofs']} dofs, P_cr "
                      f"{_num(r['p_cr_kPa'], '.4f')} kPa, {r['status']} (p_last {_num(r['p_last_kPa'])}, depth "
                      f"{_num(r['pole_depth_reached'])}), min J {_num(r['min_J_before_p_cr'])} "
                      f"{_num(r['min_J_from_inner_corner_mm'])} mm from the inner corner, extra pivot at "
                      f"{_num(r['p_extra_pivot_before_p_cr_kPa'])} kPa, {r['wall_s']} s")

    for (specimen, model), ns in LEVELS.items():
        for n in ns:
            one(specimen, model, n, "refinement")
    for cr in CORNER_SWEEP:
        one("B26", "graded", 4, "corner_sweep", corner_refinement=cr)
    for model, n in STEP_CHECKS:
        one("B26", model, n, "step_check", step=HALF_STEP)
    checks = [family_check(rows, s, m, 3 if s == "B26" else 2) for (s, m) in LEVELS]
    steps = []
    for model, n in STEP_CHECKS:
        ref = next(r for r in rows if r["model"] == model and r["n_thickness"] == n and r["series"] == "refinement"
                   and r["specimen"] == "B26")
        half = next(r for r in rows if r["model"] == model and r["n_thickness"] == n and r["series"] == "step_check")
        steps.append({"model": model, "level": f"{n}x{12 * n}", "p_cr_kPa": ref["p_cr_kPa"],
                      "p_cr_half_step_kPa": half["p_cr_kPa"], "status": ref["status"], "status_half_step": half["status"],
                      "rel_diff": (None if ref["p_cr_kPa"] is None or half["p_cr_kPa"] is None
                                   else abs(half["p_cr_kPa"] - ref["p_cr_kPa"]) / ref["p_cr_kPa"])})
    write_csv(out / "levels.csv", rows, LEVEL_COLUMNS, comm)
    write_json(out / "summary.json", {"stop_depth": STOP_DEPTH, "tolerance": TOLERANCE, "families": checks,
                                      "step_checks": steps, "corner_sweep": corner_trend(rows)}, comm)
    write_meta(out, {"levels": {f"{s}/{m}": list(v) for (s, m), v in LEVELS.items()},
                     "models": {k: list(v) for k, v in MODELS.items()},
                     "corner_sweep": list(CORNER_SWEEP), "step_checks": [list(s) for s in STEP_CHECKS],
                     "default_step": DEFAULT_STEP, "half_step": HALF_STEP, "stop_depth": STOP_DEPTH},
               time.perf_counter() - t0, comm)
    result_set.commit()
    for c in checks:
        say(comm, f"{c['specimen']} {c['model']}: {c['levels']} → {c['p_cr_kPa']}, spread "
                  f"{_pct(c['spread'])}, "
                  f"converged {c['converged']}")


def _pct(v) -> str:
    return "—" if v is None else f"{100 * v:.3f} %"


def _num(v, fmt: str = ".3f") -> str:
    return "—" if v is None else format(v, fmt)


# --- part 4: the pump at 400 ml/min -----------------------------------------------------------

# (specimen, n, Δt, t_end): the three specimens on the default mesh, and for B = 26 (the one that
# snaps back, so the one a pump drives dynamically) Δt halved (to just past its volume maximum at
# ≈ 0.61 s) and the 1 × 12 mesh
LOADING_RUNS = (("B26", 2, PUMP_DT, PUMP_T_END), ("B18", 2, PUMP_DT, PUMP_T_END), ("B22", 2, PUMP_DT, PUMP_T_END),
                ("B26", 1, PUMP_DT, PUMP_T_END), ("B26", 2, PUMP_DT / 2, 0.75))
LOADING_COLUMNS = ["t_s", "p_kPa", "dV_ml", "pole_uz_mm", "pole_depth", "pole_v_mm_s", "kinetic_mJ", "strain_mJ",
                   "work_mJ", "balance_mJ", "dt_s", "newton_its"]


def pump_run(specimen: str, n: int, dt: float, t_end: float, comm: MPI.Comm) -> tuple[list[dict], dict]:
    from scenes.dome import DomeParams, DomeScene
    from scenes.dynamic_dome import DENSITY, DynamicDome
    from workflows.studies.dynamic_snap import DynamicCase, quasi_static_limit, run_case, slowest_period

    t0 = time.perf_counter()
    params = DomeParams(**SPECIMENS[specimen], n_thickness=n, n_meridian=12 * n, stop_depth=0.0)
    scene = DomeScene(params, comm)
    dyn = DynamicDome(scene, DENSITY)
    T0 = slowest_period(dyn)
    limit = quasi_static_limit(scene)
    case = DynamicCase(f"pump_{specimen}_{n}x{12 * n}_dt{dt:g}", "pump", rate=PUMP_ML_S, dt=dt, t_end=t_end)
    rows, summ = run_case(scene, dyn, case, limit, T0, comm)
    p = np.array([r["p_kPa"] for r in rows])
    dv = np.array([r["dV_ml"] for r in rows])
    ke = np.array([r["kinetic_mJ"] for r in rows])
    strain = np.array([r["strain_mJ"] for r in rows])
    i_max = int(p.argmax())
    # the pump makes ΔV = Q t: monotone, so the strain energy at the static limit point's volume
    strain_cr = float(np.interp(limit["dV_cr_ml"], dv, strain)) if dv.max() >= limit["dV_cr_ml"] else None
    ke_to_max = float(ke[: i_max + 1].max())
    info = {"specimen": specimen, "n_thickness": n, "n_meridian": 12 * n, "dt_s": dt, "t_end_s": t_end,
            "dofs": scene.num_dofs(),
            "rate_ml_s": PUMP_ML_S, "T0_s": T0, "p_cr_static_kPa": limit["p_cr_kPa"], "dV_cr_static_ml": limit["dV_cr_ml"],
            "p_max_kPa": float(p.max()), "p_max_over_p_cr": float(p.max() / limit["p_cr_kPa"]),
            "dV_at_p_max_ml": float(dv[i_max]), "t_at_p_max_s": rows[i_max]["t_s"],
            "strain_energy_at_p_cr_mJ": strain_cr, "peak_kinetic_to_p_max_mJ": ke_to_max,
            "peak_kinetic_mJ": float(ke.max()), "t_peak_kinetic_s": summ["t_peak_kinetic_s"],
            "kinetic_to_p_max_over_strain": None if not strain_cr else ke_to_max / strain_cr,
            "peak_kinetic_over_strain": None if not strain_cr else float(ke.max()) / strain_cr,
            "energy_drift_mJ": summ["energy_drift_mJ"], "ended": summ["ended"], "failure": summ["failure"],
            "steps": summ["steps"], "wall_s": round(time.perf_counter() - t0, 2)}
    scene.reset()
    return rows, info


def run_loading(comm: MPI.Comm, quiet: bool = False) -> None:
    t0 = time.perf_counter()
    result_set = begin_set("studies", "b26_loading", comm=comm,
                           identity=RunIdentity("studies.b26/loading", {"runs": [list(r) for r in LOADING_RUNS],
                                                                         "rate_ml_s": PUMP_ML_S}))
    out = result_set.path
    infos = []
    for specimen, n, dt, t_end in LOADING_RUNS:
        rows, info = pump_run(specimen, n, dt, t_end, comm)
        write_csv(out / f"{specimen}_{n}x{12 * n}_dt{dt:g}" / "timeseries.csv", rows, LOADING_COLUMNS, comm)
        infos.append(info)
        if not quiet:
            say(comm, f"  {specimen} {n}x{12 * n} dt {dt:g}: {info['ended']} after {info['steps']} steps, "
                      f"{info['wall_s']} s; p_max / P_cr = {info['p_max_over_p_cr']:.4f}; E_kin up to p_max "
                      f"{info['peak_kinetic_to_p_max_mJ']:.3g} mJ, peak {info['peak_kinetic_mJ']:.3g} mJ; strain energy at "
                      f"P_cr {info['strain_energy_at_p_cr_mJ']}")
    write_json(out / "summary.json", {"rate_ml_s": PUMP_ML_S, "runs": infos}, comm)
    write_meta(out, {"runs": [list(r) for r in LOADING_RUNS], "rate_ml_s": PUMP_ML_S},
               time.perf_counter() - t0, comm)
    result_set.commit()


# --- part 5: the table ------------------------------------------------------------------------

def lowest_prediction(specimen: str) -> float:
    """The thesis' PID set-point base: the lowest of its predictions (its FE, Table 6.2) and its
    volume-controlled measurement (Table 6.3) — "120 % of the lowest predicted critical pressure",
    the pressure "determined using the previous simulations and the volume controlled measurements"."""
    return min(THESIS["simulated"][specimen], THESIS["measured_volume"][specimen])


def first_bifurcation(harmonic: dict, specimen: str) -> dict | None:
    """The first non-axisymmetric (n ≥ 1) crossing before the limit point of the default model."""
    found = [c for c in harmonic["crossings"] if c["specimen"] == specimen and c["model"] == "default"
             and c["n"] > 0 and c["bifurcates"] and c["before_limit_point"]]
    return min(found, key=lambda c: c["dV_ml"], default=None)


def converged_p_cr(levels: dict, specimen: str) -> dict:
    """Our axisymmetric P_cr: the finest level of the first family of PREFERRED that passed the
    refinement check; None if none did."""
    for model in PREFERRED:
        fam = next((f for f in levels["families"] if f["specimen"] == specimen and f["model"] == model), None)
        if fam is not None and fam["converged"]:
            return fam
    return {"p_cr_finest_kPa": None, "model": None, "spread": None, "levels": []}


def post_buckling() -> dict:
    """The committed results of workflows.studies.b26_branch (None where a part was not run)."""
    out = {}
    for key, folder in (("branch", "b26_branch"), ("imperfection", "b26_imperfection"), ("check3d", "b26_branch_3d")):
        path = result_path("studies", folder, "summary.json")
        out[key] = read_json(path) if path.exists() else None
    return out


def branch_summary(post: dict) -> dict:
    """summary.json's `branch`: the default coupled-harmonics branch, its checks and the 3D points."""
    if post["branch"] is None:
        return {"traced": False, "subcritical": None, "p_snap_kPa": None, "dV_snap_ml": None, "model": None,
                "validated_against_3d": [], "reason": "results/studies/b26_branch is missing: run "
                "`python -m workflows.studies.b26_branch branch`"}
    run = next(r for r in post["branch"]["runs"] if r["variant"] == "default")
    br = run["branch"]
    return {"traced": True, "subcritical": br["subcritical"], "model": post["branch"]["model"],
            # under pressure control a subcritical bifurcation is where the dome snaps
            "p_snap_kPa": run["bifurcation"]["p_kPa"] if br["subcritical"] else None,
            "dV_snap_ml": run["bifurcation"]["dV_ml"] if br["subcritical"] else None,
            "volume_control": {"stable_on_branch": br["first_volume_unstable"] is None and br["volume_max"] is None,
                               "p_min_kPa": br["p_min_kPa"], "dV_at_p_min_ml": br["dV_at_p_min_ml"],
                               "first_volume_unstable": br["first_volume_unstable"], "volume_max": br["volume_max"]},
            "ended": run["ended"], "failure": run["failure"], "pole_depth_reached": br["pole_depth_reached"],
            "checks": post["branch"]["checks"],
            "validated_against_3d": [] if post["check3d"] is None else post["check3d"]["points"]}


def table_rows(levels: dict, loading: dict, harmonic: dict, post: dict | None = None) -> list[dict]:
    post = post or {"branch": None, "imperfection": None, "check3d": None}
    rows = []
    b26_branch = branch_summary(post)
    for specimen in SPECIMENS:
        branch = b26_branch if specimen == "B26" else None
        fam = converged_p_cr(levels, specimen)
        axis = fam["p_cr_finest_kPa"]
        bif = first_bifurcation(harmonic, specimen)
        dyn = next((r for r in loading["runs"] if r["specimen"] == specimen and r["n_thickness"] == 2
                    and r["dt_s"] == PUMP_DT), None)
        fe = THESIS["simulated"][specimen]
        first = bif["p_kPa"] if bif is not None else axis
        for control in ("volume", "pressure"):
            measured = THESIS[f"measured_{control}"][specimen]
            row = {"specimen": specimen, "control": control, "measured_kPa": measured, "thesis_fe_kPa": fe,
                   "ours_axisymmetric_kPa": axis, "ours_axisymmetric_model": fam["model"],
                   "ours_axisymmetric_spread": fam["spread"],
                   "ours_bifurcation_n": None if bif is None else bif["n"],
                   "ours_bifurcation_kPa": None if bif is None else bif["p_kPa"],
                   "ours_first_instability_kPa": first,
                   "pump_p_max_over_p_cr": None if dyn is None else dyn["p_max_over_p_cr"],
                   "pid_setpoint_kPa": None, "measured_over_setpoint": None}
            if control == "volume":
                if bif is None:
                    mech = "axisymmetric limit point (no n >= 1 mode before it)"
                elif branch is None or not branch["traced"]:
                    mech = (f"n = {bif['n']} bifurcation at {bif['p_kPa']:.2f} kPa, before the axisymmetric limit; "
                            "the post-buckled branch is not traced (snap there or later: unknown)")
                else:
                    mech = volume_mechanism(bif, branch, post["imperfection"])
                if dyn is not None:
                    mech += f"; 400 ml/min pump: quasi-static (peak p / P_cr = {dyn['p_max_over_p_cr']:.4f})"
                row["mechanism"] = mech
            else:
                sp = 1.2 * lowest_prediction(specimen)
                row["pid_setpoint_kPa"] = sp
                row["measured_over_setpoint"] = measured / sp
                row["mechanism"] = (f"controller: PID set-point 1.2 x {lowest_prediction(specimen):.3f} = {sp:.3f} kPa; "
                                    f"the recorded maximum is {100 * (measured / sp - 1):+.1f} % from it "
                                    f"(the set-point lies {'above' if sp > first else 'below'} our first instability, {first:.2f} kPa)")
            row["difference_to_first_instability"] = (measured - first) / first
            row["difference_to_thesis_fe"] = (measured - fe) / fe
            row["unexplained"] = unexplained(specimen, control, row, bif, branch, post["imperfection"])
            rows.append(row)
    return rows


def volume_mechanism(bif: dict, branch: dict, imperfection: dict | None) -> str:
    vc = branch["volume_control"]
    text = (f"n = {bif['n']} bifurcation at {bif['p_kPa']:.2f} kPa, "
            f"{'subcritical' if branch['subcritical'] else 'stable (supercritical)'}; at fixed volume the buckled "
            f"dome is {'held' if vc['stable_on_branch'] else 'not held'} while p falls to {vc['p_min_kPa']:.2f} kPa "
            f"(ΔV = {vc['dV_at_p_min_ml']:.2f} ml)")
    if imperfection is not None and imperfection.get("amplitude_for_measured"):
        text += (f"; an n = 2 imperfection of {imperfection['amplitude_for_measured']:.3f} t lowers the pump's "
                 f"pressure maximum to the measured value")
    return text


def unexplained(specimen: str, control: str, row: dict, bif: dict | None, branch: dict | None = None,
                imperfection: dict | None = None) -> str:
    first = row["ours_first_instability_kPa"]
    if branch is not None and branch["traced"] and bif is not None:
        return post_buckled_unexplained(control, row, bif, branch, imperfection)
    d = 100 * row["difference_to_first_instability"]
    if control == "volume":
        rate = ("" if row["pump_p_max_over_p_cr"] is None else
                f"; the pump reaches the limit quasi-statically (peak {row['pump_p_max_over_p_cr']:.4f} P_cr), so the "
                "loading rate would raise the measured peak, not lower it")
        if bif is None:
            return (f"{d:+.1f} % from our converged clamped axisymmetric limit{rate}; the support (clamp against the "
                    "thesis' ring) and the material remain as suspects, not resolved here")
        return (f"{d:+.1f} % from the n = {bif['n']} bifurcation ({first:.2f} kPa){rate}; whether the perfect dome "
                "snaps at the bifurcation, and how far an imperfection lowers it, is not traced (issue 14 parts 2-3)")
    sp = row["pid_setpoint_kPa"]
    over = 100 * (row["measured_over_setpoint"] - 1)
    if sp > first:
        return (f"the set-point ({sp:.3f} kPa) already exceeds our first instability, so the loop drives the shell past "
                f"it; the recorded maximum ({over:+.1f} % from the set-point) measures the controller's overshoot and "
                "bounds the shell's critical pressure from above only")
    return (f"the set-point ({sp:.3f} kPa) lies below our first instability ({first:.2f} kPa): the perfect clamped dome "
            f"held there would not snap; the recorded maximum overshot the set-point by {over:+.1f} % and passed "
            f"{first:.2f} kPa, which is consistent with a snap at or after the bifurcation but does not locate it")


def post_buckled_unexplained(control: str, row: dict, bif: dict, branch: dict, imperfection: dict | None) -> str:
    """What the traced branch and the imperfection study leave unexplained for B = 26."""
    measured = row["measured_kPa"]
    if control == "volume":
        a = None if imperfection is None else imperfection.get("amplitude_for_measured")
        if a is None:
            return (f"{100 * row['difference_to_first_instability']:+.1f} % from the bifurcation; no traced "
                    "imperfection amplitude gives the measured maximum")
        t = SPECIMENS["B26"]["t"]
        return (f"explained only if the moulded shell carries an n = 2 shape deviation of about {a * t:.2f} mm "
                f"({a:.3f} t): not measured in the thesis, so the amplitude is inferred, not confirmed; other "
                "non-axisymmetric imperfections (thickness, odd harmonics) are not modelled")
    sp = row["pid_setpoint_kPa"]
    imperfect = ("" if imperfection is None or not imperfection.get("amplitude_for_measured") else
                 f"; with the imperfection that matches the volume-controlled test the dome would snap at "
                 f"{THESIS['measured_volume']['B26']:.3f} kPa, below the set-point, so the loop drives it past the "
                 "snap either way")
    return (f"the perfect dome snaps at the subcritical bifurcation ({bif['p_kPa']:.2f} kPa) under pressure "
            f"control; the recorded {measured:.3f} kPa is {100 * (measured / bif['p_kPa'] - 1):+.1f} % above it and "
            f"{100 * (measured / sp - 1):+.1f} % from the PID set-point {sp:.3f} kPa: a controller overshoot past the "
            f"snap, which bounds the shell's critical pressure from above only{imperfect}; the size of the "
            "overshoot is not modelled")


def run_table(comm: MPI.Comm) -> None:
    t0 = time.perf_counter()
    sources = {"levels": result_path("studies", "b26_levels", "summary.json"),
               "levels_csv": result_path("studies", "b26_levels", "levels.csv"),
               "loading": result_path("studies", "b26_loading", "summary.json"),
               "harmonic": result_path("studies", "harmonic_stability", "summary.json")}
    for name, path in sources.items():
        if not path.exists():
            raise ParameterError("part", "table", f"the results it reads ({path} is missing: run "
                                 f"`python -m workflows.studies.b26 {'levels' if 'levels' in name else name}` first)")
    levels, loading, harmonic = (read_json(sources[k]) for k in ("levels", "loading", "harmonic"))
    level_rows = read_csv(sources["levels_csv"])
    post = post_buckling()
    rows = table_rows(levels, loading, harmonic, post)
    b26 = converged_p_cr(levels, "B26")
    bif = first_bifurcation(harmonic, "B26")
    summary = {
        "p_cr_levels": [{k: r[k] for k in ("model", "dofs", "n_thickness", "n_meridian", "corner_refinement",
                                           "p_cr_kPa", "status", "p_last_kPa", "min_J_before_p_cr",
                                           "p_extra_pivot_before_p_cr_kPa")}
                        for r in level_rows if r["specimen"] == "B26" and r["series"] == "refinement"],
        "p_cr_converged": {"specimen": "B26", **b26},
        "tolerance": levels["tolerance"], "stop_depth": levels["stop_depth"],
        "corner_trend": levels["corner_sweep"],
        "families": levels["families"], "step_checks": levels["step_checks"],
        "corner_sweep": [{k: r[k] for k in ("corner_refinement", "h_corner_mm", "dofs", "p_cr_kPa", "status",
                                            "p_last_kPa", "min_J_before_p_cr", "reason")}
                         for r in level_rows if r["series"] == "corner_sweep"],
        "bifurcation": None if bif is None else {"n": bif["n"], "p_kPa": bif["p_kPa"], "dV_ml": bif["dV_ml"],
                                                 "source": "results/studies/harmonic_stability/summary.json"},
        "branch": branch_summary(post),
        "imperfection": [] if post["imperfection"] is None else post["imperfection"]["imperfection"],
        "imperfection_summary": None if post["imperfection"] is None else
        {k: v for k, v in post["imperfection"].items() if k != "imperfection"},
        "loading_rate": loading["runs"],
        "measured_vs_model": rows,
    }
    result_set = begin_set("studies", "b26", comm=comm, identity=RunIdentity("studies.b26/table", {}))
    out = result_set.path
    write_csv(out / "measured_vs_model.csv", rows, list(rows[0]), comm)
    write_json(out / "summary.json", summary, comm)
    write_meta(out, {"sources": {k: str(v.relative_to(result_path())) for k, v in sources.items()}},
               time.perf_counter() - t0, comm)
    result_set.commit()
    for r in rows:
        say(comm, f"{r['specimen']} {r['control']:8s} measured {r['measured_kPa']:.3f}  FE {r['thesis_fe_kPa']:.3f}  "
                  f"ours {r['ours_first_instability_kPa']:.3f}  ({100 * r['difference_to_first_instability']:+.1f} %)  "
                  f"{r['mechanism']}")


# --- command line -----------------------------------------------------------------------------

def build_parser() -> Parser:
    parser = Parser("python -m workflows.studies.b26", __doc__)
    parser.add_argument("part", choices=PARTS, help="levels (part 1), loading (part 4) or table (part 5)")
    parser.add_argument("--quiet", action="store_true")
    return parser


def plan(argv=None):
    """The validated command line (nothing written)."""
    return build_parser().parse(argv)


def main(argv=None) -> None:
    args = plan(argv)
    comm = MPI.COMM_WORLD
    if args.part == "levels":
        run_levels(comm, args.quiet)
    elif args.part == "loading":
        run_loading(comm, args.quiet)
    else:
        run_table(comm)


if __name__ == "__main__":
    run_cli(main)
