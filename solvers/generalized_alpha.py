"""Time integration of M ü + R(u) = F(t) for any dolfinx residual: generalized-α and relatives,
with a fixed step or an adaptive one under a local error estimate.

Implicit schemes (one nonlinear SNES solve per step, unknown u_{n+1}):

    generalized-α (Chung–Hulbert) from ρ∞:  α_m = (2ρ∞ − 1)/(ρ∞ + 1), α_f = ρ∞/(ρ∞ + 1),
                                             γ = ½ − α_m + α_f, β = ¼ (1 − α_m + α_f)²
    Newmark average acceleration:            α_m = α_f = 0, γ = ½, β = ¼  (= generalized-α, ρ∞ = 1)
    backward Euler:                          v_{n+1} = (u_{n+1} − u_n)/Δt, a_{n+1} = (v_{n+1} − v_n)/Δt

with the balance imposed at the α-levels, M a_{n+1−α_m} + R(u_{n+1−α_f}) = F(t_{n+1−α_f}),
x_{n+1−α} = (1 − α) x_{n+1} + α x_n, while Dirichlet conditions and algebraic constraints (the
scene decides which fields are algebraic, e.g. a mixed pressure) hold at t_{n+1}. The update
coefficients are fem.Constants: changing Δt does not recompile anything. `reuse_tangent=True`
keeps one Jacobian (modified Newton: for the ~1e-4 strains of the unfolding shell it converges in
one or two iterations); the effective tangent c_au (1 − α_m) M + (1 − α_f) K depends on Δt through
c_au = 1/(βΔt²), so it is re-assembled (at u_n) whenever Δt changes — a tangent kept from a step
Δt_K makes modified Newton diverge in the mass-dominated modes once Δt < Δt_K/√2.

Newton starts, at a fixed step, from the last state u_n (a fixed step need not resolve the
acceleration of the mesh's highest modes, and extrapolating a_n would mislead it), and at an
adaptive step from the second-order predictor u* = u_n + Δt v_n + ½Δt² a_n (the error test makes
the step resolve a_n). It stops when the residual falls below rtol × its first value (adaptive:
StepControl.newton_rtol, so that Newton's error is that fraction of the predictor–corrector
distance, itself proportional to the local error estimate), or below FORCE_RTOL × the problem's
force scale (the static residual of the initial state, set by `set_initial_state`), or when the
correction falls below snes_stol × ‖u‖: with a small Δt the inertial terms c_au M u dominate the
residual and its round-off floor, and only the correction measures convergence there.

Adaptive steps (`StepControl`): the local error of the displacement is estimated by the
Zienkiewicz–Xie formula generalised to the α-levels,

    e_{n+1} = C Δt² (a_{n+1} − a_n),   C = β + (α_m − α_f)/2 − 1/6

(C = 1/12 for Newmark; a_n approximates ü(t_n + (α_m − α_f)Δt), which gives the (α_m − α_f)/2; the
estimate equals C/β times the distance between the corrector and the predictor u*). A step is
accepted when ‖e‖_∞ ≤ tol × scale (scale: ‖u_0‖_∞ unless given), else it is repeated with a smaller
Δt × max(shrink, safety · (tol scale/‖e‖)^{1/3}). Δt grows only after `window` accepted steps
at the same Δt, by min(grow, safety · (tol scale/max ‖e‖)^{1/3}) over those steps, and only if that
is ≥ `grow_min`: each change of Δt costs a re-assembled tangent, and an error estimate that
oscillates with the phase of an unresolved high mode would otherwise grow Δt in a trough and
reject the next step. A failed Newton solve is a rejection too (Δt × `shrink_on_failure`).

Explicit central differences with a lumped (HRZ-scaled diagonal) mass: `CentralDifference`.

Every stepper's `step()` returns a `StepReport`. Energy bookkeeping every step: kinetic ½ vᵀMv,
the scene's stored energy, and the external work the scene reports; the balance
E_kin + E_strain − W_ext is the drift.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Callable

import numpy as np
import ufl
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from mpi4py import MPI
from petsc4py import PETSc

from forms.functionals import ScalarFunctional
from parameters import ParameterError, Range, check, check_choice, check_positive_int
from solvers.snes import NonlinearProblem, SolverError, assemble_load_vector, set_options, unique_prefix

SCHEMES = ("generalized_alpha", "newmark", "backward_euler")
# the second-order members, whose local error estimate (Scheme.error_constant) an adaptive step needs
ADAPTIVE_SCHEMES = ("generalized_alpha", "newmark")
ERROR_NORMS = ("max", "mass")      # of the adaptive step's local error estimate (StepControl.norm)
# Newton of the implicit steppers: full steps (no line search: near the residual's round-off floor
# a backtracking search fails although the solve has converged) and a correction-based stop
STEPPER_NEWTON = {"snes_linesearch_type": "basic", "snes_stol": 1e-10}
FORCE_RTOL = 1e-7   # Newton's absolute tolerance relative to the force scale ‖R(u_0)‖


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

    @property
    def error_constant(self) -> float:
        """C of the local displacement error C Δt³ u⃛ ≈ C Δt² (a_{n+1} − a_n) (second-order members):
        u_{n+1} − u_n − Δt v_n = Δt² ((½ − β) a_n + β a_{n+1}) with a_n ≈ ü(t_n + (α_m − α_f)Δt)
        against the Taylor series' ½Δt² ü + Δt³ u⃛/6."""
        if self.name not in ADAPTIVE_SCHEMES:
            raise ParameterError("scheme", self.name, "a second-order scheme for an adaptive step "
                                 f"({' or '.join(ADAPTIVE_SCHEMES)})", "time stepper")
        return self.beta + 0.5 * (self.alpha_m - self.alpha_f) - 1.0 / 6.0


