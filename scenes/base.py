"""The contract of a scene, and the part every scene shares.

A scene is one boundary-value problem of one solid, set up from one frozen parameter dataclass:

    params     its parameters (fields declared with parameters.declare.setting; as_dict())
    comm       the communicator it lives on
    domain     the mesh with its named markers (geometry.meshing.MeshedDomain)
    solid      the spaces, the state w, the measures and the stored energy (forms.solid.Solid)
    bcs        the Dirichlet conditions on w
    loads      {name: fem.Constant}: the load parameters the potential depends on
    potential  the total potential energy at the current loads (a UFL 0-form in w)
    probes()   the scene's recorded quantities at the current state, {name: float}
    num_dofs()

Solvers need nothing else: the residual and the tangent are ufl.derivative of the potential, the
field outputs derive from the solid (workflows.run.fields). Two refinements say how a scene is
driven:

    PathScene     one load λ conjugate to one response r(w): Π(w, λ) = Π_int(w) − λ r(w), traced
                  through limit points by solvers.continuation (the dome, the sphere, the 3D dome)
    DynamicScene  inertia and the residual at the time integrator's levels (the opened shell,
                  the dynamic dome)

`LoadedScene` implements a PathScene from its `load` and `response`; `SolidScene` holds what
every scene shares. A new scene is one file: a parameter dataclass and a subclass that builds the
mesh, the solid, the conditions and the load (see README, "Adding a scene").
"""

from __future__ import annotations

from dataclasses import replace
from functools import cached_property
from typing import Protocol, runtime_checkable

import ufl
from dolfinx import fem
from mpi4py import MPI

from forms.solid import Solid
from geometry.meshing import MeshedDomain
from solvers.continuation import ContinuationSettings, LoadedSystem, PathFollower


@runtime_checkable
class Scene(Protocol):
    params: object
    comm: MPI.Comm
    domain: MeshedDomain
    solid: Solid
    bcs: list

    @property
    def loads(self) -> dict[str, fem.Constant]: ...

    @property
    def potential(self) -> ufl.Form: ...

    def probes(self) -> dict[str, float]: ...

    def num_dofs(self) -> int: ...


@runtime_checkable
class PathScene(Scene, Protocol):
    load: fem.Constant          # λ
    response: ufl.Form          # r(w), the conjugate of λ (a cavity volume)
    load_scale: float           # the order of λ on the path (scales the arc length)

    def admissible(self) -> tuple[bool, str]: ...

    def loaded_system(self) -> LoadedSystem: ...


@runtime_checkable
class DynamicScene(Scene, Protocol):
    def inertia(self, a, dw) -> ufl.Form: ...

    def residual_at(self, w_alpha, w_end, *loads) -> ufl.Form: ...

    def stored_energy(self, w) -> ufl.Form: ...


class SolidScene:
    """What every scene shares; a subclass sets params, comm, domain, solid and bcs."""

    params: object
    comm: MPI.Comm
    domain: MeshedDomain
    solid: Solid
    bcs: list

    def num_dofs(self) -> int:
        return self.solid.num_dofs()

    @cached_property
    def residual(self) -> ufl.Form:
        """δΠ: the equilibrium residual (its loads are Constants: one form for every load)."""
        return ufl.derivative(self.potential, self.solid.w, self.solid.dw)

    def admissible(self) -> tuple[bool, str]:
        """Reject states with an inverted element (det F ≤ 0 at a quadrature point)."""
        j = self.solid.min_J()
        return (j > 0.0, f"min det F = {j:.3e} at a quadrature point")

    def reset(self) -> None:
        """Back to the unloaded reference state (for another run on the same scene)."""
        self.solid.w.x.array[:] = 0.0
        self.solid.w.x.scatter_forward()
        for constant in self.loads.values():
            constant.value = 0.0


class LoadedScene(SolidScene):
    """A PathScene: a subclass also sets `load` (a Constant, zero) and `response` (a 0-form)
    and defines `load_scale` and `probes`."""

    load: fem.Constant
    response: ufl.Form
    load_name = "load"

    @property
    def loads(self) -> dict[str, fem.Constant]:
        return {self.load_name: self.load}

    @property
    def potential(self) -> ufl.Form:
        return self.solid.stored_energy - self.load * self.response

    def loaded_system(self) -> LoadedSystem:
        return LoadedSystem(self.solid.w, self.bcs, self.solid.stored_energy, self.response, self.load,
                            admissible=self.admissible, diagnostics=lambda: {"min_J": self.solid.min_J()},
                            metric_dofs=self.solid.displacement_dofs())

    def done(self, row: dict) -> str | None:
        """Where the scene's path ends, given the latest row (the record and the probes): a
        reason, or None to go on (by default the path runs to its max_steps)."""
        return None

    def continuation(self) -> ContinuationSettings:
        """The scene's path-following settings (the solvers' defaults unless it has its own)."""
        return ContinuationSettings()

    def path_follower(self, prefix: str, **changes) -> PathFollower:
        """The scene's path (its continuation() settings with `changes` replaced, e.g. a small
        step_max for a densely sampled reference) at the scene's load scale."""
        return PathFollower(self.loaded_system(), replace(self.continuation(), **changes),
                            load_scale=self.load_scale, prefix=prefix)
