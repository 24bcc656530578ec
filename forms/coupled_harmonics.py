"""A body of revolution in a non-axisymmetric state: a few coupled Fourier harmonics.

forms.fourier linearises about an axisymmetric state, one harmonic at a time. Past a bifurcation
the harmonics couple, so here the state itself is a truncated Fourier series in the
circumferential angle Θ over the wave numbers n ∈ {0, m, 2m, …} of one symmetry class,

    u = Σ_n [U_r^n cos nΘ e_r + U_z^n cos nΘ e_z + U_θ^n sin nΘ e_θ],     q = Σ_n Q^n cos nΘ,

mirror-symmetric about Θ = 0 and invariant under a turn by 2π/m (n = 0 carries no torsion).
Grad u is linear in u, so at any angle F(Θ) = I + Σ_n [δF_c^n cos nΘ + δF_s^n sin nΘ] with the
amplitudes of forms.fourier.harmonic, and the total potential is the nonlinear energy integrated
over Θ. The integrand is even and 2π/m-periodic in Θ: the midpoint rule on K angles of
[0, π/m], weight 2π/K each, is the full-period rule on 2mK angles, exact for trigonometric
polynomials of degree < 2mK and spectrally accurate otherwise. Nothing is linearised by hand:
the residual and the tangent are ufl.derivative of this potential, like every other scene's.

A stress-free shape imperfection (`imperfect`: u_imp, a displacement in the same space that the
caller sets, e.g. a buckling mode times an amplitude) makes the reference shape X + u_imp: the elastic deformation is then
F_e = F F_imp⁻¹ with F = I + Grad(u_imp + u), F_imp = I + Grad u_imp, and every density is taken
per imperfect volume (× det F_imp).
"""

from __future__ import annotations

import math

import basix.ufl
import numpy as np
import ufl
from dolfinx import fem

from forms.energies.base import reference_stress
from forms.fourier import harmonic
from forms.functionals import QuadratureMinimum
from forms.kinematics import Kinematics, radius
from forms.solid import mixed_pair
from geometry.meshing import MeshedDomain
from parameters import ParameterError


def check_wave_numbers(wave_numbers, owner: str) -> tuple[int, ...]:
    """0, m, 2m, …: one symmetry class, starting at the axisymmetric part."""
    ns = tuple(wave_numbers)
    m = ns[1] if len(ns) > 1 else 0
    if len(ns) < 2 or ns[0] != 0 or m < 1 or ns != tuple(range(0, m * len(ns), m)):
        raise ParameterError("harmonics", ",".join(map(str, ns)), "0, m, 2m, … (at least 0 and m >= 1)", owner)
    return ns


