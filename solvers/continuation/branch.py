"""Leaving a path at a bifurcation: the critical mode, the switch onto the bifurcated branch,
and a state solved for at a fixed response (a pump's volume) from a given guess.

A symmetric state can lose stability to a mode that breaks its symmetry while the load still
rises: the tangent K gains a negative pivot without a limit point (the follower records it). The
critical mode is the eigenvector of K φ = ω² M φ whose eigenvalue is nearest zero (M a mass:
pressure dofs have none, so a mixed saddle's constraint modes go to infinity). The bifurcated
branch leaves the bifurcation tangent to φ (for a symmetric pitchfork, at constant load to first
order), so the follower is pointed along φ: its next arc-length step is centred at the current
state, the predictor is the state plus h φ, and the corrector lands on the sphere of radius h
where it meets the bifurcated branch rather than the symmetric path (which leaves along the old
tangent, orthogonal to φ).
"""

from __future__ import annotations

from petsc4py import PETSc

from solvers.continuation.controls import ResponseTarget
from solvers.continuation.path import Metric, PathPoint
from solvers.modes import eigenpairs_nearest_zero


def critical_pairs(K_form, M_form, bcs, nev: int = 2, prefix: str = "crit_") -> list[tuple[float, PETSc.Vec]]:
    """The `nev` eigenpairs (ω², φ) of K φ = ω² M φ nearest zero at the current state, ascending
    in |ω²| (K an indefinite mixed saddle: LDLᵀ)."""
    pairs = eigenpairs_nearest_zero(K_form, M_form, bcs, nev, prefix, factor="cholesky", require=True)
    return sorted(pairs, key=lambda p: abs(p[0]))


def switch_branch(follower, direction: PETSc.Vec, step: float) -> None:
    """Point the follower's next step along `direction` (e.g. the critical mode at a bifurcation,
    with no load or response change): the current point keeps its state, its tangent becomes the
    unit `direction` in the path's metric (which must weigh the displacement: ψ > 0), and the
    next step is `step` long with the tangent predictor."""
    metric = follower.metric
    if not metric.psi:
        raise ValueError("switching branches needs an arc length that weighs the displacement (psi > 0)")
    p = follower.point
    t_w = direction.copy()
    t_w.scale(1.0 / metric.norm(t_w, 0.0, 0.0))
    if follower.previous is not None:
        follower.previous.destroy()
    follower.previous = None
    follower.point = PathPoint(p.w.copy(), p.lam, p.r, p.s, t_w, 0.0, 0.0, p.step, p.pivots)
    p.destroy()
    follower.state.step_size = step


class FixedResponse(ResponseTarget):
    """Volume control's constraint at a given target, r(w) = target (a pump holding the volume),
    for PathFollower.correct: not a step from a path point."""

    def __init__(self, target: float, metric: Metric):
        self.metric, self.target, self.length = metric, float(target), 0.0
