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


@pytest.fixture
def petsc_db():
    """PETSc's options database, with the options a test gave taken out again."""
    from petsc4py import PETSc

    db = PETSc.Options()
    before = set(db.getAll())
    yield db
    for name in set(db.getAll()) - before:
        db.delValue(name)


@pytest.mark.parametrize("name, needs", [("tval_snes_rtol", "a number"), ("tval_snes_max_it", "a number"),
                                         ("tval_snes_atol", "a number"), ("tval_ksp_rtol", "a number"),
                                         ("tval_snes_norm_schedule", "one of its choices")])
def test_an_option_petsc_reads_as_a_number_or_a_choice_is_refused_without_a_value(name, needs, petsc_db):
    """PETSc takes -snes_rtol without a value, and ignores it (PetscOptionsGetReal: "not set"): the
    user asked for something that does not happen, and a solver that reads the option back fails."""
    with pytest.raises(cli.ParameterError) as err:
        cli.apply_petsc_options({name: ""})
    assert err.value.name == f"-{name}" and needs in err.value.allowed


def test_a_number_without_a_value_under_a_factorisation_is_refused(petsc_db):
    from solvers.continuation import PathFollower

    with pytest.raises(cli.ParameterError, match="tvalf_k_mat_mumps_icntl_14.*a number"):
        cli.apply_petsc_options({"tvalf_k_mat_mumps_icntl_14": ""}, [PathFollower.factorisation("tvalf_")])


@pytest.mark.parametrize("name", ["tflag_snes_monitor", "tflag_snes_converged_reason", "tflag_snes_error_if_not_converged",
                                  "tflag_ksp_monitor_true_residual", "tflag_snes_view"])
def test_a_flag_or_a_viewer_without_a_value_is_taken(name, petsc_db):
    cli.apply_petsc_options({name: ""})
    assert petsc_db.hasName(name)


def _subprocess(argv, tmp_path, **env):
    import subprocess
    import sys

    from tests.sandbox import cli_env

    return subprocess.run([sys.executable, "-m", *argv], cwd=REPO, env=cli_env(tmp_path / "results", **env),
                          capture_output=True, text=True, timeout=300)


def _refused_in_one_line(r, tmp_path, *says):
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    for word in says:
        assert word in r.stderr, r.stderr
    assert "Option left" not in r.stdout + r.stderr, r.stdout      # (PETSc prints it on stdout)
    assert not any(p for p in tmp_path.rglob("*") if p.name != "results"), list(tmp_path.rglob("*"))


@pytest.mark.parametrize("out", [False, True])
def test_a_petsc_number_without_a_value_is_one_line_and_exit_2_and_writes_nothing(out, tmp_path):
    """-snap_snes_rtol alone: a KeyError from the path follower (it reads its tolerances back from
    the options database), exit 1 and a hidden .partial staging folder before."""
    from tests.test_cli import SMALL_DOME

    argv = ["workflows.snap_through", *SMALL_DOME, "-snap_snes_rtol", *(["--out", str(tmp_path / "run")] if out else [])]
    _refused_in_one_line(_subprocess(argv, tmp_path), tmp_path, "parameter '-snap_snes_rtol'", "a number")


def test_a_petsc_number_without_a_value_in_petsc_options_is_refused_too(tmp_path):
    from tests.test_cli import SMALL_DOME

    r = _subprocess(["workflows.snap_through", *SMALL_DOME, "--out", str(tmp_path / "run")], tmp_path,
                    PETSC_OPTIONS="-snap_snes_max_it")
    _refused_in_one_line(r, tmp_path, "parameter '-snap_snes_max_it'", "PETSC_OPTIONS")


@pytest.mark.parametrize("given, says", [("-modes_eps_nev nan", "no integer value"), ("-modes_eps_nev 0", "nev"),
                                         ("-modes_eps_type foo", "EPS type"), ("-modes_st_type foo", "ST type"),
                                         ("-modes_eps_target", "a number")])
def test_a_slepc_option_slepc_cannot_take_is_one_line_and_exit_2_and_writes_nothing(given, says, tmp_path):
    """The natural modes' EPS options (SLEPc): a 30-line SLEPc traceback from the modes' solve, exit
    1 and an empty staging folder before; now tried on a throw-away EPS before any work."""
    from tests.test_cli import SMALL_SHELL

    r = _subprocess(["workflows.unfolding", *SMALL_SHELL, *given.split(), "--out", str(tmp_path / "run")], tmp_path)
    _refused_in_one_line(r, tmp_path, given.split()[0], says)


@pytest.mark.parametrize("given", [{"tslepc_eps_nev": "3"}, {"tslepc_eps_monitor": ""},
                                   {"tslepc_st_ksp_type": "preonly", "tslepc_eps_target": "0.5"}])
def test_slepc_options_slepc_takes_pass_the_check(given, petsc_db):
    cli.apply_petsc_options(given)
    assert all(petsc_db.hasName(k) for k in given)


def test_a_plain_resume_leaves_no_option_unused(tmp_path):
    """A --resume of a finished path (tests.test_resume's small run) restores the path follower and
    ends there, without a factorisation of K: PETSc ended it with "Option left:
    -snap_k_mat_mumps_icntl_13 … source: code", an option the follower wrote itself and only MUMPS
    reads. (A misspelt option of the user's is still reported: tests.test_cli's
    test_a_factorisation_option_that_works_still_runs_and_a_misspelt_name_is_left_to_petsc.)"""
    from tests.test_resume import SNAP, _run

    out = tmp_path / "case"
    short = SNAP + ["--stop-depth", "-0.9"]
    assert _run(short, out).returncode == 0
    r = _run(short, out, "--resume")
    assert r.returncode == 0, r.stderr
    assert "Option left" not in r.stdout + r.stderr and "WARNING" not in r.stdout, r.stdout


def test_the_readmes_petsc_example_changes_what_the_run_computes(tmp_path, monkeypatch, petsc_db):
    """README, "PETSc options": its snap_through example makes another case, so what it asks for
    must take effect. -snap_snes_rtol 1e-10 did not (the follower converges on an absolute
    tolerance and sets snes_rtol 0: a smaller rtol never delays SNES's stop), and made a variant
    folder of the very same path. (The two runs in this process: the example's second, its options
    then taken out of PETSc's database again.)"""
    import json
    import shlex

    from workflows import snap_through

    line = next(line for line in (REPO / "README.md").read_text().splitlines()
                if "-m workflows.snap_through" in line and " -snap_" in line)
    module, *argv = shlex.split(line.split("python3 -m ", 1)[1])
    ours, petsc = cli.split_petsc(argv)
    assert module == "workflows.snap_through" and cli.petsc_identity(petsc), line     # another case
    monkeypatch.setattr(output, "RESULTS", tmp_path / "results")
    monkeypatch.delenv("SOFTSHELL_CONTAINER", raising=False)
    summaries = []
    for name, extra in (("plain", []), ("example", [w for k, v in petsc.items() for w in (f"-{k}", v) if w])):
        try:
            cli.run_cli(snap_through.main, [*ours, *extra, "--no-fields", "--quiet", "--out", str(tmp_path / name)])
        except SystemExit as exc:
            assert exc.code == 0, name
        summaries.append(json.loads((tmp_path / name / "summary.json").read_text()))
    plain, example = summaries
    assert example["newton_its"] != plain["newton_its"], (plain["newton_its"], example["newton_its"])
    assert example["p_cr_kPa"] == pytest.approx(plain["p_cr_kPa"], rel=1e-6)