class CoupledHarmonics:
    """The unknown w (displacement and pressure amplitudes of every harmonic), the stored energy
    ∫ Π dV over the whole body, the deformation gradient at each integration angle and the
    enclosed-volume functional of a pressure-loaded surface. Mixed u–p (incompressible energies)
    only: the dome's model."""

    def __init__(self, domain: MeshedDomain, energy, wave_numbers=(0, 2, 4), n_angles: int = 8,
                 degree: int = 2, pressure: str = "discontinuous", imperfect: bool = False):
        if not energy.incompressible:
            raise ParameterError("energy", energy.name, "an incompressible energy (the mixed u–p dome model)",
                                 "coupled_harmonics")
        self.domain, self.mesh, self.energy = domain, domain.mesh, energy
        self.wave_numbers = ns = check_wave_numbers(wave_numbers, "coupled_harmonics")
        self.m = ns[1]
        if not isinstance(n_angles, int) or n_angles < 1:
            raise ParameterError("n_angles", n_angles, "an integer >= 1", "coupled_harmonics")
        self.n_angles, self.degree = n_angles, degree
        msh = self.mesh
        cell = msh.basix_cell()
        elements = []
        for n in ns:
            vec, q_el = mixed_pair(cell, degree, 2 if n == 0 else 3, pressure)
            elements += [vec, q_el]
        self.space = Z = fem.functionspace(msh, basix.ufl.mixed_element(elements))
        self.w = fem.Function(Z, name="harmonics")
        self.dw = ufl.TestFunction(Z)
        self._dofs: dict = {}      # collapsed sub-space dof maps, built once (a collapse builds a dofmap)
        parts = ufl.split(self.w)
        self.u_parts = parts[0::2]          # per harmonic: (U_r, U_z) for n = 0, ζ = (s, U_z, d) for n ≥ 1
        self.q_parts = parts[1::2]
        self.quadrature_degree = 2 * degree
        md = {"quadrature_degree": self.quadrature_degree}
        self.dx = ufl.Measure("dx", domain=msh, subdomain_data=domain.cell_tags, metadata=md)
        self.ds = ufl.Measure("ds", domain=msh, subdomain_data=domain.facet_tags, metadata=md)
        # Θ_k in one symmetry cell [0, π/m], and the weight 2π/K of each (see the module text)
        self.angles = [(k + 0.5) * math.pi / (self.m * n_angles) for k in range(n_angles)]
        self.angle_weight = 2.0 * math.pi / n_angles
        # the stress-free shape imperfection u_imp (zero until the caller sets it), if any
        self.imperfection = fem.Function(Z, name="imperfection") if imperfect else None
        own = self._amplitudes(self.u_parts)
        self.F = [self._F_at(own, th) for th in self.angles]            # I + Grad u
        self.u = [self._u_at(own, th) for th in self.angles]            # u at Θ_k (basis e_r, e_z, e_θ)
        if self.imperfection is None:
            self.F_imp = None
            self.Fe, self.J_imp = self.F, [1.0] * n_angles
        else:
            imp = self._amplitudes(ufl.split(self.imperfection)[0::2])
            self.F_imp = [self._F_at(imp, th) for th in self.angles]
            # the whole map from the perfect shape: F = I + Grad(u_imp + u), x = X + u_imp + u
            self.F = [Fi + F - ufl.Identity(3) for F, Fi in zip(self.F, self.F_imp)]
            self.u = [u + self._u_at(imp, th) for u, th in zip(self.u, self.angles)]
            self.Fe = [F * ufl.inv(Fi) for F, Fi in zip(self.F, self.F_imp)]
            self.J_imp = [ufl.det(Fi) for Fi in self.F_imp]
        c0 = reference_stress(energy)
        density = 0.0
        for k, th in enumerate(self.angles):
            kin = Kinematics(self.Fe[k])
            q = sum(Q * math.cos(n * th) for n, Q in zip(ns, self.q_parts))
            density += (energy.W(kin) - c0 * ufl.ln(kin.J) + q * (kin.J - 1.0)) * self.J_imp[k]
        self.stored_energy = density * self.angle_weight * radius(msh) * self.dx
        self._min_J = None

    def _amplitudes(self, u_parts) -> list:
        """The (cos-part, sin-part) amplitudes of u and of Grad u, per harmonic."""
        out = []
        for n, up in zip(self.wave_numbers, u_parts):
            zeta = ufl.as_vector([up[0], up[1], up[0]]) if n == 0 else up   # n = 0: U_r = s = d, U_θ = 0
            out.append((n, harmonic(zeta, float(n), self.mesh)))
        return out

    @staticmethod
    def _F_at(amplitudes, theta: float):
        return ufl.Identity(3) + sum(h.dF_c * math.cos(n * theta) + h.dF_s * math.sin(n * theta)
                                     for n, h in amplitudes)

    @staticmethod
    def _u_at(amplitudes, theta: float):
        return sum(h.du_c * math.cos(n * theta) + h.du_s * math.sin(n * theta) for n, h in amplitudes)

    def enclosed_volume(self, ds, normal_sign: float = -1.0):
        """(1/3) ∮ x·n da over the surface `ds` of the body of revolution, in the current
        configuration (forms.loads.enclosed_volume, integrated over Θ)."""
        X = ufl.SpatialCoordinate(self.mesh)
        N = ufl.FacetNormal(self.mesh)
        N3 = ufl.as_vector([N[0], N[1], 0.0])
        total = 0.0
        for u, F in zip(self.u, self.F):
            x = ufl.as_vector([X[0] + u[0], X[1] + u[1], u[2]])
            # n da = cof F N: the cofactor is a polynomial in F, whose second derivative UFL
            # keeps small (J F⁻ᵀ, differentiated twice through the inverse, compiled to ~20 MB of C)
            total += normal_sign / 3.0 * ufl.dot(x, ufl.cofac(F) * N3)
        return total * self.angle_weight * radius(self.mesh) * ds

    def mass(self):
        """A mass of the displacement amplitudes (unit density, ∫ ζ·ζ' R dA per harmonic; none on
        the pressures): the metric in which the critical mode of a bifurcation is taken."""
        du, dv = ufl.split(ufl.TrialFunction(self.space)), ufl.split(self.dw)
        return sum(ufl.dot(a, b) for a, b in zip(du[0::2], dv[0::2])) * radius(self.mesh) * self.dx

    # --- what the scenes and solvers ask of a solid --------------------------------------------
    def num_dofs(self) -> int:
        imap = self.space.dofmap.index_map
        return imap.size_global * self.space.dofmap.index_map_bs

    def _owned_sub_dofs(self, *path: int) -> np.ndarray:
        """This rank's owned dofs of the sub-space at `path` (e.g. (2, 1): harmonic 1's U_z), in
        the collapsed space's order; cached."""
        if path not in self._dofs:
            V = self.space
            for i in path:
                V = V.sub(i)
            dofs = np.asarray(V.collapse()[1], dtype=np.int32)
            self._dofs[path] = dofs
        return self._dofs[path]

    def harmonic_dofs(self, index: int, pressure: bool = False) -> np.ndarray:
        """This rank's owned dofs of harmonic number `index` (its displacement, or its pressure)."""
        n_owned = self.space.dofmap.index_map.size_local * self.space.dofmap.index_map_bs
        dofs = self._owned_sub_dofs(2 * index + int(pressure))
        return np.sort(dofs[dofs < n_owned])

    def component_dofs(self, index: int) -> list[np.ndarray]:
        """Per displacement component of harmonic number `index`, this rank's owned dofs, node by
        node in the same order for every component."""
        n_owned = self.space.dofmap.index_map.size_local * self.space.dofmap.index_map_bs
        ncomp = 2 if self.wave_numbers[index] == 0 else 3
        out = [self._owned_sub_dofs(2 * index, c) for c in range(ncomp)]
        owned = np.all([d < n_owned for d in out], axis=0)
        return [d[owned] for d in out]

    def displacement_dofs(self) -> np.ndarray:
        return np.sort(np.concatenate([self.harmonic_dofs(i) for i in range(len(self.wave_numbers))]))

    def displacement_space(self, index: int):
        return self.space.sub(2 * index)

    def min_J(self) -> float:
        """Smallest det F_e over the quadrature points and the integration angles."""
        if self._min_J is None:
            j = self.Fe[0]
            expr = ufl.det(j)
            for F in self.Fe[1:]:
                expr = ufl.min_value(expr, ufl.det(F))
            self._min_J = QuadratureMinimum(expr, self.mesh, self.quadrature_degree)
        return self._min_J()
