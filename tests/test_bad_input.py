"""Bad input through the real command-line entry points: exit code 2, one message naming the
parameter, its value and what is allowed, and nothing written under results/."""

from __future__ import annotations

import importlib
import os
import subprocess
import sys

import pytest

CASES = [  # (workflow, argv, the parameter the message must name)
    ("snap_through", ["--specimen", "B22", "--t", "50"], "t"),                       # t ≥ 2·min(A, B)
    ("snap_through", ["--specimen", "B22", "--theta", "190"], "theta"),              # θ_i outside (0°, 180°)
    ("snap_through", ["--specimen", "B22", "--theta", "0"], "theta"),
    ("snap_through", ["--specimen", "B22", "--theta", "95", "--ring"], "theta"),     # θ_i < θ_o (A.27)
    ("snap_through", ["--A", "10", "--B", "30", "--t", "3.5", "--theta", "65", "--ring"], "t"),  # y2 < y3 (A.27)
    ("snap_through", ["--specimen", "B22", "--mu=-48e3"], "mu"),                     # μ ≤ 0
    ("snap_through", ["--specimen", "B22", "--energy", "ogden", "--energy-param", "mu=-2e4,1e4",
                      "--energy-param", "alpha=2,3"], "mu"),                          # Ogden μ0 = Σμ_k ≤ 0
    ("snap_through", ["--specimen", "B22", "--energy", "rubber"], "energy"),         # unknown energy
    ("snap_through", ["--specimen", "B22", "--control", "riks"], "control"),         # unknown control
    ("snap_through", ["--specimen", "B22", "--step", "0"], "step"),                  # non-positive step
    ("snap_through", ["--specimen", "B22", "--step", "5", "--step-max", "1"], "step"),  # first step > step_max
    ("snap_through", ["--specimen", "B22", "--step-max", "1e-9"], "step_max"),      # below the floor step_min
    ("snap_through", ["--specimen", "B22", "--params", "{geometry}"], "A"),         # file and specimen disagree
    ("snap_through", ["--B", "1e6"], "B"),                                          # A/B: the one given is named
    ("snap_through", ["--specimen", "B26", "--ring", "--theta", "80"], "theta"),     # y2 < y3 with the ring
    ("snap_through", ["--specimen", "B22", "--n-thickness", "0"], "n_thickness"),    # non-positive count
    ("snap_through", ["--specimen", "B22", "--mu", "nan"], "mu"),                    # NaN
    ("snap_through", ["--A", "inf", "--B", "22", "--t", "3.5", "--theta", "65"], "A"),  # inf
    ("snap_through", ["--specimen", "B99"], "specimen"),
    ("snap_through", ["--params", "{bad_json}"], "params"),                          # malformed file
    ("unfolding", ["--theta-s", "3.1"], "theta_s"),                                  # Θ_s ≥ Θ_op
    ("unfolding", ["--thickness", "-0.01"], "thickness"),                            # R_O ≤ R_I
    ("unfolding", ["--nu", "0.5"], "nu"),                                            # ν ≥ 0.5, compressible
    ("unfolding", ["--dt", "-0.1"], "dt"),
    ("unfolding", ["--support", "pinned"], "support"),
    ("unfolding", ["--frames", "-1"], "frames"),                                     # 0 (none) or 2…10000
    ("unfolding", ["--frames", "1"], "frames"),
    ("unfolding", ["--scheme", "leapfrog"], "scheme"),
    ("unfolding", ["--rho-inf", "1.5"], "rho_inf"),
    ("unfolding", ["--nu", "nan"], "nu"),                                            # NaN: its range is stated
    ("unfolding", ["--rho-inf", "nan"], "rho_inf"),
    ("unfolding", ["--fields-every", "-1"], "fields_every"),                         # an integer, its range
    ("unfolding", ["--params", "{bad_toml}"], "params"),
    # the collapse's settings that conflict or that the run would ignore: refused by plan() (UNFOLDING_PLAN_REFUSALS)
    ("unfolding", ["--scheme", "backward_euler"], "scheme"),                         # adaptive: no error estimate
    ("unfolding", ["--error-norm", "l2"], "error_norm"),
    ("unfolding", ["--dt", "0.02", "--tol", "1e-4"], "tol"),
    ("unfolding", ["--dt", "0.02", "--dt-initial", "0.01"], "dt_initial"),
    ("unfolding", ["--dt", "0.02", "--error-norm", "mass"], "error_norm"),
    ("unfolding", ["--scheme", "newmark", "--rho-inf", "0.5"], "rho_inf"),
    ("unfolding", ["--scheme", "backward_euler", "--dt", "0.02", "--rho-inf", "0.5"], "rho_inf"),
    ("unfolding", ["--dt", "0.01", "--t-end", "0.005"], "dt"),                       # a step longer than the run
    ("unfolding", ["--dt-initial", "10", "--t-end", "1"], "dt_initial"),
    ("sphere_inflation", ["--refine", "0"], "refine"),
    # numbers that overflow or underflow what the scene can represent
    ("snap_through", ["--specimen", "B22", "--mu", "1e-300"], "mu"),
    ("snap_through", ["--specimen", "B22", "--mu", "1e300"], "mu"),
    ("unfolding", ["--dt", "1e300"], "dt"),
    ("unfolding", ["--dt", "1e-300"], "dt"),                                          # 6e301 steps: the budget
    ("snap_through", ["--params", "{bigint}"], "n_thickness"),                       # 10**400 elements
    # scalars for lists and lists for scalars, conflicting names, wrong nested types
    ("snap_through", ["--specimen", "B22", "--energy", "mooney_rivlin", "--energy-param", "c1=20000"], "c1"),
    ("snap_through", ["--specimen", "B22", "--energy-param", "mu=3"], "mu"),
    ("snap_through", ["--params", "{list_for_scalar}"], "mu"),
    ("snap_through", ["--params", "{energy_params_number}"], "energy_params"),
    ("snap_through", ["--params", "{ring_text}"], "ring"),
    ("snap_through", ["--params", "{table_for_number}"], "A"),
    ("snap_through", ["--params", "{unknown_key}"], "specimn"),
    ("snap_through", ["--specimen", "B22", "--energy", "ogden", "--energy-param", "alpha=2,x"], "alpha"),
    ("snap_through", ["--specimen", "B22", "--energy-param", "alpha=1", "--energy-param", "alpha=2"],
     "energy-param alpha"),
    ("unfolding", ["--params", "{flat_unfolding}"], "params: nu"),                   # no [shell] table: refused
    ("unfolding", ["--params", "{shell_number}"], "params: shell"),
    ("unfolding", ["--params", "{unknown_shell_key}"], "shell.nue"),
    ("unfolding", ["--energy", "neo_hookean_incompressible"], "energy"),
    ("unfolding", ["--energy-param", "nu=0.3"], "energy_params.nu"),
    ("sphere_inflation", ["--refine", "1.5"], "refine"),
    # the closed-form verification takes the law of its closed form only (gent ran, and its
    # difference from the neo-Hookean closed form was reported as the error)
    ("sphere_inflation", ["--energy", "gent"], "energy"),
    ("sphere_inflation", ["--energy", "my_law", "--energy-param", "mu=1", "--energy-param", "c=0.2"], "energy"),
    ("sphere_inflation", ["--energy-param", "mu=1"], "energy-param"),
    ("snap_through", ["--specimen", "B22", "--n-thickness", "1.5"], "n_thickness"),
    # files that are not parameter files
    ("snap_through", ["--params", "{binary}"], "params"),
    ("snap_through", ["--params", "{huge}"], "params"),
    ("snap_through", ["--params", "{deep}"], "params"),
    ("snap_through", ["--params", "{missing}"], "params"),
    # outputs that cannot be written
    ("snap_through", ["--specimen", "B22", "--out", "{a_file}"], "out"),
    ("snap_through", ["--specimen", "B22", "--out", "/proc/softshell"], "out"),
    ("snap_through", ["--specimen", "B22", "--out", ""], "out"),
    ("snap_through", ["--specimen", "B22", "--out", "{a_file}/below"], "out"),
    ("snap_through", ["--specimen", "B22", "--resume", "--out", "{empty_dir}"], "resume"),
    # combinations that conflict, empty ranges, work over the budget
    ("snap_through", ["--specimen", "B22", "--ring-support", "sandwich"], "ring_support"),
    ("snap_through", ["--specimen", "B22", "--psi", "2", "--control", "pressure"], "psi"),
    ("snap_through", ["--specimen", "B22", "--psi", "1e200"], "psi"),                 # ψ² overflowed in the metric
    ("snap_through", ["--specimen", "B22", "--psi", "1e300"], "psi"),
    ("snap_through", ["--specimen", "B22", "--grading", "1.5"], "grading"),
    ("snap_through", ["--specimen", "B22", "--energy", "neo_hookean_nearly_incompressible",
                      "--pressure-element", "continuous"], "pressure_element"),
    ("snap_through", ["--specimen", "B22", "--degree", "3"], "degree"),
    ("snap_through", ["--A", "1e9", "--B", "22", "--t", "3.5", "--theta", "65"], "A"),
    ("snap_through", ["--specimen", "B22", "--t", "0.01"], "mesh"),                   # 450 k dofs
    ("snap_through", ["--specimen", "B22", "--max-steps", "1e6"], "max_steps"),
    ("unfolding", ["--n-meridian", "100000"], "mesh"),
    ("unfolding", ["--bump", "0.5", "--grading", "1.5"], "bump"),
    ("studies.dome_3d", ["--h", "0.6"], "h"),
    ("models.paper", ["--n-theta", "100000"], "n_theta"),
    # mistyped options and PETSc options under no documented prefix
    ("snap_through", ["--specimn", "B18"], "specimn"),
    ("unfolding", ["--t_end", "3"], "t_end"),
    ("snap_through", ["--specimen", "B22", "-snp_snes_monitor"], "-snp_snes_monitor"),
    ("studies.snap_through", ["summary", "--name", "../x.csv"], "name"),
    ("studies.harmonic_stability", ["--harmonics", "0-99"], "harmonics"),
    ("studies.pcr_methods", ["--specimens", "B22,B22"], "specimens"),
    ("benchmarks.peer_benchmark", ["--h", "0"], "h"),
    ("benchmarks.peer_benchmark", ["--newton", "1"], "newton"),
    ("benchmarks.figures_wall", ["--times", "no/such/make-steps.times"], "times"),
]


