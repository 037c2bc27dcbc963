"""One writer per session: the ``lock`` file in the session folder.

Why: two ``baxter-tutor`` processes writing one journal would interleave answers and break the
``seq`` chain. The lock makes the second one stop with a clear message instead.

How it works (Linux/macOS):

- The lock file holds JSON ``{"pid", "host", "started", "program"}`` so a person (and the
  message) can tell who holds it.
- The holder keeps an exclusive ``fcntl.flock`` on the lock file for as long as it holds the
  lock. The kernel drops that flock when the process dies, however it dies (SIGKILL, power
  loss), so *flock is the authority* on whether the holder is alive; the pid is used for
  the message and for :func:`lock_holder`'s cheap, non-interfering look (pid reuse cannot
  fool the flock, it could fool ``os.kill(pid, 0)``).
- Creation is exclusive and complete at once: the content is written to a temp file that is
  already flocked, then hard-linked to ``lock`` (``link`` fails if ``lock`` exists, exactly
  like ``O_CREAT|O_EXCL``). A racing process therefore never sees a half-written or
  unflocked lock file. On a filesystem without hard links we fall back to
  ``O_CREAT|O_EXCL`` + flock + write (a microsecond window in which a racer could see an empty
  file; documented in docs/sessions.md).
- A lock file whose flock is free is stale (its process is gone): the new process flocks the
  old file (so two processes cannot both take it over), checks it is still the file named
  ``lock``, and atomically replaces it with its own (``os.replace``). The takeover is
  reported in :attr:`SessionLock.stale` and :attr:`SessionLock.warning`.
- Release removes ``lock`` only if it is still ours, then drops the flock.
"""

from __future__ import annotations

import fcntl
import json
import os
import secrets
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any

from baxter_tutor.common.errors import SessionError, SessionFileError, SessionLocked
from baxter_tutor.common.files import (
    fsync_dir,
    pid_alive,
    read_user_file,
    this_host,
    utc_now_iso,
)

__all__ = ["LOCK_NAME", "LockInfo", "SessionLock", "lock_holder", "read_lock"]

LOCK_NAME = "lock"
_MAX_LOCK_BYTES = 4096
_ATTEMPTS = 20


@dataclass(frozen=True)
class LockInfo:
    """Who wrote a lock file. Fields are ``None`` when the file does not say."""

    pid: int | None
    host: str | None
    started: str | None
    program: str | None = None

    @classmethod
    def parse(cls, data: bytes) -> LockInfo | None:
        """Parse lock file content; ``None`` if it is empty or not ours (never raises)."""
        try:
            obj = json.loads(data.decode("utf-8"))
        except (ValueError, RecursionError):
            return None
        if not isinstance(obj, dict):
            return None
        pid = obj.get("pid")
        host = obj.get("host")
        started = obj.get("started")
        program = obj.get("program")
        return cls(
            pid=pid if type(pid) is int else None,
            host=host if isinstance(host, str) else None,
            started=started if isinstance(started, str) else None,
            program=program if isinstance(program, str) else None,
        )

    def to_json(self) -> dict[str, Any]:
        return {
            "pid": self.pid,
            "host": self.host,
            "started": self.started,
            "program": self.program,
        }

    def describe(self) -> str:
        """``process 1234 (started ...)``, naming the host when it is not this one."""
        who = f"process {self.pid}" if self.pid is not None else "another process"
        if self.host and self.host != this_host():
            who += f" on host {self.host}"
        if self.started:
            who += f" (started {self.started})"
        return who


def _read_fd(fd: int) -> bytes:
    os.lseek(fd, 0, os.SEEK_SET)
    return os.read(fd, _MAX_LOCK_BYTES)


def read_lock(folder: str | Path) -> LockInfo | None:
    """The content of ``folder/lock``, or ``None`` if absent or unreadable. Never raises."""
    try:
        data = read_user_file(
            Path(folder) / LOCK_NAME,
            SessionFileError,
            what="a lock file",
            max_bytes=_MAX_LOCK_BYTES,
            follow_symlinks=False,
        )
    except SessionFileError:
        return None
    return LockInfo.parse(data)


def lock_holder(folder: str | Path) -> LockInfo | None:
    """Who seems to hold the session's lock right now, without touching the lock.

    Used by session listings ("in use"). It trusts the pid: a lock written on this host by a
    live pid counts as held, one from another host is reported as held (we cannot check).
    Taking the lock (:class:`SessionLock`) uses the flock and is exact.
    """
    info = read_lock(folder)
    if info is None or info.pid is None:
        return None
    if info.host and info.host != this_host():
        return info
    return info if pid_alive(info.pid) else None


def _same_file(fd: int, path: Path) -> bool:
    try:
        cur = os.stat(path)
    except FileNotFoundError:
        return False
    mine = os.fstat(fd)
    return (mine.st_dev, mine.st_ino) == (cur.st_dev, cur.st_ino)


