"""Scene U: the paper's own asymptotic model of an opened spherical shell, re-implemented.

Cowley, Mulholland, Stewart & Gachagan, "Mathematical modelling of the collapse time of an
unfolding shelled microbubble", §8–§16, eqs (72)–(169), Figs 2–15 (text extracted from the PDF,
equations garbled in places; /work/shared/spec/SCENES.md, "Scene U", gives a cleaned reading).

Forward picture (quasistatic, load p̂ = ε on the rim Θ = Θ_op): y = Y + ε a(Y) b(Θ), θ = Θ + ε g(Θ)
with g from (118), b from the Legendre-type equation (122) with K = 9β/2, a from (127)–(129) and
its amplitude c2 from the mass balance (130)–(131). Collapse: the radial part oscillates as
cos ωt (139)–(155); the polar part h(Θ, t) solves the finite-difference problem (165)–(169).

Every interpretation of a garbled equation is documented where it is implemented and collected,
with the numbers it gives, under `readings` in results/unfolding/paper_model/summary.json. In short:
(129) must read −2/3 (not −1/3); (131) fixes c2 only when read with the *reference* volume element
(the current one makes it an identity); ω² = 8βμ_r(1 − Y a'/a) = 24βμ_r at Y_I, t̂*_radial = 0.065
(paper 0.09); the printed polar equation (164)–(165) is ill-posed and its finite-difference t̂*
falls without limit under refinement (0.0096 is a coarse-grid value), while its restoring linear
reading converges (to t̂* ≈ 0.53 for the default shell).

    python -m workflows.models.paper [--n-theta 200] [--cfl 0.05] [--y-choice mid]
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import asdict, dataclass, replace

import numpy as np
from mpi4py import MPI
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, minimize_scalar

from parameters import ParameterError, Range, check, check_choice, check_field_types, check_positive_int
from parameters.published import EXPERIMENT, PAPER
from workflows.run.cases import folder_for
from workflows.run.cli import (Parser, check_interrupt, integer, integer_list, real, run_cli, say,
                               validate_out, with_unit)
from workflows.run.identity import RunIdentity
from workflows.run.output import ResultSet, write_csv, write_json
from workflows.run.provenance import write_meta

OWNER = "paper_model"

# c1/c2 in a(Y) = Y^(-1/2) (c1 + c2 log(Y/Y_I)). (127) at Y_I gives Y_I^(-3/2)(3c1/2 + c2) = 0, so
# c1/c2 = −2/3; the extracted (129) prints −1/3, which violates (127) (kept to show it).
C1_OVER_C2 = -2.0 / 3.0
C1_OVER_C2_PRINTED_129 = -1.0 / 3.0

READINGS = ("printed", "linear")
Y_CHOICES = ("inner", "mid", "outer")


# --------------------------------------------------------------------------- parameters


@dataclass(frozen=True)
class PaperShell:
    """The nondimensional shell of the paper (lengths / R_I, moduli / μ0, ρ0 = 1)."""

    Y_I: float = 1.0                      # inner radius (the length unit: 1)
    Y_O: float = 1.02                     # outer radius; thickness Y_O − Y_I
    nu: float = 0.49                      # Poisson ratio; β = ν/(1 − 2ν)
    mu_r: float = 1.0                     # μ/μ0, μ0 = 20 MPa
    p_hat: float = 2e-4                   # rim load p/μ = ε
    theta_op: float = math.pi - math.pi / 36   # rim (opening) angle from the north pole
    theta_s: float = math.pi / 45         # matching boundary of the purely radial polar cap

    def __post_init__(self):
        check_field_types(self, OWNER)
        check("Y_I", self.Y_I, Range.positive(), OWNER)
        check("Y_O", self.Y_O, Range(self.Y_I, 2.0 * self.Y_I), OWNER)
        check("nu", self.nu, Range.open(0.0, 0.5), OWNER)
        check("mu_r", self.mu_r, Range.positive(), OWNER)
        # The linearisation needs ε ≪ 1; beyond 1e-3 the rim displacement (≈ 200 ε) is no longer small.
        check("p_hat", self.p_hat, Range.closed(0.0, 1e-3), OWNER)
        check("theta_op", self.theta_op, Range.open(0.0, math.pi), OWNER)
        check("theta_s", self.theta_s, Range.open(0.0, self.theta_op), OWNER)

    @property
    def beta(self) -> float:
        """β = ν/(1 − 2ν) of the compressible neo-Hookean energy (15)–(16)."""
        return self.nu / (1.0 - 2.0 * self.nu)

    @property
    def kappa(self) -> float:
        """g' + g cot Θ = 1/(2β), the large-β rim condition (115)."""
        return 0.5 / self.beta

    @property
    def K(self) -> float:
        """The separation constant of (121): the double root of (124)."""
        return double_root_K(self.beta)

    def Y_value(self, choice: str) -> float:
        """The radius used for Y in Y² h_tt (163)–(165): inner, mid-surface or outer."""
        check_choice("y_choice", choice, Y_CHOICES, OWNER)
        return {"inner": self.Y_I, "mid": 0.5 * (self.Y_I + self.Y_O), "outer": self.Y_O}[choice]


# --------------------------------------------------------------------------- forward picture


def _off_cap(shell: PaperShell, theta, fn):
    """fn(Θ) on Θ ≥ Θ_s, 0 in the purely radial cap (evaluated away from sin Θ = 0 there)."""
    theta = np.asarray(theta, dtype=float)
    main = theta >= shell.theta_s
    return np.where(main, fn(np.where(main, theta, shell.theta_op)), 0.0)


def angular_g(shell: PaperShell, theta):
    """(118) g(Θ) = (cos Θ_s − cos Θ)/(2β sin Θ) on Θ_s ≤ Θ ≤ Θ_op, and 0 in the polar cap.

    It solves (114)–(115) g' + g cot Θ = 1/(2β) with (110) g(Θ_s) = 0; the cap Θ < Θ_s is held
    purely radial (§10: θ = Θ there), so g = 0, matching g(Θ_s) = 0.
    """
    return _off_cap(shell, theta,
                    lambda t: (math.cos(shell.theta_s) - np.cos(t)) / (2 * shell.beta * np.sin(t)))


def angular_dg(shell: PaperShell, theta):
    """g'(Θ) = 1/(2β) − g cot Θ, from (114)–(115); 0 in the cap."""
    return _off_cap(shell, theta, lambda t: shell.kappa - angular_g(shell, t) / np.tan(t))


