"""Issue 14 (parts 1, 4, 5): the B = 26 corner model's P_cr on a small mesh lands on the committed
converged value within the spread the study measured; the clamped corner raises P_cr as it is
resolved (the singularity the study found); and the measured-against-modelled table reads the
numbers of the results it cites."""

from __future__ import annotations

import math

import pytest
from mpi4py import MPI

from parameters.published import THESIS, THESIS_P_CR_KPA
from workflows.run.output import read_csv, read_json, result_path
from workflows.studies import b26


@pytest.fixture(scope="module")
def committed():
    return {"levels": read_json(result_path("studies", "b26_levels", "summary.json")),
            "level_rows": read_csv(result_path("studies", "b26_levels", "levels.csv")),
            "loading": read_json(result_path("studies", "b26_loading", "summary.json")),
            "harmonic": read_json(result_path("studies", "harmonic_stability", "summary.json")),
            "summary": read_json(result_path("studies", "b26", "summary.json")),
            "table": read_csv(result_path("studies", "b26", "measured_vs_model.csv"))}


def test_corner_model_small_mesh_lands_on_the_converged_value(committed):
    fam = next(f for f in committed["levels"]["families"] if f["specimen"] == "B26" and f["model"] == "corner_t32")
    assert fam["converged"] and fam["spread"] <= b26.TOLERANCE
    complete = [r for r in committed["level_rows"] if r["specimen"] == "B26" and r["model"] == "corner_t32"
                and r["series"] == "refinement" and r["status"] == "complete"]
    values = [r["p_cr_kPa"] for r in complete]
    measured_spread = (max(values) - min(values)) / fam["p_cr_finest_kPa"]   # over every level, 2 × 24 included
    row = trace = b26.trace_level("B26", "corner_t32", 2, "refinement", MPI.COMM_WORLD)
    assert trace["status"] == "complete"
    committed_row = next(r for r in complete if r["n_thickness"] == 2)
    assert row["p_cr_kPa"] == pytest.approx(committed_row["p_cr_kPa"], rel=1e-6)
    assert abs(row["p_cr_kPa"] - fam["p_cr_finest_kPa"]) / fam["p_cr_finest_kPa"] <= measured_spread + 1e-6
    # the corner model's corner elements are t/32 at every level
    assert row["h_corner_mm"] == pytest.approx(3.5 / 32, rel=1e-9)


def test_resolving_the_clamped_corner_raises_p_cr(committed):
    """At 4 × 48, grading the corner elements 2× finer raises P_cr by the committed sweep's first
    increment, and det F next to the clamped inner corner falls: the corner singularity the study
    found, on its own mesh."""
    coarse = b26.trace_level("B26", "graded", 4, "test", MPI.COMM_WORLD, corner_refinement=1.0)
    fine = b26.trace_level("B26", "graded", 4, "test", MPI.COMM_WORLD, corner_refinement=2.0)
    rise = fine["p_cr_kPa"] - coarse["p_cr_kPa"]
    sweep = committed["levels"]["corner_sweep"]
    assert sweep["increment_per_halving_kPa"] > 0
    assert rise > 0
    assert rise == pytest.approx(sweep["increments_kPa"][0], rel=1e-4)
    assert fine["min_J_before_p_cr"] < coarse["min_J_before_p_cr"]       # the corner is where det F falls
    # within one corner element of the corner, on either mesh
    assert fine["min_J_from_inner_corner_mm"] < 0.6 * coarse["min_J_from_inner_corner_mm"]
    assert fine["min_J_from_inner_corner_mm"] < fine["h_corner_mm"]
    # and the sweep's finest corners fail before P_cr: the clamped corner has no mesh limit
    assert sweep["failures"] and all(f["p_last_kPa"] < committed["summary"]["p_cr_converged"]["p_cr_finest_kPa"]
                                     for f in sweep["failures"])


def test_the_table_reads_the_numbers_it_cites(committed):
    rows = committed["table"]
    assert len(rows) == 6 and {(r["specimen"], r["control"]) for r in rows} == \
        {(s, c) for s in ("B18", "B22", "B26") for c in ("volume", "pressure")}
    bif = next(c for c in committed["harmonic"]["crossings"] if c["specimen"] == "B26" and c["model"] == "default"
               and c["n"] == 2)
    for r in rows:
        s = r["specimen"]
        assert r["measured_kPa"] == THESIS[f"measured_{r['control']}"][s]
        assert r["thesis_fe_kPa"] == THESIS_P_CR_KPA[s]
        fam = b26.converged_p_cr(committed["levels"], s)
        assert r["ours_axisymmetric_kPa"] == pytest.approx(fam["p_cr_finest_kPa"], rel=1e-12)
        if r["control"] == "pressure":
            assert r["pid_setpoint_kPa"] == pytest.approx(1.2 * min(THESIS["simulated"][s], THESIS["measured_volume"][s]))
        first = r["ours_first_instability_kPa"]
        assert r["difference_to_first_instability"] == pytest.approx((r["measured_kPa"] - first) / first)
    b26_rows = [r for r in rows if r["specimen"] == "B26"]
    assert all(r["ours_bifurcation_n"] == 2 and r["ours_bifurcation_kPa"] == pytest.approx(bif["p_kPa"], rel=1e-12)
               for r in b26_rows)
    assert all(r["ours_bifurcation_kPa"] in ("", None) for r in rows if r["specimen"] != "B26")
    # the committed table is what the code makes of the committed inputs
    again = b26.table_rows(committed["levels"], committed["loading"], committed["harmonic"], b26.post_buckling())
    for a, b in zip(again, rows):
        for k, v in a.items():
            if isinstance(v, float):
                assert b[k] == pytest.approx(v, rel=1e-9), k
            elif v is not None:
                assert b[k] == v, k


def test_summary_cites_the_branch_and_the_bifurcation(committed):
    """summary.json's branch and imperfection entries are the committed b26_branch studies'."""
    s = committed["summary"]
    post = b26.post_buckling()
    run = next(r for r in post["branch"]["runs"] if r["variant"] == "default")
    assert s["branch"]["traced"] is True and s["branch"]["subcritical"] is run["branch"]["subcritical"]
    assert s["branch"]["p_snap_kPa"] == pytest.approx(run["bifurcation"]["p_kPa"], rel=1e-12)
    assert len(s["branch"]["validated_against_3d"]) >= 2
    assert [r["amplitude_over_t"] for r in s["imperfection"]] == [r["amplitude_over_t"] for r in
                                                                 post["imperfection"]["imperfection"]]
    assert len(s["imperfection"]) >= 4
    assert {"amplitude_over_t", "p_max_volume_kPa", "p_max_pressure_kPa"} <= set(s["imperfection"][0])
    assert s["bifurcation"]["n"] == 2
    assert s["bifurcation"]["p_kPa"] == pytest.approx(b26.first_bifurcation(committed["harmonic"], "B26")["p_kPa"])
    levels = s["p_cr_levels"]
    assert {"dofs", "n_thickness", "n_meridian", "p_cr_kPa", "status"} <= set(levels[0])
    assert {r["specimen"] for r in s["loading_rate"]} == {"B18", "B22", "B26"}
    for r in s["loading_rate"]:
        assert math.isfinite(r["p_max_over_p_cr"])
