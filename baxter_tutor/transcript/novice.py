"""The plain transcript front end for novice sessions (``baxter-tutor novice``).

The same conventions as the expert transcripts (:mod:`baxter_tutor.transcript.runner`,
docs/transcripts.md): one input per line (a command, the proficiency, ``demo PATH.csv`` or an
inline ``script`` ... ``end`` block for an attempt; blank lines and ``#`` comments skipped);
stdout carries only the robot's side (``Baxter: ...`` lines, ``Baxter (...)`` for what it
does), or one JSON object per effect with ``--jsonl``; everything else is on stderr. A bad
line stops the run with exit code 2 naming its line (everything before it is saved); the end
of input before the session finishes is exit code 3 and the session is saved;
``baxter-tutor novice --session NAME`` (or ``--retention ID``) continues it.
docs/tutoring.md documents the protocol.

Front end: may import pybullet (lazily, only when the simulator is on).
"""

from __future__ import annotations

import sys
from collections.abc import Iterable
from pathlib import Path
from typing import IO, Any

from baxter_tutor.dialogue.effects import Effect, Play, RequestDemonstration
from baxter_tutor.session.opener import novice_session_name, open_or_create_novice
from baxter_tutor.transcript.runner import (
    DEFAULT_SPEED,
    TranscriptItem,
    TranscriptRunner,
    diag_to,
    drive_session,
)
from baxter_tutor.tutoring.clock import Clock
from baxter_tutor.tutoring.machine import TutoringError

__all__ = ["NoviceTranscriptRunner", "default_novice_name", "open_or_create", "run_novice"]


def default_novice_name(participant: str) -> str:
    """``novice-<participant>``: :func:`baxter_tutor.session.opener.novice_session_name`."""
    return novice_session_name(participant)


class NoviceTranscriptRunner(TranscriptRunner):
    """:class:`TranscriptRunner` with the novice session's wording for plays and attempts."""

    DEMO_GIVEN = "an attempt"
    DEMO_NOUN = "attempt"
    DEMO_HINT = (
        "give 'demo FILE.csv' or a script ... end block after 'practice' or "
        "'perform', when the robot is ready to record"
    )

    def _text(self, e: Effect) -> str | None:
        if isinstance(e, Play):
            if e.segment_index is None:  # the control condition: the whole motion, unlabelled
                return f"Baxter (plays the whole task, {e.trajectory.duration:.2f} s)"
            n = e.segment_index + 1
            return f"Baxter (plays subtask {n}, {e.trajectory.duration:.2f} s)"
        if isinstance(e, RequestDemonstration):
            return "Baxter (ready to record your attempt, from the start pose)"
        return super()._text(e)

    def speech(self, e: Effect) -> str | None:
        # The caption was just said (a Say before the Play): do not say the label twice.
        if isinstance(e, Play):
            return None
        return super().speech(e)

    def feed(self, item: TranscriptItem) -> list[Effect]:
        try:
            return super().feed(item)
        except TutoringError as exc:
            raise self._bad(item, f"the attempt was refused: {exc.message}", exc.hint) from None


def open_or_create(
    *,
    root: str | Path | None = None,
    clock: Clock | None = None,
    diag: Any = None,
    **options: Any,
) -> Any:
    """The :class:`NoviceSession` a ``novice`` command means (the one rule for every front
    end: :func:`baxter_tutor.session.opener.open_or_create_novice`)."""
    return open_or_create_novice(root=root, clock=clock, say=diag, **options)


def run_novice(
    lines: Iterable[bytes | str] | IO[bytes] | None = None,
    *,
    name: str | None = None,
    expert: str | None = None,
    participant: str | None = None,
    condition: str | None = None,
    proficiency: int | None = None,
    retention: str | None = None,
    day1: str | None = None,
    root: str | Path | None = None,
    source: str = "<stdin>",
    base_dir: str | Path | None = None,
    out: IO[str] | None = None,
    err: IO[str] | None = None,
    jsonl: bool = False,
    sim: bool = True,
    speed: float = DEFAULT_SPEED,
    voice: bool = False,
    verbose: bool = False,
    skip_answered: bool = False,
    clock: Clock | None = None,
    min_gap: float | None = None,
    strict_collisions: bool = False,
    strategies: tuple[str, ...] = (),
) -> int:
    """Run a novice session (day 1 or retention) from transcript ``lines``.

    Returns 0 (finished) or 3 (input ended first; saved). Raises BaxterTutorError
    subclasses for everything else (TranscriptError naming the line for a bad one), after
    saving what was given. ``strict_collisions``: an inline-script attempt that would
    collide stops the run (exit 5) instead of being kept up to its last safe pose.
    """
    out = sys.stdout if out is None else out
    err = sys.stderr if err is None else err
    diag = diag_to(err)
    session = open_or_create(
        name=name,
        expert=expert,
        participant=participant,
        condition=condition,
        proficiency=proficiency,
        retention=retention,
        day1=day1,
        root=root,
        clock=clock,
        min_gap=min_gap,
        strategies=strategies,
        diag=diag,
    )
    again = (
        f"baxter-tutor novice --retention {session.participant}"
        if session.phase == "retention"
        else f"baxter-tutor novice --session {session.name}"
    )
    done = [
        f"session '{session.name}' finished: scores are in {session.folder.path / 'scores.json'}"
    ]
    if session.phase == "day1":
        done.append(
            "the retention test (at least two days later): "
            f"`baxter-tutor novice --retention {session.participant}`"
        )
    return drive_session(
        session,
        NoviceTranscriptRunner,
        lines,
        again=again,
        done=done,
        out=out,
        err=err,
        source=source,
        skip_answered=skip_answered,
        voice=voice,
        jsonl=jsonl,
        sim=sim,
        speed=speed,
        base_dir=base_dir,
        verbose=verbose,
        strict_collisions=strict_collisions,
    )
