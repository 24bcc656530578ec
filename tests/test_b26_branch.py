"""Issue 14 (parts 2, 3): the coupled-harmonics dome. Its axisymmetric states are the axisymmetric
solid's; on the default mesh its n = 2 bifurcation lands on the committed value of the mesh twice
as fine, the branch leaves it subcritically (the pressure falls as the n = 2 amplitude grows) and
a pump holds it; and the knock-down at one imperfection amplitude lands on the refined run's.

The tests integrate over 4 angles where the study uses 8 (the integrand is spectrally resolved:
the committed 12-angle check moves p_bif by less than the tolerances used here), to halve the
forms' compile time."""

from __future__ import annotations

import pytest
from mpi4py import MPI

from parameters.published import SPECIMENS
from scenes.dome import DomeParams, DomeScene
from scenes.dome_harmonics import DomeHarmonicsScene
from workflows.run.output import read_json, result_path
from workflows.studies import b26_branch as study

TEST_ANGLES = 4


@pytest.fixture(scope="module")
def committed():
    return {"branch": read_json(result_path("studies", "b26_branch", "summary.json")),
            "imperfection": read_json(result_path("studies", "b26_imperfection", "summary.json"))}


def _check(committed, variant: str) -> dict:
    return next(c for c in committed["branch"]["checks"] if c["variant"] == variant)


def test_axisymmetric_states_are_the_axisymmetric_solids():
    """With the n ≥ 1 amplitudes zero the coupled model is the axisymmetric dome: the same path."""
    params = DomeParams(**SPECIMENS["B26"], n_thickness=1, n_meridian=12)
    paths = []
    for scene in (DomeScene(params), DomeHarmonicsScene(params, wave_numbers=(0, 2), n_angles=2)):
        f = scene.path_follower("axicheck_", step_max=1.0, step=0.5)
        f.start()
        paths.append([(r["load"], r["response"] - scene.V0) for r in (f.step() for _ in range(4))])
        f.destroy()
    for (p0, v0), (p1, v1) in zip(*paths):
        assert p1 == pytest.approx(p0, rel=1e-8) and v1 == pytest.approx(v0, rel=1e-8)


@pytest.fixture(scope="module")
def scene():
    params = DomeParams(**SPECIMENS["B26"], stop_depth=study.STOP_DEPTH, max_steps=study.MAX_STEPS)
    return DomeHarmonicsScene(params, wave_numbers=study.WAVES, n_angles=TEST_ANGLES, imperfect=True,
                              comm=MPI.COMM_WORLD)


def test_bifurcation_is_subcritical_and_lands_on_the_refined_value(scene, committed):
    scene.set_imperfection(None)
    tr = study.Trace(scene, study.STEP_MAX, "test")
    bif = tr.to_bifurcation()
    mode = bif.pop("mode")
    assert bif["n"] == 2 and bif["mode_share"] > 0.999
    default, fine = _check(committed, "default"), _check(committed, "mesh_x2")
    # the committed mesh error of p_bif (default mesh against twice as fine), with a margin of 2
    mesh_error = abs(fine["p_bifurcation_kPa"] - default["p_bifurcation_kPa"]) / fine["p_bifurcation_kPa"]
    assert abs(bif["p_kPa"] - fine["p_bifurcation_kPa"]) / fine["p_bifurcation_kPa"] <= 2 * mesh_error + 1e-4
    tr.follower.turn_along(mode, study.SWITCH_STEP)
    tr.phase = "branch"
    for _ in range(4):
        tr.follower.step()
    branch = [r for r in tr.rows if r["phase"] == "branch"]
    tr.destroy()
    p = [bif["p_kPa"]] + [r["p_kPa"] for r in branch]
    amp = [0.0] + [r["amp2_mm"] for r in branch]
    assert all(b < a for a, b in zip(p, p[1:])), p            # subcritical: the pressure falls …
    assert all(b > a for a, b in zip(amp, amp[1:])), amp      # … as the n = 2 amplitude grows
    assert all(r["volume_unstable"] == 0 for r in branch)     # and a pump holds the buckled dome
    assert committed["branch"]["checks"][0]["subcritical"] is True


def test_knockdown_at_one_amplitude_lands_on_the_refined_run(scene, committed):
    imp = committed["imperfection"]
    check = imp["knockdown_check"]
    scene.set_imperfection(None)
    tr = study.Trace(scene, study.STEP_MAX, "test")
    bif = tr.to_bifurcation()
    shape = study.mode_shape(scene, bif.pop("mode"))
    tr.destroy()
    t = SPECIMENS["B26"]["t"]
    scene.set_imperfection(shape, check["amplitude_over_t"] * t)
    res = study.imperfect_peak(scene, study.STEP_MAX, "test")
    # the committed mesh error at this amplitude (default mesh against twice as fine), margin 2
    tol = 2 * abs(check["rel_diff"]) + 1e-4
    assert abs(res["p_max_pressure_kPa"] - check["p_max_kPa"]) / check["p_max_kPa"] <= tol
    assert res["p_max_pressure_kPa"] < 0.95 * bif["p_kPa"]      # a real knock-down, not the perfect dome
