"""Leaving a path at a bifurcation: the critical mode (the switch onto the bifurcated branch is
PathFollower.turn_along), and a state solved for at a fixed response (a pump's volume) from a
given guess.

A symmetric state can lose stability to a mode that breaks its symmetry while the load still
rises: the tangent K gains a negative pivot without a limit point (the follower records it). The
critical mode is the eigenvector of K φ = ω² M φ whose eigenvalue is nearest zero (M a mass:
pressure dofs have none, so a mixed saddle's constraint modes go to infinity). The bifurcated
branch leaves the bifurcation tangent to φ (for a symmetric pitchfork, at constant load to first
order), so the follower is pointed along φ (PathFollower.turn_along): its next arc-length step
is centred at the current state, the predictor is the state plus h φ, and the corrector lands on
the sphere of radius h where it meets the bifurcated branch rather than the symmetric path (which
leaves along the old tangent, orthogonal to φ).
"""

from __future__ import annotations

from petsc4py import PETSc

from solvers.continuation.controls import ResponseTarget
from solvers.continuation.path import Metric
from solvers.modes import eigenpairs_nearest_zero


def critical_pairs(K_form, M_form, bcs, nev: int = 2, prefix: str = "crit_") -> list[tuple[float, PETSc.Vec]]:
    """The `nev` eigenpairs (ω², φ) of K φ = ω² M φ nearest zero at the current state, ascending
    in |ω²| (K an indefinite mixed saddle: LDLᵀ)."""
    pairs = eigenpairs_nearest_zero(K_form, M_form, bcs, nev, prefix, factor="cholesky", require=True)
    return sorted(pairs, key=lambda p: abs(p[0]))


class FixedResponse(ResponseTarget):
    """Volume control's constraint at a given target, r(w) = target (a pump holding the volume),
    for PathFollower.correct: not a step from a path point."""

    def __init__(self, target: float, metric: Metric):
        self.metric, self.target, self.length = metric, float(target), 0.0
