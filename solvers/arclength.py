"""Path following around PETSc SNES: pressure control, volume control and arc length.

The scene supplies a potential Π(w, λ) = Π_int(w) − λ L(w) (a load λ times the load functional L,
e.g. a cavity pressure times the cavity volume), a scalar response r(w) (by default L) and its
unknown w with Dirichlet conditions. The equilibrium R = ∂Π/∂w = 0 is augmented by one scalar
constraint c(w, λ) = 0 that selects the control:

    pressure   c = (λ − λ_target) / λ_ref                       fails at a load maximum
    volume     c = (r − r_target) / r_ref                       fails at a response maximum
    arclength  c = (Δr/r_ref)² + (Δλ/λ_ref)² + ψ²|Δw|²/w_ref² − Δs²   traces through both

(Δ: from the last converged point). SNES solves the n+1 equations [R; f_ref·c] for z = [w; λ];
its Jacobian [[K, R_λ], [c_w, c_λ]] is a shell, and a shell preconditioner solves it exactly by
bordering: one MUMPS LDLᵀ factorisation of the symmetric tangent K per iteration and two
back-substitutions. The same factorisation gives the inertia of K (the number of negative
pivots), recorded at every accepted step so that limit points and bifurcations show on the path.

Beyond dolfiny's Crisfield update, this wrapper predicts along the tangent (oriented by the
previous one), adapts the step to the Newton iteration count, rolls back to the last converged
state and halves the step on failure (with a floor and a diagnosis), rejects a corrector that
jumps off the path or inverts an element, stops on a target response, a scene predicate or a
step budget, and can be checkpointed and resumed exactly (`ContinuationState`).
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

from parameters import ParameterError, Range, check, check_choice, check_positive_int
from solvers.functionals import ScalarFunctional
from solvers.snes import SolverError, assemble_residual, assemble_tangent, reason_name, set_options, unique_prefix

CONTROLS = ("pressure", "volume", "arclength")


@dataclass(frozen=True)
class ContinuationSettings:
    """How to walk along the path. Step sizes are in scaled units of the control's variable:
    Δλ/λ_ref (pressure), Δr/r_ref (volume) or the scaled arc length Δs (arclength)."""

    control: str = "arclength"
    step: float = 0.05
    step_min: float = 1e-4
    step_max: float = 0.25
    target_iterations: int = 4      # the step grows when Newton needs fewer, shrinks when more
    max_iterations: int = 12        # Newton iterations per step before the step is rejected
    max_steps: int = 400
    tolerance: float = 1e-9         # on ‖[R; f_ref c]‖ relative to the reference load f_ref
    psi: float = 0.0                # weight of the displacement norm in the arc length
    jump_factor: float = 5.0        # corrector farther than this × step from the predictor: off the path
    max_turn_deg: float = 30.0      # the tangent may turn by at most this much in one step

    def __post_init__(self):
        owner = "continuation"
        check_choice("control", self.control, CONTROLS, owner)
        check("step", self.step, Range.positive(), owner)
        check("step_min", self.step_min, Range.positive(), owner)
        check("step_max", self.step_max, Range.positive(), owner)
        if not self.step_min <= self.step <= self.step_max:
            raise ParameterError("step", self.step, f"step_min = {self.step_min:g} <= step <= step_max = "
                                 f"{self.step_max:g}", owner)
        check_positive_int("target_iterations", self.target_iterations, owner)
        check_positive_int("max_iterations", self.max_iterations, owner)
        check_positive_int("max_steps", self.max_steps, owner)
        check("tolerance", self.tolerance, Range.open(0.0, 1.0), owner)
        check("psi", self.psi, Range.non_negative(), owner)
        check("jump_factor", self.jump_factor, Range(lower=1.0), owner)
        check("max_turn_deg", self.max_turn_deg, Range(0.0, 180.0, False, True), owner)


@dataclass
class ContinuationState:
    """Everything needed to continue a path exactly where it stopped (see `checkpoint_arrays`)."""

    step: int = 0
    s: float = 0.0                     # accumulated scaled arc length of the accepted steps
    load: float = 0.0                  # λ at the last accepted point
    response: float = 0.0              # r at the last accepted point
    step_size: float = 0.0
    tangent_load: float = 1.0          # λ-component of the last unit tangent
    history: list = field(default_factory=list)   # one dict per accepted step

    def scalars(self) -> dict:
        d = asdict(self)
        d.pop("history")
        return d


class ContinuationStopped(RuntimeError):
    """The path could not be continued: the step fell below its floor. Carries the diagnosis."""

    def __init__(self, message: str, diagnosis: dict):
        self.diagnosis = diagnosis
        details = "; ".join(f"{k}={_fmt(v)}" for k, v in diagnosis.items())
        super().__init__(f"{message} ({details})")


def _fmt(v):
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, list):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    return str(v)


class LoadedSystem:
    """The scene's side: Π_int(w), the load functional L(w), the load λ and the response r(w)."""

    def __init__(self, w: fem.Function, bcs, internal_energy, load_functional, load: fem.Constant,
                 response=None, admissible: Callable[[], tuple[bool, str]] | None = None,
                 diagnostics: Callable[[], dict] | None = None):
        self.w, self.bcs, self.load = w, list(bcs), load
        V = w.function_space
        dw, du = ufl.TestFunction(V), ufl.TrialFunction(V)
        potential = internal_energy - load * load_functional
        R = ufl.derivative(potential, w, dw)
        self.R = fem.form(R)
        self.K = fem.form(ufl.derivative(R, w, du))
        self.R_load = fem.form(-ufl.derivative(load_functional, w, dw))
        response = load_functional if response is None else response
        self.r = ScalarFunctional(response, w.function_space.mesh.comm)
        self.r_w = fem.form(ufl.derivative(response, w, dw))
        self.admissible = admissible or (lambda: (True, ""))
        # scene quantities added to a failure's diagnosis (e.g. the smallest det F)
        self.diagnostics = diagnostics or dict


