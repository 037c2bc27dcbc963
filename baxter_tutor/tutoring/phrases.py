"""Everything the robot says to a novice, in one place (docs/tutoring.md).

Why one module: the study's two conditions differ in *what is presented* (the paper's section
5.1), so the words are part of the experiment. Keeping every sentence here lets a reader (or a
test) check that the control condition's lines carry no label and no subtask structure, and
lets a researcher change the wording without touching the protocol
(:mod:`baxter_tutor.tutoring.machine`) or the scoring (:mod:`baxter_tutor.tutoring.scoring`).

Nothing here decides anything: each function turns already-decided facts into words.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from baxter_tutor.common.text import plural
from baxter_tutor.robot.joints import JOINT_TITLES
from baxter_tutor.tutoring.scoring import GOOD_ENOUGH

if TYPE_CHECKING:
    from baxter_tutor.tutoring.scoring import AttemptScore, SubtaskScore

__all__ = [
    "GOOD_ENOUGH",
    "Q_COMMAND_SUBTASKS",
    "Q_COMMAND_WHOLE",
    "Q_PERFORM",
    "Q_PRACTICE",
    "Q_PROFICIENCY",
    "Q_RETENTION",
    "REASK_DEMO",
    "REASK_PROFICIENCY",
    "REASK_RETENTION_DEMO",
    "direction_words",
    "feedback",
    "plural",
]


# ----------------------------------------------------------------------------- questions
Q_PROFICIENCY = (
    "Before we start: how well can you use a gamepad? Answer from 1 (never used one) "
    "to 5 (very well)."
)
REASK_PROFICIENCY = "Please answer with one whole number from 1 to 5."
Q_COMMAND_SUBTASKS = (
    "What would you like to do? Type replay N to watch a subtask again, practice to try "
    "the whole task, or perform when you are ready."
)
Q_COMMAND_WHOLE = (
    "What would you like to do? Type replay to watch the whole task again, practice to try "
    "it, or perform when you are ready."
)
Q_PRACTICE = "Show me the whole task with the gamepad (practice)."
Q_PERFORM = "Now perform the whole task once, from the start pose. This one is recorded."
Q_RETENTION = "Please perform the whole task once, from memory. This one is recorded."
REASK_DEMO = "Please show the motion with the gamepad, or type cancel to go back."
REASK_RETENTION_DEMO = (
    "Please perform the whole task with the gamepad; today there is no demonstration."
)


# ----------------------------------------------------------------------------- day 1
def greeting(participant: str, task: str) -> str:
    who = f", {participant}" if participant else ""
    return f'Hello{who}. I am Baxter, and today I will teach you "{task}".'


def intro_subtasks(n: int) -> str:
    """The semantic condition: the task is shown cut into named subtasks."""
    return (
        f"I will show you the task one subtask at a time: {plural(n, 'subtask')}. "
        "I will name each subtask and show where it belongs in the task."
    )


INTRO_WHOLE = (
    "I will show you the whole task. You can watch it again as often as you like, and "
    "practise as often as you like."
)


def subtask_caption(number: int, n: int, part: str, label: str, *, again: bool = False) -> str:
    """The line beside a subtask's playback (semantic condition): its label and place."""
    head = f"Subtask {number} of {n}" + (", again" if again else "")
    return f"{head}: {part} > {label}."


def whole_caption(*, again: bool = False) -> str:
    """The line beside the whole-task playback (control condition): no label, no subtask."""
    return "Here is the whole task again." if again else "Here is the whole task."


def help_subtasks(n: int) -> str:
    return (
        f"replay N shows subtask N (1 to {n} or its label) again; replay alone shows the last "
        "one again; replay all shows the whole task; practice lets you try the whole task; "
        "perform records your final attempt."
    )


HELP_WHOLE = (
    "replay shows the whole task again; practice lets you try the whole task; perform "
    "records your final attempt."
)


def no_subtask(k: int, n: int) -> str:
    return f"There is no subtask {k}: they are numbered 1 to {n}."


