"""A new strain energy, written inline in UFL, on the thesis' B = 22 mm dome.

    container/run python3 examples/new_energy_b22.py        (or: make examples)

Demiray's exponential law (incompressible), W = μ/(2b) (exp(b (I1 − 3)) − 1): the neo-Hookean
energy for b → 0, stiffening at large stretch. Registering it by name is all it takes to trace the
dome's whole path with it: the residual and the tangent are UFL derivatives of this W, the mixed
u–p formulation follows from `incompressible = True`, and the reference state is made stress-free
automatically. The run writes its path, summary and fields under runs/examples/ (git-ignored) and
a figure of its path beside the neo-Hookean one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import ufl
from mpi4py import MPI

from forms.energies.base import StrainEnergy, parameter, register
from parameters import Range
from scenes.dome import SPECIMENS, DomeParams
from workflows.snap_through import run


@register
@dataclass(frozen=True)
class Demiray(StrainEnergy):
    name = "demiray"
    description = "incompressible Demiray, W = mu/(2b) (exp(b (I1 - 3)) - 1)"
    incompressible = True

    mu: float = parameter(1.0, "shear modulus at small strain", Range.positive(), unit="stress")
    b: float = parameter(0.5, "stiffening exponent", Range.positive())

    def W(self, k):                      # k: forms.kinematics.Kinematics (F, J, C, I1, I2, stretches)
        return self.mu / (2.0 * self.b) * (ufl.exp(self.b * (k.I1 - 3.0)) - 1.0)

    def shear_modulus(self) -> float:    # dW/dI1 at I1 = 3 is μ/2: the small-strain shear modulus is μ
        return self.mu

    def bulk_modulus(self) -> float:
        return math.inf


def main() -> None:
    out = Path("runs/examples")
    comm = MPI.COMM_WORLD
    results = {}
    for energy, params in (("neo_hookean_incompressible", {}), ("demiray", {"b": 0.5})):
        p = DomeParams(**SPECIMENS["B22"], energy=energy, energy_params=params, mu=48e3)
        s = run(p, comm, out / f"B22_{energy}", quiet=True, field_format="vtk")
        results[energy] = s
        if comm.rank == 0:
            print(f"{energy:28s} P_cr = {s['p_cr_kPa']:.4f} kPa at ΔV = {s['dV_cr_ml']:.3f} ml, "
                  f"{s['steps']} steps, {s['status']}, {s['wall_s']:.1f} s")
    stiffer = results["demiray"]["p_cr_kPa"] / results["neo_hookean_incompressible"]["p_cr_kPa"]
    if comm.rank == 0:
        print(f"Demiray (b = 0.5) / neo-Hookean P_cr: {stiffer:.4f}")
    # both paths on one figure (the same command a user would type)
    from workflows.plot import main as plot

    if comm.rank == 0:
        plot([str(out / f"B22_{e}") for e in results] + ["-o", str(out / "B22_energies.png")])


if __name__ == "__main__":
    main()
