"""The robot as tutor (the paper's sections 3.2 and 5) as a deterministic state machine.

:class:`NoviceTutoring` teaches one novice the task an expert session learned, in one of the
study's two conditions, and scores what the novice does. Like the expert dialogue it does no
I/O: every input (:meth:`~NoviceTutoring.answer`, :meth:`~NoviceTutoring.demonstration`)
returns a list of the same effects (:mod:`baxter_tutor.dialogue.effects`: Say, Ask, Play,
RequestDemonstration, Note, Save, Finished) for a front end to carry out, and the same inputs
in the same order give the same state, so a session is resumed by replaying its journal.

The two conditions differ only in what is presented (:data:`PRESENTATIONS`), as in the paper:

- ``semantic``: day 1 shows the task subtask by subtask, each with its label and place in the
  tree (``Hello > salute outward``); at retention the labels are the instructions.
- ``control``: day 1 shows the whole learned motion, as often as the novice asks, with no
  subtask, no label and no joint caption ("taught without semantic labels, so that there are
  no associations between each smaller movement and any assigned categorization or word");
  at retention the novice is told which joints to move, in order ("asked to move certain
  joints").

**Day 1** (``phase="day1"``). Unless the proficiency was given, the robot asks for the
self-reported gamepad proficiency (1 to 5) and re-asks until it gets one. Then it
demonstrates, and waits for a command: ``replay`` (semantic: ``replay N``, ``replay all``,
``replay <label>`` too; every replay is counted), ``practice`` (one attempt at the whole task,
scored and stored), ``perform`` (the recorded day-1 performance; the session then ends),
``help``; ``cancel`` while an attempt is awaited goes back to the commands.

**Teaching strategies** (``strategies``): the paper gave no feedback on practice. The
``practice-feedback`` strategy (ours, off by default) says after each practice attempt what
was furthest off and offers a replay: in the semantic condition naming the subtask, in the
control condition only *when* in the task (never a subtask); it applies to both groups.

**Retention** (``phase="retention"``): no demonstration and no replay. The robot gives the
instructions and asks for one performance, which is scored and stored.

Scoring is :func:`baxter_tutor.tutoring.scoring.score_attempt` against the task's reference
motion (the gold standard when the expert session has one, else the semantic motion) and its
subtasks. Every sentence is in :mod:`baxter_tutor.tutoring.phrases`.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from baxter_tutor.common.errors import SessionError
from baxter_tutor.dialogue.answers import normalize_label
from baxter_tutor.dialogue.effects import (
    Ask,
    Effect,
    Finished,
    Note,
    Play,
    RequestDemonstration,
    Save,
    Say,
)
from baxter_tutor.dialogue.machine import QuestionMachine, check_recording
from baxter_tutor.robot.trajectory import Trajectory
from baxter_tutor.tutoring import phrases
from baxter_tutor.tutoring.scoring import AttemptScore, Subtask, score_attempt

__all__ = [
    "CONDITIONS",
    "PHASES",
    "PRACTICE_FEEDBACK",
    "PRESENTATIONS",
    "STRATEGIES",
    "Attempt",
    "NoviceTutoring",
    "Presentation",
    "TeachingSubtask",
    "TutoringError",
    "chain_pieces",
    "gold_to_teaching",
    "joint_instruction",
    "parse_proficiency",
]

CONDITIONS: tuple[str, str] = ("semantic", "control")
PHASES: tuple[str, str] = ("day1", "retention")
#: The teaching strategy that answers each practice attempt with feedback (off by default).
PRACTICE_FEEDBACK = "practice-feedback"
STRATEGIES: tuple[str, ...] = (PRACTICE_FEEDBACK,)


@dataclass(frozen=True)
class Presentation:
    """What a condition presents: the only thing the two conditions differ in.

    ``subtasks``: day 1 shows the task cut into labelled subtasks (else the whole motion);
    ``retention_cue``: the instructions at the retention test, ``"labels"`` or ``"joints"``.
    """

    subtasks: bool
    retention_cue: Literal["labels", "joints"]


PRESENTATIONS: dict[str, Presentation] = {
    "semantic": Presentation(subtasks=True, retention_cue="labels"),
    "control": Presentation(subtasks=False, retention_cue="joints"),
}

ALLOWED_PROFICIENCY: tuple[str, ...] = ("1", "2", "3", "4", "5")
ALLOWED_COMMAND_SUBTASKS: tuple[str, ...] = (
    "replay",
    "replay <N>",
    "replay <label>",
    "replay all",
    "practice",
    "perform",
    "help",
)
ALLOWED_COMMAND_WHOLE: tuple[str, ...] = ("replay", "practice", "perform", "help")
ALLOWED_DEMO: tuple[str, ...] = ("<demonstration>", "cancel")
ALLOWED_RETENTION: tuple[str, ...] = ("<demonstration>",)

#: A joint "moves" in a subtask when its net displacement exceeds this (rad).
MOVE_THRESHOLD = 0.05

Stage = Literal["new", "proficiency", "command", "practice", "perform", "retention", "finished"]


class TutoringError(SessionError):
    """An input the tutoring cannot take now (a demonstration nobody asked for, an answer
    after the end)."""


# ---------------------------------------------------------------------------- subtasks
def joint_instruction(traj: Trajectory, threshold: float = MOVE_THRESHOLD) -> str:
    """Which joints to move, and which way, for the control condition: ``"s1 down, e0 rolls
    cw"`` (the words of :mod:`baxter_tutor.learning.describe`, from the net displacement of
    ``traj``, shape ``(n, 7)``); ``"hold still"`` when no joint moves more than
    ``threshold`` rad. No label, no amounts: the paper's control group was "asked to move
    certain joints"."""
    from baxter_tutor.learning.describe import HOLD, joint_word

    d = traj.positions[-1] - traj.positions[0]
    words = []
    for name, dv in zip(traj.joint_names, d, strict=True):
        if abs(float(dv)) > threshold:
            w = joint_word(name, 1 if dv > 0 else 3)
            if w:
                words.append(w)
    return ", ".join(words) if words else HOLD


