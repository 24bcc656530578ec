"""Run identity: a fingerprint of everything that can change a number of a run, and where the run
may write.

    identity = RunIdentity("snap_through", {"dome": asdict(params), "outputs": {...}, "petsc": {...}})
    identity.fingerprint        # sha256 of the canonical JSON of scene + parameters
    identity.difference(other)  # ("dome.mu", 48000.0, 30000.0): the first parameter that differs

What enters the fingerprint: every field of the scene's parameter dataclasses (geometry, material,
energy and its parameters, mesh, element, cell, degree, control and step settings, Δt, scheme …),
the output selection (which fields and frames are written: two runs that write different files may
not share a folder, or the second would delete the first one's files when its set replaces the
folder), and the PETSc options given to the run that can change a number (tolerances, line
searches; monitors and views cannot and are left out). Numbers are compared as floats, so 2, 2.0
and 2e0 are one value, and 0.4999999 is never rounded into 0.5.

What does not enter it: the code's version. A folder is chosen by what the user asked for; a new
commit of the code does not make the canonical B22 case another case (git_revision in meta.json
says which code wrote it). But a checkpoint is different: continuing a path or a time series
under other code would give a result no single revision computed, so a checkpoint also stores
`code_identity()` — the hash of every repository module the run imported and the versions of the
numerical libraries — and `--resume` refuses it when any of them changed (see `code_difference`).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import re
import sys
from numbers import Real
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
# modules whose change cannot change a number of a run (figures only read results)
_NOT_NUMERICS = ("tests/", "workflows/figures/")


def canonical(value):
    """A JSON-ready normal form: tables with sorted string keys, lists for tuples, every real
    number as a float (non-finite refused), dataclasses as tables."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        value = dataclasses.asdict(value)
    if isinstance(value, dict):
        return {str(k): canonical(v) for k, v in sorted(value.items(), key=lambda kv: str(kv[0]))}
    if isinstance(value, (list, tuple)):
        return [canonical(v) for v in value]
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, Real) or hasattr(value, "item"):
        v = float(value)
        if not math.isfinite(v):
            raise ValueError(f"a non-finite number ({v}) cannot identify a run")
        return v
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"cannot identify a run by a {type(value).__name__}")


def canonical_json(value) -> str:
    return json.dumps(canonical(value), sort_keys=True, separators=(",", ":"), allow_nan=False)


def digest(value) -> str:
    return hashlib.sha256(canonical_json(value).encode()).hexdigest()


def leaves(value, prefix: str = "") -> dict:
    """{'dome.mu': 48000.0, …}: the scalar leaves of a canonical table, by dotted name."""
    if isinstance(value, dict):
        out = {}
        for k, v in value.items():
            out.update(leaves(v, f"{prefix}{k}."))
        return out
    return {prefix[:-1]: value}


def first_difference(mine: dict, theirs: dict) -> tuple[str, object, object] | None:
    """(dotted name, my value, their value) of the first differing leaf in name order, or None."""
    a, b = leaves(canonical(mine)), leaves(canonical(theirs))
    for name in sorted(set(a) | set(b)):
        if a.get(name, "<absent>") != b.get(name, "<absent>"):
            return name, a.get(name, "<absent>"), b.get(name, "<absent>")
    return None


class RunIdentity:
    """The scene and the parameters of one run, with their fingerprint."""

    def __init__(self, scene: str, parameters: dict):
        self.scene = scene
        self.parameters = canonical(parameters)
        self.fingerprint = digest({"scene": scene, "parameters": self.parameters})

    @property
    def short(self) -> str:
        return self.fingerprint[:8]

    def as_dict(self) -> dict:
        return {"scene": self.scene, "fingerprint": self.fingerprint, "parameters": self.parameters}

    def difference(self, other: "RunIdentity | dict") -> tuple[str, object, object] | None:
        """The first parameter in which `other` (an identity or its as_dict()) differs from this."""
        scene = other.scene if isinstance(other, RunIdentity) else other.get("scene")
        params = other.parameters if isinstance(other, RunIdentity) else other.get("parameters", {})
        if scene != self.scene:
            return "scene", self.scene, scene
        diff = first_difference(self.parameters, params)
        if diff is None and digest({"scene": scene, "parameters": params}) != self.fingerprint:
            return "parameters", "(their layout)", "(another layout)"     # e.g. an empty table added
        return diff

    def __eq__(self, other) -> bool:
        return isinstance(other, RunIdentity) and other.fingerprint == self.fingerprint

    def __hash__(self) -> int:
        return hash(self.fingerprint)


