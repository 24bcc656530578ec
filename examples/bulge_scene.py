"""A new scene in one file: the bulge test — a clamped circular sheet inflated from below.

A disc of radius a and thickness t (its meridional section the rectangle 0 ≤ r ≤ a, 0 ≤ z ≤ t),
clamped on its rim r = a and inflated by a fluid under its bottom face: the load is the fluid's
pressure p, its conjugate the volume V swept by the bottom face (a follower pressure from the
potential −p·V). A thin neo-Hookean sheet inflates to a pressure maximum and then bulges on at
falling pressure, so pressure control stops where arc length goes on.

This is the file README's "Adding a scene" walks through: a parameter dataclass with declared
fields, the gmsh section, and a LoadedScene that builds the solid, its conditions and its load.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from enum import IntEnum

import gmsh
import numpy as np
from dolfinx import fem
from mpi4py import MPI
from petsc4py import PETSc

from forms.energies import build_energy
from forms.functionals import PointEvaluator, ScalarFunctional
from forms.loads import enclosed_volume
from forms.solid import Solid
from geometry.meshing import generate, gmsh_model, to_dolfinx
from parameters import ParameterError, Range, check, check_field_types, check_positive_int
from parameters.declare import setting
from scenes.base import LoadedScene


class BulgeMarker(IntEnum):
    SOLID = 1
    BOTTOM = 11     # z = 0, wetted by the fluid
    TOP = 12        # z = t, free
    RIM = 13        # r = a, clamped
    AXIS = 14       # r = 0


def bulge_sheet(a: float, t: float, n_thickness: int, n_radial: int, comm: MPI.Comm):
    """Structured quadratic quadrilaterals on the section [0, a] × [0, t]."""
    with gmsh_model("bulge", comm) as building:
        if building:
            geo = gmsh.model.geo
            p = [geo.addPoint(0, 0, 0), geo.addPoint(a, 0, 0), geo.addPoint(a, t, 0), geo.addPoint(0, t, 0)]
            bottom, rim, top, axis = (geo.addLine(p[0], p[1]), geo.addLine(p[1], p[2]), geo.addLine(p[2], p[3]),
                                      geo.addLine(p[3], p[0]))
            surface = geo.addPlaneSurface([geo.addCurveLoop([bottom, rim, top, axis])])
            geo.synchronize()
            for curve, n in ((bottom, n_radial), (top, n_radial), (rim, n_thickness), (axis, n_thickness)):
                gmsh.model.mesh.setTransfiniteCurve(curve, n + 1)
            gmsh.model.mesh.setTransfiniteSurface(surface)
            gmsh.model.addPhysicalGroup(2, [surface], BulgeMarker.SOLID, "solid")
            for curve, m in ((bottom, BulgeMarker.BOTTOM), (top, BulgeMarker.TOP), (rim, BulgeMarker.RIM),
                             (axis, BulgeMarker.AXIS)):
                gmsh.model.addPhysicalGroup(1, [curve], m, m.name.lower())
            generate(2, 2, "quadrilateral")
        return to_dolfinx(comm, BulgeMarker, {"geometry": "bulge_sheet", "a": a, "t": t,
                                              "n_thickness": n_thickness, "n_radial": n_radial})


@dataclass(frozen=True)
class BulgeParams:
    """The sheet, its material, its mesh and how far to inflate it."""

    a: float = setting(10.0, "radius of the sheet", "mm")
    t: float = setting(0.5, "thickness of the sheet", "mm")
    mu: float = setting(48e3, "small-strain shear modulus", "Pa")
    energy: str = setting("neo_hookean_incompressible", "a registered strain energy (forms.energies)")
    # the energy's further parameters (--energy-param NAME=VALUE): its moduli as weights, scaled
    # together to the shear modulus mu
    energy_params: dict = setting(default_factory=dict, text="further parameters of the energy", option=False)
    n_thickness: int = setting(2, "elements through the thickness")
    n_radial: int = setting(40, "elements along the radius")
    stop_height: float = setting(1.8, "stop when the pole has risen this many radii")
    max_steps: int = setting(60, "path steps at most")

    def __post_init__(self):
        owner = "bulge"
        check_field_types(self, owner)
        check("a", self.a, Range.positive(), owner)
        check("t", self.t, Range(0.0, 0.5 * self.a, False, True), owner)
        check("mu", self.mu, Range.positive(), owner)
        check_positive_int("n_thickness", self.n_thickness, owner)
        check_positive_int("n_radial", self.n_radial, owner)
        check("stop_height", self.stop_height, Range.positive(), owner)
        check_positive_int("max_steps", self.max_steps, owner)
        if not isinstance(self.energy_params, dict):
            raise ParameterError("energy_params", self.energy_params, "a table of the energy's parameters", owner)
        # an unknown energy, or a parameter it does not have, fails here in one line
        build_energy(self.energy, self.energy_params, shear_modulus=self.mu, modulus_option="--mu")

    def estimated_dofs(self) -> int:
        """The unknowns of the mesh (P2 displacement on the quadrilaterals' 9 nodes, 3 pressure dofs
        per cell), known before it is built: path_cli refuses a mesh above the budget with it."""
        return 2 * (2 * self.n_thickness + 1) * (2 * self.n_radial + 1) + 3 * self.n_thickness * self.n_radial

    def as_dict(self) -> dict:
        return asdict(self)


class BulgeScene(LoadedScene):
    """The sheet, clamped on its rim, under the fluid's pressure on its bottom face."""

    load_name = "pressure"

    def __init__(self, params: BulgeParams, comm: MPI.Comm = MPI.COMM_WORLD):
        self.params = p = params
        self.comm = comm
        self.domain = bulge_sheet(p.a, p.t, p.n_thickness, p.n_radial, comm)
        energy = build_energy(p.energy, p.energy_params, shear_modulus=p.mu, modulus_option="--mu")
        self.solid = s = Solid(self.domain, energy, axisymmetric=True, degree=2, pressure="discontinuous")
        self.bcs = [s.fix_component(BulgeMarker.AXIS, 0), *s.clamp(BulgeMarker.RIM)]
        self.load = fem.Constant(self.domain.mesh, PETSc.ScalarType(0.0))
        # the fluid lies outside the solid, below it: V(u) − V(0) is the volume the bottom face sweeps
        self.response = enclosed_volume(s.u, s.F, s.ds(int(BulgeMarker.BOTTOM)), True, normal_sign=-1.0)
        self.volume = ScalarFunctional(self.response, comm)
        self.V0 = self.volume()
        self.pole = PointEvaluator(self.domain.mesh, np.array([[0.0, 0.0]]))

    @property
    def load_scale(self) -> float:
        """μ t / a: the order of a membrane's inflation pressure."""
        return self.params.mu * self.params.t / self.params.a

    def probes(self) -> dict[str, float]:
        """The pressure (kPa), the volume under the sheet (ml) and the pole's rise (in radii)."""
        uz = float(self.pole(self.solid.displacement())[0, 1])
        return {"p_kPa": float(self.load.value) * 1e-3, "dV_ml": (self.volume() - self.V0) * 1e-3,
                "pole_height": uz / self.params.a}

    def done(self, row: dict) -> str | None:
        """Where the path ends: the pole has risen stop_height radii."""
        return "pole_height_reached" if row["pole_height"] >= self.params.stop_height else None
