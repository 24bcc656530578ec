"""Every scene keeps the contract of scenes.base: it has the parts a solver needs, its unloaded
reference state is an equilibrium of zero potential, a path scene's potential is Π_int − λ r
(its load does the work −λ r), and a dynamic scene's inertia weighs its mass (ρ times its volume)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import ufl
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from mpi4py import MPI

from examples.bulge_scene import BulgeParams, BulgeScene
from forms.functionals import assemble_global
from parameters.published import SPECIMENS
from scenes.base import DynamicScene, PathScene, Scene
from scenes.dome import DomeParams, DomeScene
from scenes.dome_3d import Dome3DScene
from scenes.dynamic_dome import DynamicDome
from scenes.shell import ShellParams, ShellScene
from scenes.sphere import InflatedSphere, InflationParams

COARSE_DOME = dict(**SPECIMENS["B22"], n_thickness=1, n_meridian=12, corner_refinement=4.0)


def _scenes():
    dome = DomeScene(DomeParams(**COARSE_DOME))
    return {
        "dome": dome,
        "dome_ring": DomeScene(DomeParams(**COARSE_DOME, ring=True)),
        "sphere": InflatedSphere(InflationParams(n_thickness=2, n_meridian=8)),
        "shell": ShellScene(ShellParams(n_thickness=1, n_meridian=16, n_support=2)),
        "dynamic_dome": DynamicDome(DomeScene(DomeParams(**COARSE_DOME))),
        "dome_3d": Dome3DScene(DomeParams(**SPECIMENS["B22"]), h=7.0),
        "bulge": BulgeScene(BulgeParams(n_radial=10)),       # the example of a new scene
    }


@pytest.fixture(scope="module")
def scenes():
    return _scenes()


def _unloaded(scene):
    for constant in scene.loads.values():
        constant.value = 0.0
    scene.solid.w.x.array[:] = 0.0


def test_every_scene_has_the_parts_of_the_contract(scenes):
    for name, scene in scenes.items():
        assert isinstance(scene, Scene), name
        assert scene.loads and all(isinstance(c, fem.Constant) for c in scene.loads.values()), name
        assert scene.num_dofs() == scene.solid.num_dofs() > 0
        assert hasattr(scene.params, "as_dict") or hasattr(scene.params, "__dataclass_fields__")
    # every scene is driven one way or the other (the named ones, at least, as the contract says)
    assert all(isinstance(s, (PathScene, DynamicScene)) for s in scenes.values())
    assert {"dome", "dome_ring", "sphere", "dome_3d"} <= _path_scenes(scenes) and not (
        {"shell", "dynamic_dome"} & _path_scenes(scenes))
    assert {n for n, s in scenes.items() if isinstance(s, DynamicScene)} >= {"shell", "dynamic_dome"}


def _path_scenes(scenes) -> set[str]:
    return {n for n, s in scenes.items() if isinstance(s, PathScene)}


def test_the_unloaded_reference_state_is_an_equilibrium_of_zero_potential(scenes):
    for name, scene in scenes.items():
        _unloaded(scene)
        s = scene.solid
        potential = assemble_global(scene.potential, MPI.COMM_WORLD)
        assert potential == pytest.approx(0.0, abs=1e-12), name
        R = fem_petsc.assemble_vector(fem.form(ufl.derivative(scene.potential, s.w, s.dw)))
        R.ghostUpdate()
        assert R.norm() < 1e-10, name
        R.destroy()
        probes = scene.probes()
        assert probes and all(math.isfinite(v) for v in probes.values()), name


def test_a_path_scenes_load_does_the_work_minus_load_times_response(scenes):
    for name in sorted(_path_scenes(scenes)):
        scene = scenes[name]
        _unloaded(scene)
        scene.load.value = 1.0
        # any state will do (a linear identity in λ); a small one keeps every element valid
        scene.solid.w.x.array[:] = 1e-4 * np.random.default_rng(3).standard_normal(scene.solid.w.x.array.size)
        work = assemble_global(scene.potential, MPI.COMM_WORLD) - assemble_global(scene.solid.stored_energy,
                                                                                   MPI.COMM_WORLD)
        response = assemble_global(scene.response, MPI.COMM_WORLD)
        assert response != 0.0 and work == pytest.approx(-response, rel=1e-12), name
        assert scene.load_scale > 0.0
        _unloaded(scene)


def test_a_dynamic_scenes_inertia_weighs_its_mass(scenes):
    """A rigid translation v = e_z: kinetic energy ½ ρ V (the section's volume, revolved). The
    dome's Cartesian components hold e_z exactly; the shell's spherical ones (cos Θ, −sin Θ) are
    their P2 interpolant, 3e-5 off on this coarse mesh."""
    for name, rho, tol in (("shell", scenes["shell"].params.rho, 1e-4),
                           ("dynamic_dome", scenes["dynamic_dome"].density, 1e-10)):
        scene = scenes[name]
        s = scene.solid
        v = fem.Function(s.space)
        if name == "shell":      # spherical basis (u_R, u_Θ): e_z = cos Θ e_R − sin Θ e_Θ
            v.interpolate(lambda x: np.vstack([x[1], -x[0]]) / np.hypot(x[0], x[1]))
        else:
            v.sub(0).interpolate(lambda x: np.vstack([0.0 * x[0], 1.0 + 0.0 * x[0]]))
        twice_kinetic = 2.0 * scene.kinetic(v) if name == "shell" else scene.inertia(v, v)   # ∫ ρ v·v
        mass = assemble_global(twice_kinetic, MPI.COMM_WORLD)
        volume = assemble_global(s.volume_weight * s.dx, MPI.COMM_WORLD)
        assert mass == pytest.approx(rho * volume, rel=tol), name


def test_a_new_scene_runs_through_the_generic_path_cli(tmp_path):
    """examples/bulge_scene.py (README, "Adding a scene"): its few-line CLI traces the sheet
    through its pressure maximum and beyond, into one result set of its own."""
    import os
    import subprocess
    import sys

    from workflows.run.output import read_csv, read_json

    out = tmp_path / "bulge"
    env = {k: v for k, v in os.environ.items() if k != "SOFTSHELL_CONTAINER"}   # (tmp_path is the test's own)
    subprocess.run([sys.executable, "-m", "examples.bulge", "--n-radial", "20", "--out", str(out), "--quiet"],
                   check=True, capture_output=True, env=env)
    summary, rows = read_json(out / "summary.json"), read_csv(out / "path.csv")
    maxima = [e for e in summary["extrema"] if e["of"] == "load" and e["kind"] == "max"]
    assert summary["status"] == "complete" and summary["ended"] == "pole_height_reached" and len(maxima) == 1
    p_max = maxima[0]["load"]
    assert max(r["load"] for r in rows) <= p_max * (1 + 1e-6) and rows[-1]["load"] < 0.99 * p_max   # past it
    assert (out / "meta.json").exists() and (out / "manifest.json").exists()


def test_a_path_cli_scene_whose_budget_runs_out_before_its_end_exits_3(tmp_path):
    """The bulge says where its path ends (done: the pole's height); two steps do not get there:
    exit 3 with the diagnosis, the traced part kept, as snap_through does."""
    import os
    import subprocess
    import sys

    from workflows.run.output import read_json

    out = tmp_path / "bulge"
    env = {k: v for k, v in os.environ.items() if k != "SOFTSHELL_CONTAINER"}
    r = subprocess.run([sys.executable, "-m", "examples.bulge", "--n-radial", "10", "--max-steps", "2", "--out",
                        str(out), "--quiet"], capture_output=True, text=True, env=env)
    assert r.returncode == 3, r.stderr
    assert "max_steps = 2" in r.stderr and str(out) in r.stderr
    assert read_json(out / "summary.json")["status"] == "max_steps"


def test_a_path_cli_scene_is_held_to_the_budget_before_its_mesh_is_built(tmp_path, monkeypatch):
    """The bulge estimates its unknowns from its parameters (exactly: 270 at 2 × 10): a mesh above
    the budget is refused by plan(), naming the mesh counts and --allow-large, and passes with it;
    a path budget above 5 000 steps likewise."""
    from examples.bulge import plan
    from examples.bulge_scene import BulgeParams

    from parameters import ParameterError

    monkeypatch.delenv("SOFTSHELL_CONTAINER", raising=False)     # (tmp_path is the test's own)
    assert BulgeParams(n_radial=10).estimated_dofs() == BulgeScene(BulgeParams(n_radial=10)).num_dofs() == 270
    with pytest.raises(ParameterError, match="n_radial = 20000.*--allow-large"):
        plan(["--n-radial", "20000", "--n-thickness", "4", "--out", str(tmp_path / "b")])
    assert plan(["--n-radial", "20000", "--n-thickness", "4", "--allow-large", "--out", str(tmp_path / "b")])
    with pytest.raises(ParameterError, match="max_steps"):
        plan(["--max-steps", "6000", "--out", str(tmp_path / "b")])
    assert not (tmp_path / "b").exists()


def test_a_path_cli_scene_with_an_energy_table_takes_energy_params():
    """A scene whose parameters declare `energy_params` (the bulge example does) gets
    --energy-param from path_cli: the values reach its law (the moduli as weights, scaled to its
    μ), they are part of the run's identity (its own folder), and a modulus given without the
    others is refused in one line, as on the domes."""
    from examples.bulge import plan

    from parameters import ParameterError

    default = plan(["--quiet"])
    mr = plan(["--energy", "mooney_rivlin", "--energy-param", "c1=0.8", "--energy-param", "c2=0.2", "--quiet"])
    assert mr.params.energy_params == {"c1": 0.8, "c2": 0.2}
    assert mr.identity.fingerprint != default.identity.fingerprint and mr.folder.path != default.folder.path
    law = BulgeScene(mr.params.__class__(**{**mr.params.as_dict(), "n_radial": 4})).solid.energy
    assert law.shear_modulus() == pytest.approx(mr.params.mu, rel=1e-12)
    assert law.c2 == pytest.approx(0.2 * mr.params.mu / 2, rel=1e-12)      # μ = 2 (c1 + c2)
    with pytest.raises(ParameterError, match="c1"):
        plan(["--energy", "mooney_rivlin", "--energy-param", "c2=0.2", "--quiet"])


def test_the_readme_energy_example_gets_the_scenes_shear_modulus():
    """examples/new_energy_b22.py (README, "Add a strain energy"; `make examples` traces the dome
    with it): its law declares its modulus a stress, so a scene scales it to the dome's μ and its
    W near F = I is the neo-Hookean one, μ/2 (I1 − 3) to first order."""
    import importlib
    import sys

    from forms.energies import REGISTRY, make_energy

    try:
        module = sys.modules.get("examples.new_energy_b22")
        if module is None:
            importlib.import_module("examples.new_energy_b22")         # registers "demiray"
        elif "demiray" not in REGISTRY:
            importlib.reload(module)
        law = make_energy("demiray", shear_modulus=48e3, b=0.5)
        assert law.shear_modulus() == pytest.approx(48e3, rel=1e-12) and law.mu == pytest.approx(48e3, rel=1e-12)
        dome = DomeParams(**SPECIMENS["B22"], energy="demiray", energy_params={"b": 0.5}, mu=30e3)
        assert dome.make_energy().shear_modulus() == pytest.approx(30e3, rel=1e-12)
    finally:
        REGISTRY.pop("demiray", None)
