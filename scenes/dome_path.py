"""What a traced dome path says: its critical points, the energy a pressure-controlled snap
releases, and whether the path is still the dome's snap-through (checks that stop it where it
leaves).

The critical points are the follower's located extrema (solved for, solvers.continuation), the
energy an integral over the Hermite interpolant of the path between accepted steps.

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

import numpy as np

from scenes.dome import KPA, ML
from solvers.continuation import locate_extrema
from solvers.continuation.path import hermite, hermite_slope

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


def critical_points(history: list[dict], V0: float, located: list[dict] | None = None) -> dict:
    """P_cr (first pressure maximum), the first volume maximum after it (snap-back), the first
    pressure minimum after the snap: the follower's located extrema (`state.extrema`, solved for),
    or else the cubic Hermite interpolant through the points of `history` (solvers.continuation.
    locate_extrema): pass PathFollower.records(), the starting point and every accepted step, so
    that an extremum inside the first step is found too."""
    if located is not None:
        p_ext = [e for e in located if e["of"] == "load"]
        v_ext = [e for e in located if e["of"] == "response"]
    else:
        p_ext = locate_extrema(history, "load", "dload_ds", {"response": ("response", "dresponse_ds")})
        v_ext = locate_extrema(history, "response", "dresponse_ds", {"load": ("load", "dload_ds")})
    out = {"p_cr_kPa": None, "dV_cr_ml": None, "s_cr": None, "snap_back": False, "dV_volume_max_ml": None,
           "p_at_volume_max_kPa": None, "p_min_after_snap_kPa": None, "dV_at_p_min_ml": None}
    pmax = next((e for e in p_ext if e["kind"] == "max"), None)
    if pmax is None:
        return out
    out.update(p_cr_kPa=pmax["load"] * KPA, dV_cr_ml=(pmax["response"] - V0) * ML, s_cr=pmax["s"])
    vmax = next((e for e in v_ext if e["kind"] == "max" and e["s"] > pmax["s"] - 1e-12), None)
    if vmax is not None:
        out.update(snap_back=True, dV_volume_max_ml=(vmax["response"] - V0) * ML,
                   p_at_volume_max_kPa=vmax["load"] * KPA)
    pmin = next((e for e in p_ext if e["kind"] == "min" and e["s"] > pmax["s"]), None)
    if pmin is not None:
        out.update(p_min_after_snap_kPa=pmin["load"] * KPA, dV_at_p_min_ml=(pmin["response"] - V0) * ML)
    return out


def energy_released(rows: list[dict], crit: dict, stop_depth: float | None = None) -> tuple[float | None, bool]:
    """Energy a pressure-controlled snap at P_cr releases: ∫ (P_cr − p) dV along the path from
    the limit point to where the path regains P_cr (the equal-pressure state on the far branch),
    i.e. the drop of U − P_cr·V between the two states, in mJ. Returns (value, complete); when the
    traced path ends before regaining P_cr the value is a lower bound: the part up to where the
    pole reaches `stop_depth` (rows' `pole_depth`, linear in s within the step that crosses it),
    or, without a stop depth, the whole traced part. (The last step overshoots the stop depth by
    as much as a step: cutting there keeps the bound from depending on the step size.)

    Between accepted steps p(s) and ΔV(s) are the cubic Hermite interpolants of the values and
    the path tangents (dp/ds, dΔV/ds) at both ends, so the integral is exact to O(Δs⁴) however
    long the steps: 3-point Gauss per step integrates (P_cr − p) dΔV/ds, a quintic, exactly."""
    if crit["p_cr_kPa"] is None:
        return None, False
    pcr, s_cr = crit["p_cr_kPa"], crit["s_cr"]
    total, complete, below = 0.0, False, False
    for a, b in zip(rows, rows[1:]):
        if b["s"] <= s_cr:
            continue
        h = b["s"] - a["s"]
        coef_p = (a["p_kPa"], b["p_kPa"], h * a["dp_ds_kPa"], h * b["dp_ds_kPa"])
        coef_v = (a["dV_ml"], b["dV_ml"], h * a["dV_ds_ml"], h * b["dV_ds_ml"])
        lo, hi = (max(a["s"], s_cr) - a["s"]) / h, 1.0
        cut = stop_depth is not None and a["pole_depth"] < stop_depth <= b["pole_depth"]
        if cut:
            hi = max(lo, (stop_depth - a["pole_depth"]) / (b["pole_depth"] - a["pole_depth"]))
        # where p comes back up to P_cr inside this step (after having been below it), in a step that
        # ends at or above P_cr: the located P_cr (a fold solve) is not exactly the maximum of the
        # step's interpolant, which may dip below it at s_cr and rise past it just after — no regain
        grid = np.linspace(lo, hi, 33)
        over = [hermite(*coef_p, t) >= pcr for t in grid]
        regains = b["p_kPa"] >= pcr
        for k in range(1, len(grid)):
            below = below or not over[k]
            if regains and below and over[k] and not over[k - 1]:
                from scipy.optimize import brentq   # here: scipy.optimize is 0.3 s of a dome run's start
                hi = brentq(lambda t: hermite(*coef_p, t) - pcr, grid[k - 1], grid[k], xtol=1e-14)
                complete = True
                break
        x, w = np.polynomial.legendre.leggauss(3)
        t = lo + (hi - lo) * (x + 1) / 2
        integrand = [(pcr - hermite(*coef_p, ti)) * hermite_slope(*coef_v, ti) for ti in t]
        total += (hi - lo) / 2 * float(np.dot(w, integrand))
        if complete or cut:
            break
    return total, complete      # kPa · ml = 1e3 Pa · 1e-6 m³ = 1 mJ
