"""Command-line plumbing shared by the workflows: strict parsing, PETSc options, clear errors and
exit codes.

    exit 0   success
    exit 2   bad input: one line `error: … parameter 'NAME' = VALUE is invalid; allowed: …`, and
             nothing written (a ParameterError, a usage error of the parser, a refused checkpoint)
    exit 3   a solver failed: the diagnosis on stderr (step, load or time, SNES reason, residual
             history, min det F, where the last converged state is kept)
    exit 130 interrupted (SIGINT/SIGTERM): the run stops at the end of the step in progress, on
             every rank at the same step; the previous results stay as they were (result sets are
             swapped in whole, see workflows.run.output) and the checkpoint of that step is kept

The parser (`Parser`) refuses unknown or mistyped options (no abbreviations, no silently swallowed
leftovers, no option given twice but the repeatable ones such as --energy-param), turns every
usage error into the same one line, and takes PETSc options (one dash, `-snap_snes_monitor`,
`-snap_snes_max_it 1`) out of the command line: they must start with one of
the prefixes the workflow documents in its --help, and `apply_petsc_options` writes them into
PETSc's options database before any solver is made (petsc4py never reads sys.argv itself).
"""

from __future__ import annotations

import argparse
import contextlib
import difflib
import math
import os
import re
import signal
import sys
import tempfile
import traceback
from pathlib import Path

from mpi4py import MPI

from parameters import ParameterError
from parameters.declare import declared
from solvers.errors import SolverError

EXIT_BAD_INPUT, EXIT_SOLVER, EXIT_INTERRUPTED = 2, 3, 130


def say(comm: MPI.Comm, message: str) -> None:
    """Print a progress line once (rank 0), flushed."""
    if comm.rank == 0:
        print(message, flush=True)


class UsageError(ParameterError):
    """A command line the parser cannot take (unknown option, missing or malformed value)."""


class RunFailed(RuntimeError):
    """A run that ended without its result (a solver that could not continue): exit 3. The
    message is the diagnosis printed on stderr."""


# --- budgets ----------------------------------------------------------------------------------
# Work a run may do without being asked twice. The defaults of every scene are 1–10 % of these;
# a mistyped thickness or time step (--t 0.01 builds 233 k dofs) is refused before any meshing.
BUDGET = {"dofs": 150_000, "dofs_3d": 250_000, "time_steps": 100_000, "path_steps": 5_000}
ALLOW_LARGE = "--allow-large"


def check_budget(name: str, value, need: float, limit_key: str, allow_large: bool, what: str) -> None:
    """Refuse a run whose parameter `name` = `value` makes it need `need` `what` (unknowns, time
    steps …), above BUDGET[limit_key], unless --allow-large was given."""
    limit = BUDGET[limit_key]
    if not allow_large and need > limit:
        shown = f"{need:,.0f}" if need < 1e15 else f"{need:.3g}"
        raise ParameterError(name, value, f"a value for which the run needs at most {limit:,} {what} (this one "
                             f"needs about {shown}); pass {ALLOW_LARGE} to run it anyway")


# --- output folders ---------------------------------------------------------------------------
_SPECIAL = ("proc", "sys", "dev")


def persistent_roots() -> list[Path] | None:
    """Inside container/run's rootfs or docker, the folders that outlive the command (the
    repository and the shared folder, bind-mounted); None on a plain host (everything persists)."""
    if not os.environ.get("SOFTSHELL_CONTAINER"):
        return None
    roots = [Path(p) for p in os.environ.get("SOFTSHELL_PERSISTENT", "").split(":") if p]
    return roots or [Path(__file__).resolve().parents[2]]


