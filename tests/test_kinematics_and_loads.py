"""Axisymmetric kinematics and the load functionals against exact results."""

from __future__ import annotations

import numpy as np
import pytest
import ufl
from dolfinx import fem, mesh

from forms.functionals import assemble_global, min_at_quadrature_points
from forms.kinematics import Kinematics, axisymmetric_F, axisymmetric_weight
from forms.loads import enclosed_volume, follower_pressure_virtual_work

R0, R1, H = 0.5, 1.5, 1.0


@pytest.fixture(scope="module")
def ring(comm):
    """Meridional section of a hollow cylinder, R0 ≤ r ≤ R1, 0 ≤ z ≤ H, P2 displacement."""
    msh = mesh.create_rectangle(comm, [[R0, 0.0], [R1, H]], [6, 5], mesh.CellType.triangle)
    V = fem.functionspace(msh, ("Lagrange", 2, (2,)))
    return msh, V


def test_homogeneous_deformation_is_reproduced_exactly(ring):
    msh, V = ring
    a, b, c = 0.1, -0.05, 0.2
    u = fem.Function(V)
    u.interpolate(lambda x: np.vstack([a * x[0], b * x[1] + c * x[0]]))
    F = axisymmetric_F(u, msh)
    expected = np.array([[1 + a, 0, 0], [c, 1 + b, 0], [0, 0, 1 + a]])
    err = ufl.inner(F - ufl.as_matrix(expected.tolist()), F - ufl.as_matrix(expected.tolist()))
    assert assemble_global(err * ufl.dx, msh.comm) < 1e-24
    J = Kinematics(F, axisymmetric=True).J
    assert min_at_quadrature_points(J, msh, 4) == pytest.approx(np.linalg.det(expected), rel=1e-12)
    # deformed volume of the body of revolution
    volume = assemble_global(J * axisymmetric_weight(msh) * ufl.dx, msh.comm)
    exact = np.pi * (1 + a) ** 2 * (R1**2 - R0**2) * H * (1 + b)
    assert volume == pytest.approx(exact, rel=1e-12)


def test_enclosed_volume_of_closed_surface_is_the_deformed_volume(ring):
    """(1/3)∮ x·n da over the whole boundary = ∫ J dV, for a non-uniform displacement."""
    msh, V = ring
    u = fem.Function(V)
    u.interpolate(lambda x: np.vstack([0.1 * x[0] * x[1], 0.05 * x[0] ** 2 - 0.1 * x[1] ** 2]))
    F = axisymmetric_F(u, msh)
    md = {"quadrature_degree": 8}
    V_surface = assemble_global(enclosed_volume(u, F, ufl.ds(metadata=md), True, normal_sign=+1.0), msh.comm)
    V_body = assemble_global(ufl.det(F) * axisymmetric_weight(msh) * ufl.dx(metadata=md), msh.comm)
    assert V_surface == pytest.approx(V_body, rel=1e-10)


def test_follower_pressure_is_the_derivative_of_the_volume_potential(ring):
    """On the top face with fixed ends, δ(p V) = ∫ −p n·δu da at every dof not on the edge."""
    msh, V = ring
    u = fem.Function(V)
    u.interpolate(lambda x: np.vstack([0.05 * (x[0] - R0) * (R1 - x[0]), 0.1 * np.sin(x[0]) * x[1]]))
    top = mesh.locate_entities_boundary(msh, 1, lambda x: np.isclose(x[1], H))
    tags = mesh.meshtags(msh, 1, top, np.full(top.size, 7, dtype=np.int32))
    ds = ufl.Measure("ds", domain=msh, subdomain_data=tags, metadata={"quadrature_degree": 8})(7)
    F = axisymmetric_F(u, msh)
    v = ufl.TestFunction(V)
    p = 2.5
    from_potential = fem.assemble_vector(fem.form(ufl.derivative(p * enclosed_volume(u, F, ds, True), u, v)))
    direct = fem.assemble_vector(fem.form(follower_pressure_virtual_work(p, F, v, ds, True)))
    for vec in (from_potential, direct):
        vec.scatter_reverse(la_insert_mode())
    edge = fem.locate_dofs_geometrical(V, lambda x: np.isclose(x[1], H) & (np.isclose(x[0], R0) | np.isclose(x[0], R1)))
    keep = np.ones(V.dofmap.index_map.size_local * 2, dtype=bool)
    for d in edge[edge < V.dofmap.index_map.size_local]:
        keep[2 * d: 2 * d + 2] = False
    a = from_potential.array[: keep.size][keep]
    b = direct.array[: keep.size][keep]
    assert np.abs(b).max() > 1e-3  # the load is not trivially zero
    np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-12 * np.abs(b).max())


def la_insert_mode():
    from dolfinx import la

    return la.InsertMode.add
