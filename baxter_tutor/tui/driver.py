"""The one place where the TUI meets the session core.

The screens only talk to :class:`ExpertDriver` and :class:`NoviceDriver`. An expert driver
wraps, in order of preference:

1. ``baxter_tutor.session.expert.ExpertSession`` (the persisted session: journal, lock,
   atomic files) when it is importable, through :class:`_SessionBackend`;
2. otherwise ``baxter_tutor.dialogue.machine.ExpertDialogue`` directly (nothing is saved),
   through :class:`_DialogueBackend`.

What the TUI needs from the session object is written down as :class:`ExpertSessionLike`;
swapping in a different session class means touching only this module.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np

from baxter_tutor.trajectory import Trajectory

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
    from baxter_tutor.errors import BaxterTutorError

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
        rows.append(
            SessionRow(
                name=str(info.name),
                kind=str(getattr(info, "kind", "") or "?"),
                state=state if not info.problem else "unreadable",
                updated=str(updated)[:19].replace("T", " "),
                problem=getattr(info, "problem", None),
            )
        )
    rows.sort(key=lambda r: r.updated, reverse=True)
    return rows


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
        from baxter_tutor.session.expert import ExpertSession  # type: ignore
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
            from baxter_tutor.errors import SessionError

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
@dataclass(frozen=True)
class Subtask:
    """One subtask the novice is shown: its label (semantic condition), the joints to move
    (control condition), and the motion, shape ``(n, 7)`` in ``trajectory``."""

    index: int
    label: str
    part: str
    instruction: str
    trajectory: Trajectory


@dataclass
class NoviceDriver:
    """The minimal novice session the screen needs (issue 6 fills in scoring and the study).

    ``replays`` counts the requests to see a subtask again, per subtask index; ``attempts``
    keeps the novice's recordings in order.
    """

    participant: str
    condition: str
    subtasks: list[Subtask]
    task: str = TASK
    replays: dict[int, int] = field(default_factory=dict)
    attempts: list[Trajectory] = field(default_factory=list)

    @property
    def semantic(self) -> bool:
        return self.condition == "semantic"

    def caption(self, index: int) -> str:
        """What is shown beside the playback of subtask ``index``."""
        sub = self.subtasks[index]
        if self.semantic:
            return f"{sub.part} › {sub.label}"
        return f"move {sub.instruction}"

    def replay(self, index: int) -> Subtask:
        """A replay on request: counted."""
        self.replays[index] = self.replays.get(index, 0) + 1
        return self.subtasks[index]

    @property
    def total_replays(self) -> int:
        return sum(self.replays.values())

    def record_attempt(self, trajectory: Trajectory) -> str:
        """Keep an attempt; returns the line to show (scoring comes with issue 6)."""
        self.attempts.append(trajectory)
        return f"attempt {len(self.attempts)} recorded ({trajectory.duration:.1f} s)"


def _instruction(segment: Any) -> str:
    desc = str(getattr(segment, "description", "") or "")
    if desc:
        return desc
    moving = getattr(segment, "moving", ())
    return ", ".join(moving) if moving else "hold still"


def novice_from_hierarchy(
    hierarchy: Any, participant: str = "P01", condition: str = "semantic"
) -> NoviceDriver:
    """Subtasks from a finished expert session's hierarchy: its motions in order."""
    subtasks: list[Subtask] = []
    for k, m in enumerate(hierarchy.motions_in_order()):
        traj = getattr(m, "trajectory", None)
        if traj is None and isinstance(m, dict):
            traj = m.get("trajectory")
        get = (
            (lambda key, m=m: m.get(key))
            if isinstance(m, dict)
            else (lambda key, m=m: getattr(m, key, None))
        )
        subtasks.append(
            Subtask(
                index=k,
                label=str(get("label") or f"motion {k + 1}"),
                part=str(get("part") or TASK),
                instruction=str(get("description") or get("instruction") or ""),
                trajectory=traj,
            )
        )
    return NoviceDriver(participant=participant, condition=condition, subtasks=subtasks)


def novice_from_learned(
    learned: Any, participant: str = "P01", condition: str = "semantic"
) -> NoviceDriver:
    """Subtasks straight from a learned motion's segments (labels ``motion 1``...): what the
    screen shows before any expert session is finished, and in the snapshot test."""
    subtasks = []
    parts = PARTS
    n = len(learned.segments)
    for k, seg in enumerate(learned.segments):
        sl = learned.trajectory.slice(float(seg.start), float(seg.end))
        subtasks.append(
            Subtask(
                index=k,
                label=f"motion {k + 1}",
                part=parts[0] if k < (n + 1) // 2 else parts[1],
                instruction=_instruction(seg),
                trajectory=sl,
            )
        )
    return NoviceDriver(participant=participant, condition=condition, subtasks=subtasks)


def hold_still(q: np.ndarray, names: Sequence[str], seconds: float = 0.5) -> Trajectory:
    """A trajectory that holds pose ``q`` (shape ``(7,)``) for ``seconds`` at 100 Hz."""
    n = max(2, int(round(seconds * 100)) + 1)
    t = np.arange(n) / 100.0
    return Trajectory(t, np.tile(np.asarray(q, dtype=float), (n, 1)), tuple(names))


def novice_from_expert(
    name: str, participant: str = "P01", condition: str = "semantic", *, root: Path | None = None
) -> NoviceDriver:
    """Subtasks of a finished expert session ``name``: labels, parts, motions, in order."""
    expert = ExpertDriver.open(name, root=root)
    try:
        subtasks = []
        for k, node in enumerate(expert.hierarchy.motions_in_order()):
            moving = node.get("joints_moving") or []
            subtasks.append(
                Subtask(
                    index=k,
                    label=str(node["label"]),
                    part=str(node.get("part", TASK)),
                    instruction=str(node.get("description") or ", ".join(moving) or "hold still"),
                    trajectory=expert.dialogue.trajectory_of(str(node["id"])),
                )
            )
        task = str(expert.hierarchy.task)
    finally:
        expert.close()
    return NoviceDriver(participant=participant, condition=condition, subtasks=subtasks, task=task)