@dataclass(frozen=True, eq=False)
class TeachingSubtask:
    """One subtask the robot teaches: a motion of the expert's hierarchy, in order.

    ``index`` is 0-based (the novice types ``replay index+1``); ``trajectory`` (shape
    ``(n, 7)``, times from 0) is the expert session's stored piece for that motion (the kept
    slice of the learned motion or the expert's re-demonstration), the same pieces the
    semantic motion is joined from. ``instruction`` is the control condition's wording.
    """

    index: int
    label: str
    part: str
    instruction: str
    trajectory: Trajectory
    node_id: str = ""

    @property
    def number(self) -> int:
        return self.index + 1

    def caption(self, condition: str) -> str:
        """The instruction naming this subtask in ``condition``: its label and place
        (semantic), or the joints to move (control, at the retention test only)."""
        if PRESENTATIONS[condition].retention_cue == "labels":
            return phrases.label_cue(self.part, self.label)
        return phrases.joint_cue(self.instruction)

    def name(self, condition: str) -> str:
        """How the robot refers to it in words: its label, or "subtask N" without labels."""
        return self.label if PRESENTATIONS[condition].subtasks else f"subtask {self.number}"

    def to_json(self) -> dict[str, Any]:
        return {
            "index": self.index,
            "label": self.label,
            "part": self.part,
            "instruction": self.instruction,
            "node_id": self.node_id,
            "duration": float(self.trajectory.duration),
            "n_steps": int(self.trajectory.n_steps),
        }


def _components(label: str) -> list[str]:
    from baxter_tutor.dialogue.answers import label_components

    return [normalize_label(c) for c in label_components(label)]


def gold_to_teaching(gold: Sequence[Subtask], taught: Sequence[TeachingSubtask]) -> list[int]:
    """For each gold subtask, the index of the taught subtask that carries it.

    By label: a taught subtask named like the gold input (or a combined label ``a + b``
    holding it; :func:`baxter_tutor.dialogue.answers.label_components`). A gold input no label names
    (an expert who chose other words) goes to the taught subtask at the same relative
    position in the task. Shape ``(len(gold),)``.
    """
    if not taught:
        raise ValueError("there is no taught subtask")
    comps = [_components(t.label) for t in taught]
    out: list[int] = []
    n_g, n_t = len(gold), len(taught)
    for k, g in enumerate(gold):
        key = normalize_label(g.label)
        hit = next((i for i, c in enumerate(comps) if key in c), None)
        if hit is None:
            hit = min(n_t - 1, int(round((k + 0.5) * n_t / max(1, n_g) - 0.5)))
        out.append(hit)
    return out


