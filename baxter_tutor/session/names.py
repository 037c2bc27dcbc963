"""Session names and where sessions live.

Why: a session name becomes a folder name under the sessions root. A name with a path
separator, ``..`` or an absolute path could read or write outside that root, so only plain
names are accepted: ``[A-Za-z0-9][A-Za-z0-9._-]{0,63}`` (ASCII only, so no look-alike
Unicode, no control characters, no spaces), without ``..`` and not a name Windows reserves
for devices (``CON``, ``NUL``, ``COM1``... also with an extension), so a sessions folder can be
copied to any machine.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

from baxter_tutor.common.errors import SessionError

__all__ = [
    "DEFAULT_SESSIONS_DIR",
    "MAX_NAME_LENGTH",
    "SESSIONS_ENV",
    "sessions_root",
    "validate_session_name",
]

#: Environment variable that moves the sessions root.
SESSIONS_ENV = "BAXTER_TUTOR_SESSIONS"
#: The default sessions root, relative to the current directory.
DEFAULT_SESSIONS_DIR = "sessions"
MAX_NAME_LENGTH = 64

_NAME_RE = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,63}", re.ASCII)
_RESERVED = frozenset(
    {"con", "prn", "aux", "nul"} | {f"com{i}" for i in range(10)} | {f"lpt{i}" for i in range(10)}
)
_HINT = (
    "use 1 to 64 letters, digits, '.', '_' or '-', starting with a letter or digit "
    "(for example expert-01)"
)


def _shown(name: str) -> str:
    return repr(name if len(name) <= 40 else name[:40] + "...")


def validate_session_name(name: str) -> str:
    """Return ``name`` if it is a plain session name, else raise :class:`SessionError`.

    The message says what is wrong (separator, ``..``, absolute, too long, which character).
    """
    if not isinstance(name, str):
        raise SessionError(f"a session name must be text, not {type(name).__name__}", hint=_HINT)
    if _NAME_RE.fullmatch(name) and ".." not in name:
        stem = name.split(".", 1)[0].lower()
        if stem in _RESERVED:
            raise SessionError(
                f"session name {_shown(name)} is reserved for a device on Windows", hint=_HINT
            )
        return name
    if not name:
        reason = "it is empty"
    elif name.startswith(("/", "\\")) or re.match(r"[A-Za-z]:[\\/]", name):
        reason = "it is an absolute path; a session is named, not located"
    elif "/" in name or "\\" in name:
        reason = "it contains a path separator"
    elif ".." in name:
        reason = "it contains '..'"
    elif len(name) > MAX_NAME_LENGTH:
        reason = f"it is {len(name)} characters long (at most {MAX_NAME_LENGTH})"
    elif not re.match(r"[A-Za-z0-9]", name, re.ASCII):
        reason = f"it starts with {name[0]!r}; it must start with a letter or digit"
    else:
        bad = next(c for c in name if not re.match(r"[A-Za-z0-9._-]", c, re.ASCII))
        reason = f"character {bad!r} is not allowed"
    raise SessionError(f"session name {_shown(name)} is not allowed: {reason}", hint=_HINT)


def sessions_root(override: str | os.PathLike[str] | None = None) -> Path:
    """The folder holding all sessions.

    In order: ``override`` (the ``--sessions-dir`` flag), the ``BAXTER_TUTOR_SESSIONS``
    environment variable (if set and not empty), else ``./sessions`` relative to the current
    directory, which is the repository's top-level ``sessions/`` folder when run from the
    checkout. ``~`` is expanded; the folder is not created here (creating a session does).
    """
    if override is not None and os.fspath(override) != "":
        return Path(override).expanduser()
    env = os.environ.get(SESSIONS_ENV, "")
    if env.strip():
        return Path(env).expanduser()
    return Path(DEFAULT_SESSIONS_DIR)
