"""Shared figure plumbing: a quiet matplotlib style sized for reading, atomic saving with
provenance, and the command line every figure script shares.

    python -m workflows.figures.<name> [--help] [-o PATH] [CASE]

`-o PATH` writes the figure to PATH instead of results/ (its suffix picks the format: .png,
.pdf, .svg); for a script that writes several files PATH is a directory. `--help` prints the
script's description and exits without drawing; an unknown option exits 2, and so does, with one
line, an -o that would not outlive the command (inside container/run: anywhere outside the
repository, /tmp included) or missing input data (the line names the file and the make target
that writes it).
"""

from __future__ import annotations

import argparse
import json
import posixpath
import re
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from parameters import ParameterError  # noqa: E402
from workflows.run.cli import validate_out  # noqa: E402
from workflows.run.output import RESULTS, atomic_write, read_json  # noqa: E402
from workflows.run.provenance import REPO, git_revision, relative  # noqa: E402

# Figures are at most ~14 in wide (a row of three or four panels) and are read at about page width,
# i.e. shrunk to half: 10 pt text, 8.5–9 pt legends and ticks, nothing below 8 pt (annotations).
plt.rcParams.update({
    "figure.dpi": 110, "savefig.dpi": 150, "font.size": 10, "axes.titlesize": 10, "axes.labelsize": 10,
    "legend.fontsize": 8.5, "xtick.labelsize": 9, "ytick.labelsize": 9,
    "axes.grid": True, "grid.alpha": 0.3, "axes.spines.top": False, "axes.spines.right": False,
    "legend.frameon": True, "legend.framealpha": 0.85, "legend.edgecolor": "none",
    "figure.constrained_layout.use": True,
})
SMALL = 8   # the smallest font a figure uses (annotations beside points)
IMAGE_SUFFIXES = (".png", ".pdf", ".svg", ".gif")   # a path with one of these is a file, else a directory

_output: dict = {"path": None, "several": False}


def load_meta(directory: Path) -> dict:
    return read_json(Path(directory) / "meta.json")


def output_path(default: Path) -> Path:
    """Where a file the script would write to `default` (under results/) goes: there, or where
    `-o` points (the file itself for a one-figure script, else inside the directory)."""
    target = _output["path"]
    if target is None:
        return Path(default)
    if target.suffix.lower() in IMAGE_SUFFIXES and not _output["several"]:
        return target
    return target / Path(default).name


def data_revisions(sources: list[Path]) -> list[str]:
    """The git revisions the figure's data were computed at (from the meta.json nearest to each
    source file, inside results/)."""
    revs = []
    for s in sources:
        d = Path(s).parent
        while d != d.parent and RESULTS in (d, *d.parents):
            meta = d / "meta.json"
            if meta.exists():
                try:
                    revs.append(json.loads(meta.read_text()).get("git_revision", "unknown"))
                except (OSError, ValueError):
                    pass
                break
            d = d.parent
    return sorted(set(revs))


def provenance_text(sources: list[Path]) -> dict:
    """What a figure file records about itself: the code's revision, its data files (relative
    paths) and the revisions those were computed at."""
    return {"Software": "softshell " + git_revision(), "Source": ", ".join(relative(s) for s in sources),
            "Comment": "data computed at " + ", ".join(data_revisions(sources) or ["(no meta.json)"])}


def save(fig, path: Path, sources: list[Path]) -> Path:
    """Save `fig` atomically (format from the suffix); its metadata names its data files, the
    code's git revision and the data's. Returns where it went."""
    path = output_path(path)
    fmt = path.suffix.lstrip(".").lower() or "png"
    meta = provenance_text(sources)
    if fmt == "pdf":
        meta = {"Creator": meta["Software"], "Subject": meta["Source"], "Keywords": meta["Comment"]}
    elif fmt == "svg":
        meta = {"Creator": meta["Software"], "Source": meta["Source"], "Description": meta["Comment"]}
    with atomic_write(path, "wb") as fh:
        fig.savefig(fh, format=fmt, bbox_inches="tight", metadata=meta)
    plt.close(fig)
    print(f"wrote {relative(path)}")
    return path


def check_output(path: Path, is_file: bool, name: str = "output") -> None:
    """ParameterError unless the command can write `path` (a file if `is_file`, else a directory)
    where it outlives the command: the check the workflows make of their --out
    (workflows.run.cli.validate_out: inside container/run's rootfs or docker, /tmp is private and ~
    is the environment's own), of the folder the file goes into."""
    try:
        validate_out(str(path.parent if is_file else path), name)
    except ParameterError as exc:
        if not is_file:
            raise
        raise ParameterError(name, str(path), f"a file in {exc.allowed}") from None


