"""Verification of the time steppers (solvers/generalized_alpha.py) on problems with exact answers.

1. SDOF oscillator m ü + k u = 0 (one dof on a one-cell mesh, so the FE code path runs): the
   error against u0 cos ωt, the observed order in Δt for ρ∞ ∈ {1, 0.8, 0.5} and Newmark, backward
   Euler's first order and its amplitude decay, and the energy drift over 10 periods. The
   adaptive step's error estimate against the true local error of one step from the exact
   state (order 3 and ratio → 1), and the global error of adaptive runs against the tolerance
   (∝ tol^(2/3): local error ∝ Δt³ held at tol, global ∝ Δt²).
2. The breathing mode of a closed thin sphere (h/R = 0.02, ν = 0.49, the paper's neo-Hookean):
   the period from the FE time response against the membrane theory of thin spherical shells,
   ω₀² = 2E / (ρ R² (1 − ν)), E = 2μ(1 + ν), R the mid-surface radius (Love; e.g. Junger & Feit,
   Sound, Structures and Their Interaction, §7), and against the exact radial mode of the thick
   elastic sphere (u = A j₁(kr) + B y₁(kr), traction-free faces).

    python -m workflows.studies.stepper_verification      # → results/verification/stepper/
"""

from __future__ import annotations

import math
import time

import numpy as np
import ufl
from dolfinx import fem, mesh
from mpi4py import MPI
from scipy import optimize, special

from scenes.shell import ShellParams, ShellScene
from solvers.generalized_alpha import Scheme, StepControl, TimeStepper
from workflows.run.cli import Parser, check_interrupt, run_cli, say
from workflows.run.identity import RunIdentity
from workflows.run.output import ResultSet, result_path, write_csv, write_json
from workflows.run.provenance import write_meta

SDOF = {"m": 1.0, "k": 4.0, "u0": 1.0}


def sdof_stepper(scheme: Scheme, dt: float | None, comm: MPI.Comm = MPI.COMM_SELF,
                 control: StepControl | None = None) -> TimeStepper:
    """The SDOF oscillator m ü + k u = 0 as a one-dof FE problem with the given scheme (fixed
    step dt, or adaptive under `control`). Its tangent k + m/(βΔt²)·… does not depend on the
    state (a linear problem), so the stepper keeps it (re-assembled at each change of Δt): the
    same matrix, hence the same iterates as a tangent assembled at every iteration."""
    msh = mesh.create_unit_interval(comm, 1)
    V = fem.functionspace(msh, ("DG", 0))
    w = fem.Function(V)
    k, m = SDOF["k"], SDOF["m"]
    v = ufl.TestFunction(V)
    return TimeStepper(w, lambda wa, we: k * wa * v * ufl.dx, lambda a, dw: m * a * dw * ufl.dx, [], scheme, dt,
                       stored_energy=lambda u: 0.5 * k * u * u * ufl.dx, prefix="sdof_",
                       options={"snes_rtol": 1e-11, "snes_atol": 1e-14}, control=control, reuse_tangent=True)


def _set_state(stepper: TimeStepper, u: float, v: float, a: float, t: float = 0.0) -> None:
    """Put the SDOF stepper in the state (u, v, a) at t through its own restore()."""
    arrays, scalars = stepper.snapshot()
    arrays.update({"u_n": np.array([u]), "v_n": np.array([v]), "a_n": np.array([a])})
    stepper.restore(arrays, {**scalars, "t": t})


def amplification_matrix(scheme: Scheme, omega_dt: float) -> np.ndarray:
    """The one-step map (u, Δt v, Δt² a)_n → (…)_{n+1} of the scheme, measured column by column."""
    dt = omega_dt / math.sqrt(SDOF["k"] / SDOF["m"])
    stepper = sdof_stepper(scheme, dt)
    A = np.zeros((3, 3))
    for j in range(3):
        state = np.zeros(3)
        state[j] = 1.0
        _set_state(stepper, state[0], state[1] / dt, state[2] / dt**2)
        stepper.step()
        A[:, j] = [stepper.w.x.array[0], dt * stepper.v.x.array[0], dt**2 * stepper.a.x.array[0]]
    stepper.destroy()
    return A


