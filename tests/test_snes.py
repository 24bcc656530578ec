"""The SNES wrapper: converged reports, loud failures, options from the database."""

from __future__ import annotations

import pytest
from mpi4py import MPI
from petsc4py import PETSc

from scenes.sphere import InflatedSphere, InflationParams
from solvers.snes import NonlinearProblem, SolverError
from workflows.models import closed_forms


@pytest.fixture
def sphere():
    return InflatedSphere(InflationParams(n_thickness=2, n_meridian=8), MPI.COMM_WORLD)


def test_converged_solve_reports_quadratic_convergence(sphere):
    _, pmax = closed_forms.sphere_pressure_maximum(0.9)
    sphere.pressure.value = 0.3 * pmax
    problem = NonlinearProblem(sphere.residual, sphere.solid.w, sphere.bcs, prefix="conv_")
    report = problem.solve()
    assert report.reason.startswith("CONVERGED")
    r = report.residuals
    assert len(r) == report.iterations + 1 and r[-1] < 1e-9 * r[0]
    # Newton with an exact tangent: every contraction factor (above the round-off floor) is much
    # smaller than the one before — superlinear, not the constant factor of a wrong tangent.
    above_floor = [x for x in r if x > 1e-12 * r[0]]
    rates = [b / a for a, b in zip(above_floor, above_floor[1:])]
    assert len(rates) >= 2 and all(b < 0.1 * a for a, b in zip(rates, rates[1:])), r


def test_pressure_above_the_maximum_fails_loudly(sphere):
    _, pmax = closed_forms.sphere_pressure_maximum(0.9)
    sphere.pressure.value = 1.2 * pmax  # no equilibrium exists on the inflation path
    problem = NonlinearProblem(sphere.residual, sphere.solid.w, sphere.bcs, prefix="fail_",
                               options={"snes_max_it": 8})
    with pytest.raises(SolverError) as info:
        problem.solve()
    err = info.value
    assert err.reason.startswith("DIVERGED")
    assert len(err.residuals) >= 2
    assert "residual history" in str(err) and err.reason in str(err)


def test_options_set_by_the_user_win_over_defaults(sphere):
    PETSc.Options().setValue("usr_snes_max_it", 3)
    try:
        problem = NonlinearProblem(sphere.residual, sphere.solid.w, sphere.bcs, prefix="usr_",
                                   options={"snes_max_it": 50})
        assert problem.snes.getTolerances()[3] == 3
        assert problem.snes.getOptionsPrefix() == "usr_"
    finally:
        PETSc.Options().delValue("usr_snes_max_it")


def test_a_petsc_error_inside_the_solve_is_a_solver_error(sphere):
    """-<prefix>snes_error_if_not_converged (a user's choice) makes SNES raise a PETSc error: the
    solve fails as any other, with its diagnosis, not with a PETSc traceback."""
    _, pmax = closed_forms.sphere_pressure_maximum(0.9)
    sphere.pressure.value = 0.3 * pmax
    problem = NonlinearProblem(sphere.residual, sphere.solid.w, sphere.bcs, prefix="err_",
                               options={"snes_max_it": 1, "snes_error_if_not_converged": True})
    with pytest.raises(SolverError) as info:
        problem.solve()
    assert "DIVERGED_MAX_IT (PETSc error: SNESSolve has not converged)" in info.value.reason
    assert len(info.value.residuals) == 2


def test_a_second_solver_of_a_name_gets_the_users_options_but_not_the_first_ones_defaults():
    from solvers.snes import set_options, unique_prefix

    db = PETSc.Options()
    db.setValue("inherit_snes_rtol", "1e-3")            # the user's, under the documented prefix
    first = unique_prefix("inherit_")
    set_options(first, {"snes_max_it": 7, "snes_rtol": 1e-9})    # the first solver's defaults
    db.setValue("inherit3_ksp_type", "gmres")           # the user's own for the third
    db.setValue("inherit_ksp_type", "cg")
    second, third = unique_prefix("inherit_"), unique_prefix("inherit_")
    try:
        assert (first, second, third) == ("inherit_", "inherit2_", "inherit3_")
        assert db.getString("inherit_snes_rtol") == "1e-3"        # set_options kept the user's
        assert db.getString("inherit2_snes_rtol") == "1e-3"
        assert not db.hasName("inherit2_snes_max_it")            # a default is each solver's own
        assert db.getString("inherit2_ksp_type") == "cg"
        assert db.getString("inherit3_ksp_type") == "gmres"
    finally:
        for key in list(db.getAll()):
            if key.startswith("inherit"):
                db.delValue(key)
