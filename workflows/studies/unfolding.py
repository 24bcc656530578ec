"""Scene U studies built on workflows.unfolding.

    python -m workflows.studies.unfolding forward       # FE forward picture beside the paper's (Figs 4–9)
    python -m workflows.studies.unfolding reference     # the converged reference of every headline (~3 min, 2–3× in a slow hour)
    python -m workflows.studies.unfolding convergence   # the headlines' errors over mesh and tolerance
    python -m workflows.studies.unfolding history       # ρ∞ and the previous default, as its rows (~1 min)
    python -m workflows.studies.unfolding sweeps        # t* against μ_r, ν, thickness (Figs 11–13)
    python -m workflows.studies.unfolding summary       # results/unfolding/summary.json

Each writes results/unfolding/<study>/ with its meta.json.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import ufl
from mpi4py import MPI

from forms.functionals import BoundaryValues, PointEvaluator, ScalarFunctional
from forms.kinematics import Kinematics
from geometry.opened_shell import ShellMarker
from parameters.published import EXPERIMENT, PAPER
from scenes.shell import ShellParams, ShellScene
from solvers.modes import natural_modes
from workflows.run.cli import Parser, check_interrupt, run_cli, say
from workflows.run.identity import first_difference
from workflows.run.output import begin_set, read_json, result_path, write_csv, write_json
from workflows.run.provenance import write_meta
from workflows.unfolding import CollapseSettings, forward, loaded_shell, run

MEASURES = ("t_star_polar", "t_star_radial", "t_star_polar_elastic", "relaxation_half_time")
# the headlines of the unfolding, each converged in the reference study
HEADLINES = ("t_star_polar", "relaxation_half_time", "t_star_radial", "T1", "rim_u_theta_forward")
DYNAMIC = ("t_star_polar", "relaxation_half_time", "t_star_radial")
# The reference family: every mesh parameter (thickness, meridian, support) doubled per level, the
# meridian graded toward the support edge and the rim (the slow mode's stiffness sits at the
# support edge, the rim's relaxation at the rim), and the adaptive step's tolerance divided by 8
# per level (the time error falls as tol^(2/3): by 4, faster than the mesh error).
REFERENCE_BUMP = 0.05
REFERENCE_LEVELS = ((2, 96, 12), (4, 192, 24), (8, 384, 48), (16, 768, 96))
REFERENCE_TOL = (1e-3, 1.25e-4, 1.5625e-5)   # the dynamic runs: the first three levels
# the convergence study about the default: each parameter alone, and the front's corners
CONVERGENCE_THICKNESS = (1, 2, 4)
CONVERGENCE_MERIDIAN = ((48, 6), (64, 8), (192, 24))
CONVERGENCE_TOL = (4e-3, 2e-3, 5e-4)
FRONT_CORNERS = ((2, 5e-4), (4, 2e-3))   # a thinner mesh at a tighter tolerance, and the converse
CONVERGENCE_RHO = (0.65, 0.9)             # the numerical dissipation: fewer steps, or more


def time_unit_s(rho: float, R_I: float, mu0: float) -> float:
    """γ = sqrt(ρ0 R_I² / μ0)."""
    return math.sqrt(rho * R_I**2 / mu0)


def _row(label: str, params: ShellParams, settings: CollapseSettings, s: dict) -> dict:
    return {"label": label, "support": params.support, "nu": params.nu, "thickness": params.thickness,
            "mu_r": params.mu_r, "n_thickness": params.n_thickness, "n_meridian": params.n_meridian,
            "n_support": params.n_support, "dt": settings.dt, "rho_inf": settings.rho_inf,
            **{m: s[m] for m in MEASURES}, "T1": s["mode_periods"][0], "dofs": s["dofs"], "steps": s["steps"],
            "wall_s": s["wall_s"]}


def _clean(rows):
    """CSV cannot hold None: leave the cell empty (a measure that was not reached)."""
    return [{k: ("" if v is None else v) for k, v in r.items()} for r in rows]


def static_headlines(params: ShellParams, comm: MPI.Comm = MPI.COMM_WORLD) -> dict:
    """The forward rim u_Θ and the lowest natural period T1 (no time stepping)."""
    t0 = time.perf_counter()
    scene, _, _ = loaded_shell(params, comm)
    u_theta = scene.rim_meridional()
    scene.solid.w.x.array[:] = 0.0
    scene.rim_load.value = 0.0
    (omega, _), = natural_modes(scene.residual, scene.solid.w, scene.inertia, scene.bcs, n=1, prefix="ref_modes_")
    return {"rim_u_theta_forward": u_theta, "T1": 2 * math.pi / omega, "dofs": scene.num_dofs(),
            "wall_s": time.perf_counter() - t0}


def headline_row(label: str, params: ShellParams, settings: CollapseSettings, s: dict) -> dict:
    """One run's headlines and cost, with its discretisation."""
    return {"label": label, "n_thickness": params.n_thickness, "n_meridian": params.n_meridian,
            "n_support": params.n_support, "bump": params.bump, "rho_inf": settings.rho_inf,
            "tol": settings.error_tol if settings.adaptive else None,
            "dt": settings.dt, **{k: s[k] for k in DYNAMIC}, "T1": s["mode_periods"][0],
            "rim_u_theta_forward": s["forward"]["rim_u_theta"], "dofs": s["dofs"], "steps": s["steps"],
            "rejected_steps": s["rejected_steps"], "tangent_assemblies": s["tangent_assemblies"],
            "wall_s": s["wall_s"], "cpu_s": s["cpu_s"]}


