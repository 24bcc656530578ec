"""Strict command lines: unknown or mistyped options exit 2 (one line); PETSc options given on
the command line reach PETSc under the documented prefixes; every non-figure CLI honours --help
without starting work, and --help lists the energies (parameters, ranges, units) and the unit of
every numeric option. Failures of every scene exit 3 with their diagnosis on stderr."""

from __future__ import annotations

import importlib
import subprocess
import sys
from pathlib import Path

import pytest

from workflows.run import cli, output
from workflows.run.cli import run_cli
from workflows.run.output import read_csv

from tests.sandbox import cli_env

REPO = Path(__file__).resolve().parent.parent
CLIS = ["snap_through", "unfolding", "sphere_inflation", "studies.harmonic_stability", "studies.dynamic_snap", "studies.dome_3d",
        "studies.pcr_methods", "models.paper", "benchmarks.peer_benchmark", "studies.continuation", "studies.cross_scene", "studies.unfolding", "studies.snap_through",
        "studies.stepper_verification", "models.thesis", "benchmarks.bench", "benchmarks.figures_wall", "plot", "studies.atlas", "studies.b26", "studies.b26_branch", "studies.b26_branch_3d"]
SMALL_DOME = ["--specimen", "B22", "--n-thickness", "1", "--n-meridian", "12", "--corner-refinement", "4",
              "--no-fields", "--quiet"]
SMALL_SHELL = ["--n-thickness", "1", "--n-meridian", "16", "--n-support", "2", "--t-end", "0.5",
               "--fields-every", "0", "--quiet"]


def _code(main, argv) -> int:
    try:
        run_cli(main, argv)
    except SystemExit as exc:
        return exc.code
    return 0


def test_every_workflow_with_a_main_is_covered():
    """Every module that runs as a script (`if __name__ == "__main__"`) and every package that
    does (a __main__.py) is in CLIS, and nothing else is."""
    def name(p: Path) -> str:
        parts = p.relative_to(REPO / "workflows").with_suffix("").parts
        return ".".join(parts[:-1] if parts[-1] == "__main__" else parts)

    found = sorted(name(p) for p in (REPO / "workflows").rglob("*.py")
                   if "figures" not in p.parts and (p.name == "__main__.py"
                                                    or '\nif __name__ == "__main__":' in p.read_text()))
    assert found == sorted(CLIS), f"add a new workflow to CLIS in tests/test_cli.py (or drop a removed one): {sorted(set(found) ^ set(CLIS))}"


@pytest.fixture
def no_work(monkeypatch, tmp_path):
    """Any attempt to start work (a result set, a results folder, a scene) fails the test."""
    def refuse(*args, **kwargs):
        raise AssertionError("work was started")

    monkeypatch.setattr(output, "RESULTS", tmp_path / "results")
    monkeypatch.setattr(output.ResultSet, "__init__", refuse)
    monkeypatch.setattr(output, "results_dir", refuse)
    # the CLIs imported first, and the scenes replaced in every module that holds them by name: a
    # module first imported under the stand-in would keep it after the test (and refuse all work)
    for name in CLIS:
        importlib.import_module(f"workflows.{name}")
    for module, cls in (("scenes.dome", "DomeScene"), ("scenes.shell", "ShellScene")):
        real = getattr(importlib.import_module(module), cls)
        for loaded in list(sys.modules.values()):
            if getattr(loaded, cls, None) is real:
                monkeypatch.setattr(loaded, cls, refuse)


@pytest.mark.parametrize("name", CLIS)
def test_help_is_printed_without_starting_work(name, no_work, capsys):
    module = importlib.import_module(f"workflows.{name}")
    assert _code(module.main, ["--help"]) == 0
    out = capsys.readouterr().out
    assert f"workflows.{name}" in out and "Exit codes" in out


@pytest.mark.parametrize("name", CLIS)
def test_every_numeric_option_says_its_unit(name):
    module = importlib.import_module(f"workflows.{name}")
    parser = module.build_parser() if hasattr(module, "build_parser") else module._parser() \
        if hasattr(module, "_parser") else None
    if parser is None:
        return
    for action in parser._actions:
        if action.type in (cli.real, cli.integer) or (action.dest in ("refine", "grids", "h") and action.option_strings):
            assert "[" in (action.help or "") and "]" in action.help, (name, action.dest)


