"""A dolfinx 0.9 residual/Jacobian as a PETSc SNES, with options under a unique prefix.

    problem = NonlinearProblem(R, u, bcs, prefix="sphere_")     # R = ufl.derivative(Π, u, v)
    report = problem.solve()                                     # raises SolverError on failure

Options are a dict merged over `DEFAULT_OPTIONS` and written to the PETSc options database under
the prefix, but never over an option the user already set there (command line or
PETSC_OPTIONS), so `-sphere_snes_monitor` or `-sphere_snes_rtol 1e-6` work from the command line.
A non-converged solve never returns silently: it raises `SolverError` carrying the iteration
count, the residual history and PETSc's reason.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import ufl
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from mpi4py import MPI
from petsc4py import PETSc

from solvers.errors import SolverError, petsc_message  # (SolverError is importable from here too)

# Newton with a backtracking line search; the linear systems by LU (MUMPS when PETSc has it).
DEFAULT_OPTIONS = {
    "snes_type": "newtonls",
    "snes_linesearch_type": "bt",
    "snes_rtol": 1e-9,
    "snes_atol": 1e-12,
    "snes_stol": 0.0,
    "snes_max_it": 25,
    "snes_error_if_not_converged": False,  # we raise our own error, with a diagnosis
    "ksp_type": "preonly",
    "pc_type": "lu",
}
if PETSc.Sys.hasExternalPackage("mumps"):
    DEFAULT_OPTIONS["pc_factor_mat_solver_type"] = "mumps"


def factorisation(prefix: str, options: dict | None = None) -> tuple[str, dict, None]:
    """The factorisation of a NonlinearProblem made with `prefix` and `options`, for a command
    line's check of the user's options before any work (workflows.run.cli.apply_petsc_options):
    its KSP's prefix, the defaults the problem writes there, and no package it needs."""
    return prefix, {**DEFAULT_OPTIONS, **(options or {})}, None


_REASONS = {
    getattr(PETSc.SNES.ConvergedReason, n): n
    for n in dir(PETSc.SNES.ConvergedReason)
    if not n.startswith("_") and isinstance(getattr(PETSc.SNES.ConvergedReason, n), int)
}
_prefixes_in_use: dict[str, int] = {}
_written: set[str] = set()     # the options set_options wrote (the solvers' defaults, not the user's)


def reason_name(reason: int) -> str:
    """PETSc's name of a SNES converged/diverged reason (e.g. DIVERGED_LINE_SEARCH)."""
    return _REASONS.get(reason, str(reason))


def unique_prefix(name: str) -> str:
    """`name_` the first time, then `name2_`, `name3_` … so two solvers never share options.

    The options the user gave under `name_` (command line or PETSC_OPTIONS: what a CLI documents,
    e.g. -sphere_snes_rtol) are copied to `name2_` … where the user did not set that one too: else
    they would reach only the first of several solvers made with the name (the refinement runs of
    sphere_inflation, a study's ladder of paths). The solvers' own defaults, which set_options
    wrote, are not copied: every solver writes its own."""
    base = name.rstrip("_")
    n = _prefixes_in_use.get(base, 0) + 1
    _prefixes_in_use[base] = n
    if n == 1:
        return f"{base}_"
    prefix = f"{base}{n}_"
    db = PETSc.Options()
    first = f"{base}_"
    for key, value in db.getAll().items():
        if key.startswith(first) and key not in _written and not db.hasName(prefix + key[len(first):]):
            db.setValue(prefix + key[len(first):], value)
    return prefix


def user_option(name: str) -> str | None:
    """The value of a PETSc option the user set (command line or PETSC_OPTIONS), else None."""
    db = PETSc.Options()
    return db.getString(name) if db.hasName(name) else None


def set_options(prefix: str, options: dict) -> None:
    """Write `options` under `prefix` into PETSc's database, keeping options the user set."""
    db = PETSc.Options()
    for key, value in options.items():
        name = f"{prefix}{key}"
        if db.hasName(name):
            continue
        _written.add(name)
        if value is None or value is True:
            db.setValue(name, "" if value is None else "true")
        elif value is False:
            db.setValue(name, "false")
        else:
            db.setValue(name, value)


def forget_written_options() -> None:
    """Take the options set_options wrote (the solvers' defaults, never the user's) out of PETSc's
    database: once a run is over, PETSc's "Option left" warning at exit then names only the user's
    options no solver read (a misspelt name), not a default a solver made but never used (MUMPS'
    options of a factorisation that did not happen)."""
    db = PETSc.Options()
    for name in sorted(_written):
        if db.hasName(name):
            db.delValue(name)
    _written.clear()


@dataclass
class SolveReport:
    """What a converged solve did."""

    iterations: int
    reason: str
    residuals: list[float] = field(default_factory=list)

    def as_dict(self) -> dict:
        return {"iterations": self.iterations, "reason": self.reason, "residuals": self.residuals}


