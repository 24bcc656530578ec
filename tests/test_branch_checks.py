"""The checks that cut a dome path where it leaves the snap-through (scenes.dome_path),
on the committed paths' shapes: snap-back with a descending pole passes, retracing is cut."""

from __future__ import annotations

import pytest

from scenes.dome_path import LEFT_BRANCH, SnapBranchCheck, checked_energy


def rows_of(points):
    """Rows (p, dp/ds, ΔV, pole u_z) in the path.csv layout."""
    return [{"step": i + 1, "p_kPa": p, "dp_ds_kPa": dp, "dV_ml": v, "pole_uz_mm": uz}
            for i, (p, dp, v, uz) in enumerate(points)]


def first_stop(check, rows):
    for k in range(1, len(rows) + 1):
        if check(rows[:k]):
            return k
    return None


# B = 26-like: P_cr, then snap-back (ΔV falls by half) with the pole still descending, then inversion
SNAP_BACK = [(5.0, 1.0, 2.0, -0.2), (10.0, 0.1, 4.0, -0.5), (9.9, -0.5, 4.07, -0.8), (8.0, -1.0, 3.0, -2.0),
             (4.0, -1.0, 1.8, -4.0), (2.5, -0.2, 4.0, -8.0), (2.1, 0.0, 9.5, -20.0)]
# the ring held above and below: after P_cr the pole comes back up and ΔV returns through zero
RETRACE = [(2.0, 1.0, 2.0, -0.5), (3.95, 0.1, 5.2, -1.33), (3.88, -0.8, 5.48, -1.48), (3.6, -0.4, 5.1, -1.40),
           (3.2, -0.5, 4.3, -1.15), (0.1, -0.8, 0.3, -0.05), (-1.0, -0.8, -0.4, 0.4)]


def test_a_snap_back_with_a_descending_pole_is_the_snap_through():
    assert first_stop(SnapBranchCheck(height_mm=18.0), rows_of(SNAP_BACK)) is None


def test_a_path_that_undoes_its_deflection_is_cut_where_it_does():
    check = SnapBranchCheck(height_mm=14.45)
    rows = rows_of(RETRACE)
    k = first_stop(check, rows)
    # descent since P_cr 0.15 mm; tolerance max(half of it, 2 % of the height = 0.29 mm): the row
    # at −1.15 mm has risen 0.33 mm above the lowest point
    assert k == 5 and check.diagnosis["rule"] == "pole_retraced"
    assert check.diagnosis["tolerance_mm"] == pytest.approx(0.02 * 14.45)


def test_a_path_back_below_the_unloaded_volume_is_cut():
    check = SnapBranchCheck(height_mm=1e3)   # the pole rule cannot fire
    k = first_stop(check, rows_of(RETRACE))
    assert k == 7 and check(rows_of(RETRACE)[:7]) == LEFT_BRANCH
    assert check.diagnosis["rule"] == "retraced_past_unloaded_volume"


def test_before_the_limit_point_nothing_is_cut():
    rising = [(p, 1.0, -0.01 if p < 0.2 else p, -p) for p in (0.1, 0.5, 1.0)]   # even ΔV < 0 early
    assert first_stop(SnapBranchCheck(height_mm=10.0), rows_of(rising)) is None


def test_a_negative_released_energy_is_not_reported():
    assert checked_energy(8.6, False) == (8.6, False, None)
    energy, complete, note = checked_energy(-440.5, False)
    assert energy is None and not complete and "< 0" in note


def test_a_path_stopped_by_inverted_elements_says_so():
    """DomeScene.admissible rejects det F ≤ 0; a path that cannot step without it ends with the
    status inverted_element (a failure: exit 3), not a generic failure."""
    from solvers.continuation import ContinuationStopped
    from scenes.dome import DomeParams
    from workflows.snap_through import _status

    params = DomeParams()
    stop = ContinuationStopped("arclength control could not continue", {"last_reason": "inadmissible state: "
                                                                                       "min det F = -1.2e-03"})
    status, diagnosis = _status(params, "failed", stop)
    assert status == "inverted_element" and "det F" in diagnosis["meaning"]
    other = ContinuationStopped("stuck", {"last_reason": "SNES DIVERGED_MAX_IT"})
    assert _status(params, "failed", other)[0] == "failed"
    assert _status(params, LEFT_BRANCH, None, {"rule": "pole_retraced"})[0] == LEFT_BRANCH
