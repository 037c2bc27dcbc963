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

from baxter_tutor.common.errors import SessionError
from baxter_tutor.dialogue.effects import Effect, Play, RequestDemonstration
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
    """``novice-<participant>`` (the participant id must make a plain session name)."""
    from baxter_tutor.session.names import validate_session_name

    return validate_session_name(f"novice-{participant}")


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
    name: str | None = None,
    expert: str | None = None,
    participant: str | None = None,
    condition: str | None = None,
    proficiency: int | None = None,
    retention: str | None = None,
    day1: str | None = None,
    root: str | Path | None = None,
    clock: Clock | None = None,
    min_gap: float | None = None,
    diag: Any = None,
    strategies: tuple[str, ...] = (),
) -> Any:
    """The :class:`NoviceSession` a ``novice`` command means: the retention test of
    ``retention`` (a participant id), an existing session ``name`` (resumed), or a new day-1
    session (``expert``, ``participant`` and ``condition`` needed)."""
    from baxter_tutor.session.folder import SessionFolder
    from baxter_tutor.session.novice import NoviceSession, _novice_metas

    def say(text: str) -> None:
        if diag is not None:
            diag(text)

    if retention is not None:
        for flag, value in (
            ("--from", expert),
            ("--condition", condition),
            ("--proficiency", proficiency),
            ("--participant", participant),
        ):
            if value is not None:
                raise SessionError(
                    f"{flag} cannot be given with --retention: it comes from day 1",
                    hint=f"baxter-tutor novice --retention {retention}",
                )
        s = NoviceSession.create_retention(
            retention, root=root, name=name, day1=day1, clock=clock, min_gap=min_gap
        )
        verb = "resuming" if s.n_inputs else "started"
        say(
            f"{verb} the retention test of participant '{retention}': session '{s.name}' in "
            f"{s.folder.root} ({s.condition} condition; {s.meta.get('gap_days', 0):.2f} days "
            "since day 1)"
        )
        return s
    if name is None:
        if participant is None:
            raise SessionError(
                "a new novice session needs --participant ID (and --from, --condition)",
                hint="or continue one with --session NAME, or --retention ID",
            )
        name = default_novice_name(participant)
    if SessionFolder(root, name).exists():
        s = NoviceSession.open(name, root=root, clock=clock)
        for what, given, have in (
            ("participant", participant, s.participant),
            ("condition", condition, s.condition),
            ("expert session", expert, s.meta.get("expert")),
        ):
            if given is not None and given != have:
                s.close()
                raise SessionError(
                    f"session '{name}' exists with {what} {have!r}, not {given!r}",
                    hint="choose another --session name, or leave the option out to resume it",
                )
        say(
            f"resuming session '{s.name}' in {s.folder.root} ({s.n_inputs} inputs recorded; "
            f"state {s.state})"
        )
        return s
    missing = [
        flag
        for flag, v in (
            ("--from", expert),
            ("--participant", participant),
            ("--condition", condition),
        )
        if v is None
    ]
    if missing:
        raise SessionError(
            f"a new novice session needs {', '.join(missing)}",
            hint="baxter-tutor novice --from EXPERT --participant ID --condition semantic",
        )
    assert participant is not None and expert is not None and condition is not None
    others = [
        n
        for n, meta in _novice_metas(root)
        if meta.get("phase") == "day1" and meta.get("participant") == participant
    ]
    if others:
        raise SessionError(
            f"participant '{participant}' already has a day-1 session: {', '.join(others)}",
            hint=f"continue it with --session {others[0]}, or run the retention test with "
            f"--retention {participant}",
        )
    s = NoviceSession.create(
        name,
        expert=expert,
        participant=participant,
        condition=condition,
        proficiency=proficiency,
        root=root,
        clock=clock,
        strategies=strategies,
    )
    from baxter_tutor.tutoring.phrases import plural

    say(
        f"created novice session '{s.name}' in {s.folder.root} (participant {participant}, "
        f"{condition} condition, teaching what expert session '{expert}' learned: "
        f"{plural(len(s.subtasks), 'subtask')})"
    )
    return s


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
        diag=diag,
        strategies=strategies,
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
