"""Step control from the path itself: how far the corrector landed from the predictor, how much
the tangent turned, and (as a safeguard) how hard Newton worked.

For a predictor of order q the corrector's distance from it grows like d ≈ C h^(q+1), so the
relative predictor error e = d/h ≈ C h^q, and the turn of the unit tangent over a step is
θ ≈ κ h for a path of curvature κ. The next step aims at e = path_tolerance and θ = turn_deg:

    h_next = h · min(grow, 0.9 (tol/e)^(1/q), turn_deg/θ, √(target_its/its) if its > target_its)

clipped to [step_min, step_max]. A step far beyond the targets (e > reject_factor · tol, or
θ > max_turn_deg) is rejected and redone with the step its own error asks for.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from solvers.continuation.settings import ContinuationSettings

GROW_MAX = 3.0       # the step may grow at most this much from one step to the next
SHRINK_MIN = 0.2     # and shrink at most this much on a rejection
SAFETY = 0.9


@dataclass
class StepAssessment:
    """What the controller made of a converged step: the next step, or why it is rejected."""

    next_step: float
    reject: str | None = None


class StepController:
    def __init__(self, settings: ContinuationSettings):
        self.cfg = settings

    def _clip(self, h: float) -> float:
        return min(self.cfg.step_max, max(self.cfg.step_min, h))

    def assess(self, h: float, error: float, turn_deg: float, iterations: int, order: int) -> StepAssessment:
        """A converged step of size h: its relative predictor error, turn and Newton count.

        Under pressure or volume control the step is a load (or response) increment, not a
        length along the path, and near the extremum it cannot pass the predictor necessarily
        degrades: there the Newton count alone sets the step, as in plain load stepping."""
        cfg = self.cfg
        along_path = cfg.control == "arclength"
        factors = [GROW_MAX]
        if along_path and error > 0.0:
            factors.append(SAFETY * (cfg.path_tolerance / error) ** (1.0 / order))
        if along_path and turn_deg > 0.0:
            factors.append(cfg.turn_deg / turn_deg)
        if iterations > cfg.target_iterations:
            factors.append(math.sqrt(cfg.target_iterations / iterations))
        factor = max(SHRINK_MIN, min(factors))
        reject = None
        if along_path and error > cfg.reject_factor * cfg.path_tolerance:
            reject = f"predictor error {error:.3g} of the step (limit {cfg.reject_factor * cfg.path_tolerance:.3g})"
        elif along_path and turn_deg > cfg.max_turn_deg:
            reject = f"tangent turned by {turn_deg:.1f}° in one step (limit {cfg.max_turn_deg:g}°)"
        if reject is not None:
            factor = min(factor, 0.5)
        return StepAssessment(self._clip(h * factor), reject)

    def after_failure(self, h: float) -> float:
        """The step after a corrector that did not converge (or left the path): half of it."""
        return h / 2.0
