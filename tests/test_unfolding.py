"""Scene U: supports, forward picture and collapse of the opened shell on a small mesh."""

from __future__ import annotations

import math

import numpy as np
import pytest
from mpi4py import MPI

from parameters import ParameterError
from scenes.shell import ShellParams, ShellScene
from solvers.time_series import first_crossing
from workflows.unfolding import CollapseSettings, forward, run

SMALL = dict(n_thickness=1, n_meridian=32, n_support=4)


@pytest.fixture(scope="module")
def loaded():
    out = {}
    for support in ("paper", "clamped"):
        scene = ShellScene(ShellParams(support=support, **SMALL))
        scene.rim_load.value = 1.0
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
    scene.rim_load.value = 1.0
    forward(scene)
    u1 = scene.rim_meridional()
    scene.rim_load.value = 2.0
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
@pytest.mark.parametrize("step", [dict(dt=0.05), dict(tol=1e-3)], ids=["fixed", "adaptive"])
def test_unfolding_in_parallel_gives_the_serial_numbers(tmp_path, step):
    """Fixed and adaptive steps (the error norm is reduced over ranks: the same steps)."""
    p, st = ShellParams(**SMALL), CollapseSettings(t_end=1.0, fields_every=0, **step)
    par = run(p, st, MPI.COMM_WORLD, tmp_path / f"par{MPI.COMM_WORLD.rank}", quiet=True, modes=0)
    ser = run(p, st, MPI.COMM_SELF, tmp_path / f"ser{MPI.COMM_WORLD.rank}", quiet=True, modes=0)
    assert par["steps"] == ser["steps"]
    for k in ("relaxation_half_time", "t_star_polar_elastic"):
        assert par[k] == pytest.approx(ser[k], rel=1e-8)
    assert par["forward"]["rim_u_theta"] == pytest.approx(ser["forward"]["rim_u_theta"], rel=1e-8)


def test_the_default_run_meets_the_converged_references(tmp_path):
    """Every headline of the default run (mesh, adaptive step, tolerance) within 0.5 % of its
    converged reference: results/unfolding/reference/reference.json, computed on a family refined
    in thickness, meridian and tolerance together (`make unfolding-reference`), independently of
    this run. The 0.5 % is the target the convergence study chose the default for (its measured
    errors: results/unfolding/convergence/front.json)."""
    import json
    from pathlib import Path

    path = Path(__file__).resolve().parent.parent / "results" / "unfolding" / "reference" / "reference.json"
    ref = {k: h["reference"] for k, h in json.loads(path.read_text())["headlines"].items()}
    s = run(ShellParams(), CollapseSettings(fields_every=0), MPI.COMM_WORLD, tmp_path, quiet=True, modes=1,
            checkpoint_every=10**9)
    values = {"t_star_polar": s["t_star_polar"], "relaxation_half_time": s["relaxation_half_time"],
              "t_star_radial": s["t_star_radial"], "T1": s["mode_periods"][0],
              "rim_u_theta_forward": s["forward"]["rim_u_theta"]}
    for k, v in values.items():
        assert v == pytest.approx(ref[k], rel=5e-3), k


def test_slow_mode_period_with_the_polar_region_clamped():
    """Regression of the clamped support's first natural period on the uniform 2 × 96 mesh
    (37.865 γ, results of the committed run before the graded default); it sets t*_radial ≈ T1/4."""
    from solvers.modes import natural_modes

    scene = ShellScene(ShellParams(support="clamped", n_thickness=2, n_meridian=96, n_support=12, bump=1.0))
    scene.rim_load.value = 0.0
    (omega, _), = natural_modes(scene.residual, scene.solid.w, scene.inertia, scene.bcs, n=1)
    assert 2 * math.pi / omega == pytest.approx(37.865, rel=1e-4)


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


