"""The base of every strain energy: declared parameters with ranges, and the registry.

A strain energy is a frozen dataclass whose fields are its material parameters. Each field is
declared with `parameter(default, description, allowed)`; `W(k)` returns the UFL strain-energy
density per unit reference volume from a `forms.kinematics.Kinematics` k. Nothing else about the
energy is written by hand: stresses and tangents come from UFL differentiation.

The small-strain moduli (`shear_modulus`, `bulk_modulus`) are declared by each energy as a
function of its parameters; the generic tests check the UFL energy against them, so a wrong
declaration (or a wrong energy) fails a test.
"""

from __future__ import annotations

import abc
import dataclasses
from dataclasses import dataclass, field
from typing import ClassVar

import ufl

from parameters import ParameterError, Range, check, check_choice

REGISTRY: dict[str, type["StrainEnergy"]] = {}


def register(cls):
    """Class decorator: make an energy selectable by its `name` (e.g. `--energy ogden`)."""
    if cls.name in REGISTRY:
        raise ValueError(f"two strain energies registered as {cls.name!r}")
    REGISTRY[cls.name] = cls
    return cls


def parameter(default, description: str, allowed: Range = Range(), per_term: bool = False):
    """Declare a material parameter (a dataclass field carrying its description and range).

    `per_term=True` marks a tuple-valued parameter (one value per term, e.g. Ogden's μ_k), each
    entry checked against `allowed`.
    """
    meta = {"description": description, "allowed": allowed, "per_term": per_term}
    return field(default=default, metadata=meta)


def option(default: str, description: str, choices: tuple[str, ...]):
    """Declare a non-numeric choice of an energy (e.g. the form of a volumetric term)."""
    return field(default=default, metadata={"description": description, "choices": choices})


@dataclass(frozen=True)
class StrainEnergy(abc.ABC):
    """Base class. Subclasses set `name`, `description`, `incompressible` and define `W`."""

    name: ClassVar[str] = ""
    description: ClassVar[str] = ""
    # True: the energy is meant for an isochoric constraint J = 1 (mixed u–p formulation) and its
    # bulk modulus is infinite.
    incompressible: ClassVar[bool] = False

    def __post_init__(self):
        for f in dataclasses.fields(self):
            if "choices" in f.metadata:
                check_choice(f.name, getattr(self, f.name), f.metadata["choices"], self.name)
                continue
            allowed = f.metadata.get("allowed")
            if allowed is None:
                continue
            value = getattr(self, f.name)
            if f.metadata.get("per_term"):
                if isinstance(value, (int, float)) and not isinstance(value, bool):
                    value = (value,)   # one term
                if not isinstance(value, (tuple, list)) or len(value) == 0:
                    raise ParameterError(f.name, value, "a non-empty list of numbers", self.name)
                checked = tuple(
                    check(f"{f.name}[{i}]", v, allowed, self.name) for i, v in enumerate(value)
                )
                object.__setattr__(self, f.name, checked)
            else:
                object.__setattr__(self, f.name, check(f.name, value, allowed, self.name))
        self.validate()

    # --- to be provided by each energy --------------------------------------------------------
    @abc.abstractmethod
    def W(self, k):
        """UFL strain-energy density per unit reference volume."""

    @abc.abstractmethod
    def shear_modulus(self) -> float:
        """Small-strain shear modulus implied by the parameters."""

    @abc.abstractmethod
    def bulk_modulus(self) -> float:
        """Small-strain bulk modulus (math.inf for an incompressible energy)."""

    def validate(self) -> None:
        """Constraints between parameters (override when there are any); raise ParameterError."""

    @classmethod
    def from_shear_modulus(cls, shear_modulus: float, **params) -> "StrainEnergy":
        """This energy with small-strain shear modulus `mu` (other parameters as given).

        The default sets the parameter `mu`; energies parametrised otherwise override it."""
        return cls(mu=shear_modulus, **params)

    # --- generic ----------------------------------------------------------------------------
    def parameters(self) -> dict:
        """The parameter values, JSON-ready (for meta.json)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    def describe(self) -> dict:
        return {"energy": self.name, "description": self.description, **self.parameters()}

    @classmethod
    def parameter_table(cls) -> list[tuple[str, str, str]]:
        """(name, description, allowed range) of each declared parameter, for --help texts."""
        rows = []
        for f in dataclasses.fields(cls):
            if "choices" in f.metadata:
                rows.append((f.name, f.metadata["description"], "one of " + ", ".join(f.metadata["choices"])))
            elif "allowed" in f.metadata:
                rows.append((f.name, f.metadata["description"], str(f.metadata["allowed"])))
        return rows


def reference_stress(energy: StrainEnergy, axisymmetric: bool = False):
    """The hydrostatic first Piola–Kirchhoff stress of W at F = I, as a UFL constant expression.

    An incompressible energy written in terms of F (e.g. μ/2 (I1 − 3)) is not stress-free at the
    reference state once J is free to vary; the mixed formulation subtracts c0 ln J with this c0 so
    that the reference state is stress-free with a zero pressure field. It is computed by UFL
    (differentiating W at the identity), not written by hand for each energy.
    """
    from forms.kinematics import Kinematics

    Fv = ufl.variable(ufl.Identity(3))
    P = ufl.diff(energy.W(Kinematics(Fv, axisymmetric)), Fv)
    return ufl.tr(P) / 3.0


def make_energy(name: str, shear_modulus: float | None = None, **params) -> StrainEnergy:
    """Create a registered energy by name (unknown names and parameters raise ParameterError).

    With `shear_modulus`, the energy's own parametrisation is scaled to that small-strain shear
    modulus (e.g. c1 = μ/2 for Mooney–Rivlin with c2 = 0, μ_1 = μ for a one-term Ogden)."""
    cls = REGISTRY.get(name)
    if cls is None:
        raise ParameterError("energy", name, "one of " + ", ".join(sorted(REGISTRY)))
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(params) - known)
    if unknown:
        raise ParameterError(unknown[0], params[unknown[0]],
                             f"a parameter of '{name}': " + ", ".join(sorted(known)))
    if shear_modulus is None:
        return cls(**params)
    check("mu", shear_modulus, Range.positive(), name)
    return cls.from_shear_modulus(float(shear_modulus), **params)
