"""The expert dialogue (the paper's section 3.1.2) as a deterministic state machine.

For each segment of the learned motion, in order, the machine plays it and asks
"Is the motion correct?"; the answers keep, rename, replace (by a demonstration), join to the
previous subtask (``continue``) or discard the segment, move between parts of the task, and
grow a :class:`~baxter_tutor.dialogue.hierarchy.SemanticHierarchy`. The full protocol, the
accepted answers and the rules are in docs/dialogue.md.

The machine does no I/O: :meth:`ExpertDialogue.start`, :meth:`~ExpertDialogue.answer`,
:meth:`~ExpertDialogue.demonstration` and :meth:`~ExpertDialogue.undo` return lists of
effects (:mod:`baxter_tutor.dialogue.effects`) for a front end to carry out. Given the same
learned motion and the same inputs in the same order it reaches the same state, so a session
is resumed by replaying its journal into a fresh machine. What the robot says comes from
:mod:`baxter_tutor.dialogue.phrases`; how kept pieces are joined from
:mod:`baxter_tutor.dialogue.motion`; whether a named segment is a known motion from
:mod:`baxter_tutor.dialogue.matching`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal, Protocol

import numpy as np

from baxter_tutor.common.errors import SessionError
from baxter_tutor.dialogue import phrases as P
from baxter_tutor.dialogue.answers import (
    Answer,
    clean_label,
    control_characters,
    normalize_label,
    parse_answer,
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
from baxter_tutor.dialogue.matching import (
    MotionMatch,
    check_spread,
    combine_spreads,
    match_motion,
)
from baxter_tutor.dialogue.motion import TRANSITION_SPEED_FRACTION, join_pieces
from baxter_tutor.dialogue.phrases import Q_CORRECT, Q_DEMO, Q_NAME, SAY_KNOWN, SAY_NEW
from baxter_tutor.dialogue.question import QuestionMachine, check_recording
from baxter_tutor.robot.joints import short_name, velocity_for
from baxter_tutor.robot.trajectory import Trajectory

ALLOWED_JUDGEMENT: tuple[str, ...] = (
    "yes",
    "no",
    "unimportant",
    "continue",
    "<name>",
    "<part>: <name>",
    "<part>:",
)
ALLOWED_LABEL: tuple[str, ...] = ("<name>", "<part>: <name>", "<part>:", "continue")
ALLOWED_DEMO: tuple[str, ...] = ("<demonstration>", "unimportant", "<part>:")
ALLOWED_CONFIRMATION: tuple[str, ...] = ("yes", "no", "<part>:")

#: Still segments (every joint class 2) shorter than this (s) are not asked about.
DEFAULT_STILL_THRESHOLD = 1.0
#: A demonstrated joint "moves" when its range exceeds this (rad).
MOVING_RANGE = 0.02

Stage = Literal["new", "judgement", "label", "demonstration", "confirmation", "finished"]


class DialogueError(SessionError):
    """An input the dialogue cannot take now (a demonstration nobody asked for, an answer
    after the end, a demonstration without the learned motion's joints)."""


class SegmentLike(Protocol):
    """What the machine reads from a :class:`baxter_tutor.learning.segmentation.Segment`.

    A segment may also carry ``spread`` (per joint, rad: the demonstrations' standard
    deviation around the learned motion over the segment,
    :func:`~baxter_tutor.dialogue.matching.segment_spread`); known motions are then matched
    within it (docs/dialogue.md, "Known motions").
    """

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
class Confirmation:
    """A yes/no question the machine waits on (:attr:`ExpertDialogue.confirmation`).

    ``kind``: ``"same_name"`` (``label`` is known, but as a different motion: yes = a new
    motion with the same name; no = another name) or ``"new_part"`` (``Part: label`` named a
    part the task does not have: yes = start part ``part`` with motion ``label``; no = another
    name; ``Part:`` alone, ``label`` None: yes = start part ``part``, no = do not; either way
    the question it interrupted is put again). ``known``: the motion node ids already holding
    ``label`` (``same_name``).
    """

    kind: Literal["same_name", "new_part"]
    label: str | None
    part: str | None
    known: tuple[str, ...] = ()


@dataclass(frozen=True)
class _Input:
    kind: Literal["answer", "demonstration"]
    text: str = ""
    trajectory: Trajectory | None = None
    file: str | None = None


@dataclass
class _Piece:
    """A kept subtask's trajectory, where it sits, and the spread it is matched within."""

    pos: int  #: position in ``segments`` of its first segment
    trajectory: Trajectory
    spread: tuple[float, ...] | None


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
        ``description``, ``moving`` and optionally ``spread``), as
        :mod:`baxter_tutor.learning.segmentation` makes them.
    task, parts : str, sequence of str
        The primary task and the parts (secondary tasks) declared up front; labels join the
        current part, which starts as the first; the expert moves to another part, or starts
        a new one, with ``Part:`` or ``Part: label`` at any question.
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
        task, parts = check_task(task, parts)
        segs = list(segments)
        _check_segments(segs, learned_trajectory)
        if still_threshold < 0:
            raise DialogueError("still_threshold must be >= 0")
        self._learned = learned_trajectory
        self._segments = segs
        self._task = task
        self._declared_parts = parts
        self._still_threshold = float(still_threshold)
        self._names = learned_trajectory.joint_names
        self._vmax = velocity_for(list(self._names))
        self._reset()

    # ------------------------------------------------------------------ state
    def _reset(self) -> None:
        self._stage: Stage = "new"
        self._pos = 0
        self._pending: Ask | None = None
        self._parts: list[str] = list(self._declared_parts)
        self._part = 0
        self._hier = SemanticHierarchy(self._task, self._parts)
        self._pieces: dict[str, _Piece] = {}  # node id -> its trajectory
        self._demo: Trajectory | None = None
        self._demo_file: str | None = None
        self._confirm: Confirmation | None = None
        # What an unknown ``Part:`` alone interrupted (stage, question, confirmation).
        self._interrupted: tuple[Stage, Ask, Confirmation | None] | None = None
        self._inputs: list[_Input] = []
        self._history: list[dict[str, Any]] = []

    # pending, awaiting (``"judgement"``, ``"label"``, ``"demonstration"``,
    # ``"confirmation"`` or None), finished, started: QuestionMachine.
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
        """The part the next named motion joins."""
        return self._parts[self._part]

    @property
    def parts(self) -> tuple[str, ...]:
        """The task's parts so far: those declared, then those started in the dialogue."""
        return tuple(self._parts)

    @property
    def confirmation(self) -> Confirmation | None:
        """The yes/no question pending (``awaiting == "confirmation"``), else ``None``."""
        return self._confirm if self._stage == "confirmation" else None

    @property
    def continues(self) -> str | None:
        """Label of the subtask that ``continue`` would extend now (the last one kept), or
        ``None`` when there is none (nothing kept yet, or no question waiting)."""
        node = self._last_kept()
        if node is None or self._stage not in ("judgement", "label"):
            return None
        return str(self._hier.node(node)["label"])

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
        the learned motion's time, the demonstration as recorded, or the pieces joined by
        ``continue``), for the session layer to write beside the hierarchy."""
        return {
            self._hier.node(node_id)["trajectory_file"]: piece.trajectory
            for node_id, piece in self._pieces.items()
        }

    def trajectory_of(self, node_id: str) -> Trajectory:
        """The stored trajectory of a motion or repeat node."""
        return self._pieces[node_id].trajectory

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
        ans = parse_answer(text, self._parts)
        if ans.kind == "part":
            assert ans.part is not None
            if ans.new_part:
                return self._ask_new_part(ans.part)
            return _merge_saves(self._move_to_part(ans.part, False))
        handler = {
            "judgement": self._on_judgement,
            "label": self._on_label,
            "demonstration": self._on_demo_text,
            "confirmation": self._on_confirmation,
        }[self._stage]
        return _merge_saves(handler(ans))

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
            return [Note(P.NOTE_NOTHING_TO_UNDO)]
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
        undone = last.text if last.kind == "answer" else None
        return [Note(P.note_undid(undone)), self._save(), *self.prompt_effects()]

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
    def _on_judgement(self, ans: Answer) -> list[Effect]:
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
        if ans.kind == "continue":
            return self._continue(P.REASK_JUDGEMENT)
        if ans.kind == "label":
            assert ans.label is not None
            return self._name(ans.label, ans.part, ans.new_part)
        return [self._ask(self._problem_text(ans) + P.REASK_JUDGEMENT, "judgement")]

    def _on_label(self, ans: Answer) -> list[Effect]:
        if ans.kind == "label":
            assert ans.label is not None
            return self._name(ans.label, ans.part, ans.new_part)
        if ans.kind == "continue":
            return self._continue(Q_NAME)
        if ans.kind == "empty" or ans.problem == "control":
            return [self._ask(self._problem_text(ans) + Q_NAME, "label")]
        return [self._ask(P.REASK_NAME, "label")]

    def _on_demo_text(self, ans: Answer) -> list[Effect]:
        if ans.kind == "unimportant":
            seg = self._segments[self._pos]
            return self._discard(seg, returning=True)
        return [self._ask(P.REASK_DEMO, "demonstration")]

    def _on_confirmation(self, ans: Answer) -> list[Effect]:
        conf = self._confirm
        assert conf is not None and self._pending is not None
        if conf.label is None and ans.kind in ("yes", "no"):
            return self._end_new_part(conf, ans.kind == "yes")
        if ans.kind == "yes":
            self._confirm = None
            if conf.kind == "new_part":
                assert conf.part is not None and conf.label is not None
                out = self._move_to_part(conf.part, True, reask=False)
                return out + self._name(conf.label, None, False)
            assert conf.label is not None
            return self._keep_new(conf.label)
        if ans.kind == "no":
            self._confirm = None
            self._stage = "label"
            return [self._ask(P.Q_OTHER_NAME, "label")]
        question = self._confirmation_question(conf)
        return [self._ask(f"{P.REASK_YES_NO} {question}", "confirmation", conf.kind)]

    def _problem_text(self, ans: Answer) -> str:
        if ans.problem == "control":
            return P.bad_characters(ans.codes)
        if ans.kind == "empty":
            return P.REASK_EMPTY + " " if self._stage == "label" else ""
        return ""

    # ------------------------------------------------------------------ actions
    def _ask(self, question: str, awaiting: Awaiting, topic: str | None = None) -> Ask:
        """Make ``question`` the pending one; its id is ``segment-<i>/<awaiting>`` (a
        confirmation adds its kind: ``segment-<i>/confirmation/<kind>``)."""
        seg = self._segments[self._pos]
        allowed = {
            "judgement": ALLOWED_JUDGEMENT,
            "label": ALLOWED_LABEL,
            "demonstration": ALLOWED_DEMO,
            "confirmation": ALLOWED_CONFIRMATION,
        }[awaiting]
        qid = f"segment-{seg.index}/{awaiting}" + (f"/{topic}" if topic else "")
        ask = Ask(question, awaiting, allowed, qid)
        self._pending = ask
        return ask

    def _confirmation_question(self, conf: Confirmation) -> str:
        if conf.kind == "new_part":
            assert conf.part is not None
            return P.q_new_part(conf.part, conf.label)
        assert conf.label is not None
        return P.q_same_name(conf.label)

    def _confirm_first(self, conf: Confirmation) -> list[Effect]:
        self._confirm = conf
        self._stage = "confirmation"
        return [self._ask(self._confirmation_question(conf), "confirmation", conf.kind)]

    def _ask_new_part(self, part: str) -> list[Effect]:
        """``Part:`` alone naming a part the task does not have: ask before starting it (as
        ``Part: label`` does), keeping the question it interrupts to put it again after."""
        assert self._pending is not None
        if self._interrupted is None:
            conf = self._confirm if self._stage == "confirmation" else None
            self._interrupted = (self._stage, self._pending, conf)
        return self._confirm_first(Confirmation("new_part", None, part))

    def _end_new_part(self, conf: Confirmation, start: bool) -> list[Effect]:
        """The answer to :meth:`_ask_new_part`'s question: start the part or not, then put the
        interrupted question again."""
        assert conf.part is not None and self._interrupted is not None
        self._stage, self._pending, self._confirm = self._interrupted
        self._interrupted = None
        if start:
            return self._move_to_part(conf.part, True)
        return [self._pending]

    def _move_to_part(self, part: str, new: bool, *, reask: bool = True) -> list[Effect]:
        """``Part:``: make ``part`` current (adding it to the task when ``new``), then put the
        pending question again, unchanged."""
        out: list[Effect] = []
        if new:
            self._hier.add_part(part)
            self._parts.append(part)
            out += [Say(P.say_new_part(part)), self._save()]
        else:
            out.append(Say(P.say_part(part)))
        self._part = self._parts.index(part)
        if reask and self._pending is not None:
            out.append(self._pending)
        return out

    def _play_segment(self, seg: SegmentLike) -> Play:
        return Play(self._learned.slice(seg.start, seg.end), seg.index, None, seg.start, seg.end)

    def _save(self) -> Save:
        return Save(("hierarchy", "semantic_motion") if self._pieces else ("hierarchy",))

    def _last_kept(self) -> str | None:
        if not self._pieces:
            return None
        return max(self._pieces, key=lambda n: self._pieces[n].pos)

    def _demo_start_pose(self, seg: SegmentLike) -> np.ndarray:
        """Where the last kept subtask ended; before any is kept, where this segment starts in
        the learned motion (the end of the previous segment)."""
        last = self._last_kept()
        if last is not None:
            return np.array(self._pieces[last].trajectory.positions[-1])
        return np.asarray(self._learned.at(seg.start))

    def _is_still_and_short(self, seg: SegmentLike) -> bool:
        still = all(int(c) == 2 for c in seg.classes)
        return still and (seg.end - seg.start) < self._still_threshold

    def _discard(self, seg: SegmentLike, *, returning: bool = False) -> list[Effect]:
        self._hier.mark_discarded(seg.index)
        out: list[Effect] = [Note(P.note_discarded(seg.index)), self._save()]
        if returning:
            out.append(ReturnTo(self._learned.at(seg.end)))
        return out + self._advance()

    def _candidate(self) -> tuple[SegmentLike, Trajectory, tuple[float, ...] | None]:
        """The segment asked about, the piece that would be kept for it (its demonstration,
        else its slice of the learned motion), and its spread."""
        seg = self._segments[self._pos]
        piece = self._demo if self._demo is not None else self._learned.slice(seg.start, seg.end)
        spread = getattr(seg, "spread", None)
        return seg, piece, None if spread is None else tuple(float(s) for s in spread)

    def _description(self, seg: SegmentLike) -> tuple[str, list[str]]:
        """The caption and moving joints of the piece kept for ``seg``."""
        demo = self._demo
        if demo is None:
            return seg.description, [short_name(n) for n in seg.moving]
        moving = [
            short_name(n)
            for n, lo, hi in zip(
                self._names, demo.positions.min(0), demo.positions.max(0), strict=True
            )
            if hi - lo > MOVING_RANGE
        ]
        return "demonstrated: " + (", ".join(moving) + " move" if moving else "hold"), moving

    def _name(self, label: str, part: str | None, new_part: bool) -> list[Effect]:
        """The segment (or its demonstration) is called ``label``: a known motion, a known
        label on another motion (asked), a new part (asked), or a new motion."""
        if new_part:
            return self._confirm_first(Confirmation("new_part", label, part))
        if part is not None:
            self._part = self._parts.index(part)
        known = self._hier.motions_named(label)
        if not known:
            return self._keep_new(label)
        _, piece, spread = self._candidate()
        matches = [(self._match(piece, spread, node), node) for node in known]
        same = [(m.score, i, node) for i, (m, node) in enumerate(matches) if m.same]
        if not same:
            return self._confirm_first(Confirmation("same_name", label, part, tuple(known)))
        return self._keep_repeat(min(same)[2])

    def _match(self, piece: Trajectory, spread: tuple[float, ...] | None, node: str) -> MotionMatch:
        stored = self._pieces[node]
        return match_motion(piece, stored.trajectory, spread, stored.spread)

    def _subtask_attrs(self, label: str) -> dict[str, Any]:
        seg, piece, _ = self._candidate()
        description, moving = self._description(seg)
        demo = self._demo is not None
        return {
            "label": label,
            "part": self.current_part,
            "segment_index": seg.index,
            "source": "demonstration" if demo else "learned",
            "start": seg.start,
            "end": seg.end,
            "duration": piece.duration,
            "description": description,
            "joints_moving": moving,
            "trajectory_file": trajectory_file_for(seg.index),
            "start_pose": piece.positions[0],
            "end_pose": piece.positions[-1],
            "recording": self._demo_file if demo else None,
        }

    def _keep_new(self, label: str) -> list[Effect]:
        """Store the segment as a new motion (red box): "Sorry, this is new to me"."""
        _, piece, spread = self._candidate()
        node_id = self._hier.add_motion(**self._subtask_attrs(label))
        self._pieces[node_id] = _Piece(self._pos, piece, spread)
        out: list[Effect] = [Say(SAY_NEW), self._save()]
        if self._demo is not None:
            out.append(self._return_after())
        return out + self._advance()

    def _keep_repeat(self, known: str) -> list[Effect]:
        """Store the segment as a repeat (green box) of motion ``known``: "I know this
        motion", and the robot plays the stored motion by itself."""
        _, piece, spread = self._candidate()
        stored = self._hier.node(known)
        attrs = self._subtask_attrs(stored["label"])
        node_id = self._hier.add_repeat(repeats=known, **attrs)
        self._pieces[node_id] = _Piece(self._pos, piece, spread)
        play = Play(
            self.trajectory_of(known),
            stored["segment_index"],
            stored["label"],
            stored["start"],
            stored["end"],
        )
        # The arm is where the replayed stored motion ended: go back to where this subtask
        # ends in the learned motion, where the next one starts.
        return [Say(SAY_KNOWN), play, self._save(), self._return_after(), *self._advance()]

    def _return_after(self) -> ReturnTo:
        return ReturnTo(self._learned.at(self._segments[self._pos].end))

    def _continue(self, reask: str) -> list[Effect]:
        """``continue``: the segment (or its demonstration) extends the last kept subtask,
        whatever was discarded or skipped since (bridged by a transition). A repeat so
        extended is no longer the motion it repeated: it becomes a motion of the same name."""
        node = self._last_kept()
        if node is None:
            return [self._ask(f"{P.NOTHING_TO_CONTINUE} {reask}", self._stage_awaiting())]
        out: list[Effect] = []
        rep = self._hier.node(node)
        if rep["kind"] == "repeat":
            out.append(Note(P.note_repeat_continued(rep["segment_index"], str(rep["label"]))))
            motion = self._hier.make_motion(node)
            self._pieces[motion] = self._pieces.pop(node)
            node = motion
        seg, piece, spread = self._candidate()
        prev = self._pieces[node]
        d = self._hier.node(node)
        joined = join_pieces(
            [prev.trajectory, piece],
            self._names,
            self._vmax,
            [self._gripper_defaults(prev.pos), self._gripper_defaults(self._pos)],
            t0=prev.trajectory.start,
        )
        description, moving = self._description(seg)
        both = None
        if prev.spread is not None and spread is not None:
            weights = [prev.trajectory.duration, piece.duration]
            both = combine_spreads([prev.spread, spread], weights)
        self._pieces[node] = _Piece(prev.pos, joined, both)
        self._hier.extend(
            node,
            segment_index=seg.index,
            end=seg.end,
            duration=joined.duration,
            end_pose=joined.positions[-1],
            description=f"{d['description']}; then {description}",
            joints_moving=list(dict.fromkeys([*d["joints_moving"], *moving])),
            demonstrated=self._demo is not None,
            recording=self._demo_file,
        )
        out = [Say(P.say_continued(str(d["label"]))), *out, self._save()]
        if self._demo is not None:
            out.append(self._return_after())
        return out + self._advance()

    def _stage_awaiting(self) -> Awaiting:
        assert self._pending is not None
        return self._pending.awaiting

    def _gripper_defaults(self, pos: int) -> dict[str, float]:
        """The learned motion's grippers where segment ``pos`` starts (held over a piece that
        has no gripper column)."""
        t0 = self._segments[pos].start
        return {
            k: float(np.interp(t0, self._learned.times, g))
            for k, g in self._learned.grippers.items()
        }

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
            out.append(Note(P.note_skipped(seg.index, seg.end - seg.start)))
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
        return P.summary(
            n_subtasks=len(subtasks),
            n_new=n_new,
            n_repeat=len(subtasks) - n_new,
            n_demo=sum(1 for m in subtasks if m["source"] == "demonstration"),
            n_discarded=len(self._hier.discarded),
            n_skipped=len(self._hier.skipped),
            n_joined=len(self._hier.joined),
        )

    # ------------------------------------------------------------------ semantic motion
    @property
    def has_semantic_motion(self) -> bool:
        """True once at least one subtask is kept (before that there is nothing to join)."""
        return bool(self._pieces)

    def semantic_motion(self) -> Trajectory:
        """The kept and re-demonstrated subtasks joined in order into one trajectory.

        Joined by :func:`~baxter_tutor.dialogue.motion.join_pieces`: 100 Hz, velocity-limited
        transitions (:data:`TRANSITION_SPEED_FRACTION` of the limits) where pieces do not
        meet. Times start at 0; joints are the learned motion's, grippers are carried when the
        learned motion has them. Shape ``(n_steps, n_joints)``. Raises DialogueError when
        nothing is kept yet.
        """
        if not self._pieces:
            raise DialogueError("no motion has been kept yet, so there is no semantic motion")
        pieces = sorted(self._pieces.values(), key=lambda p: p.pos)
        return join_pieces(
            [p.trajectory for p in pieces],
            self._names,
            self._vmax,
            [self._gripper_defaults(p.pos) for p in pieces],
        )


