"""What a control script is, once parsed: its steps, and where each input lands in time.

Why apart: the parser, the runner, the writer, the simulated experts and novices and the
oracle all share these value types; none of them needs the others to hold a script.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from baxter_tutor.robot.joints import Side

__all__ = [
    "DEFAULT_RATE",
    "DIRECTIVES",
    "MAX_DURATION",
    "MAX_TOTAL_DURATION",
    "ControlInput",
    "ControlScript",
    "InputSpan",
    "Wait",
]

#: Speed (rad/s) of a joint token without a rate, before any ``rate`` line.
DEFAULT_RATE = 0.5
#: Longest duration (s) one line may ask for; longer is almost surely a typo (ms vs s).
MAX_DURATION = 3600.0
#: Longest a whole script may last (s). Running a script holds every 10 ms sample in memory
#: (and, inline in a transcript, the session's lock while it runs): an hour is far beyond
#: any demonstration and matches the longest recording a session takes.
MAX_TOTAL_DURATION = 3600.0
DIRECTIVES: tuple[str, ...] = ("arm", "start", "rate", "part", "wait")


@dataclass(frozen=True)
class ControlInput:
    """One line that moves joints: ``rates`` maps short joint names to signed rad/s."""

    line: int = field(compare=False)
    rates: dict[str, float]
    duration: float
    label: str | None
    part: str | None


@dataclass(frozen=True)
class Wait:
    """Nothing pressed for ``duration`` s."""

    line: int = field(compare=False)
    duration: float


@dataclass(frozen=True, eq=False)
class ControlScript:
    """A parsed script. ``start`` shape ``(7,)`` (rad, s0..w2) is read-only.

    Equality compares the content (arm, start, steps, parts), not where it came from
    (``path`` and line numbers), so ``parse(format(s)) == s``.
    """

    arm: Side
    start: np.ndarray
    steps: tuple[ControlInput | Wait, ...]
    parts: tuple[str, ...]
    path: str | None = None

    def __post_init__(self) -> None:
        start = np.array(self.start, dtype=float, copy=True).reshape(-1)
        if start.shape != (7,):
            raise ValueError(f"start must have 7 angles, got shape {start.shape}")
        start.setflags(write=False)
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "steps", tuple(self.steps))
        object.__setattr__(self, "parts", tuple(self.parts))

    @property
    def inputs(self) -> tuple[ControlInput, ...]:
        """The control inputs alone, in order (waits left out)."""
        return tuple(s for s in self.steps if isinstance(s, ControlInput))

    @property
    def duration(self) -> float:
        """Total scripted time (s), before rounding to control periods."""
        return float(sum(s.duration for s in self.steps))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, ControlScript):
            return NotImplemented
        return (
            self.arm == other.arm
            and np.array_equal(self.start, other.start)
            and self.steps == other.steps
            and self.parts == other.parts
        )

    __hash__ = None  # type: ignore[assignment]


@dataclass(frozen=True)
class InputSpan:
    """Where one control input sits in the produced trajectory (times in s)."""

    index: int
    label: str | None
    part: str | None
    joints: tuple[str, ...]
    start: float
    end: float
