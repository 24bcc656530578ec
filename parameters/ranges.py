"""Allowed ranges of scalar parameters and the error raised when a value falls outside."""

from __future__ import annotations

import math
from dataclasses import dataclass
from numbers import Integral, Real


# What an error message echoes of a value or of an allowed-text: enough to recognise it, never a
# 200 MB line (a huge parameter file, a binary blob pasted into an option).
ECHO_LIMIT = 160


def echo(value, limit: int = ECHO_LIMIT) -> str:
    """repr(value) on one line, cut to `limit` characters (with the full length said)."""
    try:
        text = repr(value)
    except Exception:  # noqa: BLE001  (a value whose repr fails is still reported)
        text = f"<{type(value).__name__}>"
    text = " ".join(text.split())
    if len(text) > limit:
        text = f"{text[:limit]}… ({len(text)} characters)"
    return text


class ParameterError(ValueError):
    """A parameter value outside its allowed range (or of the wrong kind).

    The message always names the parameter, the offending value and what is allowed, on one
    line, with the value's echo capped (ECHO_LIMIT).
    """

    def __init__(self, name: str, value, allowed: str, owner: str | None = None):
        self.name, self.value, self.allowed, self.owner = name, value, allowed, owner
        where = f"{owner}: " if owner else ""
        allowed_text = " ".join(str(allowed).split())
        if len(allowed_text) > 4 * ECHO_LIMIT:
            allowed_text = allowed_text[: 4 * ECHO_LIMIT] + "…"
        shown = " ".join(str(name).split()).replace("'", "’")[:80] or "(empty name)"
        super().__init__(f"{where}parameter '{shown}' = {echo(value)} is invalid; allowed: {allowed_text}")

    def __reduce__(self):     # picklable (it is broadcast from rank 0 to the others)
        return (type(self)._rebuild, (self.name, self.value, self.allowed, self.owner, str(self)))

    @classmethod
    def _rebuild(cls, name, value, allowed, owner, message):
        err = ParameterError.__new__(cls)
        ValueError.__init__(err, message)
        err.name, err.value, err.allowed, err.owner = name, value, allowed, owner
        return err


class CoupledParameterError(ParameterError):
    """A rule over several parameters (A/B's aspect, the ring's cap above the dome's pole): `terms`
    maps each of them to (its value, what the rule allows of it, the others as they are). It names
    `name`, the raiser's choice; a command line that knows which of them the user gave names that
    one instead (`naming`), so that the refusal points at what was changed, not at a default."""

    def __init__(self, name: str, terms: dict, owner: str | None = None):
        self.terms = terms
        super().__init__(name, *terms[name], owner)

    def naming(self, name: str) -> "CoupledParameterError":
        return type(self)(name, self.terms, self.owner) if name in self.terms else self

    def naming_given(self, rank: dict[str, int]) -> "CoupledParameterError":
        """naming() the one of the terms given most explicitly (`rank`: name → how explicitly, e.g.
        2 the command line, 1 a parameter file, absent a default), when only one of them was."""
        top = max(rank.get(name, 0) for name in self.terms)
        given = [name for name in self.terms if rank.get(name, 0) == top]
        return self.naming(given[0]) if len(given) == 1 else self

    def __reduce__(self):
        return (type(self), (self.name, self.terms, self.owner))


@dataclass(frozen=True)
class Range:
    """An interval of the real line, open or closed at either end (None = unbounded)."""

    lower: float | None = None
    upper: float | None = None
    lower_closed: bool = False
    upper_closed: bool = False

    def contains(self, value: float) -> bool:
        if self.lower is not None:
            if value < self.lower or (value == self.lower and not self.lower_closed):
                return False
        if self.upper is not None:
            if value > self.upper or (value == self.upper and not self.upper_closed):
                return False
        return True

    def __str__(self) -> str:
        if self.lower is not None and self.upper is None:
            return f"a finite number {'>=' if self.lower_closed else '>'} {self.lower:g}"
        if self.upper is not None and self.lower is None:
            return f"a finite number {'<=' if self.upper_closed else '<'} {self.upper:g}"
        if self.lower is None and self.upper is None:
            return "a finite number"
        lb = "[" if self.lower_closed else "("
        ub = "]" if self.upper_closed else ")"
        return f"a finite number in {lb}{self.lower:g}, {self.upper:g}{ub}"

    # Convenience constructors read better at the call sites.
    @staticmethod
    def positive() -> "Range":
        return Range(lower=0.0)

    @staticmethod
    def non_negative() -> "Range":
        return Range(lower=0.0, lower_closed=True)

    @staticmethod
    def open(lower: float, upper: float) -> "Range":
        return Range(lower, upper)

    @staticmethod
    def closed(lower: float, upper: float) -> "Range":
        return Range(lower, upper, True, True)


def check(name: str, value, allowed: Range = Range(), owner: str | None = None) -> float:
    """Return `value` as a float if it is a finite real number inside `allowed`, else raise."""
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ParameterError(name, value, str(allowed), owner)
    try:
        v = float(value)          # an int beyond the float range overflows here
    except (OverflowError, ValueError):
        raise ParameterError(name, value, str(allowed), owner) from None
    if not math.isfinite(v) or not allowed.contains(v):
        raise ParameterError(name, value, str(allowed), owner)
    return v


def check_positive_int(name: str, value, owner: str | None = None, minimum: int = 1,
                       maximum: int | None = None) -> int:
    """Return `value` as an int if it is an integer >= minimum (mesh counts, step counts) and, with
    `maximum`, <= maximum."""
    ok = isinstance(value, Integral) and not isinstance(value, bool)
    if not ok and isinstance(value, Real) and not isinstance(value, bool) and math.isfinite(value) \
            and float(value).is_integer():
        ok = True
    if not ok or int(value) < minimum or (maximum is not None and int(value) > maximum):
        allowed = f"an integer >= {minimum}" if maximum is None else f"an integer in [{minimum}, {maximum}]"
        raise ParameterError(name, value, allowed, owner)
    return int(value)


def check_choice(name: str, value, choices, owner: str | None = None):
    """Return `value` if it is one of `choices`, else raise naming them."""
    choices = tuple(choices)
    try:
        known = value in choices
    except TypeError:            # an unhashable or incomparable value (a list, a table)
        known = False
    if not known or type(value) is not type(next((c for c in choices if c == value), value)):
        raise ParameterError(name, value, "one of " + ", ".join(map(str, choices)), owner)
    return value