class PathFollower:
    """Follows the equilibrium path of a `LoadedSystem` with the chosen control."""

    def __init__(self, system: LoadedSystem, settings: ContinuationSettings, load_scale: float,
                 response_scale: float | None = None, prefix: str = "path_", options: dict | None = None,
                 on_accept: Callable[[dict], None] | None = None):
        self.sys, self.cfg = system, settings
        self.lam_ref = float(load_scale)
        self.r_ref = None if response_scale is None else float(response_scale)
        if not self.lam_ref > 0 or (self.r_ref is not None and not self.r_ref > 0):
            raise ValueError("load_scale and response_scale must be positive")
        self.on_accept = on_accept
        w = system.w
        self.comm = comm = w.function_space.mesh.comm
        imap, bs = w.function_space.dofmap.index_map, w.function_space.dofmap.index_map_bs
        self.n_local = imap.size_local * bs
        self.n_global = imap.size_global * bs
        self.owner = comm.size - 1                       # the rank that holds λ in z
        extra = 1 if comm.rank == self.owner else 0

        # work vectors in the layout of w
        self.K = fem_petsc.create_matrix(system.K)
        self.K.setOption(PETSc.Mat.Option.SYMMETRIC, True)
        self.b = fem_petsc.create_vector(system.R)
        self.R_load = fem_petsc.create_vector(system.R_load)
        self.r_w = fem_petsc.create_vector(system.r_w)
        self.c_w = self.r_w.duplicate()
        self.t_w = w.x.petsc_vec.duplicate()           # unit tangent, w part
        self.w_n = w.x.petsc_vec.duplicate()           # last converged w
        self.a = self.b.duplicate()
        self.bb = self.b.duplicate()
        self._zero = self.b.duplicate()
        self._prev_tangent = self.b.duplicate()
        self.c_lam = 0.0

        # the augmented unknown z = [w; λ] and its residual
        self.z = PETSc.Vec().createMPI((self.n_local + extra, self.n_global + 1), comm=comm)
        self.fz = self.z.duplicate()

        self.prefix = unique_prefix(prefix)
        # the factorisation of K: LDLᵀ by MUMPS, ICNTL(13)=1 so the inertia is exact in parallel
        self.kprefix = self.prefix + "k_"
        set_options(self.kprefix, {"ksp_type": "preonly", "pc_type": "cholesky",
                                   "pc_factor_mat_solver_type": "mumps", "mat_mumps_icntl_13": 1})
        self.kinv = PETSc.KSP().create(comm)
        self.kinv.setOptionsPrefix(self.kprefix)
        self.kinv.setOperators(self.K)
        self.kinv.setFromOptions()

        set_options(self.prefix, {"snes_type": "newtonls", "snes_linesearch_type": "basic",
                                  "snes_max_it": settings.max_iterations, "snes_rtol": 0.0,
                                  "snes_stol": 0.0, "snes_max_funcs": 10 * settings.max_iterations + 10,
                                  "ksp_type": "preonly", **(options or {})})
        self.snes = PETSc.SNES().create(comm)
        self.snes.setOptionsPrefix(self.prefix)
        shell = _BorderedShell(self)
        self.J = PETSc.Mat().createPython(((self.z.getLocalSize(), self.n_global + 1),) * 2, shell, comm=comm)
        self.J.setUp()
        self.snes.setFunction(self._residual, self.fz)
        self.snes.setJacobian(self._jacobian, self.J, self.J)
        self.snes.setFromOptions()
        pc = self.snes.getKSP().getPC()
        pc.setType(PETSc.PC.Type.PYTHON)
        pc.setPythonContext(shell)
        self.snes.setConvergenceHistory(length=settings.max_iterations + 1, reset=True)

        self.state = ContinuationState(step_size=settings.step)
        self._control = ("start", 0.0)  # (kind, target) of the constraint being solved
        self.f_ref = 1.0

    # --- z ↔ (w, λ) ------------------------------------------------------------------------
    def _bcast_load(self, z: PETSc.Vec) -> float:
        lam = z.getArray(readonly=True)[-1] if self.comm.rank == self.owner else None
        return self.comm.bcast(lam, root=self.owner)

    def _unpack(self, z: PETSc.Vec) -> float:
        arr = z.getArray(readonly=True)
        self.sys.w.x.petsc_vec.getArray()[:] = arr[: self.n_local]
        self.sys.w.x.scatter_forward()
        lam = self._bcast_load(z)
        self.sys.load.value = lam
        return lam

    def _pack(self, w_vec: PETSc.Vec, lam: float, z: PETSc.Vec) -> None:
        arr = z.getArray()
        arr[: self.n_local] = w_vec.getArray(readonly=True)[: self.n_local]
        if self.comm.rank == self.owner:
            arr[-1] = lam

    def _split(self, z: PETSc.Vec):
        """(local w-part array, λ) of an augmented vector."""
        arr = z.getArray(readonly=True)
        return arr[: self.n_local], self._bcast_load(z)

    def _dot(self, x: np.ndarray, y: np.ndarray) -> float:
        return self.comm.allreduce(float(np.dot(x, y)), op=MPI.SUM)

    # --- the constraint ----------------------------------------------------------------------
    def _constraint(self, lam: float, r: float) -> float:
        kind, target = self._control
        if kind == "pressure":
            return (lam - target) / self.lam_ref
        if kind == "volume":
            return (r - target) / self.r_ref
        ds = self.state.step_size
        dw = self.sys.w.x.petsc_vec.getArray(readonly=True)[: self.n_local] - self.w_n.getArray(readonly=True)[: self.n_local]
        q = ((r - self.state.response) / self.r_ref) ** 2 + ((lam - self.state.load) / self.lam_ref) ** 2
        if self.cfg.psi:
            q += self.cfg.psi**2 * self._dot(dw, dw) / self.w_ref**2
        return (q - ds**2) / (2.0 * ds)

    def _constraint_gradient(self, lam: float, r: float) -> None:
        """c_w (into self.c_w) and c_λ of the current constraint at the current state."""
        kind, _ = self._control
        self.c_w.zeroEntries()
        if kind == "pressure":
            self.c_lam = 1.0 / self.lam_ref
            return
        if kind == "volume":
            self.c_w.axpy(1.0 / self.r_ref, self.r_w)
            self.c_lam = 0.0
            return
        ds = self.state.step_size
        self.c_w.axpy((r - self.state.response) / (self.r_ref**2 * ds), self.r_w)
        if self.cfg.psi:
            arr = self.c_w.getArray()
            dw = self.sys.w.x.petsc_vec.getArray(readonly=True)[: self.n_local] - self.w_n.getArray(readonly=True)[: self.n_local]
            arr[: self.n_local] += self.cfg.psi**2 * dw / (self.w_ref**2 * ds)
        self.c_lam = (lam - self.state.load) / (self.lam_ref**2 * ds)

    # --- assembly ----------------------------------------------------------------------------
    def _assemble_border(self) -> float:
        """R_λ and r_w at the current state (zero on Dirichlet dofs); returns r."""
        for vec, form in ((self.R_load, self.sys.R_load), (self.r_w, self.sys.r_w)):
            with vec.localForm() as loc:
                loc.set(0.0)
            fem_petsc.assemble_vector(vec, form)
            vec.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
            fem_petsc.set_bc(vec, self.sys.bcs, alpha=0.0)
        return self.sys.r()

    def _residual(self, snes, z, fz):
        lam = self._unpack(z)
        assemble_residual(self.b, self.sys.R, self.sys.K, self.sys.bcs, self.sys.w.x.petsc_vec)
        r = self.sys.r()
        arr = fz.getArray()
        arr[: self.n_local] = self.b.getArray(readonly=True)[: self.n_local]
        if self.comm.rank == self.owner:
            arr[-1] = self.f_ref * self._constraint(lam, r)

    def _jacobian(self, snes, z, J, P):
        lam = self._unpack(z)
        self.factorize()
        r = self._assemble_border()
        self._constraint_gradient(lam, r)

    def factorize(self) -> None:
        """Assemble and factorise K at the current w (LDLᵀ; gives the inertia too)."""
        assemble_tangent(self.K, self.sys.K, self.sys.bcs)
        self.kinv.setOperators(self.K)
        self.kinv.setUp()
        self._factored = True

    def negative_pivots(self) -> int:
        """Negative pivots of the last factorisation of K (MUMPS INFOG(12))."""
        return int(self.kinv.getPC().getFactorMatrix().getMumpsInfog(12))

    def solve_bordered(self, rhs_w: PETSc.Vec, rhs_lam: float, out_w: PETSc.Vec) -> float:
        """Solve [[K, R_λ], [c_w, c_λ]] [x_w; x_λ] = [rhs_w; rhs_λ] by bordering; returns x_λ."""
        self.kinv.solve(rhs_w, self.a)
        self.kinv.solve(self.R_load, self.bb)
        denom = self.c_lam - self.c_w.dot(self.bb)
        if denom == 0.0 or not math.isfinite(denom):
            raise SolverError("singular bordered system", 0, "DIVERGED_BORDER", [])
        x_lam = (rhs_lam - self.c_w.dot(self.a)) / denom
        self.a.copy(out_w)
        out_w.axpy(-x_lam, self.bb)
        return x_lam

    # --- tangent and predictor -------------------------------------------------------------------
    def _metric_norm(self, dw_arr: np.ndarray, dr: float, dlam: float) -> float:
        q = (dr / self.r_ref) ** 2 + (dlam / self.lam_ref) ** 2
        if self.cfg.psi:
            q += self.cfg.psi**2 * self._dot(dw_arr, dw_arr) / self.w_ref**2
        return math.sqrt(q)

    def _tangent(self) -> None:
        """Unit tangent (self.t_w, state.tangent_load) at the current converged state, with K
        factorised and R_λ, r_w assembled there: the bordered system with the previous tangent
        as its last row (regular at limit points), so it is oriented along the previous one."""
        prev_w = self._prev_tangent
        self.t_w.copy(prev_w)
        self.c_w.zeroEntries()
        self.c_w.axpy(self.r_w.dot(prev_w) / self.r_ref**2, self.r_w)
        if self.cfg.psi:
            self.c_w.getArray()[: self.n_local] += (self.cfg.psi**2 / self.w_ref**2) * prev_w.getArray(readonly=True)[: self.n_local]
        self.c_lam = self.state.tangent_load / self.lam_ref**2
        self._zero.zeroEntries()
        t_lam = self.solve_bordered(self._zero, 1.0, self.t_w)
        self._normalize_tangent(t_lam)

    def _normalize_tangent(self, t_lam: float) -> None:
        dr = self.r_w.dot(self.t_w)
        norm = self._metric_norm(self.t_w.getArray(readonly=True)[: self.n_local], dr, t_lam)
        self.t_w.scale(1.0 / norm)
        self.state.tangent_load = t_lam / norm
        self.tangent_response = dr / norm

    # --- stepping ------------------------------------------------------------------------------
    def start(self) -> None:
        """Initialise at the current (w, λ), which must be an equilibrium (e.g. the unloaded state).

        If no response scale was given, it is taken from the initial tangent, so that the path
        starts at 45° in the scaled (r, λ) plane: r_ref = |dr/dλ| λ_ref.
        """
        lam = float(self.sys.load.value)
        self.factorize()
        r = self._assemble_border()
        self.f_ref = self.lam_ref * self.R_load.norm()
        if not self.f_ref > 0:
            raise ValueError("the load functional has a zero derivative: nothing drives the path")
        self.state.load, self.state.response = lam, r
        self.sys.w.x.petsc_vec.copy(self.w_n)
        # dw/dλ = −K⁻¹ R_λ at the start; the path starts with increasing load
        self.kinv.solve(self.R_load, self.t_w)
        self.t_w.scale(-1.0)
        if self.r_ref is None:
            self.r_ref = abs(self.r_w.dot(self.t_w)) * self.lam_ref
            if not self.r_ref > 0:
                raise ValueError("the response does not change with the load at the start; give response_scale")
        self.w_ref = max(self.t_w.norm() * self.lam_ref, 1e-300)
        self._normalize_tangent(1.0)
        self.start_pivots = self._last_pivots = self.negative_pivots()

    def resume(self, state: ContinuationState, w_values: np.ndarray, tangent_values: np.ndarray,
               f_ref: float, w_ref: float, r_ref: float, start_pivots: int) -> None:
        """Continue from a checkpoint: (w, λ) of the last accepted point and its tangent."""
        self.state = state
        self.sys.w.x.petsc_vec.getArray()[: self.n_local] = w_values
        self.sys.w.x.scatter_forward()
        self.sys.load.value = state.load
        self.sys.w.x.petsc_vec.copy(self.w_n)
        self.t_w.getArray()[: self.n_local] = tangent_values
        self.f_ref, self.w_ref, self.r_ref = f_ref, w_ref, r_ref
        self.start_pivots = start_pivots
        self.factorize()
        self._assemble_border()
        self._last_pivots = self.negative_pivots()
        self.tangent_response = self.r_w.dot(self.t_w)

    def checkpoint_arrays(self) -> dict:
        """Local arrays and scalars to save after an accepted step (see `resume`)."""
        return {"w": self.w_n.getArray(readonly=True)[: self.n_local].copy(),
                "tangent": self.t_w.getArray(readonly=True)[: self.n_local].copy(),
                "f_ref": self.f_ref, "w_ref": self.w_ref, "r_ref": self.r_ref, "start_pivots": self.start_pivots}

    def _predict(self) -> tuple[float, str]:
        """Put the predictor into z and set the constraint; returns (α along tangent, control)."""
        cfg, st = self.cfg, self.state
        h = st.step_size
        if cfg.control == "arclength":
            alpha = h
            self._control = ("arclength", 0.0)
        elif cfg.control == "pressure":
            target = st.load + h * self.lam_ref
            alpha = (target - st.load) / st.tangent_load if st.tangent_load else math.inf
            self._control = ("pressure", target)
        else:
            target = st.response + h * self.r_ref
            alpha = (target - st.response) / self.tangent_response if self.tangent_response else math.inf
            self._control = ("volume", target)
        if not math.isfinite(alpha) or alpha <= 0.0:
            # the tangent points backwards in the controlled variable: past its extremum
            alpha = h
        # near an extremum of the controlled variable the tangent predictor runs away; never
        # move farther than a few maximal steps along the path in one predictor
        alpha = min(alpha, 4.0 * cfg.step_max)
        w_pred = self.w_n.copy()
        w_pred.axpy(alpha, self.t_w)
        self._pack(w_pred, st.load + alpha * st.tangent_load, self.z)
        w_pred.destroy()
        return alpha, cfg.control

    def step(self) -> dict:
        """One accepted step (with rollbacks and step halving); returns its record."""
        cfg, st = self.cfg, self.state
        failures = []
        while True:
            alpha, _ = self._predict()
            z_pred = self.z.copy()
            reason_text = None
            try:
                self.snes.setTolerances(atol=cfg.tolerance * self.f_ref, rtol=0.0, max_it=cfg.max_iterations)
                self.snes.solve(None, self.z)
                reason = self.snes.getConvergedReason()
                its = self.snes.getIterationNumber()
                hist = [float(x) for x in self.snes.getConvergenceHistory()[0][: its + 1]]
                if reason <= 0 or not all(math.isfinite(x) for x in hist):
                    reason_text = f"SNES {reason_name(reason)}"
            except (SolverError, PETSc.Error) as exc:
                its, hist, reason_text = self.snes.getIterationNumber(), [], f"linear solve failed ({exc})"
            lam = self._unpack(self.z)
            if reason_text is None:
                r = self.sys.r()
                # off the path? distance corrector–predictor against the step length
                dz = self.z.copy()
                dz.axpy(-1.0, z_pred)
                dz_w, dz_lam = self._split(dz)
                jump = self._metric_norm(dz_w, r - self._predicted_response(alpha), dz_lam)
                dz.destroy()
                if jump > cfg.jump_factor * max(alpha, st.step_size):
                    reason_text = f"corrector jumped off the path (distance {jump:.3g} vs step {alpha:.3g})"
                else:
                    ok, why = self.sys.admissible()
                    if not ok:
                        reason_text = f"inadmissible state: {why}"
            if reason_text is None:
                reason_text = self._tangent_at_candidate()
            z_pred.destroy()
            if reason_text is None:
                break
            failures.append({"step_size": st.step_size, "reason": reason_text, "residuals": hist})
            # roll back to the last converged state and halve the step
            self._restore()
            if st.step_size / 2.0 < cfg.step_min:
                raise ContinuationStopped(
                    f"{cfg.control} control could not continue beyond step {st.step}",
                    {"control": cfg.control, "load": st.load, "response": st.response,
                     "step_size": st.step_size, "step_min": cfg.step_min, "last_reason": reason_text,
                     "residual_history": hist, "attempts": len(failures),
                     "tangent_load": st.tangent_load, "tangent_response": self.tangent_response,
                     "negative_pivots": self._last_pivots, **self.sys.diagnostics()})
            st.step_size /= 2.0
        return self._accept(lam, r, its, hist, failures)

    def _tangent_at_candidate(self) -> str | None:
        """Factorise K and compute the tangent at the converged candidate. A turn sharper than
        `max_turn_deg` means the step jumped a corner of the path (or onto its far side): the
        previous tangent is restored and the step rejected (unless it is already at its floor)."""
        st, cfg = self.state, self.cfg
        saved = (st.tangent_load, self.tangent_response)
        self.factorize()
        self._assemble_border()
        self._tangent()
        prev = self._prev_tangent
        cos = (self.r_w.dot(self.t_w) * self.r_w.dot(prev) / self.r_ref**2
               + st.tangent_load * saved[0] / self.lam_ref**2)
        if cfg.psi:
            cos += cfg.psi**2 * self.t_w.dot(prev) / self.w_ref**2
        turn = math.degrees(math.acos(max(-1.0, min(1.0, cos))))
        # Not waived at the step floor: a path that still turns sharply there has a cusp, a
        # bifurcation or a fold of the projection; stopping is honest, doubling back is not.
        if turn <= cfg.max_turn_deg:
            return None
        prev.copy(self.t_w)
        st.tangent_load, self.tangent_response = saved
        return f"tangent turned by {turn:.1f}° in one step (limit {cfg.max_turn_deg:g}°)"

    def _predicted_response(self, alpha: float) -> float:
        return self.state.response + alpha * self.tangent_response

    def _restore(self) -> None:
        """Back to the last converged (w, λ); its tangent is kept, K is re-assembled by SNES."""
        self.w_n.copy(self.sys.w.x.petsc_vec)
        self.sys.w.x.scatter_forward()
        self.sys.load.value = self.state.load

    def _accept(self, lam, r, its, hist, failures) -> dict:
        st, cfg = self.state, self.cfg
        dlam, dr = lam - st.load, r - st.response
        dw = self.sys.w.x.petsc_vec.getArray(readonly=True)[: self.n_local] - self.w_n.getArray(readonly=True)[: self.n_local]
        ds = self._metric_norm(dw, dr, dlam)
        used_step = st.step_size
        st.step += 1
        st.s += ds
        st.load, st.response = lam, r
        self.sys.w.x.petsc_vec.copy(self.w_n)
        pivots = self.negative_pivots()   # of K factorised at this point by _tangent_at_candidate
        self._last_pivots = pivots
        # adapt: aim at target_iterations Newton iterations per step
        factor = math.sqrt(cfg.target_iterations / max(its, 1))
        st.step_size = min(cfg.step_max, max(cfg.step_min, used_step * min(2.0, max(0.5, factor))))
        record = {"step": st.step, "s": st.s, "load": lam, "response": r, "newton_its": its,
                  "step_size": used_step, "negative_pivots": pivots, "extra_pivots": pivots - self.start_pivots,
                  "dload_ds": st.tangent_load, "dresponse_ds": self.tangent_response,
                  "rejected_attempts": len(failures), "residuals": hist}
        st.history.append({k: v for k, v in record.items() if k != "residuals"})
        if self.on_accept is not None:
            self.on_accept(record)
        return record

    _last_pivots = -1

    def run(self, stop: Callable[[dict], str | None]) -> tuple[str, ContinuationStopped | None]:
        """Step until `stop(record)` returns a reason, the step budget is spent, or the path
        cannot continue; returns (why it ended, the ContinuationStopped error if it failed)."""
        while self.state.step < self.cfg.max_steps:
            try:
                record = self.step()
            except ContinuationStopped as exc:
                return "failed", exc
            why = stop(record)
            if why:
                return why, None
        return "max_steps", None

    def destroy(self) -> None:
        for obj in (self.snes, self.kinv, self.K, self.J, self.z, self.fz):
            obj.destroy()


