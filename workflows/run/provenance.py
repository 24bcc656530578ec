"""meta.json: what produced a result (parameters, versions, git revision, machine, wall time)."""

from __future__ import annotations

import datetime
import os
import platform
import shlex
import subprocess
import sys
from pathlib import Path

from mpi4py import MPI

from workflows.run.output import open_set_identity, write_json

REPO = Path(__file__).resolve().parents[2]


def git_revision() -> str:
    """HEAD's hash, with '+dirty' when the code differs from it ('unknown' outside git).

    "The code" is every tracked file and every untracked, not ignored file (a new module a run
    imports), except results/ and the Markdown documentation. results/ is left out on purpose:
    regenerating the report rewrites it, so a figure drawn after `git commit` of the code and before
    the commit of the figures is still reproducible from HEAD, and records HEAD clean (the text of a
    README cannot change a number). Each result folder's own meta.json records the revision its
    data were computed at (figures copy those too: workflows.figures.style.save).
    """
    try:
        rev = _git("rev-parse", "HEAD")
        dirty = _git("status", "--porcelain", "--untracked-files=normal", "--", ".", ":(exclude)results",
                     ":(exclude)*.md")
        return rev + ("+dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def _git(*args: str) -> str:
    return subprocess.run(["git", "-C", str(REPO), *args], capture_output=True, text=True, check=True).stdout.strip()


def relative(path) -> str:
    """A path as written into provenance: relative to the repository when inside it (no checkout
    path leaks into committed files), else as given."""
    p = Path(path)
    try:
        return str(p.resolve().relative_to(REPO))
    except (ValueError, OSError):
        return str(path)


def command_line(argv: list[str] | None = None) -> str:
    """The command that is running, as a user would type it from the repository root:
    `python3 -m workflows.x ARGS` for a module, repository paths relative."""
    argv = list(sys.argv if argv is None else argv)
    main = sys.modules.get("__main__")
    spec = getattr(main, "__spec__", None)
    head = [f"python3 -m {spec.name}"] if spec is not None and spec.name else ["python3", relative(argv[0])]
    args = [relative(a) if (a.startswith("/") and Path(a).exists()) else a for a in argv[1:]]
    env = os.environ.get("PETSC_OPTIONS", "").strip()       # PETSc reads them too: part of the command
    return " ".join(([f"PETSC_OPTIONS={shlex.quote(env)}"] if env else []) + head + args)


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
        "command": command_line(),
        "created_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        **extra,
    }


def write_meta(directory: Path, parameters: dict, wall_s: float, comm: MPI.Comm = MPI.COMM_WORLD,
               **extra) -> None:
    """meta.json in `directory`; inside a result set being written (workflows.run.output.ResultSet)
    it also records the run's identity: its fingerprint and the parameters it was computed from."""
    identity = open_set_identity(directory)
    if identity is not None and "identity" not in extra:
        extra["identity"] = identity.as_dict()
    write_json(Path(directory) / "meta.json", provenance(parameters, wall_s, comm, **extra), comm)