FILES = {  # name: (file name, content)
    "bad_json": ("bad.json", '{"A": 22, "B": }'),
    "bad_toml": ("bad.toml", "[shell\nnu = 0.3"),
    "bigint": ("bigint.json", '{"n_thickness": ' + "9" * 400 + "}"),
    "list_for_scalar": ("list.json", '{"specimen_ignored": 0}'.replace('"specimen_ignored": 0', '"mu": [48000, 1]')),
    "energy_params_number": ("ep.json", '{"energy_params": 3}'),
    "ring_text": ("ring.json", '{"ring": "yes"}'),
    "table_for_number": ("table.toml", "[A]\nx = 1"),
    "unknown_key": ("unknown.json", '{"specimn": "B18"}'),
    "flat_unfolding": ("flat.json", '{"nu": 0.3}'),
    "shell_number": ("shell.json", '{"shell": 3}'),
    "unknown_shell_key": ("shellkey.toml", "[shell]\nnue = 0.3"),
    "binary": ("binary.json", b"\xff\xfe\x00\x01{}"),
    "huge": ("huge.json", '{"A": "' + "x" * 1_200_000 + '"}'),
    "deep": ("deep.json", "[" * 100_000 + "]" * 100_000),
    "missing": ("missing.json", None),
    "a_file": ("a_file", "not a folder"),
    "empty_dir": ("empty_dir", "<dir>"),
    "u4": ("u4.toml", '[shell]\nenergy = "mooney_rivlin_nearly_incompressible"\nenergy_params = { c1 = 0.8, c2 = 0.2 }\n'),
    "u_mu": ("u_mu.toml", "[shell]\nenergy_params = { mu = 2.0 }\n"),
    "d4": ("d4.toml", 'energy = "mooney_rivlin"\nenergy_params = { c1 = 0.8, c2 = 0.2 }\n'),
    "d_mu": ("d_mu.toml", "energy_params = { mu = 2.0 }\n"),
    "geometry": ("geometry.json", '{"A": 30, "theta": 65}'),
    "fields_every_nan": ("fields_every_nan.toml", "[collapse]\nfields_every = nan\n"),
    "dt_fixed": ("dt_fixed.toml", "[collapse]\ndt = 0.01\n"),
    "t_end_short": ("t_end_short.toml", "[collapse]\nt_end = 0.005\n"),
    "step_max_tiny": ("step_max_tiny.json", '{"step_max": 1e-9}'),
    "same_geometry": ("same_geometry.toml", "A = 22\nB = 22.0\ntheta = 65\nmu = 40e3\n"),
}


