"""Several figure scripts drawn in one process: the Makefile's figure steps.

    python -m workflows.figures.batch [-o DIR] SCRIPT[:CASE] [SCRIPT[:CASE] ...]

Each SCRIPT (snap_paths, or workflows.figures.snap_paths) runs as `python -m workflows.figures.SCRIPT
[CASE] [-o DIR]` would run it, one after the other: the same figures, the same files. Drawing a
figure takes a fraction of a second; a process of its own costs ~1.5 s of CPU before it draws
(the interpreter, matplotlib, mpi4py through workflows.run.output, the first text layout and font
lookup), so the Makefile draws the figures of one results folder in one step.

Between scripts every figure is closed and matplotlib's settings are put back as
workflows.figures.style sets them, so a script draws what it draws alone. A script that fails is
reported on stderr with its traceback and the others still run; the exit status is the first
failure's (1 for an exception, a script's own exit code otherwise), 2 for an unknown script.
`-o DIR` sends every file to DIR (as each script's own -o DIR).
"""

from __future__ import annotations

import argparse
import importlib.util
import runpy
import sys
import time
import traceback
import warnings
from pathlib import Path

# the style first: matplotlib's settings as it sets them are those every script starts from
from workflows.figures.style import plt

PACKAGE = "workflows.figures"
NOT_FIGURES = ("batch",)


def script_module(name: str) -> str:
    """The dotted module of a figure script named `name` (its stem or its full name); ValueError
    if there is no such figure script."""
    stem = name.removeprefix(PACKAGE + ".")
    module = f"{PACKAGE}.{stem}"
    spec = importlib.util.find_spec(module) if stem.isidentifier() else None
    if spec is None or stem in NOT_FIGURES or not spec.origin or \
            '\nif __name__ == "__main__":' not in Path(spec.origin).read_text():
        raise ValueError(f"{name!r} is not a figure script of {PACKAGE}")
    return module


def run_script(module: str, args: list[str]) -> int:
    """Run `module` as __main__ with `args`, as `python -m module args` would; its exit status (an
    exception is reported with its traceback and counts as 1)."""
    saved_argv = sys.argv
    sys.argv = [module, *args]
    try:
        with plt.rc_context(), warnings.catch_warnings():
            # a script that another one imported (snap_paths for its colours) is in sys.modules: runpy
            # says so, but runs the script from its source in a namespace of its own all the same
            warnings.filterwarnings("ignore", message=".*found in sys.modules after import of package",
                                    category=RuntimeWarning)
            runpy.run_module(module, run_name="__main__", alter_sys=True)
        return 0
    except SystemExit as exc:
        code = exc.code
        if code is None or code == 0:
            return 0
        if not isinstance(code, int):
            print(code, file=sys.stderr)
            return 1
        return code
    except KeyboardInterrupt:
        raise
    except Exception:         # reported, and the remaining scripts still run
        traceback.print_exc()
        return 1
    finally:
        sys.argv = saved_argv
        plt.close("all")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog=f"python -m {PACKAGE}.batch", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("scripts", nargs="+", metavar="SCRIPT[:CASE]",
                        help="figure scripts of workflows/figures, each with its optional case argument")
    parser.add_argument("-o", "--output", metavar="PATH", type=Path,
                        help="a directory for every file the scripts write (default: under results/)")
    args = parser.parse_args(argv)
    if args.output is not None and args.output.suffix:
        parser.error(f"--output {args.output}: a directory (several scripts write into it)")
    runs = []
    for item in args.scripts:
        name, _, case = item.partition(":")
        try:
            runs.append((script_module(name), [case] if case else []))
        except ValueError as exc:
            parser.error(str(exc))
    failed = []
    for module, script_args in runs:
        start = time.perf_counter()
        status = run_script(module, script_args + (["-o", str(args.output)] if args.output is not None else []))
        if status:
            failed.append((module, status))
            print(f"{PACKAGE}.batch: {module} FAILED (exit {status}) after {time.perf_counter() - start:.1f} s",
                  file=sys.stderr)
    if failed:
        print(f"{PACKAGE}.batch: {len(failed)} of {len(runs)} scripts failed: "
              + ", ".join(m.removeprefix(PACKAGE + ".") for m, _ in failed), file=sys.stderr)
        return failed[0][1]
    return 0


if __name__ == "__main__":
    sys.exit(main())