def chain_pieces(pieces: Sequence[Trajectory]) -> Trajectory:
    """The pieces joined end to end at 100 Hz, each continuing from where the previous one
    ended: shape ``(n, 7)``. The whole motion of a session saved before the whole motion was
    stored with it (the expert session's semantic motion is used when there is one)."""
    from baxter_tutor.robot.joints import CONTROL_HZ

    names = list(pieces[0].joint_names)
    cur = None
    blocks = []
    for p in pieces:
        n = max(2, int(np.ceil(p.duration * CONTROL_HZ - 1e-9)) + 1)
        q = p.select(names).at(np.linspace(p.start, p.end, n))
        if cur is not None:
            q = (q - q[0] + cur)[1:]
        cur = q[-1]
        blocks.append(q)
    q = np.vstack(blocks)
    return Trajectory(np.arange(q.shape[0]) / CONTROL_HZ, q, tuple(names))


def parse_proficiency(text: str) -> int | None:
    """A 1-5 Likert answer (``"3"``, ``"3/5"``, ``"4."``) or None."""
    m = re.fullmatch(r"\s*([1-5])\s*(?:/\s*5)?\s*\.?\s*", text)
    return int(m.group(1)) if m else None


# ---------------------------------------------------------------------------- attempts
@dataclass(frozen=True, eq=False)
class Attempt:
    """One scored attempt: ``kind`` ``practice`` or ``performance``; ``file`` where the session
    stored the recording; ``feedback`` the sentence said (practice only); ``replay`` the taught
    subtask it offered to replay (or None)."""

    kind: str
    number: int
    file: str | None
    score: AttemptScore
    feedback: str | None
    replay: int | None

    def to_json(self) -> dict[str, Any]:
        return {
            "kind": self.kind,
            "number": self.number,
            "file": self.file,
            "feedback": self.feedback,
            "replay_offered": None if self.replay is None else self.replay + 1,
            "score": self.score.to_json(),
        }