def test_a_nearly_incompressible_shell_finds_its_forward_picture():
    """At the penalty law's default κ/μ = 1000 the residual's round-off floor lies above
    rtol × ‖R(0)‖: the forward solve converges on its step, and the rim moves as the paper's law
    with the same small-strain moduli (ν = (3κ/μ − 2) / (2 (3κ/μ + 1)) = 0.4995) moves it."""
    kappa_over_mu = 1000.0
    nu = (3 * kappa_over_mu - 2) / (2 * (3 * kappa_over_mu + 1))
    rims = []
    for energy, moduli in (("neo_hookean_nearly_incompressible", {}), ("neo_hookean", {"nu": nu})):
        scene = ShellScene(ShellParams(energy=energy, **moduli, **SMALL))
        scene.rim_load.value = 1.0
        forward(scene)
        rims.append(scene.rim_meridional())
    assert rims[0] > 0 and rims[0] == pytest.approx(rims[1], rel=2e-3)


def test_an_incompressible_energy_is_refused_by_the_shell():
    with pytest.raises(ParameterError) as info:
        ShellParams(energy="neo_hookean_incompressible")
    assert info.value.name == "energy" and "compressible" in str(info.value)


def test_a_small_fixed_step_converges(tmp_path):
    """Δt = 1e-5 (the inertial terms ~1/Δt² dominate the residual and its round-off floor):
    Newton stops on the correction, not on an absolute residual below that floor."""
    s = run(ShellParams(**SMALL), CollapseSettings(dt=1e-5, t_end=5e-5, fields_every=0), MPI.COMM_WORLD, tmp_path,
            quiet=True, modes=0)
    assert s["steps"] == 5 and s["newton_its_mean"] <= 2


def test_the_energies_are_recorded_every_tenth_step_and_at_the_last(tmp_path):
    """The time series' energies at the released state, every ENERGY_EVERY-th step and the last
    (the cells between are empty); the balance E_kin + E_strain loses energy (no load does work
    after the release, generalized-α with ρ∞ < 1 dissipates), and the drift is over those rows."""
    from workflows.run.output import read_csv
    from workflows.unfolding import ENERGY_EVERY

    s = run(ShellParams(**SMALL), CollapseSettings(dt=0.01, t_end=0.25, fields_every=0), MPI.COMM_WORLD, tmp_path,
            quiet=True, modes=0)
    rows = read_csv(tmp_path / "timeseries.csv")
    assert len(rows) == s["steps"] + 1 > 2 * ENERGY_EVERY
    recorded = [k for k, r in enumerate(rows) if r["total"] != ""]
    assert recorded == sorted({*range(0, len(rows), ENERGY_EVERY), len(rows) - 1})
    assert all(rows[k]["kinetic"] == "" and rows[k]["strain"] == "" for k in range(len(rows)) if k not in recorded)
    E = np.array([rows[k]["total"] for k in recorded])
    for k in recorded:
        assert rows[k]["total"] == pytest.approx(rows[k]["kinetic"] + rows[k]["strain"], rel=1e-12)
        assert rows[k]["kinetic"] >= 0.0 and rows[k]["strain"] > 0.0
    assert rows[recorded[1]]["kinetic"] > 0.1 * E[0]      # released: strain energy turned into motion
    assert E[-1] < E[0]
    assert s["energy_drift"] == float(np.max(np.abs(E - E[0])) / abs(E[0]))


