"""Scene S: the thesis' elliptical dome under a water cavity, as a path-following problem.

Units: lengths in mm, stresses and pressures in Pa (so forces in µN, volumes in mm³, work in nJ);
outputs are converted to kPa, ml and mJ where they are written.

Default model ("no more than the scene needs"): the dome alone, axisymmetric, incompressible
neo-Hookean with μ = 48 kPa in the mixed u–p formulation (Taylor–Hood Q2/Q1), clamped on its base
cut, loaded by the follower pressure of the cavity above its outer surface (derived from the
potential −p·ΔV). The ring-included variant replaces the clamped base by the thesis' flat ring
tied under the rigid outer cap.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from dolfinx import fem
from mpi4py import MPI
from petsc4py import PETSc

from forms.energies import build_energy
from forms.functionals import BoundaryValues, PointEvaluator, ScalarFunctional
from forms.loads import enclosed_volume
from forms.solid import PRESSURE_ELEMENTS, Solid
from geometry.dome import DomeGeometry, DomeMarker, assembly_points, dome, dome_with_ring
from geometry.meshing import CELL_KINDS
from parameters import (CoupledParameterError, ParameterError, Range, check, check_choice, checked_fields,
                        check_positive_int)
from parameters.declare import setting
from parameters.published import SPECIMENS, THESIS_MU0_PA
from scenes.base import LoadedScene
from solvers.continuation import CONTROLS, ContinuationSettings
from solvers.continuation.settings import PSI_MAX

RING_SUPPORTS = ("cap", "sandwich")
KPA, ML, MJ = 1e-3, 1e-3, 1e-6          # the outputs' units: Pa → kPa, mm³ → ml, Pa·mm³ (nJ) → mJ



@dataclass(frozen=True)
class DomeParams:
    """One dome run: geometry, material, model variant, mesh and path-following settings."""

    A: float = setting(22.0, "semi-axis of the mid-surface ellipse, radial", "mm")
    B: float = setting(22.0, "semi-axis, axial", "mm")
    t: float = setting(3.5, "wall thickness", "mm")
    theta: float = setting(65.0, "opening angle at the ellipse centre, from the axis", "°")
    energy: str = setting("neo_hookean_incompressible", "a registered strain energy (below)")
    # the thesis: E = 0.144 MPa, ν = 0.5
    mu: float = setting(THESIS_MU0_PA, "small-strain shear modulus of the energy", "Pa")
    energy_params: dict = setting(default_factory=dict, text="further parameters of the energy", option=False)
    ring: bool = setting(False, "the thesis' ring under the rigid cap, not a clamped base")
    ring_support: str = setting("cap", "with --ring, how the ring is held (cap: tied under the cap's wall; "
                                "sandwich: also held below)", choices=RING_SUPPORTS)
    # Mesh: unstructured P2 triangles, element size min(t / n_thickness, meridian / n_meridian),
    # graded down by `corner_refinement` toward the clamped base corners, whose stress singularity
    # otherwise makes P_cr converge at first order (structured quads: 0.5 % low at 4 × 48).
    n_thickness: int = setting(2, "elements through the wall")
    n_meridian: int = setting(24, "elements along the meridian")
    degree: int = setting(2, "displacement degree")
    # Mixed formulation: "discontinuous" (P2 + cubic bubble / P1 discontinuous: J = 1 enforced per
    # element) or "continuous" (Taylor–Hood P2/P1). Taylor–Hood lets det F fall to ~0.07 at the
    # clamped inner base corner of the B = 26 dome before P_cr and then fails or wanders onto
    # spurious branches (extra negative pivots); the discontinuous pressure traces all three.
    pressure_element: str = setting("discontinuous", "the mixed pressure (continuous: Taylor–Hood)",
                                    choices=PRESSURE_ELEMENTS)
    cell: str = setting("triangle", "element shape", choices=CELL_KINDS)
    grading: float = setting(1.0, "structured quadrilaterals only: element growth toward the base")
    corner_refinement: float = setting(8.0, "h / h_corner at the base corners (1: uniform; quadrilaterals: "
                                       "structured)")
    control: str = setting("arclength", "what parametrises the path", choices=CONTROLS)
    step: float = setting(ContinuationSettings.step, "first path step (scaled arc length or scaled load/volume "
                          "increment; at most step_max, which caps the default)")
    step_max: float = setting(ContinuationSettings.step_max, "largest path step")
    max_steps: int = setting(400, "path steps at most")
    psi: float = setting(ContinuationSettings.psi, f"weight of the displacement in the arc length (0 to {PSI_MAX:g})")
    # negative: still above it, e.g. -0.7 to stop just past P_cr of B = 22
    stop_depth: float = setting(0.25, "stop when the pole is this fraction of the dome height below the base plane")

    def __post_init__(self):
        with checked_fields(self, "snap_through"):   # a NaN or an infinity: refused by its range check
            self._check_ranges()

    def _check_ranges(self) -> None:
        owner = "snap_through"
        DomeGeometry(self.A, self.B, self.t, self.theta)      # validates the geometry
        if self.ring:
            assembly_points(self.A, self.B, self.t, self.theta)  # and the thesis' constraints (A.27)
        # Pa. Below ~0.1 Pa the path cannot start: the mixed formulation's constraint rows (J − 1) do not
        # scale with μ while the path's tolerance does (μ = 0.01 Pa fails at its first step)
        check("mu", self.mu, Range(1.0, 1e10, True, True), owner)
        check_positive_int("n_thickness", self.n_thickness, owner)
        check_positive_int("n_meridian", self.n_meridian, owner)
        check("stop_depth", self.stop_depth, Range(-1.0, 2.0, False, True), owner)
        check_choice("ring_support", self.ring_support, RING_SUPPORTS, owner)
        check_choice("cell", self.cell, CELL_KINDS, owner)
        check_choice("pressure_element", self.pressure_element, PRESSURE_ELEMENTS, owner)
        check("grading", self.grading, Range(0.5, 2.0, True, True), owner)
        check("corner_refinement", self.corner_refinement, Range(1.0, 100.0, True, True), owner)
        energy = self.make_energy()
        self._check_degree(energy, owner)
        self._check_combinations(energy, owner)
        check("step_max", self.step_max, Range.positive(), owner)    # before continuation() caps the step at it
        self._check_step_floor(owner)
        self.continuation()                                   # validates the path settings

    def _check_step_floor(self, owner: str) -> None:
        """step_max at least the step controller's floor step_min (continuation():
        ContinuationSettings.step_min, or the first step if that is smaller). Below it the default
        first step, capped at step_max, lowered the floor with it and the path crept: 400 steps of
        1e-9 (18 s, exit 3) for --step-max 1e-9."""
        floor = min(ContinuationSettings.step_min, self.step)
        if not math.isfinite(self.step) or self.step <= 0.0 or self.step_max >= floor:
            return                 # a bad first step is ContinuationSettings' to refuse, with its own range
        lowest = ContinuationSettings.step_min
        raise CoupledParameterError("step_max", {
            "step_max": (self.step_max, f"a finite number >= step_min = {floor:g} (the step controller's floor, "
                                        f"min({lowest:g}, step))"),
            "step": (self.step, f"step <= step_max = {self.step_max:g} (a first step below {lowest:g} lowers the "
                                "floor step_min to it)")}, owner)

    def _check_degree(self, energy, owner: str) -> None:
        mixed = energy.incompressible
        lo = 2 if mixed else 1
        if mixed and self.pressure_element == "discontinuous" and self.cell == "triangle":
            allowed, ok = "2 (the P2+bubble/P1-discontinuous element on triangles)", self.degree == 2
        else:
            allowed, ok = f"an integer in [{lo}, 4]", isinstance(self.degree, int) and lo <= self.degree <= 4
        if not ok:
            raise ParameterError("degree", self.degree, allowed, owner)

    def _check_combinations(self, energy, owner: str) -> None:
        """Options that would be silently ignored in this combination are refused instead."""
        if self.ring_support != "cap" and not self.ring:
            raise ParameterError("ring_support", self.ring_support, "'cap' (the default) unless ring = true "
                                 "(--ring): without the ring there is nothing to support", owner)
        if self.grading != 1.0 and not (self.cell == "quadrilateral" and self.corner_refinement == 1.0 and not self.ring):
            raise ParameterError("grading", self.grading, "1 unless the mesh is structured (--cell quadrilateral "
                                 "--corner-refinement 1, no ring): other meshes ignore it", owner)
        if self.pressure_element != "discontinuous" and not energy.incompressible:
            raise ParameterError("pressure_element", self.pressure_element, f"the default unless the energy is "
                                 f"incompressible (mixed u-p): '{self.energy}' has no pressure field", owner)
        if self.psi != ContinuationSettings.psi and self.control != "arclength":
            raise ParameterError("psi", self.psi, f"the default {ContinuationSettings.psi:g} unless control = "
                                 "arclength (it weights the displacement in the arc length)", owner)

    def estimated_dofs(self) -> float:
        """About how many unknowns the mesh will have (before meshing; within a factor 1.5 on the
        meshes tried, tests/test_bad_input.py), for the work budget: the section's area over the
        element area (more cells near refined corners), times the unknowns per cell."""
        g = self.geometry
        length = g.meridian_length()
        k = self.degree
        mixed = energy_is_mixed(self)
        if self.cell == "quadrilateral" and self.corner_refinement == 1.0 and not self.ring:
            cells = float(self.n_thickness * self.n_meridian)
            per_cell = 2 * k**2 + ((k - 1) ** 2 if mixed and self.pressure_element == "continuous"
                                   else (k * (k + 1) / 2 if mixed else 0))
            return cells * per_cell
        h = min(self.t / self.n_thickness, length / self.n_meridian)
        cells = CELLS_PER_AREA * length * self.t / h**2
        if not self.ring:      # the ring's mesh is uniform; the dome's is refined at its base corners
            cells *= 1.0 + 0.45 * math.log(self.corner_refinement)
        else:
            cells *= 1.1
        if not mixed:
            per_cell = k**2
        elif self.pressure_element == "continuous":
            per_cell = k**2 + (k - 1) ** 2 / 2
        else:
            per_cell = k**2 + 2 + k * (k + 1) / 2     # P2 + bubble, P1 discontinuous
        return cells * per_cell


    @property
    def geometry(self) -> DomeGeometry:
        return DomeGeometry(self.A, self.B, self.t, self.theta)

    def make_energy(self):
        if not isinstance(self.energy_params, dict):
            raise ParameterError("energy_params", self.energy_params, "a table of the energy's parameters",
                                 "snap_through")
        return build_energy(self.energy, self.energy_params, shear_modulus=self.mu, modulus_option="--mu")

    def continuation(self) -> ContinuationSettings:
        # a smaller step_max caps the default first step; a first step that was chosen is kept, and
        # refused (ContinuationSettings) above step_max: silently shortened it would not be the one asked for
        step = min(self.step, self.step_max) if self.step == DomeParams.step else self.step
        return ContinuationSettings(control=self.control, step=step, step_max=self.step_max,
                                    step_min=min(ContinuationSettings.step_min, step), max_steps=self.max_steps,
                                    psi=self.psi)

    @property
    def load_scale(self) -> float:
        """μ (t/A)²: the order of the critical pressure of a shallow cap (Pa)."""
        return self.mu * (self.t / self.A) ** 2

    def as_dict(self) -> dict:
        return asdict(self)


CELLS_PER_AREA = 2.6     # gmsh's triangles per h² of area at Mesh.MeshSizeMax = h (calibrated)


class DomeParamsScene(LoadedScene):
    """A scene of one dome's `params` (axisymmetric, Fourier-coupled or 3D): its path settings and
    its pressure scale μ (t/A)² are the parameters'; the meridian section's mesh and the pole's
    depth are the section scenes' (axisymmetric and Fourier-coupled, which set `geometry`)."""

    params: DomeParams

    def continuation(self) -> ContinuationSettings:
        return self.params.continuation()

    @property
    def load_scale(self) -> float:
        return self.params.load_scale

    def section_mesh(self):
        """The meridian section of `params` on `comm` (quadratic geometry; with params.ring, the
        ring tied under the cap too): the axisymmetric and the Fourier-coupled domes' mesh."""
        p = self.params
        builder = dome_with_ring if p.ring else dome
        return builder(p.A, p.B, p.t, p.theta, n_thickness=p.n_thickness, n_meridian=p.n_meridian, order=2,
                       cell=p.cell, grading=p.grading, corner_refinement=p.corner_refinement, comm=self.comm)

    def pole_depth(self, uz_outer: float) -> float:
        """How far the outer pole is below the base plane, as a fraction of the dome height (of
        the scene's `geometry`), at the outer pole's u_z (mm)."""
        g = self.geometry
        return (g.y_base - (g.pole_outer[1] + uz_outer)) / g.height


