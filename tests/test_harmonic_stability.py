"""Fourier-harmonic stability of an axisymmetric state: rigid motions cost nothing, the pressure
dofs account for every negative pivot of a stable mixed Hessian, n = 0 turns exactly where the
path's own inertia does, and the B = 26 dome breaks symmetry before its limit point."""

from __future__ import annotations

import numpy as np
import pytest
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from mpi4py import MPI

from forms.fourier import axis_conditions
from geometry.dome import DomeMarker
from scenes.dome import SPECIMENS, DomeParams, DomeScene
from solvers.harmonic_stability import HarmonicStability, first_instability


def _stability(scene):
    return HarmonicStability(scene.solid, [(scene.pressure, scene.solid.ds(int(DomeMarker.OUTER)), -1.0)],
                             clamped=[DomeMarker.BASE], axis=DomeMarker.AXIS, prefix="test_hstab_")


@pytest.fixture(scope="module")
def b22():
    scene = DomeScene(DomeParams(**SPECIMENS["B22"]))
    return scene, _stability(scene)


def _quadratic_form(hs, n, field):
    """zᵀ H_n z (no boundary conditions) of ζ = (s, U_z, d)(R, Z), and a non-rigid reference."""
    hs.n.value = float(n)
    H = fem_petsc.assemble_matrix(hs.H_form)
    H.assemble()
    z = fem.Function(hs.space)
    z.sub(0).interpolate(field)
    Hz = H.createVecLeft()
    H.mult(z.x.petsc_vec, Hz)
    value = z.x.petsc_vec.dot(Hz)
    ref = fem.Function(hs.space)
    ref.sub(0).interpolate(lambda x: np.vstack([np.sin(x[0] / 7), x[1] ** 2 / 400, np.cos(x[0] / 5)]))
    H.mult(ref.x.petsc_vec, Hz)
    scale = ref.x.petsc_vec.dot(Hz)
    H.destroy()
    return value, scale


@pytest.mark.parametrize("n, field, what", [
    (1, lambda x: np.vstack([0 * x[0], 0 * x[0], 2 + 0 * x[0]]), "translation perpendicular to the axis"),
    (1, lambda x: np.vstack([0 * x[0], -x[0], 2 * x[1]]), "rotation about a diameter"),
    (0, lambda x: np.vstack([x[0], 0 * x[0], -x[0]]), "rotation about the axis"),
])
def test_rigid_motions_cost_no_energy(b22, n, field, what):
    _, hs = b22
    value, scale = _quadratic_form(hs, n, field)
    assert scale > 0
    assert abs(value) < 1e-10 * scale, what


def test_axis_conditions_follow_regularity():
    assert axis_conditions(0) == (0, 2) and axis_conditions(1) == (0, 1) and axis_conditions(5) == (0, 1, 2)
    with pytest.raises(ValueError):
        axis_conditions(-1)


@pytest.mark.mpi
def test_unloaded_dome_is_stable_and_pressure_dofs_explain_the_negative_pivots(b22):
    _, hs = b22
    for n in range(4):
        r = hs.analyse(n)
        assert r["negative_pivots"] == hs.n_pressure and r["unstable"] == 0
        assert r["eigenvalues"][0] > 0


def test_the_kept_eigen_solver_matches_a_fresh_one(b22):
    """One EPS kept across analyses (its symbolic factorisation reused) gives what a fresh
    analyser gives: the same inertia and eigenvalues to well within SLEPc's 1e-9, on a loaded
    state, for the axis conditions of n = 0, 1 and ≥ 2 in turn; the mass without its stored zeros
    has the fully assembled mass's product to the bit with a fraction of its stored entries."""
    from dolfinx.fem import petsc as fem_petsc
    scene, hs = b22
    scene.reset()
    follower = scene.path_follower("test_hpath_kept_")
    follower.start()
    steps = []
    follower.on_accept = lambda record: steps.append(record)
    follower.run(lambda record: "enough" if len(steps) >= 2 else None)
    assert scene.pressure.value > 0
    for n in (0, 1, 2, 3, 0):
        fresh = HarmonicStability(scene.solid, [(scene.pressure, scene.solid.ds(int(DomeMarker.OUTER)), -1.0)],
                                  clamped=[DomeMarker.BASE], axis=DomeMarker.AXIS, prefix="test_hstab_fresh_")
        a, b = fresh.analyse(n), hs.analyse(n)
        assert b["unstable"] == a["unstable"] and b["negative_pivots"] == a["negative_pivots"]
        assert np.allclose(b["eigenvalues"], a["eigenvalues"], rtol=1e-9, atol=0)
        full = fem_petsc.assemble_matrix(hs.M_form, bcs=hs.bcs(n), diagonal=0.0)
        full.assemble()
        slim = hs.mass(n)
        x = full.createVecRight()
        x.setArray(np.sin(np.arange(x.getLocalSize()) + 1.0))
        y_full, y_slim = full.createVecLeft(), slim.createVecLeft()
        full.mult(x, y_full)
        slim.mult(x, y_slim)
        assert np.array_equal(y_full.array, y_slim.array)
        assert slim.getInfo()["nz_used"] < 0.5 * full.getInfo()["nz_used"]
        for v in (x, y_full, y_slim, full):
            v.destroy()
        fresh.destroy()
    follower.destroy()
    scene.reset()