NO_SUBTASKS_TODAY = "I show the task as a whole: type replay to watch it again."


def unknown_subtask(name: str, labels: list[str]) -> str:
    return f"I do not know a subtask called {name!r}. The subtasks are: {'; '.join(labels)}."


def not_understood(text: str) -> str:
    return f"I did not understand {text!r}."


PRACTICE_THANKS = (
    "Thank you. You can practise again, watch the task again, or perform when you are ready."
)
NOTE_CANCELLED = "attempt cancelled"


def note_proficiency(value: int) -> str:
    return f"self-reported gamepad proficiency: {value} of 5"


def note_practice(number: int, rmse_dtw: float) -> str:
    return f"practice {number}: {rmse_dtw:.3f} rad off the reference (DTW-aligned)"


# ----------------------------------------------------------------------------- retention
def welcome_back(participant: str, task: str, gap_days: float | None) -> str:
    who = f", {participant}" if participant else ""
    when = ""
    if gap_days is not None:
        when = f' It has been {gap_days:.1f} days since you learned "{task}".'
    return f"Welcome back{who}.{when}"


RETENTION_LABELS = "Today there is no demonstration. Here are the subtasks, in order:"
RETENTION_JOINTS = "Today there is no demonstration. Here are the joints to move, in order:"


def retention_item(number: int, text: str) -> str:
    return f"{number}. {text}."


def label_cue(part: str, label: str) -> str:
    """The semantic condition's retention instruction: the label and its place."""
    return f"{part} > {label}"


#: Imperative verbs for the joint words of :mod:`baxter_tutor.learning.describe`
#: ("e1 bends" -> "bend e1"); words not listed keep "move" ("s1 down" -> "move s1 down").
_VERBS: dict[str, str] = {
    "bends": "bend",
    "straightens": "straighten",
    "rolls": "roll",
    "pitches": "pitch",
}


def joint_imperative(word: str) -> str:
    """One joint word as an instruction: ``"e1 bends"`` -> ``"bend e1"``, ``"e0 rolls cw"``
    -> ``"roll e0 cw"``, ``"s1 down"`` -> ``"move s1 down"``."""
    joint, _, rest = word.partition(" ")
    verb, _, tail = rest.partition(" ")
    if verb in _VERBS:
        return " ".join(x for x in (_VERBS[verb], joint, tail) if x)
    return f"move {word}"


def joint_cue(instruction: str) -> str:
    """The control condition's retention instruction: which joints to move, which way
    (``"s1 down, e0 rolls cw"`` -> ``"Move s1 down and roll e0 cw"``)."""
    if instruction == "hold still":
        return "Hold still"
    parts = [joint_imperative(w.strip()) for w in instruction.split(",") if w.strip()]
    text = parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " and " + parts[-1]
    return text[0].upper() + text[1:]


# ----------------------------------------------------------------------------- the end
def recorded(phase: str) -> str:
    what = "Today's performance" if phase == "day1" else "The retention test"
    return f"Thank you. {what} is recorded."


def note_recorded(phase: str, rmse_dtw: float, rmse_time: float) -> str:
    what = "today's performance" if phase == "day1" else "the retention test"
    return f"{what}: RMSE {rmse_dtw:.3f} rad DTW-aligned, {rmse_time:.3f} rad time-normalised"


def summary_day1(replays: int, practice: int, rmse: str) -> str:
    return (
        f"day 1 recorded: {plural(replays, 'replay')} asked, "
        f"{plural(practice, 'practice attempt')}, performance RMSE {rmse} rad (DTW-aligned)"
    )


def summary_retention(rmse: str) -> str:
    return f"retention test recorded (RMSE {rmse} rad, DTW-aligned)"


