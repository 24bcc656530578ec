"""The dome with its inertia: the dome scene driven in time (a DynamicScene).

The cavity pressure p is the load; under a drive it is an unknown of the time stepper
(solvers.cavity_dynamics), so the residual takes it as an argument. Only the dome's own inertia
is modelled (the water's added mass is not). Units: mm, Pa, g, s (forces µN).
"""

from __future__ import annotations

import ufl
from dolfinx import fem

from forms.inertia import inertial_work
from forms.time_levels import residual_at_levels
from parameters import Range, check
from scenes.dome import DomeScene
from solvers.snes import assemble_load_vector

DENSITY = 1.1e-3        # g/mm³: silicone, ~1.1 g/cm³ (thesis §4.1)


class DynamicDome:
    """The dome scene's forms at the time integrator's levels and its inertia (the dome scene
    itself is quasi-static); everything else is the dome scene's."""

    def __init__(self, scene: DomeScene, density: float = DENSITY):
        self.scene, self.density = scene, check("density", density, Range.positive(), "dynamic_snap")
        self.params, self.comm, self.domain, self.solid, self.bcs = (scene.params, scene.comm, scene.domain,
                                                                     scene.solid, scene.bcs)
        s = scene.solid
        dw = ufl.TestFunction(s.space)
        self._R_int = ufl.derivative(s.stored_energy, s.w, dw)
        self._R_vol = ufl.derivative(scene.volume_form, s.w, dw)
        self._dw = dw

    @property
    def loads(self) -> dict[str, fem.Constant]:
        return self.scene.loads

    @property
    def potential(self) -> ufl.Form:
        return self.scene.potential

    def probes(self) -> dict[str, float]:
        return self.scene.probes()

    def num_dofs(self) -> int:
        return self.scene.num_dofs()

    def residual_at(self, w_alpha, w_end, p):
        """Internal forces at the α-level displacement with the mixed pressure at t_{n+1} (its
        equation J = 1 imposed at t_{n+1}, forms.time_levels), minus the cavity load p·δV at the
        α-level."""
        s = self.solid
        if s.formulation != "mixed":
            return ufl.replace(self._R_int - p * self._R_vol, {s.w: w_alpha})
        internal = residual_at_levels(self._R_int, s.w, self._dw, w_alpha, w_end, s.mesh.geometry.dim, mixed=True)
        return internal - p * ufl.replace(self._R_vol, {s.w: w_alpha})

    def inertia(self, a, dw):
        s = self.solid
        return inertial_work(self.density, a, dw, s.mesh.geometry.dim, s.volume_weight, s.dx)

    def volume(self, w):
        return ufl.replace(self.scene.volume_form, {self.solid.w: w})

    def stored_energy(self, w):
        return ufl.replace(self.solid.stored_energy, {self.solid.w: w})

    def force_scale(self) -> float:
        """|P_scale δV|: the cavity load's force norm at the scene's pressure scale (Newton's
        residual tolerance is relative to it)."""
        s = self.solid
        g = assemble_load_vector(fem.form(ufl.derivative(self.scene.volume_form, s.w, self._dw)), self.bcs)
        value = g.norm()
        g.destroy()
        return self.scene.load_scale * value
