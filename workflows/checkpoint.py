"""Checkpoints of a run that can be killed at any moment and resumed exactly.

Why our own small format and not adios4dolfinx: a resumed path must continue bit-for-bit from the
state it stopped at, and adios4dolfinx 0.9 reads a function back correctly only onto the mesh it
re-reads from its own file, not onto the scene's freshly gmsh-built mesh (checked here: the
values come back permuted); re-interpolating would change the state. So each rank stores its
owned dof values as .npz (a few kB, well under a millisecond) with a fingerprint of its dof
coordinates; resume checks the fingerprint, so a checkpoint is never read into a different mesh,
degree or partition — it says so instead.

Two slots are written alternately and a small `latest.json` (rank 0, atomic, after every rank
has written) names the complete one: a kill during a write leaves the previous checkpoint usable.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
from mpi4py import MPI

from workflows.output import atomic_write, write_json


class CheckpointMismatch(RuntimeError):
    """The checkpoint was written for another mesh, space or number of ranks."""


def layout_fingerprint(function_space, comm: MPI.Comm) -> str:
    """Hash of this rank's mesh nodes, its dof range and the space's size (works for mixed spaces)."""
    msh = function_space.mesh
    imap = function_space.dofmap.index_map
    h = hashlib.sha256(np.round(msh.geometry.x, 10).tobytes())
    h.update(f"range={imap.local_range};global={imap.size_global};bs={function_space.dofmap.index_map_bs};"
             f"element={function_space.ufl_element()};ranks={comm.size}".encode())
    return h.hexdigest()[:24]


class Checkpoint:
    """Alternating two-slot checkpoint in `directory` for arrays of one function space layout."""

    def __init__(self, directory: Path, function_space, comm: MPI.Comm = MPI.COMM_WORLD):
        self.dir = Path(directory)
        self.comm = comm
        self.fingerprint = layout_fingerprint(function_space, comm)
        if comm.rank == 0:
            self.dir.mkdir(parents=True, exist_ok=True)
        comm.barrier()

    def _slot_file(self, slot: str) -> Path:
        return self.dir / f"slot{slot}_rank{self.comm.rank}.npz"

    def latest(self) -> dict | None:
        path = self.dir / "latest.json"
        if not path.exists():
            return None
        with open(path) as fh:
            return json.load(fh)

    def save(self, arrays: dict[str, np.ndarray], scalars: dict) -> None:
        """Write this rank's arrays into the free slot, then (rank 0) point latest.json at it."""
        latest = self.comm.bcast(self.latest() if self.comm.rank == 0 else None, root=0)
        slot = "B" if latest and latest.get("slot") == "A" else "A"
        with atomic_write(self._slot_file(slot), "wb") as fh:
            np.savez(fh, fingerprint=np.array(self.fingerprint), **arrays)
        self.comm.barrier()
        write_json(self.dir / "latest.json", {"slot": slot, "ranks": self.comm.size, **scalars}, self.comm)
        self.comm.barrier()

    def load(self) -> tuple[dict[str, np.ndarray], dict]:
        """(this rank's arrays, the scalars) of the latest complete checkpoint."""
        latest = self.comm.bcast(self.latest() if self.comm.rank == 0 else None, root=0)
        if latest is None:
            raise FileNotFoundError(f"no checkpoint in {self.dir}")
        if latest.get("ranks") != self.comm.size:
            raise CheckpointMismatch(f"checkpoint in {self.dir} was written by {latest.get('ranks')} ranks, "
                                     f"this run has {self.comm.size}")
        with np.load(self._slot_file(latest["slot"])) as data:
            arrays = {k: data[k] for k in data.files if k != "fingerprint"}
            fingerprint = str(data["fingerprint"])
        ok = self.comm.allreduce(fingerprint == self.fingerprint, op=MPI.LAND)
        if not ok:
            raise CheckpointMismatch(f"checkpoint in {self.dir} belongs to another mesh or partition "
                                     f"(dof layout fingerprint differs); rerun without --resume")
        return arrays, latest
