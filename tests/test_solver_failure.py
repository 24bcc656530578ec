"""Solver failure ends with a diagnosis, never a silent NaN; inverted elements reject a step."""

from __future__ import annotations

import math

import numpy as np
import pytest
from mpi4py import MPI

from scenes.dome import DomeParams, DomeScene
from scenes.shell import ShellParams
from solvers.continuation import ContinuationSettings, PathFollower
from solvers.snes import SolverError
from workflows.run.output import staging_dir, write_csv, write_json
from workflows.unfolding import CollapseSettings, run as run_unfolding

SMALL_DOME = dict(B=22.0, n_thickness=1, n_meridian=12, corner_refinement=4.0)


def test_a_failed_path_carries_step_load_residuals_reason_and_min_J():
    scene = DomeScene(DomeParams(**SMALL_DOME))
    # a step floor above the first step forces the failure path on the first rejection
    cfg = ContinuationSettings(control="pressure", step=0.2, step_min=0.15, step_max=0.4, max_iterations=2)
    pf = PathFollower(scene.loaded_system(), cfg, load_scale=scene.load_scale, prefix="failtest_")
    pf.start()
    why, err = pf.run(lambda r: None)
    assert why == "failed"
    d = err.diagnosis
    for key in ("load", "step_size", "last_reason", "residual_history", "min_J", "negative_pivots"):
        assert key in d
    assert d["last_reason"].startswith("SNES") and d["residual_history"]
    assert 0 < d["min_J"] <= 1.5
    assert "could not continue" in str(err)


def test_an_inverted_element_rejects_the_step():
    scene = DomeScene(DomeParams(**SMALL_DOME))
    ok, _ = scene.admissible()
    assert ok
    # fold one cell: push a single node far across the shell
    w = scene.solid.w
    w.x.array[:] = 0.0
    w.x.array[0:2] = [30.0, -30.0]
    w.x.scatter_forward()
    ok, why = scene.admissible()
    assert not ok and "det F" in why


def test_the_unfolding_stepper_failure_is_diagnosed(tmp_path):
    # one Newton iteration allowed and a tolerance below round-off: the first step cannot converge
    with pytest.raises(SolverError) as info:
        run_unfolding(ShellParams(n_thickness=1, n_meridian=16, n_support=2),
                      CollapseSettings(dt=5.0, t_end=10.0, fields_every=0), MPI.COMM_WORLD, tmp_path,
                      quiet=True, modes=0, newton={"snes_max_it": 1, "snes_rtol": 1e-14, "snes_atol": 0.0})
    err = info.value
    assert err.context["step"] == 1 and "min_J" in err.context
    # the last converged state is kept in the staging folder of the case (for --resume), and said where
    assert (staging_dir(tmp_path) / "checkpoints" / "latest.json").exists()
    assert str(staging_dir(tmp_path)) in err.context["saved_state"]
    assert not (tmp_path / "timeseries.csv").exists()


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_no_nan_reaches_a_table(tmp_path, bad):
    with pytest.raises(ValueError):
        write_csv(tmp_path / "t.csv", [{"a": 1.0, "b": bad}])
    with pytest.raises(ValueError):
        write_json(tmp_path / "t.json", {"a": np.float64(bad)})
    assert not (tmp_path / "t.csv").exists() and not (tmp_path / "t.json").exists()


def test_pressure_control_reports_its_highest_pressure_as_a_lower_bound_of_p_cr(tmp_path):
    """Pressure control ends at the pressure maximum without bracketing it: no P_cr, but its
    highest converged pressure, just below the P_cr that arc-length control locates."""
    from workflows.snap_through import run as run_path, summary_line

    arc = run_path(DomeParams(**SMALL_DOME), out=tmp_path / "arc", quiet=True, write_fields=False, checkpoint=False)
    pressure = run_path(DomeParams(**SMALL_DOME, control="pressure"), out=tmp_path / "pressure", quiet=True,
                        write_fields=False, checkpoint=False)
    assert pressure["status"] == "limit_point" and pressure["p_cr_kPa"] is None
    highest = pressure["diagnosis"]["p_highest_converged_kPa"]
    assert 0.0 < arc["p_cr_kPa"] - highest < 1e-3 * arc["p_cr_kPa"]
    line = summary_line(pressure)
    assert f"P_cr ≥ {highest:.4f} kPa" in line
    # a path stopped at P_cr cannot tell whether the dome snaps back: unknown, not "no"
    assert pressure["snap_back"] is None and "snap-back: not reached" in line
    assert arc["snap_back"] is False and "snap-back: no," in summary_line(arc)


def test_a_petsc_error_in_the_corrector_is_one_line_in_the_diagnosis():
    """-…snes_error_if_not_converged makes SNES raise a PETSc error where it would stop: the
    rejected step's reason is PETSc's message on one line, not its multi-line traceback."""
    scene = DomeScene(DomeParams(**SMALL_DOME))
    cfg = ContinuationSettings(control="pressure", step=0.2, step_min=0.15, step_max=0.4, max_iterations=2)
    pf = PathFollower(scene.loaded_system(), cfg, load_scale=scene.load_scale, prefix="petscerr_",
                      options={"snes_error_if_not_converged": True})
    pf.start()
    why, err = pf.run(lambda r: None)
    assert why == "failed"
    reason = err.diagnosis["last_reason"]
    assert reason.startswith("PETSc error in the corrector (") and "\n" not in reason
    assert "has not converged" in reason
