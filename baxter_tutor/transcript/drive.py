"""Driving an open session (expert or novice) as a transcript, start to end.

Why one driver: both kinds say the same things on stderr (warnings, how a run ended, how to
continue it) and close the session however the run ends; only the runner class and the
"continue with" command differ.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterable, Iterator, Sequence
from typing import IO, Any, TextIO, cast

from baxter_tutor.common.errors import CollisionError, ExitCode, SessionError, TranscriptError
from baxter_tutor.common.text import plural, safe_block
from baxter_tutor.transcript.feeder import TranscriptRunner
from baxter_tutor.transcript.reading import TranscriptItem, iter_lines, read_items

__all__ = ["diag_to", "drive_session", "make_voice"]


def _skip_answered(
    items: Iterator[TranscriptItem], session: Any, source: str
) -> Iterator[TranscriptItem]:
    """Skip the inputs the session's journal already holds (the transcript is the whole one
    from the start), checking each skipped answer against the journal."""
    from baxter_tutor.session.journal import Journal

    records = Journal.read(session.folder.journal_path).records
    if any(r["type"] == "undo" for r in records):
        raise SessionError(
            f"session '{session.name}' holds undone answers, so its journal no longer lines up "
            "with a transcript",
            hint="resume without --skip-answered, giving only the remaining answers",
        )
    for rec in records:
        item = next(items, None)
        if item is None:
            return iter(())
        want = "answer" if item.kind == "answer" else "demonstration"
        if rec["type"] != want or (want == "answer" and rec.get("text") != item.text):
            got = rec.get("text") if rec["type"] == "answer" else "a demonstration"
            raise TranscriptError(
                source,
                f"this line does not match input {rec['seq']} of the session's journal ({got!r})",
                line=item.line,
                hint="--skip-answered needs the same transcript the session was run with",
            )
    return items


def diag_to(err: IO[str]) -> Callable[[str], None]:
    """A function writing ``baxter-tutor: TEXT`` lines on ``err`` (flushed)."""

    def diag(text: str) -> None:
        err.write(f"baxter-tutor: {safe_block(text)}\n")
        err.flush()

    return diag


def drive_session(
    session: Any,
    runner_cls: type[TranscriptRunner],
    lines: Iterable[bytes | str] | IO[bytes] | None,
    *,
    again: str,
    done: Sequence[str],
    out: IO[str],
    err: IO[str],
    source: str = "<stdin>",
    items: Callable[[TranscriptRunner], Iterator[TranscriptItem]] | None = None,
    skip_answered: bool = False,
    voice: bool = False,
    **runner_kw: Any,
) -> int:
    """Run an open ``session`` (expert or novice) as a transcript, then close it.

    Shows the session's warnings, makes a ``runner_cls`` (the other options are its), feeds
    it the inputs (``items(runner)`` when given, else ``lines`` parsed, with
    ``skip_answered``), and says on stderr how it ended: a bad line (re-raised after the
    message), input ended first (``again`` is the command that continues) or finished
    (the ``done`` lines). Returns ExitCode.OK or ExitCode.INCOMPLETE.
    """
    diag = diag_to(err)
    for w in session.warnings:
        diag(f"warning: {w}")
    runner = None
    try:
        runner = runner_cls(
            session, out=out, err=err, source=source, voice=make_voice(voice, err), **runner_kw
        )
        if items is not None:
            inputs = items(runner)
        else:
            inputs = read_items(
                iter_lines(lines if lines is not None else sys.stdin.buffer), source
            )
            if skip_answered:
                inputs = _skip_answered(inputs, session, source)
        try:
            code = runner.run(inputs)
        except (TranscriptError, CollisionError) as exc:
            line = getattr(exc, "line", None)
            where = f"line {line}" if line is not None else "the bad input"
            diag(
                f"stopped at {where}; everything before it is saved in session "
                f"'{session.name}' ({plural(session.n_inputs, 'input')}). Fix it and continue with "
                f"`{again}`"
            )
            raise
        if code == ExitCode.INCOMPLETE:
            ask = session.pending
            diag(
                f"input ended before the session finished; session '{session.name}' is saved "
                f"({plural(session.n_inputs, 'input')}). The robot is waiting for: "
                f"{ask.question if ask else '-'}"
            )
            diag(f"continue with `{again}`")
        else:
            for text in done:
                diag(text)
        return code
    finally:
        if runner is not None:
            runner.close()
        session.close()


def make_voice(enabled: bool, err: IO[str] | None = None) -> Any:
    """A :class:`~baxter_tutor.robot.voice.Voice` for ``--voice`` (None when not asked for). When
    espeak-ng is missing the Voice says so once on ``err`` and stays silent."""
    if not enabled:
        return None
    from baxter_tutor.robot.voice import Voice

    return Voice(True, stderr=cast(TextIO | None, err))
