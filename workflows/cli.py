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


_interrupt = {"signal": None}


def _request_stop(signum, frame):
    """SIGINT/SIGTERM: ask the run to stop at the next safe point (after the step in progress
    and its checkpoint). Raising here would land inside a PETSc callback, which PETSc turns
    into a solver error; a second signal stops at once."""
    if _interrupt["signal"] is not None:
        raise KeyboardInterrupt(f"signal {signum} (second)")
    _interrupt["signal"] = signum


def interrupt_requested() -> bool:
    return _interrupt["signal"] is not None


def check_interrupt() -> None:
    """Raise KeyboardInterrupt at a safe point if a stop was requested (call between steps)."""
    if _interrupt["signal"] is not None:
        raise KeyboardInterrupt(f"signal {_interrupt['signal']}")


def run_cli(main, argv=None) -> None:
    """Run a workflow's main(argv) and turn known failures into messages and exit codes."""
    _interrupt["signal"] = None
    signal.signal(signal.SIGTERM, _request_stop)
    signal.signal(signal.SIGINT, _request_stop)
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
