"""The dome past its first non-axisymmetric bifurcation: the dome scene with its state a few
coupled Fourier harmonics (forms.coupled_harmonics) instead of one axisymmetric field.

Same mesh, element, material, clamped base and cavity load as scenes.dome for the same
DomeParams; the unknown carries the harmonics n = 0, m, 2m, … of one symmetry class. On the
axisymmetric path every n ≥ 1 amplitude stays zero to rounding (the residual has no component
there; B = 26 reaches 1e−14 mm before its bifurcation),
and the tangent is block diagonal with the blocks of forms.harmonic: the inertia of the path
counts the unstable harmonics, so the bifurcation the harmonic study found is a rise of the
negative pivots here — the check that the two models agree. With `imperfect`, the reference
shape carries the stress-free displacement `scene.imperfection` (set it before the path).
"""

from __future__ import annotations

import numpy as np
from dolfinx import fem
from mpi4py import MPI
from petsc4py import PETSc

from forms.coupled_harmonics import CoupledHarmonics
from forms.fourier import axis_conditions
from forms.functionals import PointEvaluator, ScalarFunctional
from geometry.dome import DomeMarker
from scenes.dome import KPA, ML, DomeParams, DomeParamsScene


class DomeHarmonicsScene(DomeParamsScene):
    """The cavity pressure as the load, the cavity volume as its conjugate; `solid` is the
    CoupledHarmonics model (the same duck type as forms.solid.Solid for the path follower)."""

    load_name = "pressure"

    def __init__(self, params: DomeParams, wave_numbers=(0, 2, 4), n_angles: int = 8, imperfect: bool = False,
                 comm: MPI.Comm = MPI.COMM_WORLD):
        if params.ring or params.cell != "triangle":
            raise ValueError("the coupled-harmonics dome is the clamped dome on triangles")
        self.params, self.comm = params, comm
        p = params
        self.geometry = g = p.geometry
        self.domain = self.section_mesh()
        self.energy = p.make_energy()
        self.solid = s = CoupledHarmonics(self.domain, self.energy, wave_numbers, n_angles, p.degree,
                                          p.pressure_element, imperfect=imperfect)
        self.imperfection = s.imperfection
        self.bcs = self._conditions()
        self.load = self.pressure = fem.Constant(self.domain.mesh, PETSc.ScalarType(0.0))
        self.response = self.volume_form = s.enclosed_volume(s.ds(int(DomeMarker.OUTER)), normal_sign=-1.0)
        self.cavity_volume = ScalarFunctional(self.volume_form, comm)
        self.V0 = self.cavity_volume()
        self._pole = PointEvaluator(self.domain.mesh, np.array([g.pole_outer]))
        # the axisymmetric part (n = 0) as a plain Function for the pole's point value, its dof
        # map built once
        V0, self._n0_dofs = s.space.sub(0).collapse()
        self._n0 = fem.Function(V0)

    def _conditions(self) -> list:
        """Clamped base for every harmonic; on the axis the regularity of each wave number
        (forms.fourier.axis_conditions; n = 0 has only (U_r, U_z): U_r = 0)."""
        s, tags = self.solid, self.domain.facet_tags
        fdim = self.domain.mesh.topology.dim - 1
        bcs = []
        for i, n in enumerate(s.wave_numbers):
            V = s.displacement_space(i)
            ncomp = 2 if n == 0 else 3
            fixed = [(DomeMarker.BASE, c) for c in range(ncomp)]
            fixed += [(DomeMarker.AXIS, 0)] if n == 0 else [(DomeMarker.AXIS, c) for c in axis_conditions(n)]
            for marker, c in fixed:
                dofs = fem.locate_dofs_topological(V.sub(c), fdim, tags.find(int(marker)))
                bcs.append(fem.dirichletbc(PETSc.ScalarType(0.0), dofs, V.sub(c)))
        return bcs

    def set_imperfection(self, shape: np.ndarray | None, amplitude: float = 1.0) -> None:
        """u_imp = amplitude × shape (this rank's array of w's layout; None: the perfect dome),
        back in the unloaded state, with the reference cavity volume of that shape."""
        if self.imperfection is None:
            raise ValueError("the scene was built without an imperfection (imperfect=False)")
        self.imperfection.x.array[:] = 0.0 if shape is None else amplitude * shape
        self.imperfection.x.scatter_forward()
        self.reset()
        self.V0 = self.cavity_volume()

    def harmonic_amplitude(self, index: int, values: np.ndarray | None = None) -> float:
        """max over the nodes of |U^n| = |(U_r, U_z, U_θ)| of harmonic number `index` (mm), of the
        state or of `values` (an array of w's layout, e.g. a mode): how far it is from axisymmetric there."""
        s = self.solid
        x = s.w.x.array if values is None else values
        comps = s.component_dofs(index)
        if s.wave_numbers[index] == 0:
            ur, uz, ut = x[comps[0]], x[comps[1]], 0.0
        else:       # ζ = (s, U_z, d): U_r = (s + d)/2, U_θ = (s − d)/2 (forms.fourier)
            ur, uz, ut = 0.5 * (x[comps[0]] + x[comps[2]]), x[comps[1]], 0.5 * (x[comps[0]] - x[comps[2]])
        mag = np.sqrt(ur**2 + uz**2 + ut**2)
        return self.comm.allreduce(float(np.max(mag)) if mag.size else 0.0, op=MPI.MAX)

    def probes(self) -> dict[str, float]:
        """The pressure (kPa), the cavity volume change (ml), the pole's u_z (mm; only n = 0 moves
        the axis) and depth below the base plane, each harmonic's amplitude and the smallest det F."""
        s = self.solid
        self._n0.x.array[:] = s.w.x.array[self._n0_dofs]
        uz = float(self._pole(self._n0)[0, 1])
        out = {"p_kPa": float(self.pressure.value) * KPA, "dV_ml": (self.cavity_volume() - self.V0) * ML,
               "pole_uz_mm": uz, "pole_depth": self.pole_depth(uz)}
        for i, n in enumerate(s.wave_numbers[1:], start=1):
            out[f"amp{n}_mm"] = self.harmonic_amplitude(i)
        out["min_J"] = s.min_J()
        return out
