"""Generalized-α for a solid wetted by a fluid cavity whose pressure is one more unknown.

The cavity pressure p and the solid's state w are tied by one linear drive

    a·p + b·V(w) = d(t)        pressure ramp: a = 1, b = 0, d = p(t)
                               pump flow (volume rate): a = 0, b = 1, d = V0 + Q t

so the same stepper runs a snap under a pressure ramp and under a prescribed volume rate. The
balance is imposed at the α-levels (solvers.generalized_alpha, Chung–Hulbert),

    M a_{n+1−α_m} + R_int(u_{n+1−α_f}, q_{n+1}) − p_{n+1−α_f} δV(u_{n+1−α_f}) = 0,

with the algebraic fields (a mixed pressure q: the scene says which) and the drive at t_{n+1}:
imposing a constraint at the α-level makes its multiplier oscillate. Newton solves the bordered
system by two solves with the tangent K (MUMPS LU), K x1 = −R, K x2 = ∂R/∂p:
δp = −(c + b gᵀx1)/(a + b gᵀx2), δw = x1 + δp x2 (a pressure drive fixes p at t_{n+1}, δp = 0:
no second solve). Full Newton factorises K at every iteration. `reuse_tangent=True` keeps the
factorised K across iterations and steps (modified Newton; the stopping test is the same, on the
true residual and the drive; x2 is solved at a step's first iteration and with each new K, not at
every iteration: the pump's iterations are the same in number) and factorises it afresh at the
current iterate when it contracts the residual by less than REFRESH_CONTRACTION per iteration,
at a step's REFRESH_ITERATIONS-th iteration, when Δt changes (c_au = 1/(βΔt²) enters K), and
before a step that failed with a kept tangent is tried once more.

The residual (solvers.snes.ResidualAssembler) skips the lifting term −K_{:,D}(g − w_D) while the
iterates satisfy the Dirichlet conditions, as they do from a start that does (a correction
vanishes on those rows): the same residual to the last bit, for about a quarter less work per
Newton iteration.

Energy bookkeeping: kinetic, stored, and the work ∫ p dV done by the cavity on the solid
(trapezoidal in time); their balance is the integrator's drift.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np
import ufl
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from petsc4py import PETSc

from forms.functionals import ScalarFunctional
from solvers.generalized_alpha import EnergyBookkeeping, NewmarkState, Scheme, StepReport
from solvers.snes import (ResidualAssembler, SolverError, assemble_load_vector, assemble_tangent, set_options,
                          unique_prefix)


# the kept tangent is factorised afresh when an iteration reduces the residual by less than this
# factor, or at the REFRESH_ITERATIONS-th iteration of a step (modified Newton contracts linearly)
REFRESH_CONTRACTION = 0.25
REFRESH_ITERATIONS = 8
# the factorisation of K (the inertial tangent), made once per iteration or kept (reuse_tangent)
OPTIONS = {"ksp_type": "preonly", "pc_type": "lu", "pc_factor_mat_solver_type": "mumps"}


def factorisation(prefix: str) -> tuple[str, dict, None]:
    """The factorisation of K of the (first) CavityTimeStepper made with `prefix`, for a command
    line's check of the user's options before any work (workflows.run.cli.apply_petsc_options):
    its KSP's prefix, the defaults written there, and no package it needs."""
    return prefix, OPTIONS, None


