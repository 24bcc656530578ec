"""Parameter files (JSON or TOML) for the command-line entry points.

Whatever a file holds, reading it either returns a mapping or raises ParameterError('params'):
a missing or unreadable file, one larger than MAX_BYTES, bytes that are not UTF-8, malformed
JSON/TOML (including nesting too deep to parse and integers too long to convert), or a top level
that is not a table. `check_tables` then refuses names a scene's file format does not know, so a
file written for another scene (or a flat file where tables are expected) is never silently ignored.
"""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

from parameters.ranges import ParameterError

MAX_BYTES = 1_000_000     # a parameter file is a few hundred bytes; anything near this is not one


def load_parameter_file(path: str | Path) -> dict:
    """Read a flat or nested mapping of parameters from a .json or .toml file."""
    p = Path(path)
    if p.suffix not in (".json", ".toml"):
        raise ParameterError("params", str(p), "a .json or .toml file")
    try:
        size = p.stat().st_size
        if not p.is_file():
            raise ParameterError("params", str(p), "a regular file")
        if size > MAX_BYTES:
            raise ParameterError("params", str(p), f"a file of at most {MAX_BYTES} bytes (this one has {size})")
        raw = p.read_bytes()
    except OSError as exc:
        raise ParameterError("params", str(p), f"a readable file ({exc.strerror})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ParameterError("params", str(p), f"UTF-8 text (byte {raw[exc.start]:#04x} at offset {exc.start} "
                             "is not)") from None
    try:
        data = json.loads(text) if p.suffix == ".json" else tomllib.loads(text)
    except (json.JSONDecodeError, tomllib.TOMLDecodeError, RecursionError, ValueError) as exc:
        raise ParameterError("params", str(p), f"well-formed {p.suffix[1:].upper()} ({exc})") from None
    if not isinstance(data, dict):
        raise ParameterError("params", str(p), "a mapping of parameter names to values")
    return data


def check_tables(data: dict, tables: dict[str, tuple[str, ...]], where: str = "params") -> None:
    """Refuse a parameter file whose top level is not exactly some of `tables` (name → its
    allowed keys), or whose tables are not mappings or hold unknown keys."""
    for name, value in data.items():
        if name not in tables:
            raise ParameterError(f"{where}: {name}", value if not isinstance(value, dict) else "{…}",
                                 "the tables " + ", ".join(f"[{t}]" for t in tables) + " (nothing at the top level)")
        if not isinstance(value, dict):
            raise ParameterError(f"{where}: {name}", value, f"a table [{name}] of named values")
        unknown = [k for k in value if k not in tables[name]]
        if unknown:
            raise ParameterError(f"{name}.{unknown[0]}", value[unknown[0]],
                                 f"a field of [{name}]: " + ", ".join(tables[name]))
