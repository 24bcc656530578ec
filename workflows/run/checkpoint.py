"""Checkpoints of a run that can be killed at any moment and resumed exactly — or refused.

Why our own small format and not adios4dolfinx: a resumed path must continue bit-for-bit from the
state it stopped at, and adios4dolfinx 0.9 reads a function back correctly only onto the mesh it
re-reads from its own file, not onto the scene's freshly gmsh-built mesh (checked here: the
values come back permuted); re-interpolating would change the state. So each rank stores its
owned dof values as .npz (a few kB, well under a millisecond) with a fingerprint of its dof
coordinates.

Two slots are written alternately and a small `latest.json` (rank 0, atomic, after every rank
has written) names the complete one, with the sha256 of every rank's slot file and a sequence
number that is also inside the slot: a kill during a write leaves the previous checkpoint usable,
and a truncated or altered slot, a latest.json pointing at the other (older) slot, or a latest.json
that is not JSON are all recognised. `identity.json` holds what the state was computed from: the
run's identity (workflows.run.identity: every parameter that can change a number) and the code
(every repository module the run imported, the library versions).

`load` refuses — `CheckpointRefused`, a ParameterError, so exit 2 with one line — a checkpoint
written for other parameters (naming the first that differs), by other code (naming the module),
by another number of ranks, for another mesh or partition, or one that is damaged.
"""

from __future__ import annotations

import hashlib
import io
import json
import zipfile
from pathlib import Path

import numpy as np
from mpi4py import MPI

from parameters import ParameterError
from workflows.run.identity import RunIdentity, code_difference, code_identity
from workflows.run.output import MANIFEST, atomic_write, json_or_empty, staging_dir, unfinished_checkpoints, write_json


class CheckpointRefused(ParameterError):
    """A checkpoint that must not be continued from: another run's, other code's, or damaged."""

    def __init__(self, directory: Path, why: str):
        super().__init__("resume", str(directory), f"a checkpoint of this very run, intact ({why}); "
                         "rerun without --resume, or resume with the checkpoint's parameters")


_SLOT_MISMATCH = "slot {slot} does not match its checksum (truncated, altered, or latest.json names the wrong slot)"

# the old name (a mismatch of mesh or partition is one of the refusals)
CheckpointMismatch = CheckpointRefused


def layout_fingerprint(function_space, comm: MPI.Comm) -> str:
    """Hash of this rank's mesh nodes, its dof range and the space's size (works for mixed spaces)."""
    msh = function_space.mesh
    imap = function_space.dofmap.index_map
    h = hashlib.sha256(np.round(msh.geometry.x, 10).tobytes())
    h.update(f"range={imap.local_range};global={imap.size_global};bs={function_space.dofmap.index_map_bs};"
             f"element={function_space.ufl_element()};ranks={comm.size}".encode())
    return h.hexdigest()[:24]


def staging_or_final_checkpoints(folder: Path) -> Path:
    """Where a resumed run of the case in `folder` finds its checkpoint: the staging folder of
    the interrupted run, else (a finished set) the case's own checkpoints/."""
    staged = staging_dir(folder) / "checkpoints"
    if staged.is_dir() and not (staging_dir(folder) / MANIFEST).exists():
        return staged
    return Path(folder) / "checkpoints"


def finished_run(folder: Path, identity: RunIdentity) -> bool:
    """Does `folder` hold the run `identity` finished — its result set committed there (the
    manifest's fingerprint, or meta.json's for a set written before manifests) and no unfinished
    run of it staged beside (an interrupted rerun, whose checkpoint a --resume continues)? A
    --resume of a finished run has nothing to continue: it leaves the folder as it is."""
    folder = Path(folder)
    if unfinished_checkpoints(folder) is not None:
        return False
    if (folder / MANIFEST).exists():
        held = json_or_empty(folder / MANIFEST).get("fingerprint")
    else:
        meta_identity = json_or_empty(folder / "meta.json").get("identity")
        held = meta_identity.get("fingerprint") if isinstance(meta_identity, dict) else None
    return held is not None and held == identity.fingerprint