def angular_d2g(shell: PaperShell, theta):
    """g''(Θ) = −g' cot Θ + g csc² Θ: (g' + g cot Θ)' = 0, i.e. (113) g'' + g' cot Θ − g csc² Θ = 0."""
    return _off_cap(shell, theta,
                    lambda t: -angular_dg(shell, t) / np.tan(t) + angular_g(shell, t) / np.sin(t) ** 2)


def indicial_roots(beta: float, K):
    """(125): the roots s of (124) s² + s + (K − 4β)/(2β) = 0 (complex beyond the double root).

    (124) is what a(Y) = Y^s gives in the radial half of (121): 2Y²a'' + 4Ya' + (K − 4β)a/β = 0.
    """
    # 1 − 4(K − 4β)/(2β) written as (9β − 2K)/β: exactly zero at K = 9β/2 in floating point too
    disc = np.sqrt(np.asarray((9.0 * beta - 2.0 * np.asarray(K)) / beta, dtype=complex))
    return (-1.0 + disc) / 2.0, (-1.0 - disc) / 2.0


def double_root_K(beta: float) -> float:
    """K at which the discriminant (9β − 2K)/β of (124) vanishes: K = 9β/2 (§11)."""
    return 9.0 * beta / 2.0


def det_M(shell: PaperShell, K):
    """Fig 2: det of the 2×2 system that (127) 2a/Y + a' = 0 at Y_I and Y_O imposes on a = Σ c_i Y^(s_i).

    Row j, column i: (2 + s_i) Y_j^(s_i − 1). Columns ordered (s₋, s₊) so that det > 0 on
    0 < K < 9β/2, as the paper plots it; beyond 9β/2 the roots are complex and det is imaginary.
    It vanishes at K = 0 (s = −2 solves (124)) and at K = 9β/2 (equal roots, the columns coincide).
    """
    s_plus, s_minus = indicial_roots(shell.beta, K)
    col = [(2 + s) * np.array([shell.Y_I ** (s - 1), shell.Y_O ** (s - 1)]) for s in (s_minus, s_plus)]
    return col[0][0] * col[1][1] - col[1][0] * col[0][1]


def _legendre_b_solution(K: float, theta_s: float, theta_op: float):
    """Dense solution of (122) b'' + b' cot Θ − K b = 0, b(Θ_s) = 1, b'(Θ_s) = 0, on [Θ_s, Θ_op]."""
    sol = solve_ivp(lambda t, u: [u[1], K * u[0] - u[1] / math.tan(t)], (theta_s, theta_op), [1.0, 0.0],
                    method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True)
    if not sol.success:
        raise RuntimeError(f"(122) integration failed: {sol.message}")
    return sol.sol


_legendre_b_cached = functools.lru_cache(maxsize=64)(_legendre_b_solution)


def angular_b(shell: PaperShell, theta):
    """(122) b(Θ) and b'(Θ) — a conical (Legendre, degree −1/2 + i√(K − 1/4)) function, integrated
    numerically (DOP853, rtol 1e-12); b = 1, b' = 0 in the purely radial cap Θ < Θ_s.

    With K = 9β/2 it grows like e^(√K Θ): b(Θ_op) ≈ 2e13 for the default shell, so the radial
    displacement is confined to a boundary layer of width ~1/√K ≈ 0.1 rad at the rim.
    """
    theta = np.asarray(theta, dtype=float)
    sol = _legendre_b_cached(shell.K, shell.theta_s, shell.theta_op)
    vals = sol(np.clip(theta, shell.theta_s, shell.theta_op))
    main = theta >= shell.theta_s
    return np.where(main, vals[0], 1.0), np.where(main, vals[1], 0.0)


def radial_alpha(shell: PaperShell, Y, c1_over_c2: float = C1_OVER_C2):
    """(128)/(151) a(Y)/c2 = Y^(−1/2)(log(Y/Y_I) + c1/c2) and its derivative.

    The double root s = −1/2 at K = 9β/2 gives a = Y^(−1/2)(c1 + c2 log Y) (128); (127) at Y_I
    fixes c1/c2 = −2/3 (with Y_I = 1 this is a = c2 Y^(−1/2)(log Y − 2/3), and it reproduces (152)
    a'/a = (8 − 3 log Y)/(2Y(3 log Y − 2))). The printed (129) says −1/3: see C1_OVER_C2_PRINTED_129.
    """
    Y = np.asarray(Y, dtype=float)
    ell = np.log(Y / shell.Y_I) + c1_over_c2
    return ell / np.sqrt(Y), (1.0 - ell / 2.0) / Y**1.5


def bc127_residual(shell: PaperShell, Y, c1_over_c2: float = C1_OVER_C2):
    """(127) 2a/Y + a' per unit c2 (zero traction τ̂_yy at Y_I and Y_O in the large-β limit)."""
    alpha, dalpha = radial_alpha(shell, Y, c1_over_c2)
    return 2.0 * alpha / np.asarray(Y, dtype=float) + dalpha


@dataclass(frozen=True)
class Quadrature:
    """Tensor quadrature of the reference shell: weights include Y² and sin Θ (dV / 2π)."""

    Y: np.ndarray
    wY: np.ndarray
    theta: np.ndarray
    wtheta: np.ndarray


def _gauss(a: float, b: float, n_panels: int, n_points: int = 8):
    """Composite Gauss–Legendre nodes and weights on [a, b]."""
    x, w = np.polynomial.legendre.leggauss(n_points)
    edges = np.linspace(a, b, n_panels + 1)
    half = 0.5 * np.diff(edges)
    nodes = (0.5 * (edges[:-1] + edges[1:]))[:, None] + half[:, None] * x[None, :]
    return nodes.ravel(), (half[:, None] * w[None, :]).ravel()


def _y_quadrature(shell: PaperShell):
    Y, w = _gauss(shell.Y_I, shell.Y_O, 1, 10)  # a(Y) is smooth across the thin wall
    return Y, w * Y**2


def forward_quadrature(shell: PaperShell, n_panels: int = 64) -> Quadrature:
    """Gauss panels on the cap [0, Θ_s] and on [Θ_s, Θ_op] (b varies on the scale 1/√K ≈ 0.1)."""
    Y, wY = _y_quadrature(shell)
    tc, wc = _gauss(0.0, shell.theta_s, 2)
    tm, wm = _gauss(shell.theta_s, shell.theta_op, n_panels)
    theta = np.concatenate([tc, tm])
    return Quadrature(Y, wY, theta, np.concatenate([wc, wm]) * np.sin(theta))


