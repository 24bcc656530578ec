"""The thesis' elliptical dome (its §3.1 and Appendix A), meridional section.

The mid-surface is the ellipse x²/A² + y²/B² = 1 (x radial, y on the axis); the solid lies between
the ellipses with semi-axes (A − t/2, B − t/2) and (A + t/2, B + t/2), above the base plane

    y_b = r_e cos θ_i,   r_e = A B / sqrt(A² sin²(π/2 − θ_i) + B² cos²(π/2 − θ_i))      (A.7)

with θ_i the opening angle measured at the ellipse centre from the +y axis. The default model is
this dome clamped on its base cut; `dome_with_ring` adds the thesis' flat ring under the rigid
outer cap (the cap itself is rigid and only bounds the water cavity), and `assembly_points`
gives every point P1…P9 of the full assembly (A.10–A.29) for drawings.
"""

from __future__ import annotations

import math
from enum import IntEnum

import gmsh
from mpi4py import MPI

from geometry.dome_shape import DomeGeometry, assembly_points  # noqa: F401  (the mesh builders' inputs)
from geometry.meshing import check_mesh_controls, generate, gmsh_model, to_dolfinx
from parameters import Range, check


class DomeMarker(IntEnum):
    SOLID = 1
    OUTER = 11        # convex upper surface, wetted by the water cavity
    INNER = 12        # concave lower surface, free
    BASE = 13         # the base cut y = y_b (clamped in the default model)
    AXIS = 14         # x = 0
    RING_TOP = 15     # ring variant: top face of the ring outside the dome
    RING_TIED = 16    # ring variant: top face under the rigid cap's wall (tied to the cap)
    RING_FREE = 17    # ring variant: the ring's free faces (outer rim, bottom under the dome opening)
    RING_BOTTOM = 18  # ring variant: the ring's bottom face outside the dome opening (x ≥ x6)


def _ellipse_arc(geo, start, centre, end, a, b):
    """gmsh ellipse arc (or circle arc when a == b) from `start` to `end` about `centre`."""
    if math.isclose(a, b, rel_tol=1e-12):
        return geo.addCircleArc(start, centre, end)
    major = geo.addPoint(a, 0, 0) if a > b else geo.addPoint(0, b, 0)
    return geo.addEllipseArc(start, centre, major, end)


def _size_field(h: float, corner_refinement: float, t: float, corners: list[int]) -> None:
    """Element size h, graded down to h / corner_refinement at the given points (the clamped
    base corners, where the stress is singular) over a distance of about one thickness."""
    if corner_refinement <= 1.0:
        gmsh.option.setNumber("Mesh.MeshSizeMax", h)
        gmsh.option.setNumber("Mesh.MeshSizeMin", 0.3 * h)
        return
    fld = gmsh.model.mesh.field
    dist = fld.add("Distance")
    fld.setNumbers(dist, "PointsList", corners)
    thr = fld.add("Threshold")
    fld.setNumber(thr, "InField", dist)
    fld.setNumber(thr, "SizeMin", h / corner_refinement)
    fld.setNumber(thr, "SizeMax", h)
    fld.setNumber(thr, "DistMin", 0.0)
    fld.setNumber(thr, "DistMax", 1.5 * t)
    fld.setAsBackgroundMesh(thr)
    for opt in ("Mesh.MeshSizeExtendFromBoundary", "Mesh.MeshSizeFromPoints", "Mesh.MeshSizeFromCurvature"):
        gmsh.option.setNumber(opt, 0)


def _section(geo, g: DomeGeometry):
    """The meridional section in the x–y plane (y: the axis): its surface, its curves (axis,
    outer, base, inner: the order of its boundary loop) and the base corners (inner, outer)."""
    A, B, t, yb = g.A, g.B, g.t, g.y_base
    c = geo.addPoint(0, 0, 0)
    p_in_pole, p_out_pole = geo.addPoint(0, B - t / 2, 0), geo.addPoint(0, B + t / 2, 0)
    p_in_base, p_out_base = geo.addPoint(g.x_base_inner, yb, 0), geo.addPoint(g.x_base_outer, yb, 0)
    axis = geo.addLine(p_in_pole, p_out_pole)
    outer = _ellipse_arc(geo, p_out_pole, c, p_out_base, A + t / 2, B + t / 2)
    base = geo.addLine(p_out_base, p_in_base)
    inner = _ellipse_arc(geo, p_in_pole, c, p_in_base, A - t / 2, B - t / 2)
    surface = geo.addPlaneSurface([geo.addCurveLoop([axis, outer, base, -inner])])
    return surface, (axis, outer, base, inner), (p_in_base, p_out_base)