def check_resume(folder: Path, identity: RunIdentity, comm: MPI.Comm = MPI.COMM_WORLD) -> bool:
    """Before any work, refuse (CheckpointRefused) a --resume of the run in `folder` whose
    checkpoint is missing, damaged, another run's or other code's; return whether the run is
    finished (finished_run): then the --resume changes nothing and loads nothing, and its own
    checkpoints may be missing."""
    finished = finished_run(folder, identity)
    check_resumable(Path(folder) / "checkpoints" if finished else staging_or_final_checkpoints(folder), identity,
                    comm, missing_ok=finished)
    return finished


def check_resumable(directory: Path, identity: RunIdentity | None, comm: MPI.Comm = MPI.COMM_WORLD,
                    missing_ok: bool = False) -> None:
    """Refuse (CheckpointRefused) at once — before the scene is built or anything solved — a
    checkpoint in `directory` that is missing (unless `missing_ok`: a finished run's, which a
    --resume does not load), damaged (latest.json, every rank's slot against its checksum),
    another run's or other code's; the number of ranks and the mesh layout are checked by
    `Checkpoint.load`."""
    probe = Checkpoint.__new__(Checkpoint)
    probe.dir, probe.comm, probe.identity = Path(directory), comm, identity
    latest, problem = None, None
    if comm.rank == 0:
        try:
            latest = probe.latest()
            if latest is not None:
                probe._check_slots(latest)
        except CheckpointRefused as exc:
            problem = exc
    latest, problem = comm.bcast((latest, problem), root=0)
    if problem is not None:
        raise problem
    if latest is None:
        if missing_ok:
            return
        raise CheckpointRefused(directory, f"there is no checkpoint in {directory}")
    probe._check_identity()


