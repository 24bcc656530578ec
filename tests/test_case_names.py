"""A run's name (its summary's `case`, its result line) is the same whatever folder --out names:
its canonical case's for the canonical parameters, else the variant's folder name, the one the run
gets without --out (`<nearest case>_<what differs>_<hash>`). It used to be the canonical name for
any dome of a specimen's geometry (`B22` for `--mu 40000`), and `paper` for an unfolding run of
another t_end, frames, error norm or PETSc options."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from workflows.run.cases import folder_for

from tests.sandbox import cli_env

REPO = Path(__file__).resolve().parent.parent
SMALL_DOME = ["--specimen", "B22", "--n-thickness", "1", "--n-meridian", "12", "--corner-refinement", "4",
              "--no-fields", "--quiet"]
SMALL_SHELL = ["--n-thickness", "1", "--n-meridian", "16", "--n-support", "2", "--fields-every", "0", "--quiet"]


def _run(workflow: str, argv: list[str], out: Path) -> tuple[subprocess.CompletedProcess, dict]:
    r = subprocess.run([sys.executable, "-m", f"workflows.{workflow}", *argv, "--out", str(out)], cwd=REPO,
                       capture_output=True, text=True, env=cli_env(out.parent / "results"))
    assert r.returncode == 0, r.stderr
    return r, json.loads((out / "summary.json").read_text())


def _name_without_out(workflow: str, argv: list[str], monkeypatch) -> str:
    import importlib

    monkeypatch.delenv("PETSC_OPTIONS", raising=False)
    identity = importlib.import_module(f"workflows.{workflow}").identity_for(argv)
    return folder_for(workflow, identity).name


@pytest.mark.parametrize("workflow, argv, starts", [
    ("snap_through", SMALL_DOME + ["--mu", "40000"], "B22_"),
    ("unfolding", SMALL_SHELL + ["--t-end", "0.2"], "paper_"),
    ("unfolding", SMALL_SHELL + ["--t-end", "0.2", "--error-norm", "mass"], "paper_"),
    ("unfolding", SMALL_SHELL + ["--t-end", "0.2", "-collapse_snes_rtol", "1e-9"], "paper_")],
    ids=["dome_mu", "unfolding_t_end", "unfolding_error_norm", "unfolding_petsc"])
def test_a_run_with_out_carries_its_variant_name(tmp_path, monkeypatch, workflow, argv, starts):
    expected = _name_without_out(workflow, argv, monkeypatch)
    assert expected.startswith(starts) and len(expected) > len(starts) + 8      # a variant: its hash at the end
    r, summary = _run(workflow, argv, tmp_path / "newdir")
    assert summary["case"] == expected
    line = r.stdout.strip().splitlines()[-1]
    assert line.startswith(f"{expected}:") or line.startswith(f"unfolding {expected}:"), line


def test_the_canonical_run_with_out_keeps_its_name(tmp_path, monkeypatch):
    argv = ["--specimen", "B18", "--quiet"]
    assert _name_without_out("snap_through", argv, monkeypatch) == "B18"
    r, summary = _run("snap_through", argv, tmp_path / "mine")
    assert summary["case"] == "B18" and r.stdout.startswith("B18: ")
