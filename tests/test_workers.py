"""Worker processes never outlive their command: kill -9, SIGTERM, Ctrl-C or a crash."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mwnav.experiments.workers import worker_pool

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.skipif(
    not Path("/proc/self/stat").exists(), reason="finds child processes through Linux's /proc"
)


def _stat(pid: int) -> list[str] | None:
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return text[text.rindex(")") + 2 :].split()  # state, ppid, ... (the name may hold spaces)


def _children(pid: int) -> set[int]:
    found = set()
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit() and (fields := _stat(int(entry.name))) and fields[1] == str(pid):
            found.add(int(entry.name))
    return found


def _alive(pid: int) -> bool:
    fields = _stat(pid)
    return fields is not None and fields[0] not in ("Z", "X")  # a zombie has ended


def _wait_for(condition, timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.05)
    return condition()


def _soak(tmp_path: Path) -> subprocess.Popen:
    env = {**os.environ, "MWNAV_TEST_MODE": "1"}
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")])
    argv = ["bench", "soak", "--worlds", "6", "--jobs", "2", "--noise", "none"]
    return subprocess.Popen(
        [sys.executable, "-m", "mwnav.cli", *argv, "--out", str(tmp_path)],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        # A shell's background job inherits Ctrl-C ignored, and Python keeps it so: restore it.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )


@pytest.mark.slow
@pytest.mark.parametrize(
    "sig", [signal.SIGKILL, signal.SIGTERM, signal.SIGINT], ids=lambda s: s.name
)
def test_no_worker_outlives_a_stopped_soak(sig, tmp_path):
    run = _soak(tmp_path)
    workers: set[int] = set()
    try:
        assert _wait_for(lambda: len(_children(run.pid)) >= 2, 120), "the workers never started"
        workers = _children(run.pid)
        run.send_signal(sig)  # to the parent alone, not to its process group
        code = run.wait(timeout=30)
        assert _wait_for(lambda: not any(map(_alive, workers)), 5), "workers outlived the soak"
    finally:
        run.kill()
        run.wait()
        for pid in filter(_alive, workers):  # when the test fails: leave no orphan behind
            os.kill(pid, signal.SIGKILL)
    assert code == {signal.SIGINT: 130}.get(sig, -sig)
    if sig == signal.SIGINT:
        (line,) = run.stderr.read().strip().splitlines()
        assert "interrupted" in line


def test_workers_are_killed_not_awaited_when_the_parent_crashes():
    tic = time.monotonic()
    # Only the children this pool starts: in a whole test session the process may have others
    # (a notebook kernel, a browser) that are none of this test's business.
    before = _children(os.getpid())
    with pytest.raises(RuntimeError, match="crash"), worker_pool(2) as pool:
        futures = [pool.submit(time.sleep, 60) for _ in range(2)]
        assert _wait_for(lambda: len(_children(os.getpid()) - before) >= 2, 30)
        workers = _children(os.getpid()) - before
        raise RuntimeError("crash in the parent")
    assert time.monotonic() - tic < 20  # not the 60 s the tasks would take
    assert _wait_for(lambda: not any(map(_alive, workers)), 5)
    assert all(f.done() for f in futures)