def dome_3d(A: float = 22.0, B: float = 26.0, t: float = 3.5, theta: float = 65.0, h: float = 1.75,
            comm: MPI.Comm = MPI.COMM_WORLD):
    """The whole dome in 3D (quadratic tetrahedra of size ≈ h), the section revolved about the
    y axis in four quarter turns; markers as the section's (OUTER, INNER, BASE surfaces, SOLID)
    — for checking what the axisymmetric model leaves out (non-axisymmetric modes)."""
    g = DomeGeometry(A, B, t, theta)
    h = check("h", h, Range(t / 8, t * 4, True, True), "dome_3d")
    with gmsh_model("dome_3d", comm) as building:
        if building:
            geo = gmsh.model.geo
            surface, _, _ = _section(geo, g)
            volumes, faces = [], {DomeMarker.OUTER: [], DomeMarker.BASE: [], DomeMarker.INNER: []}
            current = [(2, surface)]
            for _ in range(4):
                out = geo.revolve(current, 0, 0, 0, 0, 1, 0, math.pi / 2)
                current = [out[0]]
                volumes.append(out[1][1])
                # lateral faces in the order of the section's loop; the axis curve gives none
                for marker, (_, tag) in zip((DomeMarker.OUTER, DomeMarker.BASE, DomeMarker.INNER), out[-3:]):
                    faces[marker].append(tag)
            geo.synchronize()
            gmsh.option.setNumber("Mesh.MeshSizeMax", h)
            gmsh.option.setNumber("Mesh.MeshSizeMin", 0.3 * h)
            gmsh.model.addPhysicalGroup(3, volumes, DomeMarker.SOLID, "solid")
            for marker, tags in faces.items():
                gmsh.model.addPhysicalGroup(2, tags, marker, marker.name.lower())
            generate(3, 2, "triangle")
        description = {"geometry": "dome_3d", **g.as_dict(), "h": h, "order": 2, "cell": "tetrahedron",
                       "variant": "clamped"}
        return to_dolfinx(comm, DomeMarker, description, gdim=3)


def dome(A: float = 22.0, B: float = 22.0, t: float = 3.5, theta: float = 65.0, n_thickness: int = 4,
         n_meridian: int = 40, order: int = 2, cell: str = "quadrilateral", grading: float = 1.0,
         corner_refinement: float = 1.0, comm: MPI.Comm = MPI.COMM_WORLD):
    """Mesh of the dome's meridional section, clamped-base model.

    Quadrilaterals: structured, `n_thickness` × `n_meridian`, optionally graded toward the base
    (`grading` = ratio of consecutive element lengths along the meridian, > 1 refines the base).
    Triangles: gmsh's unstructured mesh with the same element size.
    """
    g = DomeGeometry(A, B, t, theta)
    owner = "dome"
    check_mesh_controls(owner, order, cell, n_thickness=n_thickness, n_meridian=n_meridian)
    grading = check("grading", grading, Range(0.5, 2.0, True, True), owner)
    corner_refinement = check("corner_refinement", corner_refinement, Range(1.0, 100.0, True, True), owner)
    with gmsh_model("dome", comm) as building:
        if building:
            surface, (axis, outer, base, inner), (p_in_base, p_out_base) = _section(gmsh.model.geo, g)
            gmsh.model.geo.synchronize()
            if cell == "quadrilateral" and corner_refinement == 1.0:
                for curve in (axis, base):
                    gmsh.model.mesh.setTransfiniteCurve(curve, n_thickness + 1)
                for curve in (outer, inner):
                    gmsh.model.mesh.setTransfiniteCurve(curve, n_meridian + 1, "Progression", 1.0 / grading)
                gmsh.model.mesh.setTransfiniteSurface(surface)
            else:
                h = min(t / n_thickness, g.meridian_length() / n_meridian)
                _size_field(h, corner_refinement, t, [p_in_base, p_out_base])
            gmsh.model.addPhysicalGroup(2, [surface], DomeMarker.SOLID, "solid")
            for curve, m in ((outer, DomeMarker.OUTER), (inner, DomeMarker.INNER), (base, DomeMarker.BASE),
                             (axis, DomeMarker.AXIS)):
                gmsh.model.addPhysicalGroup(1, [curve], m, m.name.lower())
            generate(2, order, cell)
        description = {"geometry": "dome", **g.as_dict(), "n_thickness": n_thickness, "n_meridian": n_meridian,
                       "order": order, "cell": cell, "grading": grading, "variant": "clamped"}
        return to_dolfinx(comm, DomeMarker, description)


