"""Scalar outputs of a finite element state, always reduced over MPI ranks."""

from __future__ import annotations

import numpy as np
from dolfinx import fem, geometry
from mpi4py import MPI


class ScalarFunctional:
    """A UFL 0-form compiled once and evaluated (summed over ranks) on demand."""

    def __init__(self, expr, comm: MPI.Comm, jit_options: dict | None = None):
        self.form = fem.form(expr, jit_options=jit_options)
        self.comm = comm

    def __call__(self) -> float:
        return self.comm.allreduce(fem.assemble_scalar(self.form), op=MPI.SUM)


def assemble_global(expr, comm: MPI.Comm) -> float:
    """One-off ∫ expr summed over ranks (compiles the form: do not use in a loop)."""
    return ScalarFunctional(expr, comm)()


class QuadratureMinimum:
    """min of a scalar UFL expression over the quadrature points of every local cell, over ranks
    (compiled once, evaluated on demand)."""

    def __init__(self, expr, mesh, degree: int):
        import basix

        points, _ = basix.make_quadrature(mesh.basix_cell(), degree)
        self.expr = fem.Expression(expr, points)
        self.mesh = mesh
        self.cells = np.arange(mesh.topology.index_map(mesh.topology.dim).size_local, dtype=np.int32)

    def __call__(self) -> float:
        values = self.expr.eval(self.mesh, self.cells)
        local = float(np.min(values)) if values.size else np.inf
        return self.mesh.comm.allreduce(local, op=MPI.MIN)


def min_at_quadrature_points(expr, mesh, degree: int) -> float:
    """One-off QuadratureMinimum (compiles the expression: do not use in a loop)."""
    return QuadratureMinimum(expr, mesh, degree)()


class PointEvaluator:
    """Values of a Function at fixed points, collected from whichever rank owns each point."""

    def __init__(self, mesh, points):
        pts = np.zeros((len(points), 3))
        pts[:, : np.asarray(points).shape[1]] = points
        self.points = pts
        self.comm = mesh.comm
        tree = geometry.bb_tree(mesh, mesh.topology.dim)
        candidates = geometry.compute_collisions_points(tree, pts)
        colliding = geometry.compute_colliding_cells(mesh, candidates, pts)
        num_local = mesh.topology.index_map(mesh.topology.dim).size_local
        self.cells = np.full(len(pts), -1, dtype=np.int32)
        for i in range(len(pts)):
            links = colliding.links(i)
            owned = links[links < num_local]
            if owned.size:
                self.cells[i] = owned[0]
        found = np.zeros(len(pts), dtype=np.int32)
        self.comm.Allreduce((self.cells >= 0).astype(np.int32), found, op=MPI.SUM)
        missing = np.flatnonzero(found == 0)
        if missing.size:
            raise ValueError(f"{missing.size} points are outside the mesh, e.g. {pts[missing[:3]].tolist()}")
        # Each point is evaluated by exactly one rank: the lowest rank that owns a cell with it.
        candidate = np.where(self.cells >= 0, self.comm.rank, self.comm.size).astype(np.int32)
        owner = np.zeros_like(candidate)
        self.comm.Allreduce(candidate, owner, op=MPI.MIN)
        self.mine = owner == self.comm.rank

    def __call__(self, u: fem.Function) -> np.ndarray:
        size = int(np.prod(u.ufl_shape)) if u.ufl_shape else 1
        local = np.zeros((len(self.points), size))
        idx = np.flatnonzero(self.mine)
        if idx.size:
            local[idx] = u.eval(self.points[idx], self.cells[idx]).reshape(idx.size, -1)
        values = np.zeros_like(local)
        self.comm.Allreduce(local, values, op=MPI.SUM)
        return values


class BoundaryValues:
    """Values of a Lagrange vector Function at its dofs on marked facets, gathered on rank 0.

    Exact on curved boundaries (the dofs lie on the boundary), unlike point evaluation, which
    locates points in the convex hull of a cell's nodes and can miss points between a curved
    face and its chords.
    """

    def __init__(self, V, facet_tags, marker: int, order_by=None):
        from dolfinx import fem as _fem

        msh = V.mesh
        fdim = msh.topology.dim - 1
        dofs = _fem.locate_dofs_topological(V, fdim, facet_tags.find(int(marker)))
        self.dofs = dofs[dofs < V.dofmap.index_map.size_local]
        self.comm = msh.comm
        gdim = msh.geometry.dim
        X = V.tabulate_dof_coordinates()[self.dofs, :gdim]
        allx = self.comm.gather(X, root=0)
        self.coordinates = None
        self.order = None
        if self.comm.rank == 0:
            allx = np.concatenate(allx)
            self.order = np.argsort(order_by(allx)) if order_by is not None else np.arange(len(allx))
            self.coordinates = allx[self.order]

    def __call__(self, u) -> np.ndarray | None:
        """(n, bs) values on rank 0 (None elsewhere), in the order of `coordinates`."""
        bs = u.function_space.dofmap.index_map_bs
        vals = u.x.array.reshape(-1, bs)[self.dofs]
        allv = self.comm.gather(vals, root=0)
        if self.comm.rank != 0:
            return None
        return np.concatenate(allv)[self.order]
