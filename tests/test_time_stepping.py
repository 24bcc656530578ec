"""Time steppers against exact solutions: SDOF oscillator, spectral radius, CFL, breathing sphere,
the adaptive step's error estimate, controller and rejections, the Hermite crossings."""

from __future__ import annotations

import math

import numpy as np
import pytest
import ufl
from dolfinx import fem, mesh
from mpi4py import MPI

from parameters import ParameterError
from scenes.shell import ShellParams
from solvers.generalized_alpha import CentralDifference, Scheme, StepControl, TimeStepper
from solvers.snes import SolverError
from solvers.time_series import first_crossing
from workflows.studies.stepper_verification import (SDOF, adaptive_sdof_run, amplification_matrix,
                                                    breathing_run, exact_breathing_omega, local_error_check,
                                                    observed_orders, sdof_run, sdof_stepper,
                                                    thin_shell_breathing_omega)

OMEGA = math.sqrt(SDOF["k"] / SDOF["m"])
PERIOD = 2 * math.pi / OMEGA


def test_chung_hulbert_parameters():
    s = Scheme.generalized_alpha(1.0)
    assert (s.alpha_m, s.alpha_f, s.gamma, s.beta) == pytest.approx((0.5, 0.5, 0.5, 0.25))
    s = Scheme.generalized_alpha(0.0)
    assert (s.alpha_m, s.alpha_f, s.gamma, s.beta) == pytest.approx((-1.0, 0.0, 1.5, 1.0))
    with pytest.raises(ParameterError):
        Scheme.generalized_alpha(1.2)


@pytest.mark.parametrize("rho_inf", [1.0, 0.8, 0.5])
def test_second_order_in_dt(rho_inf):
    _, orders = observed_orders(Scheme.generalized_alpha(rho_inf), steps=(40, 80, 160))
    assert min(orders) >= 1.9, orders


def test_backward_euler_is_first_order_and_dissipative():
    errs, orders = observed_orders(Scheme.backward_euler(), periods=0.25, steps=(200, 400, 800))
    assert orders[-1] == pytest.approx(1.0, abs=0.1)
    r = sdof_run(Scheme.backward_euler(), PERIOD / 20, 5 * PERIOD)
    assert np.max(np.abs(r["u"][-40:])) < 0.5 * SDOF["u0"]   # visibly decayed after 5 periods


def test_energy_is_conserved_without_dissipation():
    r = sdof_run(Scheme.generalized_alpha(1.0), PERIOD / 40, 10 * PERIOD)
    assert r["energy_drift"] <= 1e-5
    assert sdof_run(Scheme.generalized_alpha(0.5), PERIOD / 40, 10 * PERIOD)["energy_drift"] > 1e-3


@pytest.mark.parametrize("rho_inf", [0.0, 0.5, 0.8, 1.0])
def test_high_frequency_spectral_radius_is_rho_inf(rho_inf):
    """The spectral radius of the measured one-step map at ωΔt = 10⁶ is ρ∞ (Chung–Hulbert)."""
    A = amplification_matrix(Scheme.generalized_alpha(rho_inf), 1e6)
    assert np.max(np.abs(np.linalg.eigvals(A))) == pytest.approx(rho_inf, abs=2e-3)


def _explicit(dt, steps):
    msh = mesh.create_unit_interval(MPI.COMM_SELF, 1)
    V = fem.functionspace(msh, ("DG", 0))
    w = fem.Function(V)
    v = ufl.TestFunction(V)
    cd = CentralDifference(w, lambda wa, we: SDOF["k"] * wa * v * ufl.dx, lambda a, dw: SDOF["m"] * a * dw * ufl.dx,
                           [], dt)
    cd.set_initial_state(np.array([1.0]))
    amp = 0.0
    for _ in range(steps):
        cd.step()
        amp = max(amp, abs(w.x.array[0]))
    return amp


def test_central_differences_blow_up_just_above_the_critical_step():
    dt_crit = 2.0 / OMEGA
    assert _explicit(0.98 * dt_crit, 400) < 10.0
    assert _explicit(1.02 * dt_crit, 400) > 1e3


def test_breathing_period_of_a_closed_thin_sphere():
    params = ShellParams(thickness=0.02, nu=0.49, n_thickness=2, n_meridian=64)
    r = breathing_run(params, periods=2.0, steps_per_period=80)
    T_thin = 2 * math.pi / thin_shell_breathing_omega(params)
    T_exact = 2 * math.pi / exact_breathing_omega(params)
    assert r["period"] == pytest.approx(T_thin, rel=5e-3)     # the tolerance
    assert r["period"] == pytest.approx(T_exact, rel=1e-3)    # Newmark period elongation ≈ 5e-4 here
    assert T_thin == pytest.approx(T_exact, rel=5e-4)         # thin-shell theory holds at h/R = 0.02


# --- the adaptive step -----------------------------------------------------------------------
@pytest.mark.parametrize("scheme", [Scheme.generalized_alpha(0.8), Scheme.generalized_alpha(0.0), Scheme.newmark()])
def test_error_estimate_is_the_local_error(scheme):
    """One step from the exact state: the true local error of u falls as Δt³ and the estimate
    C Δt² (a_{n+1} − a_n) tends to it (C = β + (α_m − α_f)/2 − 1/6)."""
    rows = local_error_check(scheme, dts=(0.1, 0.05, 0.025))
    errs = [r["true_local_error"] for r in rows]
    orders = np.diff(np.log(errs)) / np.log(0.5)
    assert orders[-1] == pytest.approx(3.0, abs=0.1)
    ratios = [r["estimate"] / r["true_local_error"] for r in rows]
    assert abs(ratios[-1] - 1) < 0.03 and abs(ratios[-1] - 1) < abs(ratios[0] - 1)


