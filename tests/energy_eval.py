"""Evaluate a strain energy and its UFL stress at given deformation gradients (test helper).

The deformation gradient is a dolfinx Constant on a one-cell mesh, so each energy's W and
P = ∂W/∂F are compiled once and then evaluated for any F by updating the constant.
"""

from __future__ import annotations

import numpy as np
import ufl
from dolfinx import fem, mesh
from mpi4py import MPI

from forms.energies.base import reference_stress
from forms.kinematics import Kinematics

_MESH = None


def one_cell_mesh():
    global _MESH
    if _MESH is None:
        _MESH = mesh.create_unit_cube(MPI.COMM_SELF, 1, 1, 1)
    return _MESH


class EnergyProbe:
    """W(F) and P(F) of `energy` (stored-energy density at q = 0 for incompressible energies)."""

    def __init__(self, energy, axisymmetric: bool = False):
        msh = one_cell_mesh()
        self.Fc = fem.Constant(msh, np.eye(3))
        F = ufl.variable(self.Fc)
        k = Kinematics(F, axisymmetric)
        W = energy.W(k)
        if energy.incompressible:
            # What the mixed formulation stores at q = 0: W − c0 ln J (stress-free reference).
            W = W - reference_stress(energy, axisymmetric) * ufl.ln(k.J)
        point = np.array([[0.25, 0.25, 0.25]])
        self._W = fem.Expression(W, point)
        self._P = fem.Expression(ufl.diff(W, F), point)
        self._cells = np.array([0], dtype=np.int32)
        self._msh = msh

    def _eval(self, expr, F):
        self.Fc.value[:] = np.asarray(F, dtype=float)
        return expr.eval(self._msh, self._cells)

    def W(self, F) -> float:
        return float(self._eval(self._W, F).ravel()[0])

    def P(self, F) -> np.ndarray:
        return self._eval(self._P, F).reshape(3, 3)


def rotation(axis, angle) -> np.ndarray:
    axis = np.asarray(axis, dtype=float)
    axis /= np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def random_F(rng, size=0.3, axisymmetric=False) -> np.ndarray:
    """A deformation gradient near I with det F > 0 (block structure if axisymmetric)."""
    while True:
        F = np.eye(3) + size * rng.uniform(-1, 1, (3, 3))
        if axisymmetric:
            F[0, 2] = F[1, 2] = F[2, 0] = F[2, 1] = 0.0
        if np.linalg.det(F) > 0.3:
            return F
