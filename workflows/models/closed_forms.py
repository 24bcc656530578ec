"""Closed-form solutions the finite elements are checked against (no FE code here)."""

from __future__ import annotations

import numpy as np
from scipy import optimize


# --- thick incompressible neo-Hookean sphere under internal pressure --------------------------
def sphere_outer_stretch(lam_a, ratio):
    """λ_b from λ_a by incompressibility: λ_b³ = 1 + (λ_a³ − 1)(A/B)³, ratio = A/B."""
    lam_a = np.asarray(lam_a, dtype=float)
    return np.cbrt(1.0 + (lam_a**3 - 1.0) * ratio**3)


def sphere_pressure(lam_a, ratio, mu=1.0):
    """P(λ_a) = μ [2/λ_b + 1/(2λ_b⁴) − 2/λ_a − 1/(2λ_a⁴)] (Ogden, Non-linear elastic deformations)."""
    lam_a = np.asarray(lam_a, dtype=float)
    lam_b = sphere_outer_stretch(lam_a, ratio)
    return mu * (2.0 / lam_b + 0.5 / lam_b**4 - 2.0 / lam_a - 0.5 / lam_a**4)


def sphere_pressure_maximum(ratio, mu=1.0):
    """(λ_a, P) at the pressure maximum of the inflation curve."""
    res = optimize.minimize_scalar(lambda la: -sphere_pressure(la, ratio, mu), bounds=(1.0 + 1e-9, 5.0),
                                   method="bounded", options={"xatol": 1e-12})
    return float(res.x), float(sphere_pressure(res.x, ratio, mu))


def sphere_stretch_at_pressure(p, ratio, mu=1.0):
    """The λ_a on the rising branch (λ_a below the maximum) where P(λ_a) = p."""
    lam_max, p_max = sphere_pressure_maximum(ratio, mu)
    if not 0.0 <= p <= p_max:
        raise ValueError(f"p = {p} is outside [0, P_max = {p_max}] of the rising branch")
    if p == 0.0:
        return 1.0
    return float(optimize.brentq(lambda la: sphere_pressure(la, ratio, mu) - p, 1.0, lam_max, xtol=1e-14))
