"""Path following around PETSc SNES: pressure control, volume control and arc length.

    system = LoadedSystem(w, bcs, internal_energy, load_functional, load)   # Π = Π_int − λ L
    follower = PathFollower(system, ContinuationSettings(), load_scale=λ_ref, prefix="snap_")
    follower.start()
    ended, failure = follower.run(stop)        # stop(record) → a reason or None
    follower.state.history, follower.state.extrema

The pieces, each its own module: `settings` (how to walk), `system` (the scene's potential and
response), `controls` (the constraint of a step), `bordered` (the bordered solve on one LDLᵀ
factorisation, with the inertia), `step_control` (the next step from the path itself), `path`
(points, metric, Hermite interpolation), `extrema` (the critical points), `follower` (the loop).
"""

from solvers.continuation.extrema import locate_extrema
from solvers.continuation.follower import ContinuationState, ContinuationStopped, PathFollower
from solvers.continuation.settings import CONTROLS, PREDICTORS, ContinuationSettings
from solvers.continuation.system import LoadedSystem

__all__ = ["CONTROLS", "PREDICTORS", "ContinuationSettings", "ContinuationState", "ContinuationStopped",
           "LoadedSystem", "PathFollower", "locate_extrema"]
