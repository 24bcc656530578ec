"""The environment of a workflow a test runs in a subprocess, its results in a sandbox."""

from __future__ import annotations

import os
from pathlib import Path


def cli_env(results: Path, **extra: str) -> dict:
    """os.environ with the results redirected to `results`, not marked as inside container/run's
    rootfs (where an --out under /tmp is refused: it would vanish), without the caller's
    PETSC_OPTIONS, and with `extra` (e.g. PETSC_OPTIONS) over it."""
    env = {**os.environ, "SOFTSHELL_RESULTS": str(results)}
    env.pop("SOFTSHELL_CONTAINER", None)
    env.pop("PETSC_OPTIONS", None)
    return {**env, **extra}
