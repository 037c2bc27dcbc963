"""The session lock, with real competing processes."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from baxter_tutor.common.errors import ExitCode, SessionError, SessionLocked
from baxter_tutor.session import LockInfo, SessionLock, lock_holder, read_lock
from baxter_tutor.session import lock as lock_module

HOLDER = r"""
import sys
from baxter_tutor.common.errors import SessionLocked
from baxter_tutor.session import SessionLock
lock = SessionLock(sys.argv[1], name="demo")
print("ready", flush=True)
if sys.argv[2] == "race":
    sys.stdin.readline()          # wait for "go" so that all racers start together
try:
    lock.acquire()
except SessionLocked as err:
    print("locked", err.message, flush=True)
    sys.exit(4)
print("won", "stale" if lock.took_over_stale else "fresh", flush=True)
sys.stdin.read()                  # hold the lock until the parent closes stdin
lock.release()
print("released", flush=True)
"""


def start_holder(folder: Path, mode: str = "hold") -> subprocess.Popen[str]:
    proc = subprocess.Popen(
        [sys.executable, "-c", HOLDER, str(folder), mode],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    assert proc.stdout is not None and proc.stdout.readline() == "ready\n"
    return proc


def test_acquire_writes_who_and_release_removes(tmp_path: Path) -> None:
    with SessionLock(tmp_path, name="s1") as lock:
        assert lock.held and not lock.took_over_stale and lock.warning is None
        info = json.loads((tmp_path / "lock").read_text())
        assert info["pid"] == os.getpid()
        assert info["host"] and info["started"] and info["program"] == "baxter-tutor"
        assert read_lock(tmp_path) == lock.info
        assert lock_holder(tmp_path) == lock.info
    assert not lock.held
    assert not (tmp_path / "lock").exists()
    assert list(tmp_path.iterdir()) == []  # no temp file left behind
    lock.release()  # idempotent


def test_a_second_lock_in_the_same_process_is_refused(tmp_path: Path) -> None:
    with SessionLock(tmp_path, name="s1"):
        with pytest.raises(SessionLocked) as info:
            SessionLock(tmp_path, name="s1").acquire()
        assert f"process {os.getpid()}" in info.value.message


def test_lock_held_by_another_process_gives_a_clear_message(tmp_path: Path) -> None:
    holder = start_holder(tmp_path)
    try:
        assert holder.stdout is not None
        assert holder.stdout.readline().startswith("won fresh")
        with pytest.raises(SessionLocked) as info:
            SessionLock(tmp_path, name="demo").acquire()
        err = info.value
        assert err.exit_code == ExitCode.SESSION_LOCKED
        assert err.message.startswith(f"session 'demo' is in use by process {holder.pid} ")
        assert "(started 20" in err.message
        assert "close the other baxter-tutor or wait" in str(err)
        assert str(tmp_path / "lock") in str(err)
        assert lock_holder(tmp_path) is not None and lock_holder(tmp_path).pid == holder.pid
        # the refused attempt did not disturb the holder's lock
        assert read_lock(tmp_path).pid == holder.pid
    finally:
        holder.communicate("")
    assert holder.returncode == 0
    with SessionLock(tmp_path) as lock:  # free again after a clean release
        assert not lock.took_over_stale


def test_stale_lock_of_a_killed_process_is_taken_over(tmp_path: Path) -> None:
    holder = start_holder(tmp_path)
    assert holder.stdout is not None and holder.stdout.readline().startswith("won")
    os.kill(holder.pid, signal.SIGKILL)
    holder.wait()
    assert (tmp_path / "lock").exists()  # a killed process cannot clean up
    assert lock_holder(tmp_path) is None  # its pid is dead: not "in use"
    with SessionLock(tmp_path, name="demo") as lock:
        assert lock.took_over_stale
        assert lock.stale is not None and lock.stale.pid == holder.pid
        assert lock.warning is not None
        assert f"left by process {holder.pid}" in lock.warning
        assert "no longer running" in lock.warning
        assert read_lock(tmp_path).pid == os.getpid()
    assert not (tmp_path / "lock").exists()


def test_flock_not_the_pid_decides_staleness(tmp_path: Path) -> None:
    """A lock file naming a live pid (pid reuse) but with no flock held is stale."""
    info = {"pid": os.getppid(), "host": lock_module.this_host(), "started": "2020-01-01"}
    (tmp_path / "lock").write_text(json.dumps(info))
    with SessionLock(tmp_path) as lock:
        assert lock.took_over_stale and "pid was reused" in (lock.warning or "")


@pytest.mark.parametrize("content", [b"", b"\x00\xff garbage", b"[1,2]", b'{"pid": "x"}'])
def test_unreadable_stale_lock_is_taken_over(tmp_path: Path, content: bytes) -> None:
    (tmp_path / "lock").write_bytes(content)
    assert read_lock(tmp_path) is None or read_lock(tmp_path).pid is None
    with SessionLock(tmp_path) as lock:
        assert lock.took_over_stale and "another process" in (lock.warning or "")


def test_stale_lock_from_another_host_is_taken_over_and_named(tmp_path: Path) -> None:
    info = {"pid": 4242, "host": "elsewhere.example", "started": "2020-01-01T00:00:00Z"}
    (tmp_path / "lock").write_text(json.dumps(info))
    # a listing cannot check a pid on another host: it reports the session as in use
    assert lock_holder(tmp_path) == LockInfo(4242, "elsewhere.example", "2020-01-01T00:00:00Z")
    with SessionLock(tmp_path) as lock:
        assert "on host elsewhere.example" in (lock.warning or "")


def test_takeover_rechecks_that_the_stale_file_is_still_the_lock(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The race the same-file recheck closes: we open a stale lock file, and before our
    flock lands another process takes the stale lock over (replacing the file with its
    own, flocked). Our flock then succeeds, on the *old* file, which is no longer the lock:
    taking over now would replace a live holder's lock. With the recheck we start over and
    find the new holder. Without it, two processes would hold the session."""
    (tmp_path / "lock").write_text(json.dumps({"pid": 999_999_999, "host": "h", "started": "x"}))
    stale = os.stat(tmp_path / "lock")
    real_flock = lock_module.fcntl.flock
    racer: list[subprocess.Popen[str]] = []

    def flock(fd: int, op: int) -> None:
        info = os.fstat(fd)
        if not racer and (info.st_dev, info.st_ino) == (stale.st_dev, stale.st_ino):
            racer.append(start_holder(tmp_path))  # takes the stale lock over, for real
            out = racer[0].stdout
            assert out is not None and out.readline().startswith("won stale")
        real_flock(fd, op)

    monkeypatch.setattr(lock_module.fcntl, "flock", flock)
    try:
        with pytest.raises(SessionLocked, match="in use by process"):
            SessionLock(tmp_path, name="demo").acquire()
        assert racer and read_lock(tmp_path).pid == racer[0].pid  # its lock is untouched
    finally:
        for proc in racer:
            proc.communicate("", timeout=30)


