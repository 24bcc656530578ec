"""The Makefile's dependencies are the code's imports (container/make-deps): every rule that runs a
module lists that module's closure, and the closure holds every repository module the module
really loads."""

from __future__ import annotations

import importlib.machinery
import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent


def _make_deps():
    loader = importlib.machinery.SourceFileLoader("make_deps", str(REPO / "container" / "make-deps"))
    spec = importlib.util.spec_from_loader("make_deps", loader)
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module


# committed results remade only on request (`make unfolding-reference`): their rules name no code,
# so that a change of the code does not make `make figures` rebuild them; what reads them does
FROZEN = {"$(UNF)/reference/reference.json": "unfolding-reference", "$(UNF)/history/study.csv": "unfolding-reference"}


def _rules():
    """(targets, prerequisites, the modules its recipe runs) of every Makefile rule whose recipe
    runs one."""
    lines = (REPO / "Makefile").read_text().split("\n")
    out = []
    for k, head in enumerate(lines):
        m = re.match(r"^([^\t#=][^=]*?)&?:(?:\s(.*))?$", head)
        if not m or "=" in m.group(1) or (m.group(2) is None and m.group(1) not in FROZEN):
            continue     # (a rule without prerequisites is a command, e.g. `examples:`, unless FROZEN)
        recipe = []
        for line in lines[k + 1:]:
            if not line.startswith("\t"):
                break
            recipe += re.findall(r"(?:python3|\$\(PY\)) -m (workflows\.[\w.]+)", line)
        if recipe:
            out.append((m.group(1).split(), (m.group(2) or "").split(), recipe))
    return out


def test_every_rule_that_runs_a_module_depends_on_its_imports_and_lists_no_code_by_hand():
    rules = _rules()
    assert len(rules) > 40
    for targets, prereqs, modules in rules:
        assert len(set(modules)) == 1, f"a rule runs one module, so that its prerequisites are its imports: {modules}"
        if set(targets) <= set(FROZEN):
            assert not [p for p in prereqs if "DEPS_" in p or p.endswith(".py")], (targets, prereqs)
            continue
        assert f"$(DEPS_{modules[0]})" in prereqs, modules[0]
        assert not [p for p in prereqs if p.endswith(".py")], (modules[0], prereqs)
    assert {t for targets, _, _ in rules for t in targets} >= set(FROZEN)


def _dry_run(*args: str) -> str:
    return subprocess.run(["make", "--no-print-directory", "-n", *args], cwd=REPO, capture_output=True, text=True,
                          check=True).stdout


def test_a_remade_reference_remakes_what_reads_it_and_a_code_change_does_not_remake_the_reference():
    """The unfolding's reference and history (FROZEN): newer, they remake the convergence and
    fidelity studies, the summary and the speed–accuracy figure; a change of the unfolding's code
    remakes the studies but not them; `make unfolding-reference` remakes both."""
    ref, history = "results/unfolding/reference/reference.json", "results/unfolding/history/study.csv"
    after_reference = _dry_run("-W", ref, "results/unfolding/summary.json", "results/studies/fidelity/study.csv")
    for step in ("workflows.studies.unfolding convergence", "workflows.studies.unfolding summary",
                 "workflows.studies.cross_scene fidelity"):
        assert step in after_reference, step
    assert "study_pareto" in _dry_run("-W", history, "results/studies/pareto.png")
    after_code = _dry_run("-W", "workflows/studies/unfolding.py", "results/unfolding/summary.json", history)
    assert "workflows.studies.unfolding convergence" in after_code
    assert "workflows.studies.unfolding reference" not in after_code
    assert "workflows.studies.unfolding history" not in after_code
    forced = _dry_run("unfolding-reference")
    assert f"-B {ref} {history}" in forced


@pytest.mark.parametrize("module", ["workflows.snap_through", "workflows.unfolding", "workflows.figures.snap_table",
                                    "workflows.studies.continuation"])
def test_the_closure_holds_every_repository_module_the_module_loads(module):
    deps = _make_deps()
    closure = {str(p.relative_to(REPO)) for p in deps.closure(module)}
    code = (f"import sys, {module}; print('\\n'.join(sorted(getattr(m, '__file__', '') or '' "
            f"for m in list(sys.modules.values()))))")
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, check=True).stdout
    loaded = {str(Path(f).resolve().relative_to(REPO)) for f in out.split("\n")
              if f and Path(f).resolve().is_relative_to(REPO) and "tests" not in Path(f).parts}
    assert loaded and loaded <= closure, sorted(loaded - closure)


def test_a_figure_group_depends_on_every_script_it_draws():
    """A rule that draws a group of figures in one process (workflows.figures.batch) lists the
    imports of each figure script it runs, and every figure script that writes under results/ is
    drawn by some rule."""
    lines = (REPO / "Makefile").read_text().split("\n")
    drawn = set()
    for k, line in enumerate(lines):
        m = re.search(r"-m workflows\.figures\.batch (.*)$", line)
        if not m or not line.startswith("\t") or lines[k - 1].startswith("\t"):
            continue
        prereqs = lines[k - 1].split("&:", 1)[1].split()
        scripts = [s.split(":")[0] for s in m.group(1).split()]
        for s in scripts:
            assert f"$(DEPS_workflows.figures.{s})" in prereqs, (s, lines[k - 1][:80])
        drawn.update(scripts)
    single = set(re.findall(r"(?:python3|\$\(PY\)) -m workflows\.figures\.(\w+)", "\n".join(lines)))
    figures = {p.stem for p in (REPO / "workflows" / "figures").glob("*.py")
               if '\nif __name__ == "__main__":' in p.read_text()} - {"batch"}
    assert len(drawn) > 30 and figures <= drawn | single, sorted(figures - drawn - single)


def test_a_touched_module_remakes_exactly_its_importers():
    """branch_checks is imported by the snap-through run (and what imports it), not by the
    unfolding, nor by a figure that reads only tables."""
    deps = _make_deps()
    needs = lambda m: "scenes/dome_path.py" in {str(p.relative_to(REPO)) for p in deps.closure(m)}  # noqa: E731
    assert needs("workflows.snap_through") and needs("workflows.studies.snap_through")
    assert not needs("workflows.unfolding") and not needs("workflows.figures.snap_table")


def test_make_figures_uses_the_cores_present_whatever_OMP_NUM_THREADS():
    """`make figures` runs -j$(JOBS): the cores this process may use, also when OMP_NUM_THREADS=1
    is set (this machine's convention), which `nproc` alone would honour and answer 1."""
    import os
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OMP_THREAD_LIMIT": "1"}
    env.pop("JOBS", None)
    out = subprocess.run(["make", "--no-print-directory", "--eval", "print-jobs: ; @echo $(JOBS)", "print-jobs"],
                         cwd=REPO, env=env, capture_output=True, text=True, check=True).stdout.split()
    assert int(out[-1]) == len(os.sched_getaffinity(0))


def test_a_dry_run_of_figures_lists_its_steps_and_writes_nothing(tmp_path):
    """`make -n figures` prints the steps of the report; the step files of the last real run (its
    times and wall) stay as they are."""
    steps = tmp_path / "steps"
    for f in (steps, tmp_path / "steps.times", tmp_path / "steps.wall"):
        f.write_text("the last run's\n")
    out = _dry_run("-B", "figures", f"STEPS_FILE={steps}")     # -B: every step, whatever is up to date
    assert "workflows.figures.gallery" in out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["steps", "steps.times", "steps.wall"]
    assert all(p.read_text() == "the last run's\n" for p in tmp_path.iterdir())