@pytest.fixture
def sandbox(tmp_path, monkeypatch):
    results = tmp_path / "results"
    monkeypatch.setenv("SOFTSHELL_RESULTS", str(results))
    monkeypatch.delenv("SOFTSHELL_CONTAINER", raising=False)
    for name, content in FILES.values():
        if content == "<dir>":
            (tmp_path / name).mkdir()
        elif isinstance(content, bytes):
            (tmp_path / name).write_bytes(content)
        elif content is not None:
            (tmp_path / name).write_text(content)
    import workflows.run.output as output

    monkeypatch.setattr(output, "RESULTS", results)
    return tmp_path, results


def _argv(argv, tmp):
    return [a.format(**{key: tmp / name for key, (name, _) in FILES.items()}) for a in argv]


@pytest.mark.parametrize("workflow, argv, name", CASES, ids=[f"{c[0]}:{' '.join(c[1])}" for c in CASES])
def test_bad_input_exits_2_names_the_parameter_and_writes_nothing(workflow, argv, name, sandbox, capsys):
    tmp, results = sandbox
    module = importlib.import_module(f"workflows.{workflow}")
    from workflows.run.cli import run_cli

    with pytest.raises(SystemExit) as info:
        run_cli(module.main, _argv(argv, tmp))
    assert info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and len(err[0]) < 2000
    assert f"parameter '{name}'" in err[0] and "allowed" in err[0]
    assert not results.exists() or not any(results.rglob("*"))


@pytest.mark.parametrize("argv", [["-m", "workflows.snap_through", "--specimen", "B22", "--t", "50"],
                                  ["-m", "workflows.unfolding", "--nu", "0.7"]])
