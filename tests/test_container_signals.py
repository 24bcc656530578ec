"""container/run hands SIGTERM, SIGINT and SIGHUP to the command it runs and exits with the
command's exit code (a workflow's graceful stop: 130), in the rootfs mode and under docker.

The tests run inside the environment already, so the outside is faked by small scripts on PATH:
for the rootfs, `unshare`, `mount` and `chroot` that run the same chain of commands without the
namespace (each execs the next, as the real ones do; `mmdebstrap` "builds" an empty folder); for
docker, a client that behaves as docker's documents: without a terminal it proxies every signal
to the container, with one (`-t`) none; `docker kill --signal` signals the container, `docker
wait` prints its code."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
RUN = REPO / "container" / "run"

# the command: says its pid, then on a signal stops "gracefully" (a moment's work) with exit 130
COMMAND = r"""
import os, signal, sys, time
def stop(sig, frame):      # (os.write: the signal may come while print still holds stdout)
    os.write(1, b"stopping on %d\n" % sig); time.sleep(0.3); os.write(1, b"stopped\n"); os._exit(130)
for s in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):
    signal.signal(s, stop)
print("ready", os.getpid(), flush=True)
time.sleep(60)
sys.exit(5)
"""

FAKE_ROOTFS = {
    "id": '#!/bin/sh\necho 0\n',
    "mount": '#!/bin/sh\nexit 0\n',
    # unshare [options] -- CMD…: the command, in this same process
    "unshare": '#!/bin/bash\nwhile [ "$1" != -- ]; do shift; done\nshift\nexec "$@"\n',
    "chroot": '#!/bin/sh\nshift\nexec "$@"\n',
    "mmdebstrap": '#!/bin/sh\nexit 0\n',       # the rootfs: an empty folder, "built" at the first run
}

FAKE_DOCKER = r"""#!/bin/bash
state=$FAKE_DOCKER_STATE
case "$1" in
    image) exit 0 ;;
    kill) echo "${2#--signal=}" >> "$state/kills"; kill -s "${2#--signal=}" "$(cat "$state/$3.pid")"; exit ;;
    wait) while [ ! -s "$state/$2.rc" ]; do sleep 0.05; done; cat "$state/$2.rc"; exit 0 ;;
esac
printf '%s\n' "$@" > "$state/args"
echo $$ > "$state/client"
shift
name=anonymous tty=""
while [ $# -gt 0 ]; do
    case "$1" in --name) name=$2; shift 2 ;; -t) tty=1; shift ;; softshell:*) shift; break ;; *) shift ;; esac
done
proxy() { while [ ! -s "$state/$name.pid" ]; do sleep 0.02; done; kill -s "$1" "$(cat "$state/$name.pid")"; }
if [ -z "$tty" ]; then          # --sig-proxy, off with -t (the default handling then: the client dies)
    for s in TERM INT HUP; do trap "proxy $s" $s; done
fi
# the container: the command, its pid and (when it ends) its exit code kept by name
( "$@" & echo $! > "$state/$name.pid"; wait $!; echo $? > "$state/$name.rc.part"; mv "$state/$name.rc.part" "$state/$name.rc" ) &
while [ ! -s "$state/$name.rc" ]; do sleep 0.05; done
exit "$(cat "$state/$name.rc")"
"""


def _fakes(folder: Path, scripts: dict) -> Path:
    folder.mkdir()
    for name, text in scripts.items():
        (folder / name).write_text(text)
        (folder / name).chmod(0o755)
    return folder


def _interrupt(env: dict, sig: signal.Signals, stdin=subprocess.DEVNULL):
    """Start container/run COMMAND, send `sig` to container/run's pid once the command runs:
    (container/run's exit code, its pid, the pid the command has, its stdout, its stderr)."""
    proc = subprocess.Popen([str(RUN), sys.executable, "-c", COMMAND], cwd=REPO, env=env, stdin=stdin,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        line = proc.stdout.readline()
        assert line.startswith("ready"), line + proc.stderr.read()
        os.kill(proc.pid, sig)
        code = proc.wait(timeout=10)     # the graceful stop takes 0.3 s
    finally:
        try:            # whatever is left of what this test started (its own session)
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        out, err = proc.communicate()
    return code, proc.pid, int(line.split()[1]), out, err


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT, signal.SIGHUP], ids=lambda s: s.name)
def test_rootfs_mode_runs_the_command_as_its_own_process(sig, tmp_path):
    """In the rootfs every step execs the next: the signal sent to container/run is the command's
    own, container/run ends only once the command has stopped, with its exit code (130)."""
    env = {**os.environ, "CONTAINER": "rootfs", "SOFTSHELL_CACHE": str(tmp_path / "cache"),
           "PATH": f"{_fakes(tmp_path / 'bin', FAKE_ROOTFS)}:{os.environ['PATH']}"}
    code, run_pid, pid, out, err = _interrupt(env, sig)
    assert code == 130, err
    assert f"stopping on {int(sig)}" in out and out.rstrip().endswith("stopped"), out
    assert pid == run_pid, "the command is not container/run's own process (exec all the way down)"


@pytest.mark.parametrize("tty", [False, True], ids=["no-terminal", "terminal"])
def test_docker_mode_hands_the_signal_to_the_container_and_returns_its_code(tty, tmp_path):
    """Without a terminal container/run becomes the client (which proxies the signal); with one the
    client proxies nothing, so container/run forwards it with `docker kill` and waits."""
    state = tmp_path / "state"
    state.mkdir()
    env = {**os.environ, "CONTAINER": "docker", "SOFTSHELL_CACHE": str(tmp_path / "cache"),
           "FAKE_DOCKER_STATE": str(state),
           "PATH": f"{_fakes(tmp_path / 'bin', {'docker': FAKE_DOCKER})}:{os.environ['PATH']}"}
    if tty:
        main, term = os.openpty()
        try:
            code, run_pid, _, out, err = _interrupt(env, signal.SIGTERM, stdin=term)
        finally:
            os.close(main)
            os.close(term)
    else:
        code, run_pid, _, out, err = _interrupt(env, signal.SIGTERM)
    assert code == 130, err
    assert f"stopping on {int(signal.SIGTERM)}" in out and out.rstrip().endswith("stopped"), out
    args = (state / "args").read_text().split("\n")
    assert "--init" in args, args              # the container's PID 1 passes signals on
    assert ("-t" in args) == tty
    kills = (state / "kills").read_text().split() if (state / "kills").exists() else []
    assert kills == (["TERM"] if tty else []), kills
    if not tty:     # container/run became the client: no process of its own stays in between
        assert int((state / "client").read_text()) == run_pid