@dataclass(frozen=True)
class AngularFields:
    """b, g and g' at the quadrature's Θ nodes (g, g' become h, h' during the collapse)."""

    b: np.ndarray
    g: np.ndarray
    dg: np.ndarray

    @staticmethod
    def forward(shell: PaperShell, theta) -> "AngularFields":
        return AngularFields(angular_b(shell, theta)[0], angular_g(shell, theta), angular_dg(shell, theta))


def _displacements(shell, c2, quad, fields, T=1.0, c1_over_c2=C1_OVER_C2):
    """f = c2 a(Y) b(Θ) T and ∂f/∂Y on the quadrature grid."""
    alpha, dalpha = radial_alpha(shell, quad.Y, c1_over_c2)
    return c2 * T * np.outer(alpha, fields.b), c2 * T * np.outer(dalpha, fields.b)


def dilatation(shell, c2, quad, fields, T=1.0, c1_over_c2=C1_OVER_C2):
    """D with (74) J ≈ 1 + εD, D = 2f/Y + ∂f/∂Y + g' + g cot Θ."""
    f, fY = _displacements(shell, c2, quad, fields, T, c1_over_c2)
    return 2.0 * f / quad.Y[:, None] + fY + (fields.dg + fields.g / np.tan(quad.theta))[None, :]


def jacobians(shell, c2, quad, fields, T=1.0, c1_over_c2=C1_OVER_C2):
    """(74) J_lin = 1 + εD and the nonlinear (66) J = (y/Y)² y_Y θ_Θ sin θ/sin Θ on the grid."""
    eps = shell.p_hat
    f, fY = _displacements(shell, c2, quad, fields, T, c1_over_c2)
    j_lin = 1.0 + eps * dilatation(shell, c2, quad, fields, T, c1_over_c2)
    eg = eps * fields.g
    sin_ratio = np.cos(eg) + np.sin(eg) / np.tan(quad.theta)          # sin(Θ + εg)/sin Θ
    j_exact = (1 + eps * f / quad.Y[:, None]) ** 2 * (1 + eps * fY) * ((1 + eps * fields.dg) * sin_ratio)
    return j_lin, j_exact


def mass_ratios(shell, c2, quad, fields, T=1.0, c1_over_c2=C1_OVER_C2) -> dict:
    """m/m0 with the density ρ_ref/J of (130), J the linearised (74), by two volume elements.

    current_element: m = ∫ ρ_ref/J_lin dV_current, dV_current = J_exact dV_ref with J_exact the
        nonlinear (66) — the physical mass of the paper's density field (1 + O(ε²));
    reference_element: (131) read literally over the reference coordinates, ∫ dV_ref/J_lin / V_ref
        — the condition that fixes c2 (see `solve_c2`).
    """
    j_lin, j_exact = jacobians(shell, c2, quad, fields, T, c1_over_c2)
    weights = np.outer(quad.wY, quad.wtheta)
    volume = weights.sum()
    return {"current_element": float((weights * j_exact / j_lin).sum() / volume),
            "reference_element": float((weights / j_lin).sum() / volume)}


def c2_linearised(shell, quad, fields, c1_over_c2=C1_OVER_C2) -> float:
    """c2 of (131) to first order in ε: ∫ D dV_ref = 0, i.e. c2 = −∫(g' + g cot Θ) / ∫(2a/Y + a')b."""
    d0 = dilatation(shell, 0.0, quad, fields, 1.0, c1_over_c2)
    phi = dilatation(shell, 1.0, quad, fields, 1.0, c1_over_c2) - d0
    weights = np.outer(quad.wY, quad.wtheta)
    return float(-(weights * d0).sum() / (weights * phi).sum())


def solve_c2(shell, quad=None, fields=None, c1_over_c2=C1_OVER_C2) -> float:
    """c2 from the mass balance (130)–(131) V_ref = ∫ dV/J, read with the reference volume element.

    Reading: with dV = dV_current = J dV_ref, (131) is the identity V_ref = V_ref (any c2: mass is
    conserved by construction in a Lagrangian description), and with J_lin in place of J it becomes
    O(ε²) and has no real root (`lagrangian_mass_best`). Over the reference coordinates,
    (1/V_ref)∫ dV_ref/J_lin = 1 ⇔ ∫ D/(1 + εD) dV_ref = 0 — the mean density is unchanged — fixes
    c2 uniquely (D is increasing in c2), depends weakly on p̂ as the paper says, and reproduces the
    paper's Figs 3, 6–8. Solved for x = c2/c2_lin by Brent's method (c2 itself is ~1e-11).
    """
    quad = forward_quadrature(shell) if quad is None else quad
    fields = AngularFields.forward(shell, quad.theta) if fields is None else fields
    c_lin = c2_linearised(shell, quad, fields, c1_over_c2)
    weights = np.outer(quad.wY, quad.wtheta)
    eps = shell.p_hat

    def residual(x):
        d = dilatation(shell, x * c_lin, quad, fields, 1.0, c1_over_c2)
        return float((weights * d / (1.0 + eps * d)).sum())

    return brentq(residual, 0.0, 2.0, xtol=1e-15, rtol=1e-14) * c_lin


def lagrangian_mass_best(shell, quad, fields, c2_scale: float, c1_over_c2=C1_OVER_C2) -> dict:
    """The direct reading of (130)–(131): m_current = ∫ (ρ_ref/J_lin) dV_current = m_ref.

    m/m0 − 1 is O(ε²) and, as a function of c2, stays negative: there is no root. Report its
    best value (the maximum over c2 within ±5 c2_scale) and where it is reached.
    """
    def deficit(x):
        return 1.0 - mass_ratios(shell, x * c2_scale, quad, fields, 1.0, c1_over_c2)["current_element"]

    best = minimize_scalar(deficit, bounds=(-5.0, 5.0), method="bounded", options={"xatol": 1e-10})
    return {"c2_at_best": float(best.x * c2_scale), "min_mass_deficit": float(best.fun),
            "deficit_at_c2_zero": deficit(0.0), "has_root": bool(best.fun <= 0.0)}