def validate_out(text: str | None, name: str = "out") -> Path | None:
    """An output folder the run can create and that survives the command, else ParameterError."""
    if text is None:
        return None
    if not text or "\x00" in text:
        raise ParameterError(name, text, "a folder path")
    path = Path(os.path.abspath(os.path.expanduser(text)))
    if any(len(part.encode()) > 255 for part in path.parts) or len(str(path).encode()) > 4000:
        raise ParameterError(name, text, "a path with names of at most 255 bytes")
    if len(path.parts) > 1 and path.parts[1] in _SPECIAL:
        raise ParameterError(name, text, "a folder on an ordinary file system (not under /proc, /sys or /dev)")
    roots = persistent_roots()
    if roots is not None and not any(path == r or r in path.parents for r in roots):
        where = ", ".join(str(r) for r in roots)
        raise ParameterError(name, text, f"a folder under {where}: inside the container everything else "
                             "(/tmp, ~ = /root) vanishes when the command ends or lands in the environment's "
                             "cache")
    if path.exists() and not path.is_dir():
        raise ParameterError(name, text, "a folder (this is a file)")
    existing = path
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        raise ParameterError(name, text, f"a folder whose parents are folders ({existing} is a file)")
    try:        # can this run create its folder there? (a probe, removed at once)
        os.rmdir(tempfile.mkdtemp(prefix=".softshell-probe-", dir=existing))
    except OSError as exc:
        raise ParameterError(name, text, f"a folder this run can write ({existing}: {exc.strerror})") from None
    return path


# --- numbers on the command line ---------------------------------------------------------------
def real(text: str) -> float:
    """A real number (finite or not: the parameter's own range check names it)."""
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None


real.__name__ = "number"


def integer(text: str) -> int:
    """An integer, also written 1e3; 1.5 is not one."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if not math.isfinite(value) or not value.is_integer() or abs(value) > 1e15:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer")
    return int(value)


integer.__name__ = "integer"


def integer_list(text: str, name: str, minimum: int = 1) -> list[int]:
    """'1,2,4' → [1, 2, 4]; ParameterError unless every item is an integer >= minimum."""
    items = [t.strip() for t in str(text).split(",")]
    if not items or any(not t for t in items):
        raise ParameterError(name, text, f"integers >= {minimum} separated by commas")
    out = []
    for t in items:
        try:
            out.append(integer(t))
        except argparse.ArgumentTypeError:
            raise ParameterError(name, text, f"integers >= {minimum} separated by commas") from None
        if out[-1] < minimum:
            raise ParameterError(name, text, f"integers >= {minimum} separated by commas")
    return out


def energy_params_from(texts: list[str]) -> dict:
    """--energy-param NAME=VALUE[,VALUE…] (repeatable) → {name: number, tuple of numbers, or text}."""
    out = {}
    for text in texts:
        name, sep, value = text.partition("=")
        if not sep or not name:
            raise ParameterError("energy-param", text, "NAME=VALUE or NAME=V1,V2,…")
        if name in out:
            raise ParameterError(f"energy-param {name}", text, "each energy parameter once")
        if not value:
            raise ParameterError(f"energy-param {name}", value, "a number, numbers separated by commas, or a name")
        try:
            numbers = [float(v) for v in value.split(",")]
        except ValueError:
            out[name] = value        # a choice (e.g. volumetric=log); the energy checks it
            continue
        if any(not math.isfinite(x) for x in numbers):
            raise ParameterError(f"energy-param {name}", value, "finite numbers")
        out[name] = tuple(numbers) if "," in value else numbers[0]
    return out


def merge_energy_params(values: dict, file_values: dict, command_line: dict, energy_param: list[str] | None,
                        default_energy: str):
    """Give `values` (a scene's settings: the parameter file's, then the command line's) its
    energy_params: the file's (`file_values`), unless the command line names an energy other than
    the file's (they are that energy's: the new one could neither use nor clear them), then
    --energy-param's over them. Returns the file's energy_params still in force, for
    saying_file_energy_params."""
    from_file = file_values.get("energy_params", {})
    if "energy" in command_line and command_line["energy"] != file_values.get("energy", default_energy) \
            and "energy_params" in values:
        values["energy_params"] = from_file = {}
    if energy_param:
        given = energy_params_from(energy_param)
        if isinstance(from_file, dict):        # else the file's energy_params is refused as it is
            values["energy_params"] = {**from_file, **given}
            from_file = {k: v for k, v in from_file.items() if k not in given}
    return from_file


@contextlib.contextmanager
def saying_file_energy_params(path: str | None, from_file, scene: str):
    """A ParameterError (raised in the block) about an energy parameter that came from the parameter
    file `path` (`from_file`: the energy_params it gave that the command line did not override)
    says so, the file in front: `parameter file u4.toml: parameter 'c1' = 0.8 is invalid; …`.
    The scene's own refusals (owner `scene`) are not about them, unless named energy_params.NAME."""
    try:
        yield
    except ParameterError as err:
        name = str(err.name)
        base = name.removeprefix("energy_params.").partition("[")[0]
        ours = name.startswith("energy_params.") or err.owner != scene
        if not path or not isinstance(from_file, dict) or base not in from_file or not ours:
            raise
        owner = f"parameter file {path}" + (f", {err.owner}" if err.owner else "")
        raise ParameterError(err.name, err.value, err.allowed, owner) from None


