"""The design atlas on Dask (workflows.studies.atlas): a 4-case sweep on a LocalCluster, killed and
resumed; a case that fails inside its worker is recorded and the sweep goes on; the table's rows
are the single runs' summaries; the thesis' constraints reject geometry before anything runs; and
the harmonic check finds B = 26's n = 2 mode before its limit point, where the harmonic study
found it."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from mpi4py import MPI

from scenes.dome import DomeParams
from workflows.run.output import read_csv, result_path
from workflows.snap_through import run
from workflows.studies import atlas
from workflows.studies.atlas_case import run_case

from tests.sandbox import cli_env

REPO = Path(__file__).resolve().parent.parent
FAST = ["--set", "n_thickness=1", "--set", "n_meridian=10", "--set", "corner_refinement=2", "--harmonics", "1-3"]
GRID = ["--B", "18,22", "--t", "3.5", "--theta", "65,70"]          # 4 cases, two of them specimens
PLANTED = "a failure planted by the test"


def failing_task(spec, root):
    """run_case, except for the case named by ATLAS_TEST_FAIL (a failure inside the worker)."""
    if spec["case"] == os.environ.get("ATLAS_TEST_FAIL"):
        raise RuntimeError(PLANTED)
    return run_case(spec, root)


def _manifests(root: Path) -> dict:
    return {p.parent.name: p.read_bytes() for p in sorted((root / "cases").glob("*/manifest.json"))}


def test_sweep_resumes_after_a_kill_records_a_failure_and_rows_equal_single_runs(tmp_path, monkeypatch):
    results = tmp_path / "results"
    root = results / "atlas"
    env = cli_env(results, PYTHONUNBUFFERED="1")
    # 1. the sweep in its own process (one worker: the cases run one after the other), killed with
    #    its cluster as soon as the first case is finished
    proc = subprocess.Popen([sys.executable, "-m", "workflows.studies.atlas", *GRID, *FAST, "--workers", "1",
                             "--quiet"], cwd=REPO, env=env, start_new_session=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        deadline = time.time() + 60
        while not _manifests(root) and time.time() < deadline and proc.poll() is None:
            time.sleep(0.02)
        assert proc.poll() is None, proc.communicate()[1].decode()[-2000:]
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    before = _manifests(root)
    assert 1 <= len(before) < 4, before.keys()
    assert not (root / "atlas.csv").exists()       # killed: the table was never written

    # 2. the rerun, in this process, on a LocalCluster of 2 workers, with one pending case failing
    #    inside its worker: the finished cases are skipped (their files untouched), the failure is
    #    recorded with its message and the other cases run
    monkeypatch.setattr("workflows.run.output.RESULTS", results)
    args, specs, plan_root, parameters = atlas.plan([*GRID, *FAST])
    assert plan_root == root and len(specs) == 4 and all("params" in s for s in specs)
    pending = [s["case"] for s in specs if s["case"] not in before]
    failing = pending[-1]
    monkeypatch.setenv("ATLAS_TEST_FAIL", failing)      # the workers inherit it; not part of any identity
    summary = atlas.sweep(specs, root, workers=2, retries=0, quiet=True, task=failing_task, parameters=parameters)
    assert summary["skipped"] == len(before) and summary["ran"] == len(pending) - 1
    assert {k: v for k, v in _manifests(root).items() if k in before} == before
    rows = {r["case"]: r for r in read_csv(root / "atlas.csv")}
    assert len(rows) == 4
    assert rows[failing]["status"] == "failed" and PLANTED in rows[failing]["message"]
    assert all(rows[c]["status"] not in ("failed", "pending", "rejected") for c in rows if c != failing)
    assert json.loads((root / "summary.json").read_text())["failed"] == 1

    # 3. a third run retries only the failed case
    monkeypatch.delenv("ATLAS_TEST_FAIL")
    summary = atlas.sweep(specs, root, workers=1, retries=0, quiet=True, parameters=parameters)
    assert summary["ran"] == 1 and summary["skipped"] == 3 and summary["failed"] == 0

    # 4. the table's rows are the single runs' summaries: B22 traced directly by snap_through.run
    rows = {r["case"]: r for r in read_csv(root / "atlas.csv")}
    spec = next(s for s in specs if s["case"] == "B22_t3.5_th65")
    assert rows[spec["case"]]["specimen"] == "B22"
    direct = run(DomeParams(**spec["params"]), MPI.COMM_SELF, out=tmp_path / "direct", quiet=True,
                 write_fields=False, checkpoint=False)
    for key in atlas.SUMMARY_KEYS:
        if key == "wall_s":
            continue
        mine, theirs = rows[spec["case"]][key], direct[key]
        if isinstance(theirs, float):
            assert mine == pytest.approx(theirs, rel=1e-9), key
        else:
            assert mine == ("" if theirs is None else theirs), key


def test_the_thesis_constraints_reject_geometry_before_anything_runs():
    _, specs, _, _ = atlas.plan([])
    assert len(specs) >= 200
    by_case = {s["case"]: s for s in specs}
    for name in ("B18", "B22", "B26"):                 # the thesis' specimens are grid points and run
        spec = by_case[f"{name}_t3.5_th65"]
        assert "params" in spec and atlas.specimen_of(**spec["geometry"]) == name
    assert "A.27" in by_case["B26_t3.5_th85"]["rejected"]          # y2 < y3: the dome reaches the cap
    assert "base plane" in by_case["B14_t5.25_th45"]["rejected"]   # the base plane misses the inner surface
    rows, _ = atlas.table([by_case["B26_t3.5_th85"]], result_path("atlas_never_written"), {})
    assert rows[0]["status"] == "rejected" and "A.27" in rows[0]["message"]


def test_harmonic_check_finds_b26_n2_before_its_limit_point_and_none_for_b22(tmp_path):
    """At the default mesh, against the solved-for zeros of the committed harmonic study
    (results/studies/harmonic_stability/crossings.csv, computed by workflows.studies.harmonic_stability)."""
    study = {(r["specimen"], r["n"]): r for r in read_csv(REPO / "results/studies/harmonic_stability/crossings.csv")
             if r["model"] == "default"}
    found = {}
    for name, B in (("B26", 26.0), ("B22", 22.0)):
        spec = {"case": name, "params": DomeParams(B=B).as_dict(), "check": dict(atlas.CHECK_DEFAULTS)}
        run_case(spec, str(tmp_path))
        found[name] = json.loads((tmp_path / "cases" / name / "harmonic.json").read_text())
    b26 = found["B26"]
    assert b26["first"] == "bifurcation" and b26["bif_n"] == 2
    # the atlas interpolates between the default path's steps (1.6 % low), the study solves: within 3 % in p, 1 % in ΔV
    assert b26["bif_p_kPa"] == pytest.approx(study[("B26", 2)]["p_kPa"], rel=0.03)
    assert b26["bif_dV_ml"] == pytest.approx(study[("B26", 2)]["dV_ml"], rel=0.01)
    assert b26["factorisations"] < 8 * b26["kept_states"] / 4       # far fewer than every state × every n
    assert found["B22"]["first"] == "limit_point" and found["B22"]["bif_n"] is None
    assert not any(study[("B22", n)]["bifurcates"] for n in range(1, 9))
