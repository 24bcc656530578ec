"""Spherical shells in the meridional plane: the paper's opened shell, and a closed one.

Polar angle Θ from the north pole (the +z axis), radius R from the centre; r = R sin Θ,
z = R cos Θ. The opened shell occupies R_I ≤ R ≤ R_O, 0 ≤ Θ ≤ Θ_op (a cap of π − Θ_op removed at
the south pole); a mesh line at Θ = Θ_s separates the polar support region 0 ≤ Θ ≤ Θ_s (cells
tagged SUPPORT) from the rest (SHELL). Structured quadrilaterals, curved (degree 2) so the
sphere is a sphere; optional grading toward the rim.
"""

from __future__ import annotations

import math
from enum import IntEnum

import gmsh
from mpi4py import MPI

from geometry.meshing import check_mesh_controls, generate, gmsh_model, to_dolfinx
from parameters import ParameterError, Range, check


class ShellMarker(IntEnum):
    SHELL = 1         # cells Θ_s ≤ Θ ≤ Θ_op
    SUPPORT = 2       # cells 0 ≤ Θ ≤ Θ_s (the paper's purely radial region)
    INNER = 11        # R = R_I
    OUTER = 12        # R = R_O
    AXIS = 13         # Θ = 0 (and Θ = π for a closed shell)
    RIM = 14          # Θ = Θ_op, the free edge where the load acts
    SUPPORT_EDGE = 15  # the interior line Θ = Θ_s


def _arc_points(geo, R, angles):
    return [geo.addPoint(R * math.sin(a), R * math.cos(a), 0) for a in angles]


def opened_shell(R_I: float = 1.0, R_O: float = 1.02, theta_s: float = math.pi / 45,
                 theta_op: float = math.pi - math.pi / 36, n_thickness: int = 2, n_meridian: int = 120,
                 n_support: int | None = None, grading: float = 1.0, bump: float = 1.0, order: int = 2,
                 comm: MPI.Comm = MPI.COMM_WORLD):
    """Mesh of the opened shell; `n_meridian` elements on Θ_s..Θ_op (graded toward the rim by
    `grading` = ratio of consecutive element lengths, > 1 refines the rim; or `bump` < 1: gmsh's
    bump distribution, refined toward both the support edge and the rim), `n_support` on 0..Θ_s
    (default: the element size of a uniform meridian)."""
    owner = "opened_shell"
    R_I = check("R_I", R_I, Range.positive(), owner)
    R_O = check("R_O", R_O, Range.positive(), owner)
    if R_O <= R_I:
        raise ParameterError("R_O", R_O, f"an outer radius > R_I = {R_I:g}", owner)
    theta_op = check("theta_op", theta_op, Range(0.0, math.pi, False, True), owner)
    theta_s = check("theta_s", theta_s, Range(0.0, math.pi, False, False), owner)
    if theta_s >= theta_op:
        raise ParameterError("theta_s", theta_s, f"0 < theta_s < theta_op = {theta_op:g}", owner)
    grading = check("grading", grading, Range(0.5, 2.0, True, True), owner)
    bump = check("bump", bump, Range(0.01, 1.0, True, True), owner)
    if bump != 1.0 and grading != 1.0:
        raise ParameterError("bump", bump, "1 when grading is used (one distribution along the meridian)", owner)
    if n_support is None:
        n_support = max(1, round(n_meridian * theta_s / (theta_op - theta_s)))
    check_mesh_controls(owner, order, "quadrilateral", n_thickness=n_thickness, n_meridian=n_meridian,
                        n_support=n_support)
    closed = math.isclose(theta_op, math.pi)
    with gmsh_model("opened_shell", comm) as building:
        if building:
            geo = gmsh.model.geo
            c = geo.addPoint(0, 0, 0)
            i0, i_s, i_op = _arc_points(geo, R_I, (0.0, theta_s, theta_op))
            o0, o_s, o_op = _arc_points(geo, R_O, (0.0, theta_s, theta_op))
            axis = geo.addLine(i0, o0)
            edge = geo.addLine(i_s, o_s)
            rim = geo.addLine(i_op, o_op)
            # (gmsh circle arcs must span less than π: Θ_op − Θ_s < π always holds here)
            in_cap, in_main = geo.addCircleArc(i0, c, i_s), geo.addCircleArc(i_s, c, i_op)
            out_cap, out_main = geo.addCircleArc(o0, c, o_s), geo.addCircleArc(o_s, c, o_op)
            cap = geo.addPlaneSurface([geo.addCurveLoop([axis, out_cap, -edge, -in_cap])])
            main = geo.addPlaneSurface([geo.addCurveLoop([edge] + [out_main] + [-rim] + [-in_main])])
            geo.synchronize()
            mesh = gmsh.model.mesh
            for curve in (axis, edge, rim):
                mesh.setTransfiniteCurve(curve, n_thickness + 1)
            for curve in (in_cap, out_cap):
                mesh.setTransfiniteCurve(curve, n_support + 1)
            for curve in (in_main, out_main):
                if bump != 1.0:  # refined at both ends: the support edge and the rim
                    mesh.setTransfiniteCurve(curve, n_meridian + 1, "Bump", bump)
                else:
                    mesh.setTransfiniteCurve(curve, n_meridian + 1, "Progression", 1.0 / grading)
            for s in (cap, main):
                mesh.setTransfiniteSurface(s)
            gmsh.model.addPhysicalGroup(2, [main], ShellMarker.SHELL, "shell")
            gmsh.model.addPhysicalGroup(2, [cap], ShellMarker.SUPPORT, "support")
            groups = ((ShellMarker.INNER, [in_cap, in_main]), (ShellMarker.OUTER, [out_cap, out_main]),
                      (ShellMarker.AXIS, [axis] + ([rim] if closed else [])), (ShellMarker.SUPPORT_EDGE, [edge]))
            if not closed:
                groups += ((ShellMarker.RIM, [rim]),)
            for m, curves in groups:
                gmsh.model.addPhysicalGroup(1, curves, m, m.name.lower())
            generate(2, order, "quadrilateral")
        description = {"geometry": "opened_shell" if not closed else "closed_shell", "R_I": R_I, "R_O": R_O,
                       "theta_s": theta_s, "theta_op": theta_op, "n_thickness": n_thickness,
                       "n_meridian": n_meridian, "n_support": n_support, "grading": grading, "bump": bump,
                       "order": order}
        return to_dolfinx(comm, ShellMarker, description)


def closed_shell(R_I: float = 1.0, R_O: float = 1.02, n_thickness: int = 2, n_meridian: int = 120,
                 comm: MPI.Comm = MPI.COMM_WORLD):
    """The complete spherical shell (for its breathing mode): 0 ≤ Θ ≤ π, both poles on the axis."""
    return opened_shell(R_I, R_O, theta_s=math.pi / 2, theta_op=math.pi, n_thickness=n_thickness,
                        n_meridian=n_meridian // 2, n_support=n_meridian // 2, comm=comm)
