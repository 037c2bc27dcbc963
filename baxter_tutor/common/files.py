"""Crash-safe file primitives: atomic writes, strict loaders, stale temp cleanup.

Why: a participant's session must survive a kill or a power loss at any instant. Every file a
session owns is replaced, never rewritten in place: the new content goes to a temporary file
in the same directory (same filesystem, so the rename is atomic), is flushed and fsynced, is
renamed over the target with :func:`os.replace`, and then the directory itself is fsynced so
the rename is durable. A reader therefore sees either the whole previous version or the whole
new one, never a mix.

Temporary files are named ``.<target name>.tmp-<pid>-<random>``; a kill leaves at most one of
them behind per writer. :func:`clean_stale_temps` removes those whose writer is dead (the
session folder calls it when a session is opened). No temp file is ever read.

Loaders (:func:`load_json`, :func:`load_npz`) turn every way a file can be bad into
:class:`~baxter_tutor.common.errors.SessionFileError` naming the file, so a corrupt or hand-edited
session file never produces a traceback. NPZ files are always loaded with
``allow_pickle=False``: nothing in a session file can run code.
"""

from __future__ import annotations

import errno
import io
import json
import os
import re
import secrets
import socket
import stat
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from glob import escape as glob_escape
from pathlib import Path
from typing import TYPE_CHECKING, Any, BinaryIO

from baxter_tutor.common.errors import (
    ExitCode,
    InputFileError,
    NoSpaceError,
    SessionError,
    SessionFileError,
)

if TYPE_CHECKING:  # numpy is imported lazily: only the NPZ helpers need it
    import numpy as np

__all__ = [
    "MAX_JSON_BYTES",
    "MAX_USER_FILE_BYTES",
    "OutputTarget",
    "atomic_write_bytes",
    "atomic_write_json",
    "atomic_write_npz",
    "atomic_write_text",
    "clean_stale_temps",
    "fsync_dir",
    "load_json",
    "load_npz",
    "open_user_file",
    "pid_alive",
    "prepare_output",
    "read_user_file",
    "this_host",
    "utc_now_iso",
    "write_all",
    "write_error",
]

#: Largest JSON document :func:`load_json` accepts by default (a hand-edit gone wrong or a
#: wrong file must not make us allocate gigabytes).
MAX_JSON_BYTES = 64 * 1024 * 1024

#: Largest file a reader of user files accepts by default (a recording of an hour at 100 Hz
#: is about 20 MB; anything near this is not a recording, or not one this program can use).
MAX_USER_FILE_BYTES = 1 << 30
#: Errors that mean "no room": a full disk, a file-size limit (``ulimit -f``), a quota.
_NO_SPACE = frozenset({errno.ENOSPC, errno.EFBIG, errno.EDQUOT})

_TEMP_RE = re.compile(r"^\..+\.tmp-(?P<pid>\d+)-[0-9a-f]{8}$")


# -- reading files people hand us --------------------------------------------------------------


