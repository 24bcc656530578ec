"""SIGTERM stops every long workflow within one step: exit 130, a one-line note on stderr, and
nothing written into its output folder (one test per family: the verification runs, the
studies; the snap-through path and the unfolding are in test_resume.py)."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.sandbox import cli_env

REPO = Path(__file__).resolve().parent.parent
STOP_WITHIN_S = 30.0     # one step of any of these runs takes well under a second to a few seconds


def _interrupt_after(argv, out: Path | None, tmp_path: Path, first_line: str, signum=signal.SIGTERM):
    results = tmp_path / "results"
    env = cli_env(results, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen([sys.executable, "-m", *argv, *(["--out", str(out)] if out else [])], cwd=REPO, env=env,
                            text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        deadline = time.time() + 240
        seen = []
        for line in proc.stdout:                  # wait until the run is in its steps
            seen.append(line)
            if first_line in line or time.time() > deadline:
                break
        assert proc.poll() is None, f"finished before it could be interrupted: {seen[-3:]} {proc.stderr.read()}"
        t0 = time.time()
        proc.send_signal(signum)
        _, stderr = proc.communicate(timeout=STOP_WITHIN_S + 30)
        return proc.returncode, stderr, time.time() - t0
    finally:
        if proc.poll() is None:       # never leave a run behind
            proc.kill()
            proc.wait()


@pytest.mark.parametrize("argv, first_line, folder", [
    (["workflows.studies.harmonic_stability", "--specimens", "B22", "--harmonics", "0-2", "--checks", "none"], "B22 step", None),
    (["workflows.sphere_inflation", "--refine", "1,2"], "step  1", None),
    (["workflows.studies.stepper_verification"], "generalized_alpha_rho1", "verification/stepper"),
    (["workflows.studies.cross_scene", "stability"], "Newmark (average acceleration)", "studies/stability"),
], ids=["studies.harmonic_stability", "sphere_inflation", "studies.stepper_verification", "studies.cross_scene"])
def test_sigterm_stops_within_one_step_with_exit_130_and_writes_nothing(argv, first_line, folder, tmp_path):
    out = tmp_path / "results" / folder if folder else tmp_path / "out"
    code, stderr, took = _interrupt_after(argv, None if folder else out, tmp_path, first_line)
    assert code == 130, stderr
    assert "interrupted" in stderr and len(stderr.strip().splitlines()) == 1, stderr
    assert took < STOP_WITHIN_S
    assert not out.exists(), "an interrupted run wrote its output folder"


def test_sighup_stops_like_sigterm(tmp_path):
    """A closed terminal (SIGHUP, which container/run passes on) stops the run after its step,
    exit 130, not at once with 129."""
    out = tmp_path / "out"
    code, stderr, took = _interrupt_after(["workflows.sphere_inflation", "--refine", "1,2"], out, tmp_path, "step  1",
                                          signal.SIGHUP)
    assert code == 130, stderr
    assert "interrupted" in stderr and took < STOP_WITHIN_S
    assert not out.exists()