def with_unit(text: str, unit: str, default=None) -> str:
    """An option's help with its unit ('1': dimensionless) and default."""
    d = "" if default is None else f" (default {default})"
    return f"{text} [{unit}]{d}"


# --- options made from a parameter dataclass (parameters.declare) -------------------------------
def _base_kind(f) -> str:
    text = f.type if isinstance(f.type, str) else getattr(f.type, "__name__", str(f.type))
    return next(p.strip() for p in text.split("|") if p.strip() != "None")


_OPTION_TYPES = {"float": real, "int": integer, "str": str}


def setting_help(f, default) -> str:
    """An option's help from its declaration: meaning, unit or choices, default."""
    m = f.metadata
    if isinstance(default, float):
        default = f"{default:g}"
    choices = f": one of {', '.join(map(str, m['choices']))}" if m["choices"] else ""
    if _base_kind(f) in ("float", "int"):
        return with_unit(m["text"] + choices, m["unit"], default)
    return f"{m['text']}{choices} (default {default})"


def add_settings(parser: argparse.ArgumentParser, cls, skip: tuple[str, ...] = ()) -> None:
    """One option per declared field of dataclass `cls` (parameters.declare), in its order:
    --n-thickness for n_thickness, typed by the field's annotation; a flag for a bool that is off
    by default. Every option defaults to None (not given), so that a value from a parameter file
    or a specimen is overridden only by what the command line really says."""
    defaults = cls()
    for f in declared(cls):
        if f.name in skip:
            continue
        flag = "--" + f.name.replace("_", "-")
        kind = _base_kind(f)
        shown = f.metadata["shown_default"]
        default = getattr(defaults, f.name) if shown is None else shown
        if kind == "bool":
            if default is not False:
                raise TypeError(f"{cls.__name__}.{f.name}: only a bool that is off by default is a flag")
            parser.add_argument(flag, action="store_true", default=None, help=f.metadata["text"])
        else:
            parser.add_argument(flag, type=_OPTION_TYPES[kind], default=None, help=setting_help(f, default))


def given_settings(args, cls, skip: tuple[str, ...] = ()) -> dict:
    """The fields of `cls` the command line gave (those add_settings made and the user passed)."""
    return {f.name: getattr(args, f.name) for f in declared(cls)
            if f.name not in skip and getattr(args, f.name, None) is not None}


# --- PETSc options ----------------------------------------------------------------------------
_PETSC_NAME = re.compile(r"^-[A-Za-z_][A-Za-z0-9_]+$")   # one dash and two letters or more: -o is ours
GLOBAL_PETSC = ("log_view", "options_left", "options_view", "info", "malloc_dump")
# PETSc and SLEPc options that only report (a monitor, a view, a converged reason: they cannot change
# a number of the run), as named after the solver's prefix (-snap_snes_monitor, -modes_st_ksp_view),
# and the global ones above: these are not part of a run's identity. Any other option is, also one
# that merely looks like these (-snap_snes_convergence_test skip changes the path; a misspelt
# -snap_snes_monitor_foo may be anything): a list of known names, never a pattern over words.
REPORT_ONLY = (
    "snes_monitor", "snes_monitor_short", "snes_monitor_range", "snes_monitor_ratio", "snes_monitor_residual",
    "snes_monitor_solution", "snes_monitor_solution_update", "snes_monitor_fields", "snes_linesearch_monitor",
    "snes_converged_reason", "snes_view", "snes_view_pre",
    "ksp_monitor", "ksp_monitor_short", "ksp_monitor_true_residual", "ksp_monitor_max", "ksp_monitor_solution",
    "ksp_monitor_singular_value", "ksp_converged_reason", "ksp_view", "ksp_view_pre", "ksp_view_final_residual",
    "eps_monitor", "eps_monitor_all", "eps_monitor_conv", "eps_converged_reason", "eps_view", "eps_view_pre",
    "eps_view_values", "eps_view_vectors", "eps_error_absolute", "eps_error_relative", "eps_error_backward",
)


