"""Path following: the thick sphere through its pressure maximum, constraints, failures, resume."""

from __future__ import annotations

import numpy as np
import pytest
from mpi4py import MPI

from parameters import ParameterError
from scenes.sphere import InflationParams
from solvers.continuation import ContinuationSettings, locate_extrema
from workflows.models import closed_forms
from workflows.sphere_inflation import run_continuation

LAM_MAX, P_MAX = closed_forms.sphere_pressure_maximum(0.9)
COARSE = InflationParams(n_thickness=2, n_meridian=8)


@pytest.fixture(scope="module", params=["volume", "arclength"])
def traced(request):
    return request.param, run_continuation(InflationParams(), request.param, MPI.COMM_WORLD, lambda_end=1.9)


def test_traces_through_the_pressure_maximum(traced):
    control, r = traced
    assert r["ended"] == "lambda_end" and r["failure"] is None
    m = r["located_max"]
    # the issue asks for 0.5 %; the default mesh gives ~1e-5 on both
    assert m["p_max"] == pytest.approx(P_MAX, rel=1e-4)
    assert m["lambda_max"] == pytest.approx(LAM_MAX, rel=1e-4)
    # the whole curve, both branches
    errors = [abs(x["p_exact_at_fe_stretch"] - x["load"]) / P_MAX for x in r["rows"]]
    assert max(errors) < 1e-4
    assert r["rows"][-1]["lambda_a_fe"] > 1.8 > LAM_MAX


def test_inertia_flags_the_limit_point(traced):
    """Under pressure control the branch past the maximum is unstable: K gains one negative pivot."""
    _, r = traced
    rows = r["rows"]
    base = rows[0]["negative_pivots"]
    for x in rows:
        expected = base if x["lambda_a_fe"] < LAM_MAX - 0.01 else base + 1 if x["lambda_a_fe"] > LAM_MAX + 0.01 else None
        if expected is not None:
            assert x["negative_pivots"] == expected, x


def test_arclength_constraint_holds_at_every_accepted_step():
    """(Δr/r_ref)² + (Δλ/λ_ref)² = Δs² between consecutive accepted points (ψ = 0: the metric of
    the response and the load only), to solver precision."""
    r = run_continuation(COARSE, "arclength", MPI.COMM_WORLD, lambda_end=1.6, psi=0.0)
    r_ref, lam_ref = r["response_scale"], r["load_scale"]
    prev = {"load": 0.0, "response": r["V0"]}
    for x in r["rows"]:
        ds = np.hypot((x["response"] - prev["response"]) / r_ref, (x["load"] - prev["load"]) / lam_ref)
        # the constraint c = (Δs² − h²)/(2h) is one row of the Newton residual, |c| ≤ tolerance,
        # so |Δs − h| ≤ tolerance in scaled units
        assert abs(ds - x["step_size"]) <= ContinuationSettings.tolerance
        prev = x


def test_pressure_control_past_the_maximum_is_detected_and_reported():
    r = run_continuation(COARSE, "pressure", MPI.COMM_WORLD)
    assert r["ended"] == "failed"
    err = r["failure"]
    d = err.diagnosis
    assert d["control"] == "pressure"
    # it stopped just below the maximum — not a crash, not a point on another branch
    assert P_MAX * (1 - 2e-3) < d["load"] < P_MAX * (1 + 1e-4)
    assert all(x["load"] <= P_MAX * (1 + 1e-4) for x in r["rows"])
    assert all(x["lambda_a_fe"] < LAM_MAX for x in r["rows"])
    assert d["residual_history"] and "could not continue" in str(err)


def test_located_extremum_of_a_known_curve():
    s = np.linspace(0, 2, 9)
    hist = [{"step": i, "s": x, "f": np.sin(x), "df": np.cos(x)} for i, x in enumerate(s)]
    (m,) = locate_extrema(hist, "f", "df")
    assert m["kind"] == "max" and m["s"] == pytest.approx(np.pi / 2, abs=5e-4)  # O(Δs³) location
    assert m["f"] == pytest.approx(1.0, abs=2e-5)  # O(Δs⁴) value


@pytest.mark.parametrize("bad", [dict(control="riks"), dict(step=0.0), dict(step=1.0, step_max=0.5),
                                 dict(max_steps=0), dict(step=float("nan"))])
def test_bad_settings_are_rejected(bad):
    with pytest.raises(ParameterError):
        ContinuationSettings(**bad)
