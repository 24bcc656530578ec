"""python -m workflows.models.paper: the paper's model (workflows.models.paper.run)."""

from workflows.models.paper.run import main
from workflows.run.cli import run_cli

run_cli(main)