def dome_with_ring(A: float = 22.0, B: float = 22.0, t: float = 3.5, theta: float = 65.0, n_thickness: int = 4,
                   n_meridian: int = 40, order: int = 2, cell: str = "quadrilateral", grading: float = 1.0,
                   corner_refinement: float = 1.0, comm: MPI.Comm = MPI.COMM_WORLD):
    """The dome with the thesis' flat ring (P6–P7–P8–P9) as one solid, unstructured mesh.

    The ring's top face under the rigid cap's wall (x6 ≤ x ≤ x5) is tagged RING_TIED, its bottom
    face outside the dome's opening (x ≥ x6) RING_BOTTOM; the scene decides which are held. `grading` is accepted for a uniform
    interface with `dome` but unused (the mesh is unstructured with one element size).
    """
    g = DomeGeometry(A, B, t, theta)
    owner = "dome_with_ring"
    check_mesh_controls(owner, order, cell, n_thickness=n_thickness, n_meridian=n_meridian)
    asm = assembly_points(A, B, t, theta)
    P = asm["points"]
    h = min(t / n_thickness, g.meridian_length() / n_meridian)
    with gmsh_model("dome_with_ring", comm) as building:
        if building:
            geo = gmsh.model.geo
            c = geo.addPoint(0, 0, 0)
            tag = {k: geo.addPoint(x, y, 0) for k, (x, y) in P.items() if k not in ("P3", "P4")}
            p5_on_ring = geo.addPoint(P["P5"][0], P["P6"][1], 0)
            axis = geo.addLine(tag["P1"], tag["P2"])
            outer = _ellipse_arc(geo, tag["P2"], c, tag["P6"], A + t / 2, B + t / 2)
            tied = geo.addLine(tag["P6"], p5_on_ring)
            top = geo.addLine(p5_on_ring, tag["P7"])
            rim = geo.addLine(tag["P7"], tag["P8"])
            p6_below = geo.addPoint(P["P6"][0], P["P8"][1], 0)
            bottom_out = geo.addLine(tag["P8"], p6_below)
            bottom_in = geo.addLine(p6_below, tag["P9"])
            inner = _ellipse_arc(geo, tag["P1"], c, tag["P9"], A - t / 2, B - t / 2)
            loop = geo.addCurveLoop([axis, outer, tied, top, rim, bottom_out, bottom_in, -inner])
            surface = geo.addPlaneSurface([loop])
            geo.synchronize()
            gmsh.option.setNumber("Mesh.MeshSizeMax", h)
            gmsh.option.setNumber("Mesh.MeshSizeMin", 0.3 * h)
            gmsh.model.addPhysicalGroup(2, [surface], DomeMarker.SOLID, "solid")
            for curves, m in (([outer], DomeMarker.OUTER), ([inner], DomeMarker.INNER), ([axis], DomeMarker.AXIS),
                              ([tied], DomeMarker.RING_TIED), ([top], DomeMarker.RING_TOP),
                              ([rim, bottom_in], DomeMarker.RING_FREE), ([bottom_out], DomeMarker.RING_BOTTOM)):
                gmsh.model.addPhysicalGroup(1, curves, m, m.name.lower())
            generate(2, order, cell)
        description = {"geometry": "dome_with_ring", **g.as_dict(), "n_thickness": n_thickness,
                       "n_meridian": n_meridian, "order": order, "cell": cell, "element_size": h,
                       "variant": "ring", "assembly": {k: v for k, v in asm.items() if k != "points"}}
        return to_dolfinx(comm, DomeMarker, description)
