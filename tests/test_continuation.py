"""The path follower at its defaults against a finely traced path, and its step controller."""

from __future__ import annotations

import numpy as np
import pytest
from mpi4py import MPI
from petsc4py import PETSc

from solvers.continuation import ContinuationSettings, PathFollower
from solvers.continuation.step_control import GROW_MAX, StepController
from solvers.snes import assemble_load_vector, assemble_residual
from workflows.studies.continuation import REFERENCE, DomeBench

# The coarse B = 22 mesh of the tests (1 × 12): its pressure maximum is sharp in the arc length.
CASE = "B22_coarse"


@pytest.fixture(scope="module")
def traced():
    bench = DomeBench(CASE, MPI.COMM_WORLD)
    return bench.trace(), bench.trace(**REFERENCE)


def test_critical_points_of_a_coarse_path_match_a_fine_one(traced):
    """At the defaults (~13 steps to the stop depth) every critical point is within 1e-5 of the
    same mesh traced with Newton to 1e-10, steps of at most 1 and its extrema solved for to 1e-8
    (the study's REFERENCE, as accurate as steps of 0.1; the study measures ~7e-8; Hermite
    interpolation between the coarse steps alone is off by 2e-3)."""
    run, ref = traced
    assert run["ended"] == ref["ended"] == "pole_below_base"
    for key in ("p_cr_kPa", "dV_cr_ml", "p_min_after_snap_kPa"):
        assert run[key] == pytest.approx(ref[key], rel=1e-5), key
    assert run["steps"] < ref["steps"] / 2         # 13 against 38


def test_the_tangent_costs_no_factorisation_of_its_own(traced):
    """One LDLᵀ factorisation per Newton iteration, plus the start (and a rare refresh when a
    corrector needed no iteration): a tangent factorised at each accepted point would add one
    per step (13 here)."""
    run, _ = traced
    assert run["factorisations"] <= run["newton_its"] + 3
    assert run["newton_its"] <= 45            # the study: 37 at the defaults


def test_the_step_controller_aims_at_its_targets():
    cfg = ContinuationSettings()
    ctl = StepController(cfg)
    # on target: the step stays (up to the safety factor); a quiet step grows, at most GROW_MAX
    a = ctl.assess(1.0, cfg.path_tolerance, cfg.turn_deg / 2, 2, order=3)
    assert a.reject is None and a.next_step == pytest.approx(0.9)
    quiet = ctl.assess(1.0, 1e-6, 0.1, 1, order=3)
    assert quiet.reject is None and quiet.next_step == pytest.approx(min(GROW_MAX, cfg.step_max))
    # the error of an order-q predictor scales like h^q: an eighth of the aimed error at q = 3
    # doubles the step
    assert ctl.assess(1.0, cfg.path_tolerance * 0.9**3 / 8, 0.0, 2, order=3).next_step == pytest.approx(2.0)
    # the turn: twice the target turn, half the step
    assert ctl.assess(1.0, 1e-9, 2 * cfg.turn_deg, 2, order=3).next_step == pytest.approx(0.5)
    # far beyond the targets: rejected, and redone with at most half the step
    for bad in (dict(error=1.01 * cfg.reject_factor * cfg.path_tolerance, turn_deg=0.0),
                dict(error=0.0, turn_deg=1.01 * cfg.max_turn_deg)):
        r = ctl.assess(1.0, bad["error"], bad["turn_deg"], 2, order=3)
        assert r.reject is not None and r.next_step <= 0.5
    # under pressure control the step is a load increment: only Newton's count sets it
    load = StepController(ContinuationSettings(control="pressure"))
    assert load.assess(1.0, 0.9, 80.0, 2, order=3).reject is None
    assert load.assess(1.0, 0.0, 0.0, 16, order=3).next_step == pytest.approx(0.5)



def test_an_extremum_inside_the_first_step_is_not_lost():
    """Hermite-only critical points run through the starting point too. On B = 18 a first step of
    7 (the benchmark's coarse sketch) lands past the pressure maximum, so P_cr lies between the
    unloaded state and step 1; without the start the path would report no P_cr at all."""
    bench = DomeBench("B18", MPI.COMM_WORLD)
    located = bench.trace()
    rows: list = []
    run = bench.trace(path=rows, locate_extrema=False, step=7.0, step_max=10.0, path_tolerance=0.9,
                      turn_deg=25.0, max_turn_deg=56.25, tolerance=1e-2)
    assert run["ended"] == "pole_below_base"
    assert rows[1]["dV_ml"] > located["dV_cr_ml"]           # step 1 is past the limit point
    # one Hermite cubic over a step of 7 (the benchmark measures 1.0e-2 on P_cr, 7e-2 on ΔV_cr)
    assert run["p_cr_kPa"] == pytest.approx(located["p_cr_kPa"], rel=2e-2)
    assert run["dV_cr_ml"] == pytest.approx(located["dV_cr_ml"], rel=0.15)


