"""Field output for ParaView and pyvista: the displacement and what it does to the material.

Every written state carries, on the meridional section (the axisymmetric body is its revolution
about the y axis; in ParaView apply "Rotational Extrusion" about Y, in pyvista `extrude_rotate`):

    displacement        u (the scene's length unit: mm for the domes, R_I for the shell)
    J                   det F (1 for an incompressible material; < 1 where the discrete
                        constraint gives way, 0 where an element inverts)
    stretch_max         the largest principal stretch (meridional, through-thickness or hoop)
    von_mises_<unit>    the von Mises equivalent of the Cauchy stress
    pressure_<unit>     the mean compressive Cauchy stress −tr σ / 3 (for the mixed formulation
                        it carries the pressure field of the u–p pair)
    + scalar constants of the state the caller names (e.g. the cavity pressure), as uniform fields

σ = J⁻¹ (∂Π/∂F) Fᵀ from the solid's own stored-energy density Π (UFL, differentiated by UFL),
so it is the stress of whatever energy the run uses. All fields are interpolated into one
Lagrange space of the displacement's degree (VTX and VTK need one element for all fields).

Formats (`FIELD_FORMATS`; `DEFAULT_FORMAT` vtk):
    vtk   <name>.pvd + .pvtu/.vtu per state — ParaView, and pyvista inside the container
          (`pyvista.get_reader("….pvd")`, one time value per state);
    vtx   ADIOS2 BP4 folder <name>.bp — ParaView ≥ 5.12 (the ADIOS2VTXReader), not pyvista/meshio
          inside the container (their ADIOS2 readers are not packaged); one folder for all states;
    xdmf  <name>.xdmf + .h5 — ParaView; not readable by pyvista or meshio inside the container
          (Debian's VTK has no XDMF module and h5py is not installed).
The time of each state is what the caller passes: for a path the load parameter of its control
(see `path_time`), for a dynamic run the physical time.
"""

from __future__ import annotations

from pathlib import Path

import ufl
from dolfinx import fem, io
from mpi4py import MPI

from forms.formulations import stored_energy_density
from forms.kinematics import Kinematics
from parameters import check_choice

FIELD_FORMATS = ("vtx", "vtk", "xdmf")
SUFFIX = {"vtx": ".bp", "vtk": ".pvd", "xdmf": ".xdmf"}
# the default is the one format every reader here opens (ParaView and pyvista) and the one the
# report's renders read: a user's first run of a canonical case writes what its folder held
DEFAULT_FORMAT = "vtk"
FORMAT_HELP = ("vtk (.pvd: ParaView and pyvista; default), vtx (ADIOS2 .bp: ParaView >= 5.12) or xdmf (ParaView); "
               "a format other than the default writes into a folder of its own")


def format_identity(field_format: str, writes_fields: bool = True) -> dict:
    """The field format's entry in a run's identity (workflows.run.identity): none for the
    default or for a run that writes no fields, so runs in it keep their fingerprints; another
    format writes other files, so its run gets a folder of its own and never replaces a canonical
    folder's fields."""
    check_choice("field format", field_format, FIELD_FORMATS, "fields")
    return {} if field_format == DEFAULT_FORMAT or not writes_fields else {"field_format": field_format}


def output_F(solid):
    """The solid's deformation gradient, safe to evaluate at nodes: the solver's axisymmetric F
    has the hoop entry 1 + u_r/r, which quadrature never evaluates on the axis but interpolation
    does (0/0); there it takes its limit 1 + ∂u_r/∂r."""
    if not solid.axisymmetric:
        return solid.F
    r = ufl.SpatialCoordinate(solid.mesh)[0]
    g = ufl.grad(solid.u)
    hoop = ufl.conditional(ufl.gt(abs(r), 1e-9), solid.u[0] / r, g[0, 0])
    return ufl.as_matrix([[1.0 + g[0, 0], g[0, 1], 0.0], [g[1, 0], 1.0 + g[1, 1], 0.0], [0.0, 0.0, 1.0 + hoop]])


def cauchy_stress(solid, F=None):
    """σ = J⁻¹ ∂Π/∂F Fᵀ (3×3 UFL) of the solid's stored-energy density at its current state."""
    F = ufl.variable(output_F(solid) if F is None else F)
    k = Kinematics(F, solid.kinematics.axisymmetric)
    P = ufl.diff(stored_energy_density(solid.energy, k, solid.q), F)
    return P * F.T / k.J


