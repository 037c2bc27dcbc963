"""The one place where the TUI meets the session core.

The expert screen talks to :class:`ExpertDriver`, which wraps, in order of preference:

1. ``baxter_tutor.session.expert.ExpertSession`` (the persisted session: journal, lock,
   atomic files) when it is importable, through :class:`_SessionBackend`;
2. otherwise ``baxter_tutor.dialogue.machine.ExpertDialogue`` directly (nothing is saved),
   through :class:`_DialogueBackend`.

The novice screen uses ``baxter_tutor.session.novice.NoviceSession`` itself (made by
:func:`create_novice`, :func:`create_retention` or :func:`open_novice` here); what it needs
from it is written down as :class:`NoviceSessionLike`. What the TUI needs from the expert
session object is :class:`ExpertSessionLike`. Swapping in a different session class means
touching only this module.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

from baxter_tutor.robot.trajectory import Trajectory

TASK = "Hello, please"
PARTS = ("Hello", "Please")


# --------------------------------------------------------------------------- protocols
@runtime_checkable
class ExpertSessionLike(Protocol):
    """What the TUI needs from ``baxter_tutor.session.expert.ExpertSession``.

    ``start()`` returns the effects that open the conversation: for a new session the first
    play and question, for a reopened one the effects that put the pending question back.
    ``feed``/``feed_demo`` persist the input first, then return the machine's effects.
    ``dialogue`` is the live :class:`~baxter_tutor.dialogue.machine.ExpertDialogue`.
    """

    name: str

    def start(self) -> list[Any]: ...

    def feed(self, answer: str) -> list[Any]: ...

    def feed_demo(self, trajectory: Trajectory) -> list[Any]: ...

    def close(self) -> None: ...


def sessions_root() -> Path:
    """The sessions folder: the session layer's rule when it exists, else
    ``$BAXTER_TUTOR_SESSIONS`` or ``./sessions``."""
    try:
        from baxter_tutor.session import sessions_root as root
    except ImportError:
        return Path(os.environ.get("BAXTER_TUTOR_SESSIONS", "") or "sessions")
    return Path(root())


def check_name(name: str) -> str | None:
    """Why ``name`` cannot be a session name, or None when it can."""
    try:
        from baxter_tutor.session import validate_session_name
    except ImportError:
        return None if name.strip() and "/" not in name and ".." not in name else "not a plain name"
    from baxter_tutor.common.errors import BaxterTutorError

    try:
        validate_session_name(name)
    except BaxterTutorError as err:
        return str(err)
    return None


# --------------------------------------------------------------------------- rows
@dataclass(frozen=True)
class SessionRow:
    """One line of the home screen's resume table."""

    name: str
    kind: str
    state: str
    updated: str
    problem: str | None = None
    #: novice sessions: ``day1`` or ``retention``, the participant id and the condition
    phase: str = ""
    participant: str = ""
    condition: str = ""

    @property
    def about(self) -> str:
        """The table's "about" cell: who and what (``P01 · semantic · day 1``)."""
        if self.kind != "novice" or self.problem:
            return ""
        phase = {"day1": "day 1", "retention": "retention"}.get(self.phase, self.phase)
        return " · ".join(x for x in (self.participant, self.condition, phase) if x)

    @property
    def finished(self) -> bool:
        return self.state.startswith("finished")

    @property
    def offers_retention(self) -> bool:
        """A finished day-1 novice session: its participant's retention test can start."""
        return self.kind == "novice" and self.phase == "day1" and self.finished


def list_saved(root: Path | None = None) -> list[SessionRow]:
    """Saved sessions under ``root`` (default :func:`sessions_root`), newest first; empty
    when the session layer is not there yet or the folder does not exist."""
    root = Path(root) if root is not None else sessions_root()
    try:
        from baxter_tutor.session import list_sessions
    except ImportError:
        return []
    if not root.is_dir():
        return []
    rows = []
    for info in list_sessions(root):
        updated = getattr(info, "updated", "") or ""
        state = str(getattr(info, "state", "") or "")
        if getattr(info, "in_use", None) is not None:
            state = f"{state} (in use)"
        kind = str(getattr(info, "kind", "") or "?")
        extra: dict[str, str] = {}
        if kind == "novice" and not info.problem:
            extra = _novice_details(root, str(info.name))
        rows.append(
            SessionRow(
                name=str(info.name),
                kind=kind,
                state=state if not info.problem else "unreadable",
                updated=str(updated)[:19].replace("T", " "),
                problem=getattr(info, "problem", None),
                **extra,
            )
        )
    rows.sort(key=lambda r: r.updated, reverse=True)
    return rows


