"""One session on disk: ``<sessions root>/<name>/`` and the files in it.

Why: every front end (CLI, TUI, transcript runner) and every session kind (expert, novice)
needs the same things from the disk: create a session so that it appears complete or not at
all, find it again by name, read and update its metadata safely, save recordings before
journalling them, and list all sessions without one corrupt folder breaking the list. This
module does exactly that and nothing about dialogue: what the journal records mean is the
caller's business.

Layout (see docs/sessions.md)::

    <name>/
      meta.json        schema_version 1, kind, created, updated, state, task, ... (JSON)
      journal.jsonl    append-only event journal (see journal.py)
      lock             present while a process has the session open (see lock.py)
      demos/           the demonstrations, Baxter SDK CSV
      recordings/      rec_0001.csv, ... recordings made during the dialogue
      hierarchy.json   the semantic hierarchy (node-link JSON)
      learned.csv      the learned motion (DBA + projection, no dialogue)
      semantic.csv     the semantically learned motion
      segments.json    the segments of the learned motion
"""

from __future__ import annotations

import os
import re
import secrets
import shutil
import stat
from collections.abc import Collection, Mapping
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path, PurePosixPath
from typing import Any

from baxter_tutor.common.errors import (
    BaxterTutorError,
    SessionError,
    SessionFileError,
    SessionNotFound,
)
from baxter_tutor.common.files import (
    atomic_write_bytes,
    atomic_write_json,
    atomic_write_text,
    clean_stale_temps,
    fsync_dir,
    load_json,
    pid_alive,
    read_user_file,
    utc_now_iso,
)
from baxter_tutor.session.journal import Journal
from baxter_tutor.session.lock import LockInfo, SessionLock, lock_holder
from baxter_tutor.session.names import sessions_root, validate_session_name

__all__ = [
    "KINDS",
    "MAX_SESSION_FILE_BYTES",
    "META_SCHEMA_VERSION",
    "SessionFolder",
    "continue_command",
    "SessionInfo",
    "list_sessions",
    "save_recording",
    "validate_meta",
]

#: The ``schema_version`` of meta.json this code writes and reads.
META_SCHEMA_VERSION = 1
#: Session kinds.
KINDS = ("expert", "novice")
#: Keys of meta.json that only this module sets.
_OWN_KEYS = frozenset({"schema_version", "kind", "created", "updated"})
_MAX_META_BYTES = 1024 * 1024
#: How deep a session folder's own folders go (``recordings/``, ``motions/``, ...).
_MAX_DEPTH = 4
#: Largest session file :meth:`SessionFolder.read_bytes` reads (a 2000 s recording is 25 MB).
MAX_SESSION_FILE_BYTES = 512 * 1024 * 1024
_TEMP_DIR_RE = re.compile(r"^\..+\.tmp-(?P<pid>\d+)-[0-9a-f]{8}$")
_REC_RE = re.compile(r"^rec_(\d+)\.csv$")
_DEMO_RE = re.compile(r"^demo_(\d+)\.csv$")


# -- meta.json ---------------------------------------------------------------------------------


def _is_iso(value: Any) -> bool:
    if not isinstance(value, str):
        return False
    try:
        datetime.fromisoformat(value)
    except ValueError:
        return False
    return True


def validate_meta(obj: Any, path: str | Path | None = None) -> dict[str, Any]:
    """Check the shape of a meta.json document; returns it, or raises SessionFileError.

    Required: ``schema_version`` == 1, ``kind`` in :data:`KINDS`, ``created`` and ``updated``
    ISO 8601 strings, ``state`` a non-empty string. ``task``, if present, is a string. Other
    keys belong to the caller and are kept as they are.
    """
    hint = "meta.json was damaged or hand-edited; restore it from a backup or fix the field"

    def bad(problem: str, h: str = hint) -> SessionFileError:
        return SessionFileError(path, problem, hint=h)

    if not isinstance(obj, dict):
        raise bad(f"is a JSON {type(obj).__name__}, expected an object")
    version = obj.get("schema_version")
    if "schema_version" not in obj:
        raise bad("has no 'schema_version'")
    if type(version) is not int:
        raise bad(f"schema_version {version!r} is not a whole number")
    if version > META_SCHEMA_VERSION:
        raise bad(
            f"has schema version {version}, newer than this program reads ({META_SCHEMA_VERSION})",
            "open it with a newer baxter-tutor",
        )
    if version != META_SCHEMA_VERSION:
        raise bad(
            f"has unknown schema version {version} (this program reads {META_SCHEMA_VERSION})"
        )
    kind = obj.get("kind")
    if kind not in KINDS:
        raise bad(f"kind {kind!r} is not one of {', '.join(KINDS)}")
    for key in ("created", "updated"):
        if not _is_iso(obj.get(key)):
            raise bad(f"'{key}' {obj.get(key)!r} is not an ISO 8601 time")
    state = obj.get("state")
    if not isinstance(state, str) or not state.strip():
        raise bad(f"'state' {state!r} is not a non-empty string")
    if "task" in obj and not isinstance(obj["task"], str):
        raise bad(f"'task' {obj['task']!r} is not a string")
    return obj


