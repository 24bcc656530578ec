"""dolfiny 0.9.0 (PyPI; its release for dolfinx 0.9), installed outside the repository at benchmark time.

dolfiny is not vendored. `ensure_dolfiny()` pip-installs the pins below with --no-deps into
~/.cache/softshell/peer/dolfiny-0.9.0 (SOFTSHELL_PEER_CACHE overrides the parent), once, and only
`import_dolfiny` puts that directory on sys.path. Its other dependencies (dolfinx, ufl, basix,
numpy, petsc4py, mpi4py, cffi) come from the container, except numba, which dolfiny.localsolver
imports at module level and Debian 13's package list lacks: numba and llvmlite are installed with
it unless the container already has numba. `wheels` installs offline from wheels fetched elsewhere
(`pip download --no-deps -d DIR ...`), for a container whose pip cannot reach PyPI.
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess
import sys
from pathlib import Path

from mpi4py import MPI

DOLFINY_PIN = "dolfiny==0.9.0"
NUMBA_PINS = ("numba==0.61.2", "llvmlite==0.44.0")   # the last numba for NumPy 2.2 (Debian 13) on Python 3.13


def cache_dir() -> Path:
    parent = os.environ.get("SOFTSHELL_PEER_CACHE") or Path.home() / ".cache" / "softshell" / "peer"
    return Path(parent) / "dolfiny-0.9.0"


def ensure_dolfiny(wheels: str | None = None, comm: MPI.Comm = MPI.COMM_WORLD) -> Path:
    """pip install --no-deps --target <cache> dolfiny (+ numba if missing), once; returns the directory."""
    target = cache_dir()
    stamp = target / ".softshell-installed"
    if comm.rank == 0 and not (stamp.exists() and (target / "dolfiny" / "__init__.py").exists()):
        pins = [DOLFINY_PIN] + ([] if importlib.util.find_spec("numba") else list(NUMBA_PINS))
        staging = target.with_name(f"{target.name}.staging-{os.getpid()}")
        shutil.rmtree(staging, ignore_errors=True)
        cmd = [sys.executable, "-m", "pip", "install", "--no-deps", "--disable-pip-version-check",
               "--root-user-action=ignore", "--target", str(staging), *pins]
        cmd += ["--no-index", "--find-links", str(Path(wheels).resolve())] if wheels else ["--retries", "1",
                                                                                            "--timeout", "30"]
        print("installing " + " ".join(pins) + f" into {target}", flush=True)
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            shutil.rmtree(staging, ignore_errors=True)
            tail = "\n".join((proc.stderr or proc.stdout).strip().splitlines()[-4:])
            raise SystemExit(f"error: could not install dolfiny (exit {proc.returncode}):\n  {' '.join(cmd)}\n{tail}\n"
                             f"If this container cannot reach PyPI: `pip download --no-deps --only-binary=:all: "
                             f"--python-version 3.13 --platform manylinux2014_x86_64 -d DIR {' '.join(pins)}` "
                             f"where it can, then --wheels DIR.")
        shutil.rmtree(target, ignore_errors=True)
        target.parent.mkdir(parents=True, exist_ok=True)
        os.replace(staging, target)
        stamp.write_text("\n".join(pins) + "\n")
    comm.barrier()
    return target


def import_dolfiny(target: Path):
    """Import dolfiny from the cache directory, its console output captured (kept for diagnoses)."""
    if str(target) not in sys.path:
        sys.path.insert(0, str(target))
    import dolfiny
    import dolfiny.continuation
    import dolfiny.odeint
    import dolfiny.snesblockproblem

    log: list[str] = []

    def capture(message, *args, **kwargs):
        log.append(str(message))
        del log[:-12]

    dolfiny.continuation.pprint = capture       # Crisfield prints one line per Newton iteration
    dolfiny.snesblockproblem.pprint = capture   # status() prints the failure reason
    dolfiny.peer_log = log
    return dolfiny


