"""The expert dialogue (the paper's section 3.1.2) as a deterministic state machine.

For each segment of the learned motion, in order, the machine plays it and asks
"Is the motion correct?"; the answers keep, rename, replace (by a demonstration) or discard
the segment and grow a :class:`~baxter_tutor.dialogue.hierarchy.SemanticHierarchy`. The full
protocol, the accepted answers and the rules are in docs/dialogue.md.

The machine does no I/O: :meth:`ExpertDialogue.start`, :meth:`~ExpertDialogue.answer`,
:meth:`~ExpertDialogue.demonstration` and :meth:`~ExpertDialogue.undo` return lists of
effects (:mod:`baxter_tutor.dialogue.effects`) for a front end to carry out. Given the same
learned motion and the same inputs in the same order it reaches the same state, so a session
is resumed by replaying its journal into a fresh machine.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, Literal, Protocol

import numpy as np

from baxter_tutor.common.errors import SessionError
from baxter_tutor.dialogue.answers import (
    MAX_LABEL_LENGTH,
    Answer,
    clean_label,
    normalize_label,
    parse_answer,
    parse_label,
)
from baxter_tutor.dialogue.effects import (
    Ask,
    Awaiting,
    Effect,
    Finished,
    Note,
    Play,
    RequestDemonstration,
    ReturnTo,
    Save,
    Say,
)
from baxter_tutor.dialogue.hierarchy import SemanticHierarchy
from baxter_tutor.robot.joints import CONTROL_HZ, short_name, velocity_for
from baxter_tutor.robot.trajectory import Trajectory

# The protocol's verbatim phrases (issue 4; the paper's section 3.1.2).
Q_CORRECT = "Is the motion correct?"
Q_NAME = "What is the name of this motion?"
Q_DEMO = "Please show me the demonstration?"
SAY_KNOWN = "I know this motion"
SAY_NEW = "Sorry, this is new to me"

# Re-asks after an answer that does not fit.
REASK_JUDGEMENT = "Please answer yes, no or unimportant (or give the motion's name)."
REASK_NAME = (
    f"Please give the motion's name (up to {MAX_LABEL_LENGTH} characters with at least one "
    "letter), or Part: name."
)
REASK_EMPTY = "The name cannot be empty."
REASK_DEMO = (
    "Please show me the demonstration with the gamepad (or answer unimportant to discard "
    "this motion)."
)

ALLOWED_JUDGEMENT: tuple[str, ...] = ("yes", "no", "unimportant", "<name>", "<part>: <name>")
ALLOWED_LABEL: tuple[str, ...] = ("<name>", "<part>: <name>")
ALLOWED_DEMO: tuple[str, ...] = ("<demonstration>", "unimportant")

#: Still segments (every joint class 2) shorter than this (s) are not asked about.
DEFAULT_STILL_THRESHOLD = 1.0
#: Transitions inserted between pieces of the semantic motion move at most at this fraction
#: of each joint's velocity limit on average (the cosine profile peaks at pi/2 times that).
TRANSITION_SPEED_FRACTION = 0.5
#: A demonstrated joint "moves" when its range exceeds this (rad).
MOVING_RANGE = 0.02
#: Poses closer than this (rad, every joint) are the same sample when pieces are joined.
JOIN_TOLERANCE = 1e-9

Stage = Literal["new", "judgement", "label", "demonstration", "finished"]


class DialogueError(SessionError):
    """An input the dialogue cannot take now (a demonstration nobody asked for, an answer
    after the end, a demonstration without the learned motion's joints)."""


class SegmentLike(Protocol):
    """What the machine reads from a :class:`baxter_tutor.learning.segmentation.Segment`."""

    @property
    def index(self) -> int: ...
    @property
    def start(self) -> float: ...
    @property
    def end(self) -> float: ...
    @property
    def classes(self) -> tuple[int, ...]: ...
    @property
    def description(self) -> str: ...
    @property
    def moving(self) -> tuple[str, ...]: ...


@dataclass(frozen=True)
class _Input:
    kind: Literal["answer", "demonstration"]
    text: str = ""
    trajectory: Trajectory | None = None
    file: str | None = None


class QuestionMachine:
    """What the expert dialogue and the novice tutoring share: a ``_stage`` (``"new"``
    before :meth:`start`, ``"finished"`` at the end) and one pending question ``_pending``.

    Subclasses name their error type and the two sentences :meth:`_need_question` raises.
    """

    ERROR: ClassVar[type[SessionError]] = SessionError
    NOT_STARTED: ClassVar[str] = "the conversation has not started"
    FINISHED: ClassVar[str] = "the conversation is finished"
    _stage: str
    _pending: Ask | None

    @property
    def pending(self) -> Ask | None:
        """The question waiting for an answer (``None`` before start and when finished)."""
        return self._pending

    @property
    def awaiting(self) -> str | None:
        """What the pending question waits for (its ``awaiting``), or ``None``."""
        return None if self._pending is None else self._pending.awaiting

    @property
    def finished(self) -> bool:
        return self._stage == "finished"

    @property
    def started(self) -> bool:
        return self._stage != "new"

    def _need_question(self) -> None:
        if self._stage == "new":
            raise self.ERROR(self.NOT_STARTED, hint="call start() first")
        if self._stage == "finished":
            raise self.ERROR(self.FINISHED)


def check_recording(
    traj: Trajectory,
    wanted: Sequence[str],
    *,
    noun: str,
    hint: str,
    error: type[SessionError],
) -> None:
    """Refuse a recording (``noun``: "demonstration", "attempt") that lacks any joint of
    ``wanted`` (``hint`` says how to record it) or has fewer than 2 samples over a positive
    time, raising ``error``: what every machine and session checks before taking one."""
    missing = [n for n in wanted if n not in traj.joint_names]
    if missing:
        raise error(f"the {noun} lacks the joints {missing}", hint=hint)
    if traj.n_steps < 2 or traj.duration <= 0:
        raise error(f"the {noun} needs at least 2 samples over a positive time")


def trajectory_file_for(segment_index: int) -> str:
    """The session-relative CSV name of a kept subtask's trajectory."""
    return f"motions/segment_{segment_index:03d}.csv"


class ExpertDialogue(QuestionMachine):
    """Query-driven learning over the segments of one learned motion.

    Parameters
    ----------
    learned_trajectory : Trajectory, shape ``(n_steps, n_joints)``
        The DBA-learned motion (the arm's 7 joints, 100 Hz).
    segments : sequence of Segment
        Its segments in time order (``index``, ``start``, ``end``, ``classes``,
        ``description``, ``moving``), as :mod:`baxter_tutor.learning.segmentation` makes them.
    task, parts : str, sequence of str
        The primary task and its parts (secondary tasks); labels join the current part, which
        starts as the first and changes when a label is written ``Part: label``.
    still_threshold : float
        Segments in which no joint moves and that are shorter than this (s) are skipped.
    """

    ERROR = DialogueError
    NOT_STARTED = "the dialogue has not started"
    FINISHED = "the dialogue is finished; no question is waiting"

    def __init__(
        self,
        learned_trajectory: Trajectory,
        segments: Sequence[SegmentLike],
        *,
        task: str = "Hello, please",
        parts: Sequence[str] = ("Hello", "Please"),
        still_threshold: float = DEFAULT_STILL_THRESHOLD,
    ) -> None:
        if learned_trajectory.n_steps < 2:
            raise DialogueError("the learned motion needs at least 2 samples")
        task = clean_label(task)
        parts = tuple(clean_label(p) for p in parts)
        if not task:
            raise DialogueError("the task needs a name")
        if not parts or any(not p for p in parts):
            raise DialogueError("the task needs at least one part, and parts need names")
        if len({normalize_label(p) for p in parts}) != len(parts):
            raise DialogueError(f"two parts have the same name: {list(parts)}")
        if any(":" in p for p in parts):
            raise DialogueError("a part name cannot contain ':' (it separates part and label)")
        segs = list(segments)
        tol = 1e-6
        for a, b in zip(segs, segs[1:], strict=False):
            if b.start < a.start or a.index == b.index:
                raise DialogueError("segments must be in time order with distinct indices")
        for s in segs:
            if not s.end > s.start:
                raise DialogueError(f"segment {s.index} is empty ({s.start}..{s.end} s)")
            if s.start < learned_trajectory.start - tol or s.end > learned_trajectory.end + tol:
                raise DialogueError(
                    f"segment {s.index} ({s.start}..{s.end} s) lies outside the learned motion "
                    f"({learned_trajectory.start}..{learned_trajectory.end} s)"
                )
        if still_threshold < 0:
            raise DialogueError("still_threshold must be >= 0")
        self._learned = learned_trajectory
        self._segments = segs
        self._task = task
        self._parts = parts
        self._still_threshold = float(still_threshold)
        self._names = learned_trajectory.joint_names
        self._vmax = velocity_for(list(self._names))
        self._reset()

    # ------------------------------------------------------------------ state
    def _reset(self) -> None:
        self._stage: Stage = "new"
        self._pos = 0
        self._pending: Ask | None = None
        self._part = 0
        self._hier = SemanticHierarchy(self._task, self._parts)
        self._pieces: dict[str, tuple[int, Trajectory]] = {}  # node id -> (position, traj)
        self._demo: Trajectory | None = None
        self._demo_file: str | None = None
        self._inputs: list[_Input] = []
        self._history: list[dict[str, Any]] = []

    # pending, awaiting (``"judgement"``, ``"label"``, ``"demonstration"`` or None),
    # finished, started: QuestionMachine.
    @property
    def hierarchy(self) -> SemanticHierarchy:
        """The hierarchy built so far (live object: read it, do not edit it)."""
        return self._hier

    @property
    def current_index(self) -> int:
        """Position in ``segments`` of the segment being asked about (``len(segments)`` when
        finished)."""
        return self._pos

    @property
    def current_segment(self) -> SegmentLike | None:
        return self._segments[self._pos] if self._pos < len(self._segments) else None

    @property
    def current_part(self) -> str:
        return self._parts[self._part]

    @property
    def segments(self) -> tuple[SegmentLike, ...]:
        return tuple(self._segments)

    @property
    def learned_trajectory(self) -> Trajectory:
        return self._learned

    @property
    def history(self) -> list[dict[str, Any]]:
        """The inputs fed so far, JSON-ready, in order (an undone input is removed).

        ``{"type": "answer", "text", "question_id"}`` or ``{"type": "demonstration",
        "question_id", "file", "n_steps", "duration"}``.
        """
        return [dict(h) for h in self._history]

    def trajectories(self) -> dict[str, Trajectory]:
        """``trajectory_file`` name -> trajectory of every kept subtask (the learned slice in
        the learned motion's time, or the demonstration as recorded), for the session layer
        to write beside the hierarchy."""
        out: dict[str, Trajectory] = {}
        for node_id, (_, traj) in self._pieces.items():
            out[self._hier.node(node_id)["trajectory_file"]] = traj
        return out

    def trajectory_of(self, node_id: str) -> Trajectory:
        """The stored trajectory of a motion or repeat node."""
        return self._pieces[node_id][1]

    # ------------------------------------------------------------------ inputs
    def start(self) -> list[Effect]:
        """Begin: play the first segment worth asking about and ask about it."""
        if self._stage != "new":
            raise DialogueError("the dialogue has already started")
        self._pos = -1
        self._stage = "judgement"
        return _merge_saves(self._advance())

    def answer(self, text: str) -> list[Effect]:
        """A typed answer to the pending question (see docs/dialogue.md for what is accepted)."""
        self._need_question()
        assert self._pending is not None
        self._inputs.append(_Input("answer", text=text))
        self._history.append(
            {"type": "answer", "text": text, "question_id": self._pending.question_id}
        )
        if self._stage == "judgement":
            return _merge_saves(self._on_judgement(text))
        if self._stage == "label":
            return _merge_saves(self._on_label(text))
        return _merge_saves(self._on_demo_text(text))

    def demonstration(self, traj: Trajectory, file: str | None = None) -> list[Effect]:
        """The recording asked for by :class:`RequestDemonstration`; it replaces the segment.

        ``traj`` must hold the learned motion's joints (others are dropped). ``file`` is where
        the session layer stored it (kept in the history and the hierarchy node).
        """
        self._need_question()
        assert self._pending is not None
        if self._stage != "demonstration":
            raise DialogueError(
                f"no demonstration was asked for: the robot is waiting for a {self._stage}",
                hint=f"answer the question: {self._pending.question}",
            )
        check_recording(
            traj,
            self._names,
            noun="demonstration",
            hint="record it with the same arm as the learned motion",
            error=DialogueError,
        )
        self._inputs.append(_Input("demonstration", trajectory=traj, file=file))
        self._history.append(
            {
                "type": "demonstration",
                "question_id": self._pending.question_id,
                "file": file,
                "n_steps": traj.n_steps,
                "duration": traj.duration,
            }
        )
        self._demo = traj.select(list(self._names))
        self._demo_file = file
        self._stage = "label"
        return [self._ask(Q_NAME, "label")]

    def undo(self) -> list[Effect]:
        """Take back the last input: rebuild from the inputs before it, re-ask what is pending."""
        if self._stage == "new":
            raise DialogueError("the dialogue has not started")
        if not self._inputs:
            return [Note("nothing to undo")]
        inputs = self._inputs[:-1]
        last = self._inputs[-1]
        self._reset()
        self.start()
        for inp in inputs:
            if inp.kind == "answer":
                self.answer(inp.text)
            else:
                assert inp.trajectory is not None
                self.demonstration(inp.trajectory, inp.file)
        what = f"the answer {last.text!r}" if last.kind == "answer" else "the demonstration"
        return [Note(f"undid {what}"), self._save(), *self.prompt_effects()]

    def prompt_effects(self) -> list[Effect]:
        """What to show again to put the pending question back in front of the expert (after
        undo or on resume): the segment's Play, the demonstration request, the Ask."""
        if self._pending is None:
            return []
        seg = self._segments[self._pos]
        out: list[Effect] = []
        if self._stage == "judgement":
            out.append(self._play_segment(seg))
        out.append(self._pending)
        if self._stage == "demonstration":
            out.append(RequestDemonstration(self._demo_start_pose(seg), seg.index))
        return out

    # ------------------------------------------------------------------ handlers
    def _on_judgement(self, text: str) -> list[Effect]:
        ans = parse_answer(text, self._parts)
        seg = self._segments[self._pos]
        if ans.kind == "yes":
            self._stage = "label"
            return [self._ask(Q_NAME, "label")]
        if ans.kind == "no":
            self._stage = "demonstration"
            return [
                self._ask(Q_DEMO, "demonstration"),
                RequestDemonstration(self._demo_start_pose(seg), seg.index),
            ]
        if ans.kind == "unimportant":
            return self._discard(seg)
        if ans.kind == "label":
            assert ans.label is not None
            return self._name(ans.label, ans.part)
        if ans.kind == "empty" and ans.part is None:
            return [self._reask(REASK_JUDGEMENT)]  # a blank line
        return [self._reask(self._problem_text(ans) + REASK_JUDGEMENT)]

    def _on_label(self, text: str) -> list[Effect]:
        ans = parse_label(text, self._parts)
        if ans.kind == "label":
            assert ans.label is not None
            return self._name(ans.label, ans.part)
        if ans.kind == "empty" or ans.problem == "unknown_part":
            return [self._reask(self._problem_text(ans) + Q_NAME)]
        return [self._reask(REASK_NAME)]

    def _on_demo_text(self, text: str) -> list[Effect]:
        ans = parse_answer(text, self._parts)
        if ans.kind == "unimportant":
            seg = self._segments[self._pos]
            return self._discard(seg, returning=True)
        return [self._reask(REASK_DEMO)]

    def _problem_text(self, ans: Answer) -> str:
        if ans.problem == "unknown_part":
            return f"There is no part {ans.part!r} (the parts are {', '.join(self._parts)}). "
        if ans.kind == "empty":
            return REASK_EMPTY + " "
        return ""

    # ------------------------------------------------------------------ actions
    def _ask(self, question: str, awaiting: Awaiting) -> Ask:
        seg = self._segments[self._pos]
        allowed = {
            "judgement": ALLOWED_JUDGEMENT,
            "label": ALLOWED_LABEL,
            "demonstration": ALLOWED_DEMO,
        }[awaiting]
        ask = Ask(question, awaiting, allowed, f"segment-{seg.index}/{awaiting}")
        self._pending = ask
        return ask

    def _reask(self, question: str) -> Ask:
        assert self._pending is not None
        return self._ask(question, self._pending.awaiting)

    def _play_segment(self, seg: SegmentLike) -> Play:
        return Play(self._learned.slice(seg.start, seg.end), seg.index, None, seg.start, seg.end)

    def _save(self) -> Save:
        return Save(("hierarchy", "semantic_motion") if self._pieces else ("hierarchy",))

    def _demo_start_pose(self, seg: SegmentLike) -> np.ndarray:
        """Where the last kept subtask ended; before any is kept, where this segment starts in
        the learned motion (the end of the previous segment)."""
        if self._pieces:
            last = max(self._pieces.values(), key=lambda pt: pt[0])[1]
            return np.array(last.positions[-1])
        return np.asarray(self._learned.at(seg.start))

    def _is_still_and_short(self, seg: SegmentLike) -> bool:
        still = all(int(c) == 2 for c in seg.classes)
        return still and (seg.end - seg.start) < self._still_threshold

    def _discard(self, seg: SegmentLike, *, returning: bool = False) -> list[Effect]:
        self._hier.mark_discarded(seg.index)
        out: list[Effect] = [Note(f"discarded segment {seg.index} (unimportant)"), self._save()]
        if returning:
            out.append(ReturnTo(self._learned.at(seg.end)))
        return out + self._advance()

    def _name(self, label: str, part: str | None) -> list[Effect]:
        if part is not None:
            self._part = self._parts.index(part)
        seg = self._segments[self._pos]
        demo = self._demo
        piece = demo if demo is not None else self._learned.slice(seg.start, seg.end)
        if demo is not None:
            moving = [
                short_name(n)
                for n, lo, hi in zip(
                    self._names, demo.positions.min(0), demo.positions.max(0), strict=True
                )
                if hi - lo > MOVING_RANGE
            ]
            description = "demonstrated: " + (", ".join(moving) + " move" if moving else "hold")
        else:
            moving = [short_name(n) for n in seg.moving]
            description = seg.description
        attrs: dict[str, Any] = {
            "label": label,
            "part": self.current_part,
            "segment_index": seg.index,
            "source": "demonstration" if demo is not None else "learned",
            "start": seg.start,
            "end": seg.end,
            "duration": piece.duration,
            "description": description,
            "joints_moving": moving,
            "trajectory_file": trajectory_file_for(seg.index),
            "start_pose": piece.positions[0],
            "end_pose": piece.positions[-1],
            "recording": self._demo_file if demo is not None else None,
        }
        known = self._hier.find_label(label)
        out: list[Effect]
        if known is not None:
            stored = self._hier.node(known)
            attrs["label"] = stored["label"]
            node_id = self._hier.add_repeat(repeats=known, **attrs)
            out = [
                Say(SAY_KNOWN),
                Play(
                    self.trajectory_of(known),
                    stored["segment_index"],
                    stored["label"],
                    stored["start"],
                    stored["end"],
                ),
            ]
        else:
            node_id = self._hier.add_motion(**attrs)
            out = [Say(SAY_NEW)]
        self._pieces[node_id] = (self._pos, piece)
        out.append(self._save())
        if demo is not None or known is not None:
            # The arm is where the demonstration or the replayed stored motion ended: go back
            # to where this subtask ends in the learned motion, where the next one starts.
            out.append(ReturnTo(self._learned.at(seg.end)))
        return out + self._advance()

    def _advance(self) -> list[Effect]:
        """Move to the next segment worth asking about; play it and ask, or finish."""
        out: list[Effect] = []
        self._demo = None
        self._demo_file = None
        self._pos += 1
        skipped = False
        while self._pos < len(self._segments):
            seg = self._segments[self._pos]
            if not self._is_still_and_short(seg):
                break
            self._hier.mark_skipped(seg.index)
            out.append(
                Note(f"skipped segment {seg.index} ({seg.end - seg.start:.2f} s, no joint moves)")
            )
            skipped = True
            self._pos += 1
        if skipped:
            out.append(self._save())
        if self._pos >= len(self._segments):
            self._stage = "finished"
            self._pending = None
            if not skipped:
                out.append(self._save())
            out.append(Finished(self._summary()))
            return out
        self._stage = "judgement"
        seg = self._segments[self._pos]
        out.append(self._play_segment(seg))
        out.append(self._ask(Q_CORRECT, "judgement"))
        return out

    def _summary(self) -> str:
        subtasks = self._hier.motions_in_order()
        n_new = sum(1 for m in subtasks if m["kind"] == "motion")
        n_rep = len(subtasks) - n_new
        n_demo = sum(1 for m in subtasks if m["source"] == "demonstration")
        return (
            f"{len(subtasks)} subtasks kept ({n_new} new, {n_rep} repeated, {n_demo} "
            f"demonstrated); {len(self._hier.discarded)} discarded as unimportant; "
            f"{len(self._hier.skipped)} skipped (still)"
        )

    # ------------------------------------------------------------------ semantic motion
    @property
    def has_semantic_motion(self) -> bool:
        """True once at least one subtask is kept (before that there is nothing to join)."""
        return bool(self._pieces)

    def semantic_motion(self) -> Trajectory:
        """The kept and re-demonstrated subtasks joined in order into one trajectory.

        Each piece is resampled to 100 Hz (never faster than recorded); where two pieces do
        not meet, or anywhere one sample is farther from the next than a joint can move in
        one control period at its velocity limit, a cosine-profile transition at
        :data:`TRANSITION_SPEED_FRACTION` of the limits is inserted. Times start at 0; joints
        are the learned motion's, grippers are carried when the learned motion has them.
        Shape ``(n_steps, n_joints)``. Raises DialogueError when nothing is kept yet.
        """
        if not self._pieces:
            raise DialogueError("no motion has been kept yet, so there is no semantic motion")
        dt = 1.0 / CONTROL_HZ
        grip_keys = sorted(self._learned.grippers)
        nj = len(self._names)
        chunks: list[np.ndarray] = []
        for pos, piece in sorted(self._pieces.values(), key=lambda pt: pt[0]):
            n = max(2, math.ceil(piece.duration / dt - 1e-9) + 1)
            tt = np.linspace(piece.start, piece.end, n)
            cols = [piece.at(tt)]
            seg_start = self._segments[pos].start
            for k in grip_keys:
                src = piece.grippers.get(k)
                if src is None:
                    g0 = float(np.interp(seg_start, self._learned.times, self._learned.grippers[k]))
                    cols.append(np.full((n, 1), g0))
                else:
                    cols.append(np.interp(tt, piece.times, src).reshape(-1, 1))
            block = np.hstack(cols)
            if chunks and np.all(np.abs(block[0, :nj] - chunks[-1][-1, :nj]) <= JOIN_TOLERANCE):
                block = block[1:]
            chunks.append(block)
        q = _bridge(np.vstack(chunks), self._vmax, dt, nj)
        times = np.arange(q.shape[0]) * dt
        grippers = {k: q[:, nj + i] for i, k in enumerate(grip_keys)}
        return Trajectory(times, q[:, :nj], self._names, grippers)


def _merge_saves(effects: list[Effect]) -> list[Effect]:
    """One Save per input, where the first one was, naming everything that changed."""
    saves = [e for e in effects if isinstance(e, Save)]
    if len(saves) < 2:
        return effects
    order = ("hierarchy", "semantic_motion")
    what = {w for s in saves for w in s.what}
    merged = Save(tuple(w for w in order if w in what) + tuple(sorted(what - set(order))))
    out: list[Effect] = []
    for e in effects:
        if isinstance(e, Save):
            if e is saves[0]:
                out.append(merged)
            continue
        out.append(e)
    return out


def _bridge(q: np.ndarray, vmax: np.ndarray, dt: float, nj: int) -> np.ndarray:
    """Insert velocity-limited transitions wherever a step between consecutive samples of
    ``q`` (shape ``(n, nj + extra)``; the first ``nj`` columns are joints with limits ``vmax``)
    exceeds what the joints can move in ``dt``. Extra columns are interpolated alongside."""
    if q.shape[0] < 2:
        return q
    step_lim = vmax * dt * (1.0 + 1e-9)
    steps = np.abs(np.diff(q[:, :nj], axis=0))
    bad = np.flatnonzero(np.any(steps > step_lim, axis=1))
    if bad.size == 0:
        return q
    out: list[np.ndarray] = []
    prev = 0
    for i in bad:
        out.append(q[prev : i + 1])
        a, b = q[i], q[i + 1]
        span = float(np.max(np.abs(b[:nj] - a[:nj]) / (TRANSITION_SPEED_FRACTION * vmax)))
        m = max(2, math.ceil(span / dt - 1e-9))
        tau = np.arange(1, m) / m
        s = (1.0 - np.cos(np.pi * tau)) / 2.0
        out.append(a + np.outer(s, b - a))
        prev = int(i) + 1
    out.append(q[prev:])
    return np.vstack(out)


__all__ = [
    "ALLOWED_DEMO",
    "ALLOWED_JUDGEMENT",
    "ALLOWED_LABEL",
    "DEFAULT_STILL_THRESHOLD",
    "Q_CORRECT",
    "Q_DEMO",
    "Q_NAME",
    "SAY_KNOWN",
    "SAY_NEW",
    "TRANSITION_SPEED_FRACTION",
    "DialogueError",
    "ExpertDialogue",
    "QuestionMachine",
    "check_recording",
    "SegmentLike",
    "trajectory_file_for",
]