def test_a_diverging_corrector_is_abandoned_at_its_first_growth():
    """A step too long for Newton diverges from its first iteration (on B = 18's sketch the
    residual grows 6× at once, 3.0e6 → 1.8e7, and keeps growing); PETSc's divtol of 1e4 lets it
    run all 6 iterations before the rollback. With divergence_factor = 3 the same attempt is
    abandoned after its first: the accepted path is the same, the rejected attempt costs 1
    iteration instead of 6 (20 → 15 factorisations in the benchmark)."""
    bench = DomeBench("B18", MPI.COMM_WORLD)
    sketch = dict(locate_extrema=False, path_tolerance=0.8, step_max=12.0, tolerance=1e-3)
    slow, fast = (bench.trace(**sketch, divergence_factor=f) for f in (1e4, 3.0))
    assert slow["rejected"] == fast["rejected"] >= 1
    assert (fast["steps"], fast["p_cr_kPa"], fast["final_dV_ml"]) == (slow["steps"], slow["p_cr_kPa"], slow["final_dV_ml"])
    assert fast["newton_its"] <= slow["newton_its"] - 3


def test_the_shortcuts_of_a_newton_iteration_change_nothing():
    """The follower's residual drops the Dirichlet lifting, its borders copy r_w = −R_λ and its
    bordered solve takes both right-hand sides at once: at a loaded state each equals the full
    assembly or the two solves it replaces. Where w violates a Dirichlet condition the lifting is
    not zero (a residual without it would be wrong) and the follower's residual keeps it."""
    bench = DomeBench(CASE, MPI.COMM_WORLD)
    bench.trace(max_steps=2)                       # leaves w and the load at a loaded state
    s = bench.system
    pf = PathFollower(s, ContinuationSettings(), load_scale=bench.scene.load_scale, prefix="test_shortcuts_")
    w, full = s.w.x.petsc_vec, pf.b.duplicate()

    def residuals():
        pf._assemble_residual(pf.b, w)
        assemble_residual(full, s.R, s.K, s.bcs, w)
        return pf.b.getArray().copy(), full.getArray().copy()

    ours, reference = residuals()
    assert np.array_equal(ours, reference) and np.abs(reference).max() > 0
    assert pf._assemble_residual.rows.size > 0
    w.getArray()[pf._assemble_residual.rows[0]] += 1e-3           # off a support
    s.w.x.scatter_forward()
    ours, reference = residuals()
    assert np.array_equal(ours, reference)
    plain = assemble_load_vector(s.R, [])          # R without the lifting (and no Dirichlet rows)
    free = np.setdiff1d(np.arange(plain.getLocalSize()), pf._assemble_residual.rows)
    assert not np.allclose(plain.getArray()[free], reference[free], rtol=0, atol=1e-12 * np.abs(reference).max())
    w.getArray()[pf._assemble_residual.rows[0]] -= 1e-3
    s.w.x.scatter_forward()

    T = pf.tangent
    T.factorize()
    T.assemble_borders()
    assert np.array_equal(T.r_w.getArray(), assemble_load_vector(s.r_w, s.bcs).getArray())
    rhs, x_pair = full.duplicate(), full.duplicate()
    rhs.setRandom(PETSc.Random().create(MPI.COMM_WORLD))
    T.set_gradient(1.0, 0.5)
    x_lam = T.solve(rhs, 0.25, x_pair)
    a, b = rhs.duplicate(), rhs.duplicate()
    T.ksp.solve(rhs, a)
    T.ksp.solve(T.R_load, b)
    assert np.allclose(T._a.getArray(), a.getArray(), rtol=0, atol=1e-13 * np.abs(a.getArray()).max())
    assert np.allclose(T._b.getArray(), b.getArray(), rtol=0, atol=1e-13 * np.abs(b.getArray()).max())
    assert x_lam == pytest.approx((0.25 - T.c_w.dot(a)) / (0.5 - T.c_w.dot(b)), rel=1e-12)
    pf.destroy()
