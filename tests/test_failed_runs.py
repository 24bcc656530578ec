"""What a failed unfolding leaves behind (exit 3): nothing where it failed before tracing anything
(the forward solve), only the checkpoint of its last converged state, named in the diagnosis, where
a time step failed — never an empty staging folder, nor the partial fields beside the checkpoint."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from workflows.run.output import staging_dir

from tests.sandbox import cli_env

REPO = Path(__file__).resolve().parent.parent
SMALL_SHELL = ["--n-thickness", "1", "--n-meridian", "16", "--n-support", "2", "--t-end", "0.5",
               "--fields-every", "1", "--quiet"]


def _unfolding(out: Path, *extra: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "workflows.unfolding", *SMALL_SHELL, *extra, "--out", str(out)],
                          cwd=REPO, capture_output=True, text=True, env=cli_env(out.parent / "results"))


def _files(folder: Path) -> list[str]:
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file())


def test_a_failed_forward_solve_leaves_nothing(tmp_path):
    out = tmp_path / "e5"
    r = _unfolding(out, "-fwd_snes_max_it", "0")
    assert r.returncode == 3, r.stderr
    assert "forward (static) solve" in r.stderr and "nothing was written" in r.stderr
    assert not out.exists() and not staging_dir(out).exists()
    assert [p.name for p in tmp_path.iterdir() if p.name != ".e5.lock"] == []


def test_a_failed_time_step_leaves_only_the_checkpoint_its_diagnosis_names(tmp_path):
    out = tmp_path / "p6"
    r = _unfolding(out, "-collapse_snes_max_it", "0")
    assert r.returncode == 3, r.stderr
    checkpoints = staging_dir(out) / "checkpoints"
    assert f"saved_state=t = 0 in {checkpoints}" in r.stderr
    assert not out.exists()
    files = _files(staging_dir(out))
    assert "checkpoints/latest.json" in files and all(f.startswith("checkpoints/") for f in files), files
