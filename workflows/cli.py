"""Command-line plumbing shared by the workflows: clear errors and exit codes.

    exit 0  success
    exit 2  bad input (ParameterError, or argparse's own usage errors): nothing is written
    exit 3  a solver failed (SolverError): the diagnosis is printed, the last converged state kept
    exit 130 interrupted (SIGINT/SIGTERM): result files are only ever replaced atomically
"""

from __future__ import annotations

import signal
import sys
import traceback

from mpi4py import MPI

from parameters import ParameterError
from solvers.snes import SolverError


def say(comm: MPI.Comm, message: str) -> None:
    """Print a progress line once (rank 0), flushed."""
    if comm.rank == 0:
        print(message, flush=True)


def _sigterm_as_interrupt(signum, frame):
    raise KeyboardInterrupt(f"signal {signum}")


def run_cli(main, argv=None) -> None:
    """Run a workflow's main(argv) and turn known failures into messages and exit codes."""
    signal.signal(signal.SIGTERM, _sigterm_as_interrupt)
    rank = MPI.COMM_WORLD.rank
    try:
        main(argv)
    except ParameterError as exc:
        if rank == 0:
            print(f"error: {exc}", file=sys.stderr, flush=True)
        sys.exit(2)
    except SolverError as exc:
        if rank == 0:
            print(f"solver failure: {exc}", file=sys.stderr, flush=True)
        sys.exit(3)
    except SystemExit:
        raise
    except KeyboardInterrupt as exc:
        if rank == 0:
            print(f"interrupted ({exc or 'SIGINT'}); completed results and checkpoints are intact",
                  file=sys.stderr, flush=True)
        sys.exit(130)
    except BaseException:
        # An unexpected error on one rank would leave the others waiting in a collective call:
        # print it and take the whole MPI job down.
        traceback.print_exc()
        sys.stderr.flush()
        if MPI.COMM_WORLD.size > 1:
            MPI.COMM_WORLD.Abort(1)
        sys.exit(1)