def test_help_lists_the_energies_with_parameters_ranges_and_units(capsys):
    from forms.energies import REGISTRY
    from workflows import snap_through, unfolding

    assert _code(snap_through.main, ["--help"]) == 0
    text = capsys.readouterr().out
    for name in REGISTRY:
        assert f"  {name}: " in text
    assert "mu              [Pa] shear modulus; a finite number > 0" in text
    assert "Jm              [1] limiting value of I1 - 3; a finite number > 0" in text
    assert _code(unfolding.main, ["--help"]) == 0
    assert "[μ0 (the scene's unit of stress)] shear modulus" in capsys.readouterr().out


@pytest.mark.parametrize("module, example, argv", [
    ("examples.bulge", "e.g. c1=0.8 and c2=0.2 with --energy mooney_rivlin",
     ["--energy", "mooney_rivlin", "--energy-param", "c1=0.8", "--energy-param", "c2=0.2"]),
    ("workflows.snap_through", "e.g. alpha=1.3,5.0 with --energy ogden",
     ["--specimen", "B22", "--energy", "ogden", "--energy-param", "alpha=1.3,5.0"]),
])
def test_the_energy_param_example_of_the_help_is_taken(module, example, argv, tmp_path, monkeypatch):
    """--energy-param's example in --help names the energy that takes it (the default one does
    not), and that command line is taken."""
    monkeypatch.setattr(output, "RESULTS", tmp_path / "results")
    m = importlib.import_module(module)
    action = next(a for a in m.build_parser()._actions if "--energy-param" in a.option_strings)
    assert example in action.help
    m.plan(argv)                  # parsed and validated, nothing written


