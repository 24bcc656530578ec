"""Declared fields of a parameter dataclass: each carries what a user reads about it.

    A: float = setting(22.0, "semi-axis of the mid-surface ellipse, radial", "mm")
    control: str = setting("arclength", "how the path is parametrised", choices=CONTROLS)

A field is written once, here; the command-line options (`workflows.run.cli.add_settings`), their
help and the reading of a command line back into the dataclass (`given_settings`) are made from
it, so a new parameter is one line in its dataclass and appears on every CLI that uses the class.
The ranges stay in the dataclass' `__post_init__`: many depend on other fields (the opening angle's
on A, B and t), and one check there covers code, files and command lines alike.
"""

from __future__ import annotations

import dataclasses
from dataclasses import MISSING, field


def setting(default=MISSING, text: str = "", unit: str = "1", *, choices: tuple | None = None,
            default_factory=MISSING, option: bool = True, shown_default=None):
    """A dataclass field with its meaning (`text`), `unit` ("1": dimensionless) and, for a name,
    its `choices`. `option=False` keeps it off the command line (a table such as an energy's
    further parameters has its own option); `shown_default` is the default as the help states it
    when the field's own is a placeholder (None: "the adaptive step's default tolerance")."""
    meta = {"text": text, "unit": unit, "choices": tuple(choices) if choices is not None else None,
            "option": option, "shown_default": shown_default}
    if default_factory is not MISSING:
        return field(default_factory=default_factory, metadata=meta)
    return field(default=default, metadata=meta)


def declared(cls) -> list[dataclasses.Field]:
    """The fields of `cls` declared with `setting` that belong on a command line, in order."""
    return [f for f in dataclasses.fields(cls) if "text" in f.metadata and f.metadata["option"]]
