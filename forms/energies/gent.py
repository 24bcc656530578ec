"""Gent (incompressible): W = −μ J_m / 2 ln(1 − (I1 − 3)/J_m), limited chain extensibility."""

from __future__ import annotations

import math
from dataclasses import dataclass

import ufl

from forms.energies.base import StrainEnergy, parameter, register
from parameters import Range


@register
@dataclass(frozen=True)
class Gent(StrainEnergy):
    name = "gent"
    description = "incompressible Gent, W = -mu Jm/2 ln(1 - (I1 - 3)/Jm)"
    incompressible = True

    mu: float = parameter(1.0, "shear modulus", Range.positive(), unit="stress")
    Jm: float = parameter(97.2, "limiting value of I1 - 3", Range.positive())

    def W(self, k):
        return -self.mu * self.Jm / 2.0 * ufl.ln(1.0 - (k.I1 - 3.0) / self.Jm)

    def shear_modulus(self) -> float:
        return self.mu

    def bulk_modulus(self) -> float:
        return math.inf
