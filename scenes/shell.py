"""Scene U: the paper's opened spherical shell (and the closed shell of the breathing test).

Nondimensional (the paper's §7): inner radius 1, shear modulus μ_r (= μ/μ0), density 1, time unit
γ = sqrt(ρ0 R_I²/μ0). Compressible neo-Hookean of the paper (its eq. 15–16), displacement
formulation, P2 on curved quadrilaterals, unknowns in the local spherical basis (u_R, u_Θ) so that
the paper's support u·e_Θ = 0 on the polar region is a plain Dirichlet condition on u_Θ:

    support "paper":   u_Θ = 0 on 0 ≤ Θ ≤ Θ_s, radial motion free (the paper's g(Θ_s) = 0)
    support "clamped": u = 0 on 0 ≤ Θ ≤ Θ_s

On the axis u_r = 0, i.e. u_Θ = 0 at Θ = 0. The rim Θ = Θ_op carries a dead meridional traction
p̂ μ e_Θ (tension) in the forward picture.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import asdict, dataclass

import numpy as np
import ufl
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from mpi4py import MPI
from petsc4py import PETSc

from forms.energies import REGISTRY, build_energy
from forms.energy_evaluation import small_strain_safe_density
from forms.functionals import BoundaryValues, PointEvaluator, ScalarFunctional
from forms.inertia import inertial_work, kinetic_energy
from forms.kinematics import axisymmetric_weight
from forms.loads import dead_traction_work
from forms.solid import Solid
from geometry.opened_shell import ShellMarker, closed_shell, opened_shell
from parameters import ParameterError, Range, check, check_choice, check_positive_int, checked_fields
from parameters.declare import setting
from scenes.base import SolidScene

SUPPORTS = ("paper", "clamped")


@dataclass(frozen=True)
class ShellParams:
    """The opened shell: geometry, material, load, support and mesh (defaults: the paper's)."""

    R_I: float = setting(1.0, "inner radius: the unit of length", "R_I", option=False)
    thickness: float = setting(0.02, "shell thickness", "R_I")
    theta_op: float = setting(math.pi - math.pi / 36, "the rim (opening angle)", "rad")
    theta_s: float = setting(math.pi / 45, "edge of the polar support", "rad")
    nu: float = setting(0.49, "Poisson's ratio (of an energy that has one)")
    mu_r: float = setting(1.0, "shear modulus", "μ0")
    rho: float = setting(1.0, "density", "ρ0")
    p_hat: float = setting(2e-4, "rim traction / μ")
    support: str = setting("paper", "the polar support (paper: u_Θ = 0 on the polar region)", choices=SUPPORTS)
    # the mesh: chosen by `unfolding_studies convergence` (every headline within 0.5 % of its
    # converged reference at the default run's cost, see results/unfolding/convergence/front.json)
    n_thickness: int = setting(3, "elements through the wall")
    n_meridian: int = setting(96, "elements along the meridian")
    n_support: int = setting(12, "elements on the polar support (0: the uniform size)")
    grading: float = setting(1.0, "element growth toward the rim")
    bump: float = setting(0.05, "< 1: refined toward the support edge and the rim")
    # the material: any registered compressible energy at the shear modulus mu_r; the scene's nu
    # is its Poisson's ratio when it has one (the paper's neo-Hookean: its default)
    energy: str = setting("neo_hookean", "a registered compressible strain energy (below)")
    energy_params: dict = setting(default_factory=dict, text="further parameters of the energy", option=False)

    def __post_init__(self):
        with checked_fields(self, "unfolding"):   # a NaN or an infinity: refused by its range check
            self._check_ranges()

    def _check_ranges(self) -> None:
        owner = "unfolding"
        check("R_I", self.R_I, Range(1e-3, 1e3, True, True), owner)
        check("thickness", self.thickness, Range(1e-3 * self.R_I, self.R_I, True, True), owner)
        check("nu", self.nu, Range.open(0.0, 0.5), owner)
        # nondimensional (μ0, ρ0 = 1): far outside these the scaled problem leaves the float range
        check("mu_r", self.mu_r, Range(1e-3, 1e3, True, True), owner)
        check("rho", self.rho, Range(1e-3, 1e3, True, True), owner)
        check("p_hat", self.p_hat, Range(0.0, 0.1, False, True), owner)    # 0: nothing to release
        check_choice("support", self.support, SUPPORTS, owner)
        check_positive_int("n_thickness", self.n_thickness, owner)
        check_positive_int("n_meridian", self.n_meridian, owner)
        check("theta_op", self.theta_op, Range(0.0, math.pi, False, False), owner)
        check("theta_s", self.theta_s, Range(1e-3, self.theta_op, True, False), owner)
        check("grading", self.grading, Range(0.5, 2.0, True, True), owner)
        check("bump", self.bump, Range(0.01, 1.0, True, True), owner)
        if self.bump != 1.0 and self.grading != 1.0:
            raise ParameterError("bump", self.bump, "1 when grading is used (one distribution along the meridian)",
                                 owner)
        check_positive_int("n_support", self.n_support, owner, minimum=0)
        self.make_energy()

    def make_energy(self):
        """The shell's energy at shear modulus mu_r (with the scene's nu as its Poisson's ratio)."""
        owner = "unfolding"
        cls = REGISTRY.get(self.energy) if isinstance(self.energy, str) else None
        compressible = sorted(n for n, c in REGISTRY.items() if not c.incompressible)
        if cls is None or cls.incompressible:
            variant = (f"; for {self.energy}'s penalty variant, nearly_incompressible({cls.__name__}) in "
                       "forms/energies/nearly_incompressible.py (README, \"Adding a strain energy\")"
                       if cls is not None and f"{self.energy}_nearly_incompressible" not in REGISTRY else "")
            raise ParameterError("energy", self.energy, "a registered compressible energy (the shell is a "
                                 "displacement formulation): " + ", ".join(compressible) + variant, owner)
        params, scene_sets = dict(self.energy_params), {}
        if "nu" in {f.name for f in dataclasses.fields(cls)}:
            if "nu" in params:
                raise ParameterError("energy_params.nu", params["nu"], "not given: the scene's nu (--nu) is the "
                                     "energy's Poisson's ratio", owner)
            params["nu"], scene_sets["nu"] = self.nu, "--nu"
        elif self.nu != ShellParams.nu:
            raise ParameterError("nu", self.nu, f"the default ({ShellParams.nu:g}) with '{self.energy}', which has "
                                 "no Poisson's ratio (its compressibility is set by its own parameters)", owner)
        return build_energy(self.energy, params, shear_modulus=self.mu_r, modulus_option="--mu-r",
                            scene_sets=scene_sets)

    @property
    def R_O(self) -> float:
        return self.R_I + self.thickness

    def as_dict(self) -> dict:
        return asdict(self)


class ShellScene(SolidScene):
    """Mesh, solid, supports, rim load, inertia and observables of the opened (or closed) shell:
    a DynamicScene whose load is `rim_load`, the fraction of the paper's rim traction applied
    (1: the loaded shell of the forward picture, 0: released)."""

    def __init__(self, params: ShellParams, comm: MPI.Comm = MPI.COMM_WORLD, closed: bool = False):
        self.params = p = params
        self.comm = comm
        self.closed = closed
        if closed:
            self.domain = closed_shell(p.R_I, p.R_O, p.n_thickness, p.n_meridian, comm=comm)
        else:
            self.domain = opened_shell(p.R_I, p.R_O, p.theta_s, p.theta_op, p.n_thickness, p.n_meridian,
                                       n_support=p.n_support or None, grading=p.grading, bump=p.bump, comm=comm)
        energy = p.make_energy()
        self.solid = s = Solid(self.domain, energy, axisymmetric=True, degree=2, basis="spherical")
        # u_r = 0 on the axis ⇔ u_Θ = 0 there (e_r ∥ e_Θ at Θ = 0, π)
        self.bcs = [s.fix_component(ShellMarker.AXIS, 1)]
        if not closed:
            self.bcs.append(s.fix_component_in_cells(ShellMarker.SUPPORT, 1))
            if p.support == "clamped":
                self.bcs.append(s.fix_component_in_cells(ShellMarker.SUPPORT, 0))
        msh = self.domain.mesh
        self.weight = axisymmetric_weight(msh)
        self.rim_load = fem.Constant(msh, PETSc.ScalarType(0.0 if closed else 1.0))
        x = ufl.SpatialCoordinate(msh)
        rho_x = ufl.sqrt(x[0] ** 2 + x[1] ** 2)
        e_theta = ufl.as_vector([x[1] / rho_x, -x[0] / rho_x])
        self.traction = self.rim_load * p.p_hat * p.mu_r * e_theta
        self.potential = s.stored_energy
        if not closed:
            self.potential = self.potential + dead_traction_work(self.traction, s.u, s.ds(int(ShellMarker.RIM)), True)
        self.loads = {"rim_load": self.rim_load}
        self.residual = ufl.derivative(self.potential, s.w, s.dw)
        # observables
        if not closed:
            ds_rim = s.ds(int(ShellMarker.RIM))
            area = ScalarFunctional(1.0 * self.weight * ds_rim, comm)()
            self.rim_meridional = ScalarFunctional(s.u_components[1] / area * self.weight * ds_rim, comm)
            self.rim_radial_mean = ScalarFunctional(s.u_components[0] / area * self.weight * ds_rim, comm)
            ti = p.theta_op
            self.rim_points = PointEvaluator(msh, np.array([[p.R_I * math.sin(ti), p.R_I * math.cos(ti)],
                                                            [p.R_O * math.sin(ti), p.R_O * math.cos(ti)],
                                                            [0.0, p.R_I]]))
        self._reported_energy = None

    @functools.cached_property
    def mass_measure(self) -> ScalarFunctional:
        """The reference volume (compiled on first use, as `mean_radial`: the unfolding uses neither)."""
        return ScalarFunctional(self.weight * self.solid.dx, self.comm)

    @functools.cached_property
    def mean_radial(self) -> ScalarFunctional:
        """The mean radial displacement over the volume."""
        s = self.solid
        volume = ScalarFunctional(1.0 * self.weight * s.dx, self.comm)()
        return ScalarFunctional(s.u_components[0] / volume * self.weight * s.dx, self.comm)

    # --- dynamics -------------------------------------------------------------------------
    def inertia(self, a, dw):
        return inertial_work(self.params.rho, a, dw, 2, self.weight, self.solid.dx)

    def residual_at(self, w_alpha, w_end):
        """The static residual with the state replaced (displacement formulation: one level)."""
        if w_alpha is self.solid.w:    # the residual itself (a replace of this form costs ~50 ms)
            return self.residual
        return ufl.replace(self.residual, {self.solid.w: w_alpha})

    def stored_energy(self, w):
        """The strain energy reported (a 0-form in w): evaluated without the round-off of the plain
        formula at the shell's ~1e−5 strains (forms.energy_evaluation), so that it is the same number
        on any number of ranks; the residual keeps the plain W (its derivative has no such error)."""
        s = self.solid
        if self._reported_energy is None:
            density = small_strain_safe_density(s.energy, s.F, axisymmetric=True)
            self._reported_energy = density * self.weight * s.dx
        return self._reported_energy if w is s.w else ufl.replace(self._reported_energy, {s.w: w})

    def kinetic(self, v):
        return kinetic_energy(self.params.rho, v, 2, self.weight, self.solid.dx)

    # --- observables ----------------------------------------------------------------------
    def rim_radial_inner(self) -> float:
        """u_R at (R_I, Θ_op): the paper's ε j(Y_I, Θ_op)."""
        return float(self.rim_points(self.solid.displacement_components())[0, 0])

    def probes(self) -> dict[str, float]:
        """u_R at the inner and outer rim corners and the axial displacement of the north pole."""
        uc = self.rim_points(self.solid.displacement_components())
        # at the north pole e_R = e_z: u_z = u_R there
        return {"rim_u_R_inner": float(uc[0, 0]), "rim_u_R_outer": float(uc[1, 0]), "pole_u_z": float(uc[2, 0])}


class SurfaceRecorder:
    """Displacement (u_r, u_z) of the outer and inner surfaces at up to `capacity` roughly evenly
    spaced times of a run whose length and steps are not known in advance: a state is kept when
    at least `stride` has passed since the last one kept (every step at first); when the record
    is full every other state is dropped and the stride doubled (the first time: set to the
    record's mean spacing), so between capacity/2 and capacity states remain. Every rank keeps
    the steps and times (they decide when to record), rank 0 the values."""

    def __init__(self, scene: ShellScene, capacity: int):
        self.scene = scene
        self.capacity = capacity + capacity % 2     # even, so thinning keeps the latest state
        V = scene.solid.displacement().function_space
        polar = lambda x: np.arctan2(x[:, 0], x[:, 1])  # noqa: E731  (Θ: pole → rim)
        self.surfaces = {name: BoundaryValues(V, scene.domain.facet_tags, marker, order_by=polar)
                         for name, marker in (("outer", ShellMarker.OUTER), ("inner", ShellMarker.INNER))}
        self.steps: list[int] = []
        self.times: list[float] = []
        self.values: dict[str, list] = {"outer": [], "inner": []}
        self.stride = 0.0

    def record(self, step: int, t: float) -> None:
        if self.times and t < self.times[-1] + self.stride:
            return
        u = self.scene.solid.displacement()
        for name, surface in self.surfaces.items():
            values = surface(u)
            if self.scene.comm.rank == 0:
                self.values[name].append(values.astype(np.float32))
        self.steps.append(step)
        self.times.append(t)
        if len(self.steps) > self.capacity:
            self.steps, self.times = self.steps[::2], self.times[::2]
            self.values = {k: v[::2] for k, v in self.values.items()}
            self.stride = 2 * self.stride if self.stride else (self.times[-1] - self.times[0]) / (len(self.times) - 1)

    def arrays(self) -> dict:
        """The checkpoint's share: steps, times and stride on every rank, the values on rank 0."""
        out = {"frame_steps": np.array(self.steps, dtype=np.int64), "frame_t": np.array(self.times),
               "frame_stride": np.array(self.stride)}
        if self.scene.comm.rank == 0:
            out.update({f"frame_u_{k}": np.array(v, dtype=np.float32) for k, v in self.values.items()})
        return out

    def restore(self, arrays: dict) -> None:
        if "frame_steps" not in arrays:   # a checkpoint without a record: record from here on
            return
        self.steps = [int(k) for k in arrays["frame_steps"]]
        self.times = [float(t) for t in arrays["frame_t"]]
        if self.scene.comm.rank == 0:
            self.values = {k: list(arrays[f"frame_u_{k}"]) for k in self.values}
        self.stride = float(arrays["frame_stride"])

    def frames(self) -> dict:
        """The record as arrays (rank 0; empty elsewhere): the surfaces' reference coordinates,
        their displacements at the kept times, the times and the steps."""
        if self.scene.comm.rank != 0:
            return {}
        return {"reference_outer": self.surfaces["outer"].coordinates,
                "reference_inner": self.surfaces["inner"].coordinates,
                "u_outer": np.array(self.values["outer"]), "u_inner": np.array(self.values["inner"]),
                "t": np.array(self.times), "steps": np.array(self.steps, dtype=np.int64)}


class RimSignals:
    """The measured signals and their rates, cheap enough for every step: the rim's mean
    meridional displacement (a linear functional: the dot product with its assembled vector) and
    the radial displacement at the inner and outer rim corners and the north pole (mesh nodes:
    the dof values there), of the state and of the stepper's velocity (which the crossings'
    Hermite interpolation needs)."""

    def __init__(self, scene: ShellScene, velocity):
        s = scene.solid
        if s.u_components is not s.w:
            raise ValueError("RimSignals reads the unknown's components: a displacement formulation is required")
        self.scene, self.w, self.velocity = scene, s.w, velocity
        self._arrays = (s.w.x.array, velocity.x.array)   # views of the local arrays
        self.comm = scene.comm
        ds_rim = s.ds(int(ShellMarker.RIM))
        area = ScalarFunctional(1.0 * scene.weight * ds_rim, self.comm)()
        self.rim_mean = fem_petsc.assemble_vector(fem.form(s.dw[1] / area * scene.weight * ds_rim))
        self.rim_mean.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        # the probe points (R_I, Θ_op), (R_O, Θ_op), (0, R_I) are mesh nodes: their dofs
        V = s.space
        n_owned = V.dofmap.index_map.size_local
        X = V.tabulate_dof_coordinates()[:n_owned, :2]
        self.bs = V.dofmap.index_map_bs
        self.nodes = []
        for point in scene.rim_points.points[:, :2]:
            d = np.linalg.norm(X - point, axis=1)
            k = int(np.argmin(d)) if len(d) else -1
            here = k >= 0 and d[k] < 1e-10
            if self.comm.allreduce(int(here), op=MPI.SUM) < 1:
                raise ValueError(f"probe point {point} is not a mesh node")
            self.nodes.append(k if here else -1)
        self.sin_op = math.sin(scene.params.theta_op)

    def _nodal(self, arr: np.ndarray) -> np.ndarray:
        """(u_R, u_Θ) at the probe nodes of a local array; each owned by one rank (the others add zero)."""
        local = np.zeros((len(self.nodes), self.bs))
        for i, k in enumerate(self.nodes):
            if k >= 0:
                local[i] = arr[k * self.bs:(k + 1) * self.bs]
        if self.comm.size == 1:
            return local
        out = np.zeros_like(local)
        self.comm.Allreduce(local, out, op=MPI.SUM)
        return out

    def __call__(self) -> dict:
        u_pt, v_pt = self._nodal(self._arrays[0]), self._nodal(self._arrays[1])
        u_theta, v_theta = self.rim_mean.dot(self.w.x.petsc_vec), self.rim_mean.dot(self.velocity.x.petsc_vec)
        # the rim's meridional displacement without the axial translation u_z(pole) e_z
        # (e_z·e_Θ = −sin Θ at the rim; e_R = e_z at the pole) that the small polar support allows
        return {"rim_u_theta": u_theta, "rim_v_theta": v_theta,
                "rim_u_theta_elastic": u_theta + u_pt[2, 0] * self.sin_op,
                "rim_v_theta_elastic": v_theta + v_pt[2, 0] * self.sin_op,
                "rim_u_R_inner": float(u_pt[0, 0]), "rim_v_R_inner": float(v_pt[0, 0]),
                "rim_u_R_outer": float(u_pt[1, 0]), "pole_u_z": float(u_pt[2, 0])}

    def destroy(self) -> None:
        self.rim_mean.destroy()
