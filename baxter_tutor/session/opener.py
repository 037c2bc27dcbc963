"""The one place that decides which novice session a request means, and opens it.

Why: ``baxter-tutor novice`` (transcript), ``baxter-tutor novice`` in a terminal (the app) and
the app's own "new novice session" dialog all turn the same options (participant, expert
session, condition, retention, a session name) into one session. Written three times, the
three rules drifted (one built ``novice-<id>`` without checking it, one stripped spaces, one
refused ``--from`` with ``--retention``). Here it is decided once, in two steps:

1. :func:`plan_novice` checks the options and says what they mean (a :class:`NovicePlan`:
   resume an existing session, create a day-1 session, or run a retention test) without
   opening anything, so a front end can refuse bad options before it starts (the app opens
   the session later, in a worker thread);
2. :func:`open_novice` carries the plan out and returns the open
   :class:`~baxter_tutor.session.novice.NoviceSession`.

:func:`open_or_create_novice` does both. Participant ids are checked here for everyone:
surrounding spaces are dropped, an empty id or one holding control or invisible formatting
characters is refused, and the default session name ``novice-<id>`` must be a plain name.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from baxter_tutor.common.errors import SessionError
from baxter_tutor.common.text import control_characters
from baxter_tutor.session.folder import SessionFolder
from baxter_tutor.session.names import validate_session_name
from baxter_tutor.tutoring.clock import Clock

__all__ = [
    "MAX_PARTICIPANT_LENGTH",
    "NovicePlan",
    "novice_session_name",
    "open_novice",
    "open_or_create_novice",
    "plan_novice",
    "validate_participant",
]

MAX_PARTICIPANT_LENGTH = 40
_ID_HINT = "use a short id of letters and digits, e.g. P01"

Action = Literal["resume", "create", "retention"]


def validate_participant(participant: str, flag: str = "--participant") -> str:
    """The participant id without surrounding spaces; SessionError (exit 2) if it is empty,
    too long, or holds control or invisible formatting characters (an escape sequence, a
    newline, U+202E), which would reach every table and message the id is shown in."""
    if not isinstance(participant, str):
        raise SessionError(f"{flag}: a participant id is text", hint=_ID_HINT)
    pid = participant.strip()
    if not pid:
        raise SessionError(f"{flag}: the participant id is empty", hint=_ID_HINT)
    bad = control_characters(pid)
    if bad:
        raise SessionError(
            f"{flag}: the participant id holds control characters ({', '.join(bad)})",
            hint=_ID_HINT,
        )
    if len(pid) > MAX_PARTICIPANT_LENGTH:
        raise SessionError(
            f"{flag}: the participant id is {len(pid)} characters long "
            f"(at most {MAX_PARTICIPANT_LENGTH})",
            hint=_ID_HINT,
        )
    return pid


def novice_session_name(participant: str) -> str:
    """``novice-<participant>``, the default name of a participant's day-1 session (the id
    checked by :func:`validate_participant`, the name by
    :func:`~baxter_tutor.session.names.validate_session_name`)."""
    pid = validate_participant(participant)
    try:
        return validate_session_name(f"novice-{pid}")
    except SessionError as err:
        raise SessionError(
            f"the participant id {pid!r} does not make a plain session name: {err.message}",
            hint="use letters, digits, '.', '_' or '-' in the id, or name the session with "
            "--session NAME",
        ) from None


@dataclass(frozen=True)
class NovicePlan:
    """What a novice request means, checked but not yet carried out.

    ``action``: ``resume`` (the session ``name`` exists), ``create`` (a new day-1 session
    ``name`` taught from ``expert``) or ``retention`` (``participant``'s retention test;
    ``name`` is None unless one was given). The other fields are the options as given (the
    participant id cleaned), for :func:`open_novice`.
    """

    action: Action
    name: str | None
    participant: str | None = None
    expert: str | None = None
    condition: str | None = None
    proficiency: int | None = None
    day1: str | None = None
    min_gap: float | None = None
    #: teaching strategies of a new day-1 session (docs/tutoring.md)
    strategies: tuple[str, ...] = ()

    def start(self) -> tuple[str, str]:
        """The app's start request for this plan: ``(action, name or participant)``."""
        if self.action == "retention":
            assert self.participant is not None
            return ("retention", self.participant)
        assert self.name is not None
        return ("resume" if self.action == "resume" else "novice", self.name)


