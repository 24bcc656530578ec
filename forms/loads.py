"""Loads as UFL: follower pressure, the enclosed-volume functional, boundary tractions.

All functionals are written on the reference configuration (nominal quantities). With
`axisymmetric=True`, vectors live on the meridional plane (r, z) and surface integrals carry the
factor 2πR of the body of revolution (R: reference radius).
"""

from __future__ import annotations

import ufl
from ufl.domain import extract_unique_domain

from forms.kinematics import as_3d_vector, axisymmetric_weight


def nanson(F, N):
    """n da = J F^(−T) N dA (3D vectors; the area-weighted current normal)."""
    return ufl.det(F) * ufl.inv(F).T * as_3d_vector(N)


def _weight(mesh, axisymmetric: bool):
    return axisymmetric_weight(mesh) if axisymmetric else 1.0


def enclosed_volume(u, F, ds, axisymmetric: bool, normal_sign: float = -1.0):
    """Volume functional V(u) = (1/3) ∫ x·n da over the boundary part `ds`, current configuration.

    `normal_sign = −1` for a region that lies outside the solid (a fluid cavity wetting the
    solid, or the inside of an inflated sphere): the region's outward normal is then −N. Over a
    closed surface this is the enclosed volume; over an open surface whose edge is fixed (or
    lies on a symmetry plane or the axis), V(u) − V(0) is the volume swept by the surface, which
    is independent of the origin.
    """
    mesh = extract_unique_domain(u)
    X = ufl.SpatialCoordinate(mesh)
    x = as_3d_vector(X + u)
    N = ufl.FacetNormal(mesh)
    return normal_sign / 3.0 * ufl.dot(x, nanson(F, N)) * _weight(mesh, axisymmetric) * ds


def follower_pressure_virtual_work(p, F, v, ds, axisymmetric: bool, normal_sign: float = -1.0):
    """Virtual work ∫ t·v dA of a fluid pressure p acting on the solid's boundary `ds`.

    The fluid fills the region on the `normal_sign` side of the solid (−1: outside the solid, the
    usual case), so the nominal traction is t = normal_sign · p J F^(−T) N, i.e. −p n da: the
    fluid pushes on the solid. This equals the directional derivative of p·V(u)
    (`enclosed_volume`) wherever the surface's edge is fixed — a test checks it — which is why the
    scenes derive pressure loads from the potential: the tangent is then exactly symmetric.
    """
    mesh = extract_unique_domain(v)
    N = ufl.FacetNormal(mesh)
    t = normal_sign * p * nanson(F, N)  # traction of the fluid on the solid, per unit reference area
    return ufl.dot(t, as_3d_vector(v)) * _weight(mesh, axisymmetric) * ds


def dead_traction_work(t, u, ds, axisymmetric: bool):
    """Potential energy of a dead nominal traction t (per unit reference area): −∫ t·u dA."""
    mesh = extract_unique_domain(u)
    return -ufl.dot(t, u) * _weight(mesh, axisymmetric) * ds