@dataclass(frozen=True)
class ForwardState:
    """The solved forward picture: y = Y + ε c2 a(Y) b(Θ), θ = Θ + ε g(Θ)."""

    shell: PaperShell
    c2: float
    c1_over_c2: float = C1_OVER_C2

    def f(self, Y, theta):
        """f(Y, Θ) and ∂f/∂Y (broadcast over Y and Θ)."""
        alpha, dalpha = radial_alpha(self.shell, Y, self.c1_over_c2)
        b = angular_b(self.shell, theta)[0]
        return self.c2 * alpha * b, self.c2 * dalpha * b

    def y(self, Y, theta):
        """(72) the current radius y = Y + εf."""
        return np.asarray(Y, dtype=float) + self.shell.p_hat * self.f(Y, theta)[0]

    def theta_current(self, theta):
        """(73) the current polar angle θ = Θ + εg."""
        return np.asarray(theta, dtype=float) + self.shell.p_hat * angular_g(self.shell, theta)

    def radial_terms(self, Y):
        """Fig 3: the radial terms (4β + 2)εf/Y + 2βε ∂f/∂Y of the rim condition (112) at Θ_op."""
        f, fY = self.f(Y, self.shell.theta_op)
        beta, eps = self.shell.beta, self.shell.p_hat
        return eps * ((4 * beta + 2) * f / np.asarray(Y, dtype=float) + 2 * beta * fY)

    def rim_thickness(self) -> float:
        """Fig 8: y(Y_O, Θ_op) − y(Y_I, Θ_op)."""
        s = self.shell
        return float(self.y(s.Y_O, s.theta_op) - self.y(s.Y_I, s.theta_op))

    def rim_jacobian_ratio(self) -> float:
        """min over Y of J_exact/J_lin at Θ_op: the largest local mismatch of the paper's density field."""
        s = self.shell
        Y, wY = _y_quadrature(s)
        quad = Quadrature(Y, wY, np.array([s.theta_op]), np.ones(1))
        fields = AngularFields.forward(s, quad.theta)
        j_lin, j_exact = jacobians(s, self.c2, quad, fields, 1.0, self.c1_over_c2)
        return float((j_exact / j_lin).min())

    def mass(self) -> dict:
        quad = forward_quadrature(self.shell)
        return mass_ratios(self.shell, self.c2, quad, AngularFields.forward(self.shell, quad.theta),
                           1.0, self.c1_over_c2)


def forward_state(shell: PaperShell, c1_over_c2: float = C1_OVER_C2) -> ForwardState:
    return ForwardState(shell, solve_c2(shell, c1_over_c2=c1_over_c2), c1_over_c2)


# --------------------------------------------------------------------------- radial collapse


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
    """Uniform grid Θ_i = Θ_s + iΔ, i = 0..N; the unknowns are u_1..u_N (u_0 = 0 by (167))."""

    theta: np.ndarray          # all N + 1 nodes
    delta: float

    @property
    def inner(self) -> np.ndarray:
        return self.theta[1:]


def polar_grid(shell: PaperShell, n_theta: int) -> PolarGrid:
    n = check_positive_int("n_theta", n_theta, OWNER, minimum=4)
    theta = np.linspace(shell.theta_s, shell.theta_op, n + 1)
    return PolarGrid(theta, float(theta[1] - theta[0]))


def _u_derivatives(u, delta):
    """Central u', u'' at the unknown nodes: u_0 = 0 (167) and the ghost u_{N+1} = u_{N−1}, since
    (166) h' + h cot Θ = (h sin Θ)'/sin Θ = 0 is u' = 0 at Θ_op."""
    padded = np.concatenate([[0.0], u, [u[-2]]])
    return (padded[2:] - padded[:-2]) / (2 * delta), (padded[2:] - 2 * u + padded[:-2]) / delta**2


def _h_from_u(u, du, d2u, theta):
    """h = u/sin Θ and its first two derivatives by the product rule (exact given u, u', u'')."""
    s, c = np.sin(theta), np.cos(theta)
    h = u / s
    dh = du / s - u * c / s**2
    d2h = d2u / s - 2 * du * c / s**2 + u * (1 / s + 2 * c**2 / s**3)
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
    theta = grid.inner
    if reading == "linear":
        return c_sq * (d2u - du / np.tan(theta))
    h, dh, d2h = _h_from_u(u, du, d2u, theta)
    return -c_sq * np.sin(theta) * (np.abs(d2h) + np.abs(dh / np.tan(theta)) + h / np.sin(theta) ** 2)


def polar_time_step(grid: PolarGrid, c_sq: float, cfl: float) -> float:
    """Leapfrog step cfl·2/√λ, λ a Gershgorin bound on the Jacobian of the printed operator in u,
    c²(4/Δ² + 3|cot|/Δ + 1 + 3cot² + csc²), which also bounds the linear one (c²(4/Δ² + |cot|/Δ))."""
    theta = grid.inner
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
    Y, wY = _y_quadrature(shell)
    tc, wc = _gauss(0.0, shell.theta_s, 2)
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


# --------------------------------------------------------------------------- studies and figures


def polar_grid_study(shell, reading, grids, y_choice="mid", cfl=0.05) -> dict:
    """t̂* on successively doubled grids, with the observed order and a Richardson estimate when
    the differences shrink (they do for the linear reading; not for the printed one)."""
    t = {int(n): t_star_polar(shell, n, reading, y_choice, cfl) for n in grids}
    vals = [t[int(n)] for n in grids]
    diffs = np.diff(vals)
    out = {"by_grid": {str(n): v for n, v in t.items()}, "successive_differences": diffs.tolist()}
    ratios = diffs[:-1] / diffs[1:]
    converging = bool(np.all(np.abs(ratios) > 1.5))
    out["grid_convergent"] = converging
    if converging:
        order = float(np.log2(abs(ratios[-1])))
        out["observed_order"] = order
        out["richardson"] = float(vals[-1] + diffs[-1] / (2**order - 1))
    return out


def _rows(constants: dict | None = None, **columns) -> list[dict]:
    """CSV rows from equal-length numeric columns, each row led by the `constants`."""
    names = list(columns)
    return [{**(constants or {}), **dict(zip(names, map(float, values), strict=True))}
            for values in zip(*(np.asarray(c, dtype=float) for c in columns.values()), strict=True)]


def fig02_rows(shell: PaperShell, n: int = 200) -> list[dict]:
    k_double = shell.K
    K = np.union1d(np.linspace(0.0, 1.25 * k_double, n + 1), [k_double])
    det = det_M(shell, K)
    return _rows(K=K, det_M_real=det.real, det_M_imag=det.imag)


def fig03_rows(state: ForwardState, n: int = 41) -> list[dict]:
    Y = np.linspace(state.shell.Y_I, state.shell.Y_O, n)
    return _rows(Y=Y, radial_terms=state.radial_terms(Y))


