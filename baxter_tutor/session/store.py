"""The storage layer in one import: atomic files, the journal, the lock, names, folders.

Why a façade: callers (the expert and novice sessions, the transcript runner, the CLI and the
TUI) need one stable place to import storage primitives from, while the implementation stays
split by concern:

- :mod:`baxter_tutor.common.files`  atomic writes, strict JSON/NPZ loaders, temp cleanup
- :mod:`baxter_tutor.session.journal` the append-only JSON-lines journal, torn-tail rule
- :mod:`baxter_tutor.session.lock`    one writer per session (O_EXCL-style file + flock)
- :mod:`baxter_tutor.session.names`   plain session names, the sessions root
- :mod:`baxter_tutor.session.folder`  the session folder, meta.json, listing, recordings

docs/sessions.md describes the formats and the crash-safety rules.
"""

from __future__ import annotations

from baxter_tutor.common.files import (
    atomic_write_bytes,
    atomic_write_json,
    atomic_write_npz,
    atomic_write_text,
    clean_stale_temps,
    fsync_dir,
    load_json,
    load_npz,
    pid_alive,
    utc_now_iso,
)
from baxter_tutor.session.folder import (
    KINDS,
    META_SCHEMA_VERSION,
    SessionFolder,
    SessionInfo,
    list_sessions,
    save_recording,
    validate_meta,
)
from baxter_tutor.session.journal import Journal, JournalReadResult
from baxter_tutor.session.lock import LockInfo, SessionLock, lock_holder, read_lock
from baxter_tutor.session.names import (
    SESSIONS_ENV,
    sessions_root,
    validate_session_name,
)

__all__ = [
    "KINDS",
    "META_SCHEMA_VERSION",
    "SESSIONS_ENV",
    "Journal",
    "JournalReadResult",
    "LockInfo",
    "SessionFolder",
    "SessionInfo",
    "SessionLock",
    "atomic_write_bytes",
    "atomic_write_json",
    "atomic_write_npz",
    "atomic_write_text",
    "clean_stale_temps",
    "fsync_dir",
    "list_sessions",
    "load_json",
    "load_npz",
    "lock_holder",
    "pid_alive",
    "read_lock",
    "save_recording",
    "sessions_root",
    "utc_now_iso",
    "validate_meta",
    "validate_session_name",
]
