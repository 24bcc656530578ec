"""Inertia as UFL: the virtual work of d'Alembert forces ρ a·δu (and, with a = δu = v, twice
the kinetic energy density).

Only the first `dim` components of the state are displacements (a mixed state (u, q) carries a
pressure that has no inertia). Orthogonal changes of basis (e.g. displacement components in the
local spherical basis) leave ρ a·δu unchanged, so the components can be used as they are.
"""

from __future__ import annotations


def inertial_work(rho, a, dw, dim: int, weight, dx):
    """∫ ρ a·δu (· 2πr for axisymmetric problems) over `dx`; a, dw: state-shaped expressions."""
    return rho * sum(a[i] * dw[i] for i in range(dim)) * weight * dx


def kinetic_energy(rho, v, dim: int, weight, dx):
    """½ ∫ ρ v·v dV."""
    return 0.5 * inertial_work(rho, v, v, dim, weight, dx)
