"""Neo-Hookean solids: the paper's compressible law and the incompressible (mixed) law."""

from __future__ import annotations

import math
from dataclasses import dataclass


from forms.energies.base import StrainEnergy, parameter, register
from parameters import Range


@register
@dataclass(frozen=True)
class NeoHookean(StrainEnergy):
    """Compressible neo-Hookean of the microbubble paper (its eq. 15–16):

        W = μ/2 (tr FᵀF − 3) + μ/(2β) (J^(−2β) − 1),   β = ν / (1 − 2ν),

    whose first Piola–Kirchhoff stress is S = μF − μ J^(−2β) F^(−T). Small strain: Lamé λ = 2μβ.
    """

    name = "neo_hookean"
    description = "compressible neo-Hookean, W = mu/2 (I1-3) + mu/(2 beta) (J^(-2 beta) - 1)"

    mu: float = parameter(1.0, "shear modulus", Range.positive(), unit="stress")
    # ν → 0 makes β → 0 (the volumetric term degenerates to −μ ln J); ν → 0.5 is incompressible.
    nu: float = parameter(0.49, "Poisson's ratio", Range.open(0.0, 0.5))

    @property
    def beta(self) -> float:
        return self.nu / (1.0 - 2.0 * self.nu)

    def W(self, k):
        b = self.beta
        return self.mu / 2.0 * (k.I1 - 3.0) + self.mu / (2.0 * b) * (k.J ** (-2.0 * b) - 1.0)

    def shear_modulus(self) -> float:
        return self.mu

    def bulk_modulus(self) -> float:
        return 2.0 * self.mu / 3.0 + 2.0 * self.mu * self.beta


@register
@dataclass(frozen=True)
class NeoHookeanIncompressible(StrainEnergy):
    """Incompressible neo-Hookean, W = μ/2 (I1 − 3), used with the mixed u–p formulation
    (forms.formulations: W − μ ln J + q (J − 1), Taylor–Hood)."""

    name = "neo_hookean_incompressible"
    description = "incompressible neo-Hookean, W = mu/2 (I1 - 3), J = 1"
    incompressible = True

    mu: float = parameter(1.0, "shear modulus", Range.positive(), unit="stress")

    def W(self, k):
        return self.mu / 2.0 * (k.I1 - 3.0)

    def shear_modulus(self) -> float:
        return self.mu

    def bulk_modulus(self) -> float:
        return math.inf