def _kind_of(mode: int) -> str:
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def _size_text(n: int) -> str:
    for unit, size in (("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n} bytes"


def open_user_file(
    path: str | Path,
    error: type[InputFileError],
    *,
    what: str,
    max_bytes: int = MAX_USER_FILE_BYTES,
    follow_symlinks: bool = True,
    missing_hint: str | None = None,
    directory_hint: str | None = None,
    read_hint: str | None = None,
) -> BinaryIO:
    """Open a file for binary reading: the one safe opener of files we did not write.

    Only a regular file is opened: a FIFO, a device (``/dev/zero``), a socket or a folder is
    refused at once, without reading or blocking (the open is non-blocking, so a FIFO with
    no writer cannot hang us). A file larger than ``max_bytes`` is refused before it is read.
    ``follow_symlinks=False`` (session files) refuses a symbolic link itself. Every failure
    is an ``error`` naming the file: a missing file has exit code NOT_FOUND; ``what``
    completes "is a directory, not ...". The caller closes the file and reads at most
    ``max_bytes + 1`` bytes (:func:`read_user_file` does both), since a file can grow.
    """
    p = Path(path)
    flags = os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0)
    if not follow_symlinks:
        flags |= os.O_NOFOLLOW
    try:
        fd = os.open(p, flags)
    except FileNotFoundError:
        err = error(p, "no such file", hint=missing_hint)
        err.exit_code = ExitCode.NOT_FOUND
        raise err from None
    except IsADirectoryError:
        raise error(p, f"is a directory, not {what}", hint=directory_hint) from None
    except OSError as exc:
        if exc.errno == errno.ELOOP and not follow_symlinks:
            raise error(
                p,
                "is a symbolic link; baxter-tutor never follows a link out of a session",
                hint="replace the link by the file itself",
            ) from None
        raise error(p, f"cannot be read ({exc.strerror or exc})", hint=read_hint) from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise error(p, f"is a directory, not {what}", hint=directory_hint)
        if not stat.S_ISREG(info.st_mode):
            raise error(
                p,
                f"is {_kind_of(info.st_mode)}, not {what}: only regular files are read",
                hint="give the path of a file on disk (save the data to a file first)",
            )
        if info.st_size > max_bytes:
            raise error(
                p,
                f"is {_size_text(info.st_size)}, larger than the {_size_text(max_bytes)} "
                f"accepted for {what}",
                hint="is this the right file?",
            )
        os.set_blocking(fd, True)
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def read_user_file(
    path: str | Path,
    error: type[InputFileError],
    *,
    what: str,
    max_bytes: int = MAX_USER_FILE_BYTES,
    follow_symlinks: bool = True,
    missing_hint: str | None = None,
) -> bytes:
    """The bytes of a file opened by :func:`open_user_file`, refusing one that grew past
    ``max_bytes`` while it was read."""
    p = Path(path)
    with open_user_file(
        p,
        error,
        what=what,
        max_bytes=max_bytes,
        follow_symlinks=follow_symlinks,
        missing_hint=missing_hint,
    ) as fh:
        try:
            data = fh.read(max_bytes + 1)
        except OSError as exc:
            raise error(p, f"cannot be read ({exc.strerror or exc})") from None
    if len(data) > max_bytes:
        raise error(p, f"is larger than the {_size_text(max_bytes)} accepted for {what}")
    return data


def utc_now_iso() -> str:
    """The current time as ISO 8601 UTC with milliseconds, e.g. ``2025-01-31T12:00:00.123Z``."""
    now = datetime.now(UTC)
    return now.strftime("%Y-%m-%dT%H:%M:%S.") + f"{now.microsecond // 1000:03d}Z"


def this_host() -> str:
    """This machine's host name, as written into lock files."""
    return socket.gethostname()


def pid_alive(pid: int) -> bool:
    """Whether a process with this pid exists on this host (``os.kill(pid, 0)``).

    A process owned by another user counts as alive (``EPERM``).
    """
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    except OSError:
        return False
    return True


def fsync_dir(directory: str | Path) -> None:
    """fsync a directory so that a rename or a file creation inside it is durable.

    Filesystems that cannot fsync a directory (``EINVAL``/``ENOTSUP``) are tolerated: there
    is nothing more we can do on them.
    """
    fd = os.open(os.fspath(directory), os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    try:
        os.fsync(fd)
    except OSError as exc:
        if exc.errno not in (errno.EINVAL, errno.ENOTSUP, errno.EBADF):
            raise
    finally:
        os.close(fd)


def _temp_path(path: Path) -> Path:
    return path.with_name(f".{path.name}.tmp-{os.getpid()}-{secrets.token_hex(4)}")


def write_error(path: str | Path, exc: OSError) -> SessionError:
    """The error for a failed write of ``path``: :class:`NoSpaceError` (exit code NO_SPACE)
    for a full disk, a file-size limit or a quota, else :class:`SessionError`."""
    reason = exc.strerror or str(exc)
    if exc.errno in _NO_SPACE:
        what = "the disk is full" if exc.errno == errno.ENOSPC else "a file-size limit was hit"
        if exc.errno == errno.EDQUOT:
            what = "the disk quota is used up"
        return NoSpaceError(
            f"cannot write {path}: {reason} ({what})",
            hint="free some space (or raise the limit, `ulimit -f`) and run the command again; "
            "nothing recorded before is lost and the previous version of the file is intact",
        )
    hint = "check that the folder exists and is writable"
    return SessionError(f"cannot write {path}: {reason}", hint=hint)


def write_all(fd: int, data: bytes | bytearray | memoryview) -> None:
    """``os.write`` until every byte of ``data`` is written (a write may be partial)."""
    view = memoryview(data)
    while view:
        written = os.write(fd, view)
        view = view[written:]


def _atomic_write(path: str | Path, data: bytes | bytearray | memoryview) -> Path:
    """Write ``data`` to a temp file beside ``path``, fsync it, rename it over ``path``,
    fsync the folder: the order tests/test_crash_writes.py checks call by call."""
    target = Path(path)
    tmp = _temp_path(target)
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0), 0o666)
    except OSError as exc:
        raise write_error(target, exc) from exc
    try:
        try:
            write_all(fd, data)
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, target)
    except BaseException as exc:
        # Any failure (including KeyboardInterrupt) removes the temp file; the target was not
        # touched, so its previous version is intact.
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, OSError):
            raise write_error(target, exc) from exc
        raise
    try:
        fsync_dir(target.parent)
    except OSError as exc:
        raise write_error(target, exc) from exc
    return target