@dataclass(frozen=True)
class StepControl:
    """Adaptive Δt: local error tolerance and the controller's limits (see the module docstring)."""

    tol: float = 1e-4
    dt_initial: float = 1e-3
    dt_min: float = 1e-9
    dt_max: float | None = None     # None: no upper bound
    safety: float = 0.85
    grow: float = 2.0               # the largest growth factor of one step
    grow_min: float = 1.25          # smaller proposed growth: keep Δt (a change costs a tangent)
    window: int = 4                 # accepted steps at one Δt before it may grow
    shrink: float = 0.2             # the largest reduction after a rejection
    shrink_on_failure: float = 0.25
    scale: float | None = None      # displacement scale of the tolerance (None: ‖u_0‖ in the norm)
    norm: str = "max"               # "max": the largest nodal error; "mass": sqrt(eᵀMe)
    newton_rtol: float = 1e-3       # Newton's residual reduction (see the module docstring)

    def __post_init__(self):
        owner = "step control"
        check("tol", self.tol, Range.open(0.0, 1.0), owner)
        check("dt_initial", self.dt_initial, Range.positive(), owner)
        check("dt_min", self.dt_min, Range(0.0, self.dt_initial, False, True), owner)
        if self.dt_max is not None:
            check("dt_max", self.dt_max, Range(self.dt_initial, 1e300, True, True), owner)
        check("safety", self.safety, Range(0.1, 1.0, True, True), owner)
        check("grow", self.grow, Range(1.0, 10.0, True, True), owner)
        check("grow_min", self.grow_min, Range(1.0, self.grow, True, True), owner)
        check_positive_int("window", self.window, owner)
        check("shrink", self.shrink, Range.open(0.0, 1.0), owner)
        check("shrink_on_failure", self.shrink_on_failure, Range.open(0.0, 1.0), owner)
        if self.scale is not None:
            check("scale", self.scale, Range.positive(), owner)
        check_choice("norm", self.norm, ERROR_NORMS, owner)
        check("newton_rtol", self.newton_rtol, Range.open(0.0, 1.0), owner)

    def proposal(self, error: float) -> float:
        """The controller's factor for the next Δt from error = ‖e‖/(tol scale) (local error ∝ Δt³)."""
        factor = self.grow if error <= 0.0 else self.safety * error ** (-1.0 / 3.0)
        return min(self.grow, max(self.shrink, factor))


