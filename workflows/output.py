"""Result files: written beside and renamed into place, so a killed run never leaves half a file.

Everything a workflow writes goes through `atomic_write` (or the CSV/JSON helpers built on it):
the content is written to a temporary file in the same directory, flushed and fsync'ed, then
`os.replace`d over the target — atomic on POSIX. Only rank 0 writes.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import os
import tempfile
from pathlib import Path

from mpi4py import MPI

# SOFTSHELL_RESULTS redirects every result (the tests use it to run the real CLIs in a sandbox).
RESULTS = Path(os.environ.get("SOFTSHELL_RESULTS") or Path(__file__).resolve().parent.parent / "results")


def results_dir(*parts: str, comm: MPI.Comm = MPI.COMM_WORLD) -> Path:
    """results/<parts…>, created (by rank 0) if missing."""
    path = RESULTS.joinpath(*parts)
    if comm.rank == 0:
        path.mkdir(parents=True, exist_ok=True)
    comm.barrier()
    return path


@contextlib.contextmanager
def atomic_write(path: Path, mode: str = "w"):
    """Open a temporary file beside `path`; on success rename it over `path`, else delete it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    try:
        with os.fdopen(fd, mode) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def _finite_or_fail(value, where: str):
    if isinstance(value, (float, int)) and not isinstance(value, bool) and not math.isfinite(value):
        raise ValueError(f"refusing to write a non-finite value ({value}) to {where}")
    return value


def write_json(path: Path, data, comm: MPI.Comm = MPI.COMM_WORLD) -> None:
    """JSON (rank 0), atomic. NaN/inf are refused: a failed number must be reported, not written."""
    if comm.rank != 0:
        return
    text = json.dumps(data, indent=2, sort_keys=False, allow_nan=False, default=_json_default)
    with atomic_write(path) as fh:
        fh.write(text + "\n")


def _json_default(obj):
    if hasattr(obj, "tolist"):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"cannot write {type(obj).__name__} to JSON")


def write_csv(path: Path, rows: list[dict], columns: list[str] | None = None,
              comm: MPI.Comm = MPI.COMM_WORLD) -> None:
    """CSV with a header (rank 0), atomic; non-finite floats are refused."""
    if comm.rank != 0:
        return
    if columns is None:  # the union of the rows' keys, in order of first appearance
        columns = list(dict.fromkeys(k for row in rows for k in row))
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({c: _format(_finite_or_fail(row.get(c, ""), str(path))) for c in columns})
    with atomic_write(path) as fh:
        fh.write(buf.getvalue())


def _format(value):
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):  # also numpy floats: plain, round-trippable decimal text
        return repr(float(value))
    if hasattr(value, "item"):
        return _format(value.item())
    return value


def read_csv(path: Path) -> list[dict]:
    """Rows of a CSV written by write_csv, numbers converted back to float/int/bool."""
    with open(path, newline="") as fh:
        return [{k: _parse(v) for k, v in row.items()} for row in csv.DictReader(fh)]


def _parse(text: str):
    if text in ("True", "False", "true", "false"):
        return text.lower() == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text