def report_only(name: str) -> bool:
    """Does PETSc option `name` (without its dash) only report? One of GLOBAL_PETSC, or a name that
    ends in one of REPORT_ONLY after the solver's prefix."""
    return name in GLOBAL_PETSC or any(name == r or name.endswith("_" + r) for r in REPORT_ONLY)


def _is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def split_petsc(argv: list[str]) -> tuple[list[str], dict[str, str]]:
    """(our arguments, {PETSc option name without its dash: value}) of a command line."""
    ours, petsc = [], {}
    i = 0
    while i < len(argv):
        tok = argv[i]
        if _PETSC_NAME.match(tok) and not _is_number(tok):
            value = ""
            if i + 1 < len(argv) and (not argv[i + 1].startswith("-") or _is_number(argv[i + 1])):
                value = argv[i + 1]
                i += 1
            petsc[tok[1:]] = value
        else:
            ours.append(tok)
        i += 1
    return ours, petsc


def check_petsc_prefixes(petsc: dict[str, str], prefixes: tuple[str, ...]) -> None:
    for name in petsc:
        if name in GLOBAL_PETSC or any(name.startswith(p) and len(name) > len(p) for p in prefixes):
            continue
        allowed = ", ".join(f"-{p}…" for p in prefixes) or "none for this workflow"
        raise ParameterError(f"-{name}", petsc[name] or "(flag)",
                             f"a PETSc option under one of the prefixes {allowed} (see --help), or "
                             + ", ".join(f"-{g}" for g in GLOBAL_PETSC))


def environment_petsc() -> dict[str, str]:
    """The PETSc options of PETSC_OPTIONS (which PETSc reads itself at start), as split_petsc gives them."""
    return split_petsc(os.environ.get("PETSC_OPTIONS", "").split())[1]


def petsc_identity(petsc: dict[str, str]) -> dict[str, str]:
    """The PETSc options (command line and PETSC_OPTIONS) that can change a number: all but the
    report-only ones (report_only)."""
    merged = {**environment_petsc(), **petsc}
    return {k: v for k, v in sorted(merged.items()) if not report_only(k)}


def apply_petsc_options(petsc: dict[str, str], factorisations=()) -> None:
    """Write command-line PETSc options into PETSc's database (before any solver is created;
    solvers.snes.set_options never overwrites an option set here), and let PETSc try them and
    those of PETSC_OPTIONS (which PETSc read itself at start) on throw-away solvers.

    `factorisations`: (KSP prefix, defaults, package or None) of each direct factorisation the
    workflow's solvers make under its prefixes, as those solvers give them (solvers.snes.
    factorisation, PathFollower.factorisation, solvers.modes.factorisation): options under one
    are also tried on a tiny factorisation with the solver's defaults."""
    from_env = environment_petsc()
    if not petsc and not from_env:
        return
    from petsc4py import PETSc

    db = PETSc.Options()
    for name, value in petsc.items():
        db.setValue(name, value)
    given = {**from_env, **petsc}
    _dry_run(given)
    for prefix, defaults, package in factorisations:
        if any(k.startswith(prefix) for k in given):
            _try_factorisation(prefix, defaults, package, given)


def _refused(prefix: str, petsc: dict[str, str], allowed: str) -> ParameterError:
    """The refusal of the PETSc options under `prefix`: all of them named, with their values."""
    given = " ".join(f"-{k} {v}".strip() for k, v in petsc.items() if k.startswith(prefix))
    if any(k.startswith(prefix) for k in environment_petsc()):
        given += " (with PETSC_OPTIONS)"
    return ParameterError(f"-{prefix}…", given, allowed)