@dataclass
class StepReport:
    """What one step did (every stepper returns one)."""

    dt: float                    # the step taken (the accepted attempt's)
    t: float                     # the time reached
    iterations: int = 0          # Newton iterations of the accepted solve (0: explicit)
    residuals: list[float] = field(default_factory=list)
    error: float | None = None   # local error estimate / (tol × scale) of the accepted step (adaptive)
    rejected: int = 0            # attempts rejected before it (error too large or Newton failed)
    tangents: int = 0            # tangents assembled for this step (frozen tangent: on a change of Δt)

    def as_dict(self) -> dict:
        return asdict(self)


class NewmarkState:
    """u_n, v_n, a_n, the step's v and a, the time, the step count, the external work, and the
    update coefficients as fem.Constants (changing Δt recompiles nothing); shared by the implicit
    steppers of this family, which extend `snapshot`/`restore` with state of their own."""

    def _init_state(self, w: fem.Function, scheme: Scheme, dt: float, owner: str) -> None:
        self.w, self.scheme = w, scheme
        self.dt = check("dt", dt, Range.positive(), owner)
        self._owner = owner
        V = w.function_space
        self.comm = V.mesh.comm
        self.w_n, self.v_n, self.a_n = (fem.Function(V, name=n) for n in ("u_n", "v_n", "a_n"))
        self.v, self.a = fem.Function(V, name="velocity"), fem.Function(V, name="acceleration")
        self.c = {k: fem.Constant(V.mesh, PETSc.ScalarType(v)) for k, v in scheme.coefficients(dt).items()}
        self._c = {k: float(c.value) for k, c in self.c.items()}   # their values, for the numpy updates
        # the local arrays (views, valid as long as the Functions: the updates of every step use them)
        self._x = {"w": w.x.array, "w_n": self.w_n.x.array, "v_n": self.v_n.x.array, "a_n": self.a_n.x.array,
                   "v": self.v.x.array, "a": self.a.x.array}
        self.t, self.step_count, self.external_work = 0.0, 0, 0.0

    def snapshot(self) -> tuple[dict[str, np.ndarray], dict]:
        """(local arrays, scalars) from which `restore` continues exactly: u_n, v_n, a_n, t,
        the step count, Δt and the external work."""
        arrays = {"u_n": self.w_n.x.array.copy(), "v_n": self.v_n.x.array.copy(), "a_n": self.a_n.x.array.copy()}
        return arrays, {"t": self.t, "step_count": self.step_count, "dt": self.dt, "external_work": self.external_work}

    def restore(self, arrays: dict[str, np.ndarray], scalars: dict) -> None:
        """Continue from a `snapshot()` (of a stepper built the same way on the same layout)."""
        for f, key in ((self.w_n, "u_n"), (self.v_n, "v_n"), (self.a_n, "a_n"), (self.w, "u_n"), (self.v, "v_n"),
                       (self.a, "a_n")):
            f.x.array[:] = arrays[key]
            f.x.scatter_forward()
        self.set_dt(scalars["dt"])
        self.t, self.step_count, self.external_work = scalars["t"], scalars["step_count"], scalars["external_work"]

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
            self._c[k] = float(self.c[k].value)

    def _new_rates(self) -> tuple[np.ndarray, np.ndarray]:
        """(v_{n+1}, a_{n+1}) of the scheme from the solved w = u_{n+1} (local arrays)."""
        c, x = self._c, self._x
        v_n, a_n = x["v_n"], x["a_n"]
        du = x["w"] - x["w_n"]
        a_new = c["c_au"] * du + c["c_av"] * v_n + c["c_aa"] * a_n
        v_new = c["c_vu"] * du + c["c_vv"] * v_n + c["c_va"] * a_n
        return v_new, a_new

    def _advance(self, rates: tuple[np.ndarray, np.ndarray] | None = None) -> None:
        """After a converged solve: the new v and a from the scheme, and (u, v, a)_n ← (u, v, a)_{n+1}."""
        v_new, a_new = rates if rates is not None else self._new_rates()
        x = self._x
        x["a"][:] = a_new
        x["v"][:] = v_new
        x["w_n"][:] = x["w"]
        x["v_n"][:] = v_new
        x["a_n"][:] = a_new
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


def _max_abs(comm: MPI.Comm, x: np.ndarray) -> float:
    local = float(np.max(np.abs(x))) if x.size else 0.0
    return comm.allreduce(local, op=MPI.MAX) if comm.size > 1 else local