def costed_row(label: str, params: ShellParams, settings: CollapseSettings, s: dict,
               source: str = "this study") -> dict:
    """headline_row with the cost of the computation itself: setup_cpu_s (forward solve, natural
    modes, the stepper's set-up; warm), stepping_cpu_s (the time steps) and their sum cpu_s — what
    the run computes, its records and files aside (workflows.unfolding.run), so that a run read
    from another step (`source`) costs what it would have cost here (`_study_runs` gives it the
    set-up cost of this study's runs on its mesh: its own was cold, in a process of its own)."""
    row = headline_row(label, params, settings, s)
    setup = s["setup_cpu_s"]
    row.update({"setup_cpu_s": setup, "stepping_cpu_s": s["stepping_cpu_s"],
                "cpu_s": round(setup + s["stepping_cpu_s"], 3), "source": source})
    if source != "this study":
        row["wall_s"] = None   # its wall time was that of another process, with its own output
    return row


def richardson(values: list[float], agree: float = 0.2) -> dict:
    """The reference value of a sequence refined by 2 per level. The observed order of each
    consecutive triple is log2(Δ_k / Δ_{k+1}) (None unless the changes fall monotonically). The
    sequence is taken to be in the asymptotic range when the last two orders agree within
    `agree`; then the reference is the Richardson extrapolation of the last triple and its
    uncertainty the size of that correction. Otherwise (too few levels to show it, or no
    monotone convergence) the reference is the finest value and its uncertainty the last change."""
    f = list(values)
    out = {"values": f, "orders": []}
    for f1, f2, f3 in zip(f, f[1:], f[2:]):
        d1, d2 = f2 - f1, f3 - f2
        out["orders"].append(math.log2(d1 / d2) if d2 != 0 and d1 / d2 > 1 else None)
    last = out["orders"][-2:]
    asymptotic = len(last) == 2 and None not in last and abs(last[1] - last[0]) <= agree
    out["asymptotic"] = asymptotic
    if not asymptotic:
        out.update({"reference": f[-1], "uncertainty": abs(f[-1] - f[-2]), "method": "finest level"})
        return out
    q = last[1]
    extrapolated = f[-1] + (f[-1] - f[-2]) / (2**q - 1)
    out.update({"observed_order": q, "extrapolated": extrapolated, "reference": extrapolated,
                "uncertainty": abs(extrapolated - f[-1]), "method": "Richardson (last triple)",
                "finest_rel_error": abs(f[-1] / extrapolated - 1)})
    return out


def reference_values(static_rows: list[dict], dynamic_rows: list[dict]) -> dict:
    """Each headline's reference (see `richardson`) from the reference family's runs."""
    result = {"family": {"bump": REFERENCE_BUMP, "levels": REFERENCE_LEVELS, "tol": REFERENCE_TOL,
                         "support": ShellParams().support},
              "headlines": {}}
    for k in ("rim_u_theta_forward", "T1"):
        result["headlines"][k] = {"source": f"static solves, {len(static_rows)} levels",
                                  **richardson([r[k] for r in static_rows])}
    for k in DYNAMIC:
        if any(r[k] is None or r[k] == "" for r in dynamic_rows):
            raise RuntimeError(f"{k} was not reached by every run of the reference family: "
                               f"{[r[k] for r in dynamic_rows]}")
        result["headlines"][k] = {"source": f"time runs, {len(dynamic_rows)} levels (mesh and tolerance refined "
                                            "together)", **richardson([r[k] for r in dynamic_rows])}
    return result


