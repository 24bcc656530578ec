"""The controls of a path: one scalar constraint c(w, λ) = 0 per step, beside R(w, λ) = 0.

    pressure   c = (λ − λ_target)/λ_ref                         fails at a load maximum
    volume     c = (r − r_target)/r_ref                         fails at a response maximum
    arclength  c = (|z − z_centre|² − h²)/(2h), the scaled metric   traces through both

Each constraint also says how far along the path its predictor should go (`length`) and writes
its gradient (c_w, c_λ) into the bordered tangent. A new control is one class here and one entry
in `CONSTRAINTS`.
"""

from __future__ import annotations

import math

from petsc4py import PETSc

from solvers.continuation.bordered import BorderedTangent
from solvers.continuation.path import Metric, PathPoint


class LoadTarget:
    """λ = λ_n + h λ_ref (load stepping)."""

    def __init__(self, point: PathPoint, h: float, metric: Metric):
        self.metric = metric
        self.target = point.lam + h * metric.lam_ref
        self.length = h * metric.lam_ref / point.t_lam if point.t_lam > 0 else math.inf

    def value(self, lam: float, r: float, dw: PETSc.Vec) -> float:
        return (lam - self.target) / self.metric.lam_ref

    def set_gradient(self, tangent: BorderedTangent, lam: float, r: float, dw: PETSc.Vec) -> None:
        tangent.set_gradient(0.0, 1.0 / self.metric.lam_ref)


class ResponseTarget:
    """r = r_n + h r_ref (e.g. volume control by a pump)."""

    def __init__(self, point: PathPoint, h: float, metric: Metric):
        self.metric = metric
        self.target = point.r + h * metric.r_ref
        self.length = h * metric.r_ref / point.t_r if point.t_r > 0 else math.inf

    def value(self, lam: float, r: float, dw: PETSc.Vec) -> float:
        return (r - self.target) / self.metric.r_ref

    def set_gradient(self, tangent: BorderedTangent, lam: float, r: float, dw: PETSc.Vec) -> None:
        tangent.set_gradient(1.0 / self.metric.r_ref, 0.0)


class ArcLength:
    """|z − z_centre| = h in the scaled metric: the sphere of radius h about the centre."""

    def __init__(self, point: PathPoint, h: float, metric: Metric):
        self.metric, self.centre, self.h = metric, point, h
        self.length = h

    def value(self, lam: float, r: float, dw: PETSc.Vec) -> float:
        q = self.metric.inner((dw, r - self.centre.r, lam - self.centre.lam),
                              (dw, r - self.centre.r, lam - self.centre.lam))
        return (q - self.h**2) / (2.0 * self.h)

    def set_gradient(self, tangent: BorderedTangent, lam: float, r: float, dw: PETSc.Vec) -> None:
        m, h = self.metric, self.h
        extra = m.psi**2 / (m.w_ref**2 * h) if m.psi else 0.0
        tangent.set_gradient((r - self.centre.r) / (m.r_ref**2 * h), (lam - self.centre.lam) / (m.lam_ref**2 * h),
                             m.restrict(dw, dw) if extra else None, extra)


CONSTRAINTS = {"pressure": LoadTarget, "volume": ResponseTarget, "arclength": ArcLength}