def material_fields(solid, stress_unit: tuple[str, float]) -> dict:
    """Name → scalar UFL expression of the fields above (without the displacement)."""
    unit, scale = stress_unit
    F = output_F(solid)
    kin = Kinematics(F, solid.kinematics.axisymmetric)
    sigma = cauchy_stress(solid, F)
    mean = ufl.tr(sigma) / 3.0
    dev = sigma - mean * ufl.Identity(3)
    stretches = kin.principal_stretches
    largest = ufl.max_value(ufl.max_value(stretches[0], stretches[1]), stretches[2])
    return {"J": kin.J, "stretch_max": largest,
            f"von_mises_{unit}": scale * ufl.sqrt(1.5 * ufl.inner(dev, dev)),
            f"pressure_{unit}": -scale * mean}


class FieldOutput:
    """Writes the solid's fields at each call of `write(time, **constants)` to `path` (its
    suffix is the format's); `close()` finishes the file. Collective: call on every rank."""

    def __init__(self, solid, path: Path, fmt: str = DEFAULT_FORMAT, stress_unit: tuple[str, float] = ("Pa", 1.0),
                 constants: tuple[str, ...] = (), comm: MPI.Comm = MPI.COMM_WORLD):
        check_choice("field format", fmt, FIELD_FORMATS, "fields")
        self.solid, self.fmt, self.comm = solid, fmt, comm
        self.path = Path(path).with_suffix(SUFFIX[fmt])
        msh = solid.mesh
        # XDMF stores the mesh's own geometry: its fields must have the geometry's degree
        degree = msh.geometry.cmap.degree if fmt == "xdmf" else solid.degree
        S = fem.functionspace(msh, ("Lagrange", degree))
        V = fem.functionspace(msh, ("Lagrange", degree, (msh.geometry.dim,)))
        self.u = fem.Function(V, name="displacement")
        self.u_expr = fem.Expression(solid.u, V.element.interpolation_points())
        self.scalars = []
        for name, expr in material_fields(solid, stress_unit).items():
            self.scalars.append((fem.Function(S, name=name), fem.Expression(expr, S.element.interpolation_points())))
        self.constants = {name: fem.Function(S, name=name) for name in constants}
        functions = [self.u] + [f for f, _ in self.scalars] + list(self.constants.values())
        if comm.rank == 0:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        comm.barrier()
        self._functions = functions
        if fmt == "vtx":
            self.writer = io.VTXWriter(comm, str(self.path), functions, engine="BP4")
        elif fmt == "vtk":
            self.writer = io.VTKFile(comm, str(self.path), "w")
        else:
            self.writer = io.XDMFFile(comm, str(self.path), "w")
            self.writer.write_mesh(msh)

    def write(self, time: float, **constants: float) -> None:
        self.u.interpolate(self.u_expr)
        for f, expr in self.scalars:
            f.interpolate(expr)
        for name, value in constants.items():
            self.constants[name].x.array[:] = value
        if self.fmt == "vtx":
            self.writer.write(float(time))
        elif self.fmt == "vtk":
            self.writer.write_function(self._functions, float(time))
        else:
            for f in self._functions:
                self.writer.write_function(f, float(time))

    def close(self) -> None:
        """Finish the file and let the writer go now: dolfinx's VTKFile, destroyed, creates its
        folder again (closed or not), and after the run's staging folder has been swapped in
        (workflows.run.output.ResultSet) that left an empty `.<case>.partial/fields` behind. A
        second call does nothing."""
        if self.writer is None:
            return
        self.writer.close()
        self.writer = None


# the time axis of a path's fields: the load parameter of the control, which increases along the
# path; arc length has none (p and ΔV both turn back at snap-through and snap-back, and ParaView
# sorts states by time), so its states are placed at the path parameter s
PATH_TIME = {"pressure": ("p_kPa", "cavity pressure p (kPa)"), "volume": ("dV_ml", "cavity volume change ΔV (ml)"),
             "arclength": ("s", "arc length s of the path (p and ΔV are fields of each state)")}


def path_time(control: str, row: dict) -> float:
    """The time value of a path state (a row of path.csv) under `control`."""
    return float(row[PATH_TIME[control][0]])