def reference(comm: MPI.Comm = MPI.COMM_WORLD) -> dict:
    """The converged reference of each headline (results/unfolding/reference/): the static ones
    (forward rim u_Θ, T1) over four levels of the reference family, the dynamic ones (t*_polar, the
    rim half time, t*_radial) over its first three with the tolerance refined with the mesh;
    Richardson-extrapolated where the sequence is shown to be in the asymptotic range (`richardson`)."""
    t0 = time.perf_counter()
    result_set = begin_set("unfolding", "reference", comm=comm)
    out = result_set.path
    static_rows, dynamic_rows = [], []
    for n_t, n_m, n_s in REFERENCE_LEVELS:
        p = ShellParams(n_thickness=n_t, n_meridian=n_m, n_support=n_s, bump=REFERENCE_BUMP)
        r = static_headlines(p, comm)
        static_rows.append({"n_thickness": n_t, "n_meridian": n_m, "n_support": n_s, "bump": REFERENCE_BUMP, **r})
        say(comm, f"  static {n_t}×{n_m} (support {n_s}): rim u_Θ {r['rim_u_theta_forward']:.6e}, T1 {r['T1']:.5f}")
        check_interrupt(comm)
    for (n_t, n_m, n_s), tol in zip(REFERENCE_LEVELS, REFERENCE_TOL):
        p = ShellParams(n_thickness=n_t, n_meridian=n_m, n_support=n_s, bump=REFERENCE_BUMP)
        st = CollapseSettings(tol=tol, fields_every=0)
        s = run(p, st, comm, out / "runs" / f"L{n_t}x{n_m}", quiet=True, modes=1, checkpoint_every=10**9)
        dynamic_rows.append(headline_row(f"L{n_t}x{n_m}_tol{tol:g}", p, st, s))
        say(comm, "  dynamic " + ", ".join(f"{k} {s[k]}" for k in DYNAMIC) + f", {s['steps']} steps, {s['wall_s']:.0f} s")
        check_interrupt(comm)
    result = reference_values(static_rows, dynamic_rows)
    write_csv(out / "static.csv", static_rows, comm=comm)
    write_csv(out / "dynamic.csv", _clean(dynamic_rows), comm=comm)
    write_json(out / "reference.json", result, comm)
    write_meta(out, {"family": result["family"]}, time.perf_counter() - t0, comm)
    result_set.commit()
    for k, h in result["headlines"].items():
        say(comm, f"  {k}: reference {h['reference']} (orders {h.get('orders')}, ±{h.get('uncertainty')})")
    return result


# the default before the adaptive step (uniform 2 × 96 mesh, fixed Δt = 0.02): the speed ratio's base
PREVIOUS_DEFAULT = (dict(n_thickness=2, n_meridian=96, n_support=12, bump=1.0), dict(dt=0.02))


