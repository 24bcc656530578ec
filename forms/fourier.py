"""Non-axisymmetric perturbations of an axisymmetric state, one Fourier harmonic at a time.

A body of revolution in an axisymmetric state u0(R, Z) (meridional plane, basis e_r, e_z, e_θ)
is perturbed by a displacement of circumferential wave number n,

    δu = U_r(R, Z) cos nΘ e_r + U_z(R, Z) cos nΘ e_z + U_θ(R, Z) sin nΘ e_θ      (δq = Q cos nΘ).

In cylindrical coordinates Grad δu has entries (rows r, z, θ; columns ∂_R, ∂_Z, (1/R)∂_Θ)

    [[∂_R u_r, ∂_Z u_r, (∂_Θ u_r − u_θ)/R],
     [∂_R u_z, ∂_Z u_z,  ∂_Θ u_z / R      ],
     [∂_R u_θ, ∂_Z u_θ, (∂_Θ u_θ + u_r)/R]],

so δF = δF_c cos nΘ + δF_s sin nΘ with the two 3×3 amplitudes below. Because the base state and
the basis turn together with Θ, any quadratic form of (δu, δF, δq) — the second variation of an
energy density — integrates over Θ to π [Q(c-part) + Q(s-part)]: the harmonics decouple and each
is a 2D problem on the meridional mesh. The second variation is then the Hessian of

    Φ_n(ζ) = ∫ [Π(F0 + δF_c) + Π(F0 + δF_s)] π R dA  (and the same for the load terms)

at ζ = 0, by ufl.derivative; nothing of the linearisation is written by hand.

Regularity on the axis (the unknowns are ζ = (s, U_z, d) with U_r = (s + d)/2, U_θ = (s − d)/2,
so that every condition is a plain Dirichlet condition on one component):
n = 0: U_r = U_θ = 0 (s = d = 0);  n = 1: U_z = 0 and U_r + U_θ = 0 (s = 0: a translation
perpendicular to the axis is allowed);  n ≥ 2: δu = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import ufl

from forms.kinematics import radius

# ζ's displacement components and which of them vanish on the axis, by wave number
S, UZ, D = 0, 1, 2


def axis_conditions(n: int) -> tuple[int, ...]:
    """The components of ζ = (s, U_z, d) fixed to zero on the axis for wave number n."""
    if n < 0:
        raise ValueError(f"wave number n = {n}: must be >= 0")
    return (S, D) if n == 0 else ((S, UZ) if n == 1 else (S, UZ, D))


@dataclass(frozen=True)
class Harmonic:
    """The cos- and sin-amplitudes of δu and δF for the perturbation amplitudes ζ."""

    du_c: ufl.core.expr.Expr
    du_s: ufl.core.expr.Expr
    dF_c: ufl.core.expr.Expr
    dF_s: ufl.core.expr.Expr


def harmonic(zeta_u, n, mesh_or_x) -> Harmonic:
    """δu and δF amplitudes (basis e_r, e_z, e_θ) of the harmonic n for ζ = (s, U_z, d); `n` may
    be a fem.Constant, so one compiled form serves every wave number."""
    R = radius(mesh_or_x)
    Ur = 0.5 * (zeta_u[S] + zeta_u[D])
    Ut = 0.5 * (zeta_u[S] - zeta_u[D])
    Uz = zeta_u[UZ]
    gr, gz, gt = ufl.grad(Ur), ufl.grad(Uz), ufl.grad(Ut)
    dF_c = ufl.as_matrix([[gr[0], gr[1], 0.0],
                          [gz[0], gz[1], 0.0],
                          [0.0, 0.0, (n * Ut + Ur) / R]])
    dF_s = ufl.as_matrix([[0.0, 0.0, (-n * Ur - Ut) / R],
                          [0.0, 0.0, -n * Uz / R],
                          [gt[0], gt[1], 0.0]])
    return Harmonic(ufl.as_vector([Ur, Uz, 0.0]), ufl.as_vector([0.0, 0.0, Ut]), dF_c, dF_s)


def circumferential_weight(mesh_or_x):
    """π R: ∫ cos² nΘ dΘ = ∫ sin² nΘ dΘ = π (n ≥ 1) times the radius. For n = 0 the harmonic is
    the meridional (cos) part plus the decoupled torsion (sin) part, each weighted alike; a
    common positive factor does not change the inertia of a second variation."""
    return ufl.pi * radius(mesh_or_x)
