"""Evaluate a strain energy and its UFL stress at given deformation gradients.

The deformation gradient is a dolfinx Constant on a one-cell mesh, so each energy's W and
P = ∂W/∂F are compiled once (FFCx's cache keeps them across runs) and then evaluated for any F by
updating the constant. Used by the law checks (forms.energies.checks) and the tests.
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
        self._point = np.array([[0.25, 0.25, 0.25]])
        self._W = fem.Expression(W, self._point)
        self._P_ufl, self._P = ufl.diff(W, F), None      # compiled on first use: a W-only probe skips it
        self._cells = np.array([0], dtype=np.int32)
        self._msh = msh

    def _eval(self, expr, F):
        self.Fc.value[:] = np.asarray(F, dtype=float)
        return expr.eval(self._msh, self._cells)

    def W(self, F) -> float:
        return float(self._eval(self._W, F).ravel()[0])

    def P(self, F) -> np.ndarray:
        if self._P is None:
            self._P = fem.Expression(self._P_ufl, self._point)
        return self._eval(self._P, F).reshape(3, 3)
