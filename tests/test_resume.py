"""Interrupted runs: SIGTERM leaves previous results intact and a usable checkpoint; --resume
continues to the same result as an uninterrupted run (≤ 1e-8 relative)."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from workflows.run.output import read_csv, staging_dir

from tests.sandbox import cli_env

REPO = Path(__file__).resolve().parent.parent
SNAP = ["-m", "workflows.snap_through", "--specimen", "B22", "--n-thickness", "1", "--n-meridian", "12",
        "--corner-refinement", "4", "--step", "0.2", "--step-max", "0.2", "--no-fields", "--quiet"]
UNFOLD = ["-m", "workflows.unfolding", "--n-thickness", "1", "--n-meridian", "32", "--n-support", "4",
          "--dt", "0.01", "--t-end", "6", "--fields-every", "0", "--quiet"]


def _run(argv, out: Path, *extra):
    return subprocess.run([sys.executable, *argv, "--out", str(out), *extra], cwd=REPO, capture_output=True,
                          text=True, env=cli_env(out.parent))


def _kill_after(argv, out: Path, progressed) -> subprocess.CompletedProcess:
    """Start a run, SIGTERM it once `progressed(latest)` holds for its checkpoint, wait for it."""
    proc = subprocess.Popen([sys.executable, *argv, "--out", str(out)], cwd=REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=cli_env(out.parent))
    latest = staging_dir(out) / "checkpoints" / "latest.json"     # the run in progress writes beside `out`
    start = time.time()
    deadline = start + 120
    while time.time() < deadline and proc.poll() is None:
        try:   # a checkpoint of this run (a previous run may have left one)
            if latest.exists() and latest.stat().st_mtime > start and progressed(json.loads(latest.read_text())):
                break
        except json.JSONDecodeError:
            pass
        time.sleep(0.01)
    assert proc.poll() is None, "the run finished before it could be interrupted"
    proc.send_signal(signal.SIGTERM)
    stdout, stderr = proc.communicate(timeout=60)
    return subprocess.CompletedProcess(proc.args, proc.returncode, stdout, stderr)


def _compare(a: Path, b: Path, columns):
    ra, rb = read_csv(a), read_csv(b)
    assert len(ra) == len(rb)
    for x, y in zip(ra, rb):
        for c in columns:
            assert y[c] == pytest.approx(x[c], rel=1e-8, abs=1e-14), (c, x["step"] if "step" in x else x["t"])


def test_snap_through_killed_and_resumed_gives_the_same_path(tmp_path):
    ref = tmp_path / "ref"
    assert _run(SNAP, ref).returncode == 0
    run = tmp_path / "run"
    killed = _kill_after(SNAP, run, lambda latest: latest["state"]["step"] >= 15)
    assert killed.returncode == 130, killed.stderr
    assert "interrupted" in killed.stderr
    assert not (run / "path.csv").exists()           # nothing half-written
    step_at_kill = json.loads((staging_dir(run) / "checkpoints" / "latest.json").read_text())["state"]["step"]
    resumed = _run(SNAP, run, "--resume")
    assert resumed.returncode == 0, resumed.stderr
    rows = read_csv(run / "path.csv")
    assert rows[-1]["step"] > step_at_kill
    _compare(ref / "path.csv", run / "path.csv", ["dV_ml", "p_kPa", "pole_uz_mm", "negative_pivots"])
    a, b = (json.loads((d / "summary.json").read_text()) for d in (ref, run))
    assert b["p_cr_kPa"] == pytest.approx(a["p_cr_kPa"], rel=1e-8)


def test_unfolding_killed_and_resumed_gives_the_same_collapse(tmp_path):
    ref = tmp_path / "ref"
    assert _run(UNFOLD, ref).returncode == 0
    run = tmp_path / "run"
    killed = _kill_after(UNFOLD, run, lambda latest: latest["step"] >= 100)
    assert killed.returncode == 130, killed.stderr
    assert not (run / "timeseries.csv").exists()
    resumed = _run(UNFOLD, run, "--resume")
    assert resumed.returncode == 0, resumed.stderr
    _compare(ref / "timeseries.csv", run / "timeseries.csv", ["rim_u_theta", "rim_u_R_inner", "total"])
    a, b = (json.loads((d / "summary.json").read_text()) for d in (ref, run))
    for k in ("relaxation_half_time", "t_star_polar_elastic"):
        if a[k] is not None:
            assert b[k] == pytest.approx(a[k], rel=1e-8)


def test_previous_results_survive_an_interrupted_rerun(tmp_path):
    out = tmp_path / "case"
    assert _run(SNAP, out).returncode == 0
    before = (out / "path.csv").read_bytes()
    killed = _kill_after(SNAP, out, lambda latest: latest["state"]["step"] >= 5)
    assert killed.returncode == 130
    assert (out / "path.csv").read_bytes() == before
    assert not list(out.glob(".*.part"))


def test_a_checkpoint_for_another_mesh_is_refused(tmp_path):
    out = tmp_path / "case"
    short = SNAP + ["--stop-depth", "-0.9"]          # a few steps: a checkpoint is all this needs
    assert _run(short, out).returncode == 0
    other = [a if a != "12" else "14" for a in short]
    r = _run(other, out, "--resume")
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert "dome.n_meridian = 12.0" in r.stderr and "n_meridian = 14.0" in r.stderr


def test_resuming_a_finished_path_changes_nothing(tmp_path):
    """A --resume of a run that reached its stop depth restores its last state and ends there: no
    step past the stop depth, the same path (a resumed run is an uninterrupted one)."""
    out = tmp_path / "case"
    short = SNAP + ["--stop-depth", "-0.9"]
    assert _run(short, out).returncode == 0
    before = (out / "path.csv").read_bytes()
    r = _run(short, out, "--resume")
    assert r.returncode == 0, r.stderr
    assert (out / "path.csv").read_bytes() == before


def test_an_interrupted_run_leaves_the_fields_it_wrote_readable(tmp_path):
    """VTK writes its .pvd (the list of states ParaView opens) only on close: an interrupted run
    closes its field file too, so the states before the stop open as one series."""
    run = tmp_path / "run"
    killed = _kill_after([a for a in SNAP if a != "--no-fields"], run, lambda latest: latest["state"]["step"] >= 5)
    assert killed.returncode == 130, killed.stderr
    step_at_kill = json.loads((staging_dir(run) / "checkpoints" / "latest.json").read_text())["state"]["step"]
    pvd = staging_dir(run) / "fields" / "path.pvd"
    assert pvd.exists()
    assert pvd.read_text().count("<DataSet") == step_at_kill + 1      # the reference state and every step


def _tree(folder: Path) -> dict:
    """Every file under `folder` (hidden ones too) → its bytes."""
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.mark.parametrize("argv, fields", [
    ([a for a in SNAP if a not in ("--no-fields", "--quiet")] + ["--stop-depth", "-0.5"], "path.pvd"),
    (UNFOLD[:UNFOLD.index("--t-end")] + ["--t-end", "1", "--fields-every", "20"], "collapse.pvd")],
    ids=["snap_through", "unfolding"])
def test_resuming_a_finished_run_is_nothing_to_resume_and_keeps_its_fields(tmp_path, argv, fields):
    """A --resume of a finished run has nothing to continue: it says so, exits 0 and leaves every
    file of the run as it was — its fields too (they were replaced by an empty path_resumed.pvd)."""
    out = tmp_path / "case"
    assert _run(argv, out).returncode == 0
    before = _tree(tmp_path)
    assert f"fields/{fields}" in _tree(out) and len([k for k in before if "/fields/" in k]) > 3
    r = _run(argv, out, "--resume")
    assert r.returncode == 0, r.stderr
    assert "nothing to resume" in r.stdout
    after = _tree(tmp_path)
    assert after.keys() == before.keys()
    assert after == before
    assert not staging_dir(out).exists()


def test_a_run_of_other_parameters_does_not_discard_an_interrupted_runs_checkpoint(tmp_path):
    """--out naming the folder of an interrupted run with other parameters is refused (exit 2, one
    line naming --out, what is there and how to proceed) and nothing is touched: that run still
    resumes. (It used to start, delete the checkpoint and leave the first run unresumable.)"""
    out = tmp_path / "case"
    killed = _kill_after(SNAP, out, lambda latest: latest["state"]["step"] >= 3)
    assert killed.returncode == 130, killed.stderr
    before = _tree(tmp_path)
    r = _run(SNAP + ["--mu", "40000"], out)
    assert r.returncode == 2, r.stderr
    err = r.stderr.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: parameter 'out'"), err
    assert str(staging_dir(out)) in err[0] and "dome.mu = 48000.0" in err[0] and "--resume" in err[0]
    assert _tree(tmp_path) == before
    resumed = _run(SNAP, out, "--resume")
    assert resumed.returncode == 0, resumed.stderr
    assert read_csv(out / "path.csv")[-1]["pole_depth"] > 0


def _interrupted_then_resumed(monkeypatch, module, run, stop_at: int):
    """Run `run(resume)` stopped at the `stop_at`-th safe point (the checkpoint of that step written,
    as a SIGTERM does), then resumed in the same process; the resumed run's result."""
    from workflows.run import output

    calls = {"n": 0}

    def stop(comm=None):
        calls["n"] += 1
        return calls["n"] >= stop_at

    def raise_at_stop(comm=None):
        if calls["n"] >= stop_at:
            raise KeyboardInterrupt("test: a stop")

    with monkeypatch.context() as m:
        if hasattr(module, "interrupt_requested"):
            m.setattr(module, "interrupt_requested", stop)
            m.setattr(module, "check_interrupt", raise_at_stop)
        else:         # the path checks at every accepted step
            m.setattr(module, "check_interrupt", lambda comm=None: (stop(), raise_at_stop()))
        with pytest.raises(KeyboardInterrupt):
            run(False)
    output.release_open_sets()        # what the end of an interrupted process does
    return run(True)