def test_the_frozen_tangent_follows_a_changing_step():
    """The kept tangent depends on Δt (c_au = 1/(βΔt²)): with Δt changed twice (down by 3, up
    by 10) it is re-assembled at each change, Newton still converges in ≤ 2 iterations, and the
    states equal full Newton's to Newton's tolerance."""
    from solvers.generalized_alpha import Scheme, TimeStepper
    from workflows.unfolding import collapse_newton, loaded_shell

    scene, u0, _ = loaded_shell(ShellParams(**SMALL))
    scene.rim_load.value = 0.0
    s = scene.solid
    traces = {}
    for reuse in (True, False):
        st = TimeStepper(s.w, scene.residual_at, scene.inertia, scene.bcs, Scheme.generalized_alpha(0.8), 0.01,
                         prefix=f"dtchange{int(reuse)}_", options=collapse_newton(scene.comm, fixed_step=True),
                         reuse_tangent=reuse)
        st.set_initial_state(u0)
        trace = []
        for dt in [0.01] * 10 + [0.003] * 10 + [0.03] * 10:
            if dt != st.dt:
                st.set_dt(dt)
            report = st.step()
            assert report.iterations <= 2
            trace.append(scene.rim_meridional())
        traces[reuse] = np.array(trace)
        if reuse:
            assert st.tangent_assemblies == 3
        st.destroy()
    assert np.max(np.abs(traces[True] - traces[False])) < 1e-6 * np.max(np.abs(traces[False]))


def test_an_adaptive_run_resumed_from_its_checkpoint_continues_bit_for_bit(tmp_path, monkeypatch):
    """The stepper's snapshot() carries u_n, v_n, a_n, t, Δt, the controller's state and the kept
    tangent: a run interrupted at step 57 (checkpoint written at the stop, as SIGTERM does) and
    resumed with the same parameters repeats the uninterrupted run exactly."""
    from workflows import unfolding
    from workflows.run import output
    from workflows.run.output import read_csv

    p = ShellParams(**SMALL)
    st = CollapseSettings(tol=1e-4, t_end=1.0, fields_every=0)
    ref = run(p, st, MPI.COMM_WORLD, tmp_path / "whole", quiet=True, modes=0)
    calls = {"n": 0}

    def stop_at_57(comm=None):
        calls["n"] += 1
        return calls["n"] >= 57

    def raise_at_57(comm=None):
        if calls["n"] >= 57:
            raise KeyboardInterrupt("test: a stop at step 57")

    with monkeypatch.context() as m:
        m.setattr(unfolding, "interrupt_requested", stop_at_57)
        m.setattr(unfolding, "check_interrupt", raise_at_57)
        with pytest.raises(KeyboardInterrupt):
            run(p, st, MPI.COMM_WORLD, tmp_path / "resumed", quiet=True, modes=0, checkpoint_every=40)
    output.release_open_sets()        # what the end of an interrupted process does
    res = run(p, st, MPI.COMM_WORLD, tmp_path / "resumed", resume=True, quiet=True, modes=0)
    a, b = (read_csv(tmp_path / d / "timeseries.csv") for d in ("whole", "resumed"))
    assert len(a) == len(b) == ref["steps"] + 1 > 57
    for x, y in zip(a, b):
        assert (x["t"], x["dt"], x["rim_u_theta"], x["rim_u_R_inner"]) == (y["t"], y["dt"], y["rim_u_theta"],
                                                                           y["rim_u_R_inner"])
    assert res["tangent_assemblies"] == ref["tangent_assemblies"]


def test_checkpoint_every_0_writes_no_checkpoint_and_changes_no_number(tmp_path):
    """A study's runs (never resumed) skip checkpoints altogether: the same series as with them."""
    from workflows.run.output import read_csv

    p, st = ShellParams(**SMALL), CollapseSettings(t_end=0.3, fields_every=0)
    a = run(p, st, MPI.COMM_WORLD, tmp_path / "with", quiet=True, modes=0, checkpoint_every=20)
    b = run(p, st, MPI.COMM_WORLD, tmp_path / "without", quiet=True, modes=0, checkpoint_every=0)
    assert (tmp_path / "with" / "checkpoints").is_dir() and not (tmp_path / "without" / "checkpoints").exists()
    assert a["steps"] == b["steps"] > 20
    assert read_csv(tmp_path / "with" / "timeseries.csv") == read_csv(tmp_path / "without" / "timeseries.csv")


