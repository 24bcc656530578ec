"""Ogden (incompressible, N terms) in the ABAQUS form the thesis uses (its eq. 2.27):

    W = Σ_k 2 μ_k / α_k² (λ1^α_k + λ2^α_k + λ3^α_k − 3),   μ0 = Σ_k μ_k.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from forms.energies.base import StrainEnergy, parameter, register
from parameters import ParameterError, Range


@register
@dataclass(frozen=True)
class Ogden(StrainEnergy):
    name = "ogden"
    description = "incompressible Ogden, W = sum 2 mu_k/alpha_k^2 (l1^a_k + l2^a_k + l3^a_k - 3)"
    incompressible = True

    mu: tuple = parameter((1.0,), "moduli mu_k (initial shear modulus mu0 = sum mu_k)", Range(), per_term=True,
                           unit="stress")
    alpha: tuple = parameter((2.0,), "exponents alpha_k (nonzero)", Range(), per_term=True)

    def validate(self) -> None:
        if len(self.mu) != len(self.alpha):
            raise ParameterError("alpha", self.alpha, f"as many exponents as moduli ({len(self.mu)})", self.name)
        for i, a in enumerate(self.alpha):
            if a == 0.0:
                raise ParameterError(f"alpha[{i}]", a, "a nonzero number", self.name)
        if sum(self.mu) <= 0.0:
            raise ParameterError("mu", self.mu, "moduli with mu0 = sum mu_k > 0", self.name)

    def W(self, k):
        stretches = k.principal_stretches
        return sum(
            2.0 * m / a**2 * (sum(lam**a for lam in stretches) - 3.0) for m, a in zip(self.mu, self.alpha)
        )

    def shear_modulus(self) -> float:
        return float(sum(self.mu))

    def bulk_modulus(self) -> float:
        return math.inf
