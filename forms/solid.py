"""A hyperelastic solid on a mesh: function spaces, unknowns and the stored-energy functional.

Glue between forms/ (UFL physics) and the solvers: it picks the formulation the energy needs
(displacement only, or Taylor–Hood u–p for incompressible energies), builds the unknown, the
deformation gradient and the stored energy ∫ Π dV (with 2πr for axisymmetric problems), and
makes Dirichlet conditions on marked boundaries. Scene-agnostic: the sphere, the dome and the
opened shell all use it.
"""

from __future__ import annotations

import basix.ufl
import numpy as np
import ufl
from dolfinx import fem
from petsc4py import PETSc

from forms.energies.base import StrainEnergy
from forms.energies.checks import check_energy
from forms.formulations import formulation_for, stored_energy_density
from forms.functionals import QuadratureMinimum
from forms.kinematics import F_3d, Kinematics, axisymmetric_F, axisymmetric_weight
from geometry.meshing import MeshedDomain
from parameters import ParameterError, check_choice, check_positive_int


PRESSURE_ELEMENTS = ("continuous", "discontinuous")
BASES = ("cartesian", "spherical")


def mixed_pair(cell, degree: int, gdim: int, pressure: str):
    """Stable displacement–pressure pairs.

    continuous:    Taylor–Hood, P_k/P_(k−1) (triangles) or Q_k/Q_(k−1) (quadrilaterals).
    discontinuous: pressure P_(k−1) discontinuous per element, so J = 1 is enforced element by
                   element (much more locally than Taylor–Hood, which only averages over the
                   patch of a vertex): Q_k/P_(k−1)^disc on quadrilaterals, and on triangles the
                   displacement enriched with the cubic bubble (the Crouzeix–Raviart P2+/P1^disc).
    """
    if pressure == "continuous":
        return (basix.ufl.element("Lagrange", cell, degree, shape=(gdim,)),
                basix.ufl.element("Lagrange", cell, degree - 1))
    if cell.name == "quadrilateral":
        return (basix.ufl.element("Lagrange", cell, degree, shape=(gdim,)),
                basix.ufl.element("DPC", cell, degree - 1, discontinuous=True))
    if degree != 2:
        raise ParameterError("degree", degree, "2 for the discontinuous-pressure element on triangles", "solid")
    scalar = basix.ufl.enriched_element([basix.ufl.element("Lagrange", cell, 2), basix.ufl.element("Bubble", cell, 3)])
    return (basix.ufl.blocked_element(scalar, shape=(gdim,)),
            basix.ufl.element("Lagrange", cell, 1, discontinuous=True))