# --- the code a run used ------------------------------------------------------------------------
def _numerical_versions() -> dict:
    import numpy
    from petsc4py import PETSc

    out = {"numpy": numpy.__version__, "petsc": ".".join(map(str, PETSc.Sys.getVersion()))}
    for name in ("dolfinx", "basix", "ufl", "ffcx", "petsc4py", "gmsh"):
        module = sys.modules.get(name)
        if module is not None:
            out[name] = getattr(module, "__version__", "?")
    return out


def _file_hash(path: Path) -> str:
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()[:16]
    except OSError:
        return "missing"


def code_identity() -> dict:
    """Hashes of the repository modules this process imported (figures and tests aside) and the
    versions of the numerical libraries: what a checkpoint's state was computed with."""
    files = {}
    for module in list(sys.modules.values()):
        path = getattr(module, "__file__", None)
        if not path:
            continue
        try:
            rel = Path(path).resolve().relative_to(REPO).as_posix()
        except ValueError:
            continue
        if rel.endswith(".py") and not rel.startswith(_NOT_NUMERICS):
            files[rel] = _file_hash(REPO / rel)
    return {"files": dict(sorted(files.items())), "versions": _numerical_versions()}


def code_difference(saved: dict) -> str | None:
    """What changed since `saved` (a code_identity()): the first changed module or library, or None."""
    for rel, h in sorted(saved.get("files", {}).items()):
        now = _file_hash(REPO / rel)
        if now != h:
            return f"{rel} ({'removed' if now == 'missing' else 'changed'})"
    now = _numerical_versions()
    for name, version in sorted(saved.get("versions", {}).items()):
        if name in now and now[name] != version:
            return f"{name} {version} → {now[name]}"
    return None


# --- where a run writes -----------------------------------------------------------------------
def _fragment(name: str, value) -> str:
    key = name.rsplit(".", 1)[-1]
    if isinstance(value, bool):
        text = "on" if value else "off"
    elif isinstance(value, float):
        text = f"{value:.10g}"          # 0.4999999 stays 0.4999999
    elif isinstance(value, (list, dict)):
        text = "-".join(f"{v:.4g}" if isinstance(v, float) else str(v) for v in value) if isinstance(value, list) \
            else "set"
    else:
        text = f"-{value}"
    return re.sub(r"[^A-Za-z0-9._+-]+", "-", f"{key}{text}").strip("-")


def readable_name(identity: RunIdentity, canonical_cases: dict[str, RunIdentity], limit: int = 3) -> str:
    """'<nearest canonical case>_<up to `limit` differing parameters>_<short hash>', e.g.
    'B22_mu30000_n_thickness1_3fa9c2d1'; the hash makes it unique, the rest makes it readable."""
    mine = leaves(identity.parameters)
    best, best_diff = None, None
    for case, other in canonical_cases.items():
        if other.scene != identity.scene:
            continue
        theirs = leaves(other.parameters)
        diff = [k for k in sorted(set(mine) | set(theirs)) if mine.get(k) != theirs.get(k)]
        if best_diff is None or len(diff) < len(best_diff):
            best, best_diff = case, diff
    parts = [best or identity.scene]
    parts += [_fragment(k, mine.get(k, "none")) for k in (best_diff or [])[:limit]]
    if best_diff and len(best_diff) > limit:
        parts.append(f"and{len(best_diff) - limit}more")
    name = "_".join(p for p in parts if p)[:96]
    return f"{name}_{identity.short}"
