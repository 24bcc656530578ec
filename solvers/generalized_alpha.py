"""Time integration of M ü + R(u) = F(t) for any dolfinx residual: generalized-α and relatives.

Implicit schemes (one nonlinear SNES solve per step, unknown u_{n+1}):

    generalized-α (Chung–Hulbert) from ρ∞:  α_m = (2ρ∞ − 1)/(ρ∞ + 1), α_f = ρ∞/(ρ∞ + 1),
                                             γ = ½ − α_m + α_f, β = ¼ (1 − α_m + α_f)²
    Newmark average acceleration:            α_m = α_f = 0, γ = ½, β = ¼  (= generalized-α, ρ∞ = 1)
    backward Euler:                          v_{n+1} = (u_{n+1} − u_n)/Δt, a_{n+1} = (v_{n+1} − v_n)/Δt

with the balance imposed at the α-levels, M a_{n+1−α_m} + R(u_{n+1−α_f}) = F(t_{n+1−α_f}),
x_{n+1−α} = (1 − α) x_{n+1} + α x_n, while Dirichlet conditions and algebraic constraints (the
scene decides which fields are algebraic, e.g. a mixed pressure) hold at t_{n+1}. The update
coefficients are fem.Constants: changing Δt does not recompile anything. `reuse_tangent=True`
keeps the first Jacobian for all steps (modified Newton: for the ~1e-4 strains of the unfolding
shell it converges in a few iterations).

Explicit central differences with a lumped (HRZ-scaled diagonal) mass: `CentralDifference`.

Energy bookkeeping every step: kinetic ½ vᵀMv, the scene's stored energy, and the external work
the scene reports; the balance E_kin + E_strain − W_ext is the drift.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
import ufl
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from mpi4py import MPI
from petsc4py import PETSc

from parameters import ParameterError, Range, check, check_choice
from solvers.functionals import ScalarFunctional
from solvers.snes import NonlinearProblem, assemble_load_vector, set_options, unique_prefix

SCHEMES = ("generalized_alpha", "newmark", "backward_euler")


@dataclass(frozen=True)
class Scheme:
    """A member of the Newmark/generalized-α family, or backward Euler."""

    name: str
    alpha_m: float = 0.0
    alpha_f: float = 0.0
    gamma: float = 0.5
    beta: float = 0.25
    rho_inf: float | None = None

    @staticmethod
    def generalized_alpha(rho_inf: float) -> "Scheme":
        r = check("rho_inf", rho_inf, Range.closed(0.0, 1.0), "generalized_alpha")
        am, af = (2 * r - 1) / (r + 1), r / (r + 1)
        return Scheme("generalized_alpha", am, af, 0.5 - am + af, 0.25 * (1 - am + af) ** 2, r)

    @staticmethod
    def newmark() -> "Scheme":
        return Scheme("newmark", 0.0, 0.0, 0.5, 0.25, 1.0)

    @staticmethod
    def backward_euler() -> "Scheme":
        return Scheme("backward_euler", 0.0, 0.0, 1.0, 1.0, 0.0)

    @staticmethod
    def named(name: str, rho_inf: float = 0.8) -> "Scheme":
        check_choice("scheme", name, SCHEMES, "time integrator")
        if name == "generalized_alpha":
            return Scheme.generalized_alpha(rho_inf)
        return Scheme.newmark() if name == "newmark" else Scheme.backward_euler()

    def coefficients(self, dt: float) -> dict[str, float]:
        """a_{n+1} = c_au Δu + c_av v_n + c_aa a_n,  v_{n+1} = c_vu Δu + c_vv v_n + c_va a_n."""
        if self.name == "backward_euler":
            return {"c_au": 1 / dt**2, "c_av": -1 / dt, "c_aa": 0.0, "c_vu": 1 / dt, "c_vv": 0.0, "c_va": 0.0}
        b, g = self.beta, self.gamma
        c_au, c_av, c_aa = 1 / (b * dt**2), -1 / (b * dt), 1 - 1 / (2 * b)
        return {"c_au": c_au, "c_av": c_av, "c_aa": c_aa, "c_vu": g * dt * c_au, "c_vv": 1 + g * dt * c_av,
                "c_va": dt * (1 - g) + g * dt * c_aa}


class NewmarkState:
    """u_n, v_n, a_n, the step's v and a, and the update coefficients as fem.Constants (changing
    Δt recompiles nothing); shared by the implicit steppers of this family."""

    def _init_state(self, w: fem.Function, scheme: Scheme, dt: float, owner: str) -> None:
        self.w, self.scheme = w, scheme
        self.dt = check("dt", dt, Range.positive(), owner)
        self._owner = owner
        V = w.function_space
        self.comm = V.mesh.comm
        self.w_n, self.v_n, self.a_n = (fem.Function(V, name=n) for n in ("u_n", "v_n", "a_n"))
        self.v, self.a = fem.Function(V, name="velocity"), fem.Function(V, name="acceleration")
        self.c = {k: fem.Constant(V.mesh, PETSc.ScalarType(v)) for k, v in scheme.coefficients(dt).items()}

    def _alpha_levels(self):
        """(a_{n+1−α_m}, w_{n+1−α_f}) as UFL expressions of the unknown w = u_{n+1}."""
        am, af = self.scheme.alpha_m, self.scheme.alpha_f
        a_new = self.c["c_au"] * (self.w - self.w_n) + self.c["c_av"] * self.v_n + self.c["c_aa"] * self.a_n
        return (1 - am) * a_new + am * self.a_n, (1 - af) * self.w + af * self.w_n

    def set_dt(self, dt: float) -> None:
        """Change the step (no recompilation: the coefficients are Constants)."""
        self.dt = check("dt", dt, Range.positive(), self._owner)
        for k, v in self.scheme.coefficients(dt).items():
            self.c[k].value = v

    def _advance(self) -> None:
        """After a converged solve: the new v and a from the scheme, and (u, v, a)_n ← (u, v, a)_{n+1}."""
        c = {k: float(v.value) for k, v in self.c.items()}
        du = self.w.x.array - self.w_n.x.array
        a_new = c["c_au"] * du + c["c_av"] * self.v_n.x.array + c["c_aa"] * self.a_n.x.array
        v_new = c["c_vu"] * du + c["c_vv"] * self.v_n.x.array + c["c_va"] * self.a_n.x.array
        self.a.x.array[:] = a_new
        self.v.x.array[:] = v_new
        self.w_n.x.array[:] = self.w.x.array
        self.v_n.x.array[:] = v_new
        self.a_n.x.array[:] = a_new
        self.t += self.dt
        self.step_count += 1


class EnergyBookkeeping:
    """Kinetic and stored energy and the external work; their balance is the drift."""

    kinetic: ScalarFunctional
    strain: ScalarFunctional | None
    external_work: float

    def energies(self) -> dict[str, float]:
        e = {"kinetic": self.kinetic(), "external_work": self.external_work}
        e["strain"] = self.strain() if self.strain is not None else math.nan
        e["total"] = e["kinetic"] + e["strain"] - e["external_work"]
        return e


class TimeStepper(NewmarkState, EnergyBookkeeping):
    """Implicit integration of the scene's residual. The scene supplies:

    - `w`: the unknown Function (its value is u_{n+1} during a solve);
    - `residual(w_alpha, w_end)`: the static residual 1-form (internal minus external forces)
      with the state at the α-level `w_alpha` and, for algebraic fields, at t_{n+1} `w_end`;
    - `inertia(a, dw)`: the inertial virtual work 1-form for an acceleration expression `a`;
    - `bcs`, and optionally `stored_energy(w)` (a 0-form) for the energy bookkeeping.
    """

    def __init__(self, w: fem.Function, residual: Callable, inertia: Callable, bcs, scheme: Scheme, dt: float,
                 stored_energy: Callable | None = None, prefix: str = "dyn_", options: dict | None = None,
                 reuse_tangent: bool = False):
        self._init_state(w, scheme, dt, "time stepper")
        self.bcs = list(bcs)
        V = w.function_space
        a_alpha, w_alpha = self._alpha_levels()
        dw = ufl.TestFunction(V)
        self._inertia = inertia
        form = inertia(a_alpha, dw) + residual(w_alpha, w)
        self.problem = NonlinearProblem(form, w, self.bcs, prefix=prefix, options=options,
                                        freeze_jacobian=reuse_tangent)
        self.t = 0.0
        self.step_count = 0
        self.kinetic = ScalarFunctional(0.5 * inertia(self.v, self.v), self.comm)
        self.strain = ScalarFunctional(stored_energy(w), self.comm) if stored_energy else None
        self.external_work = 0.0
        self._mass_form = fem.form(inertia(ufl.TrialFunction(V), dw))
        self._residual_form = fem.form(residual(w, w))

    # --- set-up ------------------------------------------------------------------------------
    def set_initial_state(self, u0: np.ndarray | None = None, v0: np.ndarray | None = None,
                          acceleration: str = "solve") -> None:
        """u_0, v_0 (local arrays incl. ghosts, or None for zero) and a_0: `solve` M a_0 = −R(u_0)
        (needed for second order when the start is not an equilibrium, e.g. a released load), or
        `zero` (a start at rest in equilibrium, or a singular mass as in mixed formulations)."""
        check_choice("acceleration", acceleration, ("solve", "zero"), "time stepper")
        for f, x in ((self.w_n, u0), (self.v_n, v0)):
            f.x.array[:] = 0.0 if x is None else x
            f.x.scatter_forward()
        self.w.x.array[:] = self.w_n.x.array
        self.w.x.scatter_forward()
        self.a_n.x.array[:] = 0.0
        if acceleration == "solve":
            self._solve_mass(self._residual_vector(self.w), self.a_n, scale=-1.0)
        self.v.x.array[:] = self.v_n.x.array
        self.a.x.array[:] = self.a_n.x.array

    def _residual_vector(self, state: fem.Function) -> PETSc.Vec:
        return assemble_load_vector(self._residual_form, self.bcs)

    def _solve_mass(self, rhs: PETSc.Vec, out: fem.Function, scale: float) -> None:
        M = fem_petsc.assemble_matrix(self._mass_form, bcs=self.bcs)
        M.assemble()
        ksp = PETSc.KSP().create(self.comm)
        prefix = unique_prefix("mass_")
        set_options(prefix, {"ksp_type": "preonly", "pc_type": "lu",
                             "pc_factor_mat_solver_type": "mumps"})
        ksp.setOptionsPrefix(prefix)
        ksp.setOperators(M)
        ksp.setFromOptions()
        rhs.scale(scale)
        ksp.solve(rhs, out.x.petsc_vec)
        out.x.scatter_forward()
        for obj in (ksp, M, rhs):
            obj.destroy()

    def freeze_tangent_at(self, state: np.ndarray) -> None:
        """With reuse_tangent: assemble the kept tangent at `state` as the first step of a run
        from `state` would — call before restoring a checkpoint; the resumed run then repeats
        the original iterations exactly."""
        for f in (self.w, self.w_n):   # the first predictor: u_{n+1} = u_n = state
            f.x.array[:] = state
            f.x.scatter_forward()
        self.problem.assemble_jacobian_at_current_state()

    # --- stepping ---------------------------------------------------------------------------
    def step(self, external_work: Callable[[], float] | None = None):
        """Advance one step; returns the SNES report. `external_work()` (optional) is called
        after the solve and must return the work of the external loads over the step."""
        self.w.x.array[:] = self.w_n.x.array  # predictor: the last state
        report = self.problem.solve()
        if external_work is not None:
            self.external_work += external_work()
        self._advance()
        return report


    def destroy(self) -> None:
        self.problem.destroy()


class CentralDifference(EnergyBookkeeping):
    """Explicit central differences with a lumped mass: stable only for Δt < 2/ω_max.

    u_{n+1} = u_n + Δt v_n + ½Δt² a_n;  a_{n+1} = M_L⁻¹ (−R(u_{n+1}));  v_{n+1} = v_n + ½Δt (a_n + a_{n+1}).
    The lumped mass is the diagonal of the consistent mass scaled per component to keep the total
    mass (HRZ), positive for any Lagrange element.
    """

    def __init__(self, w: fem.Function, residual: Callable, inertia: Callable, bcs, dt: float,
                 stored_energy: Callable | None = None):
        self.w, self.bcs = w, list(bcs)
        self.dt = check("dt", dt, Range.positive(), "central differences")
        V = w.function_space
        self.comm = V.mesh.comm
        dw, da = ufl.TestFunction(V), ufl.TrialFunction(V)
        self.v, self.a = fem.Function(V, name="velocity"), fem.Function(V, name="acceleration")
        self._residual = fem.form(residual(w, w))
        self.m_inv = self._lumped_inverse(fem.form(inertia(da, dw)))
        self.kinetic = ScalarFunctional(0.5 * inertia(self.v, self.v), self.comm)
        self.strain = ScalarFunctional(stored_energy(w), self.comm) if stored_energy else None
        self.t, self.step_count, self.external_work = 0.0, 0, 0.0
        self._b = fem_petsc.create_vector(self._residual)
        self._bc_dofs = np.unique(np.concatenate([bc.dof_indices()[0] for bc in self.bcs])) if self.bcs else np.array([], int)

    def _lumped_inverse(self, mass_form) -> np.ndarray:
        M = fem_petsc.assemble_matrix(mass_form)
        M.assemble()
        diag = M.getDiagonal()
        ones = diag.duplicate()
        ones.set(1.0)
        rows = diag.duplicate()
        M.mult(ones, rows)  # row sums: Σ_j M_ij
        bs = self.w.function_space.dofmap.index_map_bs
        d, r = diag.getArray(readonly=True), rows.getArray(readonly=True)
        scale = np.empty_like(d)
        for k in range(bs):  # per component: keep the component's total mass
            tot_rows = self.comm.allreduce(float(r[k::bs].sum()), op=MPI.SUM)
            tot_diag = self.comm.allreduce(float(d[k::bs].sum()), op=MPI.SUM)
            scale[k::bs] = tot_rows / tot_diag
        lumped = d * scale
        if np.any(lumped <= 0):
            raise ParameterError("element", "lumped mass", "an element whose HRZ-lumped mass is positive")
        inv = diag.duplicate()
        inv.getArray()[:] = 1.0 / lumped
        ghosted = fem.Function(self.w.function_space)
        ghosted.x.petsc_vec.getArray()[:] = inv.getArray(readonly=True)
        ghosted.x.scatter_forward()
        for obj in (M, diag, ones, rows, inv):
            obj.destroy()
        return ghosted.x.array.copy()

    def _acceleration(self) -> np.ndarray:
        with self._b.localForm() as loc:
            loc.set(0.0)
        fem_petsc.assemble_vector(self._b, self._residual)
        self._b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        self._b.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        with self._b.localForm() as loc:
            acc = -self.m_inv * loc.getArray(readonly=True)
        acc[self._bc_dofs] = 0.0
        return acc

    def set_initial_state(self, u0=None, v0=None) -> None:
        self.w.x.array[:] = 0.0 if u0 is None else u0
        self.v.x.array[:] = 0.0 if v0 is None else v0
        self.w.x.scatter_forward()
        self.a.x.array[:] = self._acceleration()

    def step(self, external_work=None):
        dt = self.dt
        self.w.x.array[:] += dt * self.v.x.array + 0.5 * dt**2 * self.a.x.array
        self.w.x.scatter_forward()
        a_new = self._acceleration()
        self.v.x.array[:] += 0.5 * dt * (self.a.x.array + a_new)
        self.a.x.array[:] = a_new
        self.t += dt
        self.step_count += 1
        return None

