"""Time steppers against exact solutions: SDOF oscillator, spectral radius, CFL, breathing sphere."""

from __future__ import annotations

import math

import numpy as np
import pytest
import ufl
from dolfinx import fem, mesh
from mpi4py import MPI

from parameters import ParameterError
from solvers.generalized_alpha import CentralDifference, Scheme
from workflows.shell_scene import ShellParams
from workflows.stepper_verification import (SDOF, amplification_matrix, breathing_run, exact_breathing_omega, observed_orders, sdof_run,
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
