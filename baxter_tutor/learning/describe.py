"""Readable words for a segment's class vector: "s1 up, e1 bends".

The words follow the signs measured with the reference's forward kinematics (left arm, from
the zero pose; docs/learning.md has the table):

* s0 + swings the arm outward (toward +y for the left arm): "s0 out"; - is "s0 in";
* s1 + lowers the arm: "s1 down"; - lifts it: "s1 up";
* e1 + bends the elbow: "e1 bends"; - "e1 straightens";
* w1 + pitches the hand down: "w1 pitches down"; - "w1 pitches up";
* e0, w0, w2 roll about the link: "e0 rolls ccw" (+, counter-clockwise about the joint's
  axis, right-hand rule) and "e0 rolls cw" (-).

The right arm mirrors s0, e0, w0 and w2 (right = (-s0, s1, -e0, e1, -w0, w1, -w2) of left),
so for it s0 + is "s0 in". The roll words stay tied to the sign, as the axis is the joint's.
"""

from __future__ import annotations

from collections.abc import Sequence

from baxter_tutor.robot.joints import short_name

#: (word for class 1 = positive velocity, word for class 3 = negative velocity), left arm.
WORDS: dict[str, tuple[str, str]] = {
    "s0": ("out", "in"),
    "s1": ("down", "up"),
    "e0": ("rolls ccw", "rolls cw"),
    "e1": ("bends", "straightens"),
    "w0": ("rolls ccw", "rolls cw"),
    "w1": ("pitches down", "pitches up"),
    "w2": ("rolls ccw", "rolls cw"),
}

#: What a segment with every joint stationary is called.
HOLD = "hold still"


def joint_word(name: str, cls: int) -> str | None:
    """Words for one joint (full or short name) in class ``cls``; ``None`` when stationary."""
    if cls == 2:
        return None
    short = short_name(name)
    pos, neg = WORDS[short]
    if name.startswith("right_") and short == "s0":
        pos, neg = neg, pos
    return f"{short} {pos if cls == 1 else neg}"


def describe(classes: Sequence[int], joint_names: Sequence[str]) -> str:
    """A comma-separated description of a class vector, e.g. ``"s1 up, e1 bends"``."""
    words = [w for n, c in zip(joint_names, classes, strict=True) if (w := joint_word(n, c))]
    return ", ".join(words) if words else HOLD
