"""Parameter files (JSON or TOML) for the command-line entry points."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

from parameters.ranges import ParameterError


def load_parameter_file(path: str | Path) -> dict:
    """Read a flat or nested mapping of parameters from a .json or .toml file.

    Raises ParameterError (parameter 'params') for a missing, unreadable or malformed file, so the
    CLI reports it like any other bad input.
    """
    p = Path(path)
    if p.suffix not in (".json", ".toml"):
        raise ParameterError("params", str(p), "a .json or .toml file")
    try:
        text = p.read_text()
    except OSError as exc:
        raise ParameterError("params", str(p), f"a readable file ({exc.strerror})") from exc
    try:
        data = json.loads(text) if p.suffix == ".json" else tomllib.loads(text)
    except (json.JSONDecodeError, tomllib.TOMLDecodeError) as exc:
        raise ParameterError("params", str(p), f"well-formed {p.suffix[1:].upper()} ({exc})") from exc
    if not isinstance(data, dict):
        raise ParameterError("params", str(p), "a mapping of parameter names to values")
    return data