def atomic_write_bytes(path: str | Path, data: bytes | bytearray | memoryview) -> Path:
    """Replace ``path`` with ``data`` atomically and durably; returns the path.

    The parent directory must exist. On any failure the previous file is intact, the temp
    file is removed and a :class:`SessionError` (for OS errors such as a full disk) is raised.
    """
    return _atomic_write(path, data)


def atomic_write_figure(path: str | Path, fig: Any, **savefig: Any) -> Path:
    """Save a matplotlib figure as PNG through :func:`atomic_write_bytes`: drawn into memory
    first, so a crash or a full disk never leaves half an image where a figure was."""
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", **savefig)
    return atomic_write_bytes(path, buf.getvalue())


def atomic_write_text(path: str | Path, text: str, *, encoding: str = "utf-8") -> Path:
    """Replace ``path`` with ``text`` (encoded, newlines written exactly as given)."""
    return atomic_write_bytes(path, text.encode(encoding))


def atomic_write_json(
    path: str | Path, obj: Any, *, indent: int | None = 2, sort_keys: bool = False
) -> Path:
    """Replace ``path`` with ``obj`` as standard JSON (UTF-8, trailing newline).

    NaN and infinity are refused (``ValueError``): they are not JSON and other tools choke on
    them. Serialisation happens before the temp file is created, so a non-serialisable object
    leaves nothing behind.
    """
    text = json.dumps(obj, indent=indent, sort_keys=sort_keys, ensure_ascii=False, allow_nan=False)
    try:
        data = (text + "\n").encode("utf-8")
    except UnicodeEncodeError:  # lone surrogates (e.g. from undecodable input): escape them
        text = json.dumps(obj, indent=indent, sort_keys=sort_keys, allow_nan=False)
        data = (text + "\n").encode("ascii")
    return atomic_write_bytes(path, data)


def atomic_write_npz(path: str | Path, **arrays: np.ndarray) -> Path:
    """Replace ``path`` with an uncompressed ``.npz`` holding ``arrays`` (name -> array).

    Object arrays are refused (``ValueError``): they would need pickle to load, and session
    files never use pickle. The archive is built in memory first, so a refused array leaves
    no file behind.
    """
    import numpy as np

    checked: dict[str, np.ndarray] = {}
    for name, value in arrays.items():
        arr = np.asarray(value)
        if arr.dtype.hasobject:
            raise ValueError(f"array {name!r} has an object dtype; session files never pickle")
        checked[name] = arr
    buf = io.BytesIO()
    np.savez(buf, **checked)  # type: ignore[arg-type]
    return atomic_write_bytes(path, buf.getbuffer())


