"""The layers hold: figures draw from results/ and the published numbers without loading the finite
element stack, and the published numbers are importable with nothing but the standard library."""

from __future__ import annotations

import pkgutil
import subprocess
import sys
from pathlib import Path

import workflows.figures

REPO = Path(__file__).resolve().parent.parent
FE_STACK = ("dolfinx", "ufl", "basix", "petsc4py", "gmsh")


def _loaded_after(imports: list[str]) -> set[str]:
    code = ("import sys\n" + "".join(f"import {m}\n" for m in imports)
            + "print(' '.join(sorted(m.split('.')[0] for m in sys.modules)))")
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, check=True)
    return set(out.stdout.split())


def test_figures_load_no_finite_element_code():
    figures = [f"workflows.figures.{m.name}" for m in pkgutil.iter_modules(workflows.figures.__path__)]
    assert len(figures) > 20
    assert _loaded_after(figures).isdisjoint(FE_STACK)


def test_published_numbers_need_only_the_standard_library():
    loaded = _loaded_after(["parameters.published"])
    assert loaded.isdisjoint(FE_STACK + ("numpy", "mpi4py", "scipy"))
