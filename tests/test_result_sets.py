"""Whole result sets: a case's files appear together or not at all. Writers are killed (kill -9)
at random moments while a reader reads; the reader must always see one complete set, the old
one or the new one — never a mix, never a half-written file. Files are written 0644."""

from __future__ import annotations

import json
import os
import random
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

from parameters import ParameterError
from workflows.run import output
from workflows.run.output import ResultSet, read_csv, read_json, staging_dir, write_csv, write_json

from tests.sandbox import cli_env

REPO = Path(__file__).resolve().parent.parent
FILES = ("a.json", "b.json", "c.json", "d.json", "e.json")

# a writer that replaces the set generation after generation, pausing between its files
WRITER = r"""
import sys, time
from pathlib import Path
from workflows.run.output import ResultSet, write_json, write_csv
folder = Path(sys.argv[1]); start = int(sys.argv[2])
g = start
stop = time.time() + 60          # never outlives a test that lost track of it
while time.time() < stop:
    rs = ResultSet(folder)
    for name in {files!r}:
        write_json(rs.path / name, {{"generation": g, "pad": "x" * 20000}})
        time.sleep(0.004)
    write_csv(rs.path / "rows.csv", [{{"generation": g, "i": i}} for i in range(200)])
    rs.commit()
    g += 1
""".format(files=FILES)


def _read_set(folder: Path) -> int:
    """The generation of the set in `folder`, asserting every file is of that generation."""
    output.forget_sets()
    gens = {read_json(folder / name)["generation"] for name in FILES}
    gens |= {r["generation"] for r in read_csv(folder / "rows.csv")}
    assert len(gens) == 1, f"a mixed result set: generations {gens}"
    return gens.pop()


def _start_writer(folder: Path, start: int) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-c", WRITER, str(folder), str(start)], cwd=REPO,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def test_a_reader_sees_the_old_set_or_the_new_one_whatever_moment_the_writer_is_killed(tmp_path):
    folder = tmp_path / "case"
    rng = random.Random(12)
    last = None
    for round_ in range(5):
        writer = _start_writer(folder, 1000 * (round_ + 1))
        try:
            # the kill falls at a random moment of the writing, once there is a set (a loaded
            # machine may take seconds to start the writer)
            started = time.time()
            while not (folder / "manifest.json").exists() and time.time() < started + 60:
                time.sleep(0.01)
            deadline = time.time() + rng.uniform(0.6, 1.6)
            seen, swapped = set(), 0
            while time.time() < deadline:           # read while the writer swaps sets in and out
                if (folder / "manifest.json").exists():
                    try:
                        seen.add(_read_set(folder))
                    except ParameterError as exc:   # a set replaced between two of our reads: said, not mixed
                        assert "replaced" in str(exc)
                        swapped += 1
        finally:
            os.kill(writer.pid, signal.SIGKILL)
            writer.wait()
        gen = _read_set(folder)                  # after the kill: one complete set
        assert last is None or gen >= last
        last = gen
        assert seen, "the writer never completed a set"
    assert not list(folder.glob(".*.part"))


