"""The collapse: the radial oscillation (139)–(155) and the polar finite-difference problem
(163)–(169), with the collapse's mass bookkeeping."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from parameters import Range, check, check_choice, check_positive_int
from workflows.models.paper.forward import (AngularFields, ForwardState, Quadrature, gauss_panels, mass_ratios,
                                            wall_quadrature)
from workflows.models.paper.shell import (OWNER, PaperShell, READINGS, angular_b, angular_d2g, angular_dg, angular_g,
                                          radial_alpha)
from workflows.run.cli import check_interrupt


def omega_radial(shell: PaperShell, Y=None, linearised: bool = False) -> float:
    """(148)–(155) the radial frequency, ω² = 8βμ_r(1 − Y a'/a).

    Reading: (139) j_tt = μ_r(−4βj + 4βY j_Y − cot Θ j_Θ − j_ΘΘ − 2βY² j_YY) with j = A B T,
    T'' = −ω²T (T = cos ωt from (144)–(147)), (142) B = b, and (149) 2βY²a'' = −4βYa' − (K − 4β)a
    give ω² = μ_r(8β − 8βY a'/a). The printed (150) μ_r(8βY a'/a − 8β) has the opposite sign and
    would make ω² = −24βμ_r < 0. At Y_I, (127) makes Y a'/a = −2 exactly, so ω² = 24βμ_r;
    `linearised` uses (154) Y a'/a ≈ −2 − 9(Y − 1)/4, i.e. (155) ω² = 8βμ_r(3 + 9(Y − 1)/4).
    """
    Y = shell.Y_I if Y is None else Y
    if linearised:
        y_ratio = -2.0 - 9.0 / 4.0 * (Y / shell.Y_I - 1.0)
    else:
        alpha, dalpha = radial_alpha(shell, Y)
        y_ratio = Y * dalpha / alpha
    return math.sqrt(8.0 * shell.beta * shell.mu_r * (1.0 - float(y_ratio)))


def t_star_radial(shell: PaperShell) -> float:
    """The first zero of ε j(Y_I, Θ_op, t̂) ∝ cos ωt̂: t̂* = π/(2ω), ω at Y_I."""
    return math.pi / (2.0 * omega_radial(shell))


def radial_rim(state: ForwardState, t):
    """Fig 15: ε j(Y_I, Θ_op, t̂) = ε a(Y_I) b(Θ_op) cos ωt̂ (j = A B T, A = a/T(0), B = b)."""
    s = state.shell
    return s.p_hat * state.f(s.Y_I, s.theta_op)[0] * np.cos(omega_radial(s) * np.asarray(t, dtype=float))


# --------------------------------------------------------------------------- polar collapse


@dataclass(frozen=True)
class PolarGrid:
    """Uniform grid Θ_i = Θ_s + iΔ, i = 0..N; the unknowns are u_1..u_N (u_0 = 0 by (167)).

    Several grids of the same N stack as rows (theta of shape (runs, N + 1), delta of shape
    (runs, 1)): every operation below is elementwise along the last axis."""

    theta: np.ndarray          # all N + 1 nodes
    delta: float | np.ndarray

    @property
    def inner(self) -> np.ndarray:
        return self.theta[..., 1:]

    # the operator's trigonometric factors at the unknown nodes, computed once per grid: a run
    # evaluates the operator ~10^4 times on a few hundred nodes, where numpy's per-call cost rules
    @cached_property
    def sin(self) -> np.ndarray:
        return np.sin(self.inner)

    @cached_property
    def cos(self) -> np.ndarray:
        return np.cos(self.inner)

    @cached_property
    def tan(self) -> np.ndarray:
        return np.tan(self.inner)

    @cached_property
    def sin_sq(self) -> np.ndarray:
        return self.sin**2

    @cached_property
    def h_curvature(self) -> np.ndarray:
        """The factor of u in h'' = (u/sin Θ)''."""
        s, c = self.sin, self.cos
        return 1 / s + 2 * c**2 / s**3


def polar_grid(shell: PaperShell, n_theta: int) -> PolarGrid:
    n = check_positive_int("n_theta", n_theta, OWNER, minimum=4)
    theta = np.linspace(shell.theta_s, shell.theta_op, n + 1)
    return PolarGrid(theta, float(theta[1] - theta[0]))


def _u_derivatives(u, delta):
    """Central u', u'' at the unknown nodes: u_0 = 0 (167) and the ghost u_{N+1} = u_{N−1}, since
    (166) h' + h cot Θ = (h sin Θ)'/sin Θ = 0 is u' = 0 at Θ_op."""
    padded = np.empty(u.shape[:-1] + (u.shape[-1] + 2,))
    padded[..., 0], padded[..., 1:-1], padded[..., -1] = 0.0, u, u[..., -2]
    after, before = padded[..., 2:], padded[..., :-2]
    return (after - before) / (2 * delta), (after - 2 * u + before) / delta**2


def _h_from_u(u, du, d2u, grid: PolarGrid):
    """h = u/sin Θ and its first two derivatives by the product rule (exact given u, u', u'')."""
    s, c, s_sq = grid.sin, grid.cos, grid.sin_sq
    h = u / s
    dh = du / s - u * c / s_sq
    d2h = d2u / s - 2 * du * c / s_sq + u * grid.h_curvature
    return h, dh, d2h


def polar_acceleration(u, grid: PolarGrid, reading: str, c_sq: float):
    """u_tt for u = h sin Θ, with c² = 2βμ_r/Y².

    printed — (164)/(165) as extracted: Y² h_tt = μ_r(−2β|h''| − 2β|h' cot Θ| − 2β h csc² Θ) ((165)
        drops the 2β and the prime of the middle term; (164) has them). Every term decelerates, so
        where h'' > 0 the equation is a backward wave equation: ill-posed (Hadamard).
    linear — the forward operator (113) with the restoring sign, Y² h_tt = 2βμ_r(h'' + h' cot Θ −
        h csc² Θ) = 2βμ_r (h' + h cot Θ)'; in u it is u_tt = c²(u'' − cot Θ u'). (The variant
        −2βμ_r(h'' + h' cot Θ + h csc² Θ) has h_tt = −c²h'': ill-posed as well.)
    Working with u = h sin Θ (smooth: u(Θ, 0) = (cos Θ_s − cos Θ)/(2β)) instead of h ∝ 1/sin Θ,
    which is nearly singular at the rim (π − Θ_op = π/36), removes a resolution error that otherwise
    dominates: central differences in h are still 4 % low on the linear t̂* at N = 1600 (in u: 1e-5).
    """
    du, d2u = _u_derivatives(u, grid.delta)
    if reading == "linear":
        return c_sq * (d2u - du / grid.tan)
    h, dh, d2h = _h_from_u(u, du, d2u, grid)
    return -c_sq * grid.sin * (np.abs(d2h) + np.abs(dh / grid.tan) + h / grid.sin_sq)


def polar_time_step(grid: PolarGrid, c_sq: float, cfl: float) -> float:
    """Leapfrog step cfl·2/√λ, λ a Gershgorin bound on the Jacobian of the printed operator in u,
    c²(4/Δ² + 3|cot|/Δ + 1 + 3cot² + csc²), which also bounds the linear one (c²(4/Δ² + |cot|/Δ))."""
    theta = grid.inner
    if theta.ndim > 1:
        raise ValueError("polar_time_step takes one grid")
    cot = np.abs(1 / np.tan(theta))
    lam = c_sq * (4 / grid.delta**2 + 3 * cot.max() / grid.delta + 1 + 3 * (cot**2).max()
                  + (1 / np.sin(theta) ** 2).max())
    return cfl * 2.0 / math.sqrt(lam)


def polar_initial_u(shell: PaperShell, grid: PolarGrid):
    """(168)–(169): h(Θ, 0) = g(Θ), h_t = 0; u = g sin Θ = (cos Θ_s − cos Θ)/(2β).

    Note g does not satisfy the collapse condition (166): g' + g cot Θ_op = 1/(2β). The jump is the
    released load; the discrete ghost condition turns it into a boundary impulse at t = 0+.
    """
    return (math.cos(shell.theta_s) - np.cos(grid.inner)) / (2.0 * shell.beta)


@dataclass(frozen=True)
class PolarCollapse:
    """One finite-difference run of the polar collapse."""

    reading: str
    n_theta: int
    Y: float
    dt: float
    t_star: float | None          # first zero of h(Θ_op, t̂) (linear interpolation between steps)
    times: np.ndarray             # every step
    h_rim: np.ndarray             # h(Θ_op, t̂) at every step
    snapshot_times: np.ndarray
    snapshots: np.ndarray         # h on all N + 1 nodes (h(Θ_s) = 0) at snapshot_times
    h_end: np.ndarray             # h on all nodes at the last step
    theta: np.ndarray


def integrate_polar(shell: PaperShell, n_theta: int = 200, reading: str = "printed", y_choice: str = "mid",
                    cfl: float = 0.05, t_end: float | None = None, n_snapshots: int = 0,
                    perturbation: float = 0.0) -> PolarCollapse:
    """Method of lines + velocity Verlet (explicit, second order, symplectic for the linear reading).

    Without `t_end` the run stops at the first zero of h(Θ_op, t̂) (error past 40 wave transits);
    with it, it runs to t_end (landing on it exactly) and records `n_snapshots` equally spaced
    fields. `perturbation` adds amplitude·(−1)^i to h(Θ_i, 0) (the Hadamard test).
    """
    check_choice("reading", reading, READINGS, OWNER)
    check("cfl", cfl, Range(0.0, 1.0, False, True), OWNER)
    grid = polar_grid(shell, n_theta)
    Y = shell.Y_value(y_choice)
    c_sq = 2.0 * shell.beta * shell.mu_r / Y**2
    dt = polar_time_step(grid, c_sq, cfl)
    if t_end is not None:
        check("t_end", t_end, Range.positive(), OWNER)
        n_steps = max(1, math.ceil(t_end / dt))
        dt = t_end / n_steps
    else:
        transit = (shell.theta_op - shell.theta_s) / math.sqrt(c_sq)
        n_steps = math.ceil(40 * transit / dt)
    record = set(np.linspace(0, n_steps, n_snapshots).round().astype(int)) if n_snapshots else set()
    s = np.sin(grid.inner)
    u = polar_initial_u(shell, grid) + perturbation * (-1.0) ** np.arange(len(s)) * s
    v = np.zeros_like(u)
    a = polar_acceleration(u, grid, reading, c_sq)
    rim, snap_t, snaps, t_star = [u[-1] / s[-1]], [], [], None
    for k in range(n_steps + 1):
        if k % 2000 == 0:
            check_interrupt()
        if k in record:
            snap_t.append(k * dt)
            snaps.append(np.concatenate([[0.0], u / s]))
        if k == n_steps:
            break
        v += 0.5 * dt * a
        u = u + dt * v
        a = polar_acceleration(u, grid, reading, c_sq)
        v += 0.5 * dt * a
        rim.append(u[-1] / s[-1])
        if t_star is None and rim[-2] > 0.0 >= rim[-1]:
            t_star = float((k + rim[-2] / (rim[-2] - rim[-1])) * dt)
            if t_end is None:
                break
    if t_end is None and t_star is None:
        raise RuntimeError(f"polar collapse ({reading}, N = {n_theta}): no zero of h(Θ_op) "
                           f"within {n_steps * dt:.3g}")
    return PolarCollapse(reading, int(n_theta), Y, dt, t_star, np.arange(len(rim)) * dt, np.array(rim),
                         np.array(snap_t), np.array(snaps).reshape(len(snaps), len(grid.theta)),
                         np.concatenate([[0.0], u / s]), grid.theta)


def t_star_polar(shell: PaperShell, n_theta: int = 200, reading: str = "printed", y_choice: str = "mid",
                 cfl: float = 0.05) -> float:
    """The collapse time t̂*: the first zero of h(Θ_op, t̂)."""
    return integrate_polar(shell, n_theta, reading, y_choice, cfl).t_star


def t_stars_polar(shells: list[PaperShell], n_theta: int = 200, reading: str = "printed",
                  y_choices: list[str] | str = "mid", cfls: list[float] | float = 0.05) -> list[float]:
    """t̂* of several runs of one grid size at once (a parameter sweep): the runs of
    `t_star_polar` stacked as the rows of one array and stepped together, each row with its own
    grid, c², Δt and step budget. Every row's arithmetic is its own run's, operation for
    operation, so each t̂* equals `t_star_polar`'s to the bit; numpy's per-call cost, which rules
    a run on a few hundred nodes, is paid once per step for all the rows."""
    check_choice("reading", reading, READINGS, OWNER)
    k = len(shells)
    y_choices = [y_choices] * k if isinstance(y_choices, str) else list(y_choices)
    cfls = [cfls] * k if isinstance(cfls, (int, float)) else list(cfls)
    if not k or len(y_choices) != k or len(cfls) != k:
        raise ValueError("t_stars_polar: one y_choice and one cfl per shell (or one for all)")
    grids, c_sq, dt, budget = [], [], [], []
    for sh, ych, cfl in zip(shells, y_choices, cfls, strict=True):
        check("cfl", cfl, Range(0.0, 1.0, False, True), OWNER)
        g = polar_grid(sh, n_theta)
        c = 2.0 * sh.beta * sh.mu_r / sh.Y_value(ych) ** 2
        grids.append(g)
        c_sq.append(c)
        dt.append(polar_time_step(g, c, cfl))
        transit = (sh.theta_op - sh.theta_s) / math.sqrt(c)
        budget.append(math.ceil(40 * transit / dt[-1]))
    grid = PolarGrid(np.stack([g.theta for g in grids]), np.array([[g.delta] for g in grids]))
    col = lambda values: np.array(values, dtype=float)[:, None]     # noqa: E731
    c_col, dt_col, dt_row = col(c_sq), col(dt), np.array(dt)
    s = grid.sin
    u = np.stack([polar_initial_u(sh, g) for sh, g in zip(shells, grids, strict=True)])
    v = np.zeros_like(u)
    a = polar_acceleration(u, grid, reading, c_col)
    rim_before = u[:, -1] / s[:, -1]
    t_star = np.full(k, np.nan)
    for step in range(max(budget)):
        if step % 2000 == 0:
            check_interrupt()
        v += 0.5 * dt_col * a
        u = u + dt_col * v
        a = polar_acceleration(u, grid, reading, c_col)
        v += 0.5 * dt_col * a
        rim = u[:, -1] / s[:, -1]
        crossed = np.isnan(t_star) & (rim_before > 0.0) & (rim <= 0.0) & (step < np.array(budget))
        for i in np.flatnonzero(crossed):
            t_star[i] = float((step + rim_before[i] / (rim_before[i] - rim[i])) * dt_row[i])
        if not np.isnan(t_star).any():
            break
        rim_before = rim
    missing = np.flatnonzero(np.isnan(t_star))
    if missing.size:
        raise RuntimeError(f"polar collapse ({reading}, N = {n_theta}): no zero of h(Θ_op) within the "
                           f"step budget for the runs {missing.tolist()}")
    return [float(t) for t in t_star]


def rim_oscillator_estimate(shell: PaperShell, y_choice: str = "mid") -> float:
    """π/2 · √(g/|h_tt|) at Θ_op with the printed right-hand side evaluated on g at t̂ = 0 — the time
    scale of the printed equation's initial rim deceleration (ignores the release impulse)."""
    th = shell.theta_op
    g, dg, d2g = (float(fn(shell, th)) for fn in (angular_g, angular_dg, angular_d2g))
    c_sq = 2.0 * shell.beta * shell.mu_r / shell.Y_value(y_choice) ** 2
    acc = c_sq * (abs(d2g) + abs(dg / math.tan(th)) + g / math.sin(th) ** 2)
    return 0.5 * math.pi * math.sqrt(g / acc)


def hadamard_amplification(shell: PaperShell, n_theta: int, reading: str, t_probe: float,
                           amplitude: float = 1e-12, y_choice: str = "mid", cfl: float = 0.05) -> float:
    """max|δh(t_probe)|/|δh(0)| for a grid-scale perturbation of h(Θ, 0): O(1) for a well-posed
    problem, growing like e^(2c t/Δ) with N where the printed equation is a backward wave equation."""
    base, pert = (integrate_polar(shell, n_theta, reading, y_choice, cfl, t_end=t_probe, perturbation=p)
                  for p in (0.0, amplitude))
    return float(np.max(np.abs(pert.h_end - base.h_end)) / amplitude)


def collapse_quadrature(shell: PaperShell, theta_grid) -> Quadrature:
    """The cap's Gauss nodes plus the polar FD grid (trapezoid weights) for masses during the collapse."""
    Y, wY = wall_quadrature(shell)
    tc, wc = gauss_panels(0.0, shell.theta_s, 2)
    wg = np.full(len(theta_grid), theta_grid[1] - theta_grid[0])
    wg[[0, -1]] *= 0.5
    theta = np.concatenate([tc, theta_grid])
    return Quadrature(Y, wY, theta, np.concatenate([wc, wg]) * np.sin(theta))


def collapse_mass(state: ForwardState, run: PolarCollapse) -> list[dict]:
    """Fig 14: m/m0 along the collapse, with f → f cos ωt̂ (radial) and g → h(Θ, t̂) (polar).

    h' from the snapshot by second-order differences (np.gradient), not from the collapse
    condition, so that t̂ = 0 is the loaded forward state.
    """
    shell = state.shell
    quad = collapse_quadrature(shell, run.theta)
    n_cap = len(quad.theta) - len(run.theta)
    b = angular_b(shell, quad.theta)[0]
    omega = omega_radial(shell)
    rows = []
    for t, h in zip(run.snapshot_times, run.snapshots, strict=True):
        g = np.concatenate([np.zeros(n_cap), h])
        dg = np.concatenate([np.zeros(n_cap), np.gradient(h, run.theta, edge_order=2)])
        m = mass_ratios(shell, state.c2, quad, AngularFields(b, g, dg), math.cos(omega * t), state.c1_over_c2)
        rows.append({"t_hat": float(t), "m_over_m0_current_element": m["current_element"],
                     "m_over_m0_reference_element": m["reference_element"]})
    return rows