def test_the_process_exit_code_is_2(argv, tmp_path):
    env = {**os.environ, "SOFTSHELL_RESULTS": str(tmp_path / "results")}
    proc = subprocess.run([sys.executable, *argv], capture_output=True, text=True, env=env,
                          cwd=os.path.dirname(os.path.dirname(__file__)))
    assert proc.returncode == 2, proc.stderr
    assert "allowed" in proc.stderr and not (tmp_path / "results").exists()


def test_an_output_that_would_vanish_with_the_container_is_refused(tmp_path, monkeypatch, capsys):
    """Inside container/run's rootfs /tmp is a private tmpfs and ~ is /root in the cached rootfs:
    an --out there would be gone (or buried in the cache) when the command ends."""
    from workflows import snap_through
    from workflows.run.cli import run_cli

    monkeypatch.setenv("SOFTSHELL_CONTAINER", "rootfs")
    monkeypatch.setenv("SOFTSHELL_PERSISTENT", str(tmp_path / "repo"))
    for out in (str(tmp_path / "elsewhere"), "/tmp/x", "~/x"):
        with pytest.raises(SystemExit) as info:
            run_cli(snap_through.main, ["--specimen", "B22", "--out", out])
        assert info.value.code == 2
        err = capsys.readouterr().err
        assert "parameter 'out'" in err and "vanishes" in err


NONE_NH = "none: 'neo_hookean' takes its modulus mu from the scene's shear modulus (--mu-r) and nu from --nu"
NONE_NHI = "none: 'neo_hookean_incompressible' takes its modulus mu from the scene's shear modulus (--mu)"
ENERGY_REFUSALS = [  # (module, argv, the whole error line): an energy parameter the law lacks or the scene sets
    ("workflows.unfolding", ["--energy-param", "c2=0.2", "--t-end", "0.1"],
     f"error: parameter 'c2' = 0.2 is invalid; allowed: {NONE_NH}"),
    ("examples.bulge", ["--energy-param", "c1=0.8"], f"error: parameter 'c1' = 0.8 is invalid; allowed: {NONE_NHI}"),
    ("workflows.snap_through", ["--specimen", "B22", "--energy-param", "c1=0.8"],
     f"error: parameter 'c1' = 0.8 is invalid; allowed: {NONE_NHI}"),
    # from a parameter file: the file is named in front (a file's energy_params for another energy
    # than the command line's are not taken at all: test_…_only_if_it_is_the_file_s)
    ("workflows.unfolding", ["--params", "{u_mu}"],
     "error: parameter file {u_mu}, neo_hookean: parameter 'mu' = 2.0 is invalid; allowed: not given: the scene's "
     "shear modulus sets it (mu = 1 from --mu-r)"),
    ("workflows.snap_through", ["--params", "{d4}", "--specimen", "B22", "--energy", "mooney_rivlin",
                                "--energy-param", "c3=1"],
     "error: parameter 'c3' = 1.0 is invalid; allowed: a parameter of 'mooney_rivlin': c1, c2"),
    # the command line's c1 overrides the file's; the scene's own mu is not the file's energy parameter
    ("workflows.unfolding", ["--params", "{u4}", "--energy", "neo_hookean", "--energy-param", "c1=0.5"],
     f"error: parameter 'c1' = 0.5 is invalid; allowed: {NONE_NH}"),
    ("workflows.snap_through", ["--params", "{d_mu}", "--specimen", "B22", "--mu", "0.5"],
     "error: snap_through: parameter 'mu' = 0.5 is invalid; allowed: a finite number in [1, 1e+10]"),
]


@pytest.mark.parametrize("module, argv, line", ENERGY_REFUSALS, ids=[f"{c[0]}:{' '.join(c[1])}" for c in ENERGY_REFUSALS])
def test_an_energy_parameter_the_user_may_not_give_is_refused_with_what_they_may(module, argv, line, sandbox,
                                                                                    capsys):
    """The refusal lists only the parameters the user may give in that scene (none here: the
    scene's shear modulus sets the law's one modulus, the shell's --nu its nu), and names the
    parameter file an energy parameter came from."""
    tmp, results = sandbox
    from workflows.run.cli import run_cli

    with pytest.raises(SystemExit) as info:
        run_cli(importlib.import_module(module).main, _argv(argv, tmp))
    assert info.value.code == 2
    assert capsys.readouterr().err.strip().splitlines() == _argv([line], tmp)
    assert not results.exists() or not any(results.rglob("*"))


def test_the_catalogue_is_long_enough():
    assert len(CASES) >= 70
    assert len({(c[0], tuple(c[1])) for c in CASES}) == len(CASES)


