"""gmsh → dolfinx plumbing shared by every geometry: one rank builds, all ranks receive."""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
from enum import IntEnum

import gmsh
from dolfinx import mesh as dmesh
from dolfinx.io import gmshio
from mpi4py import MPI

from parameters import ParameterError, check_choice, check_positive_int

GMSH_RANK = 0
CELL_KINDS = ("quadrilateral", "triangle")


@dataclass(frozen=True)
class MeshedDomain:
    """A dolfinx mesh with its cell and facet markers and the enum that names them."""

    mesh: dmesh.Mesh
    cell_tags: dmesh.MeshTags
    facet_tags: dmesh.MeshTags
    markers: type[IntEnum]
    description: dict

    def num_cells(self) -> int:
        imap = self.mesh.topology.index_map(self.mesh.topology.dim)
        return imap.size_global


@contextlib.contextmanager
def gmsh_model(name: str, comm: MPI.Comm):
    """Initialise gmsh on the building rank only (quietly) and finalise it afterwards."""
    building = comm.rank == GMSH_RANK
    if building:
        if gmsh.isInitialized():
            gmsh.finalize()
        gmsh.initialize(interruptible=False)
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.Verbosity", 1)
        gmsh.model.add(name)
    try:
        yield building
    finally:
        if building:
            gmsh.finalize()


def check_mesh_controls(owner: str, order: int, cell: str, **counts) -> None:
    """Validate element counts (integers ≥ 1), geometry order (1 or 2) and the cell kind."""
    for name, value in counts.items():
        check_positive_int(name, value, owner)
    check_choice("order", order, (1, 2), owner)
    check_choice("cell", cell, CELL_KINDS, owner)


def generate(dim: int, order: int, cell: str) -> None:
    """Mesh the current gmsh model: recombine to quads if asked, then raise the geometry order."""
    if cell == "quadrilateral":
        gmsh.option.setNumber("Mesh.RecombineAll", 1)
        gmsh.option.setNumber("Mesh.RecombinationAlgorithm", 1)  # Blossom: quads only
    gmsh.model.mesh.generate(dim)
    if order > 1:
        gmsh.option.setNumber("Mesh.SecondOrderIncomplete", 0)
        gmsh.model.mesh.setOrder(order)


def to_dolfinx(comm: MPI.Comm, markers: type[IntEnum], description: dict, gdim: int = 2) -> MeshedDomain:
    """Hand the gmsh model on GMSH_RANK to dolfinx (distributed over `comm`)."""
    mixed = None
    if comm.rank == GMSH_RANK:
        # gmsh's recombination can leave triangles among the quadrilaterals of a coarse mesh, which
        # dolfinx's gmshio does not take (an assertion deep inside it): a one-line refusal instead
        types = gmsh.model.mesh.getElementTypes(gmsh.model.getDimension())
        if len(types) > 1:
            mixed = {gmsh.model.mesh.getElementProperties(t)[0]: len(gmsh.model.mesh.getElementsByType(t)[0])
                     for t in types}
    mixed = comm.bcast(mixed, root=GMSH_RANK)
    if mixed:
        kinds = ", ".join(f"{n} {name}" for name, n in mixed.items())
        raise ParameterError("cell", description.get("cell", "quadrilateral"),
                             f"a mesh of one cell kind (gmsh made this one of {kinds}): refine it (e.g. a larger "
                             "--n-meridian) or use --cell triangle")
    msh, cell_tags, facet_tags = gmshio.model_to_mesh(gmsh.model if comm.rank == GMSH_RANK else None,
                                                      comm, GMSH_RANK, gdim=gdim)
    msh.topology.create_connectivity(msh.topology.dim - 1, msh.topology.dim)
    return MeshedDomain(msh, cell_tags, facet_tags, markers, description)