def test_a_study_run_without_series_files_has_the_same_numbers_and_its_cost_split(tmp_path):
    """series_files=False (a study's own runs) writes no timeseries/forward/modes tables and
    changes no number of the summary; the CPU time is split into the set-up and the time steps,
    whose sum is within the whole run's (the records and files are the rest)."""
    p, st = ShellParams(**SMALL), CollapseSettings(t_end=0.3, fields_every=0)
    a = run(p, st, MPI.COMM_WORLD, tmp_path / "files", quiet=True, modes=2, checkpoint_every=0)
    b = run(p, st, MPI.COMM_WORLD, tmp_path / "none", quiet=True, modes=2, checkpoint_every=0, series_files=False)
    assert (tmp_path / "files" / "timeseries.csv").exists() and (tmp_path / "files" / "modes.csv").exists()
    assert not any((tmp_path / "none" / f).exists() for f in ("timeseries.csv", "forward.csv", "modes.csv"))
    assert (tmp_path / "none" / "summary.json").exists()
    cost = ("wall_s", "cpu_s", "setup_cpu_s", "stepping_cpu_s")
    assert {k: v for k, v in a.items() if k not in cost} == {k: v for k, v in b.items() if k not in cost}
    for s in (a, b):
        assert 0 < s["stepping_cpu_s"] and 0 < s["setup_cpu_s"]
        assert s["setup_cpu_s"] + s["stepping_cpu_s"] <= s["cpu_s"] + 2e-3   # each rounded to 1 ms


def test_the_sweeps_take_the_default_run_only_if_it_is_the_default(tmp_path, monkeypatch):
    """workflows.studies.unfolding.default_run reads results/unfolding/paper for the sweeps' default
    points only when its shell and collapse settings (field output aside) are the defaults."""
    import json

    from workflows.run import output
    from workflows.studies.unfolding import default_run

    monkeypatch.setattr(output, "RESULTS", tmp_path)
    folder = tmp_path / "unfolding" / "paper"
    folder.mkdir(parents=True)
    (folder / "summary.json").write_text(json.dumps({"t_star_radial": 13.3}))
    collapse = {**CollapseSettings().__dict__, "fields_every": 10, "frames": 100}

    def meta(shell, collapse):
        (folder / "meta.json").write_text(json.dumps({"parameters": {"shell": shell, "collapse": collapse}}))

    meta(ShellParams().as_dict(), collapse)
    assert default_run()["t_star_radial"] == 13.3
    # an integer where the default has a float is the same number (run identities compare floats)
    meta({**ShellParams().as_dict(), "R_I": 1}, collapse)
    assert default_run()["t_star_radial"] == 13.3
    for shell, coll, named in ((ShellParams(nu=0.495).as_dict(), collapse, "shell.nu is 0.495"),
                               (ShellParams().as_dict(), {**collapse, "tol": 5e-4}, "collapse.tol is 0.0005")):
        meta(shell, coll)
        with pytest.raises(RuntimeError, match=f"not the default run \\(its {named}"):
            default_run()


def test_the_fidelity_studys_adaptive_collapse_takes_the_runs_steps(tmp_path):
    """cross_scene.fidelity reads the default run for its frozen-tangent row: adaptive_collapse
    with the run's settings, to the run's end time, takes the same steps (same count, the same
    rim half time to the last digit)."""
    from workflows.studies.cross_scene import adaptive_collapse
    from workflows.unfolding import loaded_shell

    p, st = ShellParams(**SMALL), CollapseSettings(t_end=0.3, fields_every=0)
    s = run(p, st, MPI.COMM_WORLD, tmp_path, quiet=True, modes=0, checkpoint_every=0, series_files=False)
    scene, u0, _ = loaded_shell(p)
    scene.rim_load.value = 0.0
    r = adaptive_collapse(scene, scene.residual_at, u0, st, s["t_simulated"], "fid_test_")
    assert r["steps"] == s["steps"] > 20
    assert r["relaxation_half_time"] == s["relaxation_half_time"] is not None