def _novice_details(root: Path, name: str) -> dict[str, str]:
    """Phase, participant and condition from a novice session's meta.json ({} if unreadable)."""
    from baxter_tutor.common.errors import BaxterTutorError
    from baxter_tutor.session.folder import SessionFolder

    try:
        meta = SessionFolder(root, name).read_meta()
    except (BaxterTutorError, OSError):
        return {}
    return {k: str(meta.get(k) or "") for k in ("phase", "participant", "condition")}


def next_free_name(prefix: str = "expert", root: Path | None = None) -> str:
    """``expert-1``, ``expert-2``, ...: the first name with no folder under ``root``."""
    root = Path(root) if root is not None else sessions_root()
    k = 1
    while (root / f"{prefix}-{k}").exists():
        k += 1
    return f"{prefix}-{k}"


# --------------------------------------------------------------------------- backends
class _DialogueBackend:
    """ExpertDialogue driven directly, in memory (used until the session layer exists)."""

    persisted = False

    def __init__(self, name: str, learned: Any, task: str, parts: Sequence[str]) -> None:
        from baxter_tutor.dialogue.machine import ExpertDialogue

        self.name = name
        self.learned = learned
        self.dialogue = ExpertDialogue(
            learned.trajectory, learned.segments, task=task, parts=tuple(parts)
        )

    def start(self) -> list[Any]:
        return list(self.dialogue.start())

    def feed(self, answer: str) -> list[Any]:
        return list(self.dialogue.answer(answer))

    def feed_demo(self, trajectory: Trajectory) -> list[Any]:
        return list(self.dialogue.demonstration(trajectory))

    def undo(self) -> list[Any]:
        return list(self.dialogue.undo())

    def close(self) -> None:
        pass


class _SessionBackend:
    """``ExpertSession`` behind the same surface."""

    persisted = True

    def __init__(self, session: Any) -> None:
        self.session = session
        self.name = str(session.name)

    @property
    def dialogue(self) -> Any:
        return self.session.dialogue

    @property
    def learned(self) -> Any:
        return getattr(self.session, "learned", None)

    def start(self) -> list[Any]:
        return list(self.session.start())

    def feed(self, answer: str) -> list[Any]:
        return list(self.session.feed(answer))

    def feed_demo(self, trajectory: Trajectory) -> list[Any]:
        return list(self.session.feed_demo(trajectory))

    def undo(self) -> list[Any]:
        undo = getattr(self.session, "undo", None)
        if undo is None:
            from baxter_tutor.dialogue.effects import Note

            return [Note("undo is not available: every answer is saved as soon as it is given")]
        return list(undo())

    def close(self) -> None:
        self.session.close()


def _session_class() -> Any | None:
    try:
        from baxter_tutor.session.expert import ExpertSession
    except ImportError:
        return None
    return ExpertSession


