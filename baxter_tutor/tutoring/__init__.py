"""The robot as tutor: teaching novices what an expert session learned (docs/tutoring.md).

- :mod:`~baxter_tutor.tutoring.machine`: the day-1 and retention protocol as a state machine
  emitting the dialogue's effects (no I/O);
- :mod:`~baxter_tutor.tutoring.clock`: the sessions' time source (real UTC, or fixed for
  tests and simulations);
- :mod:`~baxter_tutor.study.report`: ``baxter-tutor report`` over a folder of sessions;
- :mod:`~baxter_tutor.study.teaching`: ``baxter-tutor experiment teaching``.

The persisted session is :class:`baxter_tutor.session.novice.NoviceSession`. Domain core: no
textual, pygame, pybullet or click.
"""

from baxter_tutor.tutoring.machine import (
    CONDITIONS,
    PHASES,
    Attempt,
    NoviceTutoring,
    TeachingSubtask,
    TutoringError,
)

__all__ = ["CONDITIONS", "PHASES", "Attempt", "NoviceTutoring", "TeachingSubtask", "TutoringError"]