def fig04_05_07_rows(state: ForwardState, n: int = 401) -> tuple[list[dict], list[dict], list[dict]]:
    s = state.shell
    th = np.union1d(np.linspace(0.0, s.theta_op, n), [s.theta_s])
    return (_rows(Theta=th, eps_g=s.p_hat * angular_g(s, th)),
            _rows(Theta=th, theta=state.theta_current(th)),
            _rows(Theta=th, y_Y_O=state.y(s.Y_O, th)))


def fig06_rows(state: ForwardState, n: int = 41) -> list[dict]:
    Y = np.linspace(state.shell.Y_I, state.shell.Y_O, n)
    return _rows(Y=Y, y_Theta_op=state.y(Y, state.shell.theta_op))


def fig08_09_rows(shell: PaperShell, n: int = 21) -> tuple[list[dict], list[dict]]:
    """Figs 8–9 over p̂ ∈ [0, p̂_default], c2 re-solved at each load (it depends weakly on p̂)."""
    thick, mass = [], []
    for p in np.linspace(0.0, shell.p_hat, n):
        state = forward_state(replace(shell, p_hat=float(p)))
        m = state.mass()
        thick.append({"p_hat": float(p), "rim_thickness": state.rim_thickness(), "c2": state.c2})
        mass.append({"p_hat": float(p), "m_over_m0_current_element": m["current_element"],
                     "m_over_m0_reference_element": m["reference_element"]})
    return thick, mass


def _downsample(run: PolarCollapse, n: int = 400):
    idx = np.unique(np.linspace(0, len(run.times) - 1, n).round().astype(int))
    return run.times[idx], run.h_rim[idx]


def fig10_rows(shell: PaperShell, runs: list[PolarCollapse]) -> list[dict]:
    rows = []
    for run in runs:
        t, h = _downsample(run)
        rows += _rows({"reading": run.reading, "n_theta": run.n_theta}, t_hat=t, eps_h_rim=shell.p_hat * h)
    return rows


def sweep_rows(name: str, values, make_shell, n_theta: int, y_choice: str, cfl: float) -> list[dict]:
    """Figs 11–13: t̂* (both polar readings, and the radial one) as one parameter varies."""
    rows = []
    for v in values:
        sh = make_shell(float(v))
        rows.append({name: float(v), **{f"t_star_polar_{r}": t_star_polar(sh, n_theta, r, y_choice, cfl)
                                        for r in READINGS}, "t_star_radial": t_star_radial(sh)})
    return rows


def dimensional_check(n_theta: int, y_choice: str, cfl: float) -> dict:
    """§16: t* = t̂* γ, γ = R_I √(ρ0/μ0), for the 4.5 mm, 1460 nm smectic bubble of [7]."""
    e = EXPERIMENT
    gamma = e["R_I_m"] * math.sqrt(e["rho_kg_m3"] / e["mu0_Pa"])
    sh = PaperShell(Y_O=1.0 + e["thickness_m"] / e["R_I_m"], nu=e["nu"])
    t_printed = t_star_polar(sh, n_theta, "printed", y_choice, cfl)
    return {"gamma_s": gamma, "Y_O": sh.Y_O, "n_theta": n_theta,
            "paper_model_s": t_printed * gamma,
            "paper_model_linear_s": t_star_polar(sh, n_theta, "linear", y_choice, cfl) * gamma,
            "paper_model_radial_s": t_star_radial(sh) * gamma,
            "paper_t_hat_times_gamma_s": PAPER["t_star_polar"] * gamma,
            "paper_reported_s": PAPER["dimensional_t_star_s"], "experiment_s": PAPER["experiment_t_star_s"]}


# --------------------------------------------------------------------------- command line


def _parser() -> Parser:
    d = PaperShell()
    p = Parser("python -m workflows.models.paper", __doc__, budget=True)
    units = {"Y_O": ("R_I", "outer radius"), "nu": ("1", "Poisson's ratio"), "mu_r": ("μ0", "shear modulus"),
             "p_hat": ("1", "rim load p/μ")}
    for name, (unit, text) in units.items():
        p.add_argument(f"--{name.replace('_', '-')}", type=real, default=getattr(d, name),
                       help=with_unit(text, unit, getattr(d, name)))
    p.add_argument("--n-theta", type=integer, default=200, help=with_unit("polar grid intervals for the sweeps", "1",
                                                                          200))
    p.add_argument("--grids", default="25,50,100,200,400,800,1600", help="grid study (doubling) [1]")
    p.add_argument("--cfl", type=real, default=0.05, help=with_unit("fraction of the leapfrog stability limit", "1",
                                                                    0.05))
    p.add_argument("--y-choice", default="mid", help="Y in Y² h_tt: inner, mid (default) or outer")
    p.add_argument("--out", help="output folder (default results/unfolding/paper_model)")
    return p


MAX_GRID = 6400    # intervals: the explicit polar integration costs ∝ N² (budget; --allow-large)


def _parse(argv):
    args = _parser().parse(argv)
    shell = PaperShell(Y_O=args.Y_O, nu=args.nu, mu_r=args.mu_r, p_hat=args.p_hat)
    n = check_positive_int("n_theta", args.n_theta, OWNER, 4)
    ych = check_choice("y_choice", args.y_choice, Y_CHOICES, OWNER)
    cfl = check("cfl", args.cfl, Range(1e-3, 1.0, True, True), OWNER)
    grids = integer_list(args.grids, "grids", minimum=4)
    if len(grids) < 3:
        raise ParameterError("grids", args.grids, "at least three grids", OWNER)
    for name, value in (("n_theta", n), ("grids", max(grids))):
        if value > MAX_GRID and not args.allow_large:
            raise ParameterError(name, value, f"at most {MAX_GRID} intervals (the cost grows as N²); pass "
                                 "--allow-large to run it anyway", OWNER)
    identity = RunIdentity("paper_model", {"shell": asdict(shell), "n_theta": n, "grids": grids, "cfl": cfl,
                                           "y_choice": ych})
    return args, shell, n, ych, cfl, grids, identity


def identity_for(argv) -> RunIdentity:
    return _parse(argv)[-1]


def plan(argv=None):
    """The validated command line and its folder (nothing written)."""
    parsed = _parse(argv)
    return (*parsed, folder_for("models.paper", parsed[-1], validate_out(parsed[0].out)))


