"""Natural modes of a linearised structure: K φ = ω² M φ with SLEPc (shift-and-invert), and the
eigenpairs nearest zero that the modes and the critical mode of a bifurcation are taken from.

K is the tangent of the scene's residual at the given state, M the consistent mass; Dirichlet
dofs get 1 on K's diagonal and 0 on M's, which sends them to infinite frequency.
"""

from __future__ import annotations

import numpy as np
import ufl
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from petsc4py import PETSc
from slepc4py import SLEPc

from solvers.snes import set_options, unique_prefix


def _options(factor: str) -> dict:
    """The options eigenpairs_nearest_zero writes under its prefix (a user's options win)."""
    options = {"eps_type": "krylovschur", "st_type": "sinvert", "eps_target": 0.0, "eps_target_magnitude": None,
               "st_ksp_type": "preonly", "st_pc_type": factor, "st_pc_factor_mat_solver_type": "mumps",
               "eps_tol": 1e-10}
    if factor == "cholesky":
        options["st_mat_mumps_icntl_13"] = 1     # no ScaLAPACK on the root front (an indefinite saddle K)
    return options


def factorisation(prefix: str, factor: str = "lu") -> tuple[str, dict, None]:
    """The shift-and-invert factorisation of the (first) eigenpairs_nearest_zero with `prefix`, for a
    command line's check of the user's options before any work (workflows.run.cli.apply_petsc_options):
    its KSP's prefix (the ST's, <prefix>st_), the defaults written there, and no package it needs."""
    return st_factorisation(prefix, _options(factor))


def st_factorisation(prefix: str, eps_options: dict, package: str | None = None) -> tuple[str, dict, str | None]:
    """(KSP prefix, defaults, package) of the shift-and-invert factorisation of a SLEPc EPS made
    under `prefix` with `eps_options`: its ST's KSP reads <prefix>st_…, the st_ options without st_."""
    st = {k.removeprefix("st_"): v for k, v in eps_options.items() if k.startswith("st_")}
    return prefix + "st_", st, package


def eigenpairs_nearest_zero(K_form, M_form, bcs, nev: int, prefix: str = "eig_", factor: str = "lu",
                            require: bool = False) -> list[tuple[float, PETSc.Vec]]:
    """The eigenpairs (λ, φ) of K φ = λ M φ nearest zero at the current state (SLEPc,
    shift-and-invert at 0 by a MUMPS `factor`isation, 'lu' or 'cholesky'), in SLEPc's order; φ
    M-normalised. At most `nev` (fewer if fewer converged, unless `require`)."""
    K = fem_petsc.assemble_matrix(K_form, bcs=bcs, diagonal=1.0)
    K.assemble()
    M = fem_petsc.assemble_matrix(M_form, bcs=bcs, diagonal=0.0)
    M.assemble()
    eps = SLEPc.EPS().create(K.getComm())
    pfx = unique_prefix(prefix)
    set_options(pfx, _options(factor))
    eps.setOptionsPrefix(pfx)
    eps.setOperators(K, M)
    eps.setProblemType(SLEPc.EPS.ProblemType.GHEP)
    eps.setDimensions(nev)
    eps.setFromOptions()
    eps.solve()
    pairs = []
    for i in range(min(nev, eps.getConverged())):
        v = K.createVecRight()
        pairs.append((float(eps.getEigenpair(i, v).real), v))
    for obj in (eps, K, M):
        obj.destroy()
    if require and len(pairs) < nev:
        raise RuntimeError(f"SLEPc converged {len(pairs)} of {nev} eigenpairs nearest zero")
    return pairs


def natural_modes(residual, w: fem.Function, inertia, bcs, n: int = 12, prefix: str = "modes_"):
    """The n lowest (ω, mode) pairs, ω in rad per time unit; modes M-normalised Functions."""
    V = w.function_space
    dw, du = ufl.TestFunction(V), ufl.TrialFunction(V)
    K_form = fem.form(ufl.derivative(residual, w, du))
    pairs = []
    for i, (lam, vr) in enumerate(eigenpairs_nearest_zero(K_form, fem.form(inertia(du, dw)), bcs, n, prefix)):
        mode = fem.Function(V, name=f"mode{i}")
        vr.copy(mode.x.petsc_vec)
        mode.x.scatter_forward()
        pairs.append((float(np.sqrt(max(lam, 0.0))), mode))
        vr.destroy()
    pairs.sort(key=lambda p: p[0])
    return pairs


def modal_participation(u: fem.Function, modes, inertia) -> list[float]:
    """Coefficients c_i = φ_iᵀ M u of a state in M-normalised modes (summed over ranks)."""
    from forms.functionals import ScalarFunctional

    out = []
    for _, phi in modes:
        out.append(ScalarFunctional(inertia(u, phi), u.function_space.mesh.comm)())
    return out