# ----------------------------------------------------------------------------- feedback
#: Signed error (attempt minus reference) words per short joint name: (positive, negative).
#: The left arm's; :func:`direction_words` mirrors the roll/swing joints for the right arm.
_WORDS: dict[str, tuple[str, str]] = {
    "s0": ("swung {x} rad too far outward", "swung {x} rad too far inward"),
    "s1": ("stayed {x} rad too low", "went {x} rad too high"),
    "e0": ("was rolled {x} rad too far ccw", "was rolled {x} rad too far cw"),
    "e1": ("was bent {x} rad too much", "stayed {x} rad too straight"),
    "w0": ("was rolled {x} rad too far ccw", "was rolled {x} rad too far cw"),
    "w1": ("pitched the hand {x} rad too far down", "pitched the hand {x} rad too far up"),
    "w2": ("was rolled {x} rad too far ccw", "was rolled {x} rad too far cw"),
}
_SPOKEN: dict[str, str] = {
    "s0": "the shoulder s0",
    "s1": "the shoulder s1",
    "e0": "the elbow e0",
    "e1": "the elbow e1",
    "w0": "the wrist w0",
    "w1": "the wrist w1",
    "w2": "the wrist w2",
}


def direction_words(joint: str, signed: float, side: str = "left") -> str:
    """Words for a signed error ``signed`` = attempt minus reference (rad) on ``joint``.

    >>> direction_words("s1", 0.3)
    'stayed 0.30 rad too low'
    """
    pos, neg = _WORDS[joint]
    s = signed
    if side == "right" and joint in ("s0", "e0", "w0", "w2"):
        s = -s
    return (pos if s > 0 else neg).format(x=f"{abs(signed):.2f}")


def _what(st: SubtaskScore, joint: str, side: str) -> str:
    rms = st.rmse_per_joint[joint]
    mean = st.mean_error[joint]
    who = _SPOKEN.get(joint, JOINT_TITLES.get(joint, joint))
    if abs(mean) >= 0.5 * rms:
        return f"{who} {direction_words(joint, mean, side)}"
    return f"{who} was off by about {rms:.2f} rad, back and forth"


def _praise(score: AttemptScore) -> str:
    return (
        f"Well done: every part of the task stayed within {GOOD_ENOUGH:.2f} rad of the "
        f"demonstration (overall {score.rmse_dtw:.3f} rad)."
    )


def feedback(score: AttemptScore, name: str | None = None) -> str:
    """What the robot says after a practice attempt when subtasks were taught by name.

    Names the subtask (``name``, default its label) and joint with the largest RMSE. When the
    joint's mean error carries most of it (|mean| at least half the RMSE) the error has a
    direction ("stayed 0.30 rad too low"); otherwise the sentence gives the RMS size. Ends by
    offering to replay that subtask.
    """
    w = score.worst()
    if w is None:
        return f"Overall the motion was {score.rmse_dtw:.2f} rad off the demonstration."
    st, joint = w
    if st.rmse_per_joint[joint] < GOOD_ENOUGH:
        return _praise(score)
    who = f"'{st.label if name is None else name}'"
    return f"In {who}, {_what(st, joint, score.side)}. You can replay {who} to watch it again."


def feedback_numbered(score: AttemptScore, number: int) -> str:
    """:func:`feedback` naming the subtask by its number (no label)."""
    w = score.worst()
    if w is None or w[0].rmse_per_joint[w[1]] < GOOD_ENOUGH:
        return feedback(score)
    st, joint = w
    return (
        f"In subtask {number}, {_what(st, joint, score.side)}. You can replay subtask "
        f"{number} to watch it again."
    )


def feedback_timed(score: AttemptScore) -> str:
    """Feedback for the whole-task condition: *when* in the task, never which subtask.

    The time is where the worst part starts in the reference motion, so the sentence carries
    no label and no subtask structure (docs/tutoring.md).
    """
    w = score.worst()
    if w is None or w[0].rmse_per_joint[w[1]] < GOOD_ENOUGH:
        return feedback(score)
    st, joint = w
    return (
        f"About {st.start:.1f} s into the task, {_what(st, joint, score.side)}. You can type "
        "replay to watch the whole task again."
    )