def test_racing_processes_exactly_one_wins(tmp_path: Path) -> None:
    for round_ in range(4):
        if round_ % 2:  # odd rounds race for a stale lock instead of a free one
            (tmp_path / "lock").write_text('{"pid": 999999999, "host": null}')
        racers = [start_holder(tmp_path, "race") for _ in range(3)]
        for proc in racers:
            assert proc.stdin is not None
            proc.stdin.write("go\n")
            proc.stdin.flush()
        outcomes = []
        for proc in racers:
            assert proc.stdout is not None
            outcomes.append(proc.stdout.readline().split()[0])
        assert sorted(outcomes) == ["locked", "locked", "won"], outcomes
        for proc in racers:
            proc.communicate("")
        assert sorted(p.returncode for p in racers) == [0, 4, 4]
        assert not (tmp_path / "lock").exists()
        assert [p.name for p in tmp_path.iterdir()] == []


def test_release_does_not_remove_someone_elses_lock(tmp_path: Path) -> None:
    lock = SessionLock(tmp_path).acquire()
    (tmp_path / "lock").unlink()  # a user deleted it by hand ...
    with SessionLock(tmp_path) as other:  # ... and another process took the session
        lock.release()
        assert (tmp_path / "lock").exists()
        assert read_lock(tmp_path) == other.info


def test_without_hard_links_plain_exclusive_create_is_used(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def no_links(src: object, dst: object) -> None:
        raise OSError(1, "Operation not permitted")

    monkeypatch.setattr(lock_module.os, "link", no_links)
    with SessionLock(tmp_path) as lock:
        assert read_lock(tmp_path) == lock.info
        with pytest.raises(SessionLocked):
            SessionLock(tmp_path).acquire()
    assert list(tmp_path.iterdir()) == []


def test_missing_folder_is_a_session_error(tmp_path: Path) -> None:
    with pytest.raises(SessionError, match="does not exist"):
        SessionLock(tmp_path / "nope").acquire()


def test_double_acquire_on_one_object_is_refused(tmp_path: Path) -> None:
    lock = SessionLock(tmp_path).acquire()
    try:
        with pytest.raises(SessionLocked, match="already locked by this object"):
            lock.acquire()
    finally:
        lock.release()