@pytest.mark.parametrize("workflow, argv, name", [
    ("snap_through", ["--specimn", "B18"], "specimn"),
    ("snap_through", ["--step_max", "0.5"], "step_max"),
    ("unfolding", ["--t_end", "3"], "t_end"),
    ("snap_through", ["--spec", "B18"], "spec"),             # no abbreviations
    ("snap_through", ["--specimen", "B22", "stray"], "stray"),
    ("snap_through", ["--specimen", "B22", "-snp_snes_monitor"], "-snp_snes_monitor"),   # unknown PETSc prefix
    ("unfolding", ["-snap_snes_monitor"], "-snap_snes_monitor"),                         # another workflow's
    ("studies.cross_scene", [], "study"),
])
def test_unknown_or_mistyped_options_exit_2_in_one_line(workflow, argv, name, capsys, tmp_path, monkeypatch):
    monkeypatch.setattr(output, "RESULTS", tmp_path / "results")
    module = importlib.import_module(f"workflows.{workflow}")
    assert _code(module.main, argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"parameter '{name}'" in err[0], err
    assert not (tmp_path / "results").exists()


@pytest.mark.parametrize("workflow, argv, name, says", [
    ("snap_through", ["--specimen", "B22", "--specimen", "B18"], "specimen", "--specimen B22, then --specimen B18"),
    ("snap_through", ["--specimen", "B22", "--n-meridian=12", "--n-meridian", "14"], "n_meridian", "then --n-meridian 14"),
    ("snap_through", ["--specimen", "B22", "--quiet", "--no-fields", "--quiet"], "quiet", "given twice"),
    ("unfolding", ["--t-end", "1", "--t-end=2"], "t_end", "--t-end 1, then --t-end 2"),
])
def test_an_option_given_twice_is_one_line_and_exit_2(workflow, argv, name, says, capsys, tmp_path, monkeypatch):
    """argparse keeps the last of an option given twice: --specimen B22 --specimen B18 rewrote the
    canonical B18. The strict parser refuses it, naming it."""
    monkeypatch.setattr(output, "RESULTS", tmp_path / "results")
    module = importlib.import_module(f"workflows.{workflow}")
    assert _code(module.main, argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"parameter '{name}'" in err[0] and says in err[0], err
    assert not (tmp_path / "results").exists()


def test_a_repeatable_option_may_be_given_twice():
    from workflows import snap_through
    from workflows.studies import atlas

    args = snap_through.parse_args(["--specimen", "B22", "--energy-param", "c1=0.8", "--energy-param", "c2=0.2"])
    assert args.energy_param == ["c1=0.8", "c2=0.2"]
    assert atlas.build_parser().parse(["--set", "n_thickness=1", "--set", "n_meridian=10"]).set == \
        ["n_thickness=1", "n_meridian=10"]


def test_a_near_miss_is_suggested(capsys):
    from workflows import snap_through

    assert _code(snap_through.main, ["--specimn", "B18"]) == 2
    assert "did you mean --specimen?" in capsys.readouterr().err


def test_petsc_options_are_split_from_ours_and_classified():
    ours, petsc = cli.split_petsc(["--A", "-inf", "-snap_snes_monitor", "--mu=-3", "-snap_snes_rtol", "1e-6",
                                   "-snap_ksp_view", "-snap_snes_max_it", "-2"])
    assert ours == ["--A", "-inf", "--mu=-3"]
    assert petsc == {"snap_snes_monitor": "", "snap_snes_rtol": "1e-6", "snap_ksp_view": "", "snap_snes_max_it": "-2"}
    assert cli.petsc_identity(petsc) == {"snap_snes_max_it": "-2", "snap_snes_rtol": "1e-6"}


def _subprocess(argv, tmp_path, **env):
    return subprocess.run([sys.executable, "-m", *argv], cwd=REPO, env=cli_env(tmp_path / "results", **env),
                          capture_output=True, text=True, timeout=300)


def test_a_petsc_monitor_on_the_command_line_reaches_petsc(tmp_path):
    r = _subprocess(["workflows.snap_through", *SMALL_DOME, "--stop-depth", "-0.95", "-snap_snes_monitor",
                     "--out", str(tmp_path / "run")], tmp_path)
    assert r.returncode == 0, r.stderr
    assert "SNES Function norm" in r.stdout


def test_a_petsc_option_reaches_every_solver_of_its_prefix(tmp_path):
    """sphere_inflation solves the default mesh, then each refinement with a solver of its own
    (prefixes sphere_, sphere2_ …): -sphere_snes_monitor must reach them all, not the first only."""
    r = _subprocess(["workflows.sphere_inflation", "--refine", "1", "-sphere_snes_monitor",
                     "--out", str(tmp_path / "run")], tmp_path)
    assert r.returncode == 0, r.stderr
    first_mesh = sum(row["newton_its"] + 1 for row in read_csv(tmp_path / "run" / "path.csv"))
    assert r.stdout.count("SNES Function norm") > first_mesh


def test_a_petsc_iteration_limit_takes_the_failure_path(tmp_path):
    """-snap_snes_max_it 1: every attempt gets one Newton iteration, steps are rejected and
    shrink, and the path spends its step budget before its end: exit 3 with the diagnosis."""
    out = tmp_path / "run"
    r = _subprocess(["workflows.snap_through", *SMALL_DOME, "--max-steps", "12", "-snap_snes_max_it", "1",
                     "--out", str(out)], tmp_path)
    assert r.returncode == 3, r.stderr
    err = r.stderr.strip()
    assert err.startswith("solver failure:") and "max_steps" in err and "min det F" in err and str(out) in err
    rows = read_csv(out / "path.csv")
    assert {row["newton_its"] for row in rows} == {1} and sum(row["rejected_attempts"] for row in rows) > 0


@pytest.mark.parametrize("argv, says", [
    (["workflows.snap_through", *SMALL_DOME, "-snap_snes_max_funcs", "1"],
     ["could not continue beyond step", "DIVERGED_FUNCTION_COUNT", "residual history", "min det F"]),
    (["workflows.unfolding", *SMALL_SHELL, "-fwd_snes_max_it", "1"],
     ["forward (static) solve", "p_hat = 0.0002", "min_J=", "residual history", "last_good_state"]),
    (["workflows.unfolding", *SMALL_SHELL, "--dt", "0.01", "-collapse_snes_max_it", "1", "-collapse_snes_rtol", "1e-14"],
     ["step=1", "t=", "min_J=", "residual history", "saved_state"]),
    (["workflows.sphere_inflation", "--refine", "1", "-sphere_snes_max_it", "1"],
     ["step=1", "p=", "P_max", "min_J=", "residual history", "last_good_state"]),
    # a PETSc error inside the solve (asked for, not bad input): a failed solve too, not a traceback
    (["workflows.unfolding", *SMALL_SHELL, "-fwd_snes_max_it", "1", "-fwd_snes_error_if_not_converged"],
     ["forward (static) solve", "PETSc error: SNESSolve has not converged", "min_J=", "residual history"]),
])
def test_every_scene_failure_exits_3_with_its_diagnosis_on_stderr(argv, says, tmp_path):
    r = _subprocess([*argv, "--out", str(tmp_path / "run")], tmp_path)
    assert r.returncode == 3, r.stderr
    assert r.stderr.startswith("solver failure:")
    for word in says:
        assert word in r.stderr, (word, r.stderr)


def test_a_petsc_value_petsc_cannot_take_is_one_line_and_exit_2(tmp_path):
    r = _subprocess(["workflows.snap_through", *SMALL_DOME, "-snap_snes_type", "foo", "--out", str(tmp_path / "run")],
                    tmp_path)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "-snap_snes_type foo" in r.stderr and not (tmp_path / "run").exists()


def test_a_petsc_value_petsc_cannot_take_in_petsc_options_is_one_line_and_exit_2(tmp_path):
    """The same check for PETSC_OPTIONS, which PETSc reads itself: not a traceback from the first
    solve with a half-made result set left behind."""
    out = tmp_path / "run"
    r = _subprocess(["workflows.snap_through", *SMALL_DOME, "--out", str(out)], tmp_path,
                    PETSC_OPTIONS="-snap_snes_type foo")
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "Option left" not in r.stdout + r.stderr, r.stdout      # (PETSc prints it on stdout)
    assert "-snap_snes_type foo" in r.stderr and "PETSC_OPTIONS" in r.stderr
    assert not out.exists() and not list(tmp_path.glob(".*partial*"))


@pytest.mark.parametrize("argv, given, says", [
    # superlu takes the option alone, but not the path follower's Cholesky (its defaults, written
    # only when the follower is built): a traceback from the first factorisation before
    (["workflows.snap_through", *SMALL_DOME], "-snap_k_pc_factor_mat_solver_type superlu",
     "superlu does not support factorization type CHOLESKY"),
    (["workflows.snap_through", *SMALL_DOME], "-snap_k_pc_factor_mat_solver_type petsc", "a factorisation by mumps"),
    (["examples.bulge", "--quiet"], "-bulge_k_pc_factor_mat_solver_type superlu", "CHOLESKY"),
    (["workflows.sphere_inflation", "--refine", "1"], "-sphere_pc_factor_mat_solver_type foo", "solver type foo"),
    (["workflows.unfolding", *SMALL_SHELL], "-collapse_pc_factor_mat_solver_type foo", "solver type foo"),
    (["workflows.unfolding", *SMALL_SHELL], "-modes_st_mat_mumps_icntl_7 abc", "abc has no integer value"),
    (["workflows.studies.harmonic_stability"], "-hpath_k_pc_factor_mat_solver_type superlu", "CHOLESKY"),
    (["workflows.studies.dynamic_snap"], "-dynsnap_qs_k_pc_factor_mat_solver_type superlu", "CHOLESKY"),
    (["workflows.studies.dynamic_snap"], "-dynsnap_modes_st_pc_factor_mat_solver_type foo", "solver type foo"),
    # the harmonic Hessians' shift-and-invert counts unstable modes from MUMPS' pivots; each case's stepper
    (["workflows.studies.harmonic_stability"], "-hstab_st_pc_factor_mat_solver_type superlu", "CHOLESKY"),
    (["workflows.studies.harmonic_stability"], "-hstab_st_pc_factor_mat_solver_type petsc", "a factorisation by mumps"),
    (["workflows.studies.dynamic_snap"], "-dynsnap_pump_pc_factor_mat_solver_type foo", "solver type foo"),
])
def test_a_factorisation_option_the_solvers_factorisation_cannot_take_is_one_line_and_exit_2(argv, given, says,
                                                                                            tmp_path):
    out = tmp_path / "run"
    r = _subprocess([*argv, *given.split(), "--out", str(out)], tmp_path)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert given in r.stderr and says in r.stderr, r.stderr
    assert "Option left" not in r.stdout + r.stderr, r.stdout
    assert not out.exists() and not list(tmp_path.glob(".*partial*"))


def test_a_factorisation_option_that_works_still_runs_and_a_misspelt_name_is_left_to_petsc(tmp_path):
    r = _subprocess(["workflows.snap_through", *SMALL_DOME, "--stop-depth", "-0.95", "-snap_k_pc_factor_mat_solver_type",
                     "mumps", "-snap_k_pc_factr_typo", "superlu", "--out", str(tmp_path / "run")], tmp_path)
    assert r.returncode == 0, r.stderr
    assert "Option left: name:-snap_k_pc_factr_typo value: superlu" in r.stdout      # PETSc's own report, at exit


def test_the_factorisation_check_uses_the_solvers_defaults_and_leaves_only_the_users_options():
    """The check tries the user's options over the defaults the solver will write (superlu fails with
    a Cholesky, not with an LU), and takes those defaults out again: the solver writes them itself."""
    from petsc4py import PETSc

    db = PETSc.Options()
    given = {"tstk_pc_factor_mat_solver_type": "superlu"}
    try:
        with pytest.raises(cli.ParameterError, match="tstk_pc_factor_mat_solver_type superlu.*CHOLESKY"):
            cli.apply_petsc_options(given, [("tstk_", {"ksp_type": "preonly", "pc_type": "cholesky"}, None)])
        cli.apply_petsc_options(given, [("tstk_", {"ksp_type": "preonly", "pc_type": "lu"}, None)])
        assert db.getString("tstk_pc_factor_mat_solver_type") == "superlu"
        assert not db.hasName("tstk_pc_type") and not db.hasName("tstk_ksp_type")
    finally:
        db.delValue("tstk_pc_factor_mat_solver_type")


def _example(f):
    """A value for declared field f that differs from its default and passes its checks alone."""
    if f.metadata["choices"]:
        return next(c for c in f.metadata["choices"] if c != f.default)
    return {"int": 3, "bool": True}.get(cli._base_kind(f))


def _parsed(module: str, argv: list[str]) -> list:
    """The parameter dataclasses a CLI builds from argv (nothing run)."""
    mod = importlib.import_module(f"workflows.{module}")
    if module == "snap_through":
        return [mod.params_from_args(mod.parse_args(argv))]
    if module == "unfolding":
        return list(mod._parse(argv)[1:3])
    return [mod._parse(argv)[1]]


@pytest.mark.parametrize("module, base", [("snap_through", ["--specimen", "B22"]), ("unfolding", []),
                                          ("sphere_inflation", [])])
def test_every_declared_parameter_is_an_option_that_reaches_its_dataclass(module, base):
    """One place per parameter: each field declared in a CLI's dataclasses (parameters.declare)
    is one of its options, and the value given there is the value the run's dataclass holds."""
    from parameters.declare import declared

    help_text = importlib.import_module(f"workflows.{module}").build_parser().format_help()
    for instance in _parsed(module, base):
        for f in declared(type(instance)):
            flag = "--" + f.name.replace("_", "-")
            assert flag + " " in help_text or flag + "\n" in help_text, flag
            value = _example(f)
            if value is None or f.name in ("cell", "ring_support", "pressure_element", "error_norm", "scheme",
                                           "energy", "degree"):
                continue     # (a number's admissible values depend on the others; these choices need others too)
            argv = base + ([flag] if value is True else [flag, str(value)])
            got = next(getattr(p, f.name) for p in _parsed(module, argv) if isinstance(p, type(instance)))
            assert got == value, flag


def test_a_mesh_gmsh_cannot_make_of_one_cell_kind_is_one_line_and_exit_2(tmp_path):
    """Quadrilaterals on a coarse meridian: gmsh's recombination leaves triangles, which dolfinx's
    gmshio does not take (an assertion and a traceback before). The refusal comes after the
    result set was opened, and its empty staging folder goes with it."""
    out = tmp_path / "q8"
    r = _subprocess(["workflows.snap_through", "--specimen", "B22", "--cell", "quadrilateral", "--n-meridian", "8",
                     "--no-fields", "--out", str(out)], tmp_path)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "parameter 'cell'" in r.stderr and "Triangle" in r.stderr and "--cell triangle" in r.stderr
    assert not out.exists() and not (tmp_path / ".q8.partial").exists()


def test_a_refusal_with_petsc_options_set_is_still_one_line(tmp_path):
    """PETSc warns at exit about options no solver read ("Option left … spelling mistake"); a
    refused run read none, so its one-line refusal must not be followed by that warning."""
    r = _subprocess(["workflows.snap_through", *SMALL_DOME, "--mu", "-1"], tmp_path, PETSC_OPTIONS="-snap_snes_max_it 3")
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "Option left" not in r.stdout + r.stderr, r.stdout      # (PETSc prints it on stdout)


def test_pcr_methods_quiet_drops_the_progress_lines_and_is_the_same_case(tmp_path, monkeypatch, capsys):
    """--quiet (as the other studies') drops the progress lines (the warm-up, each P_ref, a line
    per run) and keeps the table of results; it changes no number, so it is the same case (the
    Makefile's run with --quiet keeps the committed folder). The runs are stood in for: only what
    is printed is looked at."""
    from workflows.studies import pcr_methods as pm

    assert pm.identity_for(["--quiet"]) == pm.identity_for([])
    monkeypatch.setattr(output, "RESULTS", tmp_path / "results")
    monkeypatch.delenv("SOFTSHELL_CONTAINER", raising=False)
    method = pm.methods("B22")[0]
    monkeypatch.setattr(pm, "methods", lambda case: [method])
    monkeypatch.setattr(pm, "warm_up", lambda method_lists, out, comm: {pm._form_key(method.fields): 0.1})
    monkeypatch.setattr(pm, "reference", lambda case, out, comm: (4.0, "stood in"))
    row = {**dict.fromkeys(pm.COLUMNS, ""), "specimen": "B22", "family": method.family, "label": method.label,
           "p_cr_kPa": 4.1, "rel_error": 0.025, "wall_s": 0.5, "cpu_s": 0.4, "status": "complete"}
    monkeypatch.setattr(pm, "measure", lambda case, m, p_ref, out, comm, repeats=1: dict(row))
    printed = {}
    for quiet in (False, True):
        argv = ["--specimens", "B22", "--out", str(tmp_path / f"quiet_{quiet}"), *(["--quiet"] if quiet else [])]
        assert _code(pm.main, argv) == 0
        printed[quiet] = capsys.readouterr().out
    progress = ["pcr_methods: warming up", "B22: P_ref = 4.00000 kPa", f"  {method.label}"]
    assert all(line in printed[False] for line in progress)
    assert not any(line in printed[True] for line in progress), printed[True]
    quiet = printed[True].strip().splitlines()        # the table, the P_ref of each specimen, the total
    assert quiet[0].startswith("| specimen |") and f"| B22 | {method.label} |" in printed[True]
    assert "P_ref B22 = 4.00000 kPa (stood in)" in quiet and quiet[-1].endswith(str(tmp_path / "quiet_True"))


def test_the_unfoldings_quiet_line_has_every_headline_it_measured_and_the_folder(tmp_path):
    """--quiet prints one line: the collapse times, the rim's half time, T1, the steps and where
    the run is (what `make figures` shows of each run; it used to drop the half time, T1 and the
    folder)."""
    out = tmp_path / "run"
    r = _subprocess(["workflows.unfolding", *SMALL_SHELL, "--out", str(out)], tmp_path)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.strip().splitlines()
    assert len(lines) == 1, r.stdout
    for part in ("t*_polar = ", "t*_radial = ", "rim half time ", "T1 = ", "rejected)", f"→ {out}"):
        assert part in lines[0], (part, lines[0])
