"""How an energy becomes a stored-energy density: displacement-only or mixed u–p.

- `displacement`: Π = W(F) — compressible energies, and the nearly incompressible (penalty)
  variants.
- `mixed` (incompressible energies, Taylor–Hood): Π = W(F) − c0 ln J + q (J − 1), with q the
  pressure-like Lagrange multiplier field and c0 the hydrostatic stress of W at F = I (computed by
  UFL, `reference_stress`). The −c0 ln J term makes the reference state stress-free at q = 0; it
  is chosen over the continuum-equivalent −c0 (J − 1) because that variant is only a shift of q
  and left a spurious mesh-scale mode after a limit point in a dome test, whereas −c0 ln J adds a
  volumetric stiffness c0 that keeps the displacement block well behaved.
"""

from __future__ import annotations

import ufl

from forms.energies.base import StrainEnergy, reference_stress
from forms.kinematics import Kinematics

FORMULATIONS = ("displacement", "mixed")


def formulation_for(energy: StrainEnergy) -> str:
    """The formulation an energy needs: `mixed` for incompressible energies, else `displacement`."""
    return "mixed" if energy.incompressible else "displacement"


def stored_energy_density(energy: StrainEnergy, k: Kinematics, q=None):
    """Π per unit reference volume for `energy` at kinematics `k` (q: the mixed pressure field)."""
    if energy.incompressible:
        if q is None:
            raise ValueError(
                f"energy '{energy.name}' is incompressible: it needs the mixed u–p formulation "
                f"(pass the pressure field q) or its nearly incompressible variant"
            )
        c0 = reference_stress(energy, k.axisymmetric)
        return energy.W(k) - c0 * ufl.ln(k.J) + q * (k.J - 1.0)
    if q is not None:
        raise ValueError(f"energy '{energy.name}' is compressible: it takes no pressure field")
    return energy.W(k)
