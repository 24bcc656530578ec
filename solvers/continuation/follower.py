"""The path follower: predictor, SNES corrector on the bordered system, step control, rollback.

SNES solves the n+1 equations [R(w, λ); f_ref·c(w, λ)] = 0 for z = [w; λ], c the step's
constraint (solvers.continuation.controls). Its Jacobian [[K, R_λ], [c_w, c_λ]] is a shell whose
exact inverse, a shell preconditioner, borders one LDLᵀ factorisation of K per Newton iteration
(solvers.continuation.bordered). Every step:

1. predicts along the path: z_n + α t_n (tangent), z_n + α t_n + α²/2 κ_n (quadratic, with the
   curvature κ_n = (t_n − t_{n−1})/Δs_n from the last two tangents), or the cubic Hermite
   interpolant of the last two points and tangents extrapolated by α (cubic, the default);
2. corrects with SNES; rejects a corrector that did not converge, jumped off the path or reached
   an inadmissible state (e.g. an inverted element), rolls back and halves the step;
3. takes the unit tangent at the new point from the factorisation of K that Newton's last
   iteration left (no factorisation of its own: K at the last iterate differs from K at the
   converged point by the last, tolerance-sized update), oriented along the previous tangent;
   that factorisation's negative pivots are the step's inertia;
4. asks the step controller (solvers.continuation.step_control) whether to keep the step and how
   long the next one should be, from the predictor error, the tangent's turn and the Newton count;
5. where dλ/ds or dr/ds changed sign over the step, locates the extremum by a direct solve
   (solvers.continuation.extrema): Newton on dλ/ds = 0 along the path, by secants in the arc
   length from the step's start, each point a corrector from the Hermite interpolant of the step.

The follower owns its state: `snapshot()` gives every array and scalar needed to continue
exactly where it stopped, `restore(snapshot)` continues from one; `restore_point(point)` puts the
system in an accepted point's state, `turn_along(direction, step)` points the next step along a
direction (a switch of branch at a bifurcation, solvers.continuation.branch).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Callable

import numpy as np
from dolfinx.fem import petsc as fem_petsc
from petsc4py import PETSc

from solvers.continuation import extrema as extrema_mod
from solvers.continuation.bordered import BorderedTangent
from solvers.continuation.controls import CONSTRAINTS, ArcLength
from solvers.continuation.path import Correction, Metric, PathPoint, hermite, hermite_vector
from solvers.continuation.settings import ContinuationSettings
from solvers.continuation.step_control import StepController
from solvers.errors import petsc_message
from solvers.snes import ResidualAssembler, SolverError, reason_name, set_options, unique_prefix, user_option


@dataclass
class ContinuationState:
    """The bookkeeping of a path (the arrays live in the follower's PathPoints)."""

    step: int = 0
    s: float = 0.0                     # accumulated scaled arc length of the accepted steps
    load: float = 0.0                  # λ at the last accepted point
    response: float = 0.0              # r at the last accepted point
    step_size: float = 0.0             # the step the next step will try
    tangent_load: float = 1.0          # dλ/ds at the last accepted point
    newton_its: int = 0                # all Newton iterations, rejected steps and located extrema included
    rejected: int = 0
    history: list = field(default_factory=list)    # one dict per accepted step
    extrema: list = field(default_factory=list)    # located extrema of the load and the response

    def scalars(self) -> dict:
        d = asdict(self)
        for k in ("history", "extrema"):
            d.pop(k)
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


class PathFollower:
    """Follows the equilibrium path of a `LoadedSystem` with the chosen control."""

    def __init__(self, system, settings: ContinuationSettings, load_scale: float,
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

        self.prefix = unique_prefix(prefix)
        self.tangent = BorderedTangent(system, self.factorisation(self.prefix)[0])
        self.b = fem_petsc.create_vector(system.R)
        self._assemble_residual = ResidualAssembler(system.R, system.K, system.bcs, comm)
        self._work = [self.b.duplicate() for _ in range(2)]   # predictor, Δw
        self.z = PETSc.Vec().createMPI((self.n_local + extra, self.n_global + 1), comm=comm)
        self.fz = self.z.duplicate()

        set_options(self.prefix, {"snes_type": "newtonls", "snes_linesearch_type": "basic",
                                  "snes_max_it": settings.max_iterations, "snes_rtol": 0.0,
                                  "snes_stol": 0.0, "snes_max_funcs": 10 * settings.max_iterations + 10,
                                  "snes_divergence_tolerance": settings.divergence_factor,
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
        # A user's -<prefix>snes_max_it, _atol or _rtol (command line or PETSC_OPTIONS) wins over the
        # settings: set_options kept them, and every corrector sets its tolerances from these.
        self.max_iterations = int(PETSc.Options().getInt(self.prefix + "snes_max_it"))
        self.rtol = float(PETSc.Options().getReal(self.prefix + "snes_rtol"))
        user_atol = user_option(self.prefix + "snes_atol")
        self.user_atol = None if user_atol is None else float(user_atol)
        self.snes.setConvergenceHistory(length=self.max_iterations + 1, reset=True)

        self.controller = StepController(settings)
        self.state = ContinuationState(step_size=settings.step)
        self.point: PathPoint | None = None        # the last accepted point
        self.previous: PathPoint | None = None     # the one before (for the quadratic predictor)
        self.metric: Metric | None = None
        self.constraint = None                     # the constraint being solved
        self.f_ref = 1.0
        self.start_pivots = self.last_pivots = -1
        self.origin: dict | None = None            # the starting point as a history record
        self._fresh_factors = True      # K's factors are those of the current state's last iterate

    @staticmethod
    def factorisation(prefix: str) -> tuple[str, dict, str]:
        """The factorisation of K of the (first) follower made with `prefix`, for a command line's
        check of the user's options before any work (workflows.run.cli.apply_petsc_options): its
        KSP's prefix, the defaults BorderedTangent writes there, and the package it needs."""
        return prefix + "k_", BorderedTangent.OPTIONS, BorderedTangent.PACKAGE

    # --- z ↔ (w, λ) ------------------------------------------------------------------------
    def _bcast_load(self, z: PETSc.Vec) -> float:
        lam = z.getArray(readonly=True)[-1] if self.comm.rank == self.owner else None
        return lam if self.comm.size == 1 else self.comm.bcast(lam, root=self.owner)

    def _unpack(self, z: PETSc.Vec) -> float:
        self.sys.w.x.petsc_vec.getArray()[:] = z.getArray(readonly=True)[: self.n_local]
        self.sys.w.x.scatter_forward()
        lam = self._bcast_load(z)
        self.sys.load.value = lam
        return lam

    def _pack(self, w_vec: PETSc.Vec, lam: float, z: PETSc.Vec) -> None:
        arr = z.getArray()
        arr[: self.n_local] = w_vec.getArray(readonly=True)[: self.n_local]
        if self.comm.rank == self.owner:
            arr[-1] = lam

    def _split_into(self, z: PETSc.Vec, w_vec: PETSc.Vec) -> float:
        """Copy the w-part of an augmented vector into w_vec; return its λ-part."""
        w_vec.getArray()[: self.n_local] = z.getArray(readonly=True)[: self.n_local]
        return self._bcast_load(z)

    def _delta_w(self) -> PETSc.Vec:
        """w − w_centre of the constraint being solved (scratch vector)."""
        dw = self._work[1]
        self.sys.w.x.petsc_vec.copy(dw)
        dw.axpy(-1.0, self.constraint.centre.w if isinstance(self.constraint, ArcLength) else self.point.w)
        return dw

    # --- SNES callbacks ---------------------------------------------------------------------
    def _residual(self, snes, z, fz):
        lam = self._unpack(z)
        self._assemble_residual(self.b, self.sys.w.x.petsc_vec)
        # SNES evaluates the residual at every iterate before its Jacobian: r is kept for that
        self._r_at_residual = r = self.sys.r()
        arr = fz.getArray()
        arr[: self.n_local] = self.b.getArray(readonly=True)[: self.n_local]
        c = self.constraint.value(lam, r, self._delta_w() if self.cfg.psi else None)
        if self.comm.rank == self.owner:
            arr[-1] = self.f_ref * c

    def _jacobian(self, snes, z, J, P):
        lam = self._unpack(z)
        self.tangent.factorize()
        self.tangent.assemble_borders()
        self.constraint.set_gradient(self.tangent, lam, self._r_at_residual, self._delta_w() if self.cfg.psi else None)

    # --- the pieces of a step -----------------------------------------------------------------
    def correct(self, constraint, w_pred: PETSc.Vec, lam_pred: float, tolerance: float | None = None) -> Correction:
        """Solve R = 0, c = 0 by SNES from the predictor (to `tolerance`, default the settings');
        w and the load are left at the result."""
        self.constraint = constraint
        self._pack(w_pred, lam_pred, self.z)
        cfg = self.cfg
        try:
            atol = (cfg.tolerance if tolerance is None else tolerance) * self.f_ref
            if self.user_atol is not None and tolerance is None:
                atol = self.user_atol
            self.snes.setTolerances(atol=atol, rtol=self.rtol, max_it=self.max_iterations)
            self.snes.solve(None, self.z)
            reason = self.snes.getConvergedReason()
            its = self.snes.getIterationNumber()
            hist = [float(x) for x in self.snes.getConvergenceHistory()[0][: its + 1]]
            why = None
            if reason <= 0 or not all(math.isfinite(x) for x in hist):
                why = f"SNES {reason_name(reason)}"
        except SolverError as exc:        # the bordered solve: a singular bordered system
            its, hist, why = self.snes.getIterationNumber(), [], f"linear solve failed ({exc})"
        except PETSc.Error as exc:        # e.g. the factorisation, or SNES under -…snes_error_if_not_converged
            its, hist, why = self.snes.getIterationNumber(), [], f"PETSc error in the corrector ({petsc_message(exc)})"
        self.state.newton_its += its
        self._fresh_factors = its > 0
        self._unpack(self.z)
        return Correction(why is None, its, hist, why)

    def tangent_here(self, oriented_like: PathPoint, out_w: PETSc.Vec) -> tuple[float, float]:
        """The unit tangent at the current (converged) state into out_w; returns (dλ/ds, dr/ds).

        K's factors are those of Newton's last iteration; the borders are assembled here. The
        bordered system's last row is the previous tangent, so that the new one is oriented along
        it (and the system stays regular at limit points)."""
        T, m, prev = self.tangent, self.metric, oriented_like
        if self._fresh_factors is False:
            T.factorize()     # the corrector needed no iteration: K's factors belong to another state
        T.assemble_borders()
        psi_coefficient = m.psi**2 / m.w_ref**2 if m.psi else 0.0
        T.set_gradient(prev.t_r / m.r_ref**2, prev.t_lam / m.lam_ref**2,
                       m.restrict(prev.t_w, self._work[1]) if psi_coefficient else None, psi_coefficient)
        t_lam = T.solve_unloaded(1.0, out_w)
        t_r = T.r_w.dot(out_w)
        norm = m.norm(out_w, t_r, t_lam)
        out_w.scale(1.0 / norm)
        return t_lam / norm, t_r / norm

    def _predict(self, length: float, out_w: PETSc.Vec) -> tuple[float, float, int]:
        """The predictor a length α along the path: (λ, r) predicted and the predictor's order."""
        p, q = self.point, self.previous
        p.w.copy(out_w)
        out_w.axpy(length, p.t_w)
        lam, r = p.lam + length * p.t_lam, p.r + length * p.t_r
        if self.cfg.predictor == "cubic" and q is not None and p.s > q.s:
            ds = p.s - q.s
            tau = 1.0 + length / ds
            hermite_vector(q, p, ds, tau, out_w)
            lam = hermite(q.lam, p.lam, ds * q.t_lam, ds * p.t_lam, tau)
            r = hermite(q.r, p.r, ds * q.t_r, ds * p.t_r, tau)
            return lam, r, 3
        if self.cfg.predictor == "quadratic" and q is not None and p.s > q.s:
            c = 0.5 * length**2 / (p.s - q.s)
            out_w.axpy(c, p.t_w)
            out_w.axpy(-c, q.t_w)
            lam += c * (p.t_lam - q.t_lam)
            r += c * (p.t_r - q.t_r)
            return lam, r, 2
        return lam, r, 1

    # --- stepping ------------------------------------------------------------------------------
    def start(self) -> None:
        """Initialise at the current (w, λ), which must be an equilibrium (e.g. the unloaded state).

        If no response scale was given, it is taken from the initial tangent, so that the path
        starts at 45° in the scaled (r, λ) plane: r_ref = |dr/dλ| λ_ref.
        """
        T = self.tangent
        lam = float(self.sys.load.value)
        T.factorize()
        T.assemble_borders()
        self.f_ref = self.lam_ref * T.R_load.norm()
        if not self.f_ref > 0:
            raise ValueError("the load functional has a zero derivative: nothing drives the path")
        r = self.sys.r()
        # dw/dλ = −K⁻¹ R_λ at the start; the path starts with increasing load
        t_w = self.b.duplicate()
        T.ksp.solve(T.R_load, t_w)
        t_w.scale(-1.0)
        dr_dlam = T.r_w.dot(t_w)
        if self.r_ref is None:
            self.r_ref = abs(dr_dlam) * self.lam_ref
            if not self.r_ref > 0:
                raise ValueError("the response does not change with the load at the start; give response_scale")
        self.metric = Metric(self.lam_ref, self.r_ref, self.cfg.psi, 1.0, self.sys.metric_dofs, self.comm)
        self.metric.w_ref = max(math.sqrt(self.metric.w_dot(t_w, t_w)) * self.lam_ref, 1e-300)
        norm = self.metric.norm(t_w, dr_dlam, 1.0)
        t_w.scale(1.0 / norm)
        self.start_pivots = self.last_pivots = T.negative_pivots()
        self.point = PathPoint(self.sys.w.x.petsc_vec.copy(), lam, r, 0.0, t_w, 1.0 / norm, dr_dlam / norm, 0,
                               self.start_pivots)
        self.previous = None
        self.state.load, self.state.response, self.state.tangent_load = lam, r, self.point.t_lam
        self.origin = {"step": 0, "s": 0.0, "load": lam, "response": r, "dload_ds": self.point.t_lam,
                       "dresponse_ds": self.point.t_r, "negative_pivots": self.start_pivots, "extra_pivots": 0}

    def step(self) -> dict:
        """One accepted step (with rollbacks and smaller steps); returns its record."""
        cfg, st = self.cfg, self.state
        failures = []
        w_pred = self._work[0]
        while True:
            h = st.step_size
            candidate, located, assessment, why = None, [], None, None
            constraint = CONSTRAINTS[cfg.control](self.point, h, self.metric)
            length = constraint.length
            if not math.isfinite(length) or length <= 0.0:
                length = h        # the tangent points backwards in the controlled variable: past its extremum
            # near an extremum of the controlled variable the tangent predictor runs away; never
            # move farther than a few maximal steps along the path in one predictor
            length = min(length, 4.0 * cfg.step_max)
            lam_pred, r_pred, order = self._predict(length, w_pred)
            result = self.correct(constraint, w_pred, lam_pred)
            why = result.reason
            if why is None:
                lam, r = float(self.sys.load.value), self.sys.r()
                dw = w_pred.copy()
                dw.aypx(-1.0, self.sys.w.x.petsc_vec)     # corrector − predictor
                error = self.metric.norm(dw, r - r_pred, lam - lam_pred) / length
                dw.destroy()
                if error > cfg.jump_factor * max(1.0, h / length):
                    why = f"corrector jumped off the path (distance {error * length:.3g} vs step {length:.3g})"
                else:
                    ok, reason = self.sys.admissible()
                    why = None if ok else f"inadmissible state: {reason}"
            if why is None:
                candidate = self._candidate(lam, r)
                cos = self.metric.inner((candidate.t_w, candidate.t_r, candidate.t_lam),
                                        (self.point.t_w, self.point.t_r, self.point.t_lam))
                turn = math.degrees(math.acos(max(-1.0, min(1.0, cos))))
                assessment = self.controller.assess(h, error, turn, result.iterations, order)
                why = assessment.reject
                if why is None and not failures:
                    why = self._inertia_mismatch(candidate)
            if why is None and cfg.locate_extrema:
                located = extrema_mod.locate_between(self, self.point, candidate)
                self.restore_point(candidate)
                if len(failures) < 3 and any(e["method"] != "fold solve" for e in located):
                    # the Hermite interpolant of the step is too poor a model of the path there
                    why = "the extremum in the step could not be solved for from the step's interpolant"
            if why is None:
                break
            failures.append({"step_size": h, "reason": why, "residuals": result.residuals})
            st.rejected += 1
            if candidate is not None:
                candidate.destroy()
            self.restore_point()
            # the controller's step for a step it rejected; half the step for any other rejection
            next_h = assessment.next_step if assessment is not None and assessment.reject else \
                self.controller.after_failure(h)
            if h <= cfg.step_min * (1 + 1e-12) or next_h < cfg.step_min:
                raise ContinuationStopped(
                    f"{cfg.control} control could not continue beyond step {st.step}",
                    {"control": cfg.control, "load": st.load, "response": st.response,
                     "step_size": h, "step_min": cfg.step_min, "last_reason": why,
                     "residual_history": result.residuals, "attempts": len(failures),
                     "tangent_load": self.point.t_lam, "tangent_response": self.point.t_r,
                     "negative_pivots": self.last_pivots,
                     "extra_pivots": self.last_pivots - self.start_pivots, **self.sys.diagnostics()})
            st.step_size = next_h
        return self._accept(candidate, located, result, h, error, turn, assessment, failures)

    def _candidate(self, lam: float, r: float) -> PathPoint:
        """The converged state as a path point: its arc length and its unit tangent."""
        p = self.point
        w = self.sys.w.x.petsc_vec.copy()
        dw = w.copy()
        dw.axpy(-1.0, p.w)
        ds = self.metric.norm(dw, r - p.r, lam - p.lam)
        dw.destroy()
        t_w = self.b.duplicate()
        t_lam, t_r = self.tangent_here(p, t_w)
        return PathPoint(w, lam, r, p.s + ds, t_w, t_lam, t_r, p.step + 1, self.tangent.negative_pivots())

    def _inertia_mismatch(self, candidate: PathPoint) -> str | None:
        """An odd change of the negative pivots over a step must come with a sign change of
        dλ/ds (a limit point), an even one (also none) without: otherwise the step crossed a
        bifurcation or its corrector jumped to another branch. The first attempt of a step is
        then redone at half its length; a step already shortened that still shows it is
        accepted (a bifurcation on the path, recorded by the pivots)."""
        change = candidate.pivots - self.last_pivots
        limit_point = candidate.t_lam * self.point.t_lam < 0.0
        if (change % 2 == 1) == limit_point:
            return None
        return (f"negative pivots changed by {change:+d} {'with' if limit_point else 'without'} a limit point "
                f"of the load in the step")

    def _accept(self, new: PathPoint, located, result: Correction, h, error, turn, assessment, failures) -> dict:
        st = self.state
        if self.previous is not None:
            self.previous.destroy()
        self.previous, self.point = self.point, new
        st.step, st.s = new.step, new.s
        st.load, st.response, st.tangent_load = new.lam, new.r, new.t_lam
        st.step_size = assessment.next_step
        st.extrema.extend(located)
        self.last_pivots = pivots = new.pivots
        record = {"step": st.step, "s": st.s, "load": new.lam, "response": new.r, "newton_its": result.iterations,
                  "step_size": h, "negative_pivots": pivots, "extra_pivots": pivots - self.start_pivots,
                  "dload_ds": new.t_lam, "dresponse_ds": new.t_r, "rejected_attempts": len(failures),
                  "predictor_error": error, "turn_deg": turn, "residuals": result.residuals,
                  "rejections": [f["reason"] for f in failures]}
        st.history.append({k: v for k, v in record.items() if k not in ("residuals", "rejections")})
        if self.on_accept is not None:
            self.on_accept(record)
        return record

    def restore_point(self, point: PathPoint | None = None) -> None:
        """Put the system back in the last accepted state (w, λ), or in `point`'s (e.g.
        `previous`, to evaluate something there); the follower's own points and bookkeeping are
        untouched, and K is re-assembled by the next corrector."""
        point = point or self.point
        point.w.copy(self.sys.w.x.petsc_vec)
        self.sys.w.x.scatter_forward()
        self.sys.load.value = point.lam

    def turn_along(self, direction: PETSc.Vec, step: float) -> None:
        """Point the next step along `direction` (e.g. the critical mode at a bifurcation, with
        no load or response change): the last accepted point keeps its state, its tangent becomes
        the unit `direction` in the path's metric (which must weigh the displacement: ψ > 0), the
        point before it is forgotten (so the next predictor is the tangent's), and the next step
        is `step` long."""
        metric = self.metric
        if not metric.psi:
            raise ValueError("switching branches needs an arc length that weighs the displacement (psi > 0)")
        p = self.point
        t_w = direction.copy()
        t_w.scale(1.0 / metric.norm(t_w, 0.0, 0.0))
        if self.previous is not None:
            self.previous.destroy()
        self.previous = None
        self.point = PathPoint(p.w.copy(), p.lam, p.r, p.s, t_w, 0.0, 0.0, p.step, p.pivots)
        p.destroy()
        self.state.step_size = step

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

    def records(self) -> list[dict]:
        """The starting point and every accepted step: the path the Hermite interpolant runs through
        (an extremum inside the first step lies between the first two)."""
        return ([self.origin] if self.origin is not None else []) + self.state.history

    def negative_pivots(self) -> int:
        return self.tangent.negative_pivots()

    @property
    def factorisations(self) -> int:
        return self.tangent.factorisations

    # --- state ---------------------------------------------------------------------------------
    def snapshot(self) -> tuple[dict[str, np.ndarray], dict]:
        """(this rank's arrays, the scalars) from which `restore` continues exactly."""
        n = self.n_local
        arrays = {"w": self.point.w.getArray(readonly=True)[:n].copy(),
                  "tangent": self.point.t_w.getArray(readonly=True)[:n].copy()}
        scalars = {"state": self.state.scalars(), "history": self.state.history, "extrema": self.state.extrema,
                   "point": _point_scalars(self.point), "f_ref": self.f_ref, "r_ref": self.r_ref,
                   "w_ref": self.metric.w_ref, "start_pivots": self.start_pivots, "last_pivots": self.last_pivots,
                   "origin": self.origin, "previous": None}
        if self.previous is not None:
            arrays.update(previous_w=self.previous.w.getArray(readonly=True)[:n].copy(),
                          previous_tangent=self.previous.t_w.getArray(readonly=True)[:n].copy())
            scalars["previous"] = _point_scalars(self.previous)
        return arrays, scalars

    def restore(self, arrays: dict[str, np.ndarray], scalars: dict) -> None:
        """Continue from a `snapshot()` (of a follower of the same system and settings)."""
        self.state = ContinuationState(**scalars["state"], history=list(scalars["history"]),
                                       extrema=list(scalars["extrema"]))
        self.f_ref, self.r_ref = scalars["f_ref"], scalars["r_ref"]
        self.metric = Metric(self.lam_ref, self.r_ref, self.cfg.psi, scalars["w_ref"], self.sys.metric_dofs, self.comm)
        self.start_pivots, self.last_pivots = scalars["start_pivots"], scalars["last_pivots"]
        self.origin = scalars.get("origin")       # absent from snapshots written before it was kept

        def point(prefix: str, key: str) -> PathPoint:
            w, t = self.b.duplicate(), self.b.duplicate()
            w.getArray()[: self.n_local] = arrays[prefix + "w"]
            t.getArray()[: self.n_local] = arrays[prefix + "tangent"]
            return PathPoint(w, t_w=t, **scalars[key])

        self.point = point("", "point")
        self.previous = point("previous_", "previous") if scalars["previous"] is not None else None
        self.restore_point()

    def destroy(self) -> None:
        for p in (self.point, self.previous):
            if p is not None:
                p.destroy()
        self.tangent.destroy()
        for obj in (self.snes, self.J, self.z, self.fz, self.b, *self._work):
            obj.destroy()


def _point_scalars(p: PathPoint) -> dict:
    return {"lam": p.lam, "r": p.r, "s": p.s, "t_lam": p.t_lam, "t_r": p.t_r, "step": p.step, "pivots": p.pivots}


class _BorderedShell:
    """Context of the bordered Jacobian: `mult` (MatShell) y = [[K, R_λ], [c_w, c_λ]] x, for line
    searches and monitors, and `apply` (PCShell) its exact inverse by bordering on K's factors.
    The w-part work vectors are allocated once."""

    def __init__(self, pf: PathFollower):
        self.pf = pf
        self.xw, self.yw = pf.b.duplicate(), pf.b.duplicate()

    def mult(self, mat, x, y):
        pf, T = self.pf, self.pf.tangent
        x_lam = pf._split_into(x, self.xw)
        T.K.mult(self.xw, self.yw)
        self.yw.axpy(x_lam, T.R_load)
        pf._pack(self.yw, pf.f_ref * (T.c_w.dot(self.xw) + T.c_lam * x_lam), y)

    def apply(self, pc, x, y):
        pf = self.pf
        x_lam = pf._split_into(x, self.xw)
        y_lam = pf.tangent.solve(self.xw, x_lam / pf.f_ref, self.yw)
        pf._pack(self.yw, y_lam, y)
