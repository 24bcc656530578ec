"""The paper's shell and the closed forms of its forward picture: the angular fields g and b
(118)–(124), the radial amplitude a(Y) (127)–(129), the rim condition (127)."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from parameters import Range, check, check_choice, check_field_types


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