# The component of a PETSc option's name that says which object reads it, after the object's prefix:
# snap_snes_rtol → SNES "snap_" (which reads its KSP's and PC's too), fwd_ksp_type → KSP "fwd_",
# modes_eps_nev → SLEPc EPS "modes_" (which reads its ST's, and the ST's KSP's and PC's, modes_st_…)
_OBJECT = re.compile(r"^((?:[A-Za-z0-9]+_)+?)(snes|ksp|pc|eps|st)_")
_READS = {"snes": "snes", "ksp": "ksp", "pc": "ksp", "eps": "eps", "st": "eps"}
# "yes", a flag's value, in place of no value: PETSc refuses it for a number (PETSC_ERR_ARG_OUTOFRANGE,
# "Input string yes has no numeric value") and for one of a list of choices (PETSC_ERR_USER)
_PROBE, _NEEDS_A_VALUE = "yes", {63: "a number", 83: "one of its choices"}


def _dry_run(petsc: dict[str, str]) -> None:
    """Let PETSc read the SNES, KSP and PC options, and SLEPc the EPS and ST options, now, on
    throw-away objects, so that a value it cannot take (-snap_snes_type foo, -snap_snes_rtol abc,
    -modes_eps_nev 0) is a one-line exit 2 before any work — not an error deep inside the first
    solve; and so that an option PETSc reads as a number or a choice, given without a value
    (-snap_snes_rtol), is one too: PETSc ignores it (a number without a value is "not set"), and
    the solvers that read their tolerances back from the options database cannot. (A misspelt
    option name PETSc does not know is only reported by PETSc itself, at exit: petsc4py cannot ask
    which options were used.)"""
    from petsc4py import PETSc

    from solvers.errors import petsc_message

    objects: dict[str, set[str]] = {}
    for name in petsc:
        m = _OBJECT.match(name)
        if m:
            objects.setdefault(m.group(1), set()).add(_READS[m.group(2)])
    for prefix, kinds in objects.items():
        if "snes" in kinds:
            kinds.discard("ksp")         # a SNES reads its KSP's and PC's options, under the same prefix
        for kind in sorted(kinds):
            trial = _read_options(kind, prefix)
            try:
                trial()
            except PETSc.Error as exc:
                raise _refused(prefix, petsc, f"PETSc options PETSc can take (PETSc: {petsc_message(exc)}; "
                                              "see -help of PETSc)") from None
            _check_valueless(prefix, petsc, trial)


def _read_options(kind: str, prefix: str):
    """A function that makes a throw-away `kind` object (snes, ksp or eps) under `prefix`, lets it
    read its options, and destroys it (raising PETSc's error if it refused them)."""
    from petsc4py import PETSc

    def trial() -> None:
        if kind == "eps":
            from slepc4py import SLEPc

            obj = SLEPc.EPS().create(PETSc.COMM_SELF)
        else:
            obj = (PETSc.SNES() if kind == "snes" else PETSc.KSP()).create(PETSc.COMM_SELF)
        try:
            obj.setOptionsPrefix(prefix)
            obj.setFromOptions()
        finally:
            obj.destroy()

    return trial


def _check_valueless(prefix: str, petsc: dict[str, str], trial, only=None) -> None:
    """Refuse an option under `prefix` given without a value that PETSc reads as a number or a choice:
    `trial()` (which lets PETSc read the options under `prefix`, and took them as they are) is run
    again with a flag's value in its place, which a number or a choice refuses and a flag, a viewer
    (-snap_snes_monitor) or a type takes or refuses otherwise. `only`: the option names (after
    `prefix`) the trial reads, if not all."""
    from petsc4py import PETSc

    db = PETSc.Options()
    for name, value in petsc.items():
        rest = name[len(prefix):]
        if value or not name.startswith(prefix) or (only is not None and not rest.startswith(only)):
            continue
        db.setValue(name, _PROBE)
        try:
            trial()
        except PETSc.Error as exc:
            needs = _NEEDS_A_VALUE.get(exc.ierr)
        else:
            needs = None
        finally:
            db.setValue(name, "")
        if needs:
            source = " (in PETSC_OPTIONS)" if name in environment_petsc() else ""
            raise ParameterError(f"-{name}", "(no value)", f"{needs} after it{source} (PETSc reads -{name} as "
                                 f"{needs}, and ignores it given without one)")


