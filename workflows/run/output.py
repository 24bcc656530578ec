"""Result files: whole result sets, each file written beside and renamed into place.

One file: `atomic_write` writes a temporary file in the same directory, flushes and fsyncs it,
then `os.replace`s it over the target — atomic on POSIX, so a killed run never leaves half a file.
Files are created 0666 & ~umask (0644 under the usual umask), like any file a program writes.

One case (a result set: path.csv, summary.json, meta.json, …): `ResultSet` writes every file
into a sibling staging folder `.<case>.partial/` and, once all of them are there, writes a
`manifest.json` (each file's size and sha256, the run's fingerprint) and swaps the staging folder
with the case's folder in one atomic `renameat2(RENAME_EXCHANGE)` (Linux ≥ 3.15; elsewhere two
renames, with the window in between repaired by the next writer). A reader therefore finds the
old set or the new one, never a mix — a kill -9 at any moment leaves the old set in place and at
worst a staging folder, which the next run of the case removes (or `--resume` continues from).
Why a staging folder and not only a manifest written last: with a manifest alone the first new
file would already replace an old one, and the reader could only say "damaged" where the
staging folder lets it keep reading the complete old set.

The readers (`read_csv`, `read_json`, `read_npz`) verify a file against its folder's manifest
when there is one (results written before manifests existed have none and are read as they are),
retry once across a concurrent swap, and refuse — ParameterError, exit 2 — a file that the
manifest does not vouch for (altered by hand, or the remains of a damaged folder). Within one
process, every file read from a folder must come from the same set: if the folder is swapped
between two reads, the second read says so instead of mixing two runs.

Only rank 0 writes result files; every rank writes its own checkpoint slot into the staging folder.
"""

from __future__ import annotations

import contextlib
import csv
import ctypes
import errno
import hashlib
import io
import json
import math
import os
import shutil
import tempfile
import time
from pathlib import Path

from mpi4py import MPI

from parameters import ParameterError

# SOFTSHELL_RESULTS redirects every result (the tests use it to run the real CLIs in a sandbox).
RESULTS = Path(os.environ.get("SOFTSHELL_RESULTS") or Path(__file__).resolve().parents[2] / "results")

MANIFEST = "manifest.json"
# per-run bulk that is regenerated, never committed, and not part of a set's manifest
UNLISTED_DIRS = ("fields", "checkpoints", "runs")


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


FILE_MODE = 0o666 & ~_umask()
DIR_MODE = 0o777 & ~_umask()


def result_path(*parts: str) -> Path:
    """results/<parts…> (read at call time: the tests redirect RESULTS), nothing created."""
    return RESULTS.joinpath(*parts)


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
        os.fchmod(fd, FILE_MODE)
        with os.fdopen(fd, mode) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


# --- whole result sets ------------------------------------------------------------------------
_RENAME_EXCHANGE = 2
_AT_FDCWD = -100
try:
    _libc = ctypes.CDLL(None, use_errno=True)
    _renameat2 = _libc.renameat2
    _renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
except (OSError, AttributeError):
    _renameat2 = None


def exchange(a: Path, b: Path) -> bool:
    """Swap two directories atomically; False where the system cannot (then nothing happened)."""
    if _renameat2 is None:
        return False
    if _renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP, errno.EPERM):
        return False
    raise OSError(err, os.strerror(err), str(a))


def staging_dir(final: Path) -> Path:
    """The staging folder of a result set: a hidden sibling, `.<name>.partial`."""
    final = Path(final)
    return final.parent / f".{final.name}.partial"


def unfinished_checkpoints(final: Path) -> Path | None:
    """The checkpoints/ of an unfinished run (interrupted, or failed) staged beside the result set
    `final`: its latest.json there and no manifest (a staged set is committed by its manifest)."""
    staged = staging_dir(final)
    checkpoints = staged / "checkpoints"
    if (checkpoints / "latest.json").is_file() and not (staged / MANIFEST).exists():
        return checkpoints
    return None


def json_or_empty(path: Path) -> dict:
    """A JSON object file as a dict; {} if it is missing, unreadable or not an object (for what a
    folder holds, before it is known to be a result set: no manifest to verify it against)."""
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def read_finished(folder: Path, read, comm: MPI.Comm = MPI.COMM_WORLD):
    """`read(folder)` (of a finished run's committed files) on rank 0, for every rank: what a
    --resume of a finished run returns; a file it cannot read refuses the --resume."""
    value, error = None, None
    if comm.rank == 0:
        try:
            value = read(Path(folder))
        except (OSError, ParameterError) as exc:
            error = exc
    value, error = comm.bcast((value, error), root=0)
    if error is not None:
        raise error if isinstance(error, ParameterError) else \
            ParameterError("resume", str(folder), f"a finished run whose results can be read ({error})")
    return value


def _retired_dir(final: Path) -> Path:
    return final.parent / f".{final.name}.retired"


