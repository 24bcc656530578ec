"""The stored energy of small strains, evaluated without cancellation (for reported energies).

At strains ε the density W(F) is O(μ ε²), but its formula is a sum of O(μ ε) terms and, worse,
of O(μ) terms that cancel: μ/2 (I1 − 3) computes I1 ≈ 3 to 1e−16 absolute, so at ε ~ 1e−5 (the
opened shell) each quadrature point's W carries a relative round-off of ~1e−6. Whichever way the
mesh is partitioned, the sum over points then differs by ~5e−7 relative: that, not the Newton
tolerance, is why the unfolding's energies differed between 1, 2 and 3 ranks (its displacements
agree to 3e−11). The equilibrium is not affected — the residual is the derivative of W, whose O(1)
parts cancel exactly in its linearisation — only the number reported as "the strain energy".

So for reporting, W(I + H) = ∫₀¹ P(I + sH) : H ds (W(I) = 0 for every registered energy; P = ∂W/∂F
by UFL), by Gauss–Legendre in s. The stress is O(μ ε) and its own round-off O(μ · 1e−16), so the
integral is accurate to ~1e−16/ε relative. The rule is exact to degree 2n − 1 in s; the integrand
is analytic, with coefficients ~ (c ε)^k / k! where c ~ 3 κ/μ is the energy's nonlinearity scale
(for the paper's neo-Hookean c ≈ 2β = 49 at ν = 0.49), so with n = 3 the quadrature error is
~(c ε)^6/6! < 2e−11 relative for c ε < 0.15. Where a quadrature point is strained beyond that
(|H| > 0.05/max(1, κ/μ)), the direct formula is used instead: there its cancellation error is
below ~1e−16 (κ/μ/0.05)² < 1e−10 for the paper's shell. (n = 3 halves the cost of n = 6: the
energy is evaluated at every time step.)
"""

from __future__ import annotations

import math

import numpy as np
import ufl

from forms.energies.base import StrainEnergy
from forms.kinematics import Kinematics

GAUSS_POINTS = 3


def small_strain_safe_density(energy: StrainEnergy, F, axisymmetric: bool):
    """W(F) of a compressible `energy` in a form free of cancellation at small strains."""
    if energy.incompressible:
        raise ValueError("the cancellation-free density is for displacement formulations (compressible energies)")
    I = ufl.Identity(3)
    H = F - I
    s_nodes, weights = np.polynomial.legendre.leggauss(GAUSS_POINTS)
    integral = 0
    for s, w in zip(0.5 * (s_nodes + 1.0), 0.5 * weights):
        Fs = ufl.variable(I + float(s) * H)
        P = ufl.diff(energy.W(Kinematics(Fs, axisymmetric)), Fs)
        integral = integral + float(w) * ufl.inner(P, H)
    ratio = energy.bulk_modulus() / energy.shear_modulus()
    h_max = 0.05 / max(1.0, ratio if math.isfinite(ratio) else 1.0)
    direct = energy.W(Kinematics(F, axisymmetric))
    return ufl.conditional(ufl.lt(ufl.inner(H, H), h_max**2), integral, direct)