def benchmark(comm: MPI.Comm, tmp: Path, floor, repeats: int = 3) -> dict:
    """The default run (forward, 8 modes, collapse past t*_radial), warm, timed `repeats` times
    alternating with the previous default in the same process (their ratio is what a shared
    machine can measure), with its counts: steps, rejected steps, Newton iterations, tangent
    factorisations of the collapse, and the time per Newton iteration against `floor(R, w, bcs)`
    (one assembly + LU of the same system)."""
    cases = {"default": (ShellParams(), CollapseSettings(fields_every=0)),
             "previous_default": (ShellParams(**PREVIOUS_DEFAULT[0]), CollapseSettings(fields_every=0, **PREVIOUS_DEFAULT[1]))}
    for name, (p, st) in cases.items():   # warm: compile every form
        run(p, st, comm, tmp / f"warm_{name}", quiet=True, modes=8, checkpoint_every=10**9)
    walls = {name: [] for name in cases}
    summaries = {}
    for _ in range(repeats):
        for name, (p, st) in cases.items():
            t0 = time.perf_counter()
            summaries[name] = run(p, st, comm, tmp / name, quiet=True, modes=8)
            walls[name].append(time.perf_counter() - t0)
    out = {}
    for name, (p, st) in cases.items():
        s = summaries[name]
        scene = ShellScene(p, comm)
        f = floor(scene.residual, scene.solid.w, scene.bcs)
        wall = min(walls[name])
        its = max(s["newton_its_total"], 1)
        out[name] = {"shell": p.as_dict(), "collapse": {k: v for k, v in st.__dict__.items()},
                     "wall_s": wall, "walls_s": walls[name], "cpu_s": s["cpu_s"], "steps": s["steps"],
                     "rejected_steps": s["rejected_steps"], "newton_iterations": s["newton_its_total"],
                     "tangent_factorisations": s["tangent_assemblies"], "dofs": s["dofs"],
                     "t_simulated": s["t_simulated"], **{k: s[k] for k in DYNAMIC},
                     "floor_assemble_plus_lu_s": f, "ratio_to_floor": wall / f,
                     "time_per_newton_iteration_s": wall / its, "iteration_over_floor": wall / its / f}
    out["ratio_default_over_previous"] = out["default"]["wall_s"] / out["previous_default"]["wall_s"]
    out["ratios_per_repeat"] = [a / b for a, b in zip(walls["default"], walls["previous_default"])]
    return out


def load_reference() -> dict:
    """results/unfolding/reference/reference.json (written by `reference`, committed)."""
    path = result_path("unfolding", "reference", "reference.json")
    if not path.exists():
        raise FileNotFoundError(f"{path} is missing: run `make unfolding-reference` (~3 min, 2–3× in a slow hour)")
    return read_json(path)


def headline_errors(row: dict, ref: dict) -> dict:
    """|value / reference − 1| of each headline (None where the run or the reference lacks it)."""
    out = {}
    for k in HEADLINES:
        r = ref["headlines"][k]["reference"]
        out[f"{k}_error"] = abs(row[k] / r - 1) if (row.get(k) is not None and r) else None
    errs = [v for v in out.values() if v is not None]
    out["worst_error"] = max(errs) if len(errs) == len(HEADLINES) else None
    return out


def _refinements() -> list[tuple[str, dict, dict]]:
    """(label, shell overrides, collapse overrides): the default; each discretisation parameter
    varied alone about it (others at the default); two corners of the front (a thinner mesh at a
    tighter tolerance, a thicker one at a looser tolerance). generalized-α's ρ∞ and the previous
    default are `_history` (results/unfolding/history, with the reference)."""
    runs = [("default", {}, {})]
    runs += [(f"n_thickness {n}", {"n_thickness": n}, {}) for n in CONVERGENCE_THICKNESS]
    runs += [(f"n_meridian {m}", {"n_meridian": m, "n_support": s}, {}) for m, s in CONVERGENCE_MERIDIAN]
    runs += [(f"tol {t:g}", {}, {"tol": t}) for t in CONVERGENCE_TOL]
    runs += [(f"front n_thickness {n} tol {t:g}", {"n_thickness": n}, {"tol": t}) for n, t in FRONT_CORNERS]
    return runs


def _history() -> list[tuple[str, dict, dict]]:
    """The runs that say why the default is what it is, not how well it converges (so not remade
    by `make figures`: results/unfolding/history, built with the reference by `make
    unfolding-reference`): generalized-α's ρ∞ (its damping of the unresolved high modes decides
    how fast the adaptive step can grow), the previous default (uniform 2 × 96, Δt = 0.02: the
    speed ratio's base, so with the default in the same process) and its mesh with the step
    converged."""
    previous_mesh, previous_step = PREVIOUS_DEFAULT
    return ([("default", {}, {})] + [(f"rho_inf {r:g}", {}, {"rho_inf": r}) for r in CONVERGENCE_RHO]
            + [("previous default", previous_mesh, previous_step),
               ("previous mesh, tol 1.25e-4", previous_mesh, {"tol": 1.25e-4})])