def forward_outputs(shell: PaperShell, out) -> tuple[ForwardState, dict]:
    """Figs 2–9 and the forward numbers of the summary."""
    quad = forward_quadrature(shell)
    fields = AngularFields.forward(shell, quad.theta)
    state = forward_state(shell)
    mass = state.mass()
    fig2 = fig02_rows(shell)
    write_csv(out / "fig02_detM.csv", fig2)
    write_csv(out / "fig03_radial_terms.csv", fig03_rows(state))
    f4, f5, f7 = fig04_05_07_rows(state)
    write_csv(out / "fig04_eps_g.csv", f4)
    write_csv(out / "fig05_theta.csv", f5)
    write_csv(out / "fig06_y_rim.csv", fig06_rows(state))
    write_csv(out / "fig07_y_outer.csv", f7)
    f8, f9 = fig08_09_rows(shell)
    write_csv(out / "fig08_thickness.csv", f8)
    write_csv(out / "fig09_mass_forward.csv", f9)
    printed129 = forward_state(shell, C1_OVER_C2_PRINTED_129)
    b_rim = float(angular_b(shell, shell.theta_op)[0])
    s, th = shell, shell.theta_op
    rt_inner = float(state.radial_terms(s.Y_I))
    return state, {
        "c2": state.c2,
        "c2_linearised": c2_linearised(shell, quad, fields),
        "b_rim": b_rim,
        "eps_c2_b_rim": s.p_hat * state.c2 * b_rim,
        "det_M_max": max(r["det_M_real"] for r in fig2),
        "radial_displacement_rim": {"inner": float(s.p_hat * state.f(s.Y_I, th)[0]),
                                    "outer": float(s.p_hat * state.f(s.Y_O, th)[0])},
        "rim_thickness": state.rim_thickness(),
        "radial_terms_rim": {"Y_I": rt_inner, "Y_O": float(state.radial_terms(s.Y_O)),
                             "over_p_hat_Y_I": rt_inner / s.p_hat if s.p_hat else 0.0},
        "mass_error_forward": 1.0 - mass["current_element"],
        "mass_error_forward_detail": {
            "current_element": 1.0 - mass["current_element"],
            "reference_element": 1.0 - mass["reference_element"],
            "paper_reported": PAPER["mass_error_forward"],
            "rim_local_J_exact_over_J_lin": state.rim_jacobian_ratio(),
            "lagrangian_reading_of_131": lagrangian_mass_best(shell, quad, fields, state.c2)},
        "printed_129": {"bc127_residual_Y_I": float(bc127_residual(s, s.Y_I, C1_OVER_C2_PRINTED_129)),
                        "bc127_residual_Y_O": float(bc127_residual(s, s.Y_O, C1_OVER_C2_PRINTED_129)),
                        "c2": printed129.c2, "rim_thickness": printed129.rim_thickness()},
        "bc127_residual_Y_O": float(bc127_residual(s, s.Y_O)),
    }


def polar_outputs(shell: PaperShell, state: ForwardState, out, n: int, grids, ych: str, cfl: float) -> dict:
    """Figs 10–14: both polar readings, grid / time-step / Y studies and the well-posedness test."""
    study = {r: polar_grid_study(shell, r, grids, ych, cfl) for r in READINGS}
    t_def = {r: t_star_polar(shell, n, r, ych, cfl) for r in READINGS}
    t_probe = 0.5 * t_def["printed"]
    runs = [integrate_polar(shell, n, r, ych, cfl, t_end=1.2 * t_def[r], n_snapshots=41) for r in READINGS]
    coarse = integrate_polar(shell, grids[0], "printed", ych, cfl,
                             t_end=1.2 * t_star_polar(shell, grids[0], "printed", ych, cfl))
    # Fig 10 as the paper draws it (the printed equation), and every reading/grid beside it
    t10, h10 = _downsample(runs[0])
    write_csv(out / "fig10_polar_collapse.csv", _rows(t_hat=t10, eps_h_rim=shell.p_hat * h10))
    write_csv(out / "fig10_polar_collapse_readings.csv", fig10_rows(shell, [*runs, coarse]))
    write_csv(out / "fig11_t_star_vs_mu.csv", [
        {"mu_MPa": 20.0 * r["mu_r"], **r}
        for r in sweep_rows("mu_r", np.linspace(1, 5, 9), lambda v: replace(shell, mu_r=v), n, ych, cfl)])
    write_csv(out / "fig12_t_star_vs_nu.csv",
              sweep_rows("nu", np.linspace(0.49, 0.495, 11), lambda v: replace(shell, nu=v), n, ych, cfl))
    write_csv(out / "fig13_t_star_vs_thickness.csv",
              sweep_rows("thickness", np.linspace(0.02, 0.10, 9), lambda v: replace(shell, Y_O=shell.Y_I + v),
                         n, ych, cfl))
    mass14 = {run.reading: collapse_mass(state, run) for run in runs}
    write_csv(out / "fig14_mass_collapse.csv",
              [{"reading": r, **row} for r, rows in mass14.items() for row in rows])
    printed = study["printed"]["by_grid"]
    nearest = min(printed, key=lambda k: abs(printed[k] - PAPER["t_star_polar"]))
    return {
        "y_choice": ych, "n_theta_default": n, "cfl": cfl, "paper_reported": PAPER["t_star_polar"],
        "printed": {**study["printed"], "at_default_grid": t_def["printed"],
                    "grid_nearest_paper": int(nearest)},
        "linear": {**study["linear"], "at_default_grid": t_def["linear"]},
        "relative_change_halving_dt": {r: t_star_polar(shell, n, r, ych, cfl / 2) / t_def[r] - 1.0
                                       for r in READINGS},
        "y_sensitivity": {r: {c: t_star_polar(shell, n, r, c, cfl) for c in Y_CHOICES} for r in READINGS},
        "hadamard_amplification": {"t_probe": t_probe, **{
            r: {str(g): hadamard_amplification(shell, g, r, t_probe, y_choice=ych, cfl=cfl)
                for g in (100, 200, 400, 800)} for r in READINGS}},
        "rim_oscillator_estimate": rim_oscillator_estimate(shell, ych),
        "nu_ratio_0495_049": math.sqrt(replace(shell, nu=0.49).beta / replace(shell, nu=0.495).beta),
        "mass_collapse_range": {r: [min(x["m_over_m0_current_element"] for x in rows),
                                    max(x["m_over_m0_current_element"] for x in rows)]
                                for r, rows in mass14.items()},
    }


