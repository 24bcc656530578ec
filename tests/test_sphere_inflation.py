"""The thick incompressible neo-Hookean sphere against its closed form (the first verification)."""

from __future__ import annotations

import numpy as np
import pytest
from mpi4py import MPI

from scenes.sphere import InflationParams
from workflows.models import closed_forms
from workflows.sphere_inflation import max_error, run_pressure_control


def test_closed_form_pressure_maximum():
    """dP/dλ_a = 0 at the maximum, and P there is below the thin-shell estimate 2μ·h/R·... > 0."""
    lam, pmax = closed_forms.sphere_pressure_maximum(0.9)
    h = 1e-6
    dp = (closed_forms.sphere_pressure(lam + h, 0.9) - closed_forms.sphere_pressure(lam - h, 0.9)) / (2 * h)
    assert abs(dp) < 1e-6
    # thin-shell limit: P_max ≈ 2μ (t/R)·(λ⁻¹ − λ⁻⁷) at λ = 7^(1/6), a 10 % thick wall is within ~10 %
    lam_thin = 7 ** (1 / 6)
    p_thin = 2 * (1 / 0.9 - 1) * (lam_thin**-1 - lam_thin**-7)
    assert pmax == pytest.approx(p_thin, rel=0.12)
    assert lam == pytest.approx(lam_thin, rel=0.05)


@pytest.fixture(scope="module")
def default_run():
    return run_pressure_control(InflationParams(), MPI.COMM_WORLD, progress=False)


def test_inflation_curve_matches_closed_form_at_default_mesh(default_run):
    rows = default_run["rows"]
    assert rows[-1]["p_over_pmax"] == pytest.approx(0.95)
    # The issue asks for 0.5 %; the default mesh gives ~2e-5 (see results/verification). A bound
    # of 1e-4 still catches any regression of the formulation or the load.
    assert max_error(rows, "pressure_error") < 1e-4
    assert max_error(rows, "stretch_error") < 1e-4


def test_solution_stays_spherical(default_run):
    for r in default_run["rows"]:
        assert r["lambda_a_equator"] == pytest.approx(r["lambda_a_pole"], rel=1e-4)
        assert r["lambda_a_equator"] == pytest.approx(r["lambda_a_fe"], rel=1e-4)


def test_mesh_refinement_converges_at_high_order():
    errors, h = [], []
    for f in (1, 2, 4):
        r = run_pressure_control(InflationParams(n_thickness=f, n_meridian=4 * f, steps=4), MPI.COMM_WORLD,
                                 progress=False)
        errors.append(max_error(r["rows"], "pressure_error"))
        h.append(1.0 / f)
    orders = np.diff(np.log(errors)) / np.diff(np.log(h))
    # Q2/Q1 with a volume functional converges at order ≈ 4 here; demand clearly more than 3.
    assert np.all(orders > 3.0), orders


@pytest.mark.mpi
def test_parallel_run_gives_the_serial_numbers():
    """Under mpirun -n 2 the distributed run must reproduce the one-rank run on each rank."""
    params = InflationParams(steps=4)
    par = run_pressure_control(params, MPI.COMM_WORLD, progress=False)
    ser = run_pressure_control(params, MPI.COMM_SELF, progress=False)
    for a, b in zip(par["rows"], ser["rows"]):
        for key in ("lambda_a_fe", "lambda_a_equator", "lambda_a_pole"):
            assert a[key] == pytest.approx(b[key], rel=1e-8)