def _study_runs(runs, out: Path, ref: dict, comm: MPI.Comm, default: dict | None = None) -> list[dict]:
    """The rows of `runs` (warm: a first short run compiles the forms), each with its headline
    errors against `ref`. `default`: the default run's summary, read (results/unfolding/paper)
    instead of run again; its set-up cost is that of this study's runs on the default mesh (the
    same forward solve and modes: the default's set-up is the same work)."""
    run(ShellParams(), CollapseSettings(fields_every=0, t_end=0.2), comm, out / "runs" / "warm", quiet=True, modes=8,
        checkpoint_every=0, series_files=False)
    rows = []
    for label, shell, collapse in runs:
        p = ShellParams(**{**ShellParams().as_dict(), **shell})
        st = CollapseSettings(fields_every=0, **collapse)
        if default is not None and p == ShellParams() and st == CollapseSettings(fields_every=0):
            rows.append(costed_row(label, p, st, default, source="results/unfolding/paper"))
            continue
        s = run(p, st, comm, out / "runs" / label.replace(" ", "_").replace("×", "x"), quiet=True, modes=8,
                checkpoint_every=0, series_files=False)
        rows.append(costed_row(label, p, st, s))
        say(comm, f"  {label}: {rows[-1]['cpu_s']:.2f} s cpu")
    read = [r for r in rows if r["source"] != "this study"]
    if read:
        mesh = ("n_thickness", "n_meridian", "n_support", "bump")
        same_mesh = [r["setup_cpu_s"] for r in rows if r["source"] == "this study"
                     and all(r[k] == read[0][k] for k in mesh)]
        if not same_mesh:
            raise RuntimeError("no run of this study on the default mesh: the default's set-up cost is unknown")
        for r in read:
            r["setup_cpu_s"] = float(np.median(same_mesh))
            r["cpu_s"] = round(r["setup_cpu_s"] + r["stepping_cpu_s"], 3)
    for r in rows:
        r.update(headline_errors(r, ref))
    return rows


def convergence(comm: MPI.Comm = MPI.COMM_WORLD) -> None:
    """Every headline's error against the converged reference (results/unfolding/reference) at
    the default, with each discretisation parameter refined and coarsened alone, and over a grid
    of meshes and tolerances (the speed–accuracy front); CPU time of each run (warm: the forms
    are compiled by a first, short run). The default is the default run, results/unfolding/paper,
    read (`default_run`: checked to be the default; its numbers are a run here's to the last
    digit, its stepping CPU time too, its field output aside), not run again."""
    t0 = time.perf_counter()
    ref = load_reference()
    default_summary = default_run()
    result_set = begin_set("unfolding", "convergence", comm=comm)
    out = result_set.path
    rows = _study_runs(_refinements(), out, ref, comm, default=default_summary)
    default = rows[0]
    front = {"default": {k: default[k] for k in ("n_thickness", "n_meridian", "n_support", "bump", "tol", "cpu_s",
                                                   "wall_s", "steps")},
             "errors": {k: default[f"{k}_error"] for k in HEADLINES},
             "reference": {k: ref["headlines"][k]["reference"] for k in HEADLINES},
             "reference_uncertainty": {k: ref["headlines"][k].get("uncertainty") for k in HEADLINES}}
    write_csv(out / "study.csv", _clean(rows), comm=comm)
    write_json(out / "front.json", front, comm)
    write_meta(out, {"base": ShellParams().as_dict(), "collapse": CollapseSettings().__dict__,
                     "reference": "results/unfolding/reference/reference.json",
                     "default": "results/unfolding/paper (the default run, read)"}, time.perf_counter() - t0, comm)
    out = result_set.commit()


def history(comm: MPI.Comm = MPI.COMM_WORLD) -> None:
    """results/unfolding/history/study.csv: the `_history` runs (ρ∞, the previous default), as
    the convergence study's rows (errors against the reference, warm CPU), with the default run
    in the same process (the ratio of the two defaults' CPU times is what a shared machine can
    measure). Not part of `make figures`: `make unfolding-reference` (~1 min)."""
    t0 = time.perf_counter()
    ref = load_reference()
    result_set = begin_set("unfolding", "history", comm=comm)
    out = result_set.path
    rows = _study_runs(_history(), out, ref, comm)
    for r in rows:
        say(comm, f"  {r['label']}: worst error {r['worst_error']}, {r['cpu_s']:.2f} s cpu, {r['steps']} steps")
    write_csv(out / "study.csv", _clean(rows), comm=comm)
    write_meta(out, {"base": ShellParams().as_dict(), "collapse": CollapseSettings().__dict__,
                     "reference": "results/unfolding/reference/reference.json"}, time.perf_counter() - t0, comm)
    result_set.commit()