def _read_limited(path: Path, max_bytes: int) -> bytes:
    try:
        return read_user_file(
            path,
            SessionFileError,
            what="a session file",
            max_bytes=max_bytes,
            follow_symlinks=False,
        )
    except SessionFileError as exc:
        if exc.exit_code == ExitCode.NOT_FOUND:  # a session's own file: damage, not a typo
            raise SessionFileError(path, "file is missing") from None
        raise


def _reject_constant(name: str) -> Any:
    raise ValueError(f"{name} is not allowed in JSON")


def load_json(path: str | Path, *, max_bytes: int = MAX_JSON_BYTES) -> Any:
    """Read a strict UTF-8 JSON file; every problem becomes a :class:`SessionFileError`.

    ``NaN``/``Infinity`` literals are refused; the error names the line of a syntax error.
    The caller validates the shape of the returned value.
    """
    p = Path(path)
    data = _read_limited(p, max_bytes)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise SessionFileError(p, "is not UTF-8 text", line=line) from exc
    if text.startswith("\ufeff"):
        text = text[1:]
    try:
        return json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as exc:
        raise SessionFileError(
            p,
            f"is not valid JSON ({exc.msg}, column {exc.colno})",
            line=exc.lineno,
            hint="the file was damaged or hand-edited; restore it or fix the JSON syntax",
        ) from exc
    except (ValueError, RecursionError) as exc:
        raise SessionFileError(p, f"is not valid JSON ({exc})") from exc


def load_npz(path: str | Path) -> dict[str, np.ndarray]:
    """Load every array of an ``.npz`` file into memory, never unpickling anything.

    Returns name -> array. A missing, truncated or non-NPZ file, or one holding an object
    array (which would need pickle), raises :class:`SessionFileError`.
    """
    import numpy as np

    p = Path(path)
    try:
        archive = np.load(p, allow_pickle=False)
        if not isinstance(archive, np.lib.npyio.NpzFile):
            raise SessionFileError(p, "is a single .npy array, expected an .npz archive")
        with archive:
            return {name: archive[name] for name in archive.files}
    except SessionFileError:
        raise
    except FileNotFoundError as exc:
        raise SessionFileError(p, "file is missing") from exc
    except ValueError as exc:
        if "allow_pickle" in str(exc) or "pickle" in str(exc).lower():
            raise SessionFileError(
                p,
                "holds an object array, which would need pickle to load; refused",
                hint="session arrays must be numeric; this file was not written by baxter-tutor",
            ) from exc
        raise SessionFileError(p, f"is not a valid .npz archive ({exc})") from exc
    except (OSError, EOFError, zipfile.BadZipFile, KeyError) as exc:
        raise SessionFileError(p, f"is not a valid .npz archive ({exc})") from exc
    except Exception as exc:  # noqa: BLE001 - numpy/zipfile raise many types on garbage
        raise SessionFileError(p, f"is not a valid .npz archive ({type(exc).__name__})") from exc


def clean_stale_temps(
    directory: str | Path, *, recursive: bool = True, target: str | None = None
) -> list[Path]:
    """Remove temp files left by writers that were killed; returns what was removed.

    Only names matching ``.<name>.tmp-<pid>-<8 hex>`` whose ``pid`` is not a live process on
    this host are removed, so a writer that is still running keeps its temp file. A temp file
    is never the only copy of anything: the target it was meant to replace is intact.
    ``target``: only the temp files of that file name (an output outside any session).
    """
    root = Path(directory)
    removed: list[Path] = []
    if not root.is_dir():
        return removed
    pattern = ".*.tmp-*" if target is None else f".{glob_escape(target)}.tmp-*"
    candidates = root.rglob(pattern) if recursive else root.glob(pattern)
    for cand in candidates:
        match = _TEMP_RE.match(cand.name)
        if not match or not cand.is_file() or cand.is_symlink():
            continue
        if pid_alive(int(match["pid"])):
            continue
        try:
            cand.unlink()
        except OSError:
            continue
        removed.append(cand)
    return removed