# ---------------------------------------------------------------------------- machine
class NoviceTutoring(QuestionMachine):
    """Teaching one novice: day 1 (demonstration, replays, practice, performance) or the
    retention test (instructions, one performance).

    Parameters
    ----------
    subtasks : sequence of TeachingSubtask
        The expert hierarchy's motions in order (at least one).
    gold : Trajectory, shape ``(n, 7)``
        The reference every attempt is scored against (the task's gold standard, or the
        semantic motion when the expert session has no gold).
    gold_subtasks : sequence of Subtask
        The reference's subtasks in reference time.
    condition : ``"semantic"`` or ``"control"`` (:data:`PRESENTATIONS`)
    phase : ``"day1"`` or ``"retention"``
    proficiency : int 1..5 or None
        None on day 1: the robot asks.
    start_pose : array shape ``(7,)``, optional
        Where every attempt starts (default: the reference's first pose).
    task : str
        The task's name, for the robot's lines.
    gap_days : float, optional
        Retention only: days since the day-1 performance, said in the welcome.
    whole : Trajectory, shape ``(m, 7)``, optional
        The whole learned motion the control condition shows (default: the subtasks chained).
    strategies : sequence of str
        Teaching strategies on (:data:`STRATEGIES`); none by default, as in the paper.
    """

    ERROR = TutoringError
    NOT_STARTED = "the tutoring has not started"
    FINISHED = "the session is finished; nothing is asked any more"

    def __init__(
        self,
        subtasks: Sequence[TeachingSubtask],
        gold: Trajectory,
        gold_subtasks: Sequence[Subtask],
        *,
        condition: str,
        phase: str = "day1",
        proficiency: int | None = None,
        start_pose: Any = None,
        task: str = "the task",
        gap_days: float | None = None,
        participant: str = "",
        whole: Trajectory | None = None,
        strategies: Sequence[str] = (),
    ) -> None:
        if condition not in CONDITIONS:
            raise TutoringError(f"condition must be semantic or control, not {condition!r}")
        if phase not in PHASES:
            raise TutoringError(f"phase must be day1 or retention, not {phase!r}")
        if not subtasks:
            raise TutoringError(
                "the expert session has no subtask to teach",
                hint="finish the expert session with at least one kept motion",
            )
        if proficiency is not None and not 1 <= int(proficiency) <= 5:
            raise TutoringError(f"proficiency must be 1 to 5, not {proficiency!r}")
        if phase == "retention" and proficiency is None:
            raise TutoringError("the retention test needs the proficiency recorded on day 1")
        unknown = [s for s in strategies if s not in STRATEGIES]
        if unknown:
            raise TutoringError(
                f"unknown teaching strategy {unknown[0]!r}",
                hint=f"the strategies are: {', '.join(STRATEGIES)}",
            )
        self.subtasks: tuple[TeachingSubtask, ...] = tuple(subtasks)
        self.gold = gold
        self.gold_subtasks: tuple[Subtask, ...] = tuple(gold_subtasks)
        self.condition = condition
        self.presentation = PRESENTATIONS[condition]
        self.phase = phase
        self.task = task
        self.participant = participant
        self.gap_days = gap_days
        self.strategies: tuple[str, ...] = tuple(dict.fromkeys(strategies))
        self.whole: Trajectory = (
            whole if whole is not None else chain_pieces([s.trajectory for s in self.subtasks])
        )
        self._given_proficiency = None if proficiency is None else int(proficiency)
        self.start_pose = np.array(
            gold.positions[0] if start_pose is None else start_pose, dtype=float
        ).reshape(-1)
        self.gold_map: list[int] = gold_to_teaching(self.gold_subtasks, self.subtasks)
        self._reset()

    def _reset(self) -> None:
        self._stage: Stage = "new"
        self._pending: Ask | None = None
        self._qn = 0
        self.proficiency: int | None = self._given_proficiency
        self.replay_counts: list[int] = [0] * self.n_units
        self.replay_log: list[int] = []
        self.watched_seconds = 0.0
        self.attempts: list[Attempt] = []
        self.performance: Attempt | None = None
        self._last_shown: int | None = None
        self._offered: int | None = None
        self.history: list[dict[str, Any]] = []

    # ------------------------------------------------------------------ state
    # pending, awaiting, finished, started: QuestionMachine.
    @property
    def stage(self) -> str:
        return self._stage

    @property
    def shows_subtasks(self) -> bool:
        """True when day 1 shows labelled subtasks; False when it shows the whole motion."""
        return self.presentation.subtasks

    @property
    def n_units(self) -> int:
        """What can be replayed: the subtasks, or the one whole motion."""
        return len(self.subtasks) if self.shows_subtasks else 1

    @property
    def feedback_on(self) -> bool:
        return PRACTICE_FEEDBACK in self.strategies

    @property
    def total_replays(self) -> int:
        return sum(self.replay_counts)

    @property
    def practice_attempts(self) -> list[Attempt]:
        return [a for a in self.attempts if a.kind == "practice"]

    @property
    def offered_replay(self) -> int | None:
        """The unit the last feedback offered to replay (0-based), or None."""
        return self._offered

    def teaching_index_of_gold(self, gold_index: int) -> int:
        return self.gold_map[int(gold_index)]

    def gold_indices_of(self, teaching_index: int) -> list[int]:
        """The reference subtasks a taught subtask carries (may be empty)."""
        return [k for k, t in enumerate(self.gold_map) if t == int(teaching_index)]

    # ------------------------------------------------------------------ effects helpers
    def _ask(self, question: str, awaiting: str, allowed: tuple[str, ...]) -> Ask:
        self._qn += 1
        ask = Ask(question, awaiting, allowed, f"{self._stage}/{self._qn}")  # type: ignore[arg-type]
        self._pending = ask
        return ask

    def _reask(self, question: str) -> Ask:
        assert self._pending is not None
        p = self._pending
        ask = Ask(question, p.awaiting, p.allowed, p.question_id)
        self._pending = ask
        return ask

    def _q_command(self) -> str:
        return phrases.Q_COMMAND_SUBTASKS if self.shows_subtasks else phrases.Q_COMMAND_WHOLE

    def _show(self, k: int, *, again: bool = False) -> list[Effect]:
        """Play unit ``k``: subtask ``k`` with its caption, or (k = 0) the whole motion."""
        self._last_shown = k
        if not self.shows_subtasks:
            traj = self.whole
            self.watched_seconds += float(traj.duration)
            return [
                Say(phrases.whole_caption(again=again)),
                Play(traj, None, None, 0.0, float(traj.duration)),
            ]
        sub = self.subtasks[k]
        self.watched_seconds += float(sub.trajectory.duration)
        n = len(self.subtasks)
        return [
            Say(phrases.subtask_caption(sub.number, n, sub.part, sub.label, again=again)),
            Play(sub.trajectory, k, sub.label, 0.0, float(sub.trajectory.duration)),
        ]

    def _command_prompt(self) -> Ask:
        self._stage = "command"
        allowed = ALLOWED_COMMAND_SUBTASKS if self.shows_subtasks else ALLOWED_COMMAND_WHOLE
        return self._ask(self._q_command(), "command", allowed)

    def _demo_request(self, stage: Stage, question: str) -> list[Effect]:
        self._stage = stage
        allowed = ALLOWED_RETENTION if stage == "retention" else ALLOWED_DEMO
        return [
            self._ask(question, "demonstration", allowed),
            RequestDemonstration(self.start_pose, 0),
        ]

    # ------------------------------------------------------------------ inputs
    def start(self) -> list[Effect]:
        """The opening: the proficiency question, or the demonstration (day 1) / the
        instructions and the performance request (retention)."""
        if self._stage != "new":
            raise TutoringError("the tutoring has already started")
        if self.phase == "retention":
            return self._open_retention()
        if self.proficiency is None:
            self._stage = "proficiency"
            return [
                Say(phrases.greeting(self.participant, self.task)),
                self._ask(phrases.Q_PROFICIENCY, "rating", ALLOWED_PROFICIENCY),
            ]
        return self._open_day1(greet=True)

    def _open_day1(self, *, greet: bool) -> list[Effect]:
        out: list[Effect] = []
        if greet:
            out.append(Say(phrases.greeting(self.participant, self.task)))
        if self.shows_subtasks:
            out.append(Say(phrases.intro_subtasks(len(self.subtasks))))
        else:
            out.append(Say(phrases.INTRO_WHOLE))
        for k in range(self.n_units):
            out.extend(self._show(k))
        out.append(Save(("state",)))
        out.append(self._command_prompt())
        return out

    def _instructions(self) -> list[Effect]:
        return [
            Say(phrases.retention_item(sub.number, sub.caption(self.condition)))
            for sub in self.subtasks
        ]

    def _open_retention(self) -> list[Effect]:
        self._stage = "retention"
        out: list[Effect] = [Say(phrases.welcome_back(self.participant, self.task, self.gap_days))]
        labels = self.presentation.retention_cue == "labels"
        out.append(Say(phrases.RETENTION_LABELS if labels else phrases.RETENTION_JOINTS))
        out.extend(self._instructions())
        return out + self._demo_request("retention", phrases.Q_RETENTION)

    def answer(self, text: str) -> list[Effect]:
        """A typed line: the proficiency, a command, or ``cancel`` while a demonstration is
        awaited. Lines that do not fit are answered with a re-ask (never an exception)."""
        self._need_question()
        if not isinstance(text, str):
            raise TypeError("an answer is a str")
        assert self._pending is not None
        self.history.append(
            {"type": "answer", "text": text, "question_id": self._pending.question_id}
        )
        if self._stage == "proficiency":
            return self._on_proficiency(text)
        if self._stage == "command":
            return self._on_command(text)
        return self._on_demo_text(text)

    def demonstration(self, traj: Trajectory, file: str | None = None) -> list[Effect]:
        """The novice's recorded attempt (the arm's 7 joints), asked for by the last
        RequestDemonstration: scored against the reference."""
        self._need_question()
        if self._stage not in ("practice", "perform", "retention"):
            assert self._pending is not None
            raise TutoringError(
                "no attempt was asked for",
                hint=f"answer the question first: {self._pending.question}",
            )
        check_recording(
            traj,
            self.gold.joint_names,
            noun="attempt",
            hint="record it with the arm the task is taught on",
            error=TutoringError,
        )
        assert self._pending is not None
        self.history.append(
            {"type": "demonstration", "file": file, "question_id": self._pending.question_id}
        )
        score = score_attempt(
            traj.select(list(self.gold.joint_names)), self.gold, self.gold_subtasks
        )
        if self._stage == "practice":
            return self._on_practice(score, file)
        return self._on_performance(score, file)

    def prompt_effects(self) -> list[Effect]:
        """What puts the pending question back in front of the novice (on resume): the Ask,
        and the demonstration request when an attempt is awaited."""
        if self._pending is None:
            return []
        out: list[Effect] = []
        if self._stage == "retention":
            out.extend(self._instructions())
        out.append(self._pending)
        if self._pending.awaiting == "demonstration":
            out.append(RequestDemonstration(self.start_pose, 0))
        return out

    # ------------------------------------------------------------------ handlers
    def _on_proficiency(self, text: str) -> list[Effect]:
        value = parse_proficiency(text)
        if value is None:
            return [self._reask(phrases.REASK_PROFICIENCY)]
        self.proficiency = value
        return [Note(phrases.note_proficiency(value)), *self._open_day1(greet=False)]

    def _resolve(self, arg: str) -> tuple[list[int] | None, str | None]:
        """Units named by ``arg`` (after ``replay``), or a problem."""
        a = arg.strip()
        if not self.shows_subtasks:
            if not a or normalize_label(a) in ("all", "task", "the whole task", "whole task"):
                return [0], None
            return None, phrases.NO_SUBTASKS_TODAY
        n = len(self.subtasks)
        if not a:
            k = self._offered if self._offered is not None else self._last_shown
            return ([k] if k is not None else [0]), None
        if normalize_label(a) == "all":
            return list(range(n)), None
        if re.fullmatch(r"#?\d+", a):
            k = int(a.lstrip("#"))
            if 1 <= k <= n:
                return [k - 1], None
            return None, phrases.no_subtask(k, n)
        key = normalize_label(a)
        for sub in self.subtasks:
            if key in (normalize_label(sub.label), normalize_label(sub.caption("semantic"))):
                return [sub.index], None
        for sub in self.subtasks:
            if key in _components(sub.label):
                return [sub.index], None
        return None, phrases.unknown_subtask(a, [s.label for s in self.subtasks])

    def _on_command(self, text: str) -> list[Effect]:
        words = text.strip().split(None, 1)
        verb = normalize_label(words[0]) if words else ""
        rest = words[1] if len(words) > 1 else ""
        if verb in ("replay", "again", "watch"):
            ks, problem = self._resolve(rest)
            if ks is None:
                return [self._reask(f"{problem} {self._q_command()}")]
            out: list[Effect] = []
            for k in ks:
                self.replay_counts[k] += 1
                self.replay_log.append(k)
                out.extend(self._show(k, again=True))
            self._offered = None
            out.append(Save(("state",)))
            out.append(self._command_prompt())
            return out
        if verb in ("practice", "practise") and not rest:
            return self._demo_request("practice", phrases.Q_PRACTICE)
        if verb == "perform" and not rest:
            return self._demo_request("perform", phrases.Q_PERFORM)
        if verb in ("help", "?"):
            text_help = (
                phrases.help_subtasks(len(self.subtasks))
                if self.shows_subtasks
                else phrases.HELP_WHOLE
            )
            return [Say(text_help), self._reask(self._q_command())]
        return [self._reask(f"{phrases.not_understood(text.strip())} {self._q_command()}")]

    def _on_demo_text(self, text: str) -> list[Effect]:
        if self._stage != "retention" and normalize_label(text) == "cancel":
            return [Note(phrases.NOTE_CANCELLED), self._command_prompt()]
        if self._stage == "retention":
            return [self._reask(phrases.REASK_RETENTION_DEMO)]
        return [self._reask(phrases.REASK_DEMO)]

    def _feedback(self, score: AttemptScore) -> tuple[str, int | None]:
        """The practice-feedback strategy's sentence and the unit it offers to replay."""
        worst = score.worst()
        offered = None
        if score.replay_suggestion() is not None and worst is not None:
            offered = self.gold_map[worst[0].index] if self.shows_subtasks else 0
        if not self.shows_subtasks:
            return phrases.feedback_timed(score), offered
        if worst is None or offered is None:
            return phrases.feedback(score), offered
        return phrases.feedback(score, self.subtasks[offered].label), offered

    def _on_practice(self, score: AttemptScore, file: str | None) -> list[Effect]:
        number = len(self.practice_attempts) + 1
        if not self.feedback_on:
            self.attempts.append(Attempt("practice", number, file, score, None, None))
            self._offered = None
            return [Say(phrases.PRACTICE_THANKS), Save(("scores",)), self._command_prompt()]
        text, offered = self._feedback(score)
        self.attempts.append(Attempt("practice", number, file, score, text, offered))
        self._offered = offered
        return [
            Note(phrases.note_practice(number, score.rmse_dtw)),
            Say(text),
            Save(("scores",)),
            self._command_prompt(),
        ]

    def _on_performance(self, score: AttemptScore, file: str | None) -> list[Effect]:
        self.performance = Attempt("performance", 1, file, score, None, None)
        self.attempts.append(self.performance)
        self._stage = "finished"
        self._pending = None
        return [
            Say(phrases.recorded(self.phase)),
            Note(phrases.note_recorded(self.phase, score.rmse_dtw, score.rmse_time)),
            Save(("scores",)),
            Finished(self.summary()),
        ]

    def summary(self) -> str:
        perf = self.performance
        rm = f"{perf.score.rmse_dtw:.3f}" if perf else "-"
        if self.phase == "retention":
            return phrases.summary_retention(rm)
        return phrases.summary_day1(self.total_replays, len(self.practice_attempts), rm)
