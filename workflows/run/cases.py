"""The canonical cases: the named runs whose folders the report (Makefile, figures) reads, and
the rule that only a run with a case's own parameters may write its folder.

Each case is the command line the Makefile runs; its identity is computed by the workflow's own
parser (`identity_for(argv)`), so "canonical" means "the same fingerprint as the Makefile's run",
whatever the spelling of the options. Any other run goes to a folder of its own beside them,
`<nearest case>_<differing parameters>_<short hash>`, unless `--out` names one — and `--out` may
name a canonical folder only for that case's parameters.
"""

from __future__ import annotations

import importlib
import os
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from parameters import ParameterError
from workflows.run import output
from workflows.run.identity import RunIdentity, readable_name

# the ring runs' mesh and budget (Makefile RING_MESH, without --accept-failure: an exit policy)
RING_MESH = ["--n-thickness", "4", "--n-meridian", "48", "--max-steps", "150"]

# workflow module → (folder under results/, {case: argv})
CANONICAL: dict[str, tuple[tuple[str, ...], dict[str, list[str]]]] = {
    "snap_through": (("snap_through",), {
        "B18": ["--specimen", "B18"],
        "B22": ["--specimen", "B22"],
        "B26": ["--specimen", "B26"],
        "B26_pressure": ["--specimen", "B26", "--control", "pressure", "--no-fields"],
        "B26_volume": ["--specimen", "B26", "--control", "volume", "--no-fields"],
        **{f"{s}_ring": ["--specimen", s, "--ring", *RING_MESH, "--no-fields"] for s in ("B18", "B22", "B26")},
        **{f"{s}_ring_sandwich": ["--specimen", s, "--ring", "--ring-support", "sandwich", *RING_MESH, "--no-fields"]
           for s in ("B18", "B22", "B26")},
        # the sandwich variant of B22 refined twice in each direction: its P_cr is not mesh-converged
        "B22_ring_sandwich_fine": ["--specimen", "B22", "--ring", "--ring-support", "sandwich", "--n-thickness", "8",
                                   "--n-meridian", "96", "--max-steps", "150", "--no-fields"],
    }),
    "unfolding": (("unfolding",), {"paper": ["--frames", "100"], "clamped": ["--support", "clamped"]}),
    "sphere_inflation": (("verification",), {"sphere_inflation": []}),
    "studies.harmonic_stability": (("studies",), {"harmonic_stability": []}),
    "studies.dynamic_snap": (("studies",), {"dynamic_snap": []}),
    "studies.dome_3d": (("studies",), {"dome_3d_check": []}),
    "studies.pcr_methods": (("studies",), {"pcr_methods": []}),
    "models.paper": (("unfolding",), {"paper_model": []}),
}

_IDENTITIES: dict[str, dict[str, RunIdentity]] = {}


def canonical_identities(workflow: str) -> dict[str, RunIdentity]:
    """{case: identity} of a workflow's canonical cases (parsed once by the workflow itself); a
    workflow without any (a scene of your own) has none."""
    if workflow not in CANONICAL:
        return {}
    if workflow not in _IDENTITIES:
        module = importlib.import_module(f"workflows.{workflow}")
        with _without_petsc_environment():
            _IDENTITIES[workflow] = {case: module.identity_for(argv) for case, argv in CANONICAL[workflow][1].items()}
    return _IDENTITIES[workflow]


@contextmanager
def _without_petsc_environment():
    """A case is the Makefile's command line alone: the PETSc options of the user's environment
    (PETSC_OPTIONS), which enter the identity of the user's own run, are not the case's (else a run
    with number-changing options there would match "canonical" and write the case's folder)."""
    saved = os.environ.pop("PETSC_OPTIONS", None)
    try:
        yield
    finally:
        if saved is not None:
            os.environ["PETSC_OPTIONS"] = saved


@dataclass(frozen=True)
class Folder:
    """Where a run writes: the path, its case name, and whether it is a canonical case."""

    path: Path
    name: str
    canonical: bool


