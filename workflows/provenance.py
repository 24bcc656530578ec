"""meta.json: what produced a result (parameters, versions, git revision, machine, wall time)."""

from __future__ import annotations

import datetime
import platform
import subprocess
import sys
from pathlib import Path

from mpi4py import MPI

from workflows.output import open_set_identity, write_json

REPO = Path(__file__).resolve().parent.parent


def git_revision() -> str:
    """HEAD's hash, with '+dirty' when tracked files differ from it ('unknown' outside git)."""
    try:
        rev = subprocess.run(["git", "-C", str(REPO), "rev-parse", "HEAD"], capture_output=True,
                             text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(REPO), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, check=True).stdout.strip()
        return rev + ("+dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def versions() -> dict:
    import basix
    import dolfinx
    import ffcx
    import gmsh
    import petsc4py
    import ufl

    return {
        "python": platform.python_version(),
        "dolfinx": dolfinx.__version__,
        "basix": basix.__version__,
        "ufl": ufl.__version__,
        "ffcx": ffcx.__version__,
        "petsc4py": petsc4py.__version__,
        "gmsh": gmsh.__version__,
    }


def machine(comm: MPI.Comm = MPI.COMM_WORLD) -> dict:
    import os

    return {
        "hostname": platform.node(),
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpus": os.cpu_count(),
        "mpi_ranks": comm.size,
        "omp_num_threads": os.environ.get("OMP_NUM_THREADS", ""),
    }


def provenance(parameters: dict, wall_s: float, comm: MPI.Comm = MPI.COMM_WORLD, **extra) -> dict:
    return {
        "parameters": parameters,
        "wall_s": round(float(wall_s), 3),
        "git_revision": git_revision(),
        "versions": versions(),
        "machine": machine(comm),
        "command": " ".join(sys.argv),
        "created_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        **extra,
    }


def write_meta(directory: Path, parameters: dict, wall_s: float, comm: MPI.Comm = MPI.COMM_WORLD,
               **extra) -> None:
    """meta.json in `directory`; inside a result set being written (workflows.output.ResultSet)
    it also records the run's identity: its fingerprint and the parameters it was computed from."""
    identity = open_set_identity(directory)
    if identity is not None and "identity" not in extra:
        extra["identity"] = identity.as_dict()
    write_json(Path(directory) / "meta.json", provenance(parameters, wall_s, comm, **extra), comm)
