"""The base of every strain energy: declared parameters with ranges, and the registry.

A strain energy is a frozen dataclass whose fields are its material parameters. Each field is
declared with `parameter(default, description, allowed)`; `W(k)` returns the UFL strain-energy
density per unit reference volume from a `forms.kinematics.Kinematics` k. Nothing else about the
energy is written by hand: stresses and tangents come from UFL differentiation.

The small-strain moduli (`shear_modulus`, `bulk_modulus`) are declared by each energy as a
function of its parameters; the generic tests check the UFL energy against them, so a wrong
declaration (or a wrong energy) fails a test.

Each parameter declares its unit: `unit="stress"` for moduli (they carry the scene's stress unit,
Pa for the domes, μ0 for the shell), "1" (the default) for dimensionless ones. That is all a
scene needs to build any energy at its own shear modulus (`from_shear_modulus`): W is a sum of
moduli times functions of the deformation, so scaling every stress-like parameter by one factor
scales the stiffness and nothing else.
"""

from __future__ import annotations

import abc
import dataclasses
import math
from dataclasses import dataclass, field
from numbers import Real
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


UNITS = ("stress", "1")


def parameter(default, description: str, allowed: Range = Range(), per_term: bool = False, unit: str = "1"):
    """Declare a material parameter (a dataclass field carrying its description, range and unit).

    `per_term=True` marks a tuple-valued parameter (one value per term, e.g. Ogden's μ_k), each
    entry checked against `allowed`. `unit`: "stress" for a modulus, "1" for a dimensionless number.
    """
    if unit not in UNITS:
        raise ValueError(f"parameter unit {unit!r}: one of {UNITS}")
    meta = {"description": description, "allowed": allowed, "per_term": per_term, "unit": unit}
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
                if isinstance(value, Real) and not isinstance(value, bool):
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
    def stress_parameters(cls) -> list[str]:
        """The names of the parameters declared with unit "stress" (the moduli)."""
        return [f.name for f in dataclasses.fields(cls) if f.metadata.get("unit") == "stress"]

    @classmethod
    def single_modulus(cls) -> str | None:
        """The name of the law's modulus when it has exactly one, scalar (e.g. μ of neo-Hookean):
        a scene's shear modulus sets it, so it is not a parameter a user gives; else None."""
        stress = cls.stress_parameters()
        if len(stress) == 1 and not _field(cls, stress[0]).metadata.get("per_term"):
            return stress[0]
        return None

    @classmethod
    def from_shear_modulus(cls, shear_modulus: float, **params) -> "StrainEnergy":
        """This energy with small-strain shear modulus `shear_modulus`, the way every scene builds it.

        The other parameters are as given; the moduli (unit "stress") are weights — given all
        together or not at all (then their defaults) — and are scaled by one factor so that
        `shear_modulus()` equals `shear_modulus`. A law with a single scalar modulus (e.g. μ of
        neo-Hookean) takes it from the scene only: giving it too is a conflict.
        """
        stress = cls.stress_parameters()
        if not stress:
            raise ParameterError("energy", cls.name, "an energy that declares its moduli (parameter(…, unit=\"stress\")): "
                                 "without one the scene cannot give it its shear modulus")
        given = [n for n in stress if n in params]
        if given and cls.single_modulus():
            raise ParameterError(given[0], params[given[0]], f"not given: the scene's shear modulus sets it "
                                 f"({given[0]} = {shear_modulus:g} from the scene's mu)", cls.name)
        if given and len(given) < len(stress):
            missing = [n for n in stress if n not in given]
            raise ParameterError(given[0], params[given[0]], "given together with " + ", ".join(missing)
                                 + ", or none of them: the moduli " + ", ".join(stress) + " are weights, scaled "
                                 "together to the scene's shear modulus", cls.name)
        shape = cls(**_expand_terms(cls, params))
        mu0 = shape.shear_modulus()
        if not (math.isfinite(mu0) and mu0 > 0):
            raise ParameterError(stress[0] if stress else "shear_modulus", getattr(shape, stress[0]) if stress else mu0,
                                 "moduli whose small-strain shear modulus is positive", cls.name)
        return shape.with_moduli_scaled(shear_modulus, mu0)

    def with_moduli_scaled(self, times: float, over: float = 1.0) -> "StrainEnergy":
        """This law with each modulus (the unit "stress" parameters, per term too) m → times · m / over
        (in that order: the scenes' laws keep their moduli to the bit)."""
        scaled = {}
        for name in self.stress_parameters():
            value = getattr(self, name)
            scaled[name] = tuple(times * v / over for v in value) if isinstance(value, tuple) else times * value / over
        return dataclasses.replace(self, **scaled)

    # --- generic ----------------------------------------------------------------------------
    def parameters(self) -> dict:
        """The parameter values, JSON-ready (for meta.json)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    def describe(self) -> dict:
        return {"energy": self.name, "description": self.description, **self.parameters()}

    @classmethod
    def parameter_table(cls) -> list[tuple[str, str, str, str]]:
        """(name, description, allowed range, unit) of each declared parameter, for --help texts;
        the unit is "stress", "1" or "choice"."""
        rows = []
        for f in dataclasses.fields(cls):
            if "choices" in f.metadata:
                rows.append((f.name, f.metadata["description"], "one of " + ", ".join(f.metadata["choices"]), "choice"))
            elif "allowed" in f.metadata:
                allowed = str(f.metadata["allowed"]) + (" each (one per term)" if f.metadata.get("per_term") else "")
                rows.append((f.name, f.metadata["description"], allowed, f.metadata.get("unit", "1")))
        return rows


def _field(cls, name: str):
    return next(f for f in dataclasses.fields(cls) if f.name == name)


def _expand_terms(cls, params: dict) -> dict:
    """Per-term parameters given as one number become one term; a per-term parameter left at a
    one-term default is repeated to the number of terms of the ones given (Ogden: α = (1.3, 5)
    alone gets the weights μ_k = (1, 1))."""
    out = dict(params)
    terms = None
    for f in dataclasses.fields(cls):
        if f.metadata.get("per_term") and f.name in out:
            value = out[f.name]
            if isinstance(value, Real) and not isinstance(value, bool):
                out[f.name] = value = (value,)
            if isinstance(value, (tuple, list)):
                terms = max(terms or 0, len(value))
    if terms:
        for f in dataclasses.fields(cls):
            if f.metadata.get("per_term") and f.name not in out:
                default = f.default
                if isinstance(default, tuple) and len(default) == 1:
                    out[f.name] = default * terms
    return out


def energy_help(stress_unit: str, incompressible: bool | None = None) -> str:
    """The registered energies, their parameters, ranges and units, for a workflow's --help;
    `incompressible` True/False lists only the (mixed) incompressible or the compressible ones,
    for a scene whose formulation takes only that kind."""
    only = {None: "", True: "incompressible ones only; ", False: "compressible ones only; "}[incompressible]
    lines = [f"strain energies ({only}--energy NAME; --energy-param NAME=VALUE or NAME=V1,V2 for one value per "
             f"term). Units: stress = {stress_unit}; the moduli are weights scaled together so that the small-strain "
             f"shear modulus is the scene's (a law with one modulus takes it from the scene only):"]
    for name in sorted(REGISTRY):
        cls = REGISTRY[name]
        if incompressible is not None and cls.incompressible != incompressible:
            continue
        kind = "incompressible (mixed u-p)" if cls.incompressible else "compressible (displacement)"
        lines.append(f"  {name}: {cls.description}; {kind}")
        for pname, text, allowed, unit in cls.parameter_table():
            shown = {"stress": stress_unit, "1": "1", "choice": "-"}[unit]
            lines.append(f"      {pname:<15} [{shown}] {text}; {allowed}")
    return "\n".join(lines)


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


def _not_a_parameter(cls, taken: dict[str, str]) -> str:
    """The allowed-text for a parameter `cls` does not have: its parameters a user may give in the
    scene, i.e. all but those the scene sets (`taken`: name → what sets it), and what those are."""
    givable = sorted(f.name for f in dataclasses.fields(cls) if f.name not in taken)
    said = " and ".join(f"its modulus {n} from {by}" if n == cls.single_modulus() else f"{n} from {by}"
                        for n, by in taken.items())
    if not givable:
        return f"none: '{cls.name}' takes {said}"
    return f"a parameter of '{cls.name}': " + ", ".join(givable) + (f"; it takes {said}" if said else "")


def make_energy(name: str, shear_modulus: float | None = None, **params) -> StrainEnergy:
    """Create a registered energy by name (unknown names and parameters raise ParameterError).

    With `shear_modulus`, the energy's own parametrisation is scaled to that small-strain shear
    modulus (e.g. c1 = μ/2 for Mooney–Rivlin with c2 = 0, μ_1 = μ for a one-term Ogden)."""
    return build_energy(name, params, shear_modulus)


def build_energy(name: str, params: dict, shear_modulus: float | None = None, modulus_option: str | None = None,
                 scene_sets: dict[str, str] | None = None) -> StrainEnergy:
    """make_energy(name, shear_modulus, **params) with the parameters as a table (a user's table:
    whatever its keys, none is taken for an argument), the way a scene builds its law.

    `modulus_option` names the scene's option for its shear modulus (e.g. "--mu"), `scene_sets`
    the further parameters the scene sets itself (name → the option that sets it, e.g.
    {"nu": "--nu"}; their values are in `params`): a parameter the law does not have is refused
    with only the ones a user may give in that scene (not a single modulus, which the shear
    modulus sets, nor those the scene sets)."""
    cls = REGISTRY.get(name) if isinstance(name, str) else None
    if cls is None:
        raise ParameterError("energy", name, "one of " + ", ".join(sorted(REGISTRY)))
    if not isinstance(params, dict) or not all(isinstance(k, str) for k in params):
        raise ParameterError("energy_params", params, f"a table of parameters of '{name}'")
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(params) - known)
    if unknown:
        taken = {}
        if shear_modulus is not None and cls.single_modulus():
            by = "the scene's shear modulus" + (f" ({modulus_option})" if modulus_option else "")
            taken[cls.single_modulus()] = by
        taken.update({n: by for n, by in (scene_sets or {}).items() if n in known})
        raise ParameterError(unknown[0], params[unknown[0]], _not_a_parameter(cls, taken))
    if shear_modulus is None:
        return cls(**_expand_terms(cls, params))
    check("mu", shear_modulus, Range.positive(), name)
    single = cls.single_modulus()
    if single in params and modulus_option:     # from_shear_modulus refuses it too, without the scene's option
        raise ParameterError(single, params[single], f"not given: the scene's shear modulus sets it "
                             f"({single} = {shear_modulus:g} from {modulus_option})", cls.name)
    return cls.from_shear_modulus(float(shear_modulus), **params)
