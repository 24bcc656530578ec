"""The 3D check of the coupled-harmonics branch of workflows.studies.b26_branch.

    python -m workflows.studies.b26_branch_3d [--quiet]     # results/studies/b26_branch_3d/ (serial, ~10 min)

Two states of the default n = 2 branch are mapped into the whole dome in 3D (scenes.dome_3d:
quadratic tetrahedra of size H3D, Taylor–Hood), and the 3D equilibrium at the same cavity volume
is solved by Newton from each (the follower's bordered corrector with the volume held). The
mapping evaluates every harmonic's meridional field at (R, Y) = (√(x² + z²), y) of each 3D dof and
sums the series at that dof's angle Θ = atan2(−z, x) (the section was revolved about +y). A
branch state counts as reproduced when Newton converges near it: the 3D pressure beside the
branch's, and the n = 2 amplitude of u_r around the ring where the buckle is largest (a measure
blind to a turn of the buckle about the axis, which costs nothing in 3D: the whole displacement's
change from the mapped guess is reported too, but it includes any such turn).
"""

from __future__ import annotations

import time

import numpy as np
from dolfinx import geometry
from mpi4py import MPI

from parameters.published import SPECIMENS
from scenes.dome import KPA, ML, DomeParams
from scenes.dome_3d import Dome3DScene
from solvers.continuation.branch import FixedResponse
from parameters import ParameterError
from workflows.run.cli import Parser, run_cli, say
from workflows.run.identity import RunIdentity
from workflows.run.output import begin_set, write_json
from workflows.run.provenance import write_meta
from workflows.studies.b26_branch import H3D, SPECIMEN, trace_branch

FRACTIONS = (0.4, 1.0)     # the checked states: this fraction of the way in ΔV from the bifurcation to p_min
RING_ANGLES = 72           # samples of the 3D state around the ring where the n = 2 buckle is largest


def buckle_station(scene2d) -> tuple[float, float]:
    """(R, Y) of the outer-surface node where the state's n = 2 radial amplitude is largest."""
    from forms.functionals import BoundaryValues
    from geometry.dome import DomeMarker

    f = scene2d.solid.w.sub(2).collapse()
    bv = BoundaryValues(f.function_space, scene2d.domain.facet_tags, DomeMarker.OUTER)
    zeta = bv(f)
    ur = 0.5 * np.abs(zeta[:, 0] + zeta[:, 2])
    k = int(np.argmax(ur))
    return float(bv.coordinates[k, 0]), float(bv.coordinates[k, 1])


def n2_amplitude_2d(scene2d, R: float, Y: float) -> float:
    """|U_r| of the n = 2 harmonic at (R, Y)."""
    v = evaluate_at(scene2d.solid.w.sub(2).collapse(), np.array([[R, Y, 0.0]])).reshape(-1)
    return abs(0.5 * (v[0] + v[2]))


def n2_amplitude_3d(scene3d, R: float, Y: float) -> float:
    """The amplitude of the cos 2Θ / sin 2Θ part of u_r around the ring (R, Y) of the 3D state:
    invariant under a turn about the axis (the 3D branch is a circle of turned copies)."""
    th = np.linspace(0.0, 2 * np.pi, RING_ANGLES, endpoint=False)
    pts = np.column_stack([R * np.cos(th), np.full_like(th, Y), -R * np.sin(th)])
    u = evaluate_at(scene3d.solid.w.sub(0).collapse(), pts)
    ur = u[:, 0] * np.cos(th) - u[:, 2] * np.sin(th)
    c, sn = 2 * np.mean(ur * np.cos(2 * th)), 2 * np.mean(ur * np.sin(2 * th))
    return float(np.hypot(c, sn))


def evaluate_at(f, points: np.ndarray) -> np.ndarray:
    """Values of a Function at (n, 3) points; a point just outside a curved P2 boundary (the 2D
    and the 3D mesh approximate it differently) is evaluated in the nearest cell."""
    mesh = f.function_space.mesh
    tdim = mesh.topology.dim
    tree = geometry.bb_tree(mesh, tdim)
    colliding = geometry.compute_colliding_cells(mesh, geometry.compute_collisions_points(tree, points), points)
    cells = np.array([colliding.links(i)[0] if len(colliding.links(i)) else -1 for i in range(len(points))],
                     dtype=np.int32)
    missing = cells < 0
    if missing.any():
        n_cells = mesh.topology.index_map(tdim).size_local
        mid = geometry.create_midpoint_tree(mesh, tdim, np.arange(n_cells, dtype=np.int32))
        cells[missing] = geometry.compute_closest_entity(tree, mid, mesh, points[missing])
    return f.eval(points, cells).reshape(len(points), -1)


def series_at(scene2d, coords: np.ndarray, pressure: bool):
    """The harmonic series at 3D points: (u_r, u_z, u_θ, Θ) or (q, Θ)."""
    s = scene2d.solid
    R, Y = np.hypot(coords[:, 0], coords[:, 2]), coords[:, 1]
    theta = np.arctan2(-coords[:, 2], coords[:, 0])
    pts = np.column_stack([R, Y, np.zeros_like(R)])
    ur, uz, ut, q = (np.zeros(len(R)) for _ in range(4))
    for i, n in enumerate(s.wave_numbers):
        c, sn = np.cos(n * theta), np.sin(n * theta)
        if pressure:
            q += c * evaluate_at(scene2d.solid.w.sub(2 * i + 1).collapse(), pts)[:, 0]
            continue
        v = evaluate_at(scene2d.solid.w.sub(2 * i).collapse(), pts)
        if n == 0:
            ur += c * v[:, 0]
            uz += c * v[:, 1]
        else:
            ur += c * 0.5 * (v[:, 0] + v[:, 2])
            uz += c * v[:, 1]
            ut += sn * 0.5 * (v[:, 0] - v[:, 2])
    return (q, theta) if pressure else (ur, uz, ut, theta)


