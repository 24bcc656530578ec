"""--resume continues only this run's own, intact checkpoint: another run's (other parameters,
energy, control, scheme, ρ …), other code's, or a damaged one (truncated, altered, latest.json
pointing at the other slot or not JSON at all) is refused with exit 2 and one line naming why."""

from __future__ import annotations

import json
import shutil

import pytest

from workflows.run import output
from workflows.run.cli import run_cli

UNFOLD = ["--n-thickness", "1", "--n-meridian", "16", "--n-support", "2", "--dt", "0.01", "--t-end", "0.6",
          "--fields-every", "0", "--quiet"]


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A finished small unfolding run (its checkpoints are kept with its result set)."""
    import os

    root = tmp_path_factory.mktemp("ckpt")
    os.environ.pop("SOFTSHELL_CONTAINER", None)
    from workflows import unfolding

    assert _cli(unfolding.main, UNFOLD + ["--out", str(root / "case")]) == 0
    return root / "case"


def _cli(main, argv) -> int:
    try:
        run_cli(main, argv)
    except SystemExit as exc:
        return exc.code
    return 0


def _resume(case, capsys, *extra):
    from workflows import unfolding

    output.forget_sets()
    code = _cli(unfolding.main, UNFOLD + list(extra) + ["--out", str(case), "--resume"])
    return code, capsys.readouterr().err.strip().splitlines()


def _copy(finished, tmp_path):
    case = tmp_path / "case"
    shutil.copytree(finished, case)
    return case, case / "checkpoints"


def test_the_run_itself_resumes(finished, tmp_path, capsys):
    case, _ = _copy(finished, tmp_path)
    code, err = _resume(case, capsys)
    assert code == 0, err


@pytest.mark.parametrize("extra, name", [(["--rho-inf", "0.5"], "collapse.rho_inf"),
                                         (["--scheme", "newmark"], "collapse.scheme"),
                                         (["--rho", "2"], "shell.rho"),
                                         (["--energy", "neo_hookean_nearly_incompressible", "--nu", "0.49"],
                                          "shell.energy")])
def test_a_checkpoint_of_other_parameters_is_refused(finished, tmp_path, capsys, extra, name):
    case, _ = _copy(finished, tmp_path)
    code, err = _resume(case, capsys, *extra)
    assert code == 2 and len(err) == 1, err
    assert err[0].startswith("error: ") and name in err[0] and "resume" in err[0]


def _truncate(ck):
    latest = json.loads((ck / "latest.json").read_text())
    slot = ck / f"slot{latest['slot']}_rank0.npz"
    slot.write_bytes(slot.read_bytes()[:200])


def _alter(ck):
    latest = json.loads((ck / "latest.json").read_text())
    slot = ck / f"slot{latest['slot']}_rank0.npz"
    data = bytearray(slot.read_bytes())
    data[len(data) // 2] ^= 0xFF
    slot.write_bytes(bytes(data))


def _other_slot(ck):
    latest = json.loads((ck / "latest.json").read_text())
    latest["slot"] = "A" if latest["slot"] == "B" else "B"
    (ck / "latest.json").write_text(json.dumps(latest))


def _not_json(ck):
    text = (ck / "latest.json").read_text()
    (ck / "latest.json").write_text(text[: len(text) // 2])


def _other_code(ck):
    ident = json.loads((ck / "identity.json").read_text())
    first = sorted(ident["code"]["files"])[0]
    ident["code"]["files"][first] = "0" * 16
    (ck / "identity.json").write_text(json.dumps(ident))


@pytest.mark.parametrize("damage, says", [(_truncate, "checksum"), (_alter, "checksum"), (_other_slot, "slot"),
                                          (_not_json, "latest.json"), (_other_code, "code changed")])
def test_a_damaged_checkpoint_is_refused(finished, tmp_path, capsys, damage, says):
    case, ck = _copy(finished, tmp_path)
    damage(ck)
    code, err = _resume(case, capsys)
    assert code == 2 and len(err) == 1, err
    assert says in err[0]
    assert (case / "timeseries.csv").read_bytes() == (finished / "timeseries.csv").read_bytes()  # untouched
