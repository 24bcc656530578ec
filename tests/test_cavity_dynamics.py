"""Generalized-α with the cavity pressure as an unknown: the drive holds exactly, a slow pump
follows the quasi-static path, and the undamped scheme keeps the energy balance."""

from __future__ import annotations

import numpy as np
import pytest

from scenes.dome import SPECIMENS, DomeParams, DomeScene
from scenes.dynamic_dome import DENSITY, DynamicDome
from solvers.cavity_dynamics import CavityTimeStepper
from solvers.generalized_alpha import Scheme


@pytest.fixture(scope="module")
def dome():
    scene = DomeScene(DomeParams(**SPECIMENS["B22"]))
    return scene, DynamicDome(scene, DENSITY)


def _stepper(scene, dyn, scheme, dt, drive):
    scene.solid.w.x.array[:] = 0.0
    st = CavityTimeStepper(scene.solid.w, dyn.residual_at, dyn.inertia, dyn.volume, scene.bcs, scheme, dt, drive,
                           stored_energy=dyn.stored_energy,
                           force_scale=dyn.force_scale(), prefix="test_cav_")
    st.set_initial_state(None, 0.0)
    return st


def test_a_drive_needs_a_pressure_or_a_volume(dome):
    scene, dyn = dome
    with pytest.raises(ValueError):
        _stepper(scene, dyn, Scheme.newmark(), 1e-3, (0.0, 0.0, lambda t: 0.0))


def _rising_path(scene):
    """(ΔV ml, p kPa) of the arc-length path up to its pressure maximum, sampled densely enough
    for linear interpolation (steps ≤ 0.1); the state is reset."""
    follower = scene.path_follower("test_cav_path_", step=0.1, step_max=0.1)
    pts = [(0.0, 0.0)]
    follower.on_accept = lambda rec: pts.append(((rec["response"] - scene.V0) * 1e-3, rec["load"] * 1e-3))
    follower.start()
    follower.run(lambda rec: "past" if rec["dload_ds"] < 0 else None)
    follower.destroy()
    scene.reset()
    return np.array(pts[:-1])


def test_slow_pump_follows_the_quasi_static_path_and_holds_the_volume(dome):
    """A pump at 2 ml/s (ΔV_cr in ~0.7 s ≈ 70 T0) with ρ∞ = 0.5: the cavity pressure at each
    prescribed volume agrees with the arc-length path within 0.5 % of P_cr, and ΔV is held to
    round-off (the constraint is imposed at t_{n+1})."""
    scene, dyn = dome
    path = _rising_path(scene)
    Q = 2.0e3   # mm³/s
    st = _stepper(scene, dyn, Scheme.generalized_alpha(0.5), 2e-3, (0.0, 1.0, lambda t: scene.V0 + Q * t))
    samples = []
    for _ in range(250):   # to ΔV = 1.0 ml
        st.step()
        samples.append(((st.volume - scene.V0) * 1e-3, st.p * 1e-3, st.t))
    st.destroy()
    for v, pk, t in samples[50:]:   # after the start-up transient of an abrupt pump start
        assert v == pytest.approx(Q * t * 1e-3, rel=1e-9)
        assert abs(pk - np.interp(v, path[:, 0], path[:, 1])) < 5e-3 * path[:, 1].max()


@pytest.mark.mpi
def test_newmark_keeps_the_energy_balance_through_a_ramp(dome):
    """Average acceleration (no numerical dissipation), a ramp to 3 kPa in ~2 T0: kinetic +
    stored − ∫p dV stays within 0.2 % of the work done."""
    scene, dyn = dome
    st = _stepper(scene, dyn, Scheme.newmark(), 2.5e-4, (1.0, 0.0, lambda t: 1.5e5 * t))
    for _ in range(80):
        st.step()
    e = st.energies()
    st.destroy()
    assert e["kinetic"] > 1e-3 * e["external_work"]   # a dynamic run, not a quasi-static one
    assert abs(e["total"]) < 2e-3 * e["external_work"]


