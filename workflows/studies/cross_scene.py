"""Cross-scene studies: model fidelity against cost, stability where methods fail, material
sensitivity of the domes.

    python -m workflows.studies.cross_scene fidelity    # unfolding: full Newton / frozen tangent / linearised, modal superposition
    python -m workflows.studies.cross_scene stability   # integrators on the released shell and the SDOF oscillator
    python -m workflows.studies.cross_scene ogden       # P_cr across second-order Ogden sets with μ0 = 48 kPa

Each writes results/studies/<name>/ with its meta.json.
"""

from __future__ import annotations

import math
import time

import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI

from scenes.dome import SPECIMENS, DomeParams, DomeScene
from scenes.dome_path import critical_points
from scenes.shell import ShellParams, ShellScene
from scenes.shell import RimSignals
from solvers.generalized_alpha import CentralDifference, Scheme, TimeStepper
from solvers.modes import modal_participation, natural_modes
from solvers.time_series import first_crossing
from workflows.run.cli import Parser, check_interrupt, run_cli, say
from workflows.run.output import begin_set, write_csv, write_json
from workflows.run.provenance import write_meta
from workflows.studies.stepper_verification import SDOF
from workflows.studies.unfolding import DYNAMIC, default_run, load_reference
from workflows.unfolding import CollapseSettings, collapse_newton, loaded_shell, series_crossing

# Second-order Ogden sets (ABAQUS form, thesis eq. 2.27), μ_k as weights rescaled to μ0 = 48 kPa:
# the thesis' fitted values are lost, so these span plausible silicone behaviour.
OGDEN_SETS = {
    "neo-Hookean (α = 2, 2)": {"mu": (0.5, 0.5), "alpha": (2.0, 2.0)},
    "stiffening (α = 1.3, 5)": {"mu": (0.97, 0.03), "alpha": (1.3, 5.0)},
    "strongly stiffening (α = 3, 8)": {"mu": (0.9, 0.1), "alpha": (3.0, 8.0)},
    "softening (α = 1.5, −2)": {"mu": (0.8, 0.2), "alpha": (1.5, -2.0)},
    "mixed (α = 0.5, 4)": {"mu": (0.7, 0.3), "alpha": (0.5, 4.0)},
}


def _signals(scene: ShellScene):
    return lambda: (scene.rim_meridional(), scene.rim_radial_inner())


def collapse_series(scene: ShellScene, residual, u0, scheme: Scheme, dt: float, t_end: float, reuse: bool,
                    dt_change: tuple[float, float] | None = None, prefix: str = "study_"):
    """Integrate the released shell at a fixed step (changed once by `dt_change` = (t, Δt); the
    stepper re-assembles a kept tangent for the new Δt): (t, rim u_Θ, rim u_R, E)."""
    s = scene.solid
    st = TimeStepper(s.w, residual, scene.inertia, scene.bcs, scheme, dt, stored_energy=scene.stored_energy,
                     prefix=prefix, options=collapse_newton(scene.comm, fixed_step=True), reuse_tangent=reuse)
    st.set_initial_state(u0, None, acceleration="solve")
    sig = _signals(scene)
    rows = [(0.0, *sig(), st.energies()["total"])]
    while st.t < t_end - 1e-12:
        if dt_change and st.t >= dt_change[0] - 1e-12 and st.dt != dt_change[1]:
            st.set_dt(dt_change[1])
        check_interrupt()
        st.step()
        rows.append((st.t, *sig(), st.energies()["total"]))
    st.destroy()
    return np.array(rows)


