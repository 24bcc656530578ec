"""Meridional quarter of a thick spherical shell (verification of inflation).

The section occupies A ≤ ρ ≤ B, 0 ≤ φ ≤ π/2 in the (r, z) half plane (r ≥ 0, z ≥ 0): the upper
hemisphere by revolution, the equator z = 0 a symmetry plane.
"""

from __future__ import annotations

from enum import IntEnum

import gmsh
from mpi4py import MPI

from geometry.meshing import check_mesh_controls, generate, gmsh_model, to_dolfinx
from parameters import ParameterError, Range, check


class SphereMarker(IntEnum):
    SOLID = 1
    INNER = 11      # ρ = A, wetted by the inflating fluid
    OUTER = 12      # ρ = B, traction free
    AXIS = 13       # r = 0
    EQUATOR = 14    # z = 0, symmetry plane


def thick_sphere_quarter(A: float = 1.0, B: float = 1.0 / 0.9, n_thickness: int = 4, n_meridian: int = 24,
                         order: int = 2, cell: str = "quadrilateral", comm: MPI.Comm = MPI.COMM_WORLD):
    """Mesh of the quarter annulus A ≤ ρ ≤ B with `n_thickness` × `n_meridian` elements.

    Quadrilaterals are structured (transfinite); triangles are gmsh's unstructured frontal mesh
    with about the same element size. `order=2` places the mid-side nodes on the circles.
    """
    owner = "thick_sphere_quarter"
    A = check("A", A, Range.positive(), owner)
    B = check("B", B, Range.positive(), owner)
    if B <= A:
        raise ParameterError("B", B, f"an outer radius > A = {A:g}", owner)
    check_mesh_controls(owner, order, cell, n_thickness=n_thickness, n_meridian=n_meridian)

    with gmsh_model("thick_sphere", comm) as building:
        if building:
            geo = gmsh.model.geo
            c = geo.addPoint(0, 0, 0)
            pa0, pb0 = geo.addPoint(A, 0, 0), geo.addPoint(B, 0, 0)
            pa1, pb1 = geo.addPoint(0, A, 0), geo.addPoint(0, B, 0)
            equator = geo.addLine(pa0, pb0)
            outer = geo.addCircleArc(pb0, c, pb1)
            axis = geo.addLine(pb1, pa1)
            inner = geo.addCircleArc(pa1, c, pa0)
            loop = geo.addCurveLoop([equator, outer, axis, inner])
            surface = geo.addPlaneSurface([loop])
            geo.synchronize()
            if cell == "quadrilateral":
                for curve in (equator, axis):
                    gmsh.model.mesh.setTransfiniteCurve(curve, n_thickness + 1)
                for curve in (outer, inner):
                    gmsh.model.mesh.setTransfiniteCurve(curve, n_meridian + 1)
                gmsh.model.mesh.setTransfiniteSurface(surface)
            else:
                h = min((B - A) / n_thickness, 0.5 * 3.141592653589793 * A / n_meridian)
                gmsh.option.setNumber("Mesh.MeshSizeMax", h)
                gmsh.option.setNumber("Mesh.MeshSizeMin", 0.5 * h)
            gmsh.model.addPhysicalGroup(2, [surface], SphereMarker.SOLID, "solid")
            for curve, m in ((inner, SphereMarker.INNER), (outer, SphereMarker.OUTER),
                             (axis, SphereMarker.AXIS), (equator, SphereMarker.EQUATOR)):
                gmsh.model.addPhysicalGroup(1, [curve], m, m.name.lower())
            generate(2, order, cell)
        description = {"geometry": "thick_sphere_quarter", "A": A, "B": B, "n_thickness": n_thickness,
                       "n_meridian": n_meridian, "order": order, "cell": cell}
        return to_dolfinx(comm, SphereMarker, description)
