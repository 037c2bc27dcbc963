"""Reading the expert's typed answers: commands, labels, ``Part: label`` and ``Part:``.

The rules (also in docs/dialogue.md):

- **Commands** are exact one-word answers, compared case-insensitively after trimming
  spaces: ``yes``/``y``, ``no``/``n``, ``unimportant``/``u`` and ``continue``. Nothing else is
  a command: ``yank up``, ``nope``, ``unimportant stuff``, ``nod`` and ``reach`` are labels.
  (A command word with punctuation, ``Yes.``, is neither: it is re-asked.)
- A **label** is any other text that, after trimming and collapsing inner whitespace, is 1 to
  :data:`MAX_LABEL_LENGTH` characters long, contains at least one letter, has no ``?`` (a
  question is not a name), is not a command word (with or without trailing ``.``/``!``) nor a
  non-answer (``help``, ``?``, ``maybe``, ``not sure``, ``ok``...). Its display form keeps
  the expert's spelling; labels are *matched* by :func:`normalize_label` (case-folded, inner
  whitespace collapsed), so ``Wave  Hand`` and ``wave hand`` are the same label.
- **Text with control characters** (C0 and C1 controls, DEL, line and paragraph separators,
  bidirectional overrides and isolates such as U+202E, other invisible format characters;
  a tab counts as a space) is refused as a whole, whatever it would have meant.
- ``Part: label`` (split at the first ``:``) attaches the label to that part of the task;
  ``Part:`` alone moves to that part. The part name follows the label rules. Whether it is a
  part the task already has is reported (:attr:`Answer.new_part`); the dialogue decides what
  a new one means. A label therefore never contains a ``:`` unless a part comes first
  (``Please: circle: up``).
"""

from __future__ import annotations

import re
import unicodedata
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

#: Longest label accepted (characters, after whitespace is collapsed).
MAX_LABEL_LENGTH = 60

#: The exact command words and what they mean.
COMMANDS: dict[str, Literal["yes", "no", "unimportant", "continue"]] = {
    "yes": "yes",
    "y": "yes",
    "no": "no",
    "n": "no",
    "unimportant": "unimportant",
    "u": "unimportant",
    "continue": "continue",
}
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
RESERVED_WORDS: frozenset[str] = frozenset(COMMANDS) | HELP_WORDS | UNSURE_WORDS
#: Format characters that are not refused: joiners some scripts (and emoji) need.
_ALLOWED_FORMAT = frozenset({"\u200c", "\u200d"})

AnswerKind = Literal["yes", "no", "unimportant", "continue", "label", "part", "empty", "invalid"]

_WS = re.compile(r"\s+")


def clean_label(text: str) -> str:
    """Display form of a label or part name: trimmed, inner whitespace collapsed to one space."""
    return _WS.sub(" ", text).strip()


def normalize_label(text: str) -> str:
    """Matching key of a label or part name: :func:`clean_label`, then case-folded.

    Two labels name the same motion exactly when their keys are equal.
    """
    return clean_label(text).casefold()


def control_characters(text: str) -> list[str]:
    """``U+XXXX`` names of the characters of ``text`` that are refused (see the module doc),
    in order of first appearance; a tab is allowed (it counts as a space)."""
    out: list[str] = []
    for c in text:
        cat = unicodedata.category(c)
        refused = (cat == "Cc" and c != "\t") or cat in ("Zl", "Zp")
        refused = refused or (cat == "Cf" and c not in _ALLOWED_FORMAT)
        code = f"U+{ord(c):04X}"
        if refused and code not in out:
            out.append(code)
    return out


def _judgement_key(text: str) -> str:
    return normalize_label(text).rstrip(".!").strip()


@dataclass(frozen=True)
class Answer:
    """One parsed answer.

    ``kind``: a command (``yes``, ``no``, ``unimportant``, ``continue``); ``label`` (``label``
    set; ``part`` set when written ``Part: label``); ``part`` (``Part:`` alone: move to
    ``part``); ``empty`` (nothing typed); ``invalid`` (``problem`` says why: ``"help"``,
    ``"no_letter"``, ``"question"``, ``"too_long"``, ``"control"`` with the refused
    characters' names in ``codes``, ``"reserved"``, or ``"bad_part"`` for a part name that
    breaks the label rules).

    ``part`` is the canonical spelling of a part the task has, or the cleaned new name when
    ``new_part`` is true.
    """

    kind: AnswerKind
    label: str | None = None
    part: str | None = None
    new_part: bool = False
    problem: str | None = None
    codes: tuple[str, ...] = ()


def parse_judgement(text: str) -> Literal["yes", "no", "unimportant", "continue"] | None:
    """The command ``text`` is exactly (case and surrounding spaces aside), else ``None``."""
    return COMMANDS.get(normalize_label(text))


def _label_problem(label: str) -> str | None:
    if len(label) > MAX_LABEL_LENGTH:
        return "too_long"
    if not any(c.isalpha() for c in label):
        return "no_letter"
    if "?" in label:
        return "question"
    if _judgement_key(label) in RESERVED_WORDS:
        return "reserved"
    return None


def parse_answer(text: str, parts: Sequence[str]) -> Answer:
    """Read one typed answer; ``parts`` are the task's parts (to tell a new part from a known
    one). Returns an :class:`Answer`; which kinds a question accepts is the dialogue's rule."""
    codes = control_characters(text)
    if codes:
        return Answer("invalid", problem="control", codes=tuple(codes))
    cleaned = clean_label(text)
    if not cleaned:
        return Answer("empty")
    command = parse_judgement(cleaned)
    if command is not None:
        return Answer(command)
    if normalize_label(cleaned) in HELP_WORDS:
        return Answer("invalid", problem="help")
    part: str | None = None
    new_part = False
    if ":" in cleaned:
        head, tail = cleaned.split(":", 1)
        name = clean_label(head)
        if not name or _label_problem(name) is not None:
            return Answer("invalid", part=name, problem="bad_part")
        by_key = {normalize_label(p): p for p in parts}
        part = by_key.get(normalize_label(name), name)
        new_part = normalize_label(name) not in by_key
        cleaned = clean_label(tail)
        if not cleaned:
            return Answer("part", part=part, new_part=new_part)
    problem = _label_problem(cleaned)
    if problem is not None:
        return Answer("invalid", label=cleaned, part=part, new_part=new_part, problem=problem)
    return Answer("label", label=cleaned, part=part, new_part=new_part)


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


__all__ = [
    "COMMANDS",
    "MAX_LABEL_LENGTH",
    "RESERVED_WORDS",
    "UNSURE_WORDS",
    "Answer",
    "AnswerKind",
    "clean_label",
    "combined_label",
    "control_characters",
    "label_components",
    "normalize_label",
    "parse_answer",
    "parse_judgement",
]