class DomeScene(DomeParamsScene):
    """Mesh, solid, boundary conditions, cavity load and outputs of one dome: the load is the
    cavity pressure, its conjugate the cavity volume."""

    load_name = "pressure"

    def __init__(self, params: DomeParams, comm: MPI.Comm = MPI.COMM_WORLD):
        self.params = p = params
        self.comm = comm
        self.geometry = g = p.geometry
        self.domain = self.section_mesh()
        self.energy = p.make_energy()
        self.solid = s = Solid(self.domain, self.energy, axisymmetric=True, degree=p.degree,
                               pressure=p.pressure_element)
        self.clamped = clamped_markers(p)
        self.bcs = [s.fix_component(DomeMarker.AXIS, 0)] + [bc for m in self.clamped for bc in s.clamp(m)]
        self.load = self.pressure = fem.Constant(self.domain.mesh, PETSc.ScalarType(0.0))
        # cavity volume on the wetted outer surface; the cavity lies outside the solid
        self.response = self.volume_form = enclosed_volume(s.u, s.F, s.ds(int(DomeMarker.OUTER)), True,
                                                           normal_sign=-1.0)
        self.cavity_volume = ScalarFunctional(self.volume_form, comm)
        self.V0 = self.cavity_volume()
        self.poles = PointEvaluator(self.domain.mesh, np.array([g.pole_outer, (0.0, p.B - p.t / 2)]))

    def pole_displacement(self) -> tuple[float, float]:
        """u_z at the outer and the inner pole (mm)."""
        u = self.poles(self.solid.displacement())
        return float(u[0, 1]), float(u[1, 1])

    def probes(self) -> dict[str, float]:
        """The pressure (kPa), the cavity volume change (ml), u_z at both poles (mm), the pole's
        depth below the base plane (fraction of the height) and the smallest det F."""
        uz, uz_in = self.pole_displacement()
        return {"p_kPa": float(self.pressure.value) * KPA, "dV_ml": (self.cavity_volume() - self.V0) * ML,
                "pole_uz_mm": uz, "inner_pole_uz_mm": uz_in, "pole_depth": self.pole_depth(uz),
                "min_J": self.solid.min_J()}