def continue_command(name: str, meta: Mapping[str, Any] | None) -> str:
    """The command that continues the session ``name`` of this meta.json (kind, phase)."""
    if meta is not None and meta.get("kind") == "novice":
        if meta.get("phase") == "retention" and isinstance(meta.get("participant"), str):
            return f"baxter-tutor novice --retention {meta['participant']}"
        return f"baxter-tutor novice --session {name}"
    return f"baxter-tutor resume {name}"


# -- listing -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class SessionInfo:
    """One row of the sessions table. ``problem`` is set (and other fields may be ``None``)
    when the session cannot be read; ``in_use`` names a live lock holder."""

    name: str
    kind: str | None
    state: str | None
    updated: str | None
    problem: str | None
    task: str | None = None
    created: str | None = None
    in_use: LockInfo | None = None
    path: Path | None = None


def _problem_text(err: BaxterTutorError) -> str:
    if isinstance(err, SessionFileError):
        where = Path(err.path).name if err.path else "<file>"
        if err.line is not None:
            where += f", line {err.line}"
        return f"{where}: {err.problem}"
    return err.message


def _session_dirs(root: Path) -> list[Path]:
    if not root.exists():
        return []
    if not root.is_dir():
        raise SessionError(
            f"the sessions folder {root} is not a folder",
            hint="point --sessions-dir or BAXTER_TUTOR_SESSIONS at a folder",
        )
    try:
        entries = sorted(root.iterdir(), key=lambda p: p.name)
    except OSError as exc:
        raise SessionError(f"cannot list {root}: {exc.strerror or exc}") from exc
    return [p for p in entries if not p.name.startswith(".") and p.is_dir()]


def list_sessions(root: str | Path | None = None) -> list[SessionInfo]:
    """All sessions under ``root`` (default :func:`sessions_root`), sorted by name.

    Never raises because of one session: a corrupt or unreadable one is listed with its
    ``problem``. Hidden entries (temp folders) and plain files (README.md) are skipped.
    Raises :class:`SessionError` only if ``root`` itself is not a readable folder.
    """
    base = sessions_root() if root is None else Path(root)
    infos: list[SessionInfo] = []
    for entry in _session_dirs(base):
        name = entry.name
        try:
            validate_session_name(name)
        except SessionError as err:
            infos.append(SessionInfo(name, None, None, None, _problem_text(err), path=entry))
            continue
        if entry.is_symlink():  # listed, but nothing is read through it
            problem = f"the session folder is a symbolic link (to {os.readlink(entry)}); not read"
            infos.append(SessionInfo(name, None, None, None, problem, path=entry))
            continue
        try:
            meta = SessionFolder(base, name).read_meta()
        except BaxterTutorError as err:
            infos.append(SessionInfo(name, None, None, None, _problem_text(err), path=entry))
            continue
        except OSError as exc:  # pragma: no cover - read_meta maps OS errors already
            infos.append(SessionInfo(name, None, None, None, str(exc), path=entry))
            continue
        infos.append(
            SessionInfo(
                name=name,
                kind=meta["kind"],
                state=meta["state"],
                updated=meta["updated"],
                problem=None,
                task=meta.get("task"),
                created=meta["created"],
                in_use=lock_holder(entry),
                path=entry,
            )
        )
    return infos


# -- the folder --------------------------------------------------------------------------------


def _clean_stale_temp_dirs(root: Path) -> None:
    """Remove half-built session folders left by a ``create`` that was killed."""
    try:
        entries = list(root.iterdir())
    except OSError:
        return
    for entry in entries:
        match = _TEMP_DIR_RE.match(entry.name)
        if match and entry.is_dir() and not entry.is_symlink():
            if not pid_alive(int(match["pid"])):
                shutil.rmtree(entry, ignore_errors=True)


