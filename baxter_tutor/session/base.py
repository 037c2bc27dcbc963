"""What an expert session and a novice session share: one locked folder, one journal, one
deterministic state machine rebuilt by replaying the journal.

Why one base: both kinds follow the same rule (**every input is journalled, fsynced, before
it changes the state**; every other file is derived from the journal), so opening, locking,
replaying, feeding answers and recordings, and closing are the same code. What differs is
small and stays in the subclasses: how the machine is built from the folder's files
(:meth:`SessionBase._rebuild`), which derived files are written (:meth:`SessionBase._persist`),
extra fields of a journal record (:meth:`SessionBase._append`, the novice's ``clock``),
and the words of the error messages (class attributes).

The machine is an :class:`~baxter_tutor.dialogue.machine.ExpertDialogue` or a
:class:`~baxter_tutor.tutoring.machine.NoviceTutoring`: anything with ``pending``,
``awaiting``, ``finished``, ``start()``, ``answer(text)``, ``demonstration(traj, file)``,
``prompt_effects()`` (and ``undo()`` when the kind journals ``undo`` records).

Headless core: no textual, pygame, pybullet or click.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any, ClassVar

from baxter_tutor.common.errors import BaxterTutorError, SessionError, SessionFileError
from baxter_tutor.common.text import plural
from baxter_tutor.dialogue.effects import Effect, Note
from baxter_tutor.dialogue.machine import check_recording
from baxter_tutor.robot.sdk_csv import TIME_LIMITS, read_sdk_csv_text, sdk_csv_text
from baxter_tutor.robot.trajectory import Trajectory
from baxter_tutor.session.folder import SessionFolder
from baxter_tutor.session.journal import Journal
from baxter_tutor.session.lock import SessionLock

__all__ = [
    "MAX_RECORDING_SECONDS",
    "STATE_ASKING",
    "STATE_DEMONSTRATION",
    "STATE_FINISHED",
    "SessionBase",
    "check_replayable",
    "pending_json",
    "state_of",
]

#: Longest recording a session takes, in seconds: the recording reader's limit
#: (:data:`baxter_tutor.robot.sdk_csv.TIME_LIMITS`), so what a session journals reads back.
MAX_RECORDING_SECONDS = TIME_LIMITS.max_duration

#: meta.json ``state`` values (both kinds).
STATE_ASKING = "asking"
STATE_DEMONSTRATION = "awaiting_demonstration"
STATE_FINISHED = "finished"


def state_of(machine: Any) -> str:
    """``finished``, ``awaiting_demonstration`` or ``asking``: meta.json's ``state``."""
    if machine.finished:
        return STATE_FINISHED
    if machine.awaiting == "demonstration":
        return STATE_DEMONSTRATION
    return STATE_ASKING


def pending_json(machine: Any) -> dict[str, Any] | None:
    """meta.json's ``pending``: the question waited on, or None when finished."""
    ask = machine.pending
    if ask is None:
        return None
    return {"question": ask.question, "awaiting": ask.awaiting, "question_id": ask.question_id}


def check_replayable(traj: Trajectory, noun: str) -> str | None:
    """Why the session could not replay this recording (a phrase: "lasts 5e+06 s ..."), or
    None when it can.

    Why: an input is journalled before the machine sees it, and the journal is replayed
    every time the session is opened. A recording whose clock runs for days (``time = i x
    1e5 s``) or to 1e308 (given in memory, e.g. by the app; the CSV reader refuses such a
    file too) makes resampling at the control rate need gigabytes or overflow: journalled, it
    would stop every later open. So such a recording is refused *before* it is journalled,
    and one journalled by an older version is skipped
    on replay (:meth:`SessionBase._replay`).
    """
    start, end = float(traj.times[0]), float(traj.times[-1])
    duration = end - start
    if not (math.isfinite(start) and math.isfinite(end) and math.isfinite(duration)):
        return f"has a time column from {start:g} s to {end:g} s, which is not a duration"
    if duration > MAX_RECORDING_SECONDS:
        return (
            f"lasts {duration:.6g} s (time {start:.6g} s to {end:.6g} s), longer than the "
            f"{MAX_RECORDING_SECONDS:g} s a {noun} may last"
        )
    return None


def new_session_folder(root: str | Path | None, name: str, continue_with: str) -> SessionFolder:
    """The folder of a session about to be created; SessionError if it exists already
    (the hint names ``continue_with``, the command that continues it)."""
    folder = SessionFolder(root, name)
    if folder.exists():
        raise SessionError(
            f"session '{folder.name}' already exists in {folder.root}",
            hint=f"choose another name, or continue it with `{continue_with}`",
        )
    return folder


