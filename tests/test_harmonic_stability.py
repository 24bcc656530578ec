"""Fourier-harmonic stability of an axisymmetric state: rigid motions cost nothing, the pressure
dofs account for every negative pivot of a stable mixed Hessian, n = 0 turns exactly where the
path's own inertia does, and the B = 26 dome breaks symmetry before its limit point."""

from __future__ import annotations

import numpy as np
import pytest
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc

from forms.fourier import axis_conditions
from geometry.dome import DomeMarker
from solvers.arclength import PathFollower
from solvers.harmonic_stability import HarmonicStability, first_crossing
from workflows.dome_scene import SPECIMENS, DomeParams, DomeScene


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


def test_unloaded_dome_is_stable_and_pressure_dofs_explain_the_negative_pivots(b22):
    _, hs = b22
    for n in range(4):
        r = hs.analyse(n)
        assert r["negative_pivots"] == hs.n_pressure and r["unstable"] == 0
        assert r["eigenvalues"][0] > 0


def test_n0_turns_where_the_path_inertia_turns(b22):
    """Two independent assemblies of the same axisymmetric Hessian (the path's 2D one and the
    harmonic one with n = 0) must agree on stability at every step through the limit point."""
    scene, hs = b22
    follower = PathFollower(scene.loaded_system(), scene.params.continuation(), load_scale=scene.pressure_scale,
                            prefix="test_hpath_")
    seen = []
    follower.on_accept = lambda rec: seen.append((rec["extra_pivots"], hs.analyse(0)["unstable"]))
    follower.start()
    follower.run(lambda rec: "done" if rec["step"] >= 20 else None)
    follower.destroy()
    scene.solid.w.x.array[:] = 0.0
    scene.pressure.value = 0.0
    assert any(a == 1 for a, _ in seen) and any(a == 0 for a, _ in seen)   # the limit point is inside
    assert all(a == b for a, b in seen)


def test_b26_breaks_symmetry_at_n2_before_its_limit_point():
    """Regression of the study's headline (results/studies/harmonic_stability): on the default
    mesh n = 2 bifurcates at 5.58 kPa, ΔV = 1.96 ml, far below the axisymmetric P_cr of 10.0 kPa
    (a mesh twice as fine moves it by less than the tolerance, see crossings.csv)."""
    scene = DomeScene(DomeParams(**SPECIMENS["B26"]))
    hs = _stability(scene)
    follower = PathFollower(scene.loaded_system(), scene.params.continuation(), load_scale=scene.pressure_scale,
                            prefix="test_hpath26_")
    rows = []

    def on_accept(rec):
        r = hs.analyse(2)
        lam = min(r["eigenvalues"], key=abs)
        rows.append({"s": float(rec["s"]), "p": float(rec["load"]), "unstable": r["unstable"], "lambda": lam,
                     "path_unstable": rec["extra_pivots"]})

    follower.on_accept = on_accept
    follower.start()
    follower.run(lambda rec: "bifurcated" if rows[-1]["unstable"] > 0 else None)
    follower.destroy()
    c = first_crossing(rows)
    assert c is not None and c["path_unstable"] == 0          # still axisymmetrically stable
    assert c["p"] * 1e-3 == pytest.approx(5.58, rel=0.02)