def map_to_3d(scene2d, scene3d) -> None:
    """scene3d's state := the coupled-harmonics state of scene2d, dof by dof."""
    W = scene3d.solid.space
    Vu, u_dofs = W.sub(0).collapse()
    Vq, q_dofs = W.sub(1).collapse()
    x = scene3d.solid.w.x.array
    ur, uz, ut, th = series_at(scene2d, Vu.tabulate_dof_coordinates(), pressure=False)
    u = np.column_stack([ur * np.cos(th) - ut * np.sin(th), uz, -(ur * np.sin(th) + ut * np.cos(th))])
    x[np.asarray(u_dofs)] = u.reshape(-1)
    q, _ = series_at(scene2d, Vq.tabulate_dof_coordinates(), pressure=True)
    x[np.asarray(q_dofs)] = q
    scene3d.solid.w.x.scatter_forward()


def run_check3d(comm: MPI.Comm, quiet: bool = False) -> None:
    t0 = time.perf_counter()
    rs = begin_set("studies", "b26_branch_3d", comm=comm,
                   identity=RunIdentity("studies.b26_branch/check3d", {"h": H3D, "fractions": list(FRACTIONS)}))
    res, tr = trace_branch("default", comm, keep_states=True)
    scene2d, rows = tr.scene, tr.rows
    branch = [(i, r) for i, r in enumerate(rows) if r["phase"] == "branch"]
    dV0, dV1 = res["bifurcation"]["dV_ml"], res["branch"]["dV_at_p_min_ml"]
    picks = [min(branch, key=lambda ir: abs(ir[1]["dV_ml"] - (dV0 + f * (dV1 - dV0)))) for f in FRACTIONS]
    scene3d = Dome3DScene(DomeParams(**SPECIMENS[SPECIMEN]), H3D, comm)
    follower = scene3d.path_follower("b3d_", max_iterations=25)
    follower.start()
    disp = scene3d.solid.displacement_dofs()
    points = []
    for i, row in picks:
        t1 = time.perf_counter()
        scene2d.solid.w.x.array[:] = tr.states[i]
        scene2d.solid.w.x.scatter_forward()
        map_to_3d(scene2d, scene3d)
        guess = scene3d.solid.w.x.petsc_vec.copy()
        mapped = guess.getArray(readonly=True)[disp].copy()
        result = follower.correct(FixedResponse(scene3d.V0 + row["dV_ml"] / ML, follower.metric), guess,
                                  row["p_kPa"] / KPA)
        solved = scene3d.solid.w.x.petsc_vec.getArray(readonly=True)[disp]
        pr = scene3d.probes()
        R, Y = buckle_station(scene2d)
        a2d, a3d = n2_amplitude_2d(scene2d, R, Y), n2_amplitude_3d(scene3d, R, Y)
        points.append({"p_branch_kPa": row["p_kPa"], "dV_ml": row["dV_ml"], "amp2_mm": row["amp2_mm"],
                       "converged": result.converged, "reason": result.reason or "", "newton_its": result.iterations,
                       "p_3d_kPa": pr["p_kPa"], "dV_3d_ml": pr["dV_ml"], "min_J_3d": pr["min_J"],
                       "rel_diff_p": (pr["p_kPa"] - row["p_kPa"]) / row["p_kPa"],
                       "station_R_mm": R, "station_Y_mm": Y, "n2_ur_2d_mm": a2d, "n2_ur_3d_mm": a3d,
                       "rel_diff_n2": (a3d - a2d) / a2d,
                       # includes any turn of the buckle about the axis (free in 3D)
                       "rel_change_from_mapped": float(np.linalg.norm(solved - mapped) / np.linalg.norm(mapped)),
                       "wall_s": round(time.perf_counter() - t1, 1)})
        guess.destroy()
        if not quiet:
            say(comm, f"  branch state p = {row['p_kPa']:.4f} kPa, ΔV = {row['dV_ml']:.4f} ml: 3D "
                      f"{'converged' if result.converged else 'FAILED ' + str(result.reason)} in {result.iterations} "
                      f"its, p = {pr['p_kPa']:.4f} kPa ({100 * points[-1]['rel_diff_p']:+.2f} %), n = 2 u_r "
                      f"{a3d:.3f} against {a2d:.3f} mm, moved {100 * points[-1]['rel_change_from_mapped']:.2f} % "
                      "from the mapped state")
    out = rs.path
    write_json(out / "summary.json", {"specimen": SPECIMEN, "h_mm": H3D, "dofs_3d": scene3d.num_dofs(),
                                      "dofs_2d": scene2d.num_dofs(), "points": points}, comm)
    write_meta(out, {"h": H3D, "fractions": list(FRACTIONS)}, time.perf_counter() - t0, comm)
    follower.destroy()
    tr.destroy()
    rs.commit()


def build_parser() -> Parser:
    parser = Parser("python -m workflows.studies.b26_branch_3d", __doc__)
    parser.add_argument("--quiet", action="store_true")
    return parser


def plan(argv=None):
    """The validated command line (nothing written)."""
    return build_parser().parse(argv)


def main(argv=None) -> None:
    args = plan(argv)
    comm = MPI.COMM_WORLD
    if comm.size != 1:
        raise ParameterError("ranks", comm.size, "1 (the 3D check maps states point by point in serial)")
    run_check3d(comm, args.quiet)


if __name__ == "__main__":
    run_cli(main)
