"""Shared fixtures. Tests run from the repository root (pyproject sets pythonpath = ["."])."""

import os

import pytest
from mpi4py import MPI

os.environ.setdefault("OMP_NUM_THREADS", "1")


@pytest.fixture(scope="session")
def comm():
    return MPI.COMM_WORLD
