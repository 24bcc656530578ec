"""Test helpers for strain energies: rotations and deformation gradients near I (the probe that
evaluates W and P is forms.energies.probe.EnergyProbe)."""

from __future__ import annotations

import numpy as np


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
