"""The bordered linear algebra of path following, on one LDLᵀ factorisation of the tangent.

The augmented system [[K, R_λ], [c_w, c_λ]] [x_w; x_λ] = [b_w; b_λ] (the equilibrium's tangent K,
the load's border R_λ = ∂R/∂λ, and the control's gradient c_w, c_λ) is solved by bordering:
two back-substitutions with K's factors,

    a = K⁻¹ b_w,  b = K⁻¹ R_λ,  x_λ = (b_λ − c_w·a) / (c_λ − c_w·b),  x_w = a − x_λ b,

which is regular at limit points of λ (K singular, the bordered matrix not). K is factorised by
MUMPS LDLᵀ (ICNTL(13) = 1 so the inertia is exact in parallel), whose negative pivots count the
unstable directions of the loaded state for free.
"""

from __future__ import annotations

import math

from dolfinx.fem import petsc as fem_petsc
from petsc4py import PETSc

from solvers.snes import SolverError, assemble_load_vector, assemble_tangent, set_options


class BorderedTangent:
    """K (assembled and factorised on demand), the border vectors R_λ, r_w, c_w and c_λ."""

    # K's factorisation under the prefix (a user's options win): MUMPS, the package whose factors
    # negative_pivots reads the inertia from
    PACKAGE = "mumps"
    OPTIONS = {"ksp_type": "preonly", "pc_type": "cholesky", "pc_factor_mat_solver_type": PACKAGE,
               "mat_mumps_icntl_13": 1}

    def __init__(self, system, prefix: str):
        self.sys = system
        self.K = fem_petsc.create_matrix(system.K)
        self.K.setOption(PETSc.Mat.Option.SYMMETRIC, True)
        self.R_load = fem_petsc.create_vector(system.R_load)
        self.r_w = fem_petsc.create_vector(system.r_w)
        self.c_w = self.r_w.duplicate()
        self.c_lam = 0.0
        self._a, self._b = self.r_w.duplicate(), self.r_w.duplicate()
        self._rhs = self._sol = None       # dense pairs of right-hand sides and solutions
        set_options(prefix, self.OPTIONS)
        self.ksp = PETSc.KSP().create(system.w.function_space.mesh.comm)
        self.ksp.setOptionsPrefix(prefix)
        self.ksp.setOperators(self.K)
        self.ksp.setFromOptions()
        self.factorisations = 0

    def factorize(self) -> None:
        """Assemble K at the current w and factorise it (LDLᵀ)."""
        assemble_tangent(self.K, self.sys.K, self.sys.bcs)
        self.ksp.setOperators(self.K)
        self.ksp.setUp()
        self.factorisations += 1

    def assemble_borders(self) -> None:
        """R_λ and r_w at the current w (zero on Dirichlet dofs): cheap vector assemblies (one
        when the response is the load functional)."""
        assemble_load_vector(self.sys.R_load, self.sys.bcs, self.R_load)
        if self.sys.response_is_load:      # r = L: r_w = ∂L/∂w = −R_λ, no second assembly
            self.R_load.copy(self.r_w)
            self.r_w.scale(-1.0)
        else:
            assemble_load_vector(self.sys.r_w, self.sys.bcs, self.r_w)

    def negative_pivots(self) -> int:
        """Negative pivots of the last factorisation of K (MUMPS INFOG(12))."""
        return int(self.ksp.getPC().getFactorMatrix().getMumpsInfog(12))

    def set_gradient(self, r_w_coefficient: float, c_lam: float, extra_w: PETSc.Vec | None = None,
                     extra_coefficient: float = 0.0) -> None:
        """c_w = r_w_coefficient · r_w (+ extra_coefficient · extra_w), and c_λ."""
        self.c_w.zeroEntries()
        if r_w_coefficient:
            self.c_w.axpy(r_w_coefficient, self.r_w)
        if extra_w is not None and extra_coefficient:
            self.c_w.axpy(extra_coefficient, extra_w)
        self.c_lam = c_lam

    def solve(self, rhs_w: PETSc.Vec, rhs_lam: float, out_w: PETSc.Vec) -> float:
        """x_w (into out_w) and x_λ (returned) of the bordered system with right-hand side [rhs_w; rhs_λ]."""
        self._solve_pair(rhs_w)
        denom = self._denominator()
        x_lam = (rhs_lam - self.c_w.dot(self._a)) / denom
        self._a.copy(out_w)
        out_w.axpy(-x_lam, self._b)
        return x_lam

    def _denominator(self) -> float:
        """c_λ − c_w·b with b = K⁻¹ R_λ (in `_b`); zero or not finite: the bordered system is singular."""
        denom = self.c_lam - self.c_w.dot(self._b)
        if denom == 0.0 or not math.isfinite(denom):
            raise SolverError("singular bordered system", 0, "DIVERGED_BORDER", [])
        return denom

    def _solve_pair(self, rhs_w: PETSc.Vec) -> None:
        """a = K⁻¹ rhs_w and b = K⁻¹ R_λ in one back-substitution with two right-hand sides
        (MatMatSolve: the factors are traversed once)."""
        if self._rhs is None:
            m, n = self.R_load.getSizes()
            self._rhs = PETSc.Mat().createDense(((m, n), (None, 2)), comm=self.K.comm)
            self._rhs.setUp()
            self._sol = self._rhs.duplicate()
        for j, v in enumerate((rhs_w, self.R_load)):
            col = self._rhs.getDenseColumnVec(j, "w")
            v.copy(col)
            self._rhs.restoreDenseColumnVec(j, "w")
        self.ksp.getPC().getFactorMatrix().matSolve(self._rhs, self._sol)
        for j, v in enumerate((self._a, self._b)):
            col = self._sol.getDenseColumnVec(j, "r")
            col.copy(v)
            self._sol.restoreDenseColumnVec(j, "r")

    def solve_unloaded(self, rhs_lam: float, out_w: PETSc.Vec) -> float:
        """`solve` with rhs_w = 0 (the path's tangent): one back-substitution, x_w = −x_λ K⁻¹R_λ."""
        self.ksp.solve(self.R_load, self._b)
        x_lam = rhs_lam / self._denominator()
        self._b.copy(out_w)
        out_w.scale(-x_lam)
        return x_lam

    def destroy(self) -> None:
        for obj in (self.ksp, self.K, self.R_load, self.r_w, self.c_w, self._a, self._b, self._rhs, self._sol):
            if obj is not None:
                obj.destroy()
