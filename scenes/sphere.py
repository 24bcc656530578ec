"""The verification sphere: a thick incompressible neo-Hookean sphere inflated by an inner pressure.

Axisymmetric quarter section (upper hemisphere, the equator a symmetry plane), follower pressure
on the inner surface derived from the potential −p·V(u); the closed forms it is checked against
are workflows.models.closed_forms, the run workflows.sphere_inflation. They are the incompressible
neo-Hookean sphere's (its pressure maximum sets the load steps and the load scale), so that is the
one law the sphere takes: another would be stepped to, and compared with, a curve not its own.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from dolfinx import fem
from mpi4py import MPI
from petsc4py import PETSc

from forms.energies import make_energy
from forms.functionals import PointEvaluator, ScalarFunctional
from forms.loads import enclosed_volume
from forms.solid import Solid
from geometry.meshing import CELL_KINDS
from geometry.sphere import SphereMarker, thick_sphere_quarter
from parameters import ParameterError, Range, check, check_choice, check_positive_int, checked_fields
from parameters.declare import setting
from scenes.base import LoadedScene
from workflows.models import closed_forms


# the law of the closed forms (workflows.models.closed_forms): the only one the sphere verifies
VERIFIED_ENERGY = "neo_hookean_incompressible"
ENERGY_ALLOWED = (f"{VERIFIED_ENERGY} (the sphere inflation verifies the closed form of the incompressible "
                  "neo-Hookean sphere; other laws have none here: trace them with workflows.snap_through "
                  "--energy NAME --energy-param NAME=VALUE)")


@dataclass(frozen=True)
class InflationParams:
    """The verification sphere: geometry, material, mesh and load stepping."""

    A: float = setting(1.0, "inner radius", "length")
    ratio: float = setting(0.9, "inner / outer radius A/B")
    mu: float = setting(1.0, "shear modulus", "stress")
    energy: str = setting("neo_hookean_incompressible", "the strain energy: neo_hookean_incompressible only, the law "
                          "of the closed form")
    n_thickness: int = setting(4, "elements through the wall")
    n_meridian: int = setting(16, "elements along the quarter meridian")
    degree: int = setting(2, "displacement degree (pressure: degree − 1)", choices=(2, 3, 4))
    cell: str = setting("quadrilateral", "element shape", choices=CELL_KINDS)
    load_fraction: float = setting(0.95, "last pressure as a fraction of the closed-form maximum")
    steps: int = setting(19, "equal pressure steps up to load_fraction·P_max")

    def __post_init__(self):
        with checked_fields(self, "sphere_inflation"):   # a NaN or an infinity: refused by its range check
            self._check_ranges()

    def _check_ranges(self) -> None:
        owner = "sphere_inflation"
        if self.energy != VERIFIED_ENERGY:
            raise ParameterError("energy", self.energy, ENERGY_ALLOWED, owner)
        check_positive_int("n_thickness", self.n_thickness, owner)
        check_positive_int("n_meridian", self.n_meridian, owner)
        check_choice("degree", self.degree, (2, 3, 4), owner)
        check_choice("cell", self.cell, CELL_KINDS, owner)
        check("A", self.A, Range.positive(), owner)
        check("ratio", self.ratio, Range.open(0.0, 1.0), owner)
        check("mu", self.mu, Range.positive(), owner)
        check("load_fraction", self.load_fraction, Range(0.0, 1.0, False, False), owner)
        check_positive_int("steps", self.steps, owner)

    @property
    def B(self) -> float:
        return self.A / self.ratio


class InflatedSphere(LoadedScene):
    """Mesh, solid, pressure load and outputs of the verification sphere: the load is the
    pressure on the inner surface, its conjugate the half cavity's volume."""

    load_name = "pressure"

    def __init__(self, params: InflationParams, comm: MPI.Comm = MPI.COMM_WORLD, prefix: str = "sphere_"):
        self.params = p = params
        self.comm = comm
        self.domain = thick_sphere_quarter(p.A, p.B, p.n_thickness, p.n_meridian, order=2, cell=p.cell, comm=comm)
        energy = make_energy(p.energy, shear_modulus=p.mu)
        self.solid = s = Solid(self.domain, energy, axisymmetric=True, degree=p.degree)
        self.bcs = [s.fix_component(SphereMarker.AXIS, 0), s.fix_component(SphereMarker.EQUATOR, 1)]
        self.load = self.pressure = fem.Constant(self.domain.mesh, PETSc.ScalarType(0.0))
        ds_inner = s.ds(int(SphereMarker.INNER))
        # Volume of the half cavity (the quarter section revolved is the upper hemisphere).
        self.response = self.volume_form = enclosed_volume(s.u, s.F, ds_inner, axisymmetric=True, normal_sign=-1.0)
        self.half_volume = ScalarFunctional(self.volume_form, comm)
        self.V0 = self.half_volume()
        self.points = PointEvaluator(self.domain.mesh, np.array([[p.A, 0.0], [0.0, p.A]]))
        self.prefix = prefix

    @property
    def load_scale(self) -> float:
        """The closed-form pressure maximum of the sphere."""
        return closed_forms.sphere_pressure_maximum(self.params.ratio, self.params.mu)[1]

    def probes(self) -> dict[str, float]:
        """The inner stretch from the cavity volume, and at the equator and the pole."""
        eq, pole = self.inner_stretch_at_equator_and_pole()
        return {"lambda_a_fe": self.inner_stretch_from_volume(), "lambda_a_equator": eq, "lambda_a_pole": pole}

    def inner_stretch_from_volume(self) -> float:
        """λ_a of the sphere with the FE cavity volume: V_half = 2/3 π a³."""
        return float(np.cbrt(3.0 * self.half_volume() / (2.0 * np.pi)) / self.params.A)

    def inner_stretch_at_equator_and_pole(self) -> tuple[float, float]:
        u = self.points(self.solid.displacement())
        A = self.params.A
        return 1.0 + u[0, 0] / A, 1.0 + u[1, 1] / A
