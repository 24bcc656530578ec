"""The same run on 1, 2 and 3 ranks writes the same tables: every column of every row of the
result CSVs equal to 1e-8 relative (to the column's scale). Small meshes, short runs; the runs
are launched with mpirun from the serial test session.

Until the reported strain energy was evaluated without cancellation (forms/energy_evaluation.py),
the unfolding's `strain` and `total` columns differed by 5e-7 between rank counts while every
displacement agreed to 3e-11."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from workflows.run.output import read_csv

from tests.sandbox import cli_env

REPO = Path(__file__).resolve().parent.parent
RUNS = {
    "snap_through": (["--specimen", "B22", "--n-thickness", "1", "--n-meridian", "12", "--corner-refinement", "4",
                      "--no-fields", "--quiet", "--stop-depth", "-0.5"], "path.csv"),
    "unfolding": (["--n-thickness", "1", "--n-meridian", "16", "--n-support", "2", "--t-end", "0.6", "--fields-every",
                   "0", "--quiet"], "timeseries.csv"),
}
RTOL = 1e-8
# The rates (velocities) of the adaptive unfolding are differences of displacements over Δt ~ 1e-3:
# they carry the displacements' round-off times 1/Δt, so 1e-8 of the displacement scale is ~1e-7 of
# theirs; the kinetic energy is quadratic in them.
RATE_COLUMNS, RATE_RTOL = ("rim_v_theta", "rim_v_theta_elastic", "rim_v_R_inner", "kinetic"), 1e-7

pytestmark = pytest.mark.skipif(shutil.which("mpirun") is None, reason="needs mpirun")


def _run(workflow: str, ranks: int, out: Path) -> list[dict]:
    argv, table = RUNS[workflow]
    # ranks on shared cores: do not spin
    env = cli_env(out.parent, OMP_NUM_THREADS="1", OMPI_MCA_mpi_yield_when_idle="1")
    cmd = [sys.executable, "-m", f"workflows.{workflow}", *argv, "--out", str(out)]
    if ranks > 1:
        cmd = ["mpirun", "-n", str(ranks), *cmd]
    proc = subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return read_csv(out / table)


@pytest.mark.parametrize("workflow", sorted(RUNS))
def test_every_column_of_every_row_is_the_same_on_1_2_and_3_ranks(workflow, tmp_path):
    serial = _run(workflow, 1, tmp_path / "n1")
    assert len(serial) > 3
    columns = list(serial[0])
    # (a cell may be empty: the unfolding's energies are evaluated at every 10th step)
    scale = {c: max(abs(r[c]) for r in serial if _number(r[c])) or 1.0 for c in columns if _number(serial[0][c])}
    for ranks in (2, 3):
        rows = _run(workflow, ranks, tmp_path / f"n{ranks}")
        assert len(rows) == len(serial) and list(rows[0]) == columns
        for a, b in zip(serial, rows):
            for c in columns:
                if c in scale and _number(a[c]):
                    tol = RATE_RTOL if c in RATE_COLUMNS else RTOL
                    assert _number(b[c]) and abs(b[c] - a[c]) <= tol * scale[c], (ranks, c, a[c], b[c])
                else:
                    assert b[c] == a[c], (ranks, c)


def _number(value) -> bool:
    return isinstance(value, (int, float))
