"""The append-only event journal of a session (``journal.jsonl``).

Why: the journal is the session's source of truth. Resuming replays it; every other file
(hierarchy, semantic motion) can be rebuilt from it. One record per line, one JSON object per
record, written with a single ``write`` on an ``O_APPEND`` descriptor and fsynced before
:meth:`Journal.append` returns: once an answer has been acknowledged it survives a kill or a
power loss.

Each record carries ``seq`` (1, 2, 3, ... with no gap), ``type`` (a string from the set the
caller declares) and ``time`` (ISO 8601 UTC), plus the caller's fields.

The torn-tail rule: a record counts only once its terminating newline is on disk. A kill in
the middle of a write can leave the last line without its newline (or, after a power loss,
as garbage/NUL bytes). The reader reports such a *torn tail* and ignores it; the next
:meth:`Journal.append` (or :meth:`Journal.repair`) moves the torn bytes to
``journal.jsonl.torn-<seq>`` beside the journal and truncates the journal back to its last
complete record. The same applies to a newline-terminated last line that is not valid JSON.
Anything wrong *before* the last line (invalid JSON, a record of the wrong shape, a gap or
repeat in ``seq``) is corruption or a hand edit and raises
:class:`~baxter_tutor.common.errors.SessionFileError` with its line number.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path
from typing import Any

from baxter_tutor.common.errors import ExitCode, SessionFileError
from baxter_tutor.common.files import (
    atomic_write_bytes,
    fsync_dir,
    read_user_file,
    utc_now_iso,
    write_all,
    write_error,
)

__all__ = ["MAX_JOURNAL_BYTES", "RESERVED_KEYS", "Journal", "JournalReadResult"]

#: Keys the journal owns; a record passed to :meth:`Journal.append` must not carry them.
RESERVED_KEYS = frozenset({"seq", "time"})

#: A journal larger than this is refused (256 MiB is far beyond any real session).
MAX_JOURNAL_BYTES = 256 * 1024 * 1024
#: Flags of every descriptor on the journal: never through a symbolic link.
_NOFOLLOW = os.O_NOFOLLOW | getattr(os, "O_CLOEXEC", 0)
_BOM = b"\xef\xbb\xbf"

_CORRUPT_HINT = (
    "the journal was damaged or hand-edited; restore it from a backup, or delete line {line} "
    "and every line after it to go back to that point (the answers after it are lost)"
)


@dataclass(frozen=True)
class JournalReadResult:
    """What :meth:`Journal.read` found.

    ``records``: the complete records, in order (``seq`` 1..n). ``torn_tail``: whether a
    torn last line was ignored. ``problems``: human-readable notes (the torn tail).
    ``valid_bytes``: length of the file's good prefix (where a repair truncates to).
    """

    records: list[dict[str, Any]]
    torn_tail: bool = False
    problems: list[str] = field(default_factory=list)
    valid_bytes: int = 0

    @property
    def last_seq(self) -> int:
        """``seq`` of the last complete record, 0 for an empty journal."""
        return self.records[-1]["seq"] if self.records else 0


def _validate_record(
    obj: Any, *, path: Path, line: int, expected_seq: int, types: frozenset[str] | None
) -> dict[str, Any]:
    def bad(problem: str) -> SessionFileError:
        return SessionFileError(path, problem, line=line, hint=_CORRUPT_HINT.format(line=line))

    if not isinstance(obj, dict):
        raise bad(f"record is a JSON {type(obj).__name__}, expected an object")
    seq = obj.get("seq")
    if type(seq) is not int:
        raise bad("record has no integer 'seq'")
    if seq != expected_seq:
        if expected_seq == 1:
            raise bad(f"the first record has seq {seq}, expected 1")
        raise bad(
            f"seq {seq} follows seq {expected_seq - 1} "
            f"(records are missing, repeated or out of order)"
        )
    kind = obj.get("type")
    if not isinstance(kind, str) or not kind:
        raise bad("record has no 'type' string")
    if types is not None and kind not in types:
        known = ", ".join(sorted(types))
        raise bad(f"unknown record type {kind!r} (known: {known})")
    stamp = obj.get("time")
    if not isinstance(stamp, str):
        raise bad("record has no 'time' string")
    try:
        datetime.fromisoformat(stamp)
    except ValueError:
        raise bad(f"'time' {stamp[:40]!r} is not an ISO 8601 time") from None
    return obj


def _parse_line(raw: bytes) -> Any:
    """Decode one line; raises ValueError for anything that is not UTF-8 JSON."""
    text = raw.decode("utf-8")  # UnicodeDecodeError is a ValueError
    return json.loads(text, parse_constant=_no_constants)


def _no_constants(name: str) -> Any:
    raise ValueError(f"{name} is not JSON")


class Journal:
    """An append-only JSON-lines journal at ``path``.

    ``types``: the record types allowed (``None``: any non-empty string). ``clock``: returns
    the ``time`` stamp (ISO 8601); tests pass a fixed one. The file is created on the first
    :meth:`append`; the journal is read (and a torn tail repaired) at that moment, so a
    ``Journal`` continues the numbering of whatever is on disk.
    """

    def __init__(
        self,
        path: str | Path,
        *,
        types: Collection[str] | None = None,
        clock: Callable[[], str] = utc_now_iso,
    ) -> None:
        self.path = Path(path)
        self.types: frozenset[str] | None = None if types is None else frozenset(types)
        self._clock = clock
        self._next_seq: int | None = None

    # -- reading ---------------------------------------------------------------------------

    @classmethod
    def read(cls, path: str | Path, *, types: Collection[str] | None = None) -> JournalReadResult:
        """Read every complete record of the journal at ``path``.

        A missing file is an empty journal. A torn last line is reported in the result and
        ignored; any other problem raises :class:`SessionFileError` naming the line.
        """
        p = Path(path)
        allowed = None if types is None else frozenset(types)
        try:
            data = read_user_file(
                p,
                SessionFileError,
                what="the journal file",
                max_bytes=MAX_JOURNAL_BYTES,
                follow_symlinks=False,
            )
        except SessionFileError as exc:
            if exc.exit_code == ExitCode.NOT_FOUND:
                return JournalReadResult(records=[])
            raise

        problems: list[str] = []
        offset = 0
        if data.startswith(_BOM):
            # An editor saved the journal with a byte-order mark: the records are intact.
            problems.append(
                "line 1: starts with a UTF-8 byte-order mark (the file was saved by an editor); "
                "ignored"
            )
            offset = len(_BOM)
            data = data[offset:]
        lines = data.split(b"\n")
        # ``lines[-1]`` is what follows the last newline: b"" for a clean file, otherwise an
        # unterminated (torn) tail.
        complete, tail = lines[:-1], lines[-1]
        records: list[dict[str, Any]] = []
        torn = False
        for index, raw in enumerate(complete):
            number = index + 1
            is_last = index == len(complete) - 1 and not tail
            try:
                obj = _parse_line(raw)
            except (ValueError, RecursionError) as exc:
                if is_last:
                    torn = True
                    problems.append(
                        f"line {number}: the last line is not valid JSON (a write was cut "
                        f"short); ignored"
                    )
                    break
                raise SessionFileError(
                    p,
                    f"line is not valid JSON ({_short(exc)})",
                    line=number,
                    hint=_CORRUPT_HINT.format(line=number),
                ) from None
            records.append(
                _validate_record(
                    obj, path=p, line=number, expected_seq=len(records) + 1, types=allowed
                )
            )
            offset += len(raw) + 1
        if tail:
            torn = True
            problems.append(
                f"line {len(complete) + 1}: the last line has no newline (the process was "
                f"stopped while writing it); ignored"
            )
        return JournalReadResult(
            records=records, torn_tail=torn, problems=problems, valid_bytes=offset
        )

    def load(self) -> JournalReadResult:
        """Read this journal (see :meth:`read`) and remember where numbering continues."""
        result = self.read(self.path, types=self.types)
        self._next_seq = result.last_seq + 1
        return result

    @property
    def next_seq(self) -> int:
        """The ``seq`` the next appended record will get."""
        if self._next_seq is None:
            self.load()
        assert self._next_seq is not None
        return self._next_seq

    # -- writing ---------------------------------------------------------------------------

    def repair(self) -> bool:
        """Cut a torn tail off the journal; returns whether there was one.

        The removed bytes are kept in ``<journal>.torn-<seq>`` (``seq`` = the number the torn
        record would have had; ``.2``, ``.3``... appended if that exists) for inspection;
        nothing reads that file.
        """
        result = self.load()
        if not result.torn_tail:
            return False
        torn_bytes = read_user_file(
            self.path,
            SessionFileError,
            what="the journal file",
            max_bytes=MAX_JOURNAL_BYTES,
            follow_symlinks=False,
        )[result.valid_bytes :]
        aside = self.path.with_name(f"{self.path.name}.torn-{result.last_seq + 1}")
        n = 1
        while aside.exists():  # torn twice at the same record: keep both
            n += 1
            aside = self.path.with_name(f"{self.path.name}.torn-{result.last_seq + 1}.{n}")
        atomic_write_bytes(aside, torn_bytes)
        try:
            fd = os.open(self.path, os.O_WRONLY | _NOFOLLOW)
            try:
                os.ftruncate(fd, result.valid_bytes)
                os.fsync(fd)
            finally:
                os.close(fd)
        except OSError as exc:
            raise write_error(self.path, exc) from exc
        return True

    def append(self, record: Mapping[str, Any]) -> dict[str, Any]:
        """Append one record durably; returns it as written (with ``seq`` and ``time``).

        ``record`` must be a mapping with a ``type`` the journal accepts and JSON-ready
        values, without ``seq``/``time`` (the journal sets them). Those are programming
        errors and raise ``ValueError``/``TypeError`` before anything is written. The line is
        on disk (fsynced) when this returns.
        """
        if not isinstance(record, Mapping):
            raise TypeError(f"a journal record must be a mapping, not {type(record).__name__}")
        kind = record.get("type")
        if not isinstance(kind, str) or not kind:
            raise ValueError("a journal record needs a non-empty 'type' string")
        if self.types is not None and kind not in self.types:
            raise ValueError(f"record type {kind!r} is not one of {sorted(self.types)}")
        clash = RESERVED_KEYS.intersection(record)
        if clash:
            raise ValueError(f"a journal record must not set {sorted(clash)}; the journal does")

        if self._next_seq is None:
            self.repair()  # also loads: continues numbering after what is on disk
        assert self._next_seq is not None
        seq = self._next_seq
        full: dict[str, Any] = {"seq": seq, "type": kind}
        full.update((k, v) for k, v in record.items() if k != "type")
        full["time"] = self._clock()
        # ensure_ascii: the line is pure ASCII, so no text (even undecodable input carried as
        # lone surrogates) can break the encoding; json never emits a raw newline.
        line = (json.dumps(full, ensure_ascii=True, allow_nan=False) + "\n").encode("ascii")

        created = not os.path.lexists(self.path)
        try:
            flags = os.O_WRONLY | os.O_APPEND | os.O_CREAT | os.O_NONBLOCK | _NOFOLLOW
            fd = os.open(self.path, flags, 0o666)
        except OSError as exc:
            raise write_error(self.path, exc) from exc
        # Until the line is fsynced, forget the numbering: if anything below fails (a full
        # disk, Ctrl-C) a partial line may be on disk, and the next append re-reads the file
        # and repairs that torn tail before writing.
        self._next_seq = None
        try:
            write_all(fd, line)
            os.fsync(fd)
        except OSError as exc:
            raise write_error(self.path, exc) from exc
        finally:
            os.close(fd)
        if created:
            fsync_dir(self.path.parent)
        self._next_seq = seq + 1
        return full


def _short(exc: BaseException) -> str:
    text = str(exc)
    return text if len(text) <= 80 else text[:77] + "..."
