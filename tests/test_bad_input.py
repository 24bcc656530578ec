"""Bad input through the real command-line entry points: exit code 2, one message naming the
parameter, its value and what is allowed, and nothing written under results/."""

from __future__ import annotations

import importlib
import json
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
    ("unfolding", ["--scheme", "leapfrog"], "scheme"),
    ("unfolding", ["--rho-inf", "1.5"], "rho_inf"),
    ("unfolding", ["--params", "{bad_toml}"], "params"),
    ("sphere_inflation", ["--refine", "0"], "refine"),
]


@pytest.fixture
def sandbox(tmp_path, monkeypatch):
    results = tmp_path / "results"
    monkeypatch.setenv("SOFTSHELL_RESULTS", str(results))
    (tmp_path / "bad.json").write_text('{"A": 22, "B": }')
    (tmp_path / "bad.toml").write_text("[shell\nnu = 0.3")
    import workflows.output as output

    monkeypatch.setattr(output, "RESULTS", results)
    return tmp_path, results


def _argv(argv, tmp):
    return [a.format(bad_json=tmp / "bad.json", bad_toml=tmp / "bad.toml") for a in argv]


@pytest.mark.parametrize("workflow, argv, name", CASES, ids=[f"{c[0]}:{' '.join(c[1])}" for c in CASES])
def test_bad_input_exits_2_names_the_parameter_and_writes_nothing(workflow, argv, name, sandbox, capsys):
    tmp, results = sandbox
    module = importlib.import_module(f"workflows.{workflow}")
    from workflows.cli import run_cli

    with pytest.raises(SystemExit) as info:
        run_cli(module.main, _argv(argv, tmp))
    assert info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ")
    assert f"'{name}'" in err[0] and "allowed" in err[0]
    assert not results.exists() or not any(results.rglob("*"))


@pytest.mark.parametrize("argv", [["-m", "workflows.snap_through", "--specimen", "B22", "--t", "50"],
                                  ["-m", "workflows.unfolding", "--nu", "0.7"]])
def test_the_process_exit_code_is_2(argv, tmp_path):
    env = {**os.environ, "SOFTSHELL_RESULTS": str(tmp_path / "results")}
    proc = subprocess.run([sys.executable, *argv], capture_output=True, text=True, env=env,
                          cwd=os.path.dirname(os.path.dirname(__file__)))
    assert proc.returncode == 2, proc.stderr
    assert "allowed" in proc.stderr and not (tmp_path / "results").exists()


def test_the_catalogue_is_long_enough():
    assert len(CASES) >= 15
    json.dumps(CASES)