class CavityTimeStepper(NewmarkState, EnergyBookkeeping):
    """w: the solid's unknown; `residual_at(w_alpha, w_end, p)`: the static residual 1-form
    (internal forces minus the cavity load p·δV) with the displacement at the α-level and the
    algebraic fields at t_{n+1}; `inertia(a, dw)`; `volume(w)`: the cavity volume 0-form;
    `drive = (a, b, d)` with d(t) a callable; `reuse_tangent`: modified Newton (module docstring)."""

    def __init__(self, w: fem.Function, residual_at: Callable, inertia: Callable, volume: Callable, bcs,
                 scheme: Scheme, dt: float, drive: tuple[float, float, Callable[[float], float]],
                 stored_energy=None, force_scale: float = 1.0, prefix: str = "cavity_dyn_",
                 rtol: float = 1e-9, max_iterations: int = 25, reuse_tangent: bool = False):
        self._init_state(w, scheme, dt, "cavity time stepper")
        self.bcs = list(bcs)
        self.drive_a, self.drive_b, self.drive_d = float(drive[0]), float(drive[1]), drive[2]
        if self.drive_a == 0.0 and self.drive_b == 0.0:
            raise ValueError("drive: a and b cannot both be zero")
        V = w.function_space
        self.p_alpha = fem.Constant(V.mesh, PETSc.ScalarType(0.0))
        a_alpha, w_alpha = self._alpha_levels()
        dw, du = ufl.TestFunction(V), ufl.TrialFunction(V)
        R = inertia(a_alpha, dw) + residual_at(w_alpha, w, self.p_alpha)
        self.R_form = fem.form(R)
        self.K_form = fem.form(ufl.derivative(R, w, du))
        # ∂R/∂p_{n+1} = (1 − α_f) ∂R/∂p_α = −(1 − α_f) δV(u_α) = −d/dw V(w_α)
        self.dR_dp_form = fem.form(-ufl.derivative(volume(w_alpha), w, dw))
        self.V_form = ScalarFunctional(volume(w), self.comm)
        self.g_form = fem.form(ufl.derivative(volume(w), w, dw))
        self.kinetic = ScalarFunctional(0.5 * inertia(self.v, self.v), self.comm)
        self.strain = ScalarFunctional(stored_energy(w), self.comm) if stored_energy else None
        self.K = fem_petsc.create_matrix(self.K_form)
        self.b = fem_petsc.create_vector(self.R_form)
        self.dRp = fem_petsc.create_vector(self.dR_dp_form)
        self.g = fem_petsc.create_vector(self.g_form)
        self.x1, self.x2 = self.b.duplicate(), self.b.duplicate()
        self._assemble_residual = ResidualAssembler(self.R_form, self.K_form, self.bcs, self.comm)
        prefix = unique_prefix(prefix)
        set_options(prefix, OPTIONS)
        self.ksp = PETSc.KSP().create(self.comm)
        self.ksp.setOptionsPrefix(prefix)
        self.ksp.setOperators(self.K)
        self.ksp.setFromOptions()
        self.force_scale, self.rtol, self.max_iterations = float(force_scale), rtol, max_iterations
        self.p, self.p_n = 0.0, 0.0
        self.volume = self.V_form()
        self.reuse_tangent = reuse_tangent
        self._tangent_valid = False   # a factorised K is held (reuse_tangent) for the current Δt
        self.tangent_assemblies = 0

    def set_initial_state(self, w0: np.ndarray | None = None, p0: float = 0.0) -> None:
        """Start at rest in equilibrium at (w0, p0) (a = 0: a mixed mass is singular)."""
        for f in (self.w_n, self.w):
            f.x.array[:] = 0.0 if w0 is None else w0
            f.x.scatter_forward()
        for f in (self.v_n, self.a_n, self.v, self.a):
            f.x.array[:] = 0.0
        self.p = self.p_n = float(p0)
        self.volume = self.V_form()

    def set_dt(self, dt: float) -> None:
        super().set_dt(dt)
        self._tangent_valid = False

    def step(self) -> StepReport:
        """Advance one step; returns its StepReport; raises SolverError (with the
        step, time and residual history) if Newton does not converge."""
        try:
            return self._solve_step()
        except SolverError:
            if not self.reuse_tangent:
                raise
            self._tangent_valid = False   # once more, the tangent factorised at the first iterate
            return self._solve_step()

    def _factorise(self) -> None:
        assemble_tangent(self.K, self.K_form, self.bcs)
        self.tangent_assemblies += 1
        self._tangent_valid = self.reuse_tangent

    def _solve_step(self) -> StepReport:
        af = self.scheme.alpha_f
        t_new = self.t + self.dt
        d_new = float(self.drive_d(t_new))
        self.w.x.array[:] = self.w_n.x.array   # predictor: the last state
        self.w.x.scatter_forward()
        a_c, b_c = self.drive_a, self.drive_b
        # the drive's volume term b·V; a pressure drive (b = 0) needs V only at the converged state
        # (the work done), so it is not assembled at every iterate
        involves_volume = b_c != 0.0
        p = self.p_n if a_c == 0.0 else (d_new - (b_c * self.V_form() if involves_volume else 0.0)) / a_c
        history = []
        f_ref = self.force_scale
        for it in range(self.max_iterations + 1):
            self.p_alpha.value = (1 - af) * p + af * self.p_n
            self._assemble_residual(self.b, self.w.x.petsc_vec)
            volume = self.V_form() if involves_volume else None
            c = a_c * p + (b_c * volume if involves_volume else 0.0) - d_new
            r_norm = self.b.norm()
            history.append(float(r_norm))
            c_scale = abs(a_c) * max(abs(p), 1.0) + abs(b_c) * max(abs(d_new), 1.0)
            if not math.isfinite(r_norm):
                break
            if r_norm <= self.rtol * f_ref and abs(c) <= 1e-10 * c_scale:
                return self._accept(p, self.V_form() if volume is None else volume, it, history)
            if it == self.max_iterations:
                break
            fresh_x2 = it == 0 or not self.reuse_tangent
            if (not self._tangent_valid or it + 1 == REFRESH_ITERATIONS
                    or (it > 0 and r_norm > REFRESH_CONTRACTION * history[-2])):
                self._factorise()
                fresh_x2 = True
            self.b.scale(-1.0)
            self.ksp.solve(self.b, self.x1)
            if involves_volume:   # the volume's gradient enters only a drive that involves the volume
                if fresh_x2:
                    assemble_load_vector(self.dR_dp_form, self.bcs, self.dRp)
                    self.ksp.solve(self.dRp, self.x2)
                    self.x2.scale(-1.0)   # K x2 = −∂R/∂p, so that δw = x1 + δp x2
                assemble_load_vector(self.g_form, self.bcs, self.g)
                dp = -(c + b_c * self.g.dot(self.x1)) / (a_c + b_c * self.g.dot(self.x2))
            else:
                dp = -c / a_c
            self.w.x.petsc_vec.axpy(1.0, self.x1)
            if dp != 0.0:
                if b_c == 0.0:
                    assemble_load_vector(self.dR_dp_form, self.bcs, self.dRp)
                    self.ksp.solve(self.dRp, self.x2)
                    self.x2.scale(-1.0)
                self.w.x.petsc_vec.axpy(dp, self.x2)
            self.w.x.scatter_forward()
            p += dp
        self._tangent_valid = False
        raise SolverError("cavity time step failed", len(history) - 1, "newton_not_converged", history,
                          {"step": self.step_count + 1, "t": t_new, "p": p, "dt": self.dt})

    def _accept(self, p: float, volume: float, its: int, history: list[float]) -> StepReport:
        self.external_work += 0.5 * (p + self.p_n) * (volume - self.volume)
        self.volume = volume
        self.p_n = self.p = p
        self._advance()
        return StepReport(self.dt, self.t, its, history)

    def snapshot(self) -> tuple[dict[str, np.ndarray], dict]:
        """NewmarkState's snapshot plus the cavity pressure and volume."""
        arrays, scalars = super().snapshot()
        return arrays, {**scalars, "p": self.p, "p_n": self.p_n, "volume": self.volume}

    def restore(self, arrays: dict[str, np.ndarray], scalars: dict) -> None:
        super().restore(arrays, scalars)
        self.p, self.p_n, self.volume = scalars["p"], scalars["p_n"], scalars["volume"]
        self._tangent_valid = False

    def destroy(self) -> None:
        for obj in (self.ksp, self.K, self.b, self.dRp, self.g, self.x1, self.x2):
            obj.destroy()
