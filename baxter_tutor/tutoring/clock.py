"""The tutoring sessions' clock: real UTC time, or a fixed time for simulations and tests.

Why a clock of its own: the retention test must record the *real* gap since day 1 (the paper:
at least two days), but a simulated study cannot wait two days, and a test must be
reproducible. So every time a novice session records (its start, each input, the day-1
performance) comes from :func:`now`, which reads ``$BAXTER_TUTOR_NOW`` when it is set
(**for tests and simulations only**) and the real UTC clock otherwise; code that simulates
time passes its own ``clock`` callable instead.

The times are stored in the session's journal and meta.json as ISO 8601 UTC strings, so a
replayed session sees the same times it saw live.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from datetime import UTC, datetime

from baxter_tutor.common.errors import BaxterTutorError

__all__ = ["NOW_ENV", "Clock", "days_between", "format_time", "now", "parse_time"]

#: Fixed "now" for tests and simulations (ISO 8601; a time without a zone is taken as UTC).
NOW_ENV = "BAXTER_TUTOR_NOW"

Clock = Callable[[], datetime]


def parse_time(text: str, what: str = NOW_ENV) -> datetime:
    """An ISO 8601 time as an aware UTC datetime (``Z`` accepted; naive means UTC)."""
    raw = text.strip()
    if raw.endswith(("Z", "z")):
        raw = raw[:-1] + "+00:00"
    try:
        t = datetime.fromisoformat(raw)
    except ValueError:
        raise BaxterTutorError(
            f"{what} {text!r} is not an ISO 8601 time",
            hint="write it like 2025-03-01T09:30:00Z",
        ) from None
    if t.tzinfo is None:
        t = t.replace(tzinfo=UTC)
    return t.astimezone(UTC)


def now() -> datetime:
    """The current time (aware, UTC): ``$BAXTER_TUTOR_NOW`` if set (tests/simulations only),
    else the real clock."""
    fixed = os.environ.get(NOW_ENV, "").strip()
    if fixed:
        return parse_time(fixed)
    return datetime.now(UTC)


def format_time(t: datetime) -> str:
    """ISO 8601 UTC with microseconds and ``Z``: ``2025-03-01T09:30:00.000000Z``."""
    return t.astimezone(UTC).strftime("%Y-%m-%dT%H:%M:%S.%fZ")


def days_between(earlier: str | datetime, later: str | datetime) -> float:
    """``later - earlier`` in days (fractional), from ISO strings or datetimes."""
    a = parse_time(earlier, "time") if isinstance(earlier, str) else earlier
    b = parse_time(later, "time") if isinstance(later, str) else later
    return (b - a).total_seconds() / 86400.0