def _exact(t: float) -> tuple[float, float, float]:
    """(u, u̇, ü) of the oscillator released from u0 at rest."""
    om = math.sqrt(SDOF["k"] / SDOF["m"])
    u0 = SDOF["u0"]
    return u0 * math.cos(om * t), -u0 * om * math.sin(om * t), -u0 * om**2 * math.cos(om * t)


def local_error_check(scheme: Scheme, dts=(0.2, 0.1, 0.05, 0.025), t0: float = 1.0) -> list[dict]:
    """One step from the exact state at t0 (a_n = ü(t0 + (α_m − α_f)Δt), the time at which the
    scheme's acceleration is second-order accurate): the true local error of u and the adaptive
    step's estimate C Δt² (a_{n+1} − a_n) (StepControl with a tolerance so loose that the step is
    accepted as given)."""
    rows = []
    shift = scheme.alpha_m - scheme.alpha_f
    for dt in dts:
        control = StepControl(tol=0.99, dt_initial=dt, grow=1.0, grow_min=1.0, scale=1e6)
        st = sdof_stepper(scheme, None, control=control)
        u, v, _ = _exact(t0)
        _set_state(st, u, v, _exact(t0 + shift * dt)[2], t0)
        report = st.step()
        true = float(st.w.x.array[0]) - _exact(t0 + dt)[0]
        rows.append({"dt": dt, "true_local_error": abs(true), "estimate": report.error * control.tol * control.scale,
                     "rejected": report.rejected})
        st.destroy()
    return rows


def adaptive_sdof_run(scheme: Scheme, tol: float, t_end: float, dt_initial: float = 1e-3) -> dict:
    """The oscillator from u0 at rest with adaptive steps: the max error against the exact
    solution over [0, t_end], steps and rejections."""
    control = StepControl(tol=tol, dt_initial=dt_initial)
    st = sdof_stepper(scheme, None, control=control)
    st.set_initial_state(np.array([SDOF["u0"]]), None, acceleration="solve")
    err, dts = 0.0, []
    while st.t < t_end:
        r = st.step()
        dts.append(r.dt)
        err = max(err, abs(float(st.w.x.array[0]) - _exact(st.t)[0]))
    out = {"tol": tol, "max_error": err, "steps": st.step_count, "rejected": st.rejections, "dt_mean": float(np.mean(dts))}
    st.destroy()
    return out


def sdof_run(scheme: Scheme, dt: float, t_end: float, comm: MPI.Comm = MPI.COMM_SELF) -> dict:
    """Integrate the SDOF oscillator; returns the time series and the max error against the exact."""
    stepper = sdof_stepper(scheme, dt, comm)
    w = stepper.w
    k, m = SDOF["k"], SDOF["m"]
    stepper.set_initial_state(np.array([SDOF["u0"]]), None, acceleration="solve")
    omega = math.sqrt(k / m)
    t, u, E = [0.0], [SDOF["u0"]], [stepper.energies()["total"]]
    n = int(round(t_end / dt))
    for _ in range(n):
        check_interrupt()
        stepper.step()
        t.append(stepper.t)
        u.append(float(w.x.array[0]))
        E.append(stepper.energies()["total"])
    stepper.destroy()
    t, u, E = np.array(t), np.array(u), np.array(E)
    exact = SDOF["u0"] * np.cos(omega * t)
    return {"t": t, "u": u, "E": E, "max_error": float(np.max(np.abs(u - exact))),
            "energy_drift": float(np.max(np.abs(E - E[0])) / E[0]), "omega": omega}


def observed_orders(scheme: Scheme, periods: float = 2.0, steps=(20, 40, 80, 160)) -> tuple[list, list]:
    T = 2 * math.pi / math.sqrt(SDOF["k"] / SDOF["m"])
    errs = [sdof_run(scheme, periods * T / n, periods * T)["max_error"] for n in steps]
    return errs, list(np.diff(np.log(errs)) / np.log(0.5))


def thin_shell_breathing_omega(params: ShellParams) -> float:
    """ω₀ = sqrt(2E / (ρ R² (1 − ν))), R the mid-surface radius."""
    E = 2 * params.mu_r * (1 + params.nu)
    R = params.R_I + params.thickness / 2
    return math.sqrt(2 * E / (params.rho * R**2 * (1 - params.nu)))