def radial_outputs(shell: PaperShell, state: ForwardState, out) -> dict:
    """Fig 15 and the radial frequency."""
    omega, t_rad = omega_radial(shell), t_star_radial(shell)
    t = np.linspace(0.0, 1.2 * max(t_rad, PAPER["t_star_radial"]), 241)
    write_csv(out / "fig15_radial_collapse.csv",
              _rows(t_hat=t, eps_j_rim_inner=radial_rim(state, t)))
    return {"t_star_radial": t_rad, "t_star_radial_paper": PAPER["t_star_radial"], "omega_radial": omega,
            "omega_radial_detail": {"Y_I": omega, "Y_O": omega_radial(shell, shell.Y_O),
                                    "Y_O_linearised_154": omega_radial(shell, shell.Y_O, linearised=True),
                                    "omega_sq_printed_150_sign": -(omega**2),
                                    "omega_for_paper_t_star": math.pi / (2 * PAPER["t_star_radial"])}}


def main(argv=None) -> None:
    t0 = time.perf_counter()
    comm = MPI.COMM_WORLD
    args, shell, n, ych, cfl, grids, identity, folder = plan(argv)
    result_set = ResultSet(folder.path, identity, comm)
    out = result_set.path

    state, forward = forward_outputs(shell, out)
    say(comm, f"forward: c2 = {state.c2:.6e}, ε c2 b(Θ_op) = {forward['eps_c2_b_rim']:.5f}, "
              f"rim thickness {forward['rim_thickness']:.6f}, mass error {forward['mass_error_forward']:.3e}")
    radial = radial_outputs(shell, state, out)
    polar = polar_outputs(shell, state, out, n, grids, ych, cfl)
    say(comm, f"polar t̂*: printed {polar['printed']['by_grid']}; linear {polar['linear']['by_grid']}; "
              f"radial t̂* = {radial['t_star_radial']:.5f} (ω = {radial['omega_radial']:.4f})")
    linear = polar["linear"]
    summary = {"t_star_polar": polar["printed"]["at_default_grid"],
               "t_star_polar_linear": linear.get("richardson", linear["at_default_grid"]),
               "t_star_polar_detail": polar, **radial, **forward,
               "dimensional": dimensional_check(n, ych, cfl), "paper_reported": PAPER}
    summary["readings"] = readings(shell, summary)
    write_json(out / "summary.json", summary)
    write_meta(out, {"shell": asdict(shell), "n_theta": n, "grids": grids, "cfl": cfl, "y_choice": ych,
                     "experiment": EXPERIMENT}, time.perf_counter() - t0, results=summary)
    result_set.commit()
    say(comm, f"→ {folder.path}")


def _grid_list(values: dict, fmt: str = ".5f") -> str:
    return ", ".join(f"N={k}: {v:{fmt}}" for k, v in values.items())


