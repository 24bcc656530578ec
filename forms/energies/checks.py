"""What a strain energy must be before a scene uses it, checked once per law and parameters.

A law written by hand can be wrong in ways the solver never reports: a W that is not zero, or
not stress-free, at F = I (a compressible law: the reference state is pre-stressed, and the first
Newton step diverges or the run "converges" to a pre-stressed shell); a `shear_modulus()` that is
not the small-strain shear modulus of W (the scene scales the moduli to it: every pressure comes
out off by the ratio); a `bulk_modulus()` that is not W's; a modulus declared without
unit="stress" (the scene's μ does not scale it, so `c = 0.2` means 0.2 Pa). Each is measured
here on the law at unit shear modulus (its moduli divided by the scene's μ: the same compiled
expressions for every μ: a fraction of a second once FFCx has compiled them) and refused as a
ParameterError naming the energy and what was measured (one line; exit 2 from a command line).
tests/test_energies.py checks the same properties of every registered law, more thoroughly.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from forms.energies.base import StrainEnergy
from parameters import ParameterError

SHEAR = 1e-5        # simple shear γ: P_12 = μ γ + O(γ³)
DILATATION = 1e-4   # uniform stretch 1 ± e (e this over κ/μ): mean stress = ±κ 3e + O(e²)
# a finite strain at which W must be linear in the moduli
F_FINITE = np.array([[1.12, 0.07, 0.0], [-0.05, 0.93, 0.0], [0.0, 0.0, 1.04]])


def check_energy(energy: StrainEnergy, owner: str | None = None) -> None:
    """Raise ParameterError("energy", …) if `energy` fails one of the checks above."""
    defect = _defect(energy)
    if defect is not None:
        raise ParameterError("energy", energy.name, defect, owner)


@lru_cache(maxsize=None)
def _defect(energy: StrainEnergy) -> str | None:
    from forms.energies.probe import EnergyProbe     # dolfinx: only where a law is about to be used

    mu = energy.shear_modulus()
    if not (math.isfinite(mu) and mu > 0.0):
        return f"a law with a finite positive shear_modulus() (it returns {mu!r})"
    unit = energy.with_moduli_scaled(1.0, mu)
    if not math.isclose(unit.shear_modulus(), 1.0, rel_tol=1e-9):
        return ("a law whose shear_modulus() is linear in its moduli (the parameters declared unit=\"stress\"): "
                f"with them divided by {mu:g} it returns {unit.shear_modulus():g}, not 1")
    probe = EnergyProbe(unit)
    eye = np.eye(3)
    w0, p0 = probe.W(eye), probe.P(eye)
    if abs(w0) > 1e-10:
        return f"a law with W(I) = 0 (W(I) = {w0:.3g} μ)"
    if np.abs(p0).max() > 1e-8:
        return (f"a law whose reference state is stress-free, P(I) = ∂W/∂F(I) = 0 (its largest entry is "
                f"{np.abs(p0).max():.3g} μ{'' if energy.incompressible else '; a compressible law needs a volumetric term that cancels it'})")
    F = eye.copy()
    F[0, 1] = SHEAR
    shear = probe.P(F)[0, 1] / SHEAR
    if not math.isclose(shear, 1.0, rel_tol=1e-4):
        return (f"a law whose shear_modulus() is W's small-strain shear modulus (W gives {shear * mu:.6g}, "
                f"shear_modulus() says {mu:.6g})")
    kappa = energy.bulk_modulus()
    if not energy.incompressible:
        # central difference, the stretch well inside W's nonlinear scale (~ κ/μ: J^(−2β) with β ~ κ/μ)
        e = DILATATION / max(1.0, kappa / mu)
        mean = [np.trace(probe.P((1.0 + sign * e) * eye)) / 3.0 for sign in (1.0, -1.0)]
        bulk = (mean[0] - mean[1]) / 2.0 / (3.0 * e) * mu
        if not math.isclose(bulk, kappa, rel_tol=1e-3):
            return (f"a law whose bulk_modulus() is W's small-strain bulk modulus (W gives {bulk:.6g}, "
                    f"bulk_modulus() says {kappa:.6g})")
    doubled = EnergyProbe(unit.with_moduli_scaled(2.0)).W(F_FINITE)
    single = probe.W(F_FINITE)
    if not (math.isfinite(single) and math.isfinite(doubled)):
        # e.g. Gent's log(1 − (I1 − 3)/Jm) beyond its limit: no scene's strains stay below this one
        i1 = float(np.sum(F_FINITE**2)) - 3.0
        return (f"a law defined at moderate strains: W is {single:.6g} at a strain of about 10 % (I1 − 3 = {i1:.3g}), "
                "which every scene exceeds (a limit of the law, such as Gent's Jm, below it?)")
    if not math.isclose(doubled, 2.0 * single, rel_tol=1e-8, abs_tol=1e-14):
        moduli = ", ".join(type(energy).stress_parameters())
        return (f"a law whose W is linear in its moduli (declared unit=\"stress\": {moduli}): doubling them "
                f"multiplies W by {doubled / single:.6g} at a finite strain; a parameter that scales a term of W "
                "like a modulus must be declared unit=\"stress\" too")
    return None
