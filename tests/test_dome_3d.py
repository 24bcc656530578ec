"""The 3D dome (the section revolved) is the same body as the axisymmetric one: its volume and
the cavity volume above its outer surface agree with the 2π r-weighted integrals of the section.
The 3D check's CLI keeps what a path traced that ended before its stop and exits 3."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import ufl
from dolfinx import fem

from forms.functionals import assemble_global
from forms.kinematics import axisymmetric_weight
from forms.loads import enclosed_volume
from geometry.dome import DomeMarker, dome, dome_3d
from parameters import ParameterError
from workflows.run.output import read_csv

from tests.sandbox import cli_env


@pytest.fixture(scope="module")
def meshes():
    kw = dict(A=22.0, B=22.0, t=3.5, theta=65.0)
    return dome_3d(**kw, h=3.5), dome(**kw, n_thickness=2, n_meridian=24, cell="triangle")


def test_revolved_dome_has_the_sections_volume_and_cavity(meshes):
    d3, d2 = meshes
    for marker in (DomeMarker.OUTER, DomeMarker.INNER, DomeMarker.BASE):
        assert len(d3.facet_tags.find(int(marker))) > 0
    comm = d3.mesh.comm
    solid_3d = assemble_global(1.0 * ufl.dx(domain=d3.mesh), comm)
    solid_2d = assemble_global(axisymmetric_weight(d2.mesh) * ufl.dx(domain=d2.mesh), comm)
    assert solid_3d == pytest.approx(solid_2d, rel=1e-4)     # quadratic facets approximate the revolution (1.3e-5 here)

    def cavity(domain, axisymmetric):
        V = fem.functionspace(domain.mesh, ("Lagrange", 1, (domain.mesh.geometry.dim,)))
        u = fem.Function(V)
        ds = ufl.Measure("ds", domain=domain.mesh, subdomain_data=domain.facet_tags)(int(DomeMarker.OUTER))
        return assemble_global(enclosed_volume(u, _F(u, axisymmetric), ds, axisymmetric), comm)

    assert cavity(d3, False) == pytest.approx(cavity(d2, True), rel=1e-4)


def _F(u, axisymmetric):
    from forms.kinematics import F_3d, axisymmetric_F

    return axisymmetric_F(u, u.function_space.mesh) if axisymmetric else F_3d(u)


def test_element_size_is_range_checked():
    with pytest.raises(ParameterError) as info:
        dome_3d(h=0.01)
    assert info.value.name == "h"


# --- the CLI (workflows.studies.dome_3d): a path that ends before its stop ----------------------
REPO = Path(__file__).resolve().parent.parent
CROSSINGS = Path("studies", "harmonic_stability", "crossings.csv")     # the Fourier prediction it reads
COARSE = ["--h", "14"]       # the coarsest element size it takes (4 t): 3 360 dofs, ~3 s a run


def _run_3d(argv, tmp_path):
    """The CLI in a subprocess, its results in a sandbox holding the committed Fourier crossings."""
    results = tmp_path / "results"
    (results / CROSSINGS).parent.mkdir(parents=True)
    shutil.copy(REPO / "results" / CROSSINGS, results / CROSSINGS)
    return subprocess.run([sys.executable, "-m", "workflows.studies.dome_3d", *COARSE, *argv,
                           "--out", str(tmp_path / "run")], cwd=REPO, env=cli_env(results), capture_output=True,
                          text=True, timeout=300)


@pytest.mark.parametrize("argv, ended, says", [
    (["--max-steps", "1"], "max_steps", ["max_steps = 1 before its stop", "last step 1 (p ="]),
    # one residual evaluation per Newton solve: the steps shrink to their floor at step 8
    (["--max-steps", "20", "-dome3d_snes_max_funcs", "1"], "failed",
     ["could not continue beyond step", "DIVERGED_FUNCTION_COUNT", "residual_history=", "step_min="]),
])
def test_a_3d_path_that_ends_before_its_stop_keeps_its_trace_and_exits_3(argv, ended, says, tmp_path):
    r = _run_3d(argv, tmp_path)
    assert r.returncode == 3, r.stderr
    err = r.stderr.strip()
    assert err.startswith("solver failure:") and len(err.splitlines()) == 1, err
    assert f"the traced part is in {tmp_path / 'run'}" in err
    for word in says:
        assert word in err, (word, err)
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())      # committed, not staged
    assert summary["ended"] == ended
    assert len(read_csv(tmp_path / "run" / "path.csv")) == summary["steps"] + 1


def test_quiet_prints_only_the_result_line(tmp_path):
    r = _run_3d(["--max-steps", "1", "--quiet"], tmp_path)
    lines = r.stdout.splitlines()        # no header, no step lines: as snap_through's and path_cli's --quiet
    assert len(lines) == 1 and lines[0].startswith("max_steps, 1 steps, "), r.stdout
    assert lines[0].endswith(str(tmp_path / "run")) and r.returncode == 3


def test_quiet_keeps_the_brackets_of_the_pivot_count(tmp_path):
    """They are the check's answer (`make check-3d` runs with --quiet): the coarsest mesh's path
    gains its first negative pivot past the limit point (6 s)."""
    r = _run_3d(["--max-steps", "24", "--quiet"], tmp_path)
    lines = r.stdout.splitlines()
    assert r.returncode == 0, r.stderr
    assert lines[0].startswith("negative pivots 0 → 1 between "), r.stdout
    assert len(lines) == 2 and lines[1].startswith("past_limit_point, "), r.stdout


@pytest.mark.parametrize("ended", ["two_harmonics_unstable", "past_limit_point"])
def test_a_3d_path_that_reaches_its_stop_is_done(ended):
    from workflows.studies.dome_3d import unfinished

    last = {"step": 20, "p_kPa": 5.6, "dV_ml": 1.9, "extra_pivots": 1}
    assert unfinished(ended, None, last, 24, "results/studies/dome_3d_check") is None
