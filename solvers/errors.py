"""The error a nonlinear solve raises when it does not converge. Its own module, free of dolfinx
and PETSc, so that a command line that only reads results (workflows.run.cli catches it) does not
import the finite-element stack (about 0.5 s of a process's start)."""

from __future__ import annotations

import re


class SolverError(RuntimeError):
    """A nonlinear solve that did not converge, with its diagnosis."""

    def __init__(self, message: str, iterations: int, reason: str, residuals, context: dict | None = None):
        self.iterations, self.reason = iterations, reason
        self.residuals = [float(r) for r in residuals]
        self.context = dict(context or {})
        history = ", ".join(f"{r:.3e}" for r in self.residuals) or "none"
        where = "".join(f" {k}={v}" for k, v in self.context.items())
        super().__init__(
            f"{message}:{where} SNES reason {reason} after {iterations} iterations; "
            f"residual history [{history}]"
        )

    def with_context(self, **context) -> "SolverError":
        return SolverError("nonlinear solve failed", self.iterations, self.reason, self.residuals,
                           {**self.context, **context})


def petsc_message(error) -> str:
    """PETSc's own words in a petsc4py Error, on one line: its text without the 'error code N'
    line and the '[0] Function() at file:line' frames of PETSc's traceback."""
    lines = [line.split("] ", 1)[-1].strip() for line in str(error).splitlines()[1:]]
    words = [line for line in lines if line and not re.match(r"\w+\(\) at \S+:\d+$", line)]
    return "; ".join(words) or f"error code {getattr(error, 'ierr', '?')}"
