"""Scene U, the paper's own asymptotic model (workflows.models.paper): each piece against its equation."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from parameters import ParameterError
from workflows.models import paper as pm

SHELL = pm.PaperShell()
THETA = np.linspace(SHELL.theta_s + 0.05, SHELL.theta_op - 0.01, 25)


def _central(fn, x, h=1e-6):
    return (fn(x + h) - fn(x - h)) / (2 * h)


def test_g_solves_its_ode_and_boundary_condition():
    g = functools.partial(pm.angular_g, SHELL)
    # (114)–(115) g' + g cot Θ = 1/(2β), with g' by differences (not the closed-form angular_dg)
    dg = _central(g, THETA)
    assert dg + g(THETA) / np.tan(THETA) == pytest.approx(SHELL.kappa, rel=1e-6)
    assert pm.angular_dg(SHELL, THETA) == pytest.approx(dg, rel=1e-6)
    # (113) g'' + g' cot Θ − g csc² Θ = 0, relative to the size of its terms
    d2 = pm.angular_d2g(SHELL, THETA)
    assert d2 == pytest.approx(_central(functools.partial(pm.angular_dg, SHELL), THETA), rel=1e-6)
    resid = d2 + pm.angular_dg(SHELL, THETA) / np.tan(THETA) - g(THETA) / np.sin(THETA) ** 2
    assert np.max(np.abs(resid) / np.abs(d2)) < 1e-12
    assert g(SHELL.theta_s) == pytest.approx(0.0, abs=1e-15)                # (110)
    assert np.all(g(np.linspace(0.0, SHELL.theta_s, 5)[:-1]) == 0.0)        # purely radial cap
    assert np.all(g(THETA) > 0)


def test_b_satisfies_its_ode_and_initial_conditions():
    b0, db0 = pm.angular_b(SHELL, SHELL.theta_s)
    assert b0 == pytest.approx(1.0, abs=1e-14) and db0 == pytest.approx(0.0, abs=1e-14)
    b, db = pm.angular_b(SHELL, THETA)
    assert db == pytest.approx(_central(lambda t: pm.angular_b(SHELL, t)[0], THETA), rel=1e-6)
    d2b = _central(lambda t: pm.angular_b(SHELL, t)[1], THETA)
    resid = d2b + db / np.tan(THETA) - SHELL.K * b                           # (122)
    assert np.max(np.abs(resid) / (SHELL.K * b)) < 1e-6
    # growth like e^(√K Θ): the radial field is a rim boundary layer
    assert pm.angular_b(SHELL, SHELL.theta_op)[0] > 1e12
    assert pm.angular_b(SHELL, 0.01)[0] == 1.0


def test_a_satisfies_bc127_at_the_inner_radius_and_eq152():
    assert pm.bc127_residual(SHELL, SHELL.Y_I) == pytest.approx(0.0, abs=1e-15)
    # the printed (129) c1 = −c2/3 violates (127): the reason for reading −2/3
    assert pm.bc127_residual(SHELL, SHELL.Y_I, pm.C1_OVER_C2_PRINTED_129) == pytest.approx(0.5)
    Y = np.linspace(1.0, 1.1, 11)
    alpha, dalpha = pm.radial_alpha(SHELL, Y)
    L = np.log(Y)
    assert dalpha / alpha == pytest.approx((8 - 3 * L) / (2 * Y * (3 * L - 2)), rel=1e-12)   # (152)
    # (154) is the first-order Taylor expansion about Y_I = 1: its error is O((Y − 1)²)
    assert np.all(np.abs(Y * dalpha / alpha + 2 + 9 / 4 * (Y - 1)) <= 5 * (Y - 1) ** 2)
    # the radial half of (121) at K = 9β/2: 2Y²a'' + 4Ya' + (K − 4β)a/β = 0
    d2 = _central(lambda y: pm.radial_alpha(SHELL, y)[1], Y)
    beta = SHELL.beta
    euler = 2 * Y**2 * d2 + 4 * Y * dalpha + (SHELL.K - 4 * beta) / beta * alpha
    assert euler == pytest.approx(0.0, abs=1e-8)


@pytest.mark.parametrize("nu", [0.3, 0.49, 0.495])
def test_double_root_condition(nu):
    beta = pm.PaperShell(nu=nu).beta
    assert pm.double_root_K(beta) == pytest.approx(9 * beta / 2)
    s1, s2 = pm.indicial_roots(beta, pm.double_root_K(beta))
    assert s1 == pytest.approx(-0.5) and s2 == pytest.approx(-0.5)
    s1, s2 = pm.indicial_roots(beta, 2 * beta)
    assert abs(s1 - s2) > 0.5                                   # distinct below the double root
    for s in (s1, s2):                                          # both solve (124)
        assert s**2 + s + (2 * beta - 4 * beta) / (2 * beta) == pytest.approx(0.0, abs=1e-12)


def test_det_M_vanishes_at_zero_and_at_the_double_root():
    K2 = SHELL.K
    assert abs(pm.det_M(SHELL, 0.0)) < 1e-14
    assert abs(pm.det_M(SHELL, K2)) < 1e-14
    between = pm.det_M(SHELL, np.linspace(0.05, 0.95, 19) * K2)
    assert np.all(between.real > 1e-3) and np.allclose(between.imag, 0.0)
    # closed form for Y_I = 1: (K/(2β)) (Y_O^(s₊−1) − Y_O^(s₋−1))
    K = 0.5 * K2
    sp, sm = pm.indicial_roots(SHELL.beta, K)
    closed = K / (2 * SHELL.beta) * (SHELL.Y_O ** (sp - 1) - SHELL.Y_O ** (sm - 1))
    assert pm.det_M(SHELL, K) == pytest.approx(closed)
    assert abs(pm.det_M(SHELL, 1.1 * K2).real) < 1e-14      # complex roots: purely imaginary


def test_c2_keeps_the_mean_density_and_thins_the_rim():
    state = pm.forward_state(SHELL)
    mass = state.mass()
    assert mass["reference_element"] == pytest.approx(1.0, abs=1e-13)    # the (131) condition
    assert 0.0 < 1.0 - mass["current_element"] < 1e-4                   # O(ε²) physical mass error
    assert state.c2 < 0 and state.rim_thickness() < SHELL.Y_O - SHELL.Y_I
    quad = pm.forward_quadrature(SHELL)
    fields = pm.AngularFields.forward(SHELL, quad.theta)
    assert state.c2 == pytest.approx(pm.c2_linearised(SHELL, quad, fields), rel=1e-3)
    # the current-element reading of (131) has no root (m/m0 < 1 for every c2)
    assert not pm.lagrangian_mass_best(SHELL, quad, fields, state.c2)["has_root"]
    # without load nothing moves
    unloaded = pm.forward_state(pm.PaperShell(p_hat=0.0))
    assert unloaded.rim_thickness() == pytest.approx(SHELL.Y_O - SHELL.Y_I, abs=1e-15)


def test_radial_frequency_and_collapse_time():
    for mu_r in (1.0, 4.0):
        sh = pm.PaperShell(mu_r=mu_r)
        omega = pm.omega_radial(sh)
        assert omega**2 == pytest.approx(24 * sh.beta * mu_r, rel=1e-12)   # Y a'/a = −2 at Y_I
        assert pm.t_star_radial(sh) == pytest.approx(math.pi / (2 * omega))
        rim = pm.radial_rim(pm.ForwardState(sh, -1e-11), [0.0, pm.t_star_radial(sh)])
        assert rim[0] > 0.01 and rim[1] == pytest.approx(0.0, abs=1e-15)
    omega_linearised = pm.omega_radial(SHELL, SHELL.Y_O, linearised=True)          # (155)
    assert pm.omega_radial(SHELL, SHELL.Y_O) == pytest.approx(omega_linearised, rel=1e-3)


def test_polar_operators_act_on_g_as_the_equations_say():
    grid = pm.polar_grid(SHELL, 800)
    th = grid.inner
    u = pm.polar_initial_u(SHELL, grid)
    assert u / np.sin(th) == pytest.approx(pm.angular_g(SHELL, th), rel=1e-12)          # (168)
    c_sq = 2 * SHELL.beta
    lin = pm.polar_acceleration(u, grid, "linear", c_sq)
    # g is the loaded static state of the linear operator: no interior acceleration, and at the rim
    # the released load u' = κ sin Θ_op as the ghost-node impulse c²(−2u'/Δ + u''), u'' = κ cos Θ_op
    assert np.max(np.abs(lin[:-1])) < 1e-5 * c_sq
    kappa, rim = SHELL.kappa, th[-1]
    impulse = c_sq * kappa * (-2 * np.sin(rim) / grid.delta + np.cos(rim))
    assert lin[-1] == pytest.approx(impulse, rel=1e-4)
    # the printed right-hand side of (164), from the closed-form g, g', g''
    g, dg, d2g = (fn(SHELL, th[:-1]) for fn in (pm.angular_g, pm.angular_dg, pm.angular_d2g))
    printed = -c_sq * (np.abs(d2g) + np.abs(dg / np.tan(th[:-1])) + g / np.sin(th[:-1]) ** 2)
    acc = pm.polar_acceleration(u, grid, "printed", c_sq)[:-1] / np.sin(th[:-1])
    assert acc == pytest.approx(printed, rel=1e-4)


def test_linear_polar_collapse_converges_under_grid_refinement():
    t = [pm.t_star_polar(SHELL, n, "linear") for n in (50, 100, 200)]
    d1, d2 = t[1] - t[0], t[2] - t[1]
    assert abs(d1) / abs(d2) > 3.0                       # second order (ratio ≈ 4)
    assert abs(d2) / t[2] < 1e-3
    # the time step is resolved: halving it moves t̂* far less than the grid does
    assert pm.t_star_polar(SHELL, 100, "linear", cfl=0.025) == pytest.approx(t[1], rel=1e-5)


def test_printed_polar_collapse_is_ill_posed():
    t50, t200 = (pm.t_star_polar(SHELL, n, "printed") for n in (50, 200))
    assert t200 < 0.85 * t50                             # no grid convergence
    probe = 0.5 * t200
    grow = {n: pm.hadamard_amplification(SHELL, n, "printed", probe) for n in (100, 400)}
    assert grow[400] > 10 * grow[100]                    # grid-scale growth: Hadamard instability
    assert pm.hadamard_amplification(SHELL, 400, "linear", probe) < 5.0


@pytest.mark.parametrize("reading", pm.READINGS)
def test_polar_collapse_time_scales_as_Y_over_sqrt_beta_mu(reading):
    t1 = pm.t_star_polar(SHELL, 40, reading)
    assert pm.t_star_polar(pm.PaperShell(mu_r=4.0), 40, reading) == pytest.approx(t1 / 2, rel=1e-9)
    ratio = pm.t_star_polar(SHELL, 40, reading, "outer") / pm.t_star_polar(SHELL, 40, reading, "inner")
    assert ratio == pytest.approx(SHELL.Y_O / SHELL.Y_I, rel=1e-9)


@pytest.mark.parametrize("reading", pm.READINGS)
def test_a_sweep_stepped_together_gives_each_run_its_own_t_star(reading):
    # rows of different grids (Θ_s), c² (μ_r, Y) and steps (cfl): each t̂* is its own run's, to the bit
    shells = [SHELL, pm.PaperShell(mu_r=2.5), pm.PaperShell(theta_s=0.3), SHELL]
    ys, cfls = ["mid", "mid", "outer", "mid"], [0.05, 0.05, 0.05, 0.025]
    alone = [pm.t_star_polar(sh, 40, reading, y, c) for sh, y, c in zip(shells, ys, cfls)]
    assert pm.t_stars_polar(shells, 40, reading, ys, cfls) == alone
    with pytest.raises(ValueError):
        pm.t_stars_polar(shells, 40, reading, ys[:2])


def test_collapse_mass_starts_from_the_forward_state():
    state = pm.forward_state(SHELL)
    run = pm.integrate_polar(SHELL, 400, "printed", t_end=0.005, n_snapshots=3)
    rows = pm.collapse_mass(state, run)
    assert [r["t_hat"] for r in rows] == pytest.approx([0.0, 0.0025, 0.005], abs=run.dt)
    # same mass deficit as the forward picture (trapezoid on the FD grid vs Gauss panels: ~0.2 %)
    deficit = 1.0 - rows[0]["m_over_m0_current_element"]
    assert deficit == pytest.approx(1.0 - state.mass()["current_element"], rel=1e-2)
    # (131) holds to quadrature accuracy (without c2 it would be off by ε/(2β) ≈ 4e-6)
    assert rows[0]["m_over_m0_reference_element"] == pytest.approx(1.0, abs=1e-7)


@pytest.mark.parametrize("kw, bad", [
    (dict(theta_s=math.pi - math.pi / 36), "theta_s"), (dict(theta_s=3.1), "theta_s"),
    (dict(theta_s=0.0), "theta_s"), (dict(Y_O=1.0), "Y_O"), (dict(Y_O=0.9), "Y_O"),
    (dict(nu=0.5), "nu"), (dict(nu=0.6), "nu"), (dict(nu=0.0), "nu"),
    (dict(mu_r=0.0), "mu_r"), (dict(p_hat=-1e-4), "p_hat"), (dict(p_hat=0.1), "p_hat"),
    (dict(theta_op=math.pi), "theta_op"), (dict(Y_I=float("nan")), "Y_I"), (dict(nu="0.49"), "nu"),
])
def test_parameter_validation_names_the_parameter(kw, bad):
    with pytest.raises(ParameterError) as info:
        pm.PaperShell(**kw)
    assert info.value.name == bad


@pytest.mark.parametrize("kw, bad", [(dict(reading="abs"), "reading"), (dict(y_choice="centre"), "y_choice"),
                                     (dict(n_theta=2), "n_theta"), (dict(cfl=1.5), "cfl")])
def test_solver_options_are_validated(kw, bad):
    with pytest.raises(ParameterError) as info:
        pm.integrate_polar(SHELL, **{"n_theta": 20, **kw})
    assert info.value.name == bad


def test_cli_rejects_bad_input_before_writing():
    with pytest.raises(ParameterError) as info:
        pm.main(["--nu", "0.5"])
    assert info.value.name == "nu"
