"""The robot as tutor (the paper's sections 3.2 and 5) as a deterministic state machine.

:class:`NoviceTutoring` teaches one novice the task an expert session learned, in one of the
study's two conditions, and scores what the novice does. Like the expert dialogue it does no
I/O: every input (:meth:`~NoviceTutoring.answer`, :meth:`~NoviceTutoring.demonstration`)
returns a list of the same effects (:mod:`baxter_tutor.dialogue.effects`: Say, Ask, Play,
RequestDemonstration, Note, Save, Finished) for a front end to carry out, and the same inputs
in the same order give the same state, so a session is resumed by replaying its journal.

The protocol (docs/tutoring.md):

**Day 1** (``phase="day1"``). Unless the proficiency was given, the robot asks for the
self-reported gamepad proficiency (1 to 5) and re-asks until it gets one. Then it
demonstrates the task subtask by subtask: a Say with the caption and a Play of the subtask's
motion. The caption in the ``semantic`` condition is the label and its place in the tree
(``Hello > salute outward``); in the ``control`` condition only the joints to move
(``Move s1 down, e0 rolls cw``), never a label. Then it waits for a command:

- ``replay`` (the last subtask shown, or the one the last feedback named), ``replay N``
  (1-based), ``replay all``, and in the semantic condition ``replay <label>``: every replayed
  subtask is counted;
- ``practice``: the novice shows the whole task (a demonstration); it is scored against the
  gold standard and the robot says which subtask and joint were furthest off, offering to
  replay that subtask;
- ``perform``: the recorded day-1 performance (a demonstration), scored and stored; the
  session is then finished;
- ``help``. While a practice or performance is awaited, ``cancel`` goes back to the commands.

**Retention** (``phase="retention"``): no demonstration and no replay. The robot gives the
instructions (the labels in order for the semantic group, the joint instructions for the
control group) and asks for one performance, which is scored and stored.

Scoring is :func:`baxter_tutor.tutoring.scoring.score_attempt` against the gold standard and
its subtasks (one per gold input). The feedback sentence is
:func:`~baxter_tutor.tutoring.scoring.feedback` with the gold subtask renamed to the subtask the
novice was taught (its label, or "subtask N" in the control condition).
"""

from __future__ import annotations

import dataclasses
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
from baxter_tutor.tutoring.scoring import AttemptScore, Subtask, feedback, score_attempt

__all__ = [
    "CONDITIONS",
    "PHASES",
    "Q_COMMAND",
    "Q_PERFORM",
    "Q_PRACTICE",
    "Q_PROFICIENCY",
    "Q_RETENTION",
    "Attempt",
    "NoviceTutoring",
    "TeachingSubtask",
    "TutoringError",
    "gold_to_teaching",
    "joint_instruction",
    "parse_proficiency",
]

CONDITIONS: tuple[str, str] = ("semantic", "control")
PHASES: tuple[str, str] = ("day1", "retention")

Q_PROFICIENCY = (
    "Before we start: how well can you use a gamepad? Answer from 1 (never used one) "
    "to 5 (very well)."
)
REASK_PROFICIENCY = "Please answer with one whole number from 1 to 5."
Q_COMMAND = (
    "What would you like to do? Type replay N to watch a subtask again, practice to try "
    "the whole task, or perform when you are ready."
)
Q_PRACTICE = "Show me the whole task with the gamepad (practice)."
Q_PERFORM = "Now perform the whole task once, from the start pose. This one is recorded."
Q_RETENTION = "Please perform the whole task once, from memory. This one is recorded."
REASK_DEMO = "Please show the motion with the gamepad, or type cancel to go back."
REASK_RETENTION_DEMO = (
    "Please perform the whole task with the gamepad; today there is no demonstration."
)