def make_targets(makefile: Path = REPO / "Makefile") -> list[str]:
    """The results/… files the Makefile has rules for (its plain variables expanded; a pattern
    rule's target keeps its %)."""
    try:
        text = makefile.read_text().replace("\\\n", " ")
    except OSError:
        return []
    variables, targets = {}, []
    for line in text.splitlines():
        if line.startswith("\t") or line.lstrip().startswith("#"):
            continue
        if m := re.match(r"([A-Za-z_][A-Za-z0-9_]*)\s*:?=\s*([^$#]*?)\s*$", line):
            variables[m.group(1)] = m.group(2)
        elif m := re.match(r"([^\s#:=][^:=]*?)\s*&?:(?!=)", line):
            for word in m.group(1).split():
                word = re.sub(r"\$\((\w+)\)", lambda v: variables.get(v.group(1), "$?"), word)
                if word.startswith("results/") and "$" not in word:
                    targets.append(word)
    return targets


def make_target_for(rel: str, targets: list[str] | None = None) -> str | None:
    """The make target that writes the results file `rel` ("results/…"): the file itself, else
    the one data file a rule names in the same folder (a run's folder is written whole: its
    summary.json makes its path.csv); None if the Makefile has none (or several there)."""
    targets = make_targets() if targets is None else targets
    if rel in targets:
        return rel
    folder = posixpath.dirname(rel)
    found = []
    for target in targets:
        where = posixpath.dirname(target)
        if Path(target).suffix.lower() in IMAGE_SUFFIXES or "%" in posixpath.basename(target):
            continue
        if where == folder:
            found.append(target)
        elif "%" in where and (m := re.fullmatch(re.escape(where).replace("%", "([^/]+)"), folder)):
            found.append(target.replace("%", m.group(1)))
    return found[0] if len(found) == 1 else None


def missing_input(exc: FileNotFoundError) -> str:
    """One line: the input file that is missing and what makes it."""
    if not exc.filename:
        return f"missing input ({exc.strerror or exc}); run make figures"
    path = Path(exc.filename)
    try:
        rel = "results/" + path.resolve().relative_to(RESULTS.resolve()).as_posix()
    except ValueError:
        rel = None
    target = make_target_for(rel) if rel else None
    return f"missing input {relative(path)}; run make {target or 'figures'}"


def figure_cli(main, doc: str | None, cases: tuple[str, str, str] | None = None, several: bool = False,
               argv: list[str] | None = None, suffixes: tuple[str, ...] = (".png", ".pdf", ".svg")) -> None:
    """The command line of a figure script: parse (exit 0 on --help, 2 on anything unknown or an
    -o that would vanish), point the output where -o says, then draw (exit 2 with one line naming
    the file and its make target if an input is missing). `cases`: (name, default, help) of an optional
    positional argument passed to main; `several`: the script writes more than one file;
    `suffixes`: the file formats it can write."""
    spec = getattr(sys.modules.get("__main__"), "__spec__", None)
    parser = argparse.ArgumentParser(prog=f"python -m {spec.name}" if spec else None, description=doc,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    if cases is not None:
        name, default, text = cases
        parser.add_argument(name, nargs="?", default=default, help=f"{text} (default {default})")
    parser.add_argument("-o", "--output", metavar="PATH", type=Path,
                        help="a directory for the files this script writes" if several else
                             f"the figure file ({', '.join(suffixes)}) or a directory (default: under results/)")
    args = parser.parse_args(argv)
    if args.output is not None and several and args.output.suffix.lower() in IMAGE_SUFFIXES:
        parser.error(f"--output {args.output}: this script writes several files; give a directory")
    if args.output is not None and not several and args.output.suffix and \
            args.output.suffix.lower() not in suffixes:
        parser.error(f"--output {args.output}: a {', '.join(suffixes)} file, or a directory")
    if args.output is not None:
        try:
            check_output(args.output, args.output.suffix.lower() in IMAGE_SUFFIXES and not several)
        except ParameterError as exc:
            print(f"{parser.prog}: error: {exc}", file=sys.stderr)
            sys.exit(2)
    _output.update(path=args.output, several=several)
    try:
        main(*([getattr(args, cases[0])] if cases is not None else []))
    except FileNotFoundError as exc:
        print(f"{parser.prog}: error: {missing_input(exc)}", file=sys.stderr)
        sys.exit(2)