def _fsync_dir(path: Path) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def repair(final: Path) -> None:
    """Finish what a writer killed between its two renames left (systems without an atomic
    exchange): the case folder missing, its complete new set staged or its old set retired."""
    final = Path(final)
    if final.exists():
        if _retired_dir(final).exists():
            shutil.rmtree(_retired_dir(final), ignore_errors=True)
        return
    staged, retired = staging_dir(final), _retired_dir(final)
    if (staged / MANIFEST).exists():
        os.rename(staged, final)
    elif retired.exists():
        os.rename(retired, final)


def _listed_files(root: Path) -> list[Path]:
    out = []
    for dirpath, dirnames, filenames in os.walk(root):
        rel_dir = Path(dirpath).relative_to(root)
        if rel_dir == Path("."):
            dirnames[:] = [d for d in dirnames if d not in UNLISTED_DIRS and not d.startswith(".")]
        else:
            dirnames[:] = [d for d in dirnames if not d.startswith(".")]
        for name in filenames:
            if name.startswith(".") or (rel_dir == Path(".") and name == MANIFEST):
                continue
            out.append(rel_dir / name)
    return sorted(out)


def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


_OPEN_SETS: dict[Path, "ResultSet"] = {}


class ResultSet:
    """The files of one case, written together (see the module docstring).

        rs = ResultSet(folder, identity, comm, resume=False)
        out = rs.path                   # the staging folder: write everything here
        …
        rs.commit()                     # manifest, then one swap into `folder`
                                        # (or rs.abandon(): a failed run leaves at most its checkpoint)

    On a resumed run the staging folder of the interrupted run is reused (its checkpoints);
    if there is none, the checkpoints of the finished set in `folder` are copied into a fresh one.
    A second run writing the same case at the same time is refused (a lock beside the folder)."""

    def __init__(self, final: Path, identity=None, comm: MPI.Comm = MPI.COMM_WORLD, resume: bool = False):
        self.final = Path(final)
        self.comm = comm
        self.identity = identity
        self.path = staging_dir(self.final)
        self._lock = None
        error = None
        if comm.rank == 0:
            try:
                self._begin(resume)
            except (OSError, ParameterError) as exc:
                error = exc
        error = comm.bcast(error, root=0)
        if error is not None:
            if isinstance(error, ParameterError):
                raise error
            raise ParameterError("out", str(self.final), f"a folder this run can write ({error.strerror or error})")
        comm.barrier()
        _OPEN_SETS[self.path.resolve()] = self

    def _begin(self, resume: bool) -> None:
        import fcntl

        parent = self.final.parent
        parent.mkdir(parents=True, exist_ok=True)
        lock_path = parent / f".{self.final.name}.lock"
        self._lock = open(lock_path, "w")
        try:
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            self._lock.close()
            self._lock = None
            raise ParameterError("out", str(self.final), "a case no other run is writing at the same time "
                                 f"(another process holds {lock_path})") from None
        repair(self.final)
        staged = self.path
        leftover = staged.exists() and (staged / MANIFEST).exists()   # a complete set, never resumed from
        if staged.exists() and (leftover or not resume):
            shutil.rmtree(staged)
        if not staged.exists():
            staged.mkdir(mode=DIR_MODE)
            os.chmod(staged, DIR_MODE)
            old = self.final / "checkpoints"
            if resume and old.is_dir():
                shutil.copytree(old, staged / "checkpoints")

    def commit(self) -> Path:
        """Write the manifest and swap the staged set into place; returns the case's folder."""
        self.comm.barrier()
        error = None
        if self.comm.rank == 0:
            try:
                self._commit()
            except OSError as exc:
                error = exc
        error = self.comm.bcast(error, root=0)
        _OPEN_SETS.pop(self.path.resolve(), None)
        _SEEN_SETS.pop(self.final.resolve(), None)      # this process replaced it: no mixing to report
        if error is not None:
            raise error
        self.comm.barrier()
        return self.final

    def _commit(self) -> None:
        staged, final = self.path, self.final
        files = {}
        for rel in _listed_files(staged):
            data = (staged / rel).read_bytes()
            files[rel.as_posix()] = {"bytes": len(data), "sha256": _sha256(data)}
        manifest = {"files": files, "fingerprint": getattr(self.identity, "fingerprint", None),
                    "written_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
        with atomic_write(staged / MANIFEST) as fh:
            fh.write(json.dumps(manifest, indent=1, sort_keys=True) + "\n")
        _fsync_dir(staged)
        if final.exists():
            if exchange(staged, final):
                shutil.rmtree(staged, ignore_errors=True)        # the old set, now staged
            else:
                retired = _retired_dir(final)
                shutil.rmtree(retired, ignore_errors=True)
                os.rename(final, retired)
                os.rename(staged, final)
                shutil.rmtree(retired, ignore_errors=True)
        else:
            os.rename(staged, final)
        _fsync_dir(final.parent)
        if self._lock is not None:
            self._lock.close()
            self._lock = None

    def abandon(self) -> None:
        """Give up the set of a run that failed before it could commit it (collective): its staging
        folder is removed, except a checkpoint in it (checkpoints/ with its latest.json: the last
        converged state, which the failure's diagnosis names), kept alone; the lock is released.
        No empty staging folder and no half-written file stays behind."""
        key = self.path.resolve()
        self.comm.barrier()
        if self.comm.rank == 0:
            staged = self.path
            if (staged / "checkpoints" / "latest.json").is_file():
                for entry in staged.iterdir():
                    if entry.name == "checkpoints":
                        continue
                    if entry.is_dir() and not entry.is_symlink():
                        shutil.rmtree(entry, ignore_errors=True)
                    else:
                        with contextlib.suppress(FileNotFoundError):
                            entry.unlink()
            else:
                shutil.rmtree(staged, ignore_errors=True)
            if self._lock is not None:
                self._lock.close()
                self._lock = None
        _OPEN_SETS.pop(key, None)
        self.comm.barrier()


def discard_empty_open_sets() -> None:
    """Remove the staging folders of this process's open result sets that hold no file yet (input
    refused after a set was opened, e.g. a mesh gmsh cannot make: nothing half-written is left),
    and release their locks; a staging folder with files in it (checkpoints) is kept."""
    for rs in _OPEN_SETS.values():
        if rs.comm.rank == 0 and rs.path.is_dir() and not any(p.is_file() for p in rs.path.rglob("*")):
            shutil.rmtree(rs.path, ignore_errors=True)
    release_open_sets()


def release_open_sets() -> None:
    """Give up the result sets this process left open (an interrupted run inside a longer-lived
    process, e.g. a notebook): their locks are released and their staging folders kept, so that a
    --resume (or resume=True) continues from their checkpoints."""
    for rs in list(_OPEN_SETS.values()):
        if rs._lock is not None:
            rs._lock.close()
            rs._lock = None
    _OPEN_SETS.clear()


def begin_set(*parts: str, comm: MPI.Comm = MPI.COMM_WORLD, identity=None) -> ResultSet:
    """A result set for results/<parts…> (a study's folder): write into `.path`, then `commit()`."""
    if identity is None:
        from workflows.run.identity import RunIdentity

        identity = RunIdentity("/".join(parts), {})
    return ResultSet(result_path(*parts), identity, comm)


def open_set_identity(directory: Path):
    """The identity of the result set being written in `directory` (a staging folder), if any."""
    rs = _OPEN_SETS.get(Path(directory).resolve())
    return None if rs is None else rs.identity


# --- writers ----------------------------------------------------------------------------------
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


# --- readers ----------------------------------------------------------------------------------
_SEEN_SETS: dict[Path, str] = {}


def forget_sets() -> None:
    """Forget which sets this process has read (a long-lived reader that expects new runs)."""
    _SEEN_SETS.clear()


def _manifest_for(path: Path) -> tuple[Path, dict] | None:
    """(set folder, manifest) of the nearest folder above `path` whose manifest lists it."""
    path = Path(path).resolve()
    for folder in path.parents:
        mf = folder / MANIFEST
        if mf.is_file():
            try:
                manifest = json.loads(mf.read_text())
            except (OSError, ValueError):
                raise ParameterError("results", str(folder), f"a result set with a readable {MANIFEST} "
                                     "(it is damaged: rerun the case)") from None
            rel = path.relative_to(folder).as_posix()
            if rel in manifest.get("files", {}):
                return folder, manifest
            if rel.split("/", 1)[0] not in UNLISTED_DIRS:
                raise ParameterError("results", str(path), f"a file of the result set in {folder} (its {MANIFEST} "
                                     "does not list it: left by another run, or copied in by hand)")
            return None
        if folder == RESULTS.resolve() or folder == folder.parent:
            return None
    return None


def read_verified(path: Path) -> bytes:
    """The bytes of a result file, vouched for by its set's manifest (see the module docstring)."""
    path = Path(path)
    for attempt in range(3):
        found = _manifest_for(path)
        data = path.read_bytes()
        if found is None:
            return data
        folder, manifest = found
        entry = manifest["files"][path.resolve().relative_to(folder).as_posix()]
        if _sha256(data) == entry["sha256"]:
            set_id = _sha256(json.dumps(manifest, sort_keys=True).encode())
            seen = _SEEN_SETS.setdefault(folder, set_id)
            if seen != set_id:
                raise ParameterError("results", str(folder), "one result set for the whole read (it was replaced "
                                     "by a new run while this program read it: run this program again)")
            return data
        time.sleep(0.05 * (attempt + 1))     # a swap in progress: read both again
    raise ParameterError("results", str(path), f"a file matching its result set's {MANIFEST} (it differs: altered "
                         "after the run, or a damaged folder; rerun the case)")


def read_csv(path: Path) -> list[dict]:
    """Rows of a CSV written by write_csv, numbers converted back to float/int/bool."""
    text = read_verified(path).decode()
    return [{k: _parse(v) for k, v in row.items()} for row in csv.DictReader(io.StringIO(text, newline=""))]


def read_json(path: Path):
    """A JSON result file (verified against its set's manifest)."""
    return json.loads(read_verified(path))


def read_npz(path: Path) -> dict:
    """The arrays of an .npz result file (verified), loaded into memory."""
    import numpy as np

    with np.load(io.BytesIO(read_verified(path))) as data:
        return {k: data[k] for k in data.files}


def _parse(text: str):
    if text in ("True", "False", "true", "false"):
        return text.lower() == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text