def check_task(task: str, parts: Sequence[str]) -> tuple[str, tuple[str, ...]]:
    """The task's name and its parts' names as the dialogue keeps them (trimmed, inner
    whitespace collapsed), or DialogueError for names it cannot take: empty, two parts of one
    name, a ``:`` in a part (it separates part and label), or a control character (the
    answers' rule, :func:`~baxter_tutor.dialogue.answers.control_characters`: such a
    character can reverse or hide the text after it, so the message names it by code and
    never prints it). Checked before anything is learned, and again by the machine."""
    names = [("the task's name", task)] + [(f"part {k + 1}", p) for k, p in enumerate(parts)]
    for what, name in names:
        codes = control_characters(name)
        if codes:
            raise DialogueError(
                f"{what} contains control characters ({', '.join(codes)}); names cannot "
                "contain them",
                hint="type the name again without them (they can reverse or hide the text "
                "shown after them)",
            )
    task = clean_label(task)
    cleaned = tuple(clean_label(p) for p in parts)
    if not task:
        raise DialogueError("the task needs a name")
    if not cleaned or any(not p for p in cleaned):
        raise DialogueError("the task needs at least one part, and parts need names")
    if len({normalize_label(p) for p in cleaned}) != len(cleaned):
        raise DialogueError(f"two parts have the same name: {list(cleaned)}")
    if any(":" in p for p in cleaned):
        raise DialogueError("a part name cannot contain ':' (it separates part and label)")
    return task, cleaned


def _check_segments(segs: Sequence[SegmentLike], learned: Trajectory) -> None:
    tol = 1e-6
    for a, b in zip(segs, segs[1:], strict=False):
        if b.start < a.start or a.index == b.index:
            raise DialogueError("segments must be in time order with distinct indices")
    for s in segs:
        if not s.end > s.start:
            raise DialogueError(f"segment {s.index} is empty ({s.start}..{s.end} s)")
        if s.start < learned.start - tol or s.end > learned.end + tol:
            raise DialogueError(
                f"segment {s.index} ({s.start}..{s.end} s) lies outside the learned motion "
                f"({learned.start}..{learned.end} s)"
            )
        problem = check_spread(getattr(s, "spread", None), learned.n_joints)
        if problem is not None:
            raise DialogueError(f"segment {s.index}: {problem}")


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


__all__ = [
    "ALLOWED_CONFIRMATION",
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
    "Confirmation",
    "DialogueError",
    "ExpertDialogue",
    "QuestionMachine",
    "SegmentLike",
    "check_recording",
    "check_task",
    "trajectory_file_for",
]