def _try_factorisation(prefix: str, defaults: dict, package: str | None, petsc: dict[str, str]) -> None:
    """Factorise a tiny SPD matrix under `prefix` as the solver that owns the prefix will: the user's
    options over the solver's defaults. Without a matrix, and without those defaults (the solver
    writes them only when it is built), PETSc takes options it refuses together with them:
    -snap_k_pc_factor_mat_solver_type superlu with the path follower's Cholesky. The defaults are
    written for the try only; the user's options stay as they are. An option given without a value
    that the factorisation reads as a number (-snap_k_mat_mumps_icntl_14) is refused too."""
    from petsc4py import PETSc

    from solvers.errors import petsc_message
    from solvers.snes import set_options

    db = PETSc.Options()
    added = [k for k in defaults if not db.hasName(prefix + k)]
    set_options(prefix, defaults)
    own = " ".join(f"-{prefix}{k} {defaults[k]}" for k in added if k.startswith(("ksp_", "pc_", "mat_")))

    def factorise() -> str:
        # two rows per process, on the solvers' communicator: in parallel an mpiaij, which e.g. superlu refuses
        A = PETSc.Mat().createAIJ(((2, None), (2, None)), nnz=2, comm=PETSc.COMM_WORLD)
        first = A.getOwnershipRange()[0]
        A.setValues([first, first + 1], [first, first + 1], [2.0, -1.0, -1.0, 2.0])
        A.assemble()
        A.setOption(PETSc.Mat.Option.SYMMETRIC, True)
        ksp = PETSc.KSP().create(PETSc.COMM_WORLD)
        try:
            ksp.setOptionsPrefix(prefix)
            ksp.setOperators(A)
            ksp.setFromOptions()
            ksp.setUp()
            return ksp.getPC().getFactorSolverType()
        finally:
            ksp.destroy()
            A.destroy()

    try:
        try:
            got = factorise()
        except PETSc.Error as exc:
            raise _refused(prefix, petsc, f"values PETSc takes together with this solver's own {own or 'options'} "
                                          f"(PETSc: {petsc_message(exc)})") from None
        _check_valueless(prefix, petsc, factorise, only=("ksp_", "pc_", "mat_"))
    finally:
        for k in added:
            db.delValue(prefix + k)
    if package and got != package:
        raise _refused(prefix, petsc, f"a factorisation by {package}, whose factors this solver reads "
                                      f"(these options give {got or 'no factorisation'})")


