"""Run identity: every parameter that can change a number enters the fingerprint; the canonical
folder of a case is written only by its canonical parameters (the Makefile's runs keep their
paths); any other run gets a folder of its own. Nothing here meshes or solves."""

from __future__ import annotations

import importlib
import re
import shlex
from dataclasses import fields
from pathlib import Path

import pytest

from parameters import ParameterError
from scenes.dome import DomeParams, check_specimen
from scenes.shell import ShellParams
from workflows.run import output
from workflows.run.cases import CANONICAL, canonical_identities, folder_for
from workflows.run.identity import RunIdentity, first_difference, readable_name
from workflows.snap_through import plan as snap_plan
from workflows.unfolding import CollapseSettings, plan as unfold_plan

REPO = Path(__file__).resolve().parent.parent
SNAP = output.RESULTS / "snap_through"


@pytest.fixture(autouse=True)
def _results_in_repo(monkeypatch):
    """Resolve folders against the repository's results/ (planning writes nothing)."""
    monkeypatch.setattr(output, "RESULTS", REPO / "results")


def _makefile_runs() -> list[tuple[str, list[str], Path]]:
    """(workflow, argv, folder) of every Makefile rule that runs a workflow into a folder."""
    text = (REPO / "Makefile").read_text().replace("\\\n", " ")
    var = dict(re.findall(r"^(\w+) :?= (.*)$", text, re.M))
    ring = var["RING_MESH"]

    def expand(s: str) -> str:
        for _ in range(5):
            s = re.sub(r"\$\((\w+)\)", lambda m: var.get(m.group(1), m.group(0)), s)
        return s

    runs = []
    snap_args = {k[len("SNAP_ARGS_"):]: v for k, v in var.items() if k.startswith("SNAP_ARGS_")}
    for s in ("B18", "B22", "B26"):       # the two $(foreach …) lines
        snap_args[f"{s}_ring"] = f"--specimen {s} --ring {ring} --no-fields"
        snap_args[f"{s}_ring_sandwich"] = f"--specimen {s} --ring --ring-support sandwich {ring} --no-fields"
    for case, args in snap_args.items():
        runs.append(("snap_through", shlex.split(expand(args)), REPO / "results" / "snap_through" / case))
    for target, module, args in re.findall(r"^(\$\(\w+\)/[\w/.]+): [^\n]*\n\t\$\(PY\) -m workflows\.([\w.]+)([^\n]*)$",
                                           text, re.M):
        if module not in CANONICAL:
            continue
        path = REPO / expand(target)
        folder = path.parent if path.suffix != ".json" or path.parent.name != "benchmarks" else path.with_suffix("")
        runs.append((module, shlex.split(expand(args).split("$(")[0]), folder))    # (no $(if …) knobs)
    return runs


def test_the_makefile_runs_are_the_canonical_cases_and_keep_their_paths():
    runs = _makefile_runs()
    assert {wf for wf, _, _ in runs} == set(CANONICAL)       # every registered workflow is run by make
    assert len([r for r in runs if r[0] == "snap_through"]) == 12
    for workflow, argv, folder in runs:
        module = importlib.import_module(f"workflows.{workflow}")
        found = folder_for(workflow, module.identity_for(argv))
        assert found.canonical, (workflow, argv)
        assert found.path == folder, (workflow, argv, found.path)


@pytest.mark.parametrize("argv, differs", [
    (["--specimen", "B22", "--mu", "30e3", "--n-thickness", "1"], "mu30000"),
    (["--specimen", "B22", "--energy", "ogden", "--energy-param", "alpha=1.3,5"], "alpha1.3-5"),
    (["--specimen", "B22", "--degree", "3", "--pressure-element", "continuous"], "degree3"),
    (["--specimen", "B22", "--step-max", "0.2"], "step_max0.2"),
    (["--specimen", "B22", "--stop-depth", "0.1"], "stop_depth0.1"),
    (["--specimen", "B22", "--cell", "quadrilateral", "--corner-refinement", "1"], "cell"),
    (["--specimen", "B22", "-snap_snes_rtol", "1e-6"], "snap_snes_rtol"),
    (["--specimen", "B22", "--field-format", "vtx"], "vtx"),
])
def test_a_variant_never_writes_the_canonical_folder(argv, differs):
    p = snap_plan(argv)
    assert not p.folder.canonical and p.folder.path.parent == SNAP.resolve().parent / "snap_through"
    assert p.folder.name.startswith("B22_") and differs in p.folder.name
    assert p.folder.name.endswith(p.identity.short)