def default_run() -> dict:
    """The default run's summary, results/unfolding/paper/summary.json (`make`: its prerequisite),
    checked to be the default: the shell and every collapse setting that the numbers depend on
    (its field output and frames aside) as ShellParams() and CollapseSettings() are."""
    folder = result_path("unfolding", "paper")
    if not (folder / "summary.json").exists():
        raise FileNotFoundError(f"{folder / 'summary.json'} is missing: run `make {folder / 'summary.json'}`")
    given = read_json(folder / "meta.json")["parameters"]
    outputs = ("fields_every", "frames")     # what the run writes, not what it computes
    mine = {"shell": given["shell"], "collapse": {k: v for k, v in given["collapse"].items() if k not in outputs}}
    want = {"shell": ShellParams().as_dict(),
            "collapse": {k: v for k, v in CollapseSettings().__dict__.items() if k not in outputs}}
    differs = first_difference(mine, want)     # numbers as floats, as run identities compare them
    if differs is not None:
        name, value, default = differs
        raise RuntimeError(f"{folder} is not the default run (its {name} is {value}, the default's {default}): "
                           "rerun it (python -m workflows.unfolding --frames 100 --quiet)")
    return read_json(folder / "summary.json")


def sweeps(comm: MPI.Comm = MPI.COMM_WORLD) -> None:
    """t* against μ_r, ν and the thickness, each varied alone. The value of each that is the
    default's (μ_r = 1, ν = 0.49, thickness 0.02) is the default run, results/unfolding/paper,
    read (its numbers are those of a run here to the last digit: the same shell, collapse and
    modes; its field output changes none of them), not run again three times."""
    t0 = time.perf_counter()
    result_set = begin_set("unfolding", "sweeps", comm=comm)
    out = result_set.path
    rows = []
    st = CollapseSettings(fields_every=0)
    default_params, default = ShellParams(), default_run()
    variations = [("mu_r", v) for v in (1.0, 2.0, 3.0, 4.0, 5.0)] + \
                 [("nu", v) for v in (0.49, 0.4925, 0.495)] + \
                 [("thickness", v) for v in (0.02, 0.04, 0.06, 0.08, 0.10)]
    for name, value in variations:
        p = ShellParams(**{name: value})
        if p == default_params:
            s, source = default, "results/unfolding/paper"
        else:
            s = run(p, st, comm, out / "runs" / f"{name}{value:g}", quiet=True, modes=4, checkpoint_every=0,
                    series_files=False)
            source = "this study"
        rows.append({"parameter": name, "value": value, **_row(f"{name}{value:g}", p, st, s), "source": source})
        say(comm, f"  {name} = {value:g}: t*_radial = {s['t_star_radial']}, half time {s['relaxation_half_time']}")
    write_csv(out / "study.csv", _clean(rows), comm=comm)
    write_meta(out, {"variations": variations, "collapse": st.__dict__,
                     "default": "results/unfolding/paper (the default run, read)"}, time.perf_counter() - t0, comm)
    out = result_set.commit()


