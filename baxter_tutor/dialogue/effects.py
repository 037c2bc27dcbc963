"""What the expert dialogue asks the outside world to do.

The state machine (:mod:`baxter_tutor.dialogue.machine`) never talks, moves an arm or writes
a file itself: it returns a list of these frozen effects and each front end (the TUI, the
transcript runner, the tests) carries them out in order. Keeping the core free of I/O is what
lets a session be rebuilt exactly by replaying its journal.

Every effect has ``kind`` (a stable lower-case name) and ``to_json()`` (a JSON-ready dict, used
by ``--jsonl``); trajectories are summarised there, never embedded in full.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar, Literal

import numpy as np

from baxter_tutor.robot.trajectory import Trajectory

#: What a pending question waits for. "confirmation" is a yes/no question of the expert
#: dialogue (a known label on another motion, a new part); "rating" and "command" are the
#: novice tutoring's (baxter_tutor.tutoring.machine).
Awaiting = Literal["judgement", "label", "demonstration", "confirmation", "rating", "command"]


def _pose_list(pose: np.ndarray) -> list[float]:
    return [float(x) for x in np.asarray(pose, dtype=float).reshape(-1)]


def _frozen_pose(pose: Any) -> np.ndarray:
    a = np.array(pose, dtype=float, copy=True).reshape(-1)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class Say:
    """A robot utterance; ``text`` is spoken or printed verbatim (``Baxter: <text>``)."""

    text: str
    kind: ClassVar[str] = "say"

    def to_json(self) -> dict[str, Any]:
        return {"kind": self.kind, "text": self.text}


@dataclass(frozen=True)
class Ask:
    """A question the machine now waits on; it is also spoken like a :class:`Say`.

    ``awaiting`` says which input answers it: a typed judgement or label
    (:meth:`ExpertDialogue.answer`) or a recording (:meth:`ExpertDialogue.demonstration`).
    ``allowed`` lists the accepted answer forms for a prompt or a help line. A re-ask after a
    bad answer keeps the same ``question_id``: it is the same question, worded as a reminder.
    """

    question: str
    awaiting: Awaiting
    allowed: tuple[str, ...]
    question_id: str
    kind: ClassVar[str] = "ask"

    def to_json(self) -> dict[str, Any]:
        return {
            "kind": self.kind,
            "question": self.question,
            "awaiting": self.awaiting,
            "allowed": list(self.allowed),
            "question_id": self.question_id,
        }


@dataclass(frozen=True, eq=False)
class Play:
    """Play ``trajectory`` on the arm.

    ``segment_index`` is the learned-motion segment it comes from and ``start``/``end`` its
    span (s) in the learned motion's time; ``label`` is set when a known motion is replayed.
    """

    trajectory: Trajectory
    segment_index: int | None
    label: str | None
    start: float
    end: float
    kind: ClassVar[str] = "play"

    def to_json(self) -> dict[str, Any]:
        t = self.trajectory
        return {
            "kind": self.kind,
            "segment_index": self.segment_index,
            "label": self.label,
            "start": self.start,
            "end": self.end,
            "joint_names": list(t.joint_names),
            "n_steps": t.n_steps,
            "first": _pose_list(t.positions[0]),
            "last": _pose_list(t.positions[-1]),
        }


@dataclass(frozen=True, eq=False)
class RequestDemonstration:
    """Move the arm to ``start_pose`` (shape ``(7,)``) and record one demonstration now.

    The recording goes back to the machine through :meth:`ExpertDialogue.demonstration`.
    """

    start_pose: np.ndarray
    segment_index: int
    kind: ClassVar[str] = "request_demonstration"

    def __post_init__(self) -> None:
        object.__setattr__(self, "start_pose", _frozen_pose(self.start_pose))

    def to_json(self) -> dict[str, Any]:
        return {
            "kind": self.kind,
            "segment_index": self.segment_index,
            "start_pose": _pose_list(self.start_pose),
        }


@dataclass(frozen=True, eq=False)
class ReturnTo:
    """Move the arm to ``pose`` (shape ``(7,)``): where the last subtask ended, so that the
    next motion is played from the pose it starts at."""

    pose: np.ndarray
    kind: ClassVar[str] = "return_to"

    def __post_init__(self) -> None:
        object.__setattr__(self, "pose", _frozen_pose(self.pose))

    def to_json(self) -> dict[str, Any]:
        return {"kind": self.kind, "pose": _pose_list(self.pose)}


@dataclass(frozen=True)
class Note:
    """A dialogue-log line that is not spoken (skipped or discarded segments, undo)."""

    text: str
    kind: ClassVar[str] = "note"

    def to_json(self) -> dict[str, Any]:
        return {"kind": self.kind, "text": self.text}


@dataclass(frozen=True)
class Save:
    """State changed: persist ``what`` (``"hierarchy"``, ``"semantic_motion"``)."""

    what: tuple[str, ...]
    kind: ClassVar[str] = "save"

    def to_json(self) -> dict[str, Any]:
        return {"kind": self.kind, "what": list(self.what)}


@dataclass(frozen=True)
class Finished:
    """Every segment has been dealt with; ``summary`` is one line for the log."""

    summary: str
    kind: ClassVar[str] = "finished"

    def to_json(self) -> dict[str, Any]:
        return {"kind": self.kind, "summary": self.summary}


Effect = Say | Ask | Play | RequestDemonstration | ReturnTo | Note | Save | Finished

__all__ = [
    "Ask",
    "Awaiting",
    "Effect",
    "Finished",
    "Note",
    "Play",
    "RequestDemonstration",
    "ReturnTo",
    "Save",
    "Say",
]