ALLOWED_PROFICIENCY: tuple[str, ...] = ("1", "2", "3", "4", "5")
ALLOWED_COMMAND_SEMANTIC: tuple[str, ...] = (
    "replay",
    "replay <N>",
    "replay <label>",
    "replay all",
    "practice",
    "perform",
    "help",
)
ALLOWED_COMMAND_CONTROL: tuple[str, ...] = (
    "replay",
    "replay <N>",
    "replay all",
    "practice",
    "perform",
    "help",
)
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
        """What is shown (and spoken) beside the playback in ``condition``."""
        if condition == "semantic":
            return f"{self.part} > {self.label}"
        if self.instruction == "hold still":
            return "Hold still"
        return f"Move {self.instruction}"

    def name(self, condition: str) -> str:
        """How the robot refers to it in words: its label, or "subtask N" without labels."""
        return self.label if condition == "semantic" else f"subtask {self.number}"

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
        The gold standard every performance is scored against.
    gold_subtasks : sequence of Subtask
        Its subtasks in gold time (one per gold input).
    condition : ``"semantic"`` or ``"control"``
    phase : ``"day1"`` or ``"retention"``
    proficiency : int 1..5 or None
        None on day 1: the robot asks.
    start_pose : array shape ``(7,)``, optional
        Where every attempt starts (default: the gold's first pose).
    task : str
        The task's name, for the robot's lines.
    gap_days : float, optional
        Retention only: days since the day-1 performance, said in the welcome.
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
        task: str = "Hello, please",
        gap_days: float | None = None,
        participant: str = "",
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
        self.subtasks: tuple[TeachingSubtask, ...] = tuple(subtasks)
        self.gold = gold
        self.gold_subtasks: tuple[Subtask, ...] = tuple(gold_subtasks)
        self.condition = condition
        self.phase = phase
        self.task = task
        self.participant = participant
        self.gap_days = gap_days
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
        self.replay_counts: list[int] = [0] * len(self.subtasks)
        self.replay_log: list[int] = []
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
    def total_replays(self) -> int:
        return sum(self.replay_counts)

    @property
    def practice_attempts(self) -> list[Attempt]:
        return [a for a in self.attempts if a.kind == "practice"]

    @property
    def offered_replay(self) -> int | None:
        """The taught subtask the last feedback offered to replay (0-based), or None."""
        return self._offered

    def teaching_index_of_gold(self, gold_index: int) -> int:
        return self.gold_map[int(gold_index)]

    def gold_indices_of(self, teaching_index: int) -> list[int]:
        """The gold subtasks a taught subtask carries (may be empty)."""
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

    def _allowed_commands(self) -> tuple[str, ...]:
        return ALLOWED_COMMAND_SEMANTIC if self.condition == "semantic" else ALLOWED_COMMAND_CONTROL

    def _show(self, k: int, *, again: bool = False) -> list[Effect]:
        sub = self.subtasks[k]
        self._last_shown = k
        caption = sub.caption(self.condition)
        n = len(self.subtasks)
        head = f"Subtask {sub.number} of {n}" + (", again" if again else "")
        label = sub.label if self.condition == "semantic" else None
        return [
            Say(f"{head}: {caption}."),
            Play(sub.trajectory, k, label, 0.0, float(sub.trajectory.duration)),
        ]

    def _command_prompt(self) -> Ask:
        self._stage = "command"
        return self._ask(Q_COMMAND, "command", self._allowed_commands())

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
            who = f", {self.participant}" if self.participant else ""
            return [
                Say(f'Hello{who}. I am Baxter, and today I will teach you "{self.task}".'),
                self._ask(Q_PROFICIENCY, "rating", ALLOWED_PROFICIENCY),
            ]
        return self._open_day1(greet=True)

    def _open_day1(self, *, greet: bool) -> list[Effect]:
        out: list[Effect] = []
        if greet:
            who = f", {self.participant}" if self.participant else ""
            out.append(Say(f'Hello{who}. I am Baxter, and today I will teach you "{self.task}".'))
        how = (
            "I will name each subtask and show where it belongs in the task."
            if self.condition == "semantic"
            else "For each subtask I will tell you which joints to move."
        )
        out.append(
            Say(
                f"I will show you the task one subtask at a time: {len(self.subtasks)} "
                f"subtasks. {how}"
            )
        )
        for k in range(len(self.subtasks)):
            out.extend(self._show(k))
        out.append(Save(("state",)))
        out.append(self._command_prompt())
        return out

    def _open_retention(self) -> list[Effect]:
        self._stage = "retention"
        who = f", {self.participant}" if self.participant else ""
        when = ""
        if self.gap_days is not None:
            when = f' It has been {self.gap_days:.1f} days since you learned "{self.task}".'
        out: list[Effect] = [Say(f"Welcome back{who}.{when}")]
        if self.condition == "semantic":
            out.append(Say("Today there is no demonstration. Here are the subtasks, in order:"))
        else:
            out.append(
                Say("Today there is no demonstration. Here are the joints to move, in order:")
            )
        for sub in self.subtasks:
            out.append(Say(f"{sub.number}. {sub.caption(self.condition)}."))
        return out + self._demo_request("retention", Q_RETENTION)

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
        RequestDemonstration: scored against the gold standard."""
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
            for sub in self.subtasks:
                out.append(Say(f"{sub.number}. {sub.caption(self.condition)}."))
        out.append(self._pending)
        if self._pending.awaiting == "demonstration":
            out.append(RequestDemonstration(self.start_pose, 0))
        return out

    # ------------------------------------------------------------------ handlers
    def _on_proficiency(self, text: str) -> list[Effect]:
        value = parse_proficiency(text)
        if value is None:
            return [self._reask(REASK_PROFICIENCY)]
        self.proficiency = value
        return [
            Note(f"self-reported gamepad proficiency: {value} of 5"),
            *self._open_day1(greet=False),
        ]

    def _resolve(self, arg: str) -> tuple[list[int] | None, str | None]:
        """Taught subtask indices named by ``arg`` (after ``replay``), or a problem."""
        n = len(self.subtasks)
        a = arg.strip()
        if not a:
            k = self._offered if self._offered is not None else self._last_shown
            return ([k] if k is not None else [0]), None
        if normalize_label(a) == "all":
            return list(range(n)), None
        if re.fullmatch(r"#?\d+", a):
            k = int(a.lstrip("#"))
            if 1 <= k <= n:
                return [k - 1], None
            return None, f"There is no subtask {k}: they are numbered 1 to {n}."
        if self.condition != "semantic":
            return None, f"Please name the subtask by its number, 1 to {n}."
        key = normalize_label(a)
        for sub in self.subtasks:
            if key in (normalize_label(sub.label), normalize_label(sub.caption("semantic"))):
                return [sub.index], None
        for sub in self.subtasks:
            if key in _components(sub.label):
                return [sub.index], None
        known = "; ".join(s.label for s in self.subtasks)
        return None, f"I do not know a subtask called {a!r}. The subtasks are: {known}."

    def _on_command(self, text: str) -> list[Effect]:
        words = text.strip().split(None, 1)
        verb = normalize_label(words[0]) if words else ""
        rest = words[1] if len(words) > 1 else ""
        if verb in ("replay", "again", "watch"):
            ks, problem = self._resolve(rest)
            if ks is None:
                return [self._reask(f"{problem} {Q_COMMAND}")]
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
            return self._demo_request("practice", Q_PRACTICE)
        if verb == "perform" and not rest:
            return self._demo_request("perform", Q_PERFORM)
        if verb in ("help", "?"):
            return [Say(self._help_text()), self._reask(Q_COMMAND)]
        return [self._reask(f"I did not understand {text.strip()!r}. {Q_COMMAND}")]

    def _help_text(self) -> str:
        n = len(self.subtasks)
        by_name = " or its label" if self.condition == "semantic" else ""
        return (
            f"replay N shows subtask N (1 to {n}{by_name}) again; replay alone shows the last "
            "one again; replay all shows the whole task; practice lets you try the whole task "
            "and tells you what was furthest off; perform records your final attempt."
        )

    def _on_demo_text(self, text: str) -> list[Effect]:
        if self._stage != "retention" and normalize_label(text) == "cancel":
            return [Note("attempt cancelled"), self._command_prompt()]
        if self._stage == "retention":
            return [self._reask(REASK_RETENTION_DEMO)]
        return [self._reask(REASK_DEMO)]

    def _named_feedback(self, score: AttemptScore) -> tuple[str, int | None]:
        """The feedback sentence about the taught subtask carrying the worst gold subtask."""
        worst = score.worst()
        if worst is None:
            return feedback(score), None
        st, _ = worst
        k = self.gold_map[st.index]
        name = self.subtasks[k].name(self.condition)
        renamed = dataclasses.replace(
            score,
            subtasks=tuple(
                dataclasses.replace(s, label=name) if s.index == st.index else s
                for s in score.subtasks
            ),
        )
        text = feedback(renamed)
        if self.condition != "semantic":
            text = text.replace(f"'{name}'", name)
        offered = k if score.replay_suggestion() is not None else None
        return text, offered

    def _on_practice(self, score: AttemptScore, file: str | None) -> list[Effect]:
        text, offered = self._named_feedback(score)
        number = len(self.practice_attempts) + 1
        self.attempts.append(Attempt("practice", number, file, score, text, offered))
        self._offered = offered
        out: list[Effect] = [
            Note(
                f"practice {number}: {score.rmse_dtw:.3f} rad off the gold standard (DTW-aligned)"
            ),
            Say(text),
            Save(("scores",)),
        ]
        out.append(self._command_prompt())
        return out

    def _on_performance(self, score: AttemptScore, file: str | None) -> list[Effect]:
        kind = "performance"
        self.performance = Attempt(kind, 1, file, score, None, None)
        self.attempts.append(self.performance)
        self._stage = "finished"
        self._pending = None
        what = "today's performance" if self.phase == "day1" else "the retention test"
        return [
            Say(f"Thank you. {what[0].upper() + what[1:]} is recorded."),
            Note(
                f"{what}: RMSE {score.rmse_dtw:.3f} rad DTW-aligned, "
                f"{score.rmse_time:.3f} rad time-normalised"
            ),
            Save(("scores",)),
            Finished(self.summary()),
        ]

    def summary(self) -> str:
        if self.phase == "retention":
            perf = self.performance
            rm = f"{perf.score.rmse_dtw:.3f}" if perf else "-"
            return f"retention test recorded (RMSE {rm} rad, DTW-aligned)"
        perf = self.performance
        rm = f"{perf.score.rmse_dtw:.3f}" if perf else "-"
        return (
            f"day 1 recorded: {self.total_replays} replays asked, "
            f"{len(self.practice_attempts)} practice attempts, performance RMSE {rm} rad "
            "(DTW-aligned)"
        )