def adaptive_collapse(scene: ShellScene, residual, u0, settings: CollapseSettings, t_end: float, prefix: str) -> dict:
    """The released shell with the adaptive step of `settings` (as workflows.unfolding.run
    integrates it) for any residual: the collapse measures (Hermite crossings), steps, CPU time
    of the time steps (as workflows.unfolding.run's stepping_cpu_s: the stepper's step() calls)."""
    s = scene.solid
    cpu = 0.0
    st = TimeStepper(s.w, residual, scene.inertia, scene.bcs, settings.make_scheme(), None,
                     stored_energy=scene.stored_energy, prefix=prefix, options=collapse_newton(scene.comm),
                     reuse_tangent=settings.reuse_tangent, control=settings.make_control())
    st.set_initial_state(u0, None, acceleration="solve")
    signals = RimSignals(scene, st.v)
    rows = [{"t": 0.0, **signals()}]
    while st.t < t_end:
        c0 = time.process_time()
        st.step()
        cpu += time.process_time() - c0
        rows.append({"t": st.t, **signals()})
    out = {"t_star_radial": series_crossing(rows, "rim_u_R_inner"), "t_star_polar": series_crossing(rows, "rim_u_theta"),
           "relaxation_half_time": series_crossing(rows, "rim_u_theta", 0.5 * rows[0]["rim_u_theta"]),
           "steps": st.step_count, "cpu_s": cpu}
    st.destroy()
    signals.destroy()
    return out


def measures(series: np.ndarray) -> dict:
    t, uth, ur = series[:, 0], series[:, 1], series[:, 2]
    return {"t_star_radial": first_crossing(t, ur), "relaxation_half_time": first_crossing(t, uth, 0.5 * uth[0]),
            "t_star_polar": first_crossing(t, uth)}


def linearised(scene: ShellScene):
    """R(0) + K(0) u: the residual linearised about the reference state."""
    s = scene.solid
    zero = fem.Function(s.space)
    du = ufl.TrialFunction(s.space)
    J0 = ufl.replace(ufl.derivative(scene.residual, s.w, du), {s.w: zero})
    R0 = ufl.replace(scene.residual, {s.w: zero})
    return lambda wa, we: R0 + ufl.replace(J0, {du: wa})


def modal_series(scene: ShellScene, u0: np.ndarray, n: int, t_end: float) -> dict:
    """Modal superposition of the n lowest linear modes (undamped, exact in time), sampled
    finely; the collapse measures by linear crossings (the sampling is 500 per γ)."""
    s = scene.solid
    c0 = time.process_time()
    s.w.x.array[:] = 0.0
    pairs = natural_modes(scene.residual, s.w, scene.inertia, scene.bcs, n=n, prefix="fidmodes_")
    uf = fem.Function(s.space)
    uf.x.array[:] = u0
    c = modal_participation(uf, pairs, scene.inertia)
    sig = []
    for _, phi in pairs:
        s.w.x.array[:] = phi.x.array
        sig.append(_signals(scene)())
    t = np.linspace(0.0, t_end, int(500 * t_end) + 1)
    om = np.array([p[0] for p in pairs])
    sig = np.array(sig)
    cos = np.cos(np.outer(t, om)) * np.array(c)
    series = np.column_stack([t, cos @ sig[:, 0], cos @ sig[:, 1], np.zeros_like(t)])
    return {**measures(series), "steps": 0, "cpu_s": time.process_time() - c0}


