"""The oracle glue: the simulated expert answers a transcript run (``--oracle``).

Front-end glue only: the simulated expert itself lives in :mod:`baxter_tutor.study.oracle`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any

from baxter_tutor.transcript.feeder import TranscriptRunner
from baxter_tutor.transcript.reading import TranscriptItem, read_items

__all__ = ["oracle_items"]


def _oracle_items(
    oracle: Any, session: Any, echo: Callable[[list[str]], None]
) -> Iterator[TranscriptItem]:
    """Inputs answered by the simulated expert, one per pending question."""
    n = 0
    while not session.finished:
        lines = list(oracle.answer_pending(session.dialogue))
        if not lines:  # pragma: no cover - the oracle always answers
            return
        echo(lines)
        yield from read_items(lines, "<oracle>", first_line=n + 1)
        n += len(lines)


def _echo(runner: TranscriptRunner) -> Callable[[list[str]], None]:
    """Print the simulated expert's inputs as ``Expert: ...`` lines (oracle mode only)."""

    def echo(lines: list[str]) -> None:
        if lines and lines[0].strip() == "script":
            body = [ln for ln in lines[1:-1] if ln.strip() and not ln.strip().startswith("#")]
            text = f"(demonstrates with the gamepad: {len(body)} control lines)"
        else:
            text = " / ".join(lines)
        if runner.jsonl:
            runner._json({"kind": "expert", "lines": list(lines)})
        else:
            runner._line(f"Expert: {text}")

    return echo


def _make_oracle(session: Any) -> Any:
    from baxter_tutor.study.oracle import oracle_for_session

    return oracle_for_session(session)


def oracle_items(session: Any) -> Callable[[TranscriptRunner], Iterator[TranscriptItem]]:
    """The ``items`` of :func:`~baxter_tutor.transcript.drive.drive_session` for ``--oracle``:
    the simulated expert answers each pending question of ``session``, echoed as
    ``Expert: ...`` lines."""

    def items(runner: TranscriptRunner) -> Iterator[TranscriptItem]:
        return _oracle_items(_make_oracle(session), session, _echo(runner))

    return items