def create_locked(
    folder: SessionFolder, kind: str, meta: dict[str, Any], files: dict[str, str | bytes]
) -> SessionLock:
    """Create the session folder in one atomic step, then take and return its lock."""
    folder.create(kind, meta, files=files)
    lock = folder.lock()
    lock.acquire()
    return lock


class SessionBase:
    """The shared plumbing of a session kind (see the module docstring).

    Subclasses set the class attributes below and implement :meth:`_rebuild` and
    :meth:`_persist`; they keep the machine under its own name too (``dialogue``,
    ``tutoring``).
    """

    #: meta.json ``kind`` and how a message names "one of this kind".
    KIND: ClassVar[str] = ""
    KIND_PHRASE: ClassVar[str] = ""
    #: Journal record types.
    JOURNAL_TYPES: ClassVar[tuple[str, ...]] = ()
    #: The machine's error type (raised for an input it cannot take now).
    ERROR: ClassVar[type[SessionError]] = SessionError
    #: Wording: what a recording is called, how "finished" is said when an answer or a
    #: recording comes too late, the arm hint's tail.
    NOUN: ClassVar[str] = "demonstration"
    FINISHED_ANSWER: ClassVar[str] = ""
    FINISHED_RECORDING: ClassVar[str] = ""
    ARM_HINT_TAIL: ClassVar[str] = ""
    #: Wording of the replay checks: "a ... is recorded after <REPLAY_FINISHED>".
    REPLAY_FINISHED: ClassVar[str] = ""
    REPLAY_FINISHED_HINT: ClassVar[str | None] = None
    REPLAY_MISMATCH_HINT: ClassVar[str] = ""

    def __init__(
        self,
        folder: SessionFolder,
        lock: SessionLock,
        machine: Any,
        side: str,
        start_effects: list[Effect],
        warnings: Sequence[str] = (),
    ) -> None:
        self.folder = folder
        self.name = folder.name
        self.side = side
        self.warnings: list[str] = list(warnings)
        self._machine = machine
        self._lock = lock
        self._journal = folder.journal(self.JOURNAL_TYPES)
        self._start_effects = start_effects
        self._started = False
        self._n_records = 0

    # ------------------------------------------------------------------ opening
    @classmethod
    def _open(cls, name: str, root: str | Path | None, **kw: Any) -> Any:
        """Reopen: check the kind, take the lock, rebuild the machine (:meth:`_rebuild`),
        replay the journal into it (a torn last line is reported in ``warnings``), rewrite
        the derived files. The lock is released again if any of it fails."""
        folder = SessionFolder(root, name).open()
        meta = folder.read_meta()
        if meta.get("kind") != cls.KIND:
            raise SessionError(
                f"session '{folder.name}' is a {meta.get('kind')} session, not {cls.KIND_PHRASE}",
                hint=f"continue it with `{folder.continue_command()}`",
            )
        cls._check_meta(folder, meta)
        lock = folder.lock()
        lock.acquire()
        try:
            warnings: list[str] = []
            if lock.warning:
                warnings.append(lock.warning)
            if folder.removed_temps:
                warnings.append(
                    f"removed {len(folder.removed_temps)} unfinished temporary file(s) left by "
                    "a process that was stopped while writing"
                )
            session = cls._rebuild(folder, lock, meta, warnings, **kw)
            result = Journal.read(folder.journal_path, types=cls.JOURNAL_TYPES)
            session.warnings.extend(f"journal.jsonl, {p}" for p in result.problems)
            session._replay(result.records)
            session._persist(force=True)
        except BaseException:
            lock.release()
            raise
        return session

    @classmethod
    def _check_meta(cls, folder: SessionFolder, meta: dict[str, Any]) -> None:
        """Refuse a meta.json this kind cannot use (before the lock is taken)."""

    @classmethod
    def _rebuild(
        cls,
        folder: SessionFolder,
        lock: SessionLock,
        meta: dict[str, Any],
        warnings: list[str],
        **kw: Any,
    ) -> Any:
        """The session object with a fresh, started machine built from the folder's files."""
        raise NotImplementedError

    def _replay(self, records: list[dict[str, Any]]) -> None:
        """Feed the journal's records to the machine in order, checking each answers the
        pending question; a record that does not fit raises SessionFileError with its line.

        A journalled recording that is on disk but cannot be replayed (its content refused by
        the reader, or past :func:`check_replayable`'s limits: an older version journalled
        it) does not stop the session: it is skipped, with the records after it that do not
        answer the question then pending (they were given about the skipped recording), and
        :attr:`warnings` says so. The robot asks for it again; the file and the journal are
        left as they are. A missing recording still stops the open (it can be restored).
        """
        path = self.folder.journal_path
        skipped: tuple[int, str, str] | None = None  # line, file, why
        after: list[int] = []
        for rec in records:
            line = int(rec["seq"])
            kind = rec["type"]
            pending = self._machine.pending
            qid = rec.get("question_id")
            if skipped is not None:
                if pending is None or qid != pending.question_id:
                    after.append(line)
                    self._n_records += 1
                    continue
                self._warn_skipped(skipped, after)
                skipped, after = None, []
            if kind in ("answer", "demonstration"):
                if pending is None:
                    raise SessionFileError(
                        path,
                        f"a {kind} is recorded after {self.REPLAY_FINISHED}",
                        line=line,
                        hint=self.REPLAY_FINISHED_HINT,
                    )
                if qid != pending.question_id:
                    raise SessionFileError(
                        path,
                        f"the record answers {qid!r} but the pending question is "
                        f"{pending.question_id!r}",
                        line=line,
                        hint=self.REPLAY_MISMATCH_HINT,
                    )
            try:
                if kind == "answer":
                    text = rec.get("text")
                    if not isinstance(text, str):
                        raise SessionFileError(path, "the answer has no 'text'", line=line)
                    self._machine.answer(text)
                elif kind == "demonstration":
                    rel = rec.get("file")
                    if not isinstance(rel, str):
                        raise SessionFileError(path, f"the {self.NOUN} has no 'file'", line=line)
                    traj, why = self._replayable_recording(rel, line)
                    if traj is not None:
                        try:
                            self._machine.demonstration(traj, rel)
                        except (MemoryError, OverflowError, FloatingPointError) as exc:
                            why = f"could not be replayed ({type(exc).__name__}: {exc})"
                    if why:
                        skipped = (line, rel, why)
                        self._n_records += 1
                        continue
                else:  # "undo": only the kinds that journal it
                    self._machine.undo()
            except self.ERROR as exc:
                raise SessionFileError(
                    path, f"cannot be replayed: {exc.message}", line=line
                ) from None
            self._replayed(rec)
            self._n_records += 1
        if skipped is not None:
            self._warn_skipped(skipped, after)

    def _warn_skipped(self, skipped: tuple[int, str, str], after: list[int]) -> None:
        line, rel, why = skipped
        tail = ""
        if after:
            lines = ", ".join(map(str, after))
            where = "line" if len(after) == 1 else "lines"
            tail = f", with the {plural(len(after), 'input')} given about it ({where} {lines})"
        self.warnings.append(
            f"journal.jsonl, line {line}: the {self.NOUN} {rel} {why}, so the session cannot "
            f"replay it; skipped{tail}. The robot asks for it again"
        )

    def _replayed(self, rec: dict[str, Any]) -> None:
        """Called after each record is replayed (the novice keeps its clock)."""

    def _replayable_recording(self, rel: str, line: int) -> tuple[Trajectory | None, str]:
        """A journalled recording for the replay: ``(trajectory, "")``, or ``(None, why)``
        when it is on disk but cannot be replayed (its content is refused by the reader, or
        it is past :func:`check_replayable`'s limits), so the replay skips it.

        A recording that is missing or cannot be read at all raises SessionFileError: it can
        be restored, and the session waits for that rather than going on without it.
        """
        full = self.folder.file(rel, source=self.folder.journal_path, line=line)
        try:
            raw = self.folder.read_bytes(rel, source=self.folder.journal_path, line=line)
        except SessionFileError as exc:
            raise self._unreadable_recording(rel, line, OSError(exc.problem)) from None
        try:
            traj = read_sdk_csv_text(raw, full).arm(self.side)
        except (BaxterTutorError, KeyError) as exc:
            problem = exc.message if isinstance(exc, BaxterTutorError) else str(exc)
            return None, f"is unusable ({problem})"
        why = check_replayable(traj, self.NOUN)
        return (None, why) if why is not None else (traj, "")

    def _unreadable_recording(self, rel: str, line: int, exc: OSError) -> SessionFileError:
        return SessionFileError(
            self.folder.journal_path,
            f"the recording {rel} cannot be read ({exc.strerror or exc})",
            line=line,
            hint=f"restore the recording; the {self.NOUN} it holds is needed to resume",
        )

    # ------------------------------------------------------------------ state
    @property
    def pending(self) -> Any:
        """The :class:`~baxter_tutor.dialogue.effects.Ask` waited on, or None."""
        return self._machine.pending

    @property
    def finished(self) -> bool:
        return self._machine.finished

    @property
    def state(self) -> str:
        """``asking``, ``awaiting_demonstration`` or ``finished`` (as in meta.json)."""
        return state_of(self._machine)

    @property
    def n_inputs(self) -> int:
        """Journal records so far."""
        return self._n_records

    # ------------------------------------------------------------------ inputs
    def start(self) -> list[Effect]:
        """The effects that open the conversation: for a session with nothing journalled
        yet, the machine's opening; for a reopened one, what puts the pending question back
        (:meth:`prompt_effects` of the machine). A finished session gives one Note."""
        self._need_open()
        first = not self._started
        self._started = True
        if self._machine.finished:
            if self._n_records == 0 and first:
                return list(self._start_effects)
            return [Note("this session is finished; nothing is left to ask")]
        if self._n_records == 0:
            return list(self._start_effects)
        return self._machine.prompt_effects()

    def _append(self, record: dict[str, Any]) -> None:
        """Journal one input (fsynced before this returns) and count it. A kind may add
        fields to every record here (the novice's ``clock``)."""
        self._journal.append(record)
        self._n_records += 1

    def feed_answer(self, text: str) -> list[Effect]:
        """A typed answer: journalled and fsynced first, then fed to the machine, then the
        derived files are rewritten. Returns the machine's effects."""
        self._need_open()
        pending = self._machine.pending
        if pending is None:
            raise self.ERROR(self.FINISHED_ANSWER)
        if not isinstance(text, str):
            raise TypeError("an answer is a str")
        self._append({"type": "answer", "text": text, "question_id": pending.question_id})
        effects = self._machine.answer(text)
        self._persist(effects)
        return effects

    def _wanted_joints(self) -> Sequence[str]:
        """The joints a recording must hold."""
        raise NotImplementedError

    def feed_demonstration(self, traj: Trajectory) -> list[Effect]:
        """The recording asked for: saved as ``recordings/rec_NNNN.csv`` (atomically), then
        its name journalled, then fed to the machine (as read back from the file, so a replay
        sees the same numbers), then the derived files are rewritten.

        Raises the machine's error (nothing written) if no recording is awaited or it lacks
        the arm's joints; TrajectoryFileError if it cannot be saved as a Baxter SDK CSV
        (fewer than 2 samples, NaN, angles past the limits).
        """
        self._need_open()
        pending = self._machine.pending
        noun = self.NOUN
        if pending is None or pending.awaiting != "demonstration":
            what = self.FINISHED_RECORDING if pending is None else f"it asks {pending.question!r}"
            raise self.ERROR(f"no {noun} was asked for: {what}")
        check_recording(
            traj,
            self._wanted_joints(),
            noun=noun,
            hint=f"record it with the {self.side} arm{self.ARM_HINT_TAIL}",
            error=self.ERROR,
        )
        why = check_replayable(traj, noun)
        if why is not None:
            raise self.ERROR(
                f"the {noun} {why}",
                hint="check the recording's time column: it counts seconds, and the recorder "
                "writes a row every 10 ms",
            )
        text = sdk_csv_text(traj)
        stored = read_sdk_csv_text(text).arm(self.side)
        rel = self.folder.save_recording(text)
        self._append(
            {
                "type": "demonstration",
                "file": rel,
                "question_id": pending.question_id,
            }
        )
        effects = self._machine.demonstration(stored, rel)
        self._persist(effects)
        return effects

    # The TUI's drivers call these names (baxter_tutor/tui/).
    feed = feed_answer
    feed_demo = feed_demonstration

    # ------------------------------------------------------------------ files
    def _need_open(self) -> None:
        if not self._lock.held:
            raise SessionError(f"session '{self.name}' is closed", hint="open it again")

    def _persist(self, effects: Sequence[Effect] = (), *, force: bool = False) -> None:
        """Rewrite the derived files after an input (``force``: all of them, on open)."""
        raise NotImplementedError

    # ------------------------------------------------------------------ closing
    def close(self) -> None:
        """Release the lock (idempotent). Everything is already on disk."""
        self._lock.release()

    def __enter__(self) -> Any:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
