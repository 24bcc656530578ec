"""The declared kind of every field of a parameter dataclass, checked before its ranges.

A parameter set read from a file or built in code can carry any Python value; `check_field_types`
refuses a value whose kind does not match the field's annotation (a string for a length, a list
for a count, "yes" for a flag, a number for a table) with the same one-line `ParameterError` as a
value out of range — so the range checks after it only ever see values of the right kind.

A NaN or an infinity is a number, but in no range: `checked_fields` (a dataclass' __post_init__
runs its range checks in its block) leaves it to those checks, whose refusals state the whole
allowed set ("a finite number in (0, 0.5)", "an integer >= 1"), not only "a finite number"; one
that no check in the block refused is refused after it, so none is ever accepted.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
from numbers import Integral, Real

from parameters.ranges import ParameterError

# annotation text (the dataclasses use `from __future__ import annotations`) → (test, allowed)
_KINDS = {
    "float": (lambda v: isinstance(v, Real) and not isinstance(v, bool) and math.isfinite(v), "a finite number"),
    "int": (lambda v: ((isinstance(v, Integral) and not isinstance(v, bool))
                       or (isinstance(v, float) and math.isfinite(v) and v.is_integer())) and abs(v) <= 2**53,
            "an integer of at most 2**53"),
    "str": (lambda v: isinstance(v, str), "a name (text)"),
    "bool": (lambda v: isinstance(v, bool), "true or false"),
    "dict": (lambda v: isinstance(v, dict) and all(isinstance(k, str) for k in v), "a table of named values"),
    "tuple": (lambda v: isinstance(v, (tuple, list)), "a list"),
}


def _kind(annotation) -> tuple[str, bool]:
    """(base kind, None allowed) of an annotation such as 'float', 'float | None', 'dict'."""
    text = annotation if isinstance(annotation, str) else getattr(annotation, "__name__", str(annotation))
    parts = [p.strip() for p in text.split("|")]
    optional = "None" in parts
    base = next((p for p in parts if p != "None"), "None")
    return base, optional


def _non_finite(value) -> bool:
    return isinstance(value, float) and not math.isfinite(value)


def check_field_types(obj, owner: str | None = None, *, defer_non_finite: bool = False) -> list[str]:
    """Raise ParameterError for the first field of dataclass `obj` whose value has the wrong kind;
    numbers are stored as the field's kind (2.0 for a count becomes 2, 22 for a length 22.0), also
    in a frozen dataclass (call it first in __post_init__). With `defer_non_finite`, a NaN or an
    infinity in a number's field is left as it is and its field's name returned (checked_fields)."""
    deferred = []
    for f in dataclasses.fields(obj):
        base, optional = _kind(f.type)
        if base not in _KINDS:
            continue
        value = getattr(obj, f.name)
        if value is None and optional:
            continue
        if defer_non_finite and base in ("int", "float") and _non_finite(value):
            deferred.append(f.name)
            continue
        test, allowed = _KINDS[base]
        if not test(value):
            raise ParameterError(f.name, value, _allowed(base, optional), owner)
        if base in ("int", "float"):
            try:
                coerced = int(value) if base == "int" else float(value)
            except OverflowError:
                raise ParameterError(f.name, value, "a finite number", owner) from None
            if coerced != value or type(coerced) is not type(value):
                object.__setattr__(obj, f.name, coerced)
    return deferred


def _allowed(base: str, optional: bool) -> str:
    return _KINDS[base][1] + (" or none" if optional else "")


@contextlib.contextmanager
def checked_fields(obj, owner: str | None = None):
    """check_field_types(obj, owner), then the block (the range checks of obj's __post_init__),
    with a NaN or an infinity in a number's field left to the block: its range check refuses it
    stating the whole allowed set. One the block did not refuse is refused after it."""
    deferred = check_field_types(obj, owner, defer_non_finite=True)
    yield
    for name in deferred:
        f = obj.__dataclass_fields__[name]
        raise ParameterError(name, getattr(obj, name), _allowed(*_kind(f.type)), owner)
