"""Field output (workflows.run.fields): written in VTK, read back by pyvista inside the container,
and checked against the closed form of the inflated thick sphere; the dome path's fields carry
the path's own states."""

from __future__ import annotations

import gc

import numpy as np
import pytest
from mpi4py import MPI

from scenes.dome import DomeParams
from scenes.sphere import InflatedSphere, InflationParams
from solvers.snes import NonlinearProblem
from workflows.models import closed_forms
from workflows.run.fields import FieldOutput
from workflows.run.output import read_csv
from workflows.snap_through import run

pv = pytest.importorskip("pyvista")


def read_states(pvd):
    """{time: the grid of that state} of a .pvd time series, read by pyvista."""
    reader = pv.get_reader(str(pvd))
    states = {}
    for t in reader.time_values:
        reader.set_active_time_value(t)
        block = reader.read()
        states[t] = block[0] if isinstance(block, pv.MultiBlock) else block
    return states


def test_sphere_fields_read_back_in_pyvista_match_the_closed_form(tmp_path):
    """Inflated thick incompressible neo-Hookean sphere (A/B = 0.9, μ = 1): at every point the
    largest principal stretch is the hoop stretch λ = r/R with r³ = R³ + a³ − A³, and the von Mises
    stress is μ(λ² − λ⁻⁴) (σ_θθ − σ_rr of the exact solution); J = 1."""
    if MPI.COMM_WORLD.size > 1:
        pytest.skip("serial: pyvista reads the rank-0 view of the file")
    params = InflationParams()
    sphere = InflatedSphere(params, MPI.COMM_WORLD, prefix="test_fields_")
    out = FieldOutput(sphere.solid, tmp_path / "sphere", "vtk", stress_unit=("mu", 1.0), constants=("p",))
    problem = NonlinearProblem(sphere.residual, sphere.solid.w, sphere.bcs, prefix="test_fields_")
    _, p_max = closed_forms.sphere_pressure_maximum(params.ratio, params.mu)
    loads = [0.3 * p_max, 0.6 * p_max]
    for p in loads:
        sphere.pressure.value = p
        problem.solve()
        out.write(p, p=p)
    out.close()
    problem.destroy()
    states = read_states(tmp_path / "sphere.pvd")
    assert list(states) == pytest.approx(loads, rel=1e-12)
    for p, grid in states.items():
        lam_a = closed_forms.sphere_stretch_at_pressure(p, params.ratio, params.mu)
        X = grid.points[:, :2]
        R = np.hypot(X[:, 0], X[:, 1])
        lam = np.cbrt(R**3 + (lam_a**3 - 1.0) * params.A**3) / R
        d = grid.point_data
        assert np.allclose(d["p"], p)
        assert np.max(np.abs(d["J"] - 1.0)) < 2e-3
        # nodal values of a gradient: O(h²) at the Q2 nodes, ~1 % of λ − 1 on this mesh
        assert np.max(np.abs(d["stretch_max"] - lam)) < 0.015 * (lam_a - 1.0)
        vm = params.mu * (lam**2 - lam**-4)
        assert np.max(np.abs(d["von_mises_mu"] - vm)) < 0.02 * vm.max()
        # the displacement moves each point radially to r = λ R
        u = d["displacement"][:, :2]
        assert np.allclose(np.hypot(*(X + u).T), lam * R, atol=2e-3 * params.A)


def test_dome_path_fields_are_the_path_states(tmp_path):
    """A short B = 22 path written as VTK: one state per accepted step plus the reference, at the
    path's arc length, carrying the step's p and ΔV, with the pole displacement of path.csv; the
    run's staging folder is gone when it ends (dolfinx's VTKFile recreated its folder when destroyed)."""
    if MPI.COMM_WORLD.size > 1:
        pytest.skip("serial: pyvista reads the rank-0 view of the file")
    params = DomeParams(B=22.0, n_thickness=1, n_meridian=12, corner_refinement=4.0, max_steps=4)
    out = tmp_path / "B22"
    run(params, MPI.COMM_WORLD, out, quiet=True, checkpoint=False, field_format="vtk")
    gc.collect()        # the run's writer, if still alive, goes now (at the latest, at exit)
    assert [p.name for p in tmp_path.iterdir() if p.suffix != ".lock"] == ["B22"]
    rows = read_csv(out / "path.csv")
    states = read_states(out / "fields" / "path.pvd")
    assert list(states) == pytest.approx([0.0] + [r["s"] for r in rows], abs=1e-12)
    pole = np.array([0.0, 22.0 + 3.5 / 2])
    for (t, grid), row in zip(list(states.items())[1:], rows):
        assert np.allclose(grid.point_data["p_kPa"], row["p_kPa"]) and np.allclose(grid.point_data["dV_ml"], row["dV_ml"])
        k = np.argmin(np.linalg.norm(grid.points[:, :2] - pole, axis=1))
        assert grid.point_data["displacement"][k, 1] == pytest.approx(row["pole_uz_mm"], rel=1e-9, abs=1e-12)
    first = states[0.0].point_data
    assert np.allclose(first["J"], 1.0) and np.allclose(first["von_mises_kPa"], 0.0, atol=1e-9)