# (argv, the parameter named, a piece of what the message must say is allowed): settings of the
# collapse that the stepper used to refuse only inside run() (after the result set's .partial
# folder existed), and settings the run ignores (each would have made a case folder of its own
# with the numbers of the run without it)
UNFOLDING_PLAN_REFUSALS = [
    (["--scheme", "backward_euler"], "scheme", "--dt"),                     # a fixed step makes it valid
    (["--error-norm", "l2"], "error_norm", "one of max, mass"),
    (["--dt", "0.02", "--tol", "1e-4"], "tol", "fixed step"),
    (["--dt", "0.02", "--dt-initial", "0.01"], "dt_initial", "a fixed step has no initial adaptive step"),
    (["--dt", "0.02", "--error-norm", "mass"], "error_norm", "a fixed step has no error control"),
    (["--scheme", "newmark", "--rho-inf", "0.5"], "rho_inf", "only generalized_alpha"),
    (["--scheme", "backward_euler", "--dt", "0.02", "--rho-inf", "0.9"], "rho_inf", "only generalized_alpha"),
    # a step longer than the run: the stepper went past t_end (to 0.01; to 1.0045 after 10 rejections)
    (["--dt", "0.01", "--t-end", "0.005"], "dt", "dt <= t_end = 0.005"),
    (["--dt-initial", "10", "--t-end", "1"], "dt_initial", "dt_initial <= t_end = 1"),
    (["--t-end", "0.0005"], "t_end", "t_end >= dt_initial = 0.001"),                  # the default first step
    (["--params", "{dt_fixed}", "--t-end", "0.005"], "t_end", "t_end >= dt = 0.01"),   # the one given is named
    (["--params", "{t_end_short}", "--dt", "0.01"], "dt", "dt <= t_end = 0.005"),
]


@pytest.mark.parametrize("argv, name, allowed", UNFOLDING_PLAN_REFUSALS,
                         ids=[" ".join(c[0]) for c in UNFOLDING_PLAN_REFUSALS])
def test_the_unfoldings_conflicting_or_ignored_settings_are_refused_by_plan(argv, name, allowed, sandbox):
    from parameters import ParameterError
    from workflows.unfolding import plan

    tmp, results = sandbox
    with pytest.raises(ParameterError) as info:
        plan(_argv(argv, tmp))
    assert info.value.name == name and allowed in info.value.allowed, str(info.value)
    assert not results.exists()            # no case folder, no .partial: nothing was written


@pytest.mark.parametrize("argv, same_as", [
    (["--scheme", "newmark", "--rho-inf", "0.8"], ["--scheme", "newmark"]),          # ρ∞ at its default
    (["--dt", "0.02", "--dt-initial", "0.001", "--error-norm", "max"], ["--dt", "0.02"]),
    (["--scheme", "backward_euler", "--dt", "0.02"], None),                          # a fixed step: every scheme
    (["--error-norm", "mass"], None),
    (["--scheme", "newmark"], None),
    (["--dt", "0.01", "--t-end", "0.01"], None),                                    # one step: the whole run
    (["--dt-initial", "0.5", "--t-end", "0.5"], None),
])
def test_the_unfoldings_settings_at_their_defaults_are_accepted(argv, same_as, sandbox):
    """A setting the run ignores is refused only when it differs from its default: given at its
    default it is the run without it (the same identity, the same folder)."""
    from workflows.unfolding import plan

    p = plan(argv)
    if same_as is not None:
        assert p.identity == plan(same_as).identity and p.folder == plan(same_as).folder


def test_the_unfoldings_canonical_and_study_settings_still_construct(sandbox):
    """The refusals move no default: the canonical cases plan with their committed identities
    (test_run_identity checks their fingerprints against results/), and every collapse setting a
    study or benchmark builds is accepted."""
    from workflows.run.cases import CANONICAL
    from workflows.studies.unfolding import PREVIOUS_DEFAULT, _history, _refinements
    from workflows.unfolding import CollapseSettings, plan

    for case, argv in CANONICAL["unfolding"][1].items():
        assert plan(argv).folder.canonical, case
    for _, _, collapse in _refinements() + _history():
        CollapseSettings(fields_every=0, **collapse)
    CollapseSettings(fields_every=0, **PREVIOUS_DEFAULT[1])
    CollapseSettings(fields_every=0, dt=0.02, t_end=0.04)                           # the peer benchmark's
    CollapseSettings(fields_every=0, reuse_tangent=False)                           # the fidelity study's