# --- the parser -------------------------------------------------------------------------------
class Parser(argparse.ArgumentParser):
    """argparse, strict: no abbreviations, no leftovers, no option given twice (but those that
    collect every occurrence, action="append"), every error one ParameterError line;
    PETSc options under the documented prefixes are split off into `args.petsc`."""

    def __init__(self, prog: str, description: str, petsc_prefixes: tuple[str, ...] = (),
                 epilog: str | None = None, budget: bool = False):
        self.petsc_prefixes = tuple(petsc_prefixes)
        parts = []
        if self.petsc_prefixes:
            parts.append("PETSc options (one dash, after or between the others) reach PETSc under the prefixes "
                         + ", ".join(f"-{p}" for p in self.petsc_prefixes)
                         + ", e.g. -" + self.petsc_prefixes[0] + "snes_monitor, -" + self.petsc_prefixes[0]
                         + "snes_max_it 5; also " + ", ".join(f"-{g}" for g in GLOBAL_PETSC)
                         + ". Every PETSc option but those that only report (monitors, views, converged reasons, "
                         "the global ones) makes the run another case.")
        if budget:
            parts.append(f"Budget: a run needing more than {BUDGET['dofs']:,} dofs ({BUDGET['dofs_3d']:,} in 3D), "
                         f"{BUDGET['time_steps']:,} time steps or {BUDGET['path_steps']:,} path steps is refused "
                         f"before it starts unless {ALLOW_LARGE} is given.")
        parts.append("Exit codes: 0 done, 2 bad input (one line, nothing written), 3 a solver failed "
                     "(diagnosis on stderr), 130 interrupted (SIGINT/SIGTERM).")
        if epilog:
            parts.insert(0, epilog)
        super().__init__(prog=prog, description=description, epilog="\n\n".join(parts), allow_abbrev=False,
                         formatter_class=argparse.RawDescriptionHelpFormatter)
        if budget:
            self.add_argument(ALLOW_LARGE, action="store_true", help="run even above the budget (below)")

    def add_argument(self, *args, **kwargs):
        if isinstance(kwargs.get("help"), str):   # help texts are plain text here (argparse would %-format them)
            kwargs["help"] = kwargs["help"].replace("%", "%%")
        return super().add_argument(*args, **kwargs)

    def error(self, message: str):
        raise _usage_error(self, message)

    def exit(self, status=0, message=None):
        if message:
            sys.stderr.write(message)
        raise SystemExit(status)

    def parse(self, argv=None) -> argparse.Namespace:
        argv = list(sys.argv[1:] if argv is None else argv)
        ours, petsc = split_petsc(argv)
        if any(a in ("-h", "--help") for a in ours):
            self.print_help()
            raise SystemExit(0)
        check_petsc_prefixes(petsc, self.petsc_prefixes)
        self._refuse_repeated(ours)
        args = self.parse_args(ours)
        args.petsc = petsc
        return args

    # options that collect every occurrence (--set, --energy-param): the only ones given more than once
    _REPEATABLE = (argparse._AppendAction, argparse._AppendConstAction, argparse._ExtendAction, argparse._CountAction)

    def _refuse_repeated(self, ours: list[str]) -> None:
        """An option given twice (--specimen B22 --specimen B18) is refused, naming it: argparse would
        keep the last silently, and the run would not be the one the first occurrence asked for."""
        seen: dict[argparse.Action, tuple[str, str | None]] = {}
        for i, token in enumerate(ours):
            if token == "--":
                break
            flag, eq, attached = token.partition("=") if token.startswith("--") else (token, "", "")
            action = self._option_string_actions.get(flag)
            if action is None or isinstance(action, self._REPEATABLE):
                continue
            value = attached if eq else (ours[i + 1] if action.nargs != 0 and i + 1 < len(ours) else None)
            if action in seen:
                first_flag, first = seen[action]
                given = f"{first_flag} {first}, then {flag} {value}" if value is not None else f"{first_flag}, then {flag}"
                raise UsageError(action.dest, value if value is not None else "(given twice)",
                                 f"the option once (it was given twice: {given})")
            seen[action] = (flag, value)


def _option_names(parser: argparse.ArgumentParser) -> list[str]:
    return [s for a in parser._actions for s in a.option_strings]


def _usage_error(parser: Parser, message: str) -> UsageError:
    """argparse's message as a ParameterError naming the option."""
    m = re.match(r"unrecognized arguments: (.*)", message)
    if m:
        token = (m.group(1).split() or ["(empty)"])[0]
        name = token.split("=", 1)[0]
        close = difflib.get_close_matches(name, _option_names(parser), n=1)
        hint = f" (did you mean {close[0]}?)" if close else ""
        return UsageError(name.lstrip("-") or "arguments", m.group(1), f"an option listed by --help{hint}")
    m = re.match(r"argument ([^:]+): (.*)", message)
    if m:
        name = m.group(1).split("/")[-1].strip().lstrip("-").replace("-", "_")
        value = re.match(r"'(.*)' is not (an integer|a number)$", m.group(2))
        if value:
            return UsageError(name, value.group(1), value.group(2))
        choice = re.match(r"invalid choice: '(.*)' \(choose from (.*)\)$", m.group(2))
        if choice:
            return UsageError(name, choice.group(1), "one of " + choice.group(2).replace("'", ""))
        return UsageError(name, None, f"{m.group(2)} (see --help)")
    m = re.match(r"the following arguments are required: (.*)", message)
    if m:
        return UsageError(m.group(1).split(",")[0].strip().lstrip("-"), None, "a value (required; see --help)")
    return UsageError("arguments", message, "see --help")


# --- signals ----------------------------------------------------------------------------------
_interrupt = {"signal": None}


