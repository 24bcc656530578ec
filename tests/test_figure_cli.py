"""The command line of the figure scripts (workflows.figures.style.figure_cli) and of
workflows.plot refuses, in one line with exit 2, what would leave the user without a figure: an
-o that vanishes with container/run's environment, or input data that are not there (the line
names the file and what makes it)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from workflows.figures import style

from tests.sandbox import cli_env

REPO = Path(__file__).resolve().parent.parent


@pytest.fixture
def drawn(monkeypatch):
    """A figure script's main that records where its figure would go (figure_cli's -o state is
    put back afterwards)."""
    monkeypatch.setattr(style, "_output", dict(style._output))
    calls = []
    return calls, lambda: calls.append(style.output_path(Path("results/x/figure.png")))


@pytest.fixture
def in_container(tmp_path, monkeypatch):
    """As inside container/run's rootfs: only tmp_path/repo outlives the command."""
    monkeypatch.setenv("SOFTSHELL_CONTAINER", "rootfs")
    monkeypatch.setenv("SOFTSHELL_PERSISTENT", str(tmp_path / "repo"))
    return tmp_path / "repo"


@pytest.mark.parametrize("where, several", [("/tmp/c7.png", False), ("~/c7.pdf", False), ("elsewhere/c7.png", False),
                                            ("elsewhere/figures", False), ("/tmp/figures", True)])
def test_a_figure_output_that_would_vanish_with_the_container_is_refused(where, several, tmp_path, in_container,
                                                                         drawn, capsys):
    calls, main = drawn
    out = str(tmp_path / where) if where.startswith("elsewhere") else where
    with pytest.raises(SystemExit) as info:
        style.figure_cli(main, "doc", several=several, argv=["-o", out])
    assert info.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "parameter 'output'" in err and out in err and "vanishes" in err, err
    assert calls == [], "drawn all the same"


def test_a_figure_output_under_the_folders_that_outlive_the_container_is_drawn(in_container, drawn):
    calls, main = drawn
    style.figure_cli(main, "doc", argv=["-o", str(in_container / "new" / "c7.png")])
    assert calls == [in_container / "new" / "c7.png"]


def test_a_figure_script_refuses_a_vanishing_output_before_drawing(tmp_path):
    """The user's command: `container/run python3 -m workflows.figures.unfold_collapse -o /tmp/uc.png`."""
    env = cli_env(REPO / "results", SOFTSHELL_CONTAINER="rootfs", SOFTSHELL_PERSISTENT=str(tmp_path / "repo"))
    out = tmp_path / "elsewhere" / "uc.png"
    r = subprocess.run([sys.executable, "-m", "workflows.figures.unfold_collapse", "-o", str(out)], cwd=REPO, env=env,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "vanishes" in r.stderr and r.stdout == ""
    assert not out.exists() and not out.parent.exists()


def test_plot_refuses_an_output_that_would_vanish_with_the_container(tmp_path, in_container, capsys):
    """`container/run python3 -m workflows.plot results/unfolding/paper -o /tmp/c7.png` said
    "wrote /tmp/c7.png" and the file never reached the host."""
    from workflows import plot
    from workflows.run.cli import run_cli

    for out in ("/tmp/c7.png", str(tmp_path / "elsewhere" / "c7.png")):
        with pytest.raises(SystemExit) as info:
            run_cli(plot.main, [str(REPO / "results" / "unfolding" / "paper"), "-o", out])
        assert info.value.code == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and f"parameter 'output' = '{out}'" in err and "vanishes" in err, err
    assert not (tmp_path / "elsewhere").exists()
    assert plot.plan([str(REPO / "results" / "unfolding" / "paper"), "-o", str(in_container / "c7.png")]).output \
        == in_container / "c7.png"


def test_outside_the_container_any_writable_place_will_do(tmp_path, monkeypatch, drawn):
    calls, main = drawn
    monkeypatch.delenv("SOFTSHELL_CONTAINER", raising=False)
    style.figure_cli(main, "doc", argv=["-o", str(tmp_path / "c7.png")])
    assert calls == [tmp_path / "c7.png"]


def test_a_figure_script_with_missing_data_names_the_file_and_its_make_target(tmp_path):
    """`SOFTSHELL_RESULTS=$PWD/nonexist python3 -m workflows.figures.unfold_collapse -o x.png` ended
    in a FileNotFoundError traceback with exit 1."""
    r = subprocess.run([sys.executable, "-m", "workflows.figures.unfold_collapse", "-o", str(tmp_path / "x.png")],
                       cwd=REPO, env=cli_env(tmp_path / "nonexist"), capture_output=True, text=True, timeout=120)
    assert r.returncode == 2, r.stderr
    assert r.stderr.strip() == (f"python -m workflows.figures.unfold_collapse: error: missing input "
                                f"{tmp_path / 'nonexist' / 'unfolding' / 'paper' / 'timeseries.csv'}; "
                                "run make results/unfolding/paper/summary.json")
    assert not (tmp_path / "x.png").exists()


@pytest.mark.parametrize("missing, advice", [
    ("snap_through/B22/path.csv", "run make results/snap_through/B22/summary.json"),   # a run's folder: its rule
    ("studies/ogden/table.csv", "run make results/studies/ogden/table.csv"),           # a rule's own file
    ("atlas/no_such_table.csv", "run make figures"),         # no rule writes results/atlas/ (make atlas, by hand)
    ("snap_through/no_such_summary.csv", "run make figures"),  # several rules write there: which one is unknown
])
def test_missing_data_is_one_line_with_what_makes_it(missing, advice, tmp_path, monkeypatch, drawn, capsys):
    from workflows.run.output import read_csv

    monkeypatch.setattr(style, "RESULTS", tmp_path / "results")     # (as SOFTSHELL_RESULTS would)
    path = tmp_path / "results" / missing
    with pytest.raises(SystemExit) as info:
        style.figure_cli(lambda: read_csv(path), "doc", argv=[])
    assert info.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.endswith(f"missing input {style.relative(path)}; {advice}"), err


def test_a_missing_file_outside_results_asks_for_make_figures(tmp_path, drawn, capsys):
    with pytest.raises(SystemExit) as info:
        style.figure_cli(lambda: (tmp_path / "gone.json").read_text(), "doc", argv=[])
    assert info.value.code == 2
    assert capsys.readouterr().err.strip().endswith(f"missing input {tmp_path / 'gone.json'}; run make figures")