class TimeStepper(NewmarkState, EnergyBookkeeping):
    """Implicit integration of the scene's residual. The scene supplies:

    - `w`: the unknown Function (its value is u_{n+1} during a solve);
    - `residual(w_alpha, w_end)`: the static residual 1-form (internal minus external forces)
      with the state at the α-level `w_alpha` and, for algebraic fields, at t_{n+1} `w_end`;
    - `inertia(a, dw)`: the inertial virtual work 1-form for an acceleration expression `a`;
    - `bcs`, and optionally `stored_energy(w)` (a 0-form) for the energy bookkeeping.

    `control`: a StepControl for adaptive steps (then `dt` is ignored and control.dt_initial is
    the first step), or None for the fixed step `dt`.
    """

    def __init__(self, w: fem.Function, residual: Callable, inertia: Callable, bcs, scheme: Scheme,
                 dt: float | None = None, stored_energy: Callable | None = None, prefix: str = "dyn_",
                 options: dict | None = None, reuse_tangent: bool = False, control: StepControl | None = None):
        self.control = control
        if control is not None:
            scheme.error_constant   # noqa: B018  (refuses a first-order scheme)
            dt = control.dt_initial
        elif dt is None:
            raise ParameterError("dt", dt, "a positive step, or a StepControl for adaptive steps", "time stepper")
        self._init_state(w, scheme, dt, "time stepper")
        self.bcs = list(bcs)
        V = w.function_space
        a_alpha, w_alpha = self._alpha_levels()
        dw = ufl.TestFunction(V)
        self._inertia = inertia
        form = inertia(a_alpha, dw) + residual(w_alpha, w)
        self.reuse_tangent = reuse_tangent
        self._residual_form = fem.form(residual(w, w))
        # NonlinearProblem's residual skips the Dirichlet lifting while the iterates satisfy the
        # conditions (the predictor does, and Newton's correction vanishes on those rows)
        newton = {**STEPPER_NEWTON, **({"snes_rtol": control.newton_rtol} if control else {}), **(options or {})}
        self.problem = NonlinearProblem(form, w, self.bcs, prefix=prefix, options=newton, freeze_jacobian=reuse_tangent)
        self._caller_atol = options is not None and "snes_atol" in options
        self.rejections = 0          # over the run
        self.tangent_assemblies = 0  # frozen tangent: over the run
        self._tangent_dt: float | None = None
        self._tangent_at: np.ndarray | None = None
        self._recent_errors: list[float] = []   # accepted errors at the current Δt (the controller's window)
        self.error_scale = control.scale if control is not None else None
        self.force_scale: float | None = None
        self.strain = ScalarFunctional(stored_energy(w), self.comm) if stored_energy else None
        self._mass_form = fem.form(inertia(ufl.TrialFunction(V), dw))
        # ½ vᵀ M v with the mass matrix (no conditions: v vanishes on them) assembled once
        self._mass = fem_petsc.assemble_matrix(self._mass_form)
        self._mass.assemble()
        self._mx, self._my = self._mass.createVecRight(), self._mass.createVecRight()

    # --- set-up ------------------------------------------------------------------------------
    def set_initial_state(self, u0: np.ndarray | None = None, v0: np.ndarray | None = None,
                          acceleration: str = "solve") -> None:
        """u_0, v_0 (local arrays incl. ghosts, or None for zero) and a_0: `solve` M a_0 = −R(u_0)
        (needed for second order when the start is not an equilibrium, e.g. a released load), or
        `zero` (a start at rest in equilibrium, or a singular mass as in mixed formulations).
        Sets the force scale of Newton's absolute tolerance (‖R(u_0)‖) and, for adaptive steps,
        the displacement scale of the error tolerance (‖u_0‖_∞ unless the control gives one)."""
        check_choice("acceleration", acceleration, ("solve", "zero"), "time stepper")
        for f, x in ((self.w_n, u0), (self.v_n, v0)):
            f.x.array[:] = 0.0 if x is None else x
            f.x.scatter_forward()
        self.w.x.array[:] = self.w_n.x.array
        self.w.x.scatter_forward()
        self.a_n.x.array[:] = 0.0
        rhs = self._residual_vector(self.w)
        self.force_scale = rhs.norm()
        if acceleration == "solve":
            self._solve_mass(rhs, self.a_n, scale=-1.0)
        else:
            rhs.destroy()
        self.v.x.array[:] = self.v_n.x.array
        self.a.x.array[:] = self.a_n.x.array
        self._set_force_tolerance()
        if self.control is not None and self.error_scale is None:
            self.error_scale = self._norm(self.w_n.x.array)
            if self.error_scale == 0.0:
                raise ParameterError("scale", 0.0, "a positive displacement scale for the error tolerance "
                                     "(the initial displacement is zero: give StepControl.scale)", "time stepper")

    def _set_force_tolerance(self) -> None:
        """atol = FORCE_RTOL × the force scale, unless the caller's options set one (a fixed atol
        in these units would be too strict for a stiff start or too loose for a gentle one)."""
        if self.force_scale and not self._caller_atol:
            rtol, _, stol, max_it = self.problem.snes.getTolerances()
            self.problem.snes.setTolerances(rtol=rtol, atol=FORCE_RTOL * self.force_scale, stol=stol, max_it=max_it)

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

    # --- the kept tangent ---------------------------------------------------------------------
    def _assemble_tangent(self, at: np.ndarray) -> None:
        """The frozen tangent at w = w_n = `at` (the α-level state u_n) for the current Δt."""
        keep = self.w_n.x.array.copy()
        for f in (self.w, self.w_n):
            f.x.array[:] = at
            f.x.scatter_forward()
        self.problem.assemble_jacobian_at_current_state()
        self.w_n.x.array[:] = keep
        self.w_n.x.scatter_forward()
        self._tangent_dt, self._tangent_at = self.dt, at.copy()
        self.tangent_assemblies += 1

    # --- stepping ---------------------------------------------------------------------------
    def _attempt(self):
        """One solve for u_{n+1} at the current Δt from the predictor (the module docstring);
        the state (u, v, a)_n is untouched. Returns the SNES report."""
        if self.reuse_tangent and self._tangent_dt != self.dt:
            self._assemble_tangent(self.w_n.x.array)
        dt = self.dt
        x = self._x
        if self.control is None:
            x["w"][:] = x["w_n"]
        else:
            x["w"][:] = x["w_n"] + dt * x["v_n"] + 0.5 * dt**2 * x["a_n"]
        self.w.x.scatter_forward()
        return self.problem.solve()

    def step(self, external_work: Callable[[], float] | None = None) -> StepReport:
        """Advance one step (adaptive: repeat with a smaller Δt until the error estimate passes).
        `external_work()` (optional) is called after the accepted solve and must return the work
        of the external loads over the step. Raises SolverError when Newton fails at a fixed
        step, or below Δt_min of an adaptive one."""
        tangents0 = self.tangent_assemblies
        if self.control is None:
            report = self._attempt()
            if external_work is not None:
                self.external_work += external_work()
            self._advance()
            return StepReport(self.dt, self.t, report.iterations, report.residuals,
                              tangents=self.tangent_assemblies - tangents0)
        ctl = self.control
        rejected = 0
        while True:
            try:
                report = self._attempt()
            except SolverError as exc:
                self._reject(ctl.shrink_on_failure, exc)
                rejected += 1
                continue
            rates = self._new_rates()
            error = self._error(rates[1])
            if error <= 1.0:
                break
            self._reject(ctl.proposal(error), None)
            rejected += 1
        if external_work is not None:
            self.external_work += external_work()
        dt_taken = self.dt
        self._advance(rates)
        self._recent_errors = self._recent_errors[-(ctl.window - 1):] + [error] if ctl.window > 1 else [error]
        if len(self._recent_errors) == ctl.window:
            factor = ctl.proposal(max(self._recent_errors))
            dt_max = ctl.dt_max or math.inf
            if factor >= ctl.grow_min and self.dt < dt_max:
                self.set_dt(min(dt_max, self.dt * factor))
                self._recent_errors = []
        return StepReport(dt_taken, self.t, report.iterations, report.residuals, error=error, rejected=rejected,
                          tangents=self.tangent_assemblies - tangents0)

    def _mass_product(self, x: np.ndarray) -> float:
        """xᵀ M x of a local array (owned part; summed over ranks)."""
        n = self._mx.getLocalSize()
        self._mx.getArray()[:] = x[:n]
        self._mass.mult(self._mx, self._my)
        return self._mx.dot(self._my)

    def kinetic(self) -> float:
        return 0.5 * self._mass_product(self.v.x.array)

    def _norm(self, x: np.ndarray) -> float:
        if self.control.norm == "max":
            return _max_abs(self.comm, x)
        return math.sqrt(max(self._mass_product(x), 0.0))

    def _error(self, a_new: np.ndarray) -> float:
        """‖C Δt² (a_{n+1} − a_n)‖ / (tol × scale)."""
        e = abs(self.scheme.error_constant) * self.dt**2 * self._norm(a_new - self._x["a_n"])
        return e / (self.control.tol * self.error_scale)

    def _reject(self, factor: float, failure: SolverError | None) -> None:
        """Repeat the step with Δt × factor; below Δt_min the run cannot continue."""
        dt = self.dt * factor
        self.rejections += 1
        self._recent_errors = []
        if dt < self.control.dt_min:
            why = "Newton failed" if failure is not None else "the error estimate stayed above the tolerance"
            raise SolverError(f"adaptive step below dt_min = {self.control.dt_min:g} ({why})",
                              failure.iterations if failure else 0, failure.reason if failure else "error_estimate",
                              failure.residuals if failure else [], {"t": self.t, "dt": dt})
        self.set_dt(dt)

    # --- the stepper's state, for checkpoints ---------------------------------------------
    def snapshot(self) -> tuple[dict[str, np.ndarray], dict]:
        """NewmarkState's snapshot plus the controller's state and the kept tangent's (state, Δt):
        `restore` continues bit for bit."""
        arrays, scalars = super().snapshot()
        if self._tangent_at is not None:
            arrays["tangent_at"] = self._tangent_at.copy()
        scalars.update(rejections=self.rejections, tangent_assemblies=self.tangent_assemblies,
                       tangent_dt=self._tangent_dt, recent_errors=list(self._recent_errors),
                       error_scale=self.error_scale, force_scale=self.force_scale)
        return arrays, scalars

    def restore(self, arrays: dict[str, np.ndarray], scalars: dict) -> None:
        if scalars.get("tangent_dt") is not None and "tangent_at" in arrays and self.reuse_tangent:
            self.set_dt(scalars["tangent_dt"])
            self._assemble_tangent(np.asarray(arrays["tangent_at"]))
        super().restore(arrays, scalars)
        self.rejections, self.tangent_assemblies = scalars["rejections"], scalars["tangent_assemblies"]
        self._recent_errors = list(scalars["recent_errors"])
        self.error_scale, self.force_scale = scalars["error_scale"], scalars["force_scale"]
        self._set_force_tolerance()

    def destroy(self) -> None:
        self.problem.destroy()
        for obj in (self._mass, self._mx, self._my):
            obj.destroy()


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

    def snapshot(self) -> tuple[dict[str, np.ndarray], dict]:
        """(local arrays, scalars) from which `restore` continues exactly."""
        arrays = {"u": self.w.x.array.copy(), "v": self.v.x.array.copy(), "a": self.a.x.array.copy()}
        return arrays, {"t": self.t, "step_count": self.step_count, "dt": self.dt, "external_work": self.external_work}

    def restore(self, arrays: dict[str, np.ndarray], scalars: dict) -> None:
        for f, key in ((self.w, "u"), (self.v, "v"), (self.a, "a")):
            f.x.array[:] = arrays[key]
            f.x.scatter_forward()
        self.dt, self.t, self.step_count = scalars["dt"], scalars["t"], scalars["step_count"]
        self.external_work = scalars["external_work"]

    def step(self, external_work=None) -> StepReport:
        dt = self.dt
        self.w.x.array[:] += dt * self.v.x.array + 0.5 * dt**2 * self.a.x.array
        self.w.x.scatter_forward()
        a_new = self._acceleration()
        self.v.x.array[:] += 0.5 * dt * (self.a.x.array + a_new)
        self.a.x.array[:] = a_new
        self.t += dt
        self.step_count += 1
        return StepReport(dt, self.t)