# (argv, the parameter named, pieces of what the message says is allowed): Scene S's command lines
# that plan() used to take (a clamped step, a specimen silently overriding a file) or refused
# naming a parameter the user did not give (the default A for --B, the specimen's t for --theta)
SNAP_PLAN_REFUSALS = [
    (["--specimen", "B22", "--step", "5", "--step-max", "1"], "step", ["step <= step_max = 1"]),
    # step_max below the step controller's floor step_min (the default first step, capped at it,
    # used to lower the floor with it: 400 steps of 1e-9); the one given is named
    (["--specimen", "B22", "--step-max", "1e-9"], "step_max", ["a finite number >= step_min = 0.0001"]),
    (["--specimen", "B22", "--step-max", "5e-5"], "step_max", ["a finite number >= step_min = 0.0001"]),
    (["--specimen", "B22", "--params", "{step_max_tiny}", "--step", "1e-3"], "step", ["step <= step_max = 1e-09"]),
    (["--specimen", "B22", "--params", "{geometry}"], "A",
     ["the parameter file {geometry} sets A = 30", "--specimen B22 sets A = 22.0", "--A"]),
    (["--B", "1e6"], "B", ["1/50 <= A/B <= 50", "A/B = 22 mm / 1e+06 mm = 2.2e-05", "B in [0.44, 1100] mm"]),
    (["--specimen", "B22", "--B", "1e6"], "B", ["B in [0.44, 1100] mm"]),
    (["--params", "{geometry}", "--B", "1e6"], "B", ["A/B = 30 mm / 1e+06 mm"]),
    (["--A", "1e6"], "A", ["A in [0.44, 1100] mm"]),
    (["--specimen", "B26", "--ring", "--theta", "80"], "theta",
     ["y2 < y3", "with the ring, 18.12° < theta < 78.83° for A = 22, B = 26, t = 3.5"]),
    (["--A", "10", "--B", "30", "--t", "3.5", "--theta", "65", "--ring"], "t", ["y2 < y3"]),   # all four given
    # the thickness rule and the base plane's: the axis given, not the default t or theta
    (["--B", "1"], "B", ["t < 2·min(A, B)", "min(A, B) in (1.75, 35000] mm"]),
    (["--A", "1.5"], "A", ["min(A, B) = 1.5 mm"]),
    (["--t", "50"], "t", ["a thickness in [1e-4·min(A, B), 2·min(A, B)) = [0.0022, 44)"]),
    (["--B", "3"], "B", ["theta = 65° is an opening angle whose base plane cuts the inner surface",
                         "86.42° < theta < 93.58°"]),
    (["--theta", "170"], "theta", ["base plane cuts the inner surface: 23.01° < theta < 157°"]),
]


@pytest.mark.parametrize("argv, name, allowed", SNAP_PLAN_REFUSALS, ids=[" ".join(c[0]) for c in SNAP_PLAN_REFUSALS])
def test_snap_through_refuses_by_plan_naming_the_parameter_given(argv, name, allowed, sandbox):
    from parameters import ParameterError
    from workflows.snap_through import plan

    tmp, results = sandbox
    with pytest.raises(ParameterError) as info:
        plan(_argv(argv, tmp))
    assert info.value.name == name, str(info.value)
    for piece in _argv(allowed, tmp):
        assert piece in info.value.allowed, str(info.value)
    assert not results.exists()


@pytest.mark.parametrize("argv, step, A", [
    (["--specimen", "B22", "--step-max", "0.2"], 0.2, 22.0),          # the default first step is capped
    (["--specimen", "B22", "--step", "0.1", "--step-max", "0.2"], 0.1, 22.0),
    (["--specimen", "B22", "--step-max", "1e-4"], 1e-4, 22.0),        # at the floor
    (["--specimen", "B22", "--step", "1e-5", "--step-max", "1e-5"], 1e-5, 22.0),  # a first step that small lowers it
    (["--specimen", "B22", "--params", "{same_geometry}"], 0.5, 22.0),  # the file agrees with the specimen
    (["--specimen", "B22", "--params", "{geometry}", "--A", "25"], 0.5, 25.0),   # --A overrides both
    (["--ring", "--theta", "80"], 0.5, 22.0),                         # A = B = 22: the ring fits below 90°
])
def test_snap_through_takes_what_is_consistent(argv, step, A, sandbox):
    from workflows.snap_through import plan

    tmp, _ = sandbox
    params = plan(_argv(argv, tmp)).params
    assert params.continuation().step == step and params.A == A


def test_a_coupled_refusal_survives_pickling_with_its_terms():
    """It is broadcast between ranks as any ParameterError."""
    import pickle

    from parameters import CoupledParameterError
    from scenes.dome import DomeParams

    with pytest.raises(CoupledParameterError) as info:
        DomeParams(B=1e6)
    err = pickle.loads(pickle.dumps(info.value))
    assert str(err) == str(info.value) and err.naming("B").name == "B"


@pytest.mark.parametrize("argv, energy, energy_params", [
    ([], "gent", {"Jm": 50.0}),
    (["--energy", "gent"], "gent", {"Jm": 50.0}),                       # the file's energy: its parameters kept
    (["--energy", "neo_hookean_incompressible"], "neo_hookean_incompressible", {}),   # another: not the file's
    (["--energy", "gent", "--energy-param", "Jm=20"], "gent", {"Jm": 20.0}),
])
def test_an_energy_on_the_command_line_takes_the_file_s_energy_params_only_if_it_is_the_file_s(
        argv, energy, energy_params, sandbox):
    from workflows.snap_through import plan

    tmp, _ = sandbox
    (tmp / "gent.json").write_text('{"energy": "gent", "energy_params": {"Jm": 50}}')
    params = plan(["--params", str(tmp / "gent.json"), *argv]).params
    assert params.energy == energy and params.energy_params == energy_params


