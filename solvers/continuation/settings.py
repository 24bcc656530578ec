"""How the path follower walks: step sizes, the step controller's targets, Newton's budget.

Step sizes are in the scaled units of the control's variable: Δλ/λ_ref (pressure), Δr/r_ref
(volume) or the scaled arc length Δs (arclength), with Δs² = (Δr/r_ref)² + (Δλ/λ_ref)² + ψ²|Δw|²/w_ref².
The defaults of the step controller (`step_max`, `path_tolerance`, `turn_deg`, `tolerance`) are
the ones `workflows.studies.continuation` found at the front of Newton iterations against the
error of the located critical points on the thesis' domes (results/studies/continuation/).
"""

from __future__ import annotations

from dataclasses import dataclass

from parameters import CoupledParameterError, ParameterError, Range, check, check_choice, check_positive_int
from parameters.declare import setting

CONTROLS = ("pressure", "volume", "arclength")
PREDICTORS = ("tangent", "quadratic", "cubic")
# ψ weighs the displacement against the scaled load and response in Δs² (w_ref: the first tangent's
# |dw/dλ| λ_ref, so ψ = 1 weighs them alike; workflows.studies.continuation tries 0.5 to 2). At
# ψ = 1e6 the load and response weigh ~1e-12 of Δs²: the arc length is the displacement's alone, and
# above ~1e8 they fall below double round-off, so no larger ψ traces another path; far above, ψ²
# overflows (ψ = 1e200: OverflowError in the metric). No meaningful run exceeds PSI_MAX.
PSI_MAX = 1e6


@dataclass(frozen=True)
class ContinuationSettings:
    control: str = setting("arclength", "what parametrises the path", choices=CONTROLS)
    step: float = setting(0.5, "first path step (scaled arc length or scaled load/response increment)")
    step_min: float = 1e-4
    step_max: float = setting(4.0, "largest path step")
    # the step controller: the next step aims at these values on the step just taken
    predictor: str = "cubic"        # tangent: z_n + α t_n; quadratic: + α²/2 (t_n − t_{n−1})/Δs_n;
    #                                 cubic: the Hermite cubic through the last two points extrapolated
    path_tolerance: float = 0.2     # predictor–corrector distance / step (the predictor's relative error)
    turn_deg: float = 20.0          # turn of the unit tangent over one step
    target_iterations: int = 4      # Newton iterations per step above which the step shrinks anyway
    # rejection: a step whose corrector is this far off (× path_tolerance) or turns this much is redone smaller
    reject_factor: float = 2.0
    max_turn_deg: float = 45.0
    max_iterations: int = 6         # Newton iterations per step before the step is rejected
    # a corrector whose residual grows this much beyond its first is abandoned at once (PETSc's
    # divtol, 1e4 by default): a step too long for Newton usually diverges from its first iteration
    divergence_factor: float = 1e4
    max_steps: int = setting(400, "path steps at most")
    tolerance: float = 1e-5         # on ‖[R; f_ref c]‖ relative to the reference load f_ref
    psi: float = setting(1.0, f"weight of the displacement in the arc length (0 to {PSI_MAX:g})")
    jump_factor: float = 5.0        # corrector farther than this × step from the predictor: off the path
    locate_extrema: bool = True     # solve for the load and response extrema (else: Hermite between steps)
    extremum_tolerance: float = 1e-4   # on the position of a located extremum (scaled arc length)
    extremum_newton_tolerance: float = 1e-9   # the Newton tolerance of its solves

    def __post_init__(self):
        owner = "continuation"
        check_choice("control", self.control, CONTROLS, owner)
        check_choice("predictor", self.predictor, PREDICTORS, owner)
        check("step", self.step, Range.positive(), owner)
        check("step_min", self.step_min, Range.positive(), owner)
        check("step_max", self.step_max, Range.positive(), owner)
        if self.step_max < self.step_min:      # no first step fits: name the empty range's ends
            rule = f"step_min <= step_max (here step_min = {self.step_min:g}, step_max = {self.step_max:g})"
            raise CoupledParameterError("step_max", {
                "step_max": (self.step_max, f"{rule}: step_max >= {self.step_min:g}"),
                "step_min": (self.step_min, f"{rule}: step_min <= {self.step_max:g}")}, owner)
        if not self.step_min <= self.step <= self.step_max:
            raise ParameterError("step", self.step, f"step_min = {self.step_min:g} <= step <= step_max = "
                                 f"{self.step_max:g}", owner)
        check("path_tolerance", self.path_tolerance, Range.open(0.0, 1.0), owner)
        check("turn_deg", self.turn_deg, Range(0.0, 90.0, False, True), owner)
        check_positive_int("target_iterations", self.target_iterations, owner)
        check("reject_factor", self.reject_factor, Range(lower=1.0), owner)
        check("max_turn_deg", self.max_turn_deg, Range(0.0, 180.0, False, True), owner)
        check_positive_int("max_iterations", self.max_iterations, owner)
        check_positive_int("max_steps", self.max_steps, owner)
        check("divergence_factor", self.divergence_factor, Range(lower=1.0), owner)
        check("tolerance", self.tolerance, Range.open(0.0, 1.0), owner)
        check("psi", self.psi, Range.closed(0.0, PSI_MAX), owner)
        check("jump_factor", self.jump_factor, Range(lower=1.0), owner)
        check("extremum_tolerance", self.extremum_tolerance, Range.open(0.0, 1.0), owner)
        check("extremum_newton_tolerance", self.extremum_newton_tolerance, Range.open(0.0, 1.0), owner)
