"""The total potential of one Fourier harmonic n of perturbation about an axisymmetric state.

A perturbation ζ of the meridional solid carries three displacement components (and, for a mixed
solid, a pressure) times cos nΘ and sin nΘ (forms.fourier). Integrated over Θ, the potential of
the perturbed state is the energy of the cosine and the sine parts (the cross terms vanish), so
its second variation in ζ at ζ = 0 is the harmonic-n Hessian H_n: stored energy minus p times
the enclosed volume of every pressure-loaded surface. M_n is the mass of a unit density over the
same perturbations. The solver that factorises them is solvers.harmonic_stability.
"""

from __future__ import annotations

import basix.ufl
import ufl
from dolfinx import fem
from petsc4py import PETSc

from forms.formulations import stored_energy_density
from forms.fourier import circumferential_weight, harmonic
from forms.kinematics import Kinematics, as_3d_vector
from forms.loads import nanson
from forms.solid import Solid, mixed_pair


class HarmonicPerturbation:
    """The harmonic-n perturbations of `solid` at its current state: their space, the Hessian
    `hessian` and the mass `mass` (UFL bilinear forms), with the wave number `n` a Constant.

    `pressure_loads`: (p, ds, normal_sign) for each fluid-loaded surface: p a fem.Constant (read
    at evaluation time), ds the surface measure, normal_sign as in forms.loads.enclosed_volume.
    """

    def __init__(self, solid: Solid, pressure_loads):
        if not solid.axisymmetric:
            raise ValueError("harmonic stability needs an axisymmetric solid")
        s = solid
        msh = s.mesh
        cell = msh.basix_cell()
        self.mixed = s.formulation == "mixed"
        if self.mixed:
            vec, q_el = mixed_pair(cell, s.degree, 3, s.pressure_element)
            self.space = Z = fem.functionspace(msh, basix.ufl.mixed_element([vec, q_el]))
            self.zeta = fem.Function(Z, name="zeta")     # stays zero: the Hessian is taken at ζ = 0
            zu, zq = ufl.split(self.zeta)
            self.u_space = Z.sub(0)
            q_sub, _ = Z.sub(1).collapse()
            self.n_pressure = q_sub.dofmap.index_map.size_global * q_sub.dofmap.index_map_bs
        else:
            self.space = Z = fem.functionspace(msh, ("Lagrange", s.degree, (3,)))
            self.zeta = fem.Function(Z, name="zeta")
            zu, zq = self.zeta, None
            self.u_space = Z
            self.n_pressure = 0
        self.n = fem.Constant(msh, PETSc.ScalarType(0.0))
        h = harmonic(zu, self.n, msh)
        weight = circumferential_weight(msh)
        F0, q0 = s.F, s.q
        energy = stored_energy_density(s.energy, Kinematics(F0 + h.dF_c), None if q0 is None else q0 + zq)
        energy += stored_energy_density(s.energy, Kinematics(F0 + h.dF_s), q0)
        phi = energy * weight * s.dx
        X = ufl.SpatialCoordinate(msh)
        N = ufl.FacetNormal(msh)
        x0 = as_3d_vector(X + s.u)
        for p, ds, sign in pressure_loads:
            for du, dF in ((h.du_c, h.dF_c), (h.du_s, h.dF_s)):
                volume = sign / 3.0 * ufl.dot(x0 + du, nanson(F0 + dF, N))
                phi -= p * volume * weight * ds
        self.potential = phi
        dz, tz = ufl.TestFunction(Z), ufl.TrialFunction(Z)
        self.hessian = ufl.derivative(ufl.derivative(phi, self.zeta, dz), self.zeta, tz)
        dzu = ufl.split(dz)[0] if self.mixed else dz
        tzu = ufl.split(tz)[0] if self.mixed else tz
        hd, ht = harmonic(dzu, self.n, msh), harmonic(tzu, self.n, msh)
        self.mass = (ufl.dot(hd.du_c, ht.du_c) + ufl.dot(hd.du_s, ht.du_s)) * weight * s.dx