def fidelity(comm: MPI.Comm = MPI.COMM_WORLD) -> None:
    """Model fidelity against cost at the default mesh and tolerance: the nonlinear model with a
    frozen tangent (the default) and with full Newton, the model linearised about the reference
    state, and modal superposition of 4–48 linear modes. Errors against the converged reference
    (results/unfolding/reference) and against the default nonlinear run (the model's own share).
    The nonlinear model with the frozen tangent at the default mesh and tolerance is the default
    run, results/unfolding/paper, read (workflows.studies.unfolding.default_run: checked to be the
    default; `adaptive_collapse` with its settings takes the same steps to the last digit), its
    CPU time that of its time steps (stepping_cpu_s, as `adaptive_collapse` measures it); the
    others run to the same end time, the default run's."""
    t0 = time.perf_counter()
    ref = load_reference()   # first: stop before any run if it is missing
    default_summary = default_run()
    result_set = begin_set("studies", "fidelity", comm=comm)
    out = result_set.path
    params = ShellParams()
    scene, u0, _ = loaded_shell(params, comm)
    scene.rim_load.value = 0.0   # released
    t_end = default_summary["t_simulated"]   # the adaptive runs: the default run's span, 10 % past t*_radial (≈ 13.3)
    t_modal = 1.1 * 13.5                      # modal superposition: sampled at 500 per γ to past t*_radial
    settings = CollapseSettings(fields_every=0)
    rows = []

    def add(label, result):
        rows.append({"model": label, **result})
        say(comm, f"  {label}: " + ", ".join(f"{k} {result[k]}" for k in DYNAMIC) + f", {result['cpu_s']:.2f} s")

    add("nonlinear, frozen tangent (default)", {**{k: default_summary[k] for k in ("t_star_radial", "t_star_polar",
                                                                                      "relaxation_half_time")},
                                                "steps": default_summary["steps"],
                                                "cpu_s": default_summary["stepping_cpu_s"]})
    add("nonlinear, full Newton", adaptive_collapse(scene, scene.residual_at, u0,
                                                    CollapseSettings(fields_every=0, reuse_tangent=False), t_end,
                                                    "fid_full_"))
    add("linearised", adaptive_collapse(scene, linearised(scene), u0, settings, t_end, "fid_lin_"))
    for n in (4, 16, 48):
        add(f"modal superposition, {n} modes (linearised)", modal_series(scene, u0, n, t_modal))
    default = rows[0]
    for r in rows:
        for k in DYNAMIC:
            r[f"{k}_model_error"] = abs(r[k] / default[k] - 1) if r[k] is not None else None
            rk = ref["headlines"][k]["reference"]
            r[f"{k}_error"] = abs(r[k] / rk - 1) if r[k] is not None else None
    write_csv(out / "study.csv", [{k: ("" if v is None else v) for k, v in r.items()} for r in rows], comm=comm)
    write_meta(out, {"shell": params.as_dict(), "collapse": settings.__dict__, "t_end": t_end, "t_end_modal": t_modal,
                     "reference": "results/unfolding/reference/reference.json",
                     "default": "results/unfolding/paper (the default run, read)"}, time.perf_counter() - t0, comm)
    out = result_set.commit()


def stability(comm: MPI.Comm = MPI.COMM_WORLD) -> None:
    t0 = time.perf_counter()
    result_set = begin_set("studies", "stability", comm=comm)
    out = result_set.path
    params = ShellParams()
    scene, u0, _ = loaded_shell(params, comm)
    scene.rim_load.value = 0.0   # released
    runs = {"Newmark (average acceleration)": (Scheme.newmark(), None),
            "Newmark, Δt 0.02 → 0.005 at t = 1": (Scheme.newmark(), (1.0, 0.005)),
            "gen-α ρ∞ = 0.8, Δt 0.02 → 0.005 at t = 1": (Scheme.generalized_alpha(0.8), (1.0, 0.005)),
            "gen-α ρ∞ = 1": (Scheme.generalized_alpha(1.0), None),
            "gen-α ρ∞ = 0.8": (Scheme.generalized_alpha(0.8), None),
            "gen-α ρ∞ = 0.5": (Scheme.generalized_alpha(0.5), None),
            "gen-α ρ∞ = 0": (Scheme.generalized_alpha(0.0), None),
            "backward Euler": (Scheme.backward_euler(), None)}
    rows = []
    for label, (scheme, change) in runs.items():
        series = collapse_series(scene, scene.residual_at, u0, scheme, 0.02, 2.0, reuse=True, dt_change=change)
        rows += [{"run": label, "t": r[0], "rim_u_theta": r[1], "rim_u_R": r[2], "energy": r[3]} for r in series]
        say(comm, f"  {label}: energy {series[0, 3]:.4e} → {series[-1, 3]:.4e}")
    # explicit central differences on the SDOF oscillator, just below and just above Δt_crit = 2/ω
    omega = math.sqrt(SDOF["k"] / SDOF["m"])
    from dolfinx import mesh as dmesh

    for factor in (0.98, 1.02):
        msh = dmesh.create_unit_interval(MPI.COMM_SELF, 1)
        V = fem.functionspace(msh, ("DG", 0))
        w = fem.Function(V)
        v = ufl.TestFunction(V)
        cd = CentralDifference(w, lambda wa, we, v=v: SDOF["k"] * wa * v * ufl.dx,
                               lambda a, dw: SDOF["m"] * a * dw * ufl.dx, [], factor * 2.0 / omega)
        cd.set_initial_state(np.array([1.0]))
        for _ in range(150):
            rows.append({"run": f"central differences, Δt = {factor:g} Δt_crit (SDOF)", "t": cd.t,
                         "rim_u_theta": float(w.x.array[0]), "rim_u_R": 0.0, "energy": 0.0})
            cd.step()
    write_csv(out / "series.csv", rows, comm=comm)
    write_meta(out, {"shell": params.as_dict(), "dt": 0.02, "sdof": SDOF}, time.perf_counter() - t0, comm)
    out = result_set.commit()


