"""Scene U: the paper's opened spherical shell (and the closed shell of the breathing test).

Nondimensional (the paper's §7): inner radius 1, shear modulus μ_r (= μ/μ0), density 1, time unit
γ = sqrt(ρ0 R_I²/μ0). Compressible neo-Hookean of the paper (its eq. 15–16), displacement
formulation, P2 on curved quadrilaterals, unknowns in the local spherical basis (u_R, u_Θ) so that
the paper's support u·e_Θ = 0 on the polar region is a plain Dirichlet condition on u_Θ:

    support "paper":   u_Θ = 0 on 0 ≤ Θ ≤ Θ_s, radial motion free (the paper's g(Θ_s) = 0)
    support "clamped": u = 0 on 0 ≤ Θ ≤ Θ_s

On the axis u_r = 0, i.e. u_Θ = 0 at Θ = 0. The rim Θ = Θ_op carries a dead meridional traction
p̂ μ e_Θ (tension) in the forward picture.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI
from petsc4py import PETSc

from forms.energies import make_energy
from forms.inertia import inertial_work, kinetic_energy
from forms.kinematics import axisymmetric_weight
from forms.loads import dead_traction_work
from geometry.opened_shell import ShellMarker, closed_shell, opened_shell
from parameters import Range, check, check_choice, check_positive_int
from solvers.functionals import PointEvaluator, ScalarFunctional
from solvers.solid import Solid

SUPPORTS = ("paper", "clamped")
# The paper's reported numbers (for comparison only): collapse times in units of γ.
PAPER_T_STAR_POLAR = 0.0096
PAPER_T_STAR_RADIAL = 0.09


@dataclass(frozen=True)
class ShellParams:
    """The opened shell: geometry, material, load, support and mesh (defaults: the paper's)."""

    R_I: float = 1.0
    thickness: float = 0.02
    theta_op: float = math.pi - math.pi / 36
    theta_s: float = math.pi / 45
    nu: float = 0.49
    mu_r: float = 1.0
    rho: float = 1.0
    p_hat: float = 2e-4
    support: str = "paper"
    # the mesh: chosen by `unfolding_studies convergence` (every headline within 0.5 % of its
    # converged reference at the default run's cost, see results/unfolding/convergence/front.json)
    n_thickness: int = 3
    n_meridian: int = 96
    n_support: int = 12         # elements along the polar support region (0: the uniform element size)
    grading: float = 1.0
    bump: float = 0.05          # < 1: elements refined toward the support edge and the rim

    def __post_init__(self):
        owner = "unfolding"
        check("R_I", self.R_I, Range.positive(), owner)
        check("thickness", self.thickness, Range.positive(), owner)
        check("nu", self.nu, Range.open(0.0, 0.5), owner)
        check("mu_r", self.mu_r, Range.positive(), owner)
        check("rho", self.rho, Range.positive(), owner)
        check("p_hat", self.p_hat, Range(0.0, 0.1, True, True), owner)
        check_choice("support", self.support, SUPPORTS, owner)
        check_positive_int("n_thickness", self.n_thickness, owner)
        check_positive_int("n_meridian", self.n_meridian, owner)
        check("theta_op", self.theta_op, Range(0.0, math.pi, False, False), owner)
        check("theta_s", self.theta_s, Range.open(0.0, self.theta_op), owner)

    @property
    def R_O(self) -> float:
        return self.R_I + self.thickness

    def as_dict(self) -> dict:
        return asdict(self)


class ShellScene:
    """Mesh, solid, supports, rim load, inertia and observables of the opened (or closed) shell."""

    def __init__(self, params: ShellParams, comm: MPI.Comm = MPI.COMM_WORLD, closed: bool = False):
        self.params = p = params
        self.comm = comm
        self.closed = closed
        if closed:
            self.domain = closed_shell(p.R_I, p.R_O, p.n_thickness, p.n_meridian, comm=comm)
        else:
            self.domain = opened_shell(p.R_I, p.R_O, p.theta_s, p.theta_op, p.n_thickness, p.n_meridian,
                                       n_support=p.n_support or None, grading=p.grading, bump=p.bump, comm=comm)
        energy = make_energy("neo_hookean", mu=p.mu_r, nu=p.nu)
        self.solid = s = Solid(self.domain, energy, axisymmetric=True, degree=2, basis="spherical")
        # u_r = 0 on the axis ⇔ u_Θ = 0 there (e_r ∥ e_Θ at Θ = 0, π)
        self.bcs = [s.fix_component(ShellMarker.AXIS, 1)]
        if not closed:
            self.bcs.append(s.fix_component_in_cells(ShellMarker.SUPPORT, 1))
            if p.support == "clamped":
                self.bcs.append(s.fix_component_in_cells(ShellMarker.SUPPORT, 0))
        msh = self.domain.mesh
        self.weight = axisymmetric_weight(msh)
        self.load_scale = fem.Constant(msh, PETSc.ScalarType(0.0 if closed else 1.0))
        x = ufl.SpatialCoordinate(msh)
        rho_x = ufl.sqrt(x[0] ** 2 + x[1] ** 2)
        e_theta = ufl.as_vector([x[1] / rho_x, -x[0] / rho_x])
        self.traction = self.load_scale * p.p_hat * p.mu_r * e_theta
        self.potential = s.stored_energy
        if not closed:
            self.potential = self.potential + dead_traction_work(self.traction, s.u, s.ds(int(ShellMarker.RIM)), True)
        self.residual = ufl.derivative(self.potential, s.w, s.dw)
        # observables
        if not closed:
            ds_rim = s.ds(int(ShellMarker.RIM))
            area = ScalarFunctional(1.0 * self.weight * ds_rim, comm)()
            self.rim_meridional = ScalarFunctional(s.u_components[1] / area * self.weight * ds_rim, comm)
            self.rim_radial_mean = ScalarFunctional(s.u_components[0] / area * self.weight * ds_rim, comm)
            ti = p.theta_op
            self.rim_points = PointEvaluator(msh, np.array([[p.R_I * math.sin(ti), p.R_I * math.cos(ti)],
                                                            [p.R_O * math.sin(ti), p.R_O * math.cos(ti)],
                                                            [0.0, p.R_I]]))
        volume = ScalarFunctional(1.0 * self.weight * s.dx, comm)()
        self.mean_radial = ScalarFunctional(s.u_components[0] / volume * self.weight * s.dx, comm)
        self.mass_measure = ScalarFunctional(self.weight * s.dx, comm)   # reference volume

    # --- dynamics -------------------------------------------------------------------------
    def inertia(self, a, dw):
        return inertial_work(self.params.rho, a, dw, 2, self.weight, self.solid.dx)

    def residual_at(self, w_alpha, w_end):
        """The static residual with the state replaced (displacement formulation: one level)."""
        return ufl.replace(self.residual, {self.solid.w: w_alpha})

    def stored_energy(self, w):
        return ufl.replace(self.solid.stored_energy, {self.solid.w: w})

    def kinetic(self, v):
        return kinetic_energy(self.params.rho, v, 2, self.weight, self.solid.dx)

    # --- observables ----------------------------------------------------------------------
    def rim_radial_inner(self) -> float:
        """u_R at (R_I, Θ_op): the paper's ε j(Y_I, Θ_op)."""
        return float(self.rim_points(self.solid.displacement_components())[0, 0])

    def probes(self) -> dict[str, float]:
        """u_R at the inner and outer rim corners and the axial displacement of the north pole."""
        uc = self.rim_points(self.solid.displacement_components())
        # at the north pole e_R = e_z: u_z = u_R there
        return {"rim_u_R_inner": float(uc[0, 0]), "rim_u_R_outer": float(uc[1, 0]), "pole_u_z": float(uc[2, 0])}

    def num_dofs(self) -> int:
        return self.solid.num_dofs()
