"""One home for every error the program reports to a user.

Every error a user can cause (a bad file, a bad answer, a session in use) is a subclass of
:class:`BaxterTutorError`. The CLI catches exactly this type, prints ``str(err)`` on stderr
without a traceback and exits with ``err.exit_code``. Anything else escaping is a bug.
"""

from __future__ import annotations

from enum import IntEnum
from pathlib import Path
from typing import BinaryIO


class ExitCode(IntEnum):
    """Process exit codes; stable, documented in docs/cli.md."""

    OK = 0
    INTERNAL = 1  #: a bug: an unexpected exception
    BAD_INPUT = 2  #: a file or argument the user gave is malformed
    INCOMPLETE = 3  #: input ended before the session finished; the session is saved
    SESSION_LOCKED = 4  #: another process holds the session
    COLLISION = 5  #: the simulated arm would have collided; motion stopped
    NOT_FOUND = 6  #: a named session or file does not exist
    DEVICE = 7  #: a device (gamepad, speech) problem
    NO_SPACE = 8  #: the disk is full or a file-size limit was reached; nothing recorded is lost
    STREAM_CLOSED = 9  #: stdin/stdout is closed or its reader went away (``| head``)


class BaxterTutorError(Exception):
    """Base class of every user-facing error.

    ``hint`` says what to do about it; it is appended to the message.
    """

    exit_code: ExitCode = ExitCode.BAD_INPUT

    def __init__(self, message: str, *, hint: str | None = None) -> None:
        self.message = message
        self.hint = hint
        super().__init__(message)

    def __str__(self) -> str:
        # Messages quote what people typed and what is on disk (names, labels, file names):
        # control and direction characters are shown escaped, never sent to the terminal.
        from baxter_tutor.common.text import safe_block

        text = f"{self.message}\n  hint: {self.hint}" if self.hint else self.message
        return safe_block(text)


class InputFileError(BaxterTutorError):
    """A file the user handed us is malformed: names the file, the line and the problem."""

    def __init__(
        self,
        path: str | Path | None,
        problem: str,
        *,
        line: int | None = None,
        hint: str | None = None,
    ) -> None:
        self.path = None if path is None else str(path)
        self.line = line
        self.problem = problem
        where = self.path or "<input>"
        if line is not None:
            where = f"{where}, line {line}"
        super().__init__(f"{where}: {problem}", hint=hint)


class TrajectoryFileError(InputFileError):
    """A Baxter SDK joint_recorder CSV is malformed."""


class ControlScriptError(InputFileError):
    """A control script line is malformed."""


class TranscriptError(InputFileError):
    """A transcript line cannot be understood."""


class SessionFileError(InputFileError):
    """A saved session file is corrupt, hand-edited or of an unknown schema version."""


class LearningError(BaxterTutorError):
    """The demonstrations cannot be learned from (one demo, mixed arms, constant...)."""


class SessionError(BaxterTutorError):
    """A session cannot be created, opened or continued."""


class SessionNotFound(SessionError):
    exit_code = ExitCode.NOT_FOUND


class SessionLocked(SessionError):
    exit_code = ExitCode.SESSION_LOCKED


class CollisionError(BaxterTutorError):
    """A motion was stopped before the arm hit the head or torso."""

    exit_code = ExitCode.COLLISION


class DeviceError(BaxterTutorError):
    exit_code = ExitCode.DEVICE


class NoSpaceError(SessionError):
    """A write failed because the disk is full or a file-size limit (``ulimit -f``) was hit.

    Not "bad input": the input was fine and the previous version of the file is intact.
    """

    exit_code = ExitCode.NO_SPACE


class StreamClosedError(BaxterTutorError):
    """Standard input or output is closed, or the program reading our output has gone."""

    exit_code = ExitCode.STREAM_CLOSED


def open_user_file(
    path: str | Path,
    error: type[InputFileError],
    *,
    what: str,
    missing_hint: str | None = None,
    directory_hint: str | None = None,
    read_hint: str | None = None,
) -> BinaryIO:
    """:func:`baxter_tutor.common.files.open_user_file` (the one safe opener), kept importable
    from here for the readers that import it from this module."""
    from baxter_tutor.common.files import open_user_file as opener

    return opener(
        path,
        error,
        what=what,
        missing_hint=missing_hint,
        directory_hint=directory_hint,
        read_hint=read_hint,
    )
