"""The bulge test: a clamped circular sheet inflated from below, traced through its pressure
maximum (the CLI of the scene examples/bulge_scene.py: a new scene's whole command line).

    container/run python3 -m examples.bulge --out runs/examples/bulge [--t 0.5] [--control pressure]
"""

from examples.bulge_scene import BulgeParams, BulgeScene
from workflows.run.cli import run_cli
from workflows.run.trace import path_cli

main = path_cli("examples.bulge", __doc__, BulgeParams, BulgeScene)
plan, build_parser = main.plan, main.build_parser    # what the command-line tests call

if __name__ == "__main__":
    run_cli(main)