def forward_picture(comm: MPI.Comm = MPI.COMM_WORLD) -> None:
    """FE fields of the forward picture along the lines the paper plots, and the load sweep."""
    t0 = time.perf_counter()
    result_set = begin_set("unfolding", "forward", comm=comm)
    out = result_set.path
    p = ShellParams()
    scene, _, _ = loaded_shell(p, comm)
    s = scene.solid
    uc = s.displacement_components()
    R_mid = p.R_I + p.thickness / 2
    thetas = np.linspace(0.0, p.theta_op, 400)
    pts = lambda R, th: np.column_stack([R * np.sin(th), R * np.cos(th)])  # noqa: E731
    mid = PointEvaluator(scene.domain.mesh, pts(R_mid, thetas))(uc)
    polar = lambda x: np.arctan2(x[:, 0], x[:, 1])  # noqa: E731
    outer_face = BoundaryValues(uc.function_space, scene.domain.facet_tags, ShellMarker.OUTER, order_by=polar)
    outer_vals = outer_face(uc)
    # the axial translation d e_z that the small polar support allows (u_Θ = −d sin Θ, u_R = d cos Θ)
    d = scene.probes()["pole_u_z"]
    meridian = [{"Theta": float(th), "eps_g_fe": float(m[1] / R_mid), "theta_fe": float(th + m[1] / R_mid),
                 "eps_g_fe_elastic": float((m[1] + d * math.sin(th)) / R_mid)} for th, m in zip(thetas, mid)]
    outer_rows = []
    if comm.rank == 0:
        outer_rows = [{"Theta": float(t), "y_outer_fe": float(p.R_O + v[0]),
                       "y_outer_fe_elastic": float(p.R_O + v[0] - d * math.cos(t))}
                      for t, v in zip(polar(outer_face.coordinates), outer_vals)]
    Y = np.linspace(p.R_I, p.R_O, 21)[1:-1]   # interior points (see BoundaryValues for the faces)
    th_op = np.full_like(Y, p.theta_op)
    across = PointEvaluator(scene.domain.mesh, np.column_stack([Y * np.sin(th_op), Y * np.cos(th_op)]))(uc)
    thickness_rows = [{"Y": float(y), "y_fe": float(y + a[0])} for y, a in zip(Y, across)]
    # the paper's J-based mass measure on the FE field: ∫ J / J_lin dV / V with J_lin = 1 + tr ε
    J = Kinematics(s.F, axisymmetric=True).J
    J_lin = 1.0 + (ufl.tr(s.F) - 3.0)
    V_ref = ScalarFunctional(scene.weight * s.dx, comm)()
    mass_paper = ScalarFunctional(J / J_lin / V_ref * scene.weight * s.dx, comm)
    mass_exact = ScalarFunctional(J / J / V_ref * scene.weight * s.dx, comm)
    corners = PointEvaluator(scene.domain.mesh, np.array([[p.R_I * math.sin(p.theta_op), p.R_I * math.cos(p.theta_op)],
                                                          [p.R_O * math.sin(p.theta_op), p.R_O * math.cos(p.theta_op)]]))
    sweep = []
    for frac in np.linspace(0.0, 1.0, 11):
        check_interrupt(comm)
        scene.rim_load.value = frac
        if frac > 0:
            forward(scene)
        else:
            s.w.x.array[:] = 0.0
        c = corners(s.displacement_components())
        sweep.append({"p_hat": frac * p.p_hat, "thickness_fe": float(p.thickness + c[1, 0] - c[0, 0]),
                      "mass_ratio_paper_measure_fe": mass_paper(), "mass_ratio_lagrangian_fe": mass_exact(),
                      "rim_u_theta_fe": scene.rim_meridional()})
    write_csv(out / "meridian.csv", meridian, comm=comm)
    write_csv(out / "outer_surface.csv", outer_rows, comm=comm)
    write_csv(out / "thickness_profile.csv", thickness_rows, comm=comm)
    write_csv(out / "load_sweep.csv", sweep, comm=comm)
    write_meta(out, p.as_dict(), time.perf_counter() - t0, comm,
               note="mass_ratio_lagrangian_fe is exactly 1 (a Lagrangian FE moves its mass with the mesh); "
                    "mass_ratio_paper_measure_fe evaluates the paper's linearised-J measure on the FE field")
    out = result_set.commit()
    say(comm, f"forward picture: rim εg(Θ_op) FE = {meridian[-1]['eps_g_fe']:.4e}; J-based mass measure "
              f"{sweep[-1]['mass_ratio_paper_measure_fe']:.10f} → {out}")


def summary(comm: MPI.Comm = MPI.COMM_WORLD) -> dict:
    """results/unfolding/summary.json: both supports, the paper's model, the dimensional check."""
    def load(name):
        return read_json(result_path("unfolding", name, "summary.json"))

    default, clamped = load("paper"), load("clamped")
    ref = load_reference()
    try:
        model = load("paper_model")
    except FileNotFoundError:
        model = {}
    gamma = time_unit_s(EXPERIMENT["rho_kg_m3"], EXPERIMENT["R_I_m"], EXPERIMENT["mu0_Pa"])
    fit = _thickness_fit()
    ratio = EXPERIMENT["thickness_m"] / EXPERIMENT["R_I_m"]
    keep = ("t_star_polar", "t_star_radial", "t_star_polar_elastic", "relaxation_half_time", "dominant_periods",
            "mode_periods", "energy_drift", "support", "mesh", "dt", "tol", "rho_inf", "scheme", "steps",
            "rejected_steps", "tangent_assemblies", "dt_range", "wall_s", "cpu_s", "dofs")
    out = {**{k: default.get(k) for k in keep},
           "clamped": {k: clamped.get(k) for k in keep},
           "headlines": headline_accuracy(default, ref),
           "paper_model": {"t_star_polar": model.get("t_star_polar"),
                           "t_star_polar_linear_reading": model.get("t_star_polar_linear"),
                           "t_star_radial": model.get("t_star_radial"),
                           "note": "t_star_polar: the printed (164)-(165) by finite differences, N = 200 — "
                                   "ill-posed, falls without limit under refinement (0.0096 at N = 25); "
                                   "the linear (restoring) reading converges; see paper_model/summary.json"},
           "paper_reported": {"t_star_polar": PAPER["t_star_polar"], "t_star_radial": PAPER["t_star_radial"]},
           "dimensional": {"time_unit_s": gamma, "thickness_over_radius": ratio,
                           "paper_s": PAPER["dimensional_t_star_s"], "experiment_s": PAPER["experiment_t_star_s"],
                           "paper_model_s": (model.get("t_star_polar") or 0.0) * gamma or None,
                           **({"fe_s": {k: v * gamma if v is not None else None
                                        for k, v in fit["extrapolated"].items()},
                               "fe_extrapolation": fit} if fit else {"fe_s": None})}}
    write_json(result_path("unfolding", "summary.json"), out, comm)
    return out