def exact_breathing_omega(params: ShellParams) -> float:
    """Lowest radial mode of the thick linear-elastic sphere a ≤ r ≤ b, traction free."""
    mu, nu, rho = params.mu_r, params.nu, params.rho
    lam = 2 * mu * nu / (1 - 2 * nu)
    cL = math.sqrt((lam + 2 * mu) / rho)
    a, b = params.R_I, params.R_O

    def srr(kr, r, which):
        f = special.spherical_jn if which == "j" else special.spherical_yn
        u, du = f(1, kr), f(1, kr, derivative=True)
        return (lam + 2 * mu) * du * kr / r + 2 * lam * u / r   # σ_rr / (amplitude · k) scaling aside

    def det(k):
        return srr(k * a, a, "j") * srr(k * b, b, "y") - srr(k * b, b, "j") * srr(k * a, a, "y")

    w0 = thin_shell_breathing_omega(params)
    k0 = w0 / cL
    ks = np.linspace(0.5 * k0, 1.5 * k0, 400)
    vals = [det(k) for k in ks]
    for k1, k2, v1, v2 in zip(ks, ks[1:], vals, vals[1:]):
        if v1 * v2 < 0:
            return float(optimize.brentq(det, k1, k2, xtol=1e-14) * cL)
    raise RuntimeError("no radial mode found near the thin-shell estimate")


def breathing_run(params: ShellParams, periods: float = 3.0, steps_per_period: int = 80,
                  comm: MPI.Comm = MPI.COMM_WORLD) -> dict:
    """Closed shell, small uniform initial radial velocity, Newmark (no dissipation): the period
    from the zero crossings of the mean radial displacement."""
    scene = ShellScene(params, comm, closed=True)
    s = scene.solid
    T0 = 2 * math.pi / thin_shell_breathing_omega(params)
    dt = T0 / steps_per_period
    stepper = TimeStepper(s.w, scene.residual_at, scene.inertia, scene.bcs, Scheme.newmark(), dt,
                          stored_energy=scene.stored_energy, prefix="breathe_",
                          options={"snes_rtol": 1e-9, "snes_atol": 1e-16})
    v0 = fem.Function(s.space)
    v0.interpolate(lambda x: np.vstack([np.full(x.shape[1], 1e-4), np.zeros(x.shape[1])]))  # (v_R, v_Θ)
    stepper.set_initial_state(None, v0.x.array, acceleration="zero")
    t, ur = [0.0], [scene.mean_radial()]
    while stepper.t < periods * T0:
        check_interrupt(comm)
        stepper.step()
        t.append(stepper.t)
        ur.append(scene.mean_radial())
    stepper.destroy()
    t, ur = np.array(t), np.array(ur)
    s_ = np.sign(ur[1:])
    idx = np.flatnonzero(s_[1:] * s_[:-1] < 0) + 1          # crossings after the start (u(0) = 0)
    crossings = [t[i] - ur[i] * (t[i + 1] - t[i]) / (ur[i + 1] - ur[i]) for i in idx]
    # zero crossings are half a period apart
    period = float(2 * np.mean(np.diff(crossings))) if len(crossings) >= 2 else math.nan
    return {"t": t, "mean_u_R": ur, "period": period, "dt": dt, "dofs": scene.num_dofs(), "crossings": crossings}


def plan(argv=None):
    """The command line: --help only (no options)."""
    return Parser("python -m workflows.studies.stepper_verification", __doc__).parse(argv)