def _check_not_another_run(out: Path, identity: RunIdentity) -> None:
    """A run's commit replaces its folder whole: `--out` may name a new or empty folder, or one
    holding a result set of these same parameters (a rerun, or a --resume), never one holding
    another run's results or files that are not a result set."""
    inside = next((p for p in out.parents if (p / output.MANIFEST).is_file()), None)
    if inside is not None:
        raise ParameterError("out", str(out), f"a folder outside any result set (this one is inside {inside}, "
                             "which a rerun of its own would replace whole)")
    _check_no_unfinished_other_run(out, identity)
    if not out.is_dir() or not any(p for p in out.iterdir() if not p.name.startswith(".")):
        return
    nested = next((p.parent for p in out.rglob(output.MANIFEST) if p.parent != out), None)
    if nested is not None:
        raise ParameterError("out", str(out), f"a folder that holds no other result set (it holds {nested}, "
                             "which this run would replace with its own)")
    held = output.json_or_empty(out / output.MANIFEST).get("fingerprint")
    if held == identity.fingerprint:
        return
    if held is None:
        what = "files that are not a result set of this run"
    else:
        what = f"the results of a run with other parameters (fingerprint {str(held)[:8]})"
        diff = identity.difference(output.json_or_empty(out / "meta.json").get("identity") or {})
        if diff is not None:
            name, mine, theirs = diff
            what = f"the results of a run with {name} = {theirs!r} (this run has {name} = {mine!r})"
    raise ParameterError("out", str(out), f"a new or empty folder, or one holding a run of these same parameters: "
                         f"it holds {what}, which this run would replace (remove them or choose another --out)")


def _check_no_unfinished_other_run(out: Path, identity: RunIdentity) -> None:
    """A run starts by clearing its staging folder `.<out>.partial/`: refuse when that holds the
    checkpoint of an unfinished (interrupted or failed) run with other parameters, which only
    that run's --resume continues. One of these same parameters is this run's own: a run without
    --resume starts over, a --resume (checked against its checkpoint instead) continues it."""
    checkpoints = output.unfinished_checkpoints(out)
    if checkpoints is None:
        return                         # no checkpoint there (or a complete set, never resumed from)
    staged = checkpoints.parent
    run = output.json_or_empty(checkpoints / "identity.json").get("run")
    diff = identity.difference(run) if isinstance(run, dict) else ("identity", "this run", "unreadable")
    if diff is None:
        return
    name, mine, theirs = diff
    what = (f"with {name} = {theirs!r} (this run has {name} = {mine!r})" if isinstance(run, dict)
            else "whose parameters cannot be read (its identity.json is missing or damaged)")
    raise ParameterError("out", str(out), f"a folder without another run's unfinished checkpoint: {staged} holds the "
                         f"checkpoint of an interrupted or failed run {what}; continue that run with its own "
                         f"parameters and --resume, choose another --out, or delete {staged}")


def canonical_owner(path: Path) -> tuple[str, str] | None:
    """(workflow, case) if `path` is the canonical folder of a case, else None."""
    try:
        resolved = Path(path).resolve()
    except OSError:
        return None
    for workflow, (base, cases) in CANONICAL.items():
        for case in cases:
            if output.RESULTS.joinpath(*base, case).resolve() == resolved:
                return workflow, case
    return None


def folder_for(workflow: str, identity: RunIdentity, out: Path | None = None, resume: bool = False,
               check_contents: bool = True) -> Folder:
    """The folder a run of `workflow` with `identity` writes: `out` if given (a canonical
    folder only for its own case; with `check_contents`, as for a command line's --out, another
    folder only if it is new or empty or holds a run of these parameters — a --resume is checked
    against its checkpoint instead), else its canonical folder, else one of its own."""
    if out is not None:
        owner = canonical_owner(out)
        if owner is not None:
            wf, case = owner
            expected = canonical_identities(wf)[case]
            diff = expected.difference(identity)
            if diff is not None:
                name, theirs, mine = diff
                raise ParameterError("out", str(out), f"a folder other than the canonical folder of case {case}, "
                                     f"which only its canonical parameters write (this run differs in {name}: "
                                     f"{theirs!r} there, {mine!r} here)")
            return Folder(Path(out), case, True)
        if check_contents and not resume:
            _check_not_another_run(Path(out), identity)
        return Folder(Path(out), Path(out).name, False)
    base, _ = CANONICAL.get(workflow, ((workflow.rpartition(".")[2],), {}))
    cases = canonical_identities(workflow)
    for case, ident in cases.items():
        if ident == identity:
            return Folder(output.RESULTS.joinpath(*base, case), case, True)
    name = readable_name(identity, cases)
    return Folder(output.RESULTS.joinpath(*base, name), name, False)


def run_name(workflow: str, identity: RunIdentity) -> str:
    """A run's name, its summary's `case` and the name its messages give it, whatever folder it
    writes (an --out of any name): its canonical case's, else the name of the folder of its own it
    gets without --out, `<nearest case>_<what differs>_<short hash>`."""
    return folder_for(workflow, identity).name