# -- outputs -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class OutputTarget:
    """Where a command may write its output (:func:`prepare_output` checked it).

    ``replaces``: an existing file will be replaced (``--force`` was given);
    :attr:`note` says so for the command's message.
    """

    path: Path
    replaces: bool = False

    @property
    def note(self) -> str:
        return " (replaced the existing file: --force)" if self.replaces else ""


def _session_folder_of(real: Path, root: Path) -> Path | None:
    """The session folder under the sessions ``root`` that the resolved path ``real`` lies
    in (one holding a meta.json or a journal, or a hidden half-built one), or None."""
    top = Path(os.path.realpath(root))
    try:
        rel = real.relative_to(top)
    except ValueError:
        return None
    if len(rel.parts) < 2:
        return None
    folder = top / rel.parts[0]
    if rel.parts[0].startswith(".") or any(
        os.path.lexists(folder / own) for own in ("meta.json", "journal.jsonl")
    ):
        return Path(root) / rel.parts[0]
    return None


def prepare_output(
    path: str | Path,
    *,
    inputs: Sequence[str | Path] = (),
    protected: Sequence[str | Path] = (),
    force: bool = False,
    force_flag: str = "--force",
) -> OutputTarget:
    """Check that a command may write ``path``, before it does any work; returns the target.

    Refused (:class:`InputFileError`, exit code BAD_INPUT): a folder; a file whose folder does
    not exist; one of the command's ``inputs`` (never overwrite an input); anything inside
    a session folder of a ``protected`` sessions folder (a session's files are written by
    the session only); something that is not a regular file (a FIFO, a device); a
    read-only file (even with ``--force``); an existing file without ``force``. Temp files that a
    killed earlier write of the same target left beside it are removed.
    """
    p = Path(path)
    parent = p.parent if str(p.parent) else Path(".")
    if p.is_dir():
        raise InputFileError(p, "is a folder", hint="give the name of a file to write")
    if not parent.is_dir():
        raise InputFileError(
            p,
            f"cannot be written: the folder {parent} does not exist",
            hint=f"create it first (mkdir -p {parent}) or write somewhere else",
        )
    real = Path(os.path.realpath(parent)) / p.name
    if os.path.lexists(p) and not p.is_symlink():
        real = Path(os.path.realpath(p))
    for folder in protected:
        inside = _session_folder_of(real, Path(folder))
        if inside is not None:
            raise InputFileError(
                p,
                f"is inside the session folder {inside}: a session's files are written by "
                "its session only",
                hint="write the output somewhere outside the session folder",
            )
    for inp in inputs:
        same = False
        try:
            same = os.path.samefile(p, inp)
        except OSError:
            same = Path(os.path.realpath(inp)) == real
        if same:
            raise InputFileError(
                p,
                f"is also an input of this command ({inp}); refusing to overwrite it",
                hint="write the output to another file",
            )
    replaces = False
    if os.path.lexists(p):
        try:
            info = os.stat(p)
        except OSError as exc:
            raise InputFileError(p, f"cannot be checked ({exc.strerror or exc})") from None
        if not stat.S_ISREG(info.st_mode):
            raise InputFileError(
                p,
                f"is {_kind_of(info.st_mode)}; outputs are written as regular files",
                hint="give the name of a file (leave the option out to print on stdout)",
            )
        if not info.st_mode & 0o222 or not os.access(p, os.W_OK):
            raise InputFileError(
                p,
                "is read-only; refusing to replace it",
                hint="write somewhere else, or make it writable first (chmod u+w)",
            )
        if not force:
            raise InputFileError(
                p,
                "exists already; refusing to replace it",
                hint=f"give {force_flag} to replace it, or write to another file",
            )
        replaces = True
    clean_stale_temps(parent, recursive=False, target=p.name)
    return OutputTarget(p, replaces)
