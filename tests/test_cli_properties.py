"""Property test (hypothesis): random command lines and parameter files fed to every CLI's
parser and validator (`plan`, which meshes, solves and writes nothing) either pass, or fail with
one ParameterError line naming a parameter — never a traceback, whatever the input."""

from __future__ import annotations

import importlib
import json
import os
import re

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from parameters import ParameterError
from scenes.dome import DomeParams
from scenes.shell import ShellParams
from tests.test_cli import CLIS          # one list of the command lines
from workflows.run import output
from workflows.unfolding import CollapseSettings

NAMED = re.compile(r"parameter '[^'\n]+' = .* is invalid; allowed: ")

numbers = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**6, 10**6),
                    st.sampled_from([0, 1, 2, -1, 1e-300, 1e300, 5e-324, 1.5, 0.4999999, 65, 22, 3.5, 2e-4, 10**400]))
texts = st.one_of(numbers.map(lambda v: repr(v) if not isinstance(v, float) else str(v)),
                  st.sampled_from(["", "abc", "B22", "B99", "1,2", "1,2,x", "0-8", "a=b", "alpha=2", "c1=20000",
                                   "nan", "-inf", "∞", "1e", "--", "x" * 300, "é", "paper", "clamped", "ogden",
                                   "mooney_rivlin", "triangle", "quadrilateral", "continuous", "sandwich", "cap",
                                   "newmark", "summary", "mesh", "fidelity", "forward"]),
                  st.text(max_size=12))
values = st.recursive(st.one_of(numbers, texts, st.booleans(), st.none()),
                      lambda inner: st.one_of(st.lists(inner, max_size=3),
                                              st.dictionaries(st.text(max_size=6), inner, max_size=3)), max_leaves=6)
FIELDS = sorted(set(DomeParams.__dataclass_fields__) | set(ShellParams.__dataclass_fields__)
                | set(CollapseSettings.__dataclass_fields__) | {"shell", "collapse", "alpha", "mu"})
param_files = st.one_of(
    st.dictionaries(st.sampled_from(FIELDS), values, max_size=4),
    st.fixed_dictionaries({"shell": st.dictionaries(st.sampled_from(FIELDS), values, max_size=3)}),
    st.fixed_dictionaries({"collapse": st.dictionaries(st.sampled_from(FIELDS), values, max_size=3),
                           "shell": values}),
    st.dictionaries(st.sampled_from(FIELDS), values, max_size=2).map(lambda d: {"energy_params": d, "energy": "ogden"}),
)


def _options(module) -> list[str]:
    parser = module.build_parser() if hasattr(module, "build_parser") else None
    names = [] if parser is None else [s for a in parser._actions for s in a.option_strings if s not in ("-h", "--help")]
    return names + ["--params", "--out", "--resume", "--specimn", "--step_max", "--t_end", "-snap_snes_monitor",
                    "-snap_snes_max_it", "-fwd_snes_rtol", "-foo_bar", "--allow-large", "fidelity", "summary"]


@st.composite
def command_lines(draw, options):
    argv = []
    for _ in range(draw(st.integers(0, 6))):
        argv.append(draw(st.sampled_from(options)))
        if draw(st.booleans()):
            argv.append(draw(texts))
    return argv


def _write(tmp, data, kind: str):
    path = tmp / f"params.{kind}"
    if kind == "json":
        path.write_text(json.dumps(data, default=str, allow_nan=True))
    elif kind == "toml":
        path.write_text("\n".join(f"{k} = {json.dumps(v, default=str)}" for k, v in data.items()
                                  if not isinstance(v, dict)))
    else:
        path.write_bytes(b"\xff\xfe" + json.dumps(data, default=str).encode())
        path = path.rename(tmp / "params.json")
    return path


@pytest.fixture(scope="module")
def sandbox(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("cli_properties")
    results = tmp / "results"
    old = output.RESULTS
    output.RESULTS = results
    yield tmp
    output.RESULTS = old
    assert not results.exists() or not any(results.rglob("*")), "a validator wrote results"


def _check(module, argv):
    try:
        module.plan(argv)
    except ParameterError as exc:
        message = str(exc)
        assert "\n" not in message and len(message) < 4000, message
        assert NAMED.search(message), message
    except SystemExit as exc:   # --help only
        assert exc.code == 0


@pytest.mark.parametrize("name", CLIS)
@settings(max_examples=int(os.environ.get('CLI_EXAMPLES', 60)), deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                  HealthCheck.too_slow])
@given(data=st.data())
def test_random_command_lines_pass_or_fail_in_one_line_naming_a_parameter(name, data, sandbox, monkeypatch):
    monkeypatch.delenv("SOFTSHELL_CONTAINER", raising=False)
    module = importlib.import_module(f"workflows.{name}")
    argv = data.draw(command_lines(_options(module)))
    argv = [str(sandbox / "out" / a.strip("/")) if i and argv[i - 1] == "--out" and a else a
            for i, a in enumerate(argv)]
    if "--params" in argv:
        i = argv.index("--params")
        path = _write(sandbox, data.draw(param_files), data.draw(st.sampled_from(["json", "toml", "binary"])))
        argv[i + 1:i + 2] = [str(path)]
    _check(module, argv)


@pytest.mark.parametrize("name", ["snap_through", "unfolding"])
@settings(max_examples=int(os.environ.get('CLI_EXAMPLES', 80)), deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_random_parameter_files_pass_or_fail_in_one_line_naming_a_parameter(name, data, sandbox, monkeypatch):
    monkeypatch.delenv("SOFTSHELL_CONTAINER", raising=False)
    module = importlib.import_module(f"workflows.{name}")
    path = _write(sandbox, data.draw(param_files), data.draw(st.sampled_from(["json", "toml"])))
    _check(module, ["--params", str(path)])