@pytest.mark.mpi
def test_n0_turns_where_the_path_inertia_turns(b22):
    """Two independent assemblies of the same axisymmetric Hessian (the path's 2D one and the
    harmonic one with n = 0) must agree on stability at every step through the limit point."""
    scene, hs = b22
    follower = scene.path_follower("test_hpath_")
    seen = []
    follower.on_accept = lambda rec: seen.append((rec["extra_pivots"], hs.analyse(0)["unstable"]))
    follower.start()
    follower.run(lambda rec: "done" if rec["step"] >= 20 else None)
    follower.destroy()
    scene.reset()
    assert any(a == 1 for a, _ in seen) and any(a == 0 for a, _ in seen)   # the limit point is inside
    assert all(a == b for a, b in seen)


def _linear_zero(specimen: str, n: int, step_max: float) -> dict:
    """λ_n sampled at every accepted state of a path capped at `step_max`, its zero interpolated
    linearly between the last stable and the first unstable state (no solve)."""
    scene = DomeScene(DomeParams(**SPECIMENS[specimen]))
    hs = _stability(scene)
    follower = scene.path_follower("test_hpath_lin_", step_max=step_max, step=min(0.5, step_max))
    rows = []

    def on_accept(rec):
        r = hs.analyse(n)
        rows.append({"s": float(rec["s"]), "p": float(rec["load"]), "unstable": r["unstable"],
                     "lambda": r["eigenvalues"][0]})

    follower.on_accept = on_accept
    follower.start()
    follower.run(lambda rec: "bifurcated" if rows[-1]["unstable"] > 0 else None)
    follower.destroy()
    hs.destroy()
    return first_instability(rows)


def test_b26_breaks_symmetry_at_n2_before_its_limit_point():
    """The study's headline (results/studies/harmonic_stability): on the default mesh n = 2
    bifurcates at 5.58 kPa, far below the axisymmetric P_cr of 10.0 kPa, while the dome is still
    axisymmetrically stable. The zero is solved for, so it does not depend on where the path is
    sampled: at the path's default steps and at step_max 1 it is the same to 2e-5, and the linear
    zero between states of a path sampled at step_max 0.5 (no solve) lies within 3e-4 of it (at the
    default steps the linear zero is 1.6 % low)."""
    from workflows.studies.harmonic_stability import crossings, trace

    solved = []
    for step_max in (None, 1.0):
        rows, info = trace("B26", [2], MPI.COMM_WORLD, stop_at="all_crossed", step_max=step_max)
        c, = crossings(rows, [2], info)
        zero = next(r for r in rows if r["kind"] == "zero")
        assert c["bifurcates"] and c["before_limit_point"] and c["p_kPa"] == zero["p_kPa"]
        assert zero["path_extra_pivots"] == 0                       # still axisymmetrically stable
        assert abs(zero["lambda"]) < 1e-3 * max(abs(r["lambda"]) for r in rows)
        solved.append(c["p_kPa"])
    assert solved[0] == pytest.approx(solved[1], rel=2e-5)
    assert solved[0] == pytest.approx(5.58, rel=1e-3)
    dense = _linear_zero("B26", 2, 0.5)
    assert dense["p"] * 1e-3 == pytest.approx(solved[0], rel=3e-4)