class Checkpoint:
    """Alternating two-slot checkpoint in `directory` for arrays of one function space layout,
    belonging to the run `identity` (a RunIdentity; None: not checked, for scripts and tests)."""

    def __init__(self, directory: Path, function_space, comm: MPI.Comm = MPI.COMM_WORLD,
                 identity: RunIdentity | None = None):
        self.dir = Path(directory)
        self.comm = comm
        self.identity = identity
        self.fingerprint = layout_fingerprint(function_space, comm)
        if comm.rank == 0:
            self.dir.mkdir(parents=True, exist_ok=True)
        comm.barrier()
        self._identity_written = False

    def _slot_file(self, slot: str, rank: int | None = None) -> Path:
        return self.dir / f"slot{slot}_rank{self.comm.rank if rank is None else rank}.npz"

    def latest(self) -> dict | None:
        """latest.json, or None if there is none; raises CheckpointRefused if it is not readable."""
        path = self.dir / "latest.json"
        if not path.exists():
            return None
        try:
            data = json.loads(path.read_text())
        except (OSError, ValueError) as exc:
            raise CheckpointRefused(self.dir, f"latest.json is damaged: {exc}") from None
        if not isinstance(data, dict) or data.get("slot") not in ("A", "B"):
            raise CheckpointRefused(self.dir, "latest.json does not name a slot")
        return data

    def _write_identity(self) -> None:
        if self._identity_written:
            return
        write_json(self.dir / "identity.json",
                   {"run": self.identity.as_dict() if self.identity is not None else None, "code": code_identity()},
                   self.comm)
        self._identity_written = True

    def save(self, arrays: dict[str, np.ndarray], scalars: dict) -> None:
        """Write this rank's arrays into the free slot, then (rank 0) point latest.json at it."""
        self._write_identity()
        latest = None
        if self.comm.rank == 0:
            try:
                latest = self.latest()
            except CheckpointRefused:
                latest = None     # a damaged pointer is replaced by this save
        latest = self.comm.bcast(latest, root=0)
        slot = "B" if latest and latest.get("slot") == "A" else "A"
        sequence = int(latest.get("sequence", 0)) + 1 if latest else 1
        buf = io.BytesIO()
        np.savez(buf, fingerprint=np.array(self.fingerprint), sequence=np.array(sequence), **arrays)
        data = buf.getvalue()
        with atomic_write(self._slot_file(slot), "wb") as fh:
            fh.write(data)
        checksums = self.comm.gather(hashlib.sha256(data).hexdigest(), root=0)
        write_json(self.dir / "latest.json", {"slot": slot, "ranks": self.comm.size, "sequence": sequence,
                                              "checksums": checksums, **scalars}, self.comm)
        self.comm.barrier()

    def _check_slots(self, latest: dict) -> None:
        """(One process) every rank's slot named by `latest` against its checksum."""
        checksums = latest.get("checksums")
        if not isinstance(checksums, list) or not checksums:
            raise CheckpointRefused(self.dir, "latest.json has no checksum for every rank")
        for rank, checksum in enumerate(checksums):
            try:
                data = self._slot_file(latest["slot"], rank).read_bytes()
            except OSError:
                data = b""
            if hashlib.sha256(data).hexdigest() != checksum:
                raise CheckpointRefused(self.dir, _SLOT_MISMATCH.format(slot=latest["slot"]))

    def _refuse_unless(self, ok: bool, why: str) -> None:
        if not self.comm.allreduce(bool(ok), op=MPI.LAND):
            raise CheckpointRefused(self.dir, why)

    def _check_identity(self) -> None:
        why = None
        if self.comm.rank == 0:
            path = self.dir / "identity.json"
            try:
                saved = json.loads(path.read_text())
            except (OSError, ValueError):
                saved = None
            if not isinstance(saved, dict):
                why = "its identity.json is missing or damaged"
            else:
                if self.identity is not None:
                    run = saved.get("run") or {}
                    diff = self.identity.difference(run)
                    if diff is not None:
                        name, mine, theirs = diff
                        why = f"it was written with {name} = {theirs!r}, this run has {name} = {mine!r}"
                if why is None:
                    changed = code_difference(saved.get("code") or {})
                    if changed is not None:
                        why = f"the code changed since it was written: {changed}"
        why = self.comm.bcast(why, root=0)
        if why is not None:
            raise CheckpointRefused(self.dir, why)

    def load(self) -> tuple[dict[str, np.ndarray], dict]:
        """(this rank's arrays, the scalars) of the latest complete checkpoint."""
        latest, problem = None, None
        if self.comm.rank == 0:
            try:
                latest = self.latest()
            except CheckpointRefused as exc:
                problem = exc
        latest, problem = self.comm.bcast((latest, problem), root=0)
        if problem is not None:
            raise problem
        if latest is None:
            raise CheckpointRefused(self.dir, f"there is no checkpoint in {self.dir}")
        self._check_identity()
        if latest.get("ranks") != self.comm.size:
            raise CheckpointRefused(self.dir, f"it was written by {latest.get('ranks')} ranks, this run has "
                                    f"{self.comm.size}")
        checksums = latest.get("checksums")
        if not isinstance(checksums, list) or len(checksums) != self.comm.size:
            raise CheckpointRefused(self.dir, "latest.json has no checksum for every rank")
        try:
            data = self._slot_file(latest["slot"]).read_bytes()
        except OSError:
            data = b""
        self._refuse_unless(hashlib.sha256(data).hexdigest() == checksums[self.comm.rank],
                            _SLOT_MISMATCH.format(slot=latest["slot"]))
        arrays, fingerprint, sequence, unreadable = {}, "", -1, None
        try:
            with np.load(io.BytesIO(data)) as npz:
                arrays = {k: npz[k] for k in npz.files if k not in ("fingerprint", "sequence")}
                fingerprint = str(npz["fingerprint"])
                sequence = int(npz["sequence"])
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
            unreadable = str(exc)
        self._refuse_unless(unreadable is None, f"slot {latest['slot']} cannot be read ({unreadable})")
        self._refuse_unless(sequence == latest.get("sequence"), "latest.json names another save than its slot holds")
        self._refuse_unless(fingerprint == self.fingerprint, "it belongs to another mesh or partition (dof "
                            "layout fingerprint differs)")
        return arrays, latest
