"""Mooney–Rivlin (incompressible): W = c1 (I1 − 3) + c2 (I2 − 3)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from forms.energies.base import StrainEnergy, parameter, register
from parameters import ParameterError, Range


@register
@dataclass(frozen=True)
class MooneyRivlin(StrainEnergy):
    name = "mooney_rivlin"
    description = "incompressible Mooney-Rivlin, W = c1 (I1 - 3) + c2 (I2 - 3); mu = 2 (c1 + c2)"
    incompressible = True

    c1: float = parameter(0.5, "coefficient of I1 - 3", Range.non_negative(), unit="stress")
    c2: float = parameter(0.0, "coefficient of I2 - 3", Range(), unit="stress")

    def validate(self) -> None:
        if self.c1 + self.c2 <= 0.0:
            raise ParameterError("c2", self.c2, f"c1 + c2 > 0 (shear modulus 2 (c1 + c2) > 0; c1 = {self.c1:g})",
                                 self.name)

    def W(self, k):
        return self.c1 * (k.I1 - 3.0) + self.c2 * (k.I2 - 3.0)

    def shear_modulus(self) -> float:
        return 2.0 * (self.c1 + self.c2)

    def bulk_modulus(self) -> float:
        return math.inf
