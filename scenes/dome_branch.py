"""Is a traced dome path still the dome's snap-through? Checks that stop a path where it leaves.

An arc-length path follows equilibria wherever they connect, including branches no loading of
the dome can reach. A pressure-driven snap-through passes its pressure maximum (P_cr) with the pole
moving down toward inversion: on every clamped path the pole descends monotonically after P_cr,
also through snap-back (B = 26: ΔV falls 2.3 ml while the pole keeps descending), and the ring
variants that reach inversion retrace at most 13 % of their post-limit descent on the way. A
path that turns back instead is returning to the unloaded dome:

    pole_retraced                after P_cr the pole rises back by more than half of its descent
                                 since P_cr (and by more than `noise` × the dome height): the path
                                 undoes its own deflection instead of snapping through;
    retraced_past_unloaded_volume  after P_cr the cavity holds less water than unloaded (ΔV < 0):
                                 the dome is being sucked outward, not snapped through.

Either one stops the path (`SnapBranchCheck` is the stop predicate snap_through passes to
PathFollower.run, status "left_snap_branch"); inverted elements are rejected earlier, per state,
by DomeScene.admissible (det F ≤ 0 at a quadrature point; status "inverted_element"). The energy a
snap releases is reported only when positive (`checked_energy`): a negative ∫ (P_cr − p) dV means
the traced part never reached a state of lower potential than the limit point.
"""

from __future__ import annotations

LEFT_BRANCH = "left_snap_branch"
RULES = {
    "pole_retraced": "after P_cr the pole rose back toward the unloaded dome (the path retraces instead of "
                     "snapping through); the rows up to here are kept, the path is cut here",
    "retraced_past_unloaded_volume": "after P_cr the cavity volume fell below its unloaded value (the dome is "
                                     "sucked outward, not snapped through); the path is cut here",
}


class SnapBranchCheck:
    """Stop predicate over the path's rows (dicts with p_kPa, dp_ds_kPa, dV_ml, pole_uz_mm, step):
    returns LEFT_BRANCH when the latest row has left the snap-through, else None. `diagnosis`
    then says which rule and where."""

    def __init__(self, height_mm: float, retrace_fraction: float = 0.5, noise: float = 0.02):
        self.fraction = retrace_fraction
        self.noise_mm = noise * height_mm
        self.past_limit = False
        self.pole_at_limit = None
        self.lowest_pole = None
        self.diagnosis: dict | None = None

    def __call__(self, rows: list[dict]) -> str | None:
        row = rows[-1]
        if not self.past_limit:
            # the first pressure maximum is passed once p falls along the path at positive load
            self.past_limit = row["dp_ds_kPa"] < 0.0 and row["p_kPa"] > 0.0 and len(rows) > 1
            self.pole_at_limit = self.lowest_pole = row["pole_uz_mm"]
            return None
        self.lowest_pole = min(self.lowest_pole, row["pole_uz_mm"])
        descent = self.pole_at_limit - self.lowest_pole
        tolerance = max(self.fraction * descent, self.noise_mm)
        rule = None
        if row["dV_ml"] < 0.0:
            rule = "retraced_past_unloaded_volume"
        elif row["pole_uz_mm"] > self.lowest_pole + tolerance:
            rule = "pole_retraced"
        if rule is None:
            return None
        self.diagnosis = {"rule": rule, "step": row["step"], "p_kPa": row["p_kPa"], "dV_ml": row["dV_ml"],
                          "pole_uz_mm": row["pole_uz_mm"], "lowest_pole_uz_mm": self.lowest_pole,
                          "pole_uz_at_limit_mm": self.pole_at_limit, "tolerance_mm": tolerance,
                          "meaning": RULES[rule]}
        return LEFT_BRANCH


def checked_energy(energy: float | None, complete: bool) -> tuple[float | None, bool, str | None]:
    """(energy, complete, note): a negative released energy is not a result (None, with the note)."""
    if energy is not None and energy < 0.0:
        return None, False, (f"∫ (P_cr − p) dV along the traced part is {energy:.4g} mJ < 0: the path never reached a "
                             "state of lower potential than the limit point, no released energy is reported")
    return energy, complete, None
