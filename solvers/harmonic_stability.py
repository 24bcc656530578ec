"""Is an axisymmetric equilibrium stable against non-axisymmetric perturbations? One Fourier
harmonic n at a time (forms.fourier), on the meridional mesh of the axisymmetric solid.

For each n the Hessian H_n of the total potential (stored energy minus p times the enclosed
volume, for every pressure-loaded surface) is assembled at the current state and factorised by
MUMPS LDLᵀ. Its inertia counts the unstable harmonic-n modes: a mixed u–p Hessian is a saddle
matrix whose pressure block is zero, so it has exactly as many negative pivots as pressure dofs
plus one per unstable displacement mode (Haynsworth); a displacement-only Hessian has one per
unstable mode. The same factorisation, used as the shift-and-invert operator of SLEPc, gives the
eigenvalues of H_n φ = λ M φ nearest zero (M the mass of a unit density): λ = ω² of the harmonic
(dry, without the water's added mass), which falls to zero where the harmonic bifurcates.

Under volume control the cavity volume is held; for n ≥ 1 a harmonic does not change the volume
at first order (∫ cos nΘ dΘ = 0), so its stability is the same under either control. For n = 0
the count is the pressure-controlled one (it turns at the pressure maximum).
"""

from __future__ import annotations

import numpy as np
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from petsc4py import PETSc
from slepc4py import SLEPc

from forms.fourier import axis_conditions
from forms.harmonic import HarmonicPerturbation
from forms.solid import Solid
from solvers.modes import st_factorisation
from solvers.snes import set_options, unique_prefix

# the eigen solver's options: shift-and-invert at 0 by MUMPS' Cholesky, whose negative pivots count
# the unstable modes (ICNTL 13 = 1: no ScaLAPACK on the root front, whose inertia would be missing)
EPS_OPTIONS = {"eps_type": "krylovschur", "st_type": "sinvert", "eps_target": 0.0, "eps_target_magnitude": None,
               "eps_tol": 1e-9, "st_ksp_type": "preonly", "st_pc_type": "cholesky",
               "st_pc_factor_mat_solver_type": "mumps", "st_mat_mumps_icntl_13": 1}


