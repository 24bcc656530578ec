"""Progress of a long run: a tqdm bar with an ETA on a terminal, plain lines in a log, nothing
when quiet.

    progress = Progress(total=1.0, desc="B22 path", quiet=quiet, comm=comm)
    progress.update(fraction, line="  step 12  p = 3.1 kPa …", p="3.1 kPa")   # each step
    progress.close()

- quiet (the CLIs' --quiet, the Python API's quiet=True): prints nothing at all;
- stdout is a terminal: a tqdm bar (shown only after `DELAY_S`, so short runs stay silent) with
  the elapsed time, the ETA from the rate so far and the step's key numbers;
- stdout is a file or a pipe (make, CI logs): the step's `line`, as before the bar existed.
Only rank 0 prints. `tell(message)` is the same policy for one-off messages.
"""

from __future__ import annotations

import shutil
import sys

from mpi4py import MPI

DELAY_S = 2.0


class Progress:
    def __init__(self, total: float, desc: str, quiet: bool = False, comm: MPI.Comm = MPI.COMM_WORLD,
                 unit: str = "", stream=None):
        self.stream = stream or sys.stdout
        self.quiet = quiet or comm.rank != 0
        self.bar = None
        if not self.quiet and _is_terminal(self.stream):
            from tqdm import tqdm

            # a terminal that reports no width (e.g. under `script`) still gets a bar of 100 columns
            width = shutil.get_terminal_size(fallback=(100, 24)).columns or 100
            self.bar = tqdm(total=total, desc=desc, unit=unit, delay=DELAY_S, file=self.stream, leave=True,
                            ncols=width,
                            bar_format="{desc}: {percentage:3.0f}%|{bar}| [{elapsed}<{remaining}{postfix}]")
        self.position = 0.0

    def update(self, position: float, line: str | None = None, **postfix) -> None:
        """Move to `position` (absolute, in units of `total`); show `postfix` on the bar, or print
        `line` when not on a terminal."""
        if self.quiet:
            return
        if self.bar is None:
            if line:
                print(line, file=self.stream, flush=True)
            return
        position = min(max(position, self.position), self.bar.total)  # a bar never moves back
        self.bar.update(position - self.position)
        self.position = position
        if postfix:
            self.bar.set_postfix(postfix, refresh=False)

    def set_total(self, total: float) -> None:
        if self.bar is not None and total != self.bar.total:
            self.bar.total = max(total, self.position)
            self.bar.refresh()

    def tell(self, message: str) -> None:
        """A message that survives the bar (printed above it)."""
        if self.quiet:
            return
        if self.bar is not None:
            self.bar.write(message, file=self.stream)
        else:
            print(message, file=self.stream, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def teller(quiet: bool, comm: MPI.Comm = MPI.COMM_WORLD):
    """print(message) on rank 0 unless quiet (the Python API's quiet=True prints nothing)."""
    def tell(message: str) -> None:
        if not quiet and comm.rank == 0:
            print(message, flush=True)
    return tell


def _is_terminal(stream) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False
