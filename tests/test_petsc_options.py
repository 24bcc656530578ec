"""PETSc options on the command line: which of them make a run another case (only the known
report-only ones do not), and which are refused before any work (one line, exit 2, nothing
written)."""

from __future__ import annotations

from pathlib import Path

import pytest

from workflows.run import cli, output
from workflows.snap_through import plan as snap_plan

REPO = Path(__file__).resolve().parent.parent


@pytest.fixture
def results(monkeypatch, tmp_path):
    monkeypatch.setattr(output, "RESULTS", tmp_path / "results")
    monkeypatch.delenv("PETSC_OPTIONS", raising=False)
    return tmp_path / "results"


@pytest.mark.parametrize("extra", [["-snap_snes_convergence_test", "skip"],     # changes the path
                                   ["-snap_snes_monitor_foo"],                  # a misspelt monitor: anything
                                   ["-snap_snes_test_jacobian"], ["-snap_k_mat_view_info"], ["-snap_snes_lag_jacobian", "2"]])
def test_an_option_that_only_looks_like_a_report_makes_another_case(extra, results):
    plain = snap_plan(["--specimen", "B22"])
    other = snap_plan(["--specimen", "B22", *extra])
    assert plain.folder.canonical
    assert other.identity != plain.identity and other.folder.path != plain.folder.path
    assert not other.folder.canonical
    assert other.identity.parameters["petsc"] == cli.split_petsc(extra)[1]


@pytest.mark.parametrize("extra", [["-snap_snes_monitor"], ["-snap_snes_monitor_short"], ["-snap_snes_converged_reason"],
                                   ["-snap_k_ksp_view"], ["-snap_snes_linesearch_monitor"], ["-log_view"],
                                   ["-options_left", "0"], ["-info"]])
def test_a_report_only_option_keeps_the_case(extra, results):
    plain = snap_plan(["--specimen", "B22"])
    other = snap_plan(["--specimen", "B22", *extra])
    assert other.identity == plain.identity and other.folder.path == plain.folder.path and other.folder.canonical


def test_report_only_options_of_slepc_keep_the_case_and_others_do_not():
    assert cli.petsc_identity({"modes_eps_monitor": "", "modes_eps_view": "", "modes_st_ksp_converged_reason": ""}) == {}
    assert cli.petsc_identity({"modes_eps_nev": "3", "modes_eps_monitor_foo": ""}) == \
        {"modes_eps_monitor_foo": "", "modes_eps_nev": "3"}