class _BorderedShell:
    """Context of the bordered Jacobian: `mult` (MatShell) y = [[K, R_λ], [c_w, c_λ]] x, for line
    searches and monitors, and `apply` (PCShell) its exact inverse by bordering on K's factors.
    The w-part work vectors are allocated once."""

    def __init__(self, pf: PathFollower):
        self.pf = pf
        self.xw, self.yw = pf.b.duplicate(), pf.b.duplicate()

    def _load(self, x) -> float:
        """Copy the w-part of an augmented vector into self.xw; return its λ-part."""
        xw_arr, x_lam = self.pf._split(x)
        self.xw.getArray()[: self.pf.n_local] = xw_arr
        return x_lam

    def mult(self, mat, x, y):
        pf = self.pf
        x_lam = self._load(x)
        pf.K.mult(self.xw, self.yw)
        self.yw.axpy(x_lam, pf.R_load)
        pf._pack(self.yw, pf.f_ref * (pf.c_w.dot(self.xw) + pf.c_lam * x_lam), y)

    def apply(self, pc, x, y):
        pf = self.pf
        x_lam = self._load(x)
        y_lam = pf.solve_bordered(self.xw, x_lam / pf.f_ref, self.yw)
        pf._pack(self.yw, y_lam, y)


# --- reading a traced path -------------------------------------------------------------------
def locate_extrema(history: list[dict], key: str, slope_key: str, others: dict[str, str] | None = None):
    """Local extrema of history[key] along the path, located between accepted steps.

    Where the slope d(key)/ds (history[slope_key], exact at every accepted point from its
    tangent) changes sign between two steps, the cubic Hermite interpolant in s of the values
    and slopes at both ends gives the extremum to O(Δs⁴); `others` = {name: (value key, slope key)}
    are interpolated at the same s. Returns dicts with s, the value, kind ('max'/'min') and the
    interpolated others.
    """
    out = []
    others = others or {}
    for a, b in zip(history, history[1:]):
        ga, gb = a[slope_key], b[slope_key]
        if ga == 0.0 or ga * gb > 0.0:
            continue
        h = b["s"] - a["s"]
        if h <= 0.0:
            continue
        # Hermite cubic: its derivative is quadratic in τ ∈ [0, 1]; take its root in [0, 1]
        f0, f1, d0, d1 = a[key], b[key], ga * h, gb * h
        c2 = 3 * (d0 + d1) - 6 * (f1 - f0)          # coefficients of p'(τ) = d0 + c1 τ + c2 τ²
        c1 = 6 * (f1 - f0) - 4 * d0 - 2 * d1
        roots = np.roots([c2, c1, d0]) if abs(c2) > 1e-14 * (abs(c1) + abs(d0)) else np.array([-d0 / c1])
        roots = [float(t.real) for t in np.atleast_1d(roots) if abs(t.imag) < 1e-12 and -1e-9 <= t.real <= 1 + 1e-9]
        if not roots:
            continue
        tau = min(max(roots[0], 0.0), 1.0)
        rec = {"s": a["s"] + tau * h, key: _hermite(f0, f1, d0, d1, tau), "kind": "max" if ga > 0 else "min",
               "after_step": a["step"]}
        for name, (vk, sk) in others.items():
            rec[name] = _hermite(a[vk], b[vk], a[sk] * h, b[sk] * h, tau)
        out.append(rec)
    return out


def _hermite(f0, f1, d0, d1, t):
    h00, h10, h01, h11 = 2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t, -2 * t**3 + 3 * t**2, t**3 - t**2
    return h00 * f0 + h10 * d0 + h01 * f1 + h11 * d1