# --------------------------------------------------------------------------- the driver
class ExpertDriver:
    """An expert session as the expert screen sees it.

    Construct with :meth:`create` (learns from the demonstrations: seconds, so call it from a
    thread worker) or :meth:`open` (rebuilds a saved one).
    """

    def __init__(self, backend: Any) -> None:
        self._backend = backend
        self.name: str = backend.name

    # ---- construction
    @classmethod
    def create(
        cls,
        name: str,
        *,
        demos: Sequence[Trajectory] | None = None,
        task: str = TASK,
        parts: Sequence[str] = PARTS,
        root: Path | None = None,
    ) -> ExpertDriver:
        """A new session named ``name`` learned from ``demos`` (default: the bundled ones)."""
        if demos is None:
            from baxter_tutor.data import default_demos

            demos = default_demos()
        session_cls = _session_class()
        if session_cls is not None:
            kwargs: dict[str, Any] = {"task": task, "parts": tuple(parts)}
            if root is not None:
                kwargs["root"] = root
            return cls(_SessionBackend(session_cls.create(name, list(demos), **kwargs)))
        from baxter_tutor.learning.pipeline import learn_motion

        learned = learn_motion(list(demos))
        return cls(_DialogueBackend(name, learned, task, parts))

    @classmethod
    def open(cls, name: str, *, root: Path | None = None) -> ExpertDriver:
        """Reopen a saved session at its pending question (needs the session layer)."""
        session_cls = _session_class()
        if session_cls is None:
            from baxter_tutor.common.errors import SessionError

            raise SessionError("saved sessions need baxter_tutor.session.expert (not built yet)")
        kwargs: dict[str, Any] = {} if root is None else {"root": root}
        return cls(_SessionBackend(session_cls.open(name, **kwargs)))

    # ---- state
    @property
    def persisted(self) -> bool:
        """Whether answers are written to disk as they are given."""
        return bool(self._backend.persisted)

    @property
    def dialogue(self) -> Any:
        return self._backend.dialogue

    @property
    def pending(self) -> Any:
        """The question waited on (an ``Ask``) or None."""
        return self.dialogue.pending

    @property
    def finished(self) -> bool:
        return bool(self.dialogue.finished)

    @property
    def hierarchy(self) -> Any:
        return self.dialogue.hierarchy

    @property
    def current_index(self) -> int:
        return int(self.dialogue.current_index)

    @property
    def parts(self) -> tuple[str, ...]:
        """The task's parts so far, in order (declared, then started in the dialogue)."""
        parts = getattr(self.dialogue, "parts", None)
        return tuple(parts if parts is not None else self.hierarchy.parts)

    @property
    def current_part(self) -> str:
        """The part the next name joins (the dialogue's current part)."""
        return str(getattr(self.dialogue, "current_part", "") or "")

    @property
    def n_segments(self) -> int:
        segs = getattr(self.dialogue, "segments", None)
        if segs is None and self._backend.learned is not None:
            segs = self._backend.learned.segments
        return len(segs) if segs is not None else 0

    def segment_description(self, index: int | None) -> str:
        """The learned segment's description (``"s1 up, e1 bends"``) or ``""``."""
        if index is None:
            return ""
        segs = getattr(self.dialogue, "segments", None)
        if segs is None and self._backend.learned is not None:
            segs = self._backend.learned.segments
        if segs is None or not 0 <= index < len(segs):
            return ""
        return str(getattr(segs[index], "description", ""))

    # ---- inputs
    def start(self) -> list[Any]:
        return self._backend.start()

    def answer(self, text: str) -> list[Any]:
        return self._backend.feed(text)

    def demonstration(self, trajectory: Trajectory) -> list[Any]:
        return self._backend.feed_demo(trajectory)

    def undo(self) -> list[Any]:
        return self._backend.undo()

    def close(self) -> None:
        self._backend.close()


# --------------------------------------------------------------------------- novice
@runtime_checkable
class NoviceSessionLike(Protocol):
    """What the novice screen uses of ``baxter_tutor.session.novice.NoviceSession``.

    ``start()`` gives the opening effects (or the re-prompt of a reopened session);
    ``feed_answer`` (a typed line or command: ``replay N``, ``practice``, ``perform``,
    ``cancel``, the proficiency) and ``feed_demonstration`` (the recorded attempt, scored)
    journal the input first and return the tutoring's effects. Also read: ``name``,
    ``participant``, ``condition``, ``phase``, ``semantic``, ``task``, ``subtasks``
    (``TeachingSubtask``: ``index``, ``label``, ``part``, ``instruction``, ``trajectory``),
    ``pending``, ``finished``, ``replays``, ``total_replays``, ``warnings`` and ``tutoring``
    (``practice_attempts``, ``performance``, ``offered_replay``, ``proficiency``).
    """

    name: str
    participant: str
    condition: str
    phase: str

    def start(self) -> list[Any]: ...

    def feed_answer(self, text: str) -> list[Any]: ...

    def feed_demonstration(self, traj: Trajectory) -> list[Any]: ...

    def close(self) -> None: ...


Clock = Callable[[], datetime]


def novice_name(participant: str) -> tuple[str, str | None]:
    """The day-1 session's name, ``novice-<participant>``, and why it cannot be made (None
    when it can): the session layer's one rule, as ``baxter-tutor novice`` applies it
    (:func:`baxter_tutor.session.opener.novice_session_name`: an empty id, control
    characters, a long id or one that makes no plain name are refused, with the hint)."""
    from baxter_tutor.common.errors import BaxterTutorError
    from baxter_tutor.session.opener import novice_session_name

    try:
        return novice_session_name(participant), None
    except BaxterTutorError as err:
        return f"novice-{participant.strip()}", str(err)