def headline_accuracy(default: dict, ref: dict) -> dict:
    """Per headline: the default run's value, the converged reference, the default's error
    against it and how the reference was obtained."""
    fam = ref["family"]
    values = {"t_star_polar": default["t_star_polar"], "relaxation_half_time": default["relaxation_half_time"],
              "t_star_radial": default["t_star_radial"], "T1": default["mode_periods"][0],
              "rim_u_theta_forward": default["forward"]["rim_u_theta"]}
    out = {}
    for k, v in values.items():
        h = ref["headlines"][k]
        r = h["reference"]
        how = (f"Richardson extrapolation (observed order {h['observed_order']:.2f}, the last two orders agree)"
               if h["method"].startswith("Richardson") else
               "the finest level (the sequence does not show an asymptotic order; uncertainty = its last change)")
        out[k] = {"default": v, "reference": r, "error": None if v is None else v / r - 1,
                  "reference_uncertainty": h["uncertainty"] / abs(r),
                  "measured": f"against results/unfolding/reference/reference.json: {how}; {h['source']} of the "
                              f"family bump {fam['bump']:g}, (thickness × meridian × support) "
                              f"{', '.join('×'.join(str(n) for n in lv) for lv in fam['levels'][:len(h['values'])])}"
                              + (f", tol {', '.join(f'{t:g}' for t in fam['tol'])}" if k in DYNAMIC else "")}
    return out


def _thickness_fit() -> dict | None:
    """Power laws t*(h) = C h^q fitted on the thickness sweep, extrapolated to the experiment's
    h/R = 3.2e−4 (clearly an extrapolation: 60× thinner than the thinnest run)."""
    from workflows.run.output import read_csv

    path = result_path("unfolding", "sweeps", "study.csv")
    if not path.exists():
        return None
    rows = [r for r in read_csv(path) if r["parameter"] == "thickness"]
    ratio = EXPERIMENT["thickness_m"] / EXPERIMENT["R_I_m"]
    fits, extrapolated = {}, {}
    for m in ("t_star_radial", "relaxation_half_time", "T1"):
        pts = [(r["value"], r[m]) for r in rows if isinstance(r[m], float) and r[m] > 0]
        if len(pts) < 3:
            continue
        h, t = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
        q, logc = np.polyfit(h, t, 1)
        fits[m] = {"exponent": float(q), "prefactor": float(np.exp(logc)),
                   "max_rel_residual": float(np.max(np.abs(np.exp(logc + q * h) / np.exp(t) - 1)))}
        extrapolated[m] = float(np.exp(logc) * ratio**q)
    return {"fits": fits, "extrapolated": extrapolated, "h_over_R": ratio, "extrapolation": True}


def plan(argv=None):
    """The validated command line (nothing written)."""
    parser = Parser("python -m workflows.studies.unfolding", __doc__)
    parser.add_argument("study", choices=["forward", "reference", "convergence", "history", "sweeps", "summary"])
    return parser.parse(argv)


def main(argv=None) -> None:
    args = plan(argv)
    {"forward": forward_picture, "reference": reference, "convergence": convergence, "history": history,
     "sweeps": sweeps, "summary": summary}[args.study]()


if __name__ == "__main__":
    run_cli(main)
