"""Points of a traced path, the scaled metric they are measured in, and Hermite interpolation.

A path point holds the state (w, λ, r), its arc length s and the unit tangent (dw/ds, dλ/ds,
dr/ds) there. Distances are measured in the scaled metric

    |Δz|² = (Δr/r_ref)² + (Δλ/λ_ref)² + ψ² |Δw|²/w_ref²,

so that the load and the response weigh alike (and, with ψ > 0, the displacement too).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from petsc4py import PETSc


@dataclass
class Metric:
    """The scaled metric; |Δw| is taken over the owned dofs `dofs` only (e.g. the displacement
    dofs of a mixed space: a mixed pressure in Pa would swamp millimetres), all dofs if None."""

    lam_ref: float
    r_ref: float
    psi: float = 0.0
    w_ref: float = 1.0
    dofs: np.ndarray | None = None
    comm: object = None

    def w_dot(self, a: PETSc.Vec, b: PETSc.Vec) -> float:
        if self.dofs is None:
            return a.dot(b)
        xa, xb = a.getArray(readonly=True), b.getArray(readonly=True)
        return self.comm.allreduce(float(np.dot(xa[self.dofs], xb[self.dofs])))

    def restrict(self, v: PETSc.Vec, out: PETSc.Vec) -> PETSc.Vec:
        """out = v on the metric's dofs, 0 elsewhere (the metric's gradient lives there)."""
        v.copy(out)
        if self.dofs is not None:
            arr = out.getArray()
            keep = arr[self.dofs].copy()
            arr[:] = 0.0
            arr[self.dofs] = keep
        return out

    def inner(self, a: tuple, b: tuple) -> float:
        """⟨a, b⟩ of two (w Vec or None, r, λ) triples."""
        (wa, ra, la), (wb, rb, lb) = a, b
        out = ra * rb / self.r_ref**2 + la * lb / self.lam_ref**2
        if self.psi and wa is not None and wb is not None:
            out += self.psi**2 * self.w_dot(wa, wb) / self.w_ref**2
        return out

    def norm(self, w: PETSc.Vec | None, r: float, lam: float) -> float:
        return math.sqrt(max(self.inner((w, r, lam), (w, r, lam)), 0.0))


@dataclass
class PathPoint:
    """An accepted (or located) point of the path and its unit tangent."""

    w: PETSc.Vec
    lam: float
    r: float
    s: float
    t_w: PETSc.Vec
    t_lam: float
    t_r: float
    step: int = 0
    pivots: int = -1          # negative pivots of K there (of Newton's last factorisation)

    def slope(self, key: str) -> float:
        return self.t_lam if key == "lam" else self.t_r

    def value(self, key: str) -> float:
        return self.lam if key == "lam" else self.r

    def copy(self) -> PathPoint:
        """A copy with vectors of its own."""
        return replace(self, w=self.w.copy(), t_w=self.t_w.copy())

    def destroy(self) -> None:
        self.w.destroy()
        self.t_w.destroy()


@dataclass
class Correction:
    """The outcome of one corrector solve."""

    converged: bool
    iterations: int
    residuals: list
    reason: str | None = None


def hermite(f0: float, f1: float, d0: float, d1: float, t: float) -> float:
    """Cubic Hermite interpolant on [0, 1] of values f0, f1 and (interval-scaled) slopes d0, d1."""
    h00, h10, h01, h11 = 2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t, -2 * t**3 + 3 * t**2, t**3 - t**2
    return h00 * f0 + h10 * d0 + h01 * f1 + h11 * d1


def hermite_slope(f0: float, f1: float, d0: float, d1: float, t: float) -> float:
    """d/dt of `hermite` (per unit t; divide by the interval length for d/ds)."""
    return (6 * t**2 - 6 * t) * (f0 - f1) + (3 * t**2 - 4 * t + 1) * d0 + (3 * t**2 - 2 * t) * d1


def hermite_vector(a: PathPoint, b: PathPoint, length: float, t: float, out: PETSc.Vec) -> None:
    """out = the Hermite interpolant of w between a and b (chord `length`) at t ∈ [0, 1]."""
    h00, h10, h01, h11 = 2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t, -2 * t**3 + 3 * t**2, t**3 - t**2
    out.zeroEntries()
    out.maxpy([h00, h10 * length, h01, h11 * length], [a.w, a.t_w, b.w, b.t_w])


def hermite_extremum(f0: float, f1: float, d0: float, d1: float) -> float | None:
    """τ ∈ [0, 1] where the Hermite cubic's derivative d0 + c1 τ + c2 τ² vanishes (slopes of
    opposite sign at the ends), or None."""
    c2 = 3 * (d0 + d1) - 6 * (f1 - f0)
    c1 = 6 * (f1 - f0) - 4 * d0 - 2 * d1
    if abs(c2) > 1e-14 * (abs(c1) + abs(d0)):
        roots = np.roots([c2, c1, d0])
    elif c1 != 0.0:
        roots = np.array([-d0 / c1])
    else:
        return None
    roots = [float(t.real) for t in np.atleast_1d(roots) if abs(t.imag) < 1e-12 and -1e-9 <= t.real <= 1 + 1e-9]
    return min(max(roots[0], 0.0), 1.0) if roots else None
