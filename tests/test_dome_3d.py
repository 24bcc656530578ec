"""The 3D dome (the section revolved) is the same body as the axisymmetric one: its volume and
the cavity volume above its outer surface agree with the 2π r-weighted integrals of the section."""

from __future__ import annotations

import pytest
import ufl
from dolfinx import fem

from forms.functionals import assemble_global
from forms.kinematics import axisymmetric_weight
from forms.loads import enclosed_volume
from geometry.dome import DomeMarker, dome, dome_3d
from parameters import ParameterError


@pytest.fixture(scope="module")
def meshes():
    kw = dict(A=22.0, B=22.0, t=3.5, theta=65.0)
    return dome_3d(**kw, h=3.5), dome(**kw, n_thickness=2, n_meridian=24, cell="triangle")


def test_revolved_dome_has_the_sections_volume_and_cavity(meshes):
    d3, d2 = meshes
    for marker in (DomeMarker.OUTER, DomeMarker.INNER, DomeMarker.BASE):
        assert len(d3.facet_tags.find(int(marker))) > 0
    comm = d3.mesh.comm
    solid_3d = assemble_global(1.0 * ufl.dx(domain=d3.mesh), comm)
    solid_2d = assemble_global(axisymmetric_weight(d2.mesh) * ufl.dx(domain=d2.mesh), comm)
    assert solid_3d == pytest.approx(solid_2d, rel=1e-4)     # quadratic facets approximate the revolution (1.3e-5 here)

    def cavity(domain, axisymmetric):
        V = fem.functionspace(domain.mesh, ("Lagrange", 1, (domain.mesh.geometry.dim,)))
        u = fem.Function(V)
        ds = ufl.Measure("ds", domain=domain.mesh, subdomain_data=domain.facet_tags)(int(DomeMarker.OUTER))
        return assemble_global(enclosed_volume(u, _F(u, axisymmetric), ds, axisymmetric), comm)

    assert cavity(d3, False) == pytest.approx(cavity(d2, True), rel=1e-4)


def _F(u, axisymmetric):
    from forms.kinematics import F_3d, axisymmetric_F

    return axisymmetric_F(u, u.function_space.mesh) if axisymmetric else F_3d(u)


def test_element_size_is_range_checked():
    with pytest.raises(ParameterError) as info:
        dome_3d(h=0.01)
    assert info.value.name == "h"
