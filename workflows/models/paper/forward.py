"""The forward picture's amplitude c2 from the mass balance (130)–(131), by quadrature over the
reference shell, and the forward state it defines."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from workflows.models.paper.shell import C1_OVER_C2, PaperShell, angular_b, angular_dg, angular_g, radial_alpha


@dataclass(frozen=True)
class Quadrature:
    """Tensor quadrature of the reference shell: weights include Y² and sin Θ (dV / 2π)."""

    Y: np.ndarray
    wY: np.ndarray
    theta: np.ndarray
    wtheta: np.ndarray


def gauss_panels(a: float, b: float, n_panels: int, n_points: int = 8):
    """Composite Gauss–Legendre nodes and weights on [a, b]."""
    x, w = np.polynomial.legendre.leggauss(n_points)
    edges = np.linspace(a, b, n_panels + 1)
    half = 0.5 * np.diff(edges)
    nodes = (0.5 * (edges[:-1] + edges[1:]))[:, None] + half[:, None] * x[None, :]
    return nodes.ravel(), (half[:, None] * w[None, :]).ravel()


def wall_quadrature(shell: PaperShell):
    Y, w = gauss_panels(shell.Y_I, shell.Y_O, 1, 10)  # a(Y) is smooth across the thin wall
    return Y, w * Y**2


def forward_quadrature(shell: PaperShell, n_panels: int = 64) -> Quadrature:
    """Gauss panels on the cap [0, Θ_s] and on [Θ_s, Θ_op] (b varies on the scale 1/√K ≈ 0.1)."""
    Y, wY = wall_quadrature(shell)
    tc, wc = gauss_panels(0.0, shell.theta_s, 2)
    tm, wm = gauss_panels(shell.theta_s, shell.theta_op, n_panels)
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
        Y, wY = wall_quadrature(s)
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