def test_the_unfolding_s_energy_on_the_command_line_takes_the_file_s_energy_params_only_if_it_is_the_file_s(
        sandbox):
    from workflows.unfolding import plan

    tmp, _ = sandbox
    (tmp / "gent.json").write_text('{"shell": {"energy": "gent_nearly_incompressible", "energy_params": {"Jm": 50}}}')
    kept = plan(["--params", str(tmp / "gent.json")]).params
    other = plan(["--params", str(tmp / "gent.json"), "--energy", "neo_hookean"]).params
    assert kept.energy_params == {"Jm": 50.0}
    assert other.energy == "neo_hookean" and other.energy_params == {}


@pytest.mark.parametrize("psi, ok", [("1e200", False), ("1e300", False), ("1000001", False), ("1e6", True),
                                     ("0", True), ("2", True)])
def test_psi_has_a_documented_upper_bound(psi, ok, sandbox):
    """ψ, the displacement's weight in the arc length, is at most PSI_MAX = 1e6 (beyond it the
    load and response no longer count in Δs²; at 1e200 ψ² overflowed after the result set existed)."""
    from parameters import ParameterError
    from solvers.continuation.settings import PSI_MAX
    from workflows.snap_through import build_parser, plan

    _, results = sandbox
    action = next(a for a in build_parser()._actions if "--psi" in a.option_strings)
    assert PSI_MAX == 1e6 and "(0 to 1e+06)" in action.help
    if ok:
        assert plan(["--specimen", "B22", "--psi", psi]).params.continuation().psi == float(psi)
    else:
        with pytest.raises(ParameterError) as info:
            plan(["--specimen", "B22", "--psi", psi])
        assert info.value.name == "psi" and info.value.allowed == "a finite number in [0, 1e+06]"
    assert not results.exists()


def test_continuation_settings_refuse_a_step_max_below_step_min_naming_step_max():
    """An empty step range is refused at its ends (step_max, step_min), not as a first step
    outside `step_min = 0.0001 <= step <= step_max = 1e-09`."""
    from parameters import CoupledParameterError
    from solvers.continuation import ContinuationSettings

    with pytest.raises(CoupledParameterError) as info:
        ContinuationSettings(step=1e-9, step_max=1e-9)
    assert info.value.name == "step_max" and "step_max >= 0.0001" in info.value.allowed
    assert info.value.naming("step_min").allowed.endswith("step_min <= 1e-09")
    ContinuationSettings(step=1e-4, step_max=1e-4, step_min=1e-4)      # a one-point range is one


# the refusal of a NaN, an infinity or an integer out of range states the whole allowed set, not
# only "a finite number" (a NaN used to be refused by its kind before its range was checked)
FULL_SET_REFUSALS = [
    ("workflows.unfolding", ["--nu", "nan"], "unfolding: parameter 'nu' = nan is invalid; allowed: "
                                             "a finite number in (0, 0.5)"),
    ("workflows.unfolding", ["--nu", "inf"], "unfolding: parameter 'nu' = inf is invalid; allowed: "
                                             "a finite number in (0, 0.5)"),
    ("workflows.unfolding", ["--rho-inf", "nan"], "unfolding: parameter 'rho_inf' = nan is invalid; allowed: "
                                                  "a finite number in [0, 1]"),
    ("workflows.unfolding", ["--fields-every", "-1"], "unfolding: parameter 'fields_every' = -1 is invalid; "
                                                      "allowed: an integer in [0, 1000000000]"),
    ("workflows.unfolding", ["--params", "{fields_every_nan}"], "unfolding: parameter 'fields_every' = nan is "
                                                                "invalid; allowed: an integer in [0, 1000000000]"),
    ("workflows.unfolding", ["--t-end", "inf"], "unfolding: parameter 't_end' = inf is invalid; allowed: "
                                                "a finite number in (0, 60]"),
    ("workflows.snap_through", ["--specimen", "B22", "--mu", "nan"], "snap_through: parameter 'mu' = nan is "
                                                                     "invalid; allowed: a finite number in [1, 1e+10]"),
    ("workflows.sphere_inflation", ["--ratio", "nan"], "sphere_inflation: parameter 'ratio' = nan is invalid; "
                                                       "allowed: a finite number in (0, 1)"),
]


@pytest.mark.parametrize("module, argv, line", FULL_SET_REFUSALS, ids=[" ".join(c[1]) for c in FULL_SET_REFUSALS])
def test_a_refusal_states_the_whole_allowed_set(module, argv, line, sandbox, capsys):
    tmp, results = sandbox
    from workflows.run.cli import run_cli

    with pytest.raises(SystemExit) as info:
        run_cli(importlib.import_module(module).main, _argv(argv, tmp))
    assert info.value.code == 2
    assert capsys.readouterr().err.strip().splitlines() == ["error: " + line]
    assert not results.exists() or not any(results.rglob("*"))