def critical_pressure(params: DomeParams, comm: MPI.Comm, prefix: str) -> dict:
    """P_cr of one dome: its arc-length path (the scene's settings, as workflows.snap_through traces
    it) up to the step past the first pressure maximum, which the follower locates as it passes it
    (solvers.continuation.extrema): the same P_cr as the whole path's (the steps up to there are
    the same ones; measured: all 15 of OGDEN_SETS × SPECIMENS to the last digit), for the third of
    the steps. Stops short of a maximum when the pole passes the base's stop depth or the path fails."""
    scene = DomeScene(params, comm)
    follower = scene.path_follower(prefix)
    depth = [0.0]

    def on_accept(record):
        depth[0] = scene.pole_depth(scene.pole_displacement()[0])
        check_interrupt()

    def stop(record):
        if any(e["of"] == "load" and e["kind"] == "max" for e in follower.state.extrema):
            return "past_p_cr"
        return "pole_below_base" if depth[0] >= params.stop_depth else None

    follower.on_accept = on_accept
    follower.start()
    ended, failure = follower.run(stop)
    crit = critical_points(follower.records(), scene.V0, follower.state.extrema if follower.cfg.locate_extrema else None)
    steps = follower.state.step
    follower.destroy()
    return {"p_cr_kPa": crit["p_cr_kPa"], "status": ended if failure is None else f"failed: {failure}", "steps": steps}


def ogden(comm: MPI.Comm = MPI.COMM_WORLD) -> None:
    t0 = time.perf_counter()
    result_set = begin_set("studies", "ogden", comm=comm)
    out = result_set.path
    rows = []
    for label, params in OGDEN_SETS.items():
        for case, g in SPECIMENS.items():
            p = DomeParams(**g, energy="ogden", energy_params=params)
            s = critical_pressure(p, comm, "ogden_")
            rows.append({"set": label, "mu_weights": str(params["mu"]), "alpha": str(params["alpha"]), "case": case,
                         "p_cr_kPa": s["p_cr_kPa"] if s["p_cr_kPa"] is not None else "", "status": s["status"],
                         "path_steps": s["steps"]})
            say(comm, f"  {label}, {case}: P_cr = {s['p_cr_kPa']} ({s['status']}, {s['steps']} steps)")
    write_csv(out / "table.csv", rows, comm=comm)
    write_json(out / "sets.json", OGDEN_SETS, comm)
    write_meta(out, {"sets": OGDEN_SETS, "mu0_Pa": 48e3}, time.perf_counter() - t0, comm)
    out = result_set.commit()


def plan(argv=None):
    """The validated command line (nothing written)."""
    parser = Parser("python -m workflows.studies.cross_scene", __doc__)
    parser.add_argument("study", choices=["fidelity", "stability", "ogden"])
    return parser.parse(argv)


def main(argv=None) -> None:
    args = plan(argv)
    {"fidelity": fidelity, "stability": stability, "ogden": ogden}[args.study]()


if __name__ == "__main__":
    run_cli(main)