def _check_relative(relative: str) -> PurePosixPath:
    if not isinstance(relative, str) or not relative or "\x00" in relative or "\\" in relative:
        raise ValueError(f"bad file name {relative!r}")
    rel = PurePosixPath(relative)
    if rel.is_absolute() or ".." in rel.parts or not rel.parts:
        raise ValueError(f"file name {relative!r} points outside the session folder")
    return rel


class SessionFolder:
    """The folder of the session ``name`` under ``root`` (the name is validated here).

    Constructing it touches nothing; :meth:`create` makes a new session, :meth:`open` checks
    an existing one. ``root=None`` means :func:`sessions_root`.
    """

    META = "meta.json"
    JOURNAL = "journal.jsonl"
    DEMOS = "demos"
    RECORDINGS = "recordings"
    HIERARCHY = "hierarchy.json"
    LEARNED = "learned.csv"
    SEMANTIC = "semantic.csv"
    SEGMENTS = "segments.json"
    LOCK = "lock"

    def __init__(self, root: str | Path | None, name: str) -> None:
        self.name = validate_session_name(name)
        self.root = sessions_root() if root is None else Path(root)
        self.path = self.root / self.name
        #: temp files removed by the last :meth:`open` (writers killed mid-write).
        self.removed_temps: list[Path] = []

    def __repr__(self) -> str:
        return f"SessionFolder({str(self.root)!r}, {self.name!r})"

    # paths
    @property
    def meta_path(self) -> Path:
        return self.path / self.META

    @property
    def journal_path(self) -> Path:
        return self.path / self.JOURNAL

    @property
    def demos_dir(self) -> Path:
        return self.path / self.DEMOS

    @property
    def recordings_dir(self) -> Path:
        return self.path / self.RECORDINGS

    @property
    def hierarchy_path(self) -> Path:
        return self.path / self.HIERARCHY

    @property
    def learned_path(self) -> Path:
        return self.path / self.LEARNED

    @property
    def semantic_path(self) -> Path:
        return self.path / self.SEMANTIC

    @property
    def segments_path(self) -> Path:
        return self.path / self.SEGMENTS

    @property
    def lock_path(self) -> Path:
        return self.path / self.LOCK

    def exists(self) -> bool:
        """Whether something is at this session's path."""
        return os.path.lexists(self.path)

    # -- create / open ---------------------------------------------------------------------

    def create(
        self,
        kind: str,
        meta: Mapping[str, Any] | None = None,
        *,
        files: Mapping[str, bytes | str] | None = None,
    ) -> SessionFolder:
        """Create the session; it appears complete (all of ``files`` included) or not at all.

        ``kind``: "expert" or "novice". ``meta``: the caller's metadata (``state`` defaults
        to "created"; ``schema_version``/``kind``/``created``/``updated`` are set here).
        ``files``: relative name -> content (str is written as UTF-8) to include, e.g.
        ``{"demos/demo_01.csv": text, "learned.csv": text}``. The folder is built as a hidden
        temp folder and renamed into place. Refuses an existing session (SessionError).
        """
        if kind not in KINDS:
            raise ValueError(f"kind must be one of {KINDS}, not {kind!r}")
        given = dict(meta or {})
        clash = _OWN_KEYS.intersection(given)
        if clash:
            raise ValueError(f"meta must not set {sorted(clash)}; the session folder does")
        now = utc_now_iso()
        doc: dict[str, Any] = {
            "schema_version": META_SCHEMA_VERSION,
            "kind": kind,
            "created": now,
            "updated": now,
            "state": "created",
        }
        doc.update(given)
        validate_meta(doc, self.meta_path)
        extra = {str(_check_relative(rel)): data for rel, data in (files or {}).items()}
        if any(rel in (self.META, self.JOURNAL, self.LOCK) for rel in extra):
            raise ValueError("files must not include meta.json, journal.jsonl or lock")

        if self.exists():
            raise self._exists_error()
        try:
            self.root.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise SessionError(
                f"cannot create the sessions folder {self.root}: {exc.strerror or exc}",
                hint="choose another place with --sessions-dir or BAXTER_TUTOR_SESSIONS",
            ) from exc
        _clean_stale_temp_dirs(self.root)
        tmp = self.root / f".{self.name}.tmp-{os.getpid()}-{secrets.token_hex(4)}"
        try:
            tmp.mkdir()
            for sub in (self.DEMOS, self.RECORDINGS):
                (tmp / sub).mkdir()
            atomic_write_json(tmp / self.META, doc)
            atomic_write_bytes(tmp / self.JOURNAL, b"")
            for rel, data in extra.items():
                target = tmp / rel
                target.parent.mkdir(parents=True, exist_ok=True)
                payload = data.encode("utf-8") if isinstance(data, str) else data
                atomic_write_bytes(target, payload)
            for sub in {str(PurePosixPath(rel).parent) for rel in extra} | {"."}:
                fsync_dir(tmp / sub)
            try:
                os.rename(tmp, self.path)
            except OSError as exc:
                if self.exists():
                    raise self._exists_error() from exc
                raise
            fsync_dir(self.root)
        except BaseException as exc:
            shutil.rmtree(tmp, ignore_errors=True)
            if isinstance(exc, OSError):
                raise SessionError(
                    f"cannot create session '{self.name}' in {self.root}: {exc.strerror or exc}",
                    hint="check that the sessions folder is writable and the disk not full",
                ) from exc
            raise
        return self

    def continue_command(self) -> str:
        """The command that continues this session (by its kind), e.g. for a hint."""
        try:
            meta: dict[str, Any] | None = self.read_meta()
        except (BaxterTutorError, OSError):
            meta = None
        return continue_command(self.name, meta)

    def _exists_error(self) -> SessionError:
        return SessionError(
            f"session '{self.name}' already exists in {self.root}",
            hint=(
                f"choose another name, continue it with `{self.continue_command()}`, "
                f"or delete {self.path}"
            ),
        )

    def open(self) -> SessionFolder:
        """Check that the session exists, holds only its own files and has a sound
        meta.json; returns ``self``.

        Raises SessionNotFound (hint: the known sessions) or SessionFileError: for a
        meta.json that is damaged, and for anything in the folder that is not a plain file or
        folder of its own (a symbolic link, a FIFO, a device), which is never opened, written
        or deleted through. Removes temp files left by writers that were killed (recorded in
        :attr:`removed_temps`).
        """
        if os.path.islink(self.path):
            raise SessionFileError(
                self.path,
                f"is a symbolic link (to {os.readlink(self.path)}), not a session folder; "
                "baxter-tutor never follows a link out of the sessions folder",
                hint="move the session folder itself into the sessions folder",
            )
        if not self.path.is_dir():
            raise SessionNotFound(
                f"no session named '{self.name}' in {self.root}", hint=self._known_hint()
            )
        self.check_contents()
        self.read_meta()
        self.removed_temps = clean_stale_temps(self.path)
        return self

    def check_contents(self) -> None:
        """Refuse (SessionFileError) a session folder holding a symbolic link, a FIFO, a
        device or a socket anywhere inside it, or folders nested deeper than its own.

        Why: every file of a session is opened, written or deleted by its path; a link would
        send a write or a delete outside the folder (a linked journal truncated, a linked
        ``motions/`` emptied), and a FIFO would block a read forever.
        """
        hint = (
            "a session folder holds only its own files: replace the link by a copy of the "
            "file (or folder) it points to, or remove it"
        )

        def walk(folder: Path, depth: int) -> None:
            try:
                entries = list(os.scandir(folder))
            except OSError as exc:
                raise SessionFileError(
                    folder, f"cannot be listed ({exc.strerror or exc})"
                ) from None
            for entry in entries:
                path = Path(entry.path)
                if entry.is_symlink():
                    target = os.readlink(path)
                    raise SessionFileError(
                        path,
                        f"is a symbolic link (to {target}); baxter-tutor never opens, writes "
                        "or deletes a session's files through a link",
                        hint=hint,
                    )
                mode = entry.stat(follow_symlinks=False).st_mode
                if stat.S_ISDIR(mode):
                    if depth >= _MAX_DEPTH:
                        raise SessionFileError(path, "is nested too deep for a session folder")
                    walk(path, depth + 1)
                elif not stat.S_ISREG(mode):
                    raise SessionFileError(
                        path,
                        "is not a regular file (a FIFO, device or socket); a session folder "
                        "holds only its own files",
                        hint="remove it",
                    )

        walk(self.path, 1)

    def _known_hint(self) -> str:
        try:
            names = [p.name for p in _session_dirs(self.root)]
        except SessionError:
            names = []
        if not names:
            return f"there are no saved sessions in {self.root} yet"
        shown = ", ".join(names[:20]) + (f" and {len(names) - 20} more" if len(names) > 20 else "")
        return f"known sessions: {shown} (`baxter-tutor sessions` lists them)"

    # -- meta ------------------------------------------------------------------------------

    def read_meta(self) -> dict[str, Any]:
        """meta.json, validated (:func:`validate_meta`); SessionFileError names the file."""
        return validate_meta(load_json(self.meta_path, max_bytes=_MAX_META_BYTES), self.meta_path)

    def update_meta(self, **changes: Any) -> dict[str, Any]:
        """Change fields of meta.json atomically (``updated`` is set to now); returns it.

        ``schema_version``, ``kind`` and ``created`` cannot be changed (``ValueError``). Hold
        the session lock while calling this.
        """
        clash = _OWN_KEYS.intersection(changes)
        if clash:
            raise ValueError(f"update_meta cannot change {sorted(clash)}")
        doc = self.read_meta()
        if all(k in doc and doc[k] == v for k, v in changes.items()):
            # Nothing changes: meta.json (and its ``updated``, the "last change" of the
            # sessions table) stays as it is, e.g. when a finished session is only opened.
            return doc
        doc.update(changes)
        doc["updated"] = utc_now_iso()
        validate_meta(doc, self.meta_path)
        atomic_write_json(self.meta_path, doc)
        return doc

    # -- helpers for the caller ------------------------------------------------------------

    def lock(self) -> SessionLock:
        """A (not yet acquired) :class:`SessionLock` on this session: ``with f.lock(): ...``."""
        return SessionLock(self.path, name=self.name)

    def journal(self, types: Collection[str] | None = None) -> Journal:
        """The session's :class:`Journal` accepting record ``types``."""
        return Journal(self.journal_path, types=types)

    def file(
        self, relative: str, *, source: str | Path | None = None, line: int | None = None
    ) -> Path:
        """The path of a file named relative to the session folder (as journals store them).

        Refuses (SessionFileError, naming ``source`` and ``line`` if given) a name that is
        absolute, contains ``..`` or leads outside the folder through a symlink, so a
        hand-edited journal cannot make us read or write elsewhere.
        """
        try:
            rel = _check_relative(relative)
        except ValueError as exc:
            raise SessionFileError(
                source or self.path, str(exc), line=line, hint="the journal was hand-edited"
            ) from None
        full = self.path / rel
        try:
            full.resolve().relative_to(self.path.resolve())
        except ValueError:
            raise SessionFileError(
                source or self.path,
                f"file name {relative!r} leads outside the session folder",
                line=line,
            ) from None
        return full

    def read_bytes(
        self,
        relative: str,
        *,
        source: str | Path | None = None,
        line: int | None = None,
        max_bytes: int = MAX_SESSION_FILE_BYTES,
    ) -> bytes:
        """The bytes of a file of the session, read through :meth:`file` (never outside the
        folder) without following a link, regular files only (SessionFileError otherwise)."""
        return read_user_file(
            self.file(relative, source=source, line=line),
            SessionFileError,
            what="a session file",
            max_bytes=max_bytes,
            follow_symlinks=False,
        )

    def write_bytes(self, relative: str, data: bytes) -> Path:
        """Atomically write a file of the session (e.g. "hierarchy.json")."""
        target = self.file(relative)
        target.parent.mkdir(parents=True, exist_ok=True)
        return atomic_write_bytes(target, data)

    def write_text(self, relative: str, text: str) -> Path:
        """Atomically write a text file of the session (UTF-8)."""
        return self.write_bytes(relative, text.encode("utf-8"))

    def write_json(self, relative: str, obj: Any) -> Path:
        """Atomically write a JSON file of the session."""
        target = self.file(relative)
        target.parent.mkdir(parents=True, exist_ok=True)
        return atomic_write_json(target, obj)

    def _save_numbered(self, sub: str, pattern: re.Pattern[str], stem: str, text: str) -> str:
        directory = self.path / sub
        directory.mkdir(exist_ok=True)
        numbers = [int(m[1]) for p in directory.iterdir() if (m := pattern.match(p.name))]
        rel = f"{sub}/{stem}_{max(numbers, default=0) + 1:04d}.csv"
        atomic_write_text(self.path / rel, text)
        return rel

    def save_recording(self, text: str) -> str:
        """Write ``recordings/rec_NNNN.csv`` (next free number) atomically; returns its name.

        Write the file first, journal its name second: a kill in between leaves an orphan
        recording that nothing refers to, which is harmless (the next number skips it).
        """
        return self._save_numbered(self.RECORDINGS, _REC_RE, "rec", text)

    def save_demo(self, text: str) -> str:
        """Write ``demos/demo_NNNN.csv`` (next free number) atomically; returns its name."""
        return self._save_numbered(self.DEMOS, _DEMO_RE, "demo", text)


def save_recording(folder: SessionFolder, text: str) -> str:
    """``folder.save_recording(text)``: see :meth:`SessionFolder.save_recording`."""
    return folder.save_recording(text)
