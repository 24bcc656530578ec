"""Nearly incompressible variants: any incompressible energy on the isochoric F̄ = J^(−1/3) F plus
a volumetric term U(J) with U''(1) = κ (penalty formulation, displacement only).

    W = W_iso(F̄) + U(J),   κ = (κ/μ) · μ0

A new incompressible energy gets its variant with one line: `nearly_incompressible(MyEnergy)`.
"""

from __future__ import annotations

from dataclasses import dataclass

import ufl

from forms.energies.base import option, parameter, register
from forms.energies.gent import Gent
from forms.energies.mooney_rivlin import MooneyRivlin
from forms.energies.neo_hookean import NeoHookeanIncompressible
from forms.energies.ogden import Ogden
from parameters import Range

# Volumetric energies, each with U(1) = U'(1) = 0 and U''(1) = κ.
VOLUMETRIC = {
    "quadratic": lambda J, kappa: kappa / 2.0 * (J - 1.0) ** 2,
    "log": lambda J, kappa: kappa / 2.0 * ufl.ln(J) ** 2,
    "simo_taylor": lambda J, kappa: kappa / 4.0 * (J**2 - 1.0 - 2.0 * ufl.ln(J)),
}


def nearly_incompressible(base: type, name: str | None = None):
    """Register the penalty variant of the incompressible energy class `base`."""
    variant_name = name or base.name.removesuffix("_incompressible") + "_nearly_incompressible"

    @dataclass(frozen=True)
    class Variant(base):
        kappa_over_mu: float = parameter(1000.0, "bulk-to-shear modulus ratio kappa/mu0", Range.positive())
        volumetric: str = option("log", "volumetric energy U(J)", tuple(VOLUMETRIC))

        def W(self, k):
            return base.W(self, k.isochoric()) + VOLUMETRIC[self.volumetric](k.J, self.kappa)

        @property
        def kappa(self) -> float:
            return self.kappa_over_mu * base.shear_modulus(self)

        def bulk_modulus(self) -> float:
            return self.kappa

    Variant.name = variant_name
    Variant.description = f"{base.description}, on J^(-1/3) F, plus a volumetric penalty U(J)"
    Variant.incompressible = False
    Variant.__name__ = Variant.__qualname__ = base.__name__ + "NearlyIncompressible"
    Variant.__doc__ = f"{base.__name__} on the isochoric F̄ plus U(J) with U''(1) = κ."
    return register(Variant)


NeoHookeanNearlyIncompressible = nearly_incompressible(NeoHookeanIncompressible)
MooneyRivlinNearlyIncompressible = nearly_incompressible(MooneyRivlin)
OgdenNearlyIncompressible = nearly_incompressible(Ogden)
GentNearlyIncompressible = nearly_incompressible(Gent)