@pytest.mark.parametrize("drive", ["pressure_ramp", "pump"])
def test_a_kept_tangent_gives_full_newtons_steps_with_fewer_factorisations(dome, drive):
    """Modified Newton (reuse_tangent) stops on the same residual and drive test as full Newton:
    over 60 steps of a fast ramp (or pump) the pole, the pressure and the volume agree to Newton's
    tolerance, with far fewer factorised tangents."""
    scene, dyn = dome
    drives = {"pressure_ramp": (1.0, 0.0, lambda t: 4e5 * t), "pump": (0.0, 1.0, lambda t: scene.V0 + 5e4 * t)}
    out = {}
    for reuse in (False, True):
        scene.solid.w.x.array[:] = 0.0
        st = CavityTimeStepper(scene.solid.w, dyn.residual_at, dyn.inertia, dyn.volume, scene.bcs,
                               Scheme.generalized_alpha(0.8), 2.5e-4, drives[drive], stored_energy=dyn.stored_energy,
                               force_scale=dyn.force_scale(), prefix="test_cav_reuse_", reuse_tangent=reuse)
        st.set_initial_state(None, 0.0)
        for _ in range(60):
            st.step()
        out[reuse] = (scene.pole_displacement()[0], st.p, st.volume - scene.V0, st.tangent_assemblies)
        st.destroy()
    scene.solid.w.x.array[:] = 0.0
    (uz0, p0, dv0, k0), (uz1, p1, dv1, k1) = out[False], out[True]
    assert abs(uz0) > 0.1   # the pole has moved (mm)
    assert uz1 == pytest.approx(uz0, rel=1e-6)
    assert p1 == pytest.approx(p0, rel=1e-6)
    assert dv1 == pytest.approx(dv0, rel=1e-6)
    assert k1 < k0 / 3


def test_the_residual_without_lifting_is_the_full_residual_to_the_bit(dome):
    """The dome's conditions are zero and the iterates keep them: the stepper's residual, which
    skips the lifting term there, equals solvers.snes.assemble_residual's, bit for bit, at a moving
    state; a start off the conditions brings the lifting back (again the full residual, and not
    the one without the lifting)."""
    from solvers.snes import assemble_load_vector, assemble_residual
    scene, dyn = dome
    st = _stepper(scene, dyn, Scheme.generalized_alpha(0.8), 2.5e-4, (0.0, 1.0, lambda t: scene.V0 + 5e4 * t))
    rows = st._assemble_residual.rows
    assert rows.size > 0
    for _ in range(20):
        st.step()
    assert abs(scene.pole_displacement()[0]) > 0.01
    st.p_alpha.value = st.p
    st._assemble_residual(st.b, st.w.x.petsc_vec)
    full = st.b.duplicate()
    assemble_residual(full, st.R_form, st.K_form, st.bcs, st.w.x.petsc_vec)
    assert np.array_equal(st.b.array, full.array)
    assert np.abs(full.array).max() > 0 and not np.any(full.array[rows])   # on the conditions: no lifting
    off = np.zeros_like(scene.solid.w.x.array)
    off[:] = 1e-3          # nonzero on the clamped base too
    st.set_initial_state(off, 0.0)
    st._assemble_residual(st.b, st.w.x.petsc_vec)
    assemble_residual(full, st.R_form, st.K_form, st.bcs, st.w.x.petsc_vec)
    assert np.array_equal(st.b.array, full.array)
    plain = assemble_load_vector(st.R_form, [])          # R without the lifting
    free = np.setdiff1d(np.arange(plain.getLocalSize()), rows)
    assert not np.allclose(plain.array[free], full.array[free], rtol=0, atol=1e-12 * np.abs(full.array).max())
    for v in (full, plain):
        v.destroy()
    st.destroy()
    scene.solid.w.x.array[:] = 0.0