def test_a_killed_run_leaves_the_previous_set_whole(tmp_path):
    """A real workflow, killed at random moments while it rewrites its case."""
    out = tmp_path / "case"
    argv = [sys.executable, "-m", "workflows.snap_through", "--specimen", "B22", "--n-thickness", "1",
            "--n-meridian", "12", "--corner-refinement", "4", "--no-fields", "--quiet", "--out", str(out)]
    env = cli_env(tmp_path)
    assert subprocess.run(argv, cwd=REPO, env=env, capture_output=True).returncode == 0
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    for delay in (0.8, 1.6, 2.4):
        proc = subprocess.Popen(argv, cwd=REPO, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            time.sleep(delay)
        finally:
            proc.kill()
            proc.wait()
        now = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
        if now != before:         # the run finished its set in time: then it is whole and new
            output.forget_sets()
            assert read_json(out / "summary.json")["status"] == "complete"
            read_csv(out / "path.csv")
            before = now
    output.forget_sets()
    assert read_json(out / "summary.json")["p_cr_kPa"] > 0


def test_an_altered_file_is_refused_by_the_reader(tmp_path):
    rs = ResultSet(tmp_path / "case")
    write_csv(rs.path / "path.csv", [{"x": 1.0}])
    write_json(rs.path / "summary.json", {"x": 1.0})
    rs.commit()
    output.forget_sets()
    assert read_json(tmp_path / "case" / "summary.json") == {"x": 1.0}
    (tmp_path / "case" / "summary.json").write_text(json.dumps({"x": 2.0}))
    output.forget_sets()
    with pytest.raises(ParameterError) as info:
        read_json(tmp_path / "case" / "summary.json")
    assert "manifest" in str(info.value)


def test_a_reader_refuses_to_mix_two_sets_in_one_program(tmp_path):
    folder = tmp_path / "case"
    write_set = ("import sys; from pathlib import Path; from workflows.run.output import ResultSet, write_json\n"
                 "rs = ResultSet(Path(sys.argv[1]))\n"
                 "[write_json(rs.path / n, {'g': int(sys.argv[2])}) for n in ('a.json', 'b.json')]\n"
                 "rs.commit()")
    for g in (1, 2):
        subprocess.run([sys.executable, "-c", write_set, str(folder), str(g)], cwd=REPO, check=True)
        if g == 1:
            output.forget_sets()
            assert read_json(folder / "a.json") == {"g": 1}   # a program reads a.json of the first set …
    with pytest.raises(ParameterError, match="replaced"):
        read_json(folder / "b.json")                          # … and would now get b.json of the second
    output.forget_sets()


def test_an_interrupted_set_leaves_the_case_untouched_and_is_cleaned_up(tmp_path):
    folder = tmp_path / "case"
    rs = ResultSet(folder)
    write_json(rs.path / "a.json", {"g": 1})
    rs.commit()
    rs = ResultSet(folder)                      # a second run that never commits
    write_json(rs.path / "a.json", {"g": 2})
    rs._lock.close()                            # (as if its process had died)
    output.forget_sets()
    assert read_json(folder / "a.json") == {"g": 1}
    assert staging_dir(folder).exists()
    rs = ResultSet(folder)                      # the next run starts clean
    assert not (rs.path / "a.json").exists()


def test_results_are_written_0644_and_folders_0755(tmp_path):
    old = os.umask(0o022)
    try:
        import importlib

        importlib.reload(output)
        rs = output.ResultSet(tmp_path / "case")
        output.write_csv(rs.path / "path.csv", [{"x": 1.0}])
        output.write_json(rs.path / "summary.json", {"x": 1})
        rs.commit()
    finally:
        os.umask(old)
    for p in (tmp_path / "case").iterdir():
        mode = stat.S_IMODE(p.stat().st_mode)
        assert mode == (0o755 if p.is_dir() else 0o644), (p.name, oct(mode))
    assert stat.S_IMODE((tmp_path / "case").stat().st_mode) == 0o755


def test_docker_runs_as_the_calling_user_with_a_home_of_theirs(tmp_path):
    """container/run with docker: files in results/ are owned by whoever ran it (--user uid:gid),
    and the container is told which folders outlive it."""
    fake = tmp_path / "bin"
    fake.mkdir()
    (fake / "docker").write_text('#!/bin/sh\nif [ "$1" = image ]; then exit 0; fi\nprintf "%s\\n" "$@"\n')
    (fake / "docker").chmod(0o755)
    env = {**os.environ, "PATH": f"{fake}:{os.environ['PATH']}", "CONTAINER": "docker",
           "SOFTSHELL_CACHE": str(tmp_path / "cache")}
    r = subprocess.run([str(REPO / "container" / "run"), "true"], cwd=REPO, env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    args = r.stdout.split("\n")
    assert args[args.index("--user") + 1] == f"{os.getuid()}:{os.getgid()}"
    assert f"HOME={tmp_path / 'cache' / 'docker-home'}" in args
    assert "SOFTSHELL_CONTAINER=docker" in args and f"SOFTSHELL_PERSISTENT={REPO}" in args


def test_a_run_that_returns_with_its_set_uncommitted_fails_loudly(tmp_path, capsys):
    """The files of a set never committed stay in the hidden staging folder while readers see
    the previous set (the peer benchmark once lost its results so): run_cli says so, exit 1."""
    from workflows.run.cli import run_cli

    def main(argv):
        rs = ResultSet(tmp_path / "case", None)
        write_json(rs.path / "summary.json", {"x": 1.0})

    with pytest.raises(SystemExit) as info:
        run_cli(main, [])
    assert info.value.code == 1
    assert "never committed" in capsys.readouterr().err and not (tmp_path / "case").exists()
    output.release_open_sets()