def finished_experts(root: Path | None = None) -> list[str]:
    """Names of the finished expert sessions under ``root`` (newest first): what a novice
    session can be taught from."""
    return [r.name for r in list_saved(root) if r.kind == "expert" and not r.problem and r.finished]


def create_novice(
    name: str,
    *,
    expert: str,
    participant: str,
    condition: str,
    proficiency: int | None,
    strategies: Sequence[str] = (),
    root: Path | None = None,
    clock: Clock | None = None,
) -> Any:
    """A new day-1 ``NoviceSession`` taught from the finished expert session ``expert``
    (reads the expert's files, may replay its journal: call it from a thread worker), with
    the teaching ``strategies`` on (docs/tutoring.md; none by default, as in the paper).
    The options are checked by the one novice opener, as ``baxter-tutor novice`` does."""
    from baxter_tutor.session.opener import open_novice, plan_novice

    plan = plan_novice(
        name=name,
        expert=expert,
        participant=participant,
        condition=condition,
        proficiency=proficiency,
        strategies=tuple(strategies),
        root=root,
    )
    if plan.action != "create":
        from baxter_tutor.common.errors import SessionError

        raise SessionError(f"session {name} exists already: resume it from the table")
    return open_novice(plan, root=root, clock=clock)


def open_novice(name: str, *, root: Path | None = None, clock: Clock | None = None) -> Any:
    """Reopen a saved ``NoviceSession`` (replays and re-scores its journal: a worker's job)."""
    from baxter_tutor.session.opener import NovicePlan, open_novice

    return open_novice(NovicePlan("resume", name), root=root, clock=clock)


def create_retention(
    participant: str,
    *,
    day1: str | None = None,
    root: Path | None = None,
    clock: Clock | None = None,
) -> Any:
    """The retention test of ``participant`` (new, or the unfinished one); its ``warnings``
    carry the gap warning when it comes sooner than the minimum."""
    from baxter_tutor.session.opener import open_or_create_novice

    return open_or_create_novice(retention=participant, day1=day1, root=root, clock=clock)


@dataclass(frozen=True)
class RetentionInfo:
    """What the home screen says before a retention test: the day-1 session, when its
    performance was recorded, the gap until now and the minimum (days)."""

    day1: str
    participant: str
    condition: str
    performed_at: str | None
    gap_days: float | None
    min_gap_days: float

    @property
    def too_soon(self) -> bool:
        return self.gap_days is not None and self.gap_days < self.min_gap_days


def retention_info(
    day1: str, *, root: Path | None = None, clock: Clock | None = None
) -> RetentionInfo:
    """Read the finished day-1 session's files (no lock, nothing written) for the gap."""
    import json

    from baxter_tutor.session.folder import SessionFolder
    from baxter_tutor.session.novice import SCORES, min_gap_days
    from baxter_tutor.tutoring.clock import days_between
    from baxter_tutor.tutoring.clock import now as clock_now

    folder = SessionFolder(root, day1)
    meta = folder.read_meta()
    performed_at: str | None = None
    try:
        doc = json.loads((folder.path / SCORES).read_text(encoding="utf-8"))
        performed_at = (doc.get("performance") or {}).get("recorded_at")
    except (OSError, ValueError, AttributeError):
        performed_at = None
    gap = None
    if performed_at:
        try:
            gap = days_between(str(performed_at), (clock or clock_now)())
        except Exception:  # noqa: BLE001 - an unreadable time only loses the estimate
            gap = None
    try:
        minimum = min_gap_days()
    except Exception:  # noqa: BLE001 - a bad $BAXTER_TUTOR_MIN_GAP_DAYS is reported later
        minimum = 2.0
    return RetentionInfo(
        day1=day1,
        participant=str(meta.get("participant", "")),
        condition=str(meta.get("condition", "")),
        performed_at=None if performed_at is None else str(performed_at),
        gap_days=gap,
        min_gap_days=minimum,
    )


def make_oracle_expert(name: str, *, root: Path | None = None) -> str:
    """A finished expert session ``name`` on the bundled demonstrations, answered by the
    simulated expert (what ``baxter-tutor expert --oracle`` does, without the simulator).
    Returns its name."""
    from baxter_tutor.session.expert import ExpertSession
    from baxter_tutor.study.oracle import complete_expert_session

    session = ExpertSession.create(name, root=root)
    try:
        complete_expert_session(session)
    finally:
        session.close()
    return name
