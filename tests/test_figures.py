"""Figures say what their data say: the Table 6.7 bars carry the labels of their own columns, and
every figure script honours --help (exit 0, nothing drawn), -o and unknown options (exit 2); a
batch of scripts in one process draws the same files."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from workflows.figures import snap_table
from workflows.figures.snap_table import Column, Table, draw_errors, relative_errors

from tests.sandbox import cli_env

REPO = Path(__file__).resolve().parent.parent
# every module of workflows/figures that runs as a script (the others are shared plumbing)
FIGURE_SCRIPTS = sorted(p.stem for p in (REPO / "workflows" / "figures").glob("*.py")
                        if 'if __name__ == "__main__":' in p.read_text())


def synthetic_table() -> Table:
    cases = ["B18", "B22", "B26"]
    vals = {"simulated": (2.5, 4.0, 5.0), "a": (2.0, 3.0, 4.0), "b": (3.0, 5.0, None), "c": (1.0, 8.0, 6.0)}
    cols = [Column(k, f"label of {k}", k == "c", dict(zip(cases, v)), color=f"C{i}") for i, (k, v) in enumerate(vals.items())]
    return Table(cols, cases)


def bar_series(ax) -> dict[str, list[float]]:
    """label → bar heights, read from the drawn artists (what a reader of the figure sees)."""
    return {c.get_label(): [b.get_height() for b in c.patches] for c in ax.containers}


def test_table_6_7_error_bars_carry_the_label_of_their_own_column():
    tab = synthetic_table()
    fig = draw_errors(tab, panels=(("simulated", "one"), ("a", "two")))
    left, right = fig.axes[:2]
    drawn = bar_series(left)
    ref = tab.columns[0]
    assert ref.legend not in drawn          # the reference column is left out of its own panel …
    for col in tab.columns[1:]:             # … and every other bar still shows its own column
        expected = [np.nan if col.values[k] is None else 100 * abs(col.values[k] - ref.values[k]) / ref.values[k]
                    for k in tab.cases]
        assert np.allclose(drawn[col.legend], expected, equal_nan=True)
        colors = {tuple(p.get_facecolor()) for c in left.containers if c.get_label() == col.legend for p in c.patches}
        assert len(colors) == 1              # one colour per column
    assert set(bar_series(right)) == {c.legend for c in tab.columns if c.key != "a"}
    # the figure legend lists every column once, in the table's order
    legend = fig.legends[0]
    assert [t.get_text() for t in legend.get_texts()] == [c.legend for c in tab.columns]


def test_a_column_keeps_its_colour_when_another_is_left_out():
    tab = synthetic_table()
    a = dict((c.key, c.color) for c, _ in relative_errors(tab, "simulated"))
    b = dict((c.key, c.color) for c, _ in relative_errors(tab, "a"))
    assert all(a[k] == b[k] for k in set(a) & set(b))


def test_the_committed_table_pairs_the_thesis_values_with_their_names():
    tab = snap_table.table()
    by_key = {c.key: c for c in tab.columns}
    assert by_key["simulated"].values == {"B18": 2.525, "B22": 4.069, "B26": 5.139}
    assert by_key["measured_volume"].values["B26"] == 4.078


def run_script(name: str, *args: str, results: Path) -> subprocess.CompletedProcess:
    env = cli_env(results, PYTHONPATH=str(REPO))
    return subprocess.run([sys.executable, "-m", f"workflows.figures.{name}", *args], cwd=REPO, env=env,
                          capture_output=True, text=True, timeout=120)


HELP_ALL = """
import contextlib, io, runpy, sys
codes = {}
for name in sys.argv[1:]:
    sys.argv = [name, "--help"]
    out = io.StringIO()
    try:
        with contextlib.redirect_stdout(out):
            runpy.run_module(f"workflows.figures.{name}", run_name="__main__")
        codes[name] = ("no exit", "")
    except SystemExit as e:
        codes[name] = (e.code, out.getvalue())
