"""Kinematics as UFL: deformation gradients, invariants and principal stretches.

Axisymmetric problems are solved on the meridional plane with coordinates x = (r, z) and a
displacement u = (u_r, u_z). The 3D deformation gradient in the cylindrical basis (e_r, e_z, e_θ)
is block diagonal,

    F = [[1 + ∂u_r/∂r,   ∂u_r/∂z, 0              ],
         [  ∂u_z/∂r, 1 + ∂u_z/∂z, 0              ],
         [        0,           0, 1 + u_r / r    ]],

and a volume integral over the body of revolution is ∫ (·) 2π r dx over the meridional section.
The hoop entry is singular on the axis only formally: u_r = 0 there and quadrature points never
lie on r = 0.
"""

from __future__ import annotations

from functools import cached_property

import ufl

# Regularisation of the eigenvalue formulas, relative to the invariant scale: it moves a stretch
# by ~1e-16 relative (far below the solver tolerances) and keeps every derivative finite when two
# stretches coincide (the reference state, equibiaxial states, the pole of a shell).
_EIG_EPS = 1e-8


def radius(mesh_or_x):
    """r = x[0] of the meridional plane (accepts a mesh or a SpatialCoordinate)."""
    x = mesh_or_x if isinstance(mesh_or_x, ufl.core.expr.Expr) else ufl.SpatialCoordinate(mesh_or_x)
    return x[0]


def axisymmetric_weight(mesh_or_x):
    """The factor 2πr that turns dx / ds on the meridional plane into volume / area measures."""
    return 2.0 * ufl.pi * radius(mesh_or_x)


def axisymmetric_F(u, mesh_or_x):
    """3×3 deformation gradient (basis e_r, e_z, e_θ) of a meridional displacement u = (u_r, u_z)."""
    r = radius(mesh_or_x)
    g = ufl.grad(u)
    return ufl.as_matrix(
        [
            [1.0 + g[0, 0], g[0, 1], 0.0],
            [g[1, 0], 1.0 + g[1, 1], 0.0],
            [0.0, 0.0, 1.0 + u[0] / r],
        ]
    )


def F_3d(u):
    """Deformation gradient of a 3D displacement."""
    return ufl.Identity(len(u)) + ufl.grad(u)


def as_3d_vector(v):
    """Embed a meridional vector (v_r, v_z) into the 3D basis (e_r, e_z, e_θ) as (v_r, v_z, 0)."""
    if ufl.shape(v) == (3,):
        return v
    return ufl.as_vector([v[0], v[1], 0.0])


class Kinematics:
    """Everything a strain energy may ask of a deformation gradient F (a 3×3 UFL expression).

    `axisymmetric=True` declares the block structure above, which gives the principal stretches
    in closed form (the 2×2 in-plane eigenproblem plus the hoop stretch). Otherwise the general
    3×3 closed form (trigonometric, regularised at repeated roots) is used.
    """

    def __init__(self, F, axisymmetric: bool = False):
        if ufl.shape(F) != (3, 3):
            raise ValueError(f"Kinematics needs a 3×3 deformation gradient, got shape {ufl.shape(F)}")
        self.F = F
        self.axisymmetric = axisymmetric

    @cached_property
    def J(self):
        return ufl.det(self.F)

    @cached_property
    def C(self):
        return self.F.T * self.F

    @cached_property
    def I1(self):
        return ufl.tr(self.C)

    @cached_property
    def I2(self):
        return 0.5 * (self.I1**2 - ufl.tr(self.C * self.C))

    @cached_property
    def I3(self):
        return self.J**2

    @cached_property
    def I1_bar(self):
        """First invariant of the isochoric part J^(-2/3) C."""
        return self.J ** (-2.0 / 3.0) * self.I1

    def isochoric(self) -> "Kinematics":
        """Kinematics of F̄ = J^(-1/3) F (same structure, det F̄ = 1)."""
        return Kinematics(self.J ** (-1.0 / 3.0) * self.F, self.axisymmetric)

    @cached_property
    def principal_stretches(self):
        """(λ1, λ2, λ3): square roots of the eigenvalues of C, smooth at repeated values."""
        c2 = self.principal_stretches_squared
        return tuple(ufl.sqrt(c) for c in c2)

    @cached_property
    def principal_stretches_squared(self):
        if self.axisymmetric:
            return _axisymmetric_eigenvalues(self.C)
        return _symmetric_3x3_eigenvalues(self.C)


def _axisymmetric_eigenvalues(C):
    """Eigenvalues of a block-diagonal C: the in-plane 2×2 pair in closed form, then C_θθ.

    λ² = (T ± D)/2 with D = sqrt((C_rr − C_zz)² + 4 C_rz²). At equal in-plane stretches D = 0 and
    dD/dC is unbounded, so D is regularised as sqrt(D² + (ε T)²): the eigenvalues move by
    O(ε² T) and every derivative stays finite; any symmetric function of the pair (all energies
    are) has the right limit.
    """
    T = C[0, 0] + C[1, 1]
    D = ufl.sqrt((C[0, 0] - C[1, 1]) ** 2 + 4.0 * C[0, 1] ** 2 + (_EIG_EPS * T) ** 2)
    return (0.5 * (T + D), 0.5 * (T - D), C[2, 2])


def _symmetric_3x3_eigenvalues(C):
    """Eigenvalues of a symmetric positive 3×3 C by the trigonometric (Smith) formula.

    With q = tr C / 3, p² = tr((C − qI)²) / 6 and r = det((C − qI)/p) / 2 ∈ [−1, 1], the roots are
    q + 2p cos(φ + 2πk/3), φ = acos(r)/3. Repeated roots make p → 0 and |r| → 1, where acos and
    1/p have unbounded derivatives; p² is regularised by (ε q)² and r is pulled inside (−1, 1) by
    a factor (1 − ε²), which moves the eigenvalues by O(ε q) and keeps derivatives finite.
    """
    eye = ufl.Identity(3)
    q = ufl.tr(C) / 3.0
    Cd = C - q * eye
    p = ufl.sqrt(ufl.tr(Cd * Cd) / 6.0 + (_EIG_EPS * q) ** 2)
    r = (1.0 - _EIG_EPS**2) * ufl.det(Cd / p) / 2.0
    r = ufl.max_value(ufl.min_value(r, 1.0 - _EIG_EPS**2), -1.0 + _EIG_EPS**2)
    phi = ufl.acos(r) / 3.0
    e1 = q + 2.0 * p * ufl.cos(phi)
    e3 = q + 2.0 * p * ufl.cos(phi + 2.0 * ufl.pi / 3.0)
    e2 = 3.0 * q - e1 - e3
    return (e1, e2, e3)