def test_petsc_options_from_the_environment_make_another_case(monkeypatch):
    """PETSC_OPTIONS reach PETSc as the command line's do: a number-changing one there makes the
    run another case, never the canonical one (whose identity is its Makefile command line alone,
    whatever the environment of the process that computes it), and the run's recorded command
    says so; a monitor there does not."""
    from workflows.run import cases
    from workflows.run.provenance import command_line

    monkeypatch.setattr(cases, "_IDENTITIES", {})        # computed afresh, inside this environment
    monkeypatch.setenv("PETSC_OPTIONS", "-fwd_snes_rtol 1e-1 -fwd_snes_atol 1e-20")
    p = unfold_plan(["--support", "clamped"])
    assert not p.folder.canonical and "fwd_snes_rtol" in p.folder.name
    assert p.identity.parameters["petsc"] == {"fwd_snes_atol": "1e-20", "fwd_snes_rtol": "1e-1"}
    assert command_line(["x", "--support", "clamped"]).startswith("PETSC_OPTIONS='-fwd_snes_rtol 1e-1 ")
    monkeypatch.setenv("PETSC_OPTIONS", "-collapse_snes_monitor")
    assert unfold_plan(["--support", "clamped"]).folder.canonical


def test_the_field_format_decides_the_folder_only_where_fields_are_written():
    """The report's renders read the canonical folders' VTK fields: a run in another format (other
    files) gets its own folder; the default format, or no fields at all, keeps the canonical one."""
    assert snap_plan(["--specimen", "B22", "--field-format", "vtk"]).folder.canonical
    assert snap_plan(["--specimen", "B26", "--control", "pressure", "--no-fields", "--field-format", "xdmf"]).folder.canonical
    assert unfold_plan(["--frames", "100", "--field-format", "vtk"]).folder.canonical
    xdmf = unfold_plan(["--frames", "100", "--field-format", "xdmf"]).folder
    assert not xdmf.canonical and "xdmf" in xdmf.name
    assert unfold_plan(["--frames", "100", "--fields-every", "0", "--field-format", "vtx"]).identity == \
        unfold_plan(["--frames", "100", "--fields-every", "0"]).identity


def test_two_yeoh_or_ogden_runs_with_other_parameters_get_two_folders():
    a = snap_plan(["--specimen", "B22", "--energy", "ogden", "--energy-param", "alpha=1.3,5"]).folder
    b = snap_plan(["--specimen", "B22", "--energy", "ogden", "--energy-param", "alpha=1.3,6"]).folder
    assert a.path != b.path


def test_monitors_and_spelling_do_not_make_another_case():
    base = snap_plan(["--specimen", "B22"]).identity
    for argv in (["--specimen", "B22", "-snap_snes_monitor"], ["--A", "22", "--B", "22.0", "--t", "3.5", "--theta", "65"],
                 ["--specimen", "B22", "--n-thickness", "2", "--mu", "4.8e4", "--quiet"]):
        assert snap_plan(argv).identity == base, argv


def test_numbers_are_compared_exactly_not_rounded():
    a = unfold_plan(["--frames", "100", "--nu", "0.4999999"]).folder
    assert not a.canonical and "nu0.4999999" in a.name      # `:g` used to turn it into "0.5"
    assert unfold_plan(["--frames", "100", "--nu", "0.49"]).folder.canonical


def test_every_field_of_the_parameter_sets_enters_the_fingerprint():
    """Changing any one field of DomeParams, ShellParams or CollapseSettings changes the identity."""
    from workflows.snap_through import dome_identity
    from workflows.unfolding import shell_identity

    base_d = dome_identity(DomeParams())
    for f in fields(DomeParams):
        assert f.name in base_d.parameters["dome"]
    base_u = shell_identity(ShellParams(), CollapseSettings())
    for f in fields(ShellParams):
        assert f.name in base_u.parameters["shell"]
    for f in fields(CollapseSettings):
        assert f.name in base_u.parameters["collapse"]
    assert dome_identity(DomeParams(mu=30e3)) != base_d
    assert shell_identity(ShellParams(rho=2.0), CollapseSettings()) != base_u
    assert shell_identity(ShellParams(theta_s=0.1), CollapseSettings()) != base_u
    assert shell_identity(ShellParams(), CollapseSettings(scheme="newmark")) != base_u


def test_out_may_name_a_canonical_folder_only_for_its_own_parameters():
    with pytest.raises(ParameterError) as info:
        snap_plan(["--specimen", "B22", "--mu", "30e3", "--out", str(REPO / "results" / "snap_through" / "B22")])
    assert info.value.name == "out" and "dome.mu" in str(info.value) and "B22" in str(info.value)
    assert snap_plan(["--specimen", "B22", "--out", str(REPO / "results" / "snap_through" / "B22")]).folder.canonical