def energy_is_mixed(params: DomeParams) -> bool:
    from forms.energies import REGISTRY

    return REGISTRY[params.energy].incompressible


def clamped_markers(params: DomeParams) -> list[DomeMarker]:
    """Where the model holds the dome (u = 0): its base cut, or the ring's face tied under the
    rigid cap (and, held from below too, its bottom face)."""
    if not params.ring:
        return [DomeMarker.BASE]
    return [DomeMarker.RING_TIED] + ([DomeMarker.RING_BOTTOM] if params.ring_support == "sandwich" else [])


def case_name(params: DomeParams) -> str:
    """results/snap_through/<case>: the specimen name when it is one, else the parameters."""
    base = {"A": params.A, "B": params.B, "t": params.t, "theta": params.theta}
    name = next((k for k, v in SPECIMENS.items() if v == base), None)
    name = name or f"A{params.A:g}_B{params.B:g}_t{params.t:g}_th{params.theta:g}"
    if params.ring:
        name += "_ring" if params.ring_support == "cap" else f"_ring_{params.ring_support}"
    if params.energy != DomeParams.energy or params.energy_params:
        name += f"_{params.energy}"
    if params.control != "arclength":
        name += f"_{params.control}"
    return name


def check_specimen(name: str) -> dict:
    if name not in SPECIMENS:
        raise ParameterError("specimen", name, "one of " + ", ".join(SPECIMENS))
    return SPECIMENS[name]


