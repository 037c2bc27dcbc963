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
import zipfile
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

from baxter_tutor.common.errors import SessionError, SessionFileError

if TYPE_CHECKING:  # numpy is imported lazily: only the NPZ helpers need it
    import numpy as np

__all__ = [
    "MAX_JSON_BYTES",
    "atomic_write_bytes",
    "atomic_write_json",
    "atomic_write_npz",
    "atomic_write_text",
    "clean_stale_temps",
    "fsync_dir",
    "load_json",
    "load_npz",
    "pid_alive",
    "this_host",
    "utc_now_iso",
]

#: Largest JSON document :func:`load_json` accepts by default (a hand-edit gone wrong or a
#: wrong file must not make us allocate gigabytes).
MAX_JSON_BYTES = 64 * 1024 * 1024

_TEMP_RE = re.compile(r"^\..+\.tmp-(?P<pid>\d+)-[0-9a-f]{8}$")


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


def _write_error(path: Path, exc: OSError) -> SessionError:
    reason = exc.strerror or str(exc)
    hint = "check that the folder exists, is writable and that the disk is not full"
    if exc.errno == errno.ENOSPC:
        hint = "the disk is full: free some space; the previous version of the file is intact"
    return SessionError(f"cannot write {path}: {reason}", hint=hint)


def _atomic_write(path: str | Path, write: Any) -> Path:
    """Run ``write(binary_file)`` into a temp file and atomically publish it at ``path``."""
    target = Path(path)
    tmp = _temp_path(target)
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    except OSError as exc:
        raise _write_error(target, exc) from exc
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException as exc:
        # Any failure (including KeyboardInterrupt) removes the temp file; the target was not
        # touched, so its previous version is intact.
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, OSError):
            raise _write_error(target, exc) from exc
        raise
    try:
        fsync_dir(target.parent)
    except OSError as exc:
        raise _write_error(target, exc) from exc
    return target


def atomic_write_bytes(path: str | Path, data: bytes | bytearray | memoryview) -> Path:
    """Replace ``path`` with ``data`` atomically and durably; returns the path.

    The parent directory must exist. On any failure the previous file is intact, the temp
    file is removed and a :class:`SessionError` (for OS errors such as a full disk) is raised.
    """
    view = memoryview(data)
    return _atomic_write(path, lambda fh: fh.write(view))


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
        with open(path, "rb") as fh:
            data = fh.read(max_bytes + 1)
    except FileNotFoundError as exc:
        raise SessionFileError(path, "file is missing") from exc
    except IsADirectoryError as exc:
        raise SessionFileError(path, "is a directory, expected a file") from exc
    except OSError as exc:
        raise SessionFileError(path, f"cannot be read: {exc.strerror or exc}") from exc
    if len(data) > max_bytes:
        raise SessionFileError(path, f"is larger than {max_bytes} bytes; not a session file")
    return data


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


def clean_stale_temps(directory: str | Path, *, recursive: bool = True) -> list[Path]:
    """Remove temp files left by writers that were killed; returns what was removed.

    Only names matching ``.<name>.tmp-<pid>-<8 hex>`` whose ``pid`` is not a live process on
    this host are removed, so a writer that is still running keeps its temp file. A temp file
    is never the only copy of anything: the target it was meant to replace is intact.
    """
    root = Path(directory)
    removed: list[Path] = []
    if not root.is_dir():
        return removed
    candidates = root.rglob(".*.tmp-*") if recursive else root.glob(".*.tmp-*")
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