class SessionLock:
    """Exclusive lock on a session folder; use as a context manager.

    ``folder``: the session folder (must exist). ``name``: the session name used in messages
    (default: the folder's name). Raises :class:`SessionLocked` if another live process holds
    it. After acquiring, :attr:`stale` is the :class:`LockInfo` of a stale lock that was
    taken over (``None`` if there was none) and :attr:`warning` says so in words.
    """

    def __init__(self, folder: str | Path, *, name: str | None = None) -> None:
        self.folder = Path(folder)
        self.name = name if name is not None else self.folder.name
        self.path = self.folder / LOCK_NAME
        self.info = LockInfo(pid=None, host=None, started=None)
        self.stale: LockInfo | None = None
        self.warning: str | None = None
        self._fd: int | None = None

    @property
    def held(self) -> bool:
        """Whether this object currently holds the lock."""
        return self._fd is not None

    @property
    def took_over_stale(self) -> bool:
        """Whether acquiring replaced a stale lock left by a dead process."""
        return self.stale is not None

    # -- acquire ---------------------------------------------------------------------------

    def _locked_error(self, info: LockInfo | None) -> SessionLocked:
        who = info.describe() if info is not None else "another process"
        return SessionLocked(
            f"session '{self.name}' is in use by {who}",
            hint=(
                f"close the other baxter-tutor or wait; if no other is running, delete {self.path}"
            ),
        )

    def _prepare(self) -> tuple[int, Path]:
        """A complete, flocked temp lock file (fd, path)."""
        tmp = self.folder / f".{LOCK_NAME}.tmp-{os.getpid()}-{secrets.token_hex(4)}"
        fd = os.open(tmp, os.O_RDWR | os.O_CREAT | os.O_EXCL, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            self._write_info(fd)
        except BaseException:
            os.close(fd)
            os.unlink(tmp)
            raise
        return fd, tmp

    def _write_info(self, fd: int) -> None:
        self.info = LockInfo(
            pid=os.getpid(), host=this_host(), started=utc_now_iso(), program="baxter-tutor"
        )
        os.write(fd, (json.dumps(self.info.to_json()) + "\n").encode("utf-8"))
        os.fsync(fd)

    def _try_create(self) -> bool:
        fd, tmp = self._prepare()
        try:
            os.link(tmp, self.path)
        except FileExistsError:
            os.close(fd)
            os.unlink(tmp)
            return False
        except OSError:
            # No hard links on this filesystem: plain O_EXCL creation.
            os.close(fd)
            os.unlink(tmp)
            return self._try_create_excl()
        os.unlink(tmp)
        fsync_dir(self.folder)
        self._fd = fd
        return True

    def _try_create_excl(self) -> bool:
        try:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_EXCL, 0o644)
        except FileExistsError:
            return False
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            self._write_info(fd)
        except BlockingIOError:
            os.close(fd)  # a racer flocked our fresh file first: it is theirs now
            return False
        fsync_dir(self.folder)
        self._fd = fd
        return True

    def _try_take_over(self) -> bool:
        """The lock file exists. Raise if it is held; take it over if stale."""
        try:
            old = os.open(self.path, os.O_RDWR)
        except FileNotFoundError:
            return False  # released in the meantime: try creating again
        try:
            try:
                fcntl.flock(old, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                raise self._locked_error(LockInfo.parse(_read_fd(old))) from None
            if not _same_file(old, self.path):
                return False  # replaced or removed while we looked: start over
            previous = LockInfo.parse(_read_fd(old)) or LockInfo(None, None, None)
            fd, tmp = self._prepare()
            try:
                os.replace(tmp, self.path)
            except BaseException:
                os.close(fd)
                os.unlink(tmp)
                raise
            fsync_dir(self.folder)
            self._fd = fd
        finally:
            os.close(old)
        self.stale = previous
        reason = "which is no longer running"
        if previous.pid is not None and previous.host in (None, this_host()):
            if pid_alive(previous.pid):
                reason = "which no longer holds it (its pid was reused)"
        self.warning = (
            f"took over a stale lock on session '{self.name}' left by {previous.describe()}, "
            f"{reason}"
        )
        return True

    def acquire(self) -> SessionLock:
        """Take the lock or raise :class:`SessionLocked`; returns ``self``."""
        if self._fd is not None:
            raise SessionLocked(
                f"session '{self.name}' is already locked by this object",
                hint="release it before acquiring it again",
            )
        if not self.folder.is_dir():
            raise SessionError(
                f"cannot lock session '{self.name}': folder {self.folder} does not exist"
            )
        try:
            for _ in range(_ATTEMPTS):
                if self._try_create() or self._try_take_over():
                    return self
        except OSError as exc:
            raise SessionError(
                f"cannot lock session '{self.name}': {exc.strerror or exc}",
                hint=f"check that {self.folder} is writable",
            ) from exc
        raise self._locked_error(read_lock(self.folder))

    # -- release ---------------------------------------------------------------------------

    def release(self) -> None:
        """Remove the lock file (if it is still ours) and drop the flock. Idempotent."""
        fd, self._fd = self._fd, None
        if fd is None:
            return
        try:
            if _same_file(fd, self.path):
                os.unlink(self.path)
        except OSError:
            pass  # a lock file left behind is stale and will be taken over
        finally:
            os.close(fd)

    def __enter__(self) -> SessionLock:
        return self.acquire()

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.release()