class MeridianRecorder:
    """Current coordinates of the outer and inner surfaces at every accepted step (rank 0)."""

    def __init__(self, scene: DomeScene):
        self.scene = scene
        V = scene.solid.displacement().function_space
        # ordered along the meridian by the polar angle about the ellipse centre
        polar = lambda x: np.arctan2(x[:, 0], x[:, 1])  # noqa: E731
        self.surfaces = {name: BoundaryValues(V, scene.domain.facet_tags, marker, order_by=polar)
                         for name, marker in (("outer", DomeMarker.OUTER), ("inner", DomeMarker.INNER))}
        self.frames = {"outer": [], "inner": []}

    def record(self) -> None:
        u = self.scene.solid.displacement()
        for name, surface in self.surfaces.items():
            values = surface(u)
            if self.scene.comm.rank == 0:
                self.frames[name].append((surface.coordinates + values).astype(np.float32))

    def arrays(self) -> dict:
        if self.scene.comm.rank != 0:
            return {}
        return {"reference_outer": self.surfaces["outer"].coordinates,
                "reference_inner": self.surfaces["inner"].coordinates,
                "outer": np.array(self.frames["outer"]), "inner": np.array(self.frames["inner"])}

    def restore(self, arrays: dict) -> None:
        if self.scene.comm.rank == 0 and "meridian_outer" in arrays:
            self.frames = {"outer": list(arrays["meridian_outer"]), "inner": list(arrays["meridian_inner"])}