class NonlinearProblem:
    """Residual R(u) = 0 with Dirichlet conditions, solved by SNES.

    R is a UFL 1-form; the Jacobian defaults to ufl.derivative(R, u). `J_form` may be given to
    solve with a different (e.g. reused or symmetric) tangent.
    """

    def __init__(self, R, u: fem.Function, bcs=(), J=None, prefix: str = "softshell_",
                 options: dict | None = None, jit_options: dict | None = None, freeze_jacobian: bool = False):
        self.u = u
        self.bcs = list(bcs)
        self.R_form = fem.form(R, jit_options=jit_options)
        self.J_form = fem.form(J if J is not None else ufl.derivative(R, u), jit_options=jit_options)
        self.b = fem_petsc.create_vector(self.R_form)
        self.A = fem_petsc.create_matrix(self.J_form)
        self.x = u.x.petsc_vec.duplicate()
        self._assemble_residual = ResidualAssembler(self.R_form, self.J_form, self.bcs, u.function_space.mesh.comm)
        # freeze_jacobian: assemble the tangent once (at the first iteration of the first solve,
        # or explicitly with assemble_jacobian_at_current_state) and reuse it: modified Newton
        self.freeze_jacobian = freeze_jacobian
        self._jacobian_ready = False
        comm = u.function_space.mesh.comm
        self.prefix = unique_prefix(prefix)
        _, defaults, _ = factorisation(self.prefix, options)    # (those a command line checks options with)
        set_options(self.prefix, defaults)
        self.snes = PETSc.SNES().create(comm)
        self.snes.setOptionsPrefix(self.prefix)
        self.snes.setFunction(self._residual, self.b)
        self.snes.setJacobian(self._jacobian, self.A)
        self.snes.setFromOptions()
        self.snes.getKSP().setFromOptions()
        max_it = self.snes.getTolerances()[3]
        self.snes.setConvergenceHistory(length=max_it + 1, reset=True)

    # --- SNES callbacks ----------------------------------------------------------------------
    def _update_u(self, x: PETSc.Vec) -> None:
        x.copy(self.u.x.petsc_vec)
        self.u.x.scatter_forward()

    def _residual(self, snes, x, b):
        self._update_u(x)
        self._assemble_residual(b, x)

    def _jacobian(self, snes, x, A, P):
        if self.freeze_jacobian and self._jacobian_ready:
            return
        assemble_tangent(A, self.J_form, self.bcs)
        self._jacobian_ready = True

    def assemble_jacobian_at_current_state(self) -> None:
        """Assemble the tangent at the current u now (a frozen tangent is then kept)."""
        assemble_tangent(self.A, self.J_form, self.bcs)
        self._jacobian_ready = True

    # --- public ------------------------------------------------------------------------------
    def solve(self) -> SolveReport:
        """Solve from the current u; raise SolverError unless SNES converged."""
        self.u.x.petsc_vec.copy(self.x)
        error = None
        try:
            self.snes.solve(None, self.x)
        except PETSc.Error as exc:     # e.g. a user's -<prefix>ksp_error_if_not_converged: a failed solve too
            error = petsc_message(exc)
        self._update_u(self.x)
        its = self.snes.getIterationNumber()
        reason = self.snes.getConvergedReason()
        residuals = [float(r) for r in self.snes.getConvergenceHistory()[0][: its + 1]]
        if error or reason <= 0 or not np.all(np.isfinite(residuals)):
            why = reason_name(reason) + (f" (PETSc error: {error})" if error else "")
            raise SolverError("nonlinear solve failed", its, why, residuals)
        return SolveReport(its, reason_name(reason), residuals)

    def destroy(self) -> None:
        for obj in (self.snes, self.A, self.b, self.x):
            obj.destroy()


def assemble_residual(b: PETSc.Vec, R_form, J_form, bcs, x: PETSc.Vec) -> None:
    """b = R(u) with rows of Dirichlet dofs set to x − g (the Newton convention of SNES)."""
    with b.localForm() as b_local:
        b_local.set(0.0)
    fem_petsc.assemble_vector(b, R_form)
    fem_petsc.apply_lifting(b, [J_form], bcs=[bcs], x0=[x], alpha=-1.0)
    b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    fem_petsc.set_bc(b, bcs, x, -1.0)


class ResidualAssembler:
    """`assemble_residual` for the iterates of a Newton solve, without the lifting b −= J (g − x)
    where it is exactly zero: while x satisfies the conditions, as every iterate from a state that
    does (a Newton correction vanishes on the Dirichlet rows). The lifting evaluates the tangent's
    kernel on the cells at the conditions, up to half the cost of a residual. The rows set_bc
    writes are x − g: only where one of them is not zero is b assembled again with the lifting, so
    b is assemble_residual's to the bit either way."""

    def __init__(self, R_form, J_form, bcs, comm: MPI.Comm):
        self.R_form, self.J_form, self.bcs, self.comm = R_form, J_form, list(bcs), comm
        # the owned Dirichlet rows
        self.rows = np.unique(np.concatenate(
            [np.zeros(0, dtype=np.int32)] + [bc.dof_indices()[0][: bc.dof_indices()[1]] for bc in self.bcs]))

    def __call__(self, b: PETSc.Vec, x: PETSc.Vec) -> None:
        with b.localForm() as b_local:
            b_local.set(0.0)
        fem_petsc.assemble_vector(b, self.R_form)
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        fem_petsc.set_bc(b, self.bcs, x, -1.0)
        off = bool(np.any(b.getArray(readonly=True)[self.rows]))
        if self.comm.size > 1:
            off = self.comm.allreduce(off, op=MPI.LOR)
        if off:
            assemble_residual(b, self.R_form, self.J_form, self.bcs, x)


def assemble_load_vector(form, bcs, out: PETSc.Vec | None = None) -> PETSc.Vec:
    """The vector of a 1-form with the Dirichlet rows zeroed (a load, a functional's gradient,
    a static residual as a right-hand side); into `out` if given, else a new vector."""
    if out is None:
        out = fem_petsc.create_vector(form)
    with out.localForm() as loc:
        loc.set(0.0)
    fem_petsc.assemble_vector(out, form)
    out.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    fem_petsc.set_bc(out, bcs, alpha=0.0)
    return out


def assemble_tangent(A: PETSc.Mat, J_form, bcs) -> None:
    """A = dR/du with Dirichlet rows and columns replaced by the identity."""
    A.zeroEntries()
    fem_petsc.assemble_matrix(A, J_form, bcs=bcs)
    A.assemble()