print(repr(codes))
"""


def test_every_figure_script_prints_help_without_drawing(tmp_path):
    """All scripts in one process (runpy, as `python -m` runs them): --help exits 0, prints the
    options, writes nothing."""
    env = cli_env(tmp_path, PYTHONPATH=str(REPO))
    r = subprocess.run([sys.executable, "-c", HELP_ALL, *FIGURE_SCRIPTS], cwd=REPO, env=env, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    codes = eval(r.stdout.strip().splitlines()[-1])
    assert set(codes) == set(FIGURE_SCRIPTS)
    for name, (code, text) in codes.items():
        assert code == 0 and "-o PATH" in text, (name, code)
    assert list(tmp_path.iterdir()) == []


def test_unknown_options_and_wrong_outputs_exit_2(tmp_path):
    for args in (["--bogus"], ["-o", str(tmp_path / "a.txt")]):
        r = run_script("snap_paths", *args, results=tmp_path)
        assert r.returncode == 2 and "error" in r.stderr
    r = run_script("snap_table", "-o", str(tmp_path / "one.png"), results=tmp_path)
    assert r.returncode == 2 and "several files" in r.stderr
    assert list(tmp_path.iterdir()) == []


def test_a_figure_goes_where_o_says(tmp_path):
    """snap_assembly needs no data: -o FILE.pdf writes that file and nothing under results/."""
    results = tmp_path / "results"
    results.mkdir()
    r = run_script("snap_assembly", "-o", str(tmp_path / "mine.pdf"), results=results)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "mine.pdf").read_bytes()[:4] == b"%PDF" and list(results.iterdir()) == []


def test_a_batch_draws_what_each_script_draws_alone_and_reports_a_failing_one(tmp_path):
    """workflows.figures.batch (the Makefile's figure steps): the files are byte for byte those
    of the scripts run one by one; a script that fails (snap_paths, with no runs to read: exit 2)
    is named on stderr, the others are still drawn, and the exit status is the failure's."""
    import shutil

    results = tmp_path / "results"
    shutil.copytree(REPO / "results" / "studies" / "ogden", results / "studies" / "ogden")
    env = cli_env(results, PYTHONPATH=str(REPO))
    r = subprocess.run([sys.executable, "-m", "workflows.figures.batch", "-o", str(tmp_path / "batch"), "snap_assembly",
                        "snap_paths", "workflows.figures.study_ogden"], cwd=REPO, env=env, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 2 and "snap_paths FAILED" in r.stderr and "1 of 3 scripts failed" in r.stderr, r.stderr
    for name in ("snap_assembly", "study_ogden"):
        assert run_script(name, "-o", str(tmp_path / "alone"), results=results).returncode == 0
    drawn = sorted(p.name for p in (tmp_path / "batch").iterdir())
    assert drawn == ["assembly.png", "ogden.png"] == sorted(p.name for p in (tmp_path / "alone").iterdir())
    for name in drawn:
        assert (tmp_path / "batch" / name).read_bytes() == (tmp_path / "alone" / name).read_bytes(), name
    r = subprocess.run([sys.executable, "-m", "workflows.figures.batch", "snap_assembly", "style"], cwd=REPO, env=env,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "'style' is not a figure script" in r.stderr and not (results / "snap_through").exists()


def test_a_script_of_a_batch_leaves_no_figure_and_no_setting_behind(tmp_path, monkeypatch, capsys):
    """A script that changes matplotlib's settings, leaves a figure open and fails: its exit
    status is 1, its traceback is printed, and the next script starts from the style's settings."""
    from workflows.figures import batch
    from workflows.figures.style import plt

    (tmp_path / "careless_figure.py").write_text(
        "import matplotlib.pyplot as plt\nplt.rcParams['lines.linewidth'] = 7\nplt.figure()\nraise ValueError('no data')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    before = dict(plt.rcParams)
    assert batch.run_script("careless_figure", []) == 1
    assert "ValueError: no data" in capsys.readouterr().err
    assert dict(plt.rcParams) == before and plt.get_fignums() == []


def test_plot_overlays_the_runs_it_is_given(tmp_path, monkeypatch):
    """workflows.plot: each run's line is its own path.csv (from the unloaded state), the panels
    follow the kinds of run, and a wrong run folder exits 2 with one line."""
    monkeypatch.delenv("SOFTSHELL_CONTAINER", raising=False)    # (as on a host: -o into tmp_path, /tmp)
    from workflows.run.cli import run_cli
    from workflows.run.output import write_csv
    from workflows.plot import draw, load_run, main

    for name, scale in (("a", 1.0), ("b", 2.0)):
        write_csv(tmp_path / name / "path.csv", [{"step": k, "dV_ml": 0.5 * k, "p_kPa": scale * k} for k in (1, 2, 3)])
    write_csv(tmp_path / "u" / "timeseries.csv", [{"t": 0.1 * k, "rim_u_theta": 1.0 - k, "rim_u_R_inner": k}
                                                  for k in range(4)])
    runs = [load_run(str(tmp_path / n), None, None, None) for n in ("a", "b", "u")]
    fig = draw(runs)
    assert len(fig.axes) == 3           # P–ΔV, and the unfolding's two signals
    lines = {ln.get_label(): ln for ln in fig.axes[0].lines if not ln.get_label().startswith("_")}
    assert list(lines["b"].get_ydata()) == [0.0, 2.0, 4.0, 6.0] and list(lines["a"].get_xdata()) == [0.0, 0.5, 1.0, 1.5]
    main([str(tmp_path / "a"), str(tmp_path / "b"), "-o", str(tmp_path / "out.png")])
    assert (tmp_path / "out.png").stat().st_size > 0
    with pytest.raises(SystemExit) as e:
        run_cli(main, [str(tmp_path / "missing"), "-o", str(tmp_path / "x.png")])
    assert e.value.code == 2 and not (tmp_path / "x.png").exists()


def test_contour_labels_on_top_of_one_another_are_dropped():
    """atlas_maps.labelled_contours: two levels squeezed into one place (the lines 1e-4 apart) keep
    one label; levels far apart keep both, where clabel put them."""
    import numpy as np

    from workflows.figures import atlas_maps as am
    from workflows.figures.style import plt

    x = np.linspace(0.0, 1.0, 20)
    X, Y = np.meshgrid(x, x)
    for levels, labels in (([0.5, 0.5001], 1), ([0.2, 0.8], 2)):
        fig, ax = plt.subplots(figsize=(3, 3))
        cs = am.labelled_contours(ax, lambda: ax.contour(X, Y, X, levels=levels), fmt="%g", fontsize=8)
        assert len(cs.labelTexts) == labels
        plt.close(fig)


def test_the_atlas_tells_a_path_that_stopped_short_from_one_without_snap_back():
    """snap_back empty in atlas.csv (null: the path failed after P_cr before a snap-back could
    show) is its own kind, not 'snaps, no snap-back'."""
    from workflows.figures.atlas_snap_back import KINDS, kind

    row = {"dofs": 4000, "p_cr_kPa": 3.9}
    kinds = [kind({**row, "snap_back": v}) for v in (False, True, "")]
    assert kinds == [1, 2, 3] and "failed" in KINDS[3][0]
    assert kind({**row, "p_cr_kPa": ""}) == 0
