"""Natural modes of a linearised structure: K φ = ω² M φ with SLEPc (shift-and-invert).

K is the tangent of the scene's residual at the given state, M the consistent mass; Dirichlet
dofs get 1 on K's diagonal and 0 on M's, which sends them to infinite frequency.
"""

from __future__ import annotations

import numpy as np
import ufl
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from slepc4py import SLEPc

from solvers.snes import set_options, unique_prefix


def natural_modes(residual, w: fem.Function, inertia, bcs, n: int = 12, prefix: str = "modes_"):
    """The n lowest (ω, mode) pairs, ω in rad per time unit; modes M-normalised Functions."""
    V = w.function_space
    dw, du = ufl.TestFunction(V), ufl.TrialFunction(V)
    K = fem_petsc.assemble_matrix(fem.form(ufl.derivative(residual, w, du)), bcs=bcs, diagonal=1.0)
    K.assemble()
    M = fem_petsc.assemble_matrix(fem.form(inertia(du, dw)), bcs=bcs, diagonal=0.0)
    M.assemble()
    eps = SLEPc.EPS().create(V.mesh.comm)
    pfx = unique_prefix(prefix)
    set_options(pfx, {"eps_type": "krylovschur", "st_type": "sinvert", "eps_target": 0.0,
                      "eps_target_magnitude": None, "st_ksp_type": "preonly", "st_pc_type": "lu",
                      "st_pc_factor_mat_solver_type": "mumps", "eps_tol": 1e-10})
    eps.setOptionsPrefix(pfx)
    eps.setOperators(K, M)
    eps.setProblemType(SLEPc.EPS.ProblemType.GHEP)
    eps.setDimensions(n)
    eps.setFromOptions()
    eps.solve()
    pairs = []
    for i in range(min(n, eps.getConverged())):
        vr = K.createVecRight()
        lam = eps.getEigenpair(i, vr).real
        mode = fem.Function(V, name=f"mode{i}")
        vr.copy(mode.x.petsc_vec)
        mode.x.scatter_forward()
        pairs.append((float(np.sqrt(max(lam, 0.0))), mode))
        vr.destroy()
    pairs.sort(key=lambda p: p[0])
    for obj in (eps, K, M):
        obj.destroy()
    return pairs


def modal_participation(u: fem.Function, modes, inertia) -> list[float]:
    """Coefficients c_i = φ_iᵀ M u of a state in M-normalised modes (summed over ranks)."""
    from forms.functionals import ScalarFunctional

    out = []
    for _, phi in modes:
        out.append(ScalarFunctional(inertia(u, phi), u.function_space.mesh.comm)())
    return out