def _numeric_fields():
    import dataclasses

    from parameters.fields import _kind
    from scenes.dome import DomeParams
    from scenes.shell import ShellParams
    from scenes.sphere import InflationParams
    from workflows.unfolding import CollapseSettings

    return [(cls, f.name) for cls in (DomeParams, ShellParams, InflationParams, CollapseSettings)
            for f in dataclasses.fields(cls) if _kind(f.type)[0] in ("float", "int")]


@pytest.mark.parametrize("value", [float("nan"), float("inf"), float("-inf")])
def test_every_numeric_field_refuses_a_non_finite_value_with_its_range(value):
    """Each number of the scenes' and the collapse's parameters: a NaN or an infinity is refused
    by that field's own check (its name, its range), never only as "a finite number"."""
    from parameters import ParameterError

    for cls, name in _numeric_fields():
        with pytest.raises(ParameterError) as info:
            cls(**{name: value})
        assert info.value.name == name, (cls.__name__, name, str(info.value))
        assert info.value.allowed not in ("a finite number", "a finite number or none",
                                          "an integer of at most 2**53"), (cls.__name__, name, str(info.value))


def test_a_non_finite_number_no_range_check_refuses_is_refused_after_them():
    """checked_fields leaves a NaN to the range checks of its block; one they do not look at is
    refused after the block, as its kind ("a finite number"), so none is ever accepted."""
    from dataclasses import dataclass

    from parameters import ParameterError, Range, check, checked_fields

    @dataclass(frozen=True)
    class Two:
        checked: float = 1.0
        unchecked: float | None = None
        count: int = 3

        def __post_init__(self):
            with checked_fields(self, "two"):
                check("checked", self.checked, Range.positive(), "two")

    with pytest.raises(ParameterError, match=r"'checked' = nan is invalid; allowed: a finite number > 0$"):
        Two(checked=float("nan"))
    with pytest.raises(ParameterError, match=r"'unchecked' = inf is invalid; allowed: a finite number or none$"):
        Two(unchecked=float("inf"))
    with pytest.raises(ParameterError, match=r"'count' = nan is invalid; allowed: an integer of at most 2\*\*53$"):
        Two(count=float("nan"))
    with pytest.raises(ParameterError, match=r"'checked' = 'x' is invalid; allowed: a finite number$"):
        Two(checked="x")                                   # the kinds are still checked first
    assert Two(count=2.0).count == 2 and type(Two(count=2.0).count) is int and Two(unchecked=2).unchecked == 2.0


@pytest.mark.parametrize("argv, refused, says", [
    # no t_end: the run ends at its collapse event, unknown before it, so the budget counts to
    # t_max, and says that this is an upper bound and what bounds it
    (["--dt", "1e-4"], True, ["to t_max = 60: an upper bound", "collapse event", "with --t-end T the estimate is "
                                                                                 "to T", "about 600,000",
                              "--allow-large"]),
    (["--tol", "1e-9"], True, ["to t_max = 60: an upper bound", "about 510,000"]),
    (["--dt", "1e-4", "--t-end", "20"], True, ["(over dt, to t_end = 20)", "about 200,000"]),   # t_end: the span
    (["--dt", "1e-4", "--t-end", "9"], False, []),                                  # 90,000 steps: within it
    (["--dt", "1e-4", "--allow-large"], False, []),
])
def test_the_unfoldings_step_budget_counts_to_t_end_else_says_t_max_is_an_upper_bound(argv, refused, says,
                                                                                        sandbox):
    from parameters import ParameterError
    from workflows.unfolding import plan

    _, results = sandbox
    if not refused:
        plan(argv)
    else:
        with pytest.raises(ParameterError) as info:
            plan(argv)
        for piece in says:
            assert piece in info.value.allowed, str(info.value)
    assert not results.exists()


def test_the_sphere_inflation_takes_only_the_law_of_its_closed_form(sandbox, capsys):
    """The verification compares with the incompressible neo-Hookean sphere's closed form (and
    steps the load to its pressure maximum): another law is refused, and --help lists no other
    law and no --energy-param, which it used to while refusing --energy-param as unknown."""
    from parameters import ParameterError
    from scenes.sphere import InflationParams
    from workflows import sphere_inflation
    from workflows.run.cli import run_cli

    for name in ("gent", "mooney_rivlin", "ogden"):
        with pytest.raises(ParameterError) as info:
            InflationParams(energy=name)
        assert info.value.name == "energy" and info.value.allowed.startswith("neo_hookean_incompressible (")
        assert "workflows.snap_through --energy NAME --energy-param" in info.value.allowed
    assert InflationParams(energy="neo_hookean_incompressible") == InflationParams()
    with pytest.raises(SystemExit):
        run_cli(sphere_inflation.main, ["--help"])
    text = capsys.readouterr().out
    assert "[--energy-param" not in text and "\n  --energy-param" not in text       # not an option it offers
    assert "gent:" not in text and "ogden:" not in text and "strain energy: neo_hookean_incompressible" in text
    with pytest.raises(ParameterError) as info:
        sphere_inflation.plan(["--energy-param", "mu=1"])
    assert info.value.name == "energy-param" and info.value.allowed.startswith("none: ")
