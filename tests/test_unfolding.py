"""Scene U: supports, forward picture and collapse of the opened shell on a small mesh."""

from __future__ import annotations

import math

import numpy as np
import pytest
from mpi4py import MPI

from parameters import ParameterError
from workflows.shell_scene import ShellParams, ShellScene
from workflows.unfolding import CollapseSettings, first_crossing, forward, run

SMALL = dict(n_thickness=1, n_meridian=32, n_support=4)


@pytest.fixture(scope="module")
def loaded():
    out = {}
    for support in ("paper", "clamped"):
        scene = ShellScene(ShellParams(support=support, **SMALL))
        scene.load_scale.value = 1.0
        forward(scene)
        out[support] = scene
    return out


def test_support_holds_the_meridional_displacement_only(loaded):
    """'paper': u_Θ = 0 in the polar region, u_R free; 'clamped': both zero."""
    for support, scene in loaded.items():
        s = scene.solid
        uc = s.displacement_components()
        cells = scene.domain.cell_tags.find(2)
        from dolfinx import fem

        V = uc.function_space
        dofs = fem.locate_dofs_topological(V, 2, cells)
        vals = uc.x.array.reshape(-1, 2)[dofs]
        assert np.abs(vals[:, 1]).max() < 1e-14
        radial = MPI.COMM_WORLD.allreduce(float(np.abs(vals[:, 0]).max()) if vals.size else 0.0, op=MPI.MAX)
        if support == "paper":
            assert radial > 1e-6      # the polar region moves radially
        else:
            assert radial < 1e-14


def test_forward_response_is_linear_in_the_load(loaded):
    """p̂ = 2e−4 gives strains ~1e−4: doubling the load doubles the response to 1e−3."""
    scene = ShellScene(ShellParams(**SMALL))
    scene.load_scale.value = 1.0
    forward(scene)
    u1 = scene.rim_meridional()
    scene.load_scale.value = 2.0
    forward(scene)
    assert scene.rim_meridional() == pytest.approx(2 * u1, rel=1e-3)
    assert u1 > 0  # tension along e_Θ pulls the rim toward the south pole, like the paper's g > 0


def test_first_crossing():
    t = np.linspace(0, 2, 201)
    assert first_crossing(t, np.cos(np.pi * t)) == pytest.approx(0.5, abs=1e-4)
    assert first_crossing(t, 1 + t) is None


def test_collapse_is_governed_by_the_slow_mode_the_support_allows(tmp_path):
    """The forward state lies almost entirely (in the mass norm) in the lowest natural mode, a
    quasi-rigid axial motion the small polar support barely resists; the radial collapse time
    is a quarter of its period."""
    s = run(ShellParams(**SMALL), CollapseSettings(dt=0.05, fields_every=0), MPI.COMM_WORLD, tmp_path,
            quiet=True, modes=3)
    assert s["mode_energy_shares"][0] > 0.99
    T1 = s["mode_periods"][0]
    assert s["t_star_radial"] == pytest.approx(T1 / 4, rel=0.05)
    # the rim's own (elastic) relaxation is orders of magnitude faster than that mode
    assert s["relaxation_half_time"] < 0.01 * T1


@pytest.mark.parametrize("bad", [dict(support="pinned"), dict(nu=0.5), dict(thickness=0.0), dict(theta_s=3.1),
                                 dict(n_meridian=0)])
def test_bad_shell_parameters(bad):
    with pytest.raises(ParameterError):
        ShellParams(**bad)


@pytest.mark.mpi
def test_unfolding_in_parallel_gives_the_serial_numbers(tmp_path):
    p, st = ShellParams(**SMALL), CollapseSettings(dt=0.05, t_end=1.0, fields_every=0)
    par = run(p, st, MPI.COMM_WORLD, tmp_path / f"par{MPI.COMM_WORLD.rank}", quiet=True, modes=0)
    ser = run(p, st, MPI.COMM_SELF, tmp_path / f"ser{MPI.COMM_WORLD.rank}", quiet=True, modes=0)
    for k in ("relaxation_half_time", "t_star_polar_elastic"):
        assert par[k] == pytest.approx(ser[k], rel=1e-8)
    assert par["forward"]["rim_u_theta"] == pytest.approx(ser["forward"]["rim_u_theta"], rel=1e-8)


def test_slow_mode_period_of_the_default_shell():
    """Regression of the first natural period at the default mesh (52.61 γ with the paper's
    support, 37.86 γ clamped: results/unfolding/*/modes.csv); it sets t*_radial ≈ T1/4."""
    from solvers.modes import natural_modes

    for support, period in (("paper", 52.615), ("clamped", 37.865)):
        scene = ShellScene(ShellParams(support=support))
        scene.load_scale.value = 0.0
        (omega, _), = natural_modes(scene.residual, scene.solid.w, scene.inertia, scene.bcs, n=1)
        assert 2 * math.pi / omega == pytest.approx(period, rel=1e-4)


def test_the_default_energy_is_the_papers_neo_hookean_exactly():
    from forms.energies.neo_hookean import NeoHookean

    assert ShellParams().make_energy() == NeoHookean(mu=1.0, nu=0.49)
    assert ShellParams(mu_r=2.5, nu=0.45).make_energy() == NeoHookean(mu=2.5, nu=0.45)


def test_the_shell_accepts_another_compressible_energy(tmp_path):
    """A penalty neo-Hookean with the same small-strain moduli as the paper's law (κ/μ from ν)
    gives the same linear response: the rim's half time agrees to the strain level (~1e-4)."""
    nu = ShellParams.nu
    kappa_over_mu = 2 * (1 + nu) / (3 * (1 - 2 * nu))
    st = CollapseSettings(t_end=0.3, fields_every=0)
    runs = {}
    for name, params in (("neo_hookean", {}), ("neo_hookean_nearly_incompressible", {"kappa_over_mu": kappa_over_mu})):
        p = ShellParams(energy=name, energy_params=params, n_thickness=1, n_meridian=16, n_support=2)
        runs[name] = run(p, st, MPI.COMM_WORLD, tmp_path / name, quiet=True, modes=0)
    a, b = (runs[n]["relaxation_half_time"] for n in runs)
    assert a is not None and b == pytest.approx(a, rel=2e-3)


def test_an_incompressible_energy_is_refused_by_the_shell():
    with pytest.raises(ParameterError) as info:
        ShellParams(energy="neo_hookean_incompressible")
    assert info.value.name == "energy" and "compressible" in str(info.value)