class Solid:
    """Unknown w = u (displacement) or w = (u, q) (mixed), and the stored energy of `energy`."""

    def __init__(self, domain: MeshedDomain, energy: StrainEnergy, axisymmetric: bool = True,
                 degree: int = 2, quadrature_degree: int | None = None, pressure: str = "continuous",
                 basis: str = "cartesian"):
        self.domain = domain
        self.mesh = msh = domain.mesh
        check_energy(energy, "solid")      # once per law and parameters (forms.energies.checks)
        self.energy = energy
        self.axisymmetric = axisymmetric
        self.formulation = formulation_for(energy)
        self.degree = check_positive_int("degree", degree, "solid")
        if self.formulation == "mixed" and degree < 2:
            raise ParameterError("degree", degree,
                                 f"an integer >= 2 for the mixed (Taylor–Hood) formulation of '{energy.name}'",
                                 "solid")
        check_choice("pressure", pressure, PRESSURE_ELEMENTS, "solid")
        self.pressure_element = pressure
        gdim = msh.geometry.dim
        cell = msh.basix_cell()
        vector = basix.ufl.element("Lagrange", cell, degree, shape=(gdim,))
        if self.formulation == "mixed":
            vector, q_element = mixed_pair(cell, degree, gdim, pressure)
            self.space = fem.functionspace(msh, basix.ufl.mixed_element([vector, q_element]))
            self.w = fem.Function(self.space, name="state")
            self.u, self.q = ufl.split(self.w)
            self.u_space = self.space.sub(0)
        else:
            self.space = fem.functionspace(msh, vector)
            self.w = fem.Function(self.space, name="displacement")
            self.u, self.q = self.w, None
            self.u_space = self.space
        # The unknown's components: Cartesian (u_r, u_z), or spherical (u_R, u_Θ) about the origin,
        # in which a zero meridional displacement u·e_Θ = 0 is a plain Dirichlet condition on a
        # component (dolfinx 0.9 has no Dirichlet condition on a rotated component).
        check_choice("basis", basis, BASES, "solid")
        self.basis = basis
        self.u_components = self.u
        if basis == "spherical":
            x = ufl.SpatialCoordinate(msh)
            rho = ufl.sqrt(x[0] ** 2 + x[1] ** 2)
            s_, c_ = x[0] / rho, x[1] / rho   # sin Θ, cos Θ with Θ from the +z axis
            uc = self.u_components
            self.u = ufl.as_vector([s_ * uc[0] + c_ * uc[1], c_ * uc[0] - s_ * uc[1]])
        self.dw = ufl.TestFunction(self.space)
        self._fields: dict = {}
        self._min_J = None
        self.F = axisymmetric_F(self.u, msh) if axisymmetric else F_3d(self.u)
        self.kinematics = Kinematics(self.F, axisymmetric)
        self.quadrature_degree = quadrature_degree or 2 * degree
        md = {"quadrature_degree": self.quadrature_degree}
        self.dx = ufl.Measure("dx", domain=msh, subdomain_data=domain.cell_tags, metadata=md)
        self.ds = ufl.Measure("ds", domain=msh, subdomain_data=domain.facet_tags, metadata=md)
        self.volume_weight = axisymmetric_weight(msh) if axisymmetric else 1.0
        density = stored_energy_density(energy, self.kinematics, self.q)
        self.stored_energy = density * self.volume_weight * self.dx

    def num_dofs(self) -> int:
        imap = self.space.dofmap.index_map
        return imap.size_global * self.space.dofmap.index_map_bs

    def displacement_dofs(self) -> np.ndarray:
        """This rank's owned dofs of the displacement (all owned dofs unless mixed), as indices
        into the unknown's local array."""
        n_owned = self.space.dofmap.index_map.size_local * self.space.dofmap.index_map_bs
        if self.formulation != "mixed":
            return np.arange(n_owned, dtype=np.int32)
        dofs = np.asarray(self.space.sub(0).collapse()[1], dtype=np.int32)
        return np.sort(dofs[dofs < n_owned])

    def displacement_components(self) -> fem.Function:
        """The unknown's displacement components (e.g. (u_R, u_Θ) in the spherical basis) as a
        Lagrange P_k vector field; the same Function object every call."""
        if self.basis == "cartesian":
            return self.displacement()
        return self._lagrange_field("displacement_components", self.u_components)

    def displacement(self) -> fem.Function:
        """The displacement as a plain Lagrange P_k vector field (for output, point evaluation and
        boundary curves), interpolated from the unknown; the same Function object every call."""
        return self._lagrange_field("displacement", self.u)

    def _lagrange_field(self, name: str, expr) -> fem.Function:
        """`expr` interpolated into a P_k vector field, Function and Expression built once."""
        if name not in self._fields:
            V = fem.functionspace(self.mesh, ("Lagrange", self.degree, (self.mesh.geometry.dim,)))
            self._fields[name] = (fem.Function(V, name=name), fem.Expression(expr, V.element.interpolation_points()))
        f, e = self._fields[name]
        f.interpolate(e)
        return f

    def fix_component(self, marker, component: int, value: float = 0.0) -> fem.DirichletBC:
        """u[component] = value on the facets tagged `marker`."""
        fdim = self.mesh.topology.dim - 1
        facets = self.domain.facet_tags.find(int(marker))
        sub = self.u_space.sub(component)
        dofs = fem.locate_dofs_topological(sub, fdim, facets)
        return fem.dirichletbc(PETSc.ScalarType(value), dofs, sub)

    def fix_component_in_cells(self, marker, component: int, value: float = 0.0) -> fem.DirichletBC:
        """u[component] = value at every dof of the cells tagged `marker` (a region)."""
        cells = self.domain.cell_tags.find(int(marker))
        tdim = self.mesh.topology.dim
        self.mesh.topology.create_connectivity(tdim, tdim)
        sub = self.u_space.sub(component)
        dofs = fem.locate_dofs_topological(sub, tdim, cells)
        return fem.dirichletbc(PETSc.ScalarType(value), dofs, sub)

    def clamp(self, marker) -> list[fem.DirichletBC]:
        """u = 0 on the facets tagged `marker`."""
        return [self.fix_component(marker, i, 0.0) for i in range(self.mesh.geometry.dim)]

    def min_J(self) -> float:
        """Smallest det F over the quadrature points of all cells (reduced over ranks); the
        expression is compiled once and re-evaluated."""
        if self._min_J is None:
            self._min_J = QuadratureMinimum(self.kinematics.J, self.mesh, self.quadrature_degree)
        return self._min_J()

