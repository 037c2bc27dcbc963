"""What the expert dialogue and the novice tutoring share: one pending question, a stage, and
the check every recording passes before a machine takes it.

Why a module of its own: :class:`~baxter_tutor.tutoring.machine.NoviceTutoring` (a higher
layer) builds on the same question bookkeeping as
:class:`~baxter_tutor.dialogue.machine.ExpertDialogue`, and the session layer checks
recordings the same way before journalling them; neither needs the expert dialogue itself.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import ClassVar

from baxter_tutor.common.errors import SessionError
from baxter_tutor.dialogue.effects import Ask
from baxter_tutor.robot.trajectory import Trajectory


class QuestionMachine:
    """A ``_stage`` (``"new"`` before :meth:`start`, ``"finished"`` at the end) and one
    pending question ``_pending``.

    Subclasses name their error type and the two sentences :meth:`_need_question` raises.
    """

    ERROR: ClassVar[type[SessionError]] = SessionError
    NOT_STARTED: ClassVar[str] = "the conversation has not started"
    FINISHED: ClassVar[str] = "the conversation is finished"
    _stage: str
    _pending: Ask | None

    @property
    def pending(self) -> Ask | None:
        """The question waiting for an answer (``None`` before start and when finished)."""
        return self._pending

    @property
    def awaiting(self) -> str | None:
        """What the pending question waits for (its ``awaiting``), or ``None``."""
        return None if self._pending is None else self._pending.awaiting

    @property
    def finished(self) -> bool:
        return self._stage == "finished"

    @property
    def started(self) -> bool:
        return self._stage != "new"

    def _need_question(self) -> None:
        if self._stage == "new":
            raise self.ERROR(self.NOT_STARTED, hint="call start() first")
        if self._stage == "finished":
            raise self.ERROR(self.FINISHED)


def check_recording(
    traj: Trajectory,
    wanted: Sequence[str],
    *,
    noun: str,
    hint: str,
    error: type[SessionError],
) -> None:
    """Refuse a recording (``noun``: "demonstration", "attempt") that lacks any joint of
    ``wanted`` (``hint`` says how to record it) or has fewer than 2 samples over a positive
    time, raising ``error``: what every machine and session checks before taking one."""
    missing = [n for n in wanted if n not in traj.joint_names]
    if missing:
        raise error(f"the {noun} lacks the joints {missing}", hint=hint)
    if traj.n_steps < 2 or traj.duration <= 0:
        raise error(f"the {noun} needs at least 2 samples over a positive time")


__all__ = ["QuestionMachine", "check_recording"]