class HarmonicStability:
    """Inertia and lowest eigenvalues of the harmonic-n Hessian of `solid` at its current state.

    `pressure_loads`: (p, ds, normal_sign) for each fluid-loaded surface: p a fem.Constant (read
    at evaluation time), ds the surface measure, normal_sign as in forms.loads.enclosed_volume.
    `clamped`: facet markers where δu = 0; `axis`: the facet marker of the symmetry axis.
    """

    @staticmethod
    def factorisation(prefix: str) -> tuple[str, dict, str]:
        """The shift-and-invert factorisation of the (first) analysis made with `prefix`, for a
        command line's check of the user's options before any work (workflows.run.cli.
        apply_petsc_options): its KSP's prefix (the ST's), the defaults written there, and the
        package whose factors give the unstable modes' count."""
        return st_factorisation(prefix, EPS_OPTIONS, "mumps")

    def __init__(self, solid: Solid, pressure_loads, clamped, axis, prefix: str = "harmonic_"):
        self.solid = solid
        self.perturbation = z = HarmonicPerturbation(solid, pressure_loads)
        self.space, self.u_space, self.n, self.n_pressure, self.mixed = z.space, z.u_space, z.n, z.n_pressure, z.mixed
        self.H_form = fem.form(z.hessian)
        self.M_form = fem.form(z.mass)
        self._clamped = [int(m) for m in clamped]
        self._axis = int(axis)
        self._bcs: dict[tuple, list] = {}
        self.H = fem_petsc.create_matrix(self.H_form)
        self._M: dict[tuple, PETSc.Mat] = {}   # the mass is state- and n-independent: one per set of conditions
        self._inertia_ksp: PETSc.KSP | None = None
        self._eps: SLEPc.EPS | None = None      # one eigen solver for every analysis (see analyse)
        self.prefix = unique_prefix(prefix)

    def _component_bc(self, marker: int, component: int) -> fem.DirichletBC:
        fdim = self.solid.mesh.topology.dim - 1
        sub = self.u_space.sub(component)
        dofs = fem.locate_dofs_topological(sub, fdim, self.solid.domain.facet_tags.find(marker))
        return fem.dirichletbc(PETSc.ScalarType(0.0), dofs, sub)

    def bcs(self, n: int) -> list:
        key = axis_conditions(n)
        if key not in self._bcs:
            bcs = [self._component_bc(m, c) for m in self._clamped for c in range(3)]
            self._bcs[key] = bcs + [self._component_bc(self._axis, c) for c in key]
        return self._bcs[key]

    def mass(self, n: int) -> PETSc.Mat:
        """M with zero rows on the conditions of wave number n (Dirichlet modes sent to infinity)."""
        key = axis_conditions(n)
        if key not in self._M:
            M = fem_petsc.assemble_matrix(self.M_form, bcs=self.bcs(n), diagonal=0.0)
            M.assemble()
            self._M[key] = without_stored_zeros(M)
            M.destroy()
        return self._M[key]

    def _assemble_hessian(self, n: int) -> None:
        self.n.value = float(n)
        self.H.zeroEntries()
        fem_petsc.assemble_matrix(self.H, self.H_form, bcs=self.bcs(n), diagonal=1.0)
        self.H.assemble()

    def unstable_count(self, n: int) -> int:
        """The number of unstable harmonic-n modes at the solid's current state from the inertia of
        one MUMPS LDLᵀ of H alone (no eigenvalues: a fraction of `analyse`'s cost)."""
        self._assemble_hessian(n)
        if self._inertia_ksp is None:
            self._inertia_ksp = ksp = PETSc.KSP().create(self.solid.mesh.comm)
            ksp.setType("preonly")
            ksp.getPC().setType("cholesky")
            ksp.getPC().setFactorSolverType("mumps")
        ksp = self._inertia_ksp
        ksp.setOperators(self.H)
        pc = ksp.getPC()
        pc.setFactorSetUpSolverType()
        F = pc.getFactorMatrix()
        F.setMumpsIcntl(13, 1)      # no ScaLAPACK on the root front: its inertia would be missing
        pc.setUp()
        return int(F.getMumpsInfog(12)) - self.n_pressure

    def analyse(self, n: int, nev: int = 2) -> dict:
        """{'unstable': number of unstable harmonic-n modes, 'eigenvalues': the `nev` eigenvalues
        λ of H φ = λ M φ nearest zero, ascending} at the solid's current state."""
        self._assemble_hessian(n)
        M = self.mass(n)
        # One EPS for every state and n: H keeps its sparsity pattern, so its factorisation reuses
        # MUMPS' symbolic analysis (a fresh EPS redid it each time: a third of a solve). The
        # eigenvalues agree with a fresh EPS's to SLEPc's tolerance (the Krylov start differs).
        if self._eps is None:
            self._eps = SLEPc.EPS().create(self.solid.mesh.comm)
            set_options(self.prefix, EPS_OPTIONS)
            self._eps.setOptionsPrefix(self.prefix)
            self._eps.setProblemType(SLEPc.EPS.ProblemType.GHEP)
        eps = self._eps
        eps.setOperators(self.H, M)
        eps.setDimensions(nev)
        eps.setFromOptions()
        eps.solve()
        # shift 0: the factorised operator is H itself, so its inertia comes for free
        negative = int(eps.getST().getKSP().getPC().getFactorMatrix().getMumpsInfog(12))
        values = sorted(float(eps.getEigenvalue(i).real) for i in range(min(nev, eps.getConverged())))
        if len(values) < nev:
            raise RuntimeError(f"harmonic n = {n}: SLEPc converged {len(values)} of {nev} eigenvalues")
        return {"unstable": negative - self.n_pressure, "negative_pivots": negative, "eigenvalues": values}

    def destroy(self) -> None:
        for solver in (self._inertia_ksp, self._eps):
            if solver is not None:
                solver.destroy()
        self.H.destroy()
        for M in self._M.values():
            M.destroy()


def without_stored_zeros(A: PETSc.Mat) -> PETSc.Mat:
    """A copy of the assembled AIJ matrix A holding only its nonzero entries. The Fourier mass,
    assembled on the mixed space's pattern, stores every u–u, u–p and p–p coupling: 4.4× its
    nonzeros, and its products are a third of an eigen solve; without the zeros they are the same
    to the bit."""
    ia, ja, a = A.getValuesCSR()
    keep = a != 0.0
    rows = np.repeat(np.arange(len(ia) - 1), np.diff(ia))[keep]
    slim_ia = np.concatenate(([0], np.cumsum(np.bincount(rows, minlength=len(ia) - 1)))).astype(ia.dtype)
    B = PETSc.Mat().createAIJ(A.getSizes(), csr=(slim_ia, ja[keep], a[keep]), comm=A.getComm())
    B.assemble()
    return B


def first_instability(rows: list[dict], key: str = "lambda") -> dict | None:
    """Where a harmonic first turns unstable along the path: the zero of its eigenvalue `key`,
    linearly interpolated between the last stable and the first unstable row, with every other
    numeric column interpolated to that point. `rows` must be ordered along the path."""
    for a, b in zip(rows, rows[1:]):
        if a["unstable"] == 0 and b["unstable"] > 0:
            fa, fb = a[key], b[key]
            f = fa / (fa - fb) if fa > 0 > fb else 1.0
            return {k: (a[k] + f * (b[k] - a[k])) if isinstance(a[k], float) else b[k] for k in a}
    return None