def readings(shell: PaperShell, s: dict) -> dict:
    """Plain-English notes on every interpretation, with the numbers this run produced."""
    tp = s["t_star_polar_detail"]
    had = tp["hadamard_amplification"]
    dim = s["dimensional"]
    mdet = s["mass_error_forward_detail"]
    lagr = mdet["lagrangian_reading_of_131"]
    p129 = s["printed_129"]
    rt = s["radial_terms_rim"]
    od = s["omega_radial_detail"]
    linear_best = s["t_star_polar_linear"]
    growth = {r: ", ".join(f"{had[r][k]:.3g}" for k in ("100", "200", "400", "800")) for r in READINGS}
    fig8 = PAPER["fig8_rim_thickness_end"]
    return {
        "eq118_g": (
            "g(Θ) = (cos Θ_s − cos Θ)/(2β sin Θ) from g' + g cot Θ = 1/(2β), g(Θ_s) = 0 (the printed (118) "
            "−cot Θ/(2β) + cos Θ_s csc Θ/(2β) is the same); g = 0 in the cap Θ < Θ_s. It also satisfies "
            "(113) g'' + g' cot Θ − g csc² Θ = 0."),
        "eq122_b": (
            f"b'' + b' cot Θ − K b = 0, b(Θ_s) = 1, b'(Θ_s) = 0, K = 9β/2 = {shell.K:g}, integrated "
            f"numerically (DOP853); b(Θ_op) = {s['b_rim']:.4e}: the radial field is a rim boundary layer of "
            "width ~1/√K; b = 1, g = 0 in the cap."),
        "eq124_125": (
            "s² + s + (K − 4β)/(2β) = 0 (a = Y^s in the radial half of (121)); its discriminant "
            "(9β − 2K)/β vanishes at K = 9β/2 (double root s = −1/2)."),
        "fig2_detM": (
            "det of [(2 + s_i) Y_j^(s_i − 1)], j = I, O, columns (s₋, s₊); for Y_I = 1 it is "
            "(K/(2β))(Y_O^(s₊−1) − Y_O^(s₋−1)): zero at K = 0 and 9β/2, positive between (max "
            f"{s['det_M_max']:.4f}; Fig 2's axis 0.01–0.05), imaginary beyond 9β/2 (det_M_imag)."),
        "eq128_129_a": (
            "a = c2 Y^(−1/2)(log Y − 2/3): (127) 2a/Y + a' = 0 at Y_I = 1 forces c1 = −2c2/3, and this a "
            "gives (152) and (154) exactly. The printed (129) c1 = −c2/3 violates (127) at Y_I (residual "
            f"{p129['bc127_residual_Y_I']:.3f} c2) and, through (131), gives a rim thickness "
            f"{p129['rim_thickness']:.6f} (Fig 8: ≈ {fig8}); used −2/3. (127) cannot also hold at Y_O (one "
            f"constant left): residual {s['bc127_residual_Y_O']:.4f} c2 there."),
        "eq130_131_c2": (
            "(131) V_ref = ∫ dV_current/J: with dV_current = J dV_ref it is an identity (any c2); with J the "
            "linearised (74) it is O(ε²) with no real root (the best m/m0 − 1 over c2 is "
            f"{-lagr['min_mass_deficit']:.3e}, at c2 = {lagr['c2_at_best']:.3e}, i.e. c2 ≈ 0: trivial). "
            "Used: the integral over the reference coordinates, (1/V_ref)∫ dV_ref/J_lin = 1 (mean density "
            f"unchanged), solved numerically: c2 = {s['c2']:.6e} (first order {s['c2_linearised']:.6e}); "
            f"ε c2 b(Θ_op) = {s['eps_c2_b_rim']:.5f}, rim thickness {s['rim_thickness']:.6f} "
            f"(Fig 8: ≈ {fig8}), y(Y_I, Θ_op) − 1 = {s['radial_displacement_rim']['inner']:.5f}."),
        "fig9_mass": (
            "m/m0 as ∫ (ρ_ref/J_lin) dV_current with the exact (66) Jacobian: error "
            f"{mdet['current_element']:.3e} (∝ p̂²); by the (131) measure {mdet['reference_element']:.1e} "
            "(zero by construction). The paper's 0.6 % is reproduced by neither; the largest local "
            f"mismatch, J_exact/J_lin = {mdet['rim_local_J_exact_over_J_lin']:.5f} at the rim, is of its "
            "order, so the paper may have used a local or differently weighted measure."),
        "eq112_fig3": (
            f"the radial terms ε[(4β + 2)f/Y + 2β f_Y] at Θ_op run from {rt['Y_I']:.4f} (Y_I) to "
            f"{rt['Y_O']:.4f} (Y_O), like Fig 3's 0.02–0.06; but (111) requires τ̂_θθ = p̂, and they are "
            f"{rt['over_p_hat_Y_I']:.0f} p̂ at Y_I, so Fig 3 does not justify dropping them (§11)."),
        "eq139_sign": (
            "(139) read as j_tt = μ_r(−4βj + 4βY j_Y − cot Θ j_Θ − j_ΘΘ − 2βY² j_YY): the first two terms "
            "of (120) with flipped signs (the paper's 'compression')."),
        "eq148_155_omega": (
            "T = cos ωt, T'' = −ω²T, with (149) gives ω² = 8βμ_r(1 − Y a'/a); the printed (150) "
            "μ_r(8βY a'/a − 8β) has the opposite sign (ω² < 0). (154) Y a'/a ≈ −2 − 9(Y−1)/4 gives (155) "
            f"ω² = 8βμ_r(3 + 9(Y − 1)/4). At Y_I (exact): ω = {s['omega_radial']:.4f}; at Y_O "
            f"{od['Y_O']:.4f} (linearised {od['Y_O_linearised_154']:.4f}). ω depends on Y, so "
            "j = A(Y)B(Θ)T(t) is only approximately separable; used ω(Y_I)."),
        "t_star_radial": (
            f"first zero of cos ωt̂: t̂* = π/(2ω) = {s['t_star_radial']:.5f}; the paper's ≈ 0.09 needs "
            f"ω = {od['omega_for_paper_t_star']:.2f} (ω² ≈ 12βμ_r, half of 24βμ_r). Fig 15's time axis "
            "(0–0.07) fits 0.065."),
        "eq164_165_printed": (
            "Y² h_tt = μ_r(−2β|h''| − 2β|h' cot Θ| − 2β h csc² Θ) as (164) prints it ((165) drops 2β and "
            "the prime of the middle term). Where h'' > 0 it is a backward wave equation, ill-posed: a "
            f"grid-scale perturbation grows by {growth['printed']} at N = 100, 200, 400, 800 by "
            f"t̂ = {had['t_probe']:.4g} (linear reading: {growth['linear']}). Its t̂* falls without limit "
            f"under refinement: {_grid_list(tp['printed']['by_grid'])}; the paper's {PAPER['t_star_polar']} "
            f"is a coarse-grid value (nearest at N = {tp['printed']['grid_nearest_paper']}). The rim's "
            f"initial deceleration alone gives π/2·√(g/|h_tt|) = {tp['rim_oscillator_estimate']:.5f}. "
            f"'t_star_polar' = {s['t_star_polar']:.5f} is this reading on the default grid "
            f"N = {tp['n_theta_default']} (grid-dependent; fig10_polar_collapse.csv)."),
        "eq165_linear": (
            "the restoring linear reading Y² h_tt = 2βμ_r(h'' + h' cot Θ − h csc² Θ) (the forward operator "
            "(113); g is its static state under the load, which (166) releases) converges: "
            f"{_grid_list(tp['linear']['by_grid'])}; extrapolated {linear_best:.5f}, "
            f"{linear_best / PAPER['t_star_polar']:.0f}× the paper's value ('t_star_polar_linear')."),
        "Y_in_Y2": (
            f"Y in Y² h_tt: '{tp['y_choice']}' (default the mid-surface (Y_I + Y_O)/2), the only place the "
            "thickness enters the polar model (Fig 13 needs a thickness-dependent Y); t̂* ∝ Y: "
            + "; ".join(f"{r}: " + ", ".join(f"{c} {v:.5f}" for c, v in tp["y_sensitivity"][r].items())
                        for r in READINGS) + "."),
        "figs11_13_scaling": (
            "in both readings the amplitude of g scales out and t̂* = Y/√(2βμ_r) F(Θ_s, Θ_op): Fig 11 "
            "∝ μ_r^(−1/2), Fig 12 ∝ β(ν)^(−1/2) (t̂*(0.495)/t̂*(0.49) = "
            f"{tp['nu_ratio_0495_049']:.3f}), Fig 13 ∝ Y."),
        "polar_discretisation": (
            "method of lines in u = h sin Θ on a uniform grid (u smooth; (166) is u' = 0, a ghost node), "
            f"central differences, velocity Verlet at {tp['cfl']} of the Gershgorin stability limit; "
            "halving dt changes t̂* by "
            + ", ".join(f"{r} {v:.1e}" for r, v in tp["relative_change_halving_dt"].items())
            + ". The zero of h(Θ_op) is interpolated linearly between steps."),
        "eq168_initial_data": (
            "h(Θ, 0) = g satisfies g' + g cot Θ_op = 1/(2β), not (166): the jump is the released load, a "
            "boundary impulse at t̂ = 0+."),
        "fig14_mass": (
            "m/m0 along the collapse with f → f cos ωt̂ and g → h(Θ, t̂), measured as in Fig 9 (current "
            "element): "
            + "; ".join(f"{r} {v[0]:.8f}–{v[1]:.8f}" for r, v in tp["mass_collapse_range"].items()) + "."),
        "dimensional": (
            f"γ = R_I√(ρ/μ0) = {dim['gamma_s']:.4e} s; the paper's 3.2e−7 s is {PAPER['t_star_polar']} γ = "
            f"{dim['paper_t_hat_times_gamma_s']:.3e} s (R_I = 4.5 mm read as the radius). With the "
            f"experiment's thickness (Y_O = {dim['Y_O']:.6f}), N = {dim['n_theta']}: printed "
            f"{dim['paper_model_s']:.3e} s (grid-dependent), linear {dim['paper_model_linear_s']:.3e} s, "
            f"radial {dim['paper_model_radial_s']:.3e} s; measured {PAPER['experiment_t_star_s']} s."),
    }


if __name__ == "__main__":
    run_cli(main)