def plan_novice(
    *,
    name: str | None = None,
    expert: str | None = None,
    participant: str | None = None,
    condition: str | None = None,
    proficiency: int | None = None,
    retention: str | None = None,
    day1: str | None = None,
    min_gap: float | None = None,
    strategies: tuple[str, ...] = (),
    root: str | Path | None = None,
) -> NovicePlan:
    """Check a novice request and say what it means (nothing is opened or written).

    ``retention`` (a participant id): that participant's retention test; ``--from``,
    ``--condition``, ``--proficiency`` and ``--participant`` are refused with it (they come
    from day 1). Otherwise ``name`` (default ``novice-<participant>``) is resumed if it
    exists, or a day-1 session is planned, which needs ``expert``, ``participant`` and
    ``condition`` and is refused when the participant has a day-1 session already.
    Raises :class:`SessionError` (exit code 2) saying which option is wrong.
    """
    if name is not None:
        validate_session_name(name)
    if min_gap is not None and not (min_gap >= 0 and min_gap != float("inf")):
        raise SessionError(
            f"--min-gap-days {min_gap!r} is not a number of days", hint="e.g. 2 or 2.5"
        )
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
        rid = validate_participant(retention, "--retention")
        return NovicePlan("retention", name, participant=rid, day1=day1, min_gap=min_gap)
    pid = None if participant is None else validate_participant(participant)
    if name is None:
        if pid is None:
            raise SessionError(
                "a new novice session needs --participant ID (and --from, --condition)",
                hint="or continue one with --session NAME, or --retention ID",
            )
        name = novice_session_name(pid)
    if SessionFolder(root, name).exists():
        return NovicePlan("resume", name, participant=pid, expert=expert, condition=condition)
    missing = [
        flag
        for flag, v in (("--from", expert), ("--participant", pid), ("--condition", condition))
        if v is None
    ]
    if missing:
        raise SessionError(
            f"a new novice session needs {', '.join(missing)}",
            hint="baxter-tutor novice --from EXPERT --participant ID --condition semantic",
        )
    from baxter_tutor.session.novice import _novice_metas

    others = [
        n
        for n, meta in _novice_metas(root)
        if meta.get("phase") == "day1" and meta.get("participant") == pid
    ]
    if others:
        raise SessionError(
            f"participant '{pid}' already has a day-1 session: {', '.join(others)}",
            hint=f"continue it with `baxter-tutor novice --session {others[0]}`, or run the "
            f"retention test with `baxter-tutor novice --retention {pid}`",
        )
    return NovicePlan(
        "create",
        name,
        participant=pid,
        expert=expert,
        condition=condition,
        proficiency=proficiency,
        min_gap=min_gap,
        strategies=tuple(strategies),
    )


def open_novice(
    plan: NovicePlan,
    *,
    root: str | Path | None = None,
    clock: Clock | None = None,
    say: Callable[[str], None] | None = None,
) -> Any:
    """Carry out ``plan`` (from :func:`plan_novice`): the open NoviceSession (its lock held).

    A resumed session must match the participant, condition and expert session given (if
    any): SessionError otherwise, and it is closed again. ``say`` gets one sentence about
    what was opened (the transcript prints it on stderr).
    """
    from baxter_tutor.session.novice import NoviceSession

    def tell(text: str) -> None:
        if say is not None:
            say(text)

    if plan.action == "retention":
        assert plan.participant is not None
        s = NoviceSession.create_retention(
            plan.participant,
            root=root,
            name=plan.name,
            day1=plan.day1,
            clock=clock,
            min_gap=plan.min_gap,
        )
        verb = "resuming" if s.n_inputs else "started"
        tell(
            f"{verb} the retention test of participant '{plan.participant}': session "
            f"'{s.name}' in {s.folder.root} ({s.condition} condition; "
            f"{s.meta.get('gap_days', 0):.2f} days since day 1)"
        )
        return s
    assert plan.name is not None
    if plan.action == "resume":
        s = NoviceSession.open(plan.name, root=root, clock=clock)
        for what, given, have in (
            ("participant", plan.participant, s.participant),
            ("condition", plan.condition, s.condition),
            ("expert session", plan.expert, s.meta.get("expert")),
        ):
            if given is not None and given != have:
                s.close()
                raise SessionError(
                    f"session '{plan.name}' exists with {what} {have!r}, not {given!r}",
                    hint="choose another --session name, or leave the option out to resume it",
                )
        tell(
            f"resuming session '{s.name}' in {s.folder.root} ({s.n_inputs} inputs recorded; "
            f"state {s.state})"
        )
        return s
    assert plan.expert is not None and plan.participant is not None
    assert plan.condition is not None
    s = NoviceSession.create(
        plan.name,
        expert=plan.expert,
        participant=plan.participant,
        condition=plan.condition,
        proficiency=plan.proficiency,
        strategies=plan.strategies,
        root=root,
        clock=clock,
    )
    from baxter_tutor.common.text import plural

    tell(
        f"created novice session '{s.name}' in {s.folder.root} (participant "
        f"{plan.participant}, {plan.condition} condition, teaching what expert session "
        f"'{plan.expert}' learned: {plural(len(s.subtasks), 'subtask')})"
    )
    return s


def open_or_create_novice(
    *,
    root: str | Path | None = None,
    clock: Clock | None = None,
    say: Callable[[str], None] | None = None,
    **options: Any,
) -> Any:
    """:func:`plan_novice` then :func:`open_novice`: the NoviceSession a request means."""
    plan = plan_novice(root=root, **options)
    return open_novice(plan, root=root, clock=clock, say=say)
