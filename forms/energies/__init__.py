"""Strain energies, registered by name.

To add a material: copy one of the files here (e.g. gent.py), change the UFL in `W` and the
declared parameters, keep the `@register` decorator, and import the module below. The generic
tests in tests/test_energies.py then check it automatically (stress-free reference state,
objectivity, small-strain moduli, UFL stress against finite differences).
"""

from forms.energies import gent, mooney_rivlin, nearly_incompressible, neo_hookean, ogden
from forms.energies.base import REGISTRY, StrainEnergy, build_energy, make_energy, reference_stress

# Importing a module registers its energies; list them here so the registry is complete.
ENERGY_MODULES = (neo_hookean, mooney_rivlin, ogden, gent, nearly_incompressible)

__all__ = ["ENERGY_MODULES", "REGISTRY", "StrainEnergy", "build_energy", "make_energy", "reference_stress"]
