"""Everything the robot says in the expert dialogue, in one place.

Why one module: the wording is part of the protocol (the paper's section 3.1.2 gives the
three questions and the two announcements verbatim), the transcript goldens compare it
exactly, and the front ends (the TUI, the transcript runner, the simulated expert) must show
or recognise the same sentences. The state machine (``machine.py``) only ever speaks through
these constants and functions; front ends import them from here and keep only their own chrome
(hints, key help, "Baxter (plays ...)" narration).

Constants are exact sentences; functions build the few sentences that carry a label, a part
or a number. Labels and part names reaching them have already been checked by
:mod:`baxter_tutor.dialogue.answers` (no control characters).
"""

from __future__ import annotations

from collections.abc import Sequence

from baxter_tutor.common.text import plural
from baxter_tutor.dialogue.answers import MAX_LABEL_LENGTH

# The protocol's verbatim phrases (the paper's section 3.1.2).
Q_CORRECT = "Is the motion correct?"
Q_NAME = "What is the name of this motion?"
Q_DEMO = "Please show me the demonstration?"
SAY_KNOWN = "I know this motion"
SAY_NEW = "Sorry, this is new to me"

# Re-asks after an answer that does not fit.
REASK_JUDGEMENT = "Please answer yes, no, unimportant or continue (or give the motion's name)."
REASK_NAME = (
    f"Please give the motion's name (up to {MAX_LABEL_LENGTH} characters with at least one "
    "letter), Part: name, or continue."
)
REASK_EMPTY = "The name cannot be empty."
REASK_DEMO = (
    "Please show me the demonstration with the gamepad (or answer unimportant to discard "
    "this motion)."
)
REASK_YES_NO = "Please answer yes or no."
#: After "no" to the same-name question.
Q_OTHER_NAME = "Then what is the name of this motion?"
#: ``continue`` with nothing kept before the segment.
NOTHING_TO_CONTINUE = "There is no motion before this one to continue."


def q_same_name(label: str) -> str:
    """The question when a known label is given to a motion that does not match it."""
    return f"'{label}' was a different motion before: is this a new motion with the same name?"


def q_new_part(part: str, label: str | None = None) -> str:
    """The question when ``Part: label`` (or ``Part:`` alone, ``label`` None) names a part the
    task does not have yet."""
    question = f"There is no part '{part}' yet: start a new part '{part}'"
    return question + ("?" if label is None else f" with the motion '{label}'?")


def say_new_part(part: str) -> str:
    return f"New part '{part}': the next motions belong to it."


def say_part(part: str) -> str:
    return f"Part '{part}': the next motions belong to it."


def say_continued(label: str) -> str:
    """``continue``: the segment joins the previous subtask."""
    return f"The same motion, continued: this is part of '{label}'."


def bad_characters(codes: Sequence[str]) -> str:
    """Prefix of a re-ask after text with control or bidirectional-override characters;
    ``codes`` are their ``U+XXXX`` names (the characters themselves are never echoed)."""
    return f"Names cannot contain control characters ({', '.join(codes)}). "


# Notes: dialogue-log lines that are not spoken.
def note_skipped(segment_index: int, duration: float) -> str:
    return f"skipped segment {segment_index} ({duration:.2f} s, no joint moves)"


def note_discarded(segment_index: int) -> str:
    return f"discarded segment {segment_index} (unimportant)"


def note_repeat_continued(segment_index: int, label: str) -> str:
    """``continue`` extended a repeat: it is no longer the motion it repeated."""
    return (
        f"segment {segment_index} was a repeat of '{label}'; continued, it is a new motion "
        f"named '{label}'"
    )


NOTE_NOTHING_TO_UNDO = "nothing to undo"


def note_undid(answer: str | None) -> str:
    """``answer``: the text taken back, or ``None`` for a demonstration."""
    return "undid the demonstration" if answer is None else f"undid the answer {answer!r}"


def summary(
    n_subtasks: int,
    n_new: int,
    n_repeat: int,
    n_demo: int,
    n_discarded: int,
    n_skipped: int,
    n_joined: int = 0,
) -> str:
    """The one-line summary of a finished dialogue."""
    text = (
        f"{plural(n_subtasks, 'subtask')} kept ({n_new} new, {n_repeat} repeated, {n_demo} "
        f"demonstrated); {n_discarded} discarded as unimportant; {n_skipped} skipped (still)"
    )
    if n_joined:
        text += f"; {n_joined} joined to the previous subtask"
    return text


__all__ = [
    "NOTE_NOTHING_TO_UNDO",
    "NOTHING_TO_CONTINUE",
    "Q_CORRECT",
    "Q_DEMO",
    "Q_NAME",
    "Q_OTHER_NAME",
    "REASK_DEMO",
    "REASK_EMPTY",
    "REASK_JUDGEMENT",
    "REASK_NAME",
    "REASK_YES_NO",
    "SAY_KNOWN",
    "SAY_NEW",
    "bad_characters",
    "note_discarded",
    "note_repeat_continued",
    "note_skipped",
    "note_undid",
    "q_new_part",
    "q_same_name",
    "say_continued",
    "say_new_part",
    "say_part",
    "summary",
]