def test_adaptive_global_error_follows_the_tolerance():
    """Local error held at tol ∝ Δt³ gives a global error ∝ Δt² ∝ tol^(2/3)."""
    errs = [adaptive_sdof_run(Scheme.generalized_alpha(0.8), tol, 4 * PERIOD)["max_error"] for tol in (1e-4, 1e-5, 1e-6)]
    orders = np.diff(np.log(errs)) / np.log(0.1)
    assert orders == pytest.approx([2 / 3, 2 / 3], abs=0.08)


def test_a_step_too_large_is_rejected_and_repeated():
    """A first step of a whole period is rejected; the accepted one meets the tolerance."""
    st = sdof_stepper(Scheme.generalized_alpha(0.8), None, control=StepControl(tol=1e-6, dt_initial=PERIOD))
    st.set_initial_state(np.array([1.0]), None)
    report = st.step()
    assert report.rejected >= 1 and report.dt < PERIOD / 4
    assert report.error <= 1.0
    exact = math.cos(OMEGA * report.t)
    assert abs(st.w.x.array[0] - exact) < 1e-4
    st.destroy()


def test_a_failed_newton_solve_shrinks_the_step_until_dt_min():
    """Newton held to one iteration below round-off never converges: each failure shrinks Δt,
    and below dt_min the run stops loudly."""
    control = StepControl(tol=1e-3, dt_initial=0.1, dt_min=1e-4)
    msh = mesh.create_unit_interval(MPI.COMM_SELF, 1)
    V = fem.functionspace(msh, ("DG", 0))
    w = fem.Function(V)
    v = ufl.TestFunction(V)
    # a stiffening spring, so that one Newton iteration leaves a residual
    st = TimeStepper(w, lambda wa, we: (4 * wa + 50 * wa**3) * v * ufl.dx, lambda a, dw: a * dw * ufl.dx, [],
                     Scheme.generalized_alpha(0.8), None, prefix="failing_", control=control,
                     options={"snes_max_it": 1, "snes_rtol": 1e-15, "snes_atol": 0.0, "snes_stol": 0.0})
    st.set_initial_state(np.array([1.0]), None)
    with pytest.raises(SolverError, match="dt_min"):
        st.step()
    assert st.rejections >= 5 and st.step_count == 0
    st.destroy()


def test_hermite_crossing_is_fourth_order_and_sees_a_dip_between_samples():
    t = np.linspace(0.1, 2.1, 9)       # 4 samples per half period, none at the crossing
    y, v = np.cos(np.pi * t), -np.pi * np.sin(np.pi * t)
    assert abs(first_crossing(t, y, 0.0, v) - 0.5) < 2e-4
    assert abs(first_crossing(t, y, 0.0) - 0.5) > 1e-3   # the linear one is off by more
    # a parabola dipping below zero between two positive samples: a crossing
    tt = np.array([0.0, 1.0])
    assert first_crossing(tt, np.array([0.1, 0.1]), 0.0, np.array([-1.0, 1.0])) == pytest.approx(0.1127, abs=1e-3)
    assert first_crossing(tt, np.array([0.1, 0.1])) is None


def _sdof_central_difference(dt: float) -> CentralDifference:
    msh = mesh.create_unit_interval(MPI.COMM_SELF, 1)
    V = fem.functionspace(msh, ("DG", 0))
    w, v = fem.Function(V), ufl.TestFunction(V)
    return CentralDifference(w, lambda wa, we: SDOF["k"] * wa * v * ufl.dx, lambda a, dw: SDOF["m"] * a * dw * ufl.dx,
                             [], dt)


@pytest.mark.parametrize("kind", ["generalized_alpha", "adaptive", "central_difference"])
def test_every_stepper_continues_exactly_from_its_snapshot(kind):
    """A stepper owns its state: after snapshot() → 7 more steps → restore(), the same 7 steps
    repeat bit for bit, and every step() answers with a StepReport."""
    from solvers.generalized_alpha import StepReport

    dt = PERIOD / 40
    if kind == "central_difference":
        st = _sdof_central_difference(dt)
        st.set_initial_state(np.array([1.0]))
    else:
        control = StepControl(tol=1e-5, dt_initial=dt / 4) if kind == "adaptive" else None
        st = sdof_stepper(Scheme.generalized_alpha(0.8), None if control else dt, control=control)
        st.set_initial_state(np.array([1.0]))
    for _ in range(5):
        assert isinstance(st.step(), StepReport)
    arrays, scalars = st.snapshot()
    arrays = {k: np.array(v) for k, v in arrays.items()}
    first = [(st.step().dt, st.t, float(st.w.x.array[0])) for _ in range(7)]
    st.restore(arrays, scalars)
    again = [(st.step().dt, st.t, float(st.w.x.array[0])) for _ in range(7)]
    assert again == first


def test_fft_periods_are_the_signals_not_the_windows():
    """A sinusoid of period 0.6 on a drift, sampled unevenly over 14.7 (the paper run's length):
    its period comes first, within the spectrum's resolution (a bin: 0.6² / 14.7), and no
    "period" as long as the window (the drift fills the lowest bin) is reported."""
    from solvers.time_series import fft_periods

    rng = np.random.default_rng(1)
    t = np.sort(np.concatenate([[0.0, 14.7], rng.uniform(0.0, 14.7, 3000)]))
    y = 0.3 * t + np.sin(2 * np.pi * t / 0.6)
    periods = fft_periods(t, y)
    assert periods[0] == pytest.approx(0.6, abs=0.6**2 / 14.7)
    assert all(p <= 14.7 / 2 for p in periods)
