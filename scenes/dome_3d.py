"""The whole dome in 3D: quadratic tetrahedra, Taylor–Hood P2/P1, clamped base, the cavity's
follower pressure on the outer surface — the dome scene without the axisymmetry, to check the
Fourier-harmonic analysis (workflows.studies.dome_3d). Its parameters are the dome's, plus the
element size h."""

from __future__ import annotations

from dolfinx import fem
from mpi4py import MPI
from petsc4py import PETSc

from forms.functionals import ScalarFunctional
from forms.loads import enclosed_volume
from forms.solid import Solid
from geometry.dome import DomeMarker, dome_3d
from scenes.dome import KPA, ML, DomeParams, DomeParamsScene


class Dome3DScene(DomeParamsScene):
    load_name = "pressure"

    def __init__(self, params: DomeParams, h: float, comm: MPI.Comm = MPI.COMM_WORLD):
        self.params, self.h, self.comm = params, h, comm
        p = params
        self.domain = dome_3d(p.A, p.B, p.t, p.theta, h=h, comm=comm)
        self.solid = s = Solid(self.domain, p.make_energy(), axisymmetric=False, degree=2, pressure="continuous")
        self.bcs = s.clamp(DomeMarker.BASE)
        self.load = fem.Constant(self.domain.mesh, PETSc.ScalarType(0.0))
        self.response = enclosed_volume(s.u, s.F, s.ds(int(DomeMarker.OUTER)), False, normal_sign=-1.0)
        self.cavity_volume = ScalarFunctional(self.response, comm)
        self.V0 = self.cavity_volume()

    def probes(self) -> dict[str, float]:
        return {"p_kPa": float(self.load.value) * KPA, "dV_ml": (self.cavity_volume() - self.V0) * ML,
                "min_J": self.solid.min_J()}