def test_n0_zero_is_the_located_limit_point():
    """n = 0 under pressure control turns unstable at the pressure maximum: its zero, solved for
    along the path, and the follower's located limit point (a fold solve on dλ/ds = 0) are two
    independent computations of the same state."""
    from workflows.studies.harmonic_stability import consistency, crossings, trace

    rows, info = trace("B22", [0, 1], MPI.COMM_WORLD, stop_at="limit_point")
    c = crossings(rows, [0, 1], info)
    check = consistency(rows, info)
    assert check["n0_count_mismatches"] == [] and check["n0_steps"] >= 3
    assert c[0]["bifurcates"] and abs(check["n0_zero_s_minus_s_cr"]) < 1e-3
    assert abs(check["n0_zero_p_over_p_cr_minus_1"]) < 1e-8
    assert not c[1]["bifurcates"]
    lp = [r for r in rows if r["kind"] == "limit_point"]
    assert {r["n"] for r in lp} == {0, 1} and lp[0]["p_kPa"] == pytest.approx(info["p_cr_kPa"], rel=1e-10)


@pytest.fixture(scope="module")
def inflated_sphere():
    """A closed thick sphere (compressible neo-Hookean) inflated by an internal follower pressure:
    a free body, loaded, in equilibrium. The 2D solve holds u_Θ = 0 (the state is radial by
    symmetry, and this removes the axial translation); its reactions vanish up to discretisation."""
    import ufl
    from petsc4py import PETSc

    from forms.energies import make_energy
    from forms.loads import enclosed_volume
    from geometry.opened_shell import ShellMarker, closed_shell
    from solvers.snes import NonlinearProblem
    from forms.solid import Solid

    domain = closed_shell(1.0, 1.15, n_thickness=2, n_meridian=48)
    s = Solid(domain, make_energy("neo_hookean", mu=1.0, nu=0.45), axisymmetric=True, degree=2, basis="spherical")
    bcs = [s.fix_component_in_cells(m, 1) for m in (ShellMarker.SHELL, ShellMarker.SUPPORT)]
    p = fem.Constant(domain.mesh, PETSc.ScalarType(0.08))
    ds_in = s.ds(int(ShellMarker.INNER))
    potential = s.stored_energy - p * enclosed_volume(s.u, s.F, ds_in, True, normal_sign=-1.0)
    problem = NonlinearProblem(ufl.derivative(potential, s.w, s.dw), s.w, bcs, prefix="test_sphere_",
                               options={"snes_rtol": 1e-12, "snes_atol": 1e-13, "snes_max_it": 20})
    problem.solve()
    problem.destroy()
    hs = HarmonicStability(s, [(p, ds_in, -1.0)], clamped=[], axis=ShellMarker.AXIS, prefix="test_sphere_h_")
    return s, hs


def _generator(hs, solid, components):
    """ζ = (s, U_z, d) of a rigid motion given as (U_r, U_z, U_θ) of the current position x = X + u."""
    import ufl

    x = ufl.SpatialCoordinate(solid.mesh) + solid.u
    Ur, Uz, Ut = components(x[0], x[1])
    V0, dofs = hs.space.sub(0).collapse() if hs.mixed else (hs.space, None)
    f = fem.Function(V0)
    f.interpolate(fem.Expression(ufl.as_vector([Ur + Ut, Uz, Ur - Ut]), V0.element.interpolation_points(),
                                 comm=solid.mesh.comm))
    return f


@pytest.mark.parametrize("n, components, what", [
    (1, lambda r, z: (z, -r, -z), "rotation about a diameter"),
    (0, lambda r, z: (0.0 * r, 0.0 * r, r), "rotation about the axis"),
    (1, lambda r, z: (1.0 + 0.0 * r, 0.0 * r, -1.0 + 0.0 * r), "translation perpendicular to the axis"),
])
def test_loaded_free_body_rigid_motions_cost_nothing(inflated_sphere, n, components, what):
    """At an equilibrium the Hessian of a rotation- and translation-invariant potential (stored
    energy minus p times the enclosed volume) vanishes on the generators of rigid motions: this
    checks the pressure load's second variation and the prestress terms for n ≥ 1, which the
    path's own (n = 0) inertia cannot. Without the load term the rotation costs p d²V ≠ 0."""
    s, hs = inflated_sphere
    z = _generator(hs, s, components)
    hs.n.value = float(n)
    H = fem_petsc.assemble_matrix(hs.H_form)
    H.assemble()
    Hz = H.createVecLeft()
    H.mult(z.x.petsc_vec, Hz)
    value = z.x.petsc_vec.dot(Hz)
    ref = fem.Function(hs.space)
    ref.interpolate(lambda x: np.vstack([np.sin(3 * x[0]), x[1] ** 2, np.cos(2 * x[0])]))
    H.mult(ref.x.petsc_vec, Hz)
    scale = ref.x.petsc_vec.dot(Hz)
    H.destroy()
    assert scale > 0
    assert abs(value) < 1e-7 * scale, f"{what}: zᵀHz = {value:.3e} (scale {scale:.3e})"