def main(argv=None) -> None:
    plan(argv)
    t0 = time.perf_counter()
    comm = MPI.COMM_WORLD
    result_set = ResultSet(result_path("verification", "stepper"), RunIdentity("stepper_verification", {}), comm)
    out = result_set.path
    rows = []
    schemes = {"generalized_alpha_rho1": Scheme.generalized_alpha(1.0),
               "generalized_alpha_rho0.8": Scheme.generalized_alpha(0.8),
               "generalized_alpha_rho0.5": Scheme.generalized_alpha(0.5),
               "generalized_alpha_rho0": Scheme.generalized_alpha(0.0),
               "newmark": Scheme.newmark(), "backward_euler": Scheme.backward_euler()}
    steps = (20, 40, 80, 160)
    for name, sch in schemes.items():
        errs, orders = observed_orders(sch, steps=steps)
        for n, e in zip(steps, errs):
            rows.append({"scheme": name, "steps_per_2_periods": n, "max_error": e})
        say(comm, f"  {name}: errors {['%.2e' % e for e in errs]}, orders {['%.2f' % q for q in orders]}")
    T = 2 * math.pi / math.sqrt(SDOF["k"] / SDOF["m"])
    energy = {name: sdof_run(sch, T / 40, 10 * T)["energy_drift"] for name, sch in schemes.items()}
    traces = {name: sdof_run(schemes[name], T / 10, 4 * T) for name in ("generalized_alpha_rho1",
                                                                        "generalized_alpha_rho0.5",
                                                                        "backward_euler")}
    write_csv(out / "sdof_convergence.csv", rows, comm=comm)
    trace_rows = [{"scheme": n, "t": float(t), "u": float(u)} for n, r in traces.items() for t, u in zip(r["t"], r["u"])]
    write_csv(out / "sdof_traces.csv", trace_rows, comm=comm)
    shell = ShellParams(thickness=0.02, nu=0.49, n_thickness=2, n_meridian=96)
    b = breathing_run(shell, comm=comm)
    w_thin, w_exact = thin_shell_breathing_omega(shell), exact_breathing_omega(shell)
    breathing = {"period_fe": b["period"], "period_thin_shell": 2 * math.pi / w_thin,
                 "period_exact_thick": 2 * math.pi / w_exact,
                 "rel_error_vs_thin_shell": abs(b["period"] * w_thin / (2 * math.pi) - 1),
                 "rel_error_vs_exact": abs(b["period"] * w_exact / (2 * math.pi) - 1),
                 "formula": "membrane thin shell: omega0^2 = 2E/(rho R^2 (1-nu)), E = 2 mu (1+nu), R = mid radius",
                 "dt": b["dt"], "dofs": b["dofs"]}
    write_csv(out / "breathing.csv", [{"t": float(t), "mean_u_R": float(u)} for t, u in zip(b["t"], b["mean_u_R"])],
              comm=comm)
    orders = {}
    for name in schemes:
        errs = [r["max_error"] for r in rows if r["scheme"] == name]
        orders[name] = float(np.log(errs[-2] / errs[-1]) / np.log(2))
    ga = schemes["generalized_alpha_rho0.8"]
    local = local_error_check(ga)
    local_orders = [float(math.log(a["true_local_error"] / b["true_local_error"]) / math.log(a["dt"] / b["dt"]))
                    for a, b in zip(local, local[1:])]
    adaptive = [adaptive_sdof_run(ga, tol, 4 * T) for tol in (1e-3, 1e-4, 1e-5, 1e-6)]
    write_csv(out / "local_error.csv", local, comm=comm)
    write_csv(out / "adaptive.csv", adaptive, comm=comm)
    summary = {"sdof": SDOF, "observed_order": orders, "energy_drift_10_periods_dt_T_over_40": energy,
               "breathing": breathing,
               "error_estimate": {"scheme": "generalized_alpha_rho0.8", "local_error_order": local_orders,
                                  "estimate_over_true": [r["estimate"] / r["true_local_error"] for r in local],
                                  "adaptive_global_error_vs_tol": adaptive}}
    write_json(out / "summary.json", summary, comm)
    write_meta(out, {"sdof": SDOF, "shell": shell.as_dict()}, time.perf_counter() - t0, comm, results=summary)
    out = result_set.commit()
    say(comm, f"breathing period FE {b['period']:.5f} vs thin shell {2 * math.pi / w_thin:.5f} "
              f"({100 * breathing['rel_error_vs_thin_shell']:.3f} %) vs exact {2 * math.pi / w_exact:.5f} "
              f"({100 * breathing['rel_error_vs_exact']:.3f} %) → {out}")


if __name__ == "__main__":
    run_cli(main)