def _request_stop(signum, frame):
    """SIGINT/SIGTERM/SIGHUP: ask the run to stop at the next safe point (after the step in progress
    and its checkpoint). Raising here would land inside a PETSc callback, which PETSc turns
    into a solver error; a second signal stops at once."""
    if _interrupt["signal"] is not None:
        raise KeyboardInterrupt(f"signal {signum} (second)")
    _interrupt["signal"] = signum


def interrupt_requested(comm: MPI.Comm = MPI.COMM_WORLD) -> bool:
    """Has any rank been asked to stop? Collective: every rank calls it at the same point and
    gets the same answer, so all of them stop at the same step."""
    local = _interrupt["signal"] is not None
    return bool(comm.allreduce(local, op=MPI.LOR)) if comm.size > 1 else local


def check_interrupt(comm: MPI.Comm = MPI.COMM_WORLD) -> None:
    """Raise KeyboardInterrupt at a safe point if a stop was requested (collective: call it
    between steps on every rank)."""
    if interrupt_requested(comm):
        raise KeyboardInterrupt(f"signal {_interrupt['signal'] or 'on another rank'}")


def _one_line(text: str, limit: int = 2000) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[:limit] + "…"


def _check_sets_committed() -> None:
    """A run that returns with a result set still staged has lost it (its files sit in the
    hidden staging folder, and the readers see the previous set): a bug of the workflow, said
    loudly rather than found later in a stale figure."""
    from workflows.run import output

    staged = [str(rs.final) for rs in output._OPEN_SETS.values()]
    if staged:
        raise RuntimeError(f"result set(s) written but never committed: {', '.join(staged)} "
                           "(the workflow must call ResultSet.commit())")


def _quiet_petsc_options_left() -> None:
    """A refused run set options no solver got to read: PETSc would end the one-line refusal with
    its "Option left … could be spelling mistake" warning about options that are not misspelt."""
    PETSc = sys.modules.get("petsc4py.PETSc")
    if PETSc is not None:
        PETSc.Options().setValue("-options_left", "0")


def _forget_solver_defaults() -> None:
    """Once the run is over, the solvers' own defaults out of PETSc's database
    (solvers.snes.forget_written_options), if any solver was made: a solver made but not used to
    the end leaves some unread (a --resume of a finished path never factorises K, and PETSc's exit
    warning named -snap_k_mat_mumps_icntl_13, an option the user never set). The user's own
    options stay, and PETSc reports those it did not use, as it should (a misspelt name)."""
    snes = sys.modules.get("solvers.snes")
    if snes is not None:
        snes.forget_written_options()


def run_cli(main, argv=None) -> None:
    """Run a workflow's main(argv) and turn known failures into messages and exit codes."""
    _interrupt["signal"] = None
    signal.signal(signal.SIGTERM, _request_stop)
    signal.signal(signal.SIGINT, _request_stop)
    signal.signal(signal.SIGHUP, _request_stop)      # a closed terminal: as SIGTERM
    rank = MPI.COMM_WORLD.rank
    try:
        main(argv)
        _check_sets_committed()
    except ParameterError as exc:
        from workflows.run import output

        output.discard_empty_open_sets()     # refused after a set was opened: nothing left behind
        _quiet_petsc_options_left()
        if rank == 0:
            print(f"error: {_one_line(exc)}", file=sys.stderr, flush=True)
        sys.exit(EXIT_BAD_INPUT)
    except (SolverError, RunFailed) as exc:
        if rank == 0:
            print(f"solver failure: {exc}", file=sys.stderr, flush=True)
        sys.exit(EXIT_SOLVER)
    except SystemExit:
        raise
    except KeyboardInterrupt as exc:
        if rank == 0:
            print(f"interrupted ({exc or 'SIGINT'}); the previous results are intact (a run that writes checkpoints "
                  "keeps the one of its last completed step for --resume)", file=sys.stderr, flush=True)
        sys.exit(EXIT_INTERRUPTED)
    except BaseException:
        # An unexpected error on one rank would leave the others waiting in a collective call:
        # print it and take the whole MPI job down.
        traceback.print_exc()
        sys.stderr.flush()
        if MPI.COMM_WORLD.size > 1:
            MPI.COMM_WORLD.Abort(1)
        sys.exit(1)
    finally:
        _forget_solver_defaults()
