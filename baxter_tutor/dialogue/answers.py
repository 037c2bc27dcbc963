"""Reading the expert's typed answers: judgements, labels and ``Part: label``.

The rules (also in docs/dialogue.md):

- Judgements, compared case-insensitively after trimming spaces and a trailing ``.``/``!``:
  yes = ``yes y yeah yep correct right``; no = ``no n nope wrong incorrect``;
  unimportant = ``unimportant u skip irrelevant`` and ``not important``.
- A label is any other text that, after trimming and collapsing inner whitespace, is 1 to
  :data:`MAX_LABEL_LENGTH` characters long, contains at least one letter, has no control
  characters, no ``?`` (a question is not a name) and is not one of the words above nor a
  non-answer (``help``, ``?``, ``maybe``, ``not sure``, ``ok``...). Its display form keeps
  the expert's spelling; labels are *matched* by :func:`normalize_label` (case-folded, inner
  whitespace collapsed), so ``Wave  Hand`` and ``wave hand`` are the same known motion.
- ``Part: label`` (split at the first ``:``) attaches the label to that part of the task.
  Part names are matched like labels. An unknown part name is refused (the re-ask lists the
  parts) rather than creating a part: a typo must not silently grow the task.
"""

from __future__ import annotations

import re
import unicodedata
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

#: Longest label accepted (characters, after whitespace is collapsed).
MAX_LABEL_LENGTH = 60

YES_WORDS: frozenset[str] = frozenset({"yes", "y", "yeah", "yep", "correct", "right"})
NO_WORDS: frozenset[str] = frozenset({"no", "n", "nope", "wrong", "incorrect"})
UNIMPORTANT_WORDS: frozenset[str] = frozenset(
    {"unimportant", "u", "skip", "irrelevant", "not important"}
)
HELP_WORDS: frozenset[str] = frozenset({"help", "?"})
#: Non-answers: re-asked, never taken as a label.
UNSURE_WORDS: frozenset[str] = frozenset(
    {
        "maybe",
        "perhaps",
        "not sure",
        "unsure",
        "dunno",
        "idk",
        "i don't know",
        "don't know",
        "ok",
        "okay",
        "what",
        "huh",
        "hmm",
    }
)
RESERVED_WORDS: frozenset[str] = (
    YES_WORDS | NO_WORDS | UNIMPORTANT_WORDS | HELP_WORDS | UNSURE_WORDS
)

AnswerKind = Literal["yes", "no", "unimportant", "label", "empty", "invalid"]

_WS = re.compile(r"\s+")


def clean_label(text: str) -> str:
    """Display form of a label or part name: trimmed, inner whitespace collapsed to one space."""
    return _WS.sub(" ", text).strip()


def normalize_label(text: str) -> str:
    """Matching key of a label or part name: :func:`clean_label`, then case-folded.

    Two labels name the same motion exactly when their keys are equal.
    """
    return clean_label(text).casefold()


def _judgement_key(text: str) -> str:
    return normalize_label(text).rstrip(".!").strip()


@dataclass(frozen=True)
class Answer:
    """One parsed answer.

    ``kind`` is a judgement (``yes``/``no``/``unimportant``), ``label`` (``label`` set, ``part``
    the canonical part name when written ``Part: label``), ``empty`` (no label text; ``part`` may
    be set) or ``invalid`` (``problem`` says why: ``"help"``, ``"unknown_part"``,
    ``"no_letter"``, ``"question"``, ``"too_long"``, ``"control"``, ``"reserved"``; ``part``
    holds the unknown part name for ``"unknown_part"``).
    """

    kind: AnswerKind
    label: str | None = None
    part: str | None = None
    problem: str | None = None


def parse_judgement(text: str) -> Literal["yes", "no", "unimportant"] | None:
    """``yes``/``no``/``unimportant`` if ``text`` is one of their words, else ``None``."""
    key = _judgement_key(text)
    if key in YES_WORDS:
        return "yes"
    if key in NO_WORDS:
        return "no"
    if key in UNIMPORTANT_WORDS:
        return "unimportant"
    return None


def _label_problem(label: str) -> str | None:
    if any(unicodedata.category(c) == "Cc" for c in label):
        return "control"
    if len(label) > MAX_LABEL_LENGTH:
        return "too_long"
    if not any(c.isalpha() for c in label):
        return "no_letter"
    if "?" in label:
        return "question"
    if _judgement_key(label) in RESERVED_WORDS:
        return "reserved"
    return None


def parse_label(text: str, parts: Sequence[str]) -> Answer:
    """Read ``text`` as a label, optionally ``Part: label``; ``parts`` are the task's parts.

    Returns an :class:`Answer` of kind ``label``, ``empty`` or ``invalid``; never a judgement.
    """
    raw = text
    part: str | None = None
    if ":" in raw:
        head, tail = raw.split(":", 1)
        key = normalize_label(head)
        by_key = {normalize_label(p): p for p in parts}
        if key not in by_key:
            return Answer("invalid", part=clean_label(head), problem="unknown_part")
        part = by_key[key]
        raw = tail
    label = clean_label(raw)
    if not label:
        return Answer("empty", part=part)
    if normalize_label(label) in HELP_WORDS:
        return Answer("invalid", part=part, problem="help")
    problem = _label_problem(label)
    if problem is not None:
        return Answer("invalid", label=label, part=part, problem=problem)
    return Answer("label", label=label, part=part)


def parse_answer(text: str, parts: Sequence[str]) -> Answer:
    """Read an answer to "Is the motion correct?": a judgement word, else a label.

    A label here means "yes, and this is its name" (the paper's shortcut).
    """
    if not clean_label(text):
        return Answer("empty")
    judgement = parse_judgement(text)
    if judgement is not None:
        return Answer(judgement)
    if normalize_label(text) in HELP_WORDS:
        return Answer("invalid", problem="help")
    return parse_label(text, parts)


__all__ = [
    "MAX_LABEL_LENGTH",
    "NO_WORDS",
    "RESERVED_WORDS",
    "UNSURE_WORDS",
    "UNIMPORTANT_WORDS",
    "YES_WORDS",
    "Answer",
    "AnswerKind",
    "clean_label",
    "normalize_label",
    "parse_answer",
    "parse_judgement",
    "parse_label",
]


def combined_label(labels: Sequence[str]) -> str:
    """One label for a demonstration of several gold inputs: ``a + b``; when that is longer
    than a label may be and all share a ``prefix:``, ``prefix: a + b``; else the first label
    and ``+ ...``."""
    label = " + ".join(labels)
    if len(labels) < 2 or len(label) <= MAX_LABEL_LENGTH:
        return label
    heads = {lab.split(":", 1)[0] for lab in labels}
    if len(heads) == 1 and all(":" in lab for lab in labels):
        head = heads.pop()
        short = f"{head}: " + " + ".join(lab.split(":", 1)[1].strip() for lab in labels)
        if len(short) <= MAX_LABEL_LENGTH:
            return short
    return (labels[0] + " + ...")[:MAX_LABEL_LENGTH]


def label_components(label: str) -> list[str]:
    """The gold labels a :func:`combined_label` stands for (``["x"]`` for a plain label)."""
    if label.endswith(" + ..."):
        return [label[: -len(" + ...")]]
    parts = label.split(" + ")
    if len(parts) > 1 and ":" in parts[0] and not any(":" in p for p in parts[1:]):
        head = parts[0].split(":", 1)[0]
        full = [parts[0]] + [f"{head}: {p}" for p in parts[1:]]
        return full
    return parts
