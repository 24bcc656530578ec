"""What the dome peers share with our path: the scene, its residual and tangent, the unloaded
tangent that scales a fixed step like ours, and the per-step record and stop rule.

The residual is ∂(Π_int − p V)/∂w of our DomeScene (mesh, mixed unknown, stored energy, cavity
volume, supports): a peer solves exactly our equations. Its fixed step h is given in the scaled
units of our path with ψ = 1: at the start a step h moves the load by h λ_ref/√3 and the
displacement by h/√3 of its reference, as ours does.
"""

from __future__ import annotations

import math
import time

import numpy as np
import ufl
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from mpi4py import MPI
from petsc4py import PETSc

from scenes.dome import DomeParams, DomeScene
from solvers.snes import assemble_load_vector, assemble_tangent

KPA, ML = 1e-3, 1e-3


class DomePeerProblem:
    """A dome as a peer sees it: forms, the displacement mask, the unloaded tangent's norms."""

    def __init__(self, params: DomeParams, comm: MPI.Comm):
        self.params, self.comm = params, comm
        self.scene = sc = DomeScene(params, comm)
        s, self.load = sc.solid, sc.pressure
        self.residual = ufl.derivative(s.stored_energy - self.load * sc.volume_form, s.w, s.dw)
        self.R = fem.form(self.residual)
        self.K = fem.form(ufl.derivative(self.residual, s.w))
        self.volume_gradient = fem.form(ufl.derivative(sc.volume_form, s.w, s.dw))
        self.lam_ref = sc.load_scale
        self.displacement_dofs = s.displacement_dofs()
        # the unloaded tangent: dw/dp = K⁻¹ ∂V/∂w (bc rows zero)
        K = fem_petsc.create_matrix(self.K)
        assemble_tangent(K, self.K, sc.bcs)
        dV = assemble_load_vector(self.volume_gradient, sc.bcs)
        ksp = PETSc.KSP().create(comm)
        ksp.setOperators(K)
        ksp.setType("preonly")
        ksp.getPC().setType("lu")
        ksp.getPC().setFactorSolverType("mumps")
        dw = dV.duplicate()
        ksp.solve(dV, dw)
        self.norm_dw_dp = math.sqrt(self.u_dot(dw, dw))            # |du/dp|₀, displacement dofs only
        self.norm_dV = dV.norm()
        for obj in (K, dV, dw, ksp):
            obj.destroy()

    def u_dot(self, a: PETSc.Vec, b: PETSc.Vec) -> float:
        """Inner product over the displacement dofs only (the mixed pressure is in Pa)."""
        xa, xb = a.getArray(readonly=True), b.getArray(readonly=True)
        d = self.displacement_dofs
        return self.comm.allreduce(float(np.dot(xa[d], xb[d])), op=MPI.SUM)

    def row(self, step: int, its: int) -> dict:
        sc = self.scene
        uz, _ = sc.pole_displacement()
        return {"step": step, "dV_ml": (sc.cavity_volume() - sc.V0) * ML, "p_kPa": float(self.load.value) * KPA,
                "pole_depth": sc.pole_depth(uz), "newton_its": its}

    def origin(self) -> dict:
        return {"step": 0, "dV_ml": 0.0, "p_kPa": 0.0, "pole_depth": self.scene.pole_depth(0.0), "newton_its": 0}

    def deep_enough(self, row: dict) -> bool:
        return row["pole_depth"] >= self.params.stop_depth


def timed(fn):
    """(fn's result, its wall time)."""
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0