COUNTERS = {"snap_through": ("steps", "newton_its", "factorisations", "rejected_steps"),
            "unfolding": ("steps", "rejected_steps", "tangent_assemblies", "newton_its_total")}


@pytest.mark.parametrize("scene", COUNTERS)
def test_a_resumed_runs_counters_are_those_of_the_uninterrupted_run(tmp_path, monkeypatch, scene):
    """The work counters of a summary (steps, Newton iterations, factorisations, rejections) of an
    interrupted and resumed run are those of the uninterrupted run: a resumed run's factorisations
    counted only its resumed part (23 or 0, against 38), while its Newton iterations were cumulative."""
    from mpi4py import MPI

    if scene == "snap_through":
        from scenes.dome import SPECIMENS, DomeParams
        from workflows import snap_through as module

        p = DomeParams(**SPECIMENS["B22"], n_thickness=1, n_meridian=12, corner_refinement=4.0)

        def run(folder, resume=False):
            return module.run(p, MPI.COMM_WORLD, folder, resume=resume, quiet=True, write_fields=False)
        stop_at = 4
    else:
        from scenes.shell import ShellParams
        from workflows import unfolding as module

        p = ShellParams(n_thickness=1, n_meridian=16, n_support=2)
        st = module.CollapseSettings(dt=0.01, t_end=1.0, fields_every=0)

        def run(folder, resume=False):
            return module.run(p, st, MPI.COMM_WORLD, folder, resume=resume, quiet=True, modes=0,
                              checkpoint_every=25)
        stop_at = 40
    whole = run(tmp_path / "whole")
    resumed = _interrupted_then_resumed(monkeypatch, module, lambda resume: run(tmp_path / "run", resume), stop_at)
    assert whole["steps"] > stop_at
    assert {k: resumed[k] for k in COUNTERS[scene]} == {k: whole[k] for k in COUNTERS[scene]}