def test_out_never_replaces_another_runs_results_or_foreign_files(tmp_path):
    """A commit replaces its folder whole: --out may name a new or empty folder, or one holding
    a run of the same parameters (a rerun); one holding another run's results is refused naming
    the first parameter that differs, one holding other files is refused too; a --resume is left
    to its checkpoint's own check."""
    import json

    a = RunIdentity("snap_through", {"dome": {"n_meridian": 12.0}})
    b = RunIdentity("snap_through", {"dome": {"n_meridian": 14.0}})
    held = tmp_path / "run"
    held.mkdir()
    (held / "manifest.json").write_text(json.dumps({"fingerprint": a.fingerprint}))
    (held / "meta.json").write_text(json.dumps({"identity": a.as_dict()}))
    assert not folder_for("snap_through", a, held).canonical                      # the same run again
    with pytest.raises(ParameterError, match=r"dome.n_meridian = 12.0 \(this run has dome.n_meridian = 14.0\)"):
        folder_for("snap_through", b, held)
    assert folder_for("snap_through", b, held, resume=True).path == held
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("my own")
    with pytest.raises(ParameterError, match="not a result set"):
        folder_for("snap_through", a, foreign)
    (tmp_path / "empty").mkdir()
    assert folder_for("snap_through", a, tmp_path / "empty").path == tmp_path / "empty"
    assert folder_for("snap_through", a, tmp_path / "new").path == tmp_path / "new"


def test_out_is_neither_inside_nor_around_another_result_set(tmp_path):
    """A result set's rerun replaces its folder whole: --out inside one is refused, and so is a
    folder holding another result set below it (a rerun into it would delete that one)."""
    import json

    a = RunIdentity("snap_through", {"dome": {"n_meridian": 12.0}})
    outer = tmp_path / "r1"
    outer.mkdir()
    (outer / "manifest.json").write_text(json.dumps({"fingerprint": a.fingerprint}))
    with pytest.raises(ParameterError, match="outside any result set"):
        folder_for("snap_through", a, outer / "sub")
    (outer / "sub").mkdir()
    (outer / "sub" / "manifest.json").write_text(json.dumps({"fingerprint": "0" * 64}))
    with pytest.raises(ParameterError, match="holds no other result set"):
        folder_for("snap_through", a, outer)


def test_the_python_run_gets_the_command_lines_folder_checks(tmp_path):
    """workflows.snap_through.run(params, out=…) refuses a canonical folder with other parameters,
    as --out does (before any mesh is built or anything written)."""
    from workflows.snap_through import run

    with pytest.raises(ParameterError, match="canonical folder of case B22"):
        run(DomeParams(**check_specimen("B22"), mu=30e3), out=SNAP.resolve() / "B22", quiet=True)


def test_first_difference_names_the_parameter():
    assert first_difference({"dome": {"mu": 1.0, "A": 2}}, {"dome": {"mu": 1.0, "A": 3.0}}) == ("dome.A", 2.0, 3.0)
    assert first_difference({"a": [1, 2]}, {"a": [1.0, 2.0]}) is None


def test_readable_names_are_short_and_safe():
    cases = canonical_identities("snap_through")
    ident = RunIdentity("snap_through", {**cases["B22"].parameters,
                                         "dome": {**cases["B22"].parameters["dome"], "mu": 1e-3, "A": 9.5,
                                                  "energy": "a/b c", "theta": 40.0, "t": 1.0}})
    name = readable_name(ident, cases)
    assert re.fullmatch(r"[A-Za-z0-9._+-]+", name) and len(name) < 120 and name.endswith(ident.short)


def test_the_readme_parameter_file_is_the_readme_command_line():
    """examples/my_dome.toml (README, "Run one scene") asks for the same run as the command line
    beside it, and the command line wins over the file."""
    line = ["--A", "22", "--B", "20", "--t", "3", "--theta", "60", "--energy", "mooney_rivlin",
            "--energy-param", "c1=0.8", "--energy-param", "c2=0.2"]
    from_file = snap_plan(["--params", str(REPO / "examples" / "my_dome.toml")])
    assert from_file.identity == snap_plan(line).identity
    assert snap_plan(["--params", str(REPO / "examples" / "my_dome.toml"), "--t", "2.5"]).params.t == 2.5


def test_the_committed_canonical_results_are_the_cli_runs():
    """Each canonical folder under results/ was written by the command line its case names: its
    meta.json's fingerprint is the one that command computes now. A default that moves (e.g. the
    dome's stop_depth: checked to fail) or an identity entry added for every run fails here, before
    a user's rerun of a report case lands beside its folder instead of in it (making VTK the
    default field format moved none: the default format has no entry)."""
    import json

    for workflow, (base, cases) in CANONICAL.items():
        identities = canonical_identities(workflow)
        for case in cases:
            meta = json.loads((REPO / "results" / Path(*base) / case / "meta.json").read_text())
            assert meta["identity"]["fingerprint"] == identities[case].fingerprint, (workflow, case)
