"""Reading a transcript: bytes in, :class:`TranscriptItem` inputs out.

Why a module of its own: the expert runner, the novice runner, the kill tests and the fuzz
tests all read transcripts the same way, and none of them needs the session or the simulator
to do it. The rules (docs/transcripts.md): one input per line; blank lines and ``#`` comments
skipped; ``demo PATH`` and ``script`` ... ``end`` blocks; a line that is not UTF-8, too long
or holds NUL stops the run naming its line.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Literal

from baxter_tutor.common.errors import TranscriptError, open_user_file

__all__ = [
    "MAX_LINE_CHARS",
    "TranscriptItem",
    "iter_lines",
    "read_items",
    "read_transcript_file",
]

#: Longest transcript line accepted (characters). A longer line is almost surely not an
#: answer (a binary file or a runaway generator) and stops the run with its line number.
MAX_LINE_CHARS = 10_000
_MAX_LINE_BYTES = 4 * MAX_LINE_CHARS + 2
_LINE_END = re.compile(r"\r\n|\r|\n")
_LINE_END_B = re.compile(rb"\r\n|\r|\n")
_DEMO_RE = re.compile(r"demo(?:\s+(?P<path>.*))?\s*$", re.DOTALL)

ItemKind = Literal["answer", "demo", "script"]


@dataclass(frozen=True)
class TranscriptItem:
    """One input read from a transcript.

    ``kind``: ``answer`` (``text`` is the answer), ``demo`` (``text`` is the CSV path as
    written) or ``script`` (``body`` the lines between ``script`` and ``end``). ``line`` is the
    1-based line it starts on, ``end_line`` the last line it used.
    """

    kind: ItemKind
    line: int
    text: str = ""
    body: tuple[str, ...] = ()
    end_line: int = 0


def _split_item(item: bytes | str) -> Iterator[bytes | str]:
    """One item of an iterable of lines, split at lone CRs (old Mac line ends)."""
    if isinstance(item, bytes):
        if b"\r" not in item.rstrip(b"\r\n"):
            yield item
            return
        pieces_b = _LINE_END_B.split(item.removesuffix(b"\n").removesuffix(b"\r"))
        yield from (p + b"\n" for p in pieces_b)
        return
    if "\r" not in item.rstrip("\r\n"):
        yield item
        return
    yield from (p + "\n" for p in _LINE_END.split(item.removesuffix("\n").removesuffix("\r")))


def iter_lines(stream: IO[bytes] | Iterable[bytes | str]) -> Iterator[bytes | str]:
    """Lines of a binary stream read lazily (one ``readline`` at a time, each capped so a
    huge line is never held whole), or the items of an iterable of lines.

    A line ends at LF, CR LF or a lone CR (a file saved with old Mac line ends is read line by
    line, not as one line holding every answer); each line is yielded ending in ``\n`` (the
    last one as it is). A piece longer than the cap without a line end is yielded once and
    reading stops: the reader refuses it as too long.
    """
    readline = getattr(stream, "readline", None)
    if readline is None:
        for item in stream:
            yield from _split_item(item)
        return
    carry = b""
    while True:
        raw = readline(_MAX_LINE_BYTES)
        if not raw:
            if carry:
                yield carry
            return
        buf, carry = carry + raw, b""
        start = 0
        for m in _LINE_END_B.finditer(buf):
            if m.group() == b"\r" and m.end() == len(buf):
                break  # perhaps the first half of CR LF: decided by the next read
            yield buf[start : m.start()] + b"\n"
            start = m.end()
        rest = buf[start:]
        if len(rest) >= _MAX_LINE_BYTES:
            # Too long: hand the runner this piece (it stops there) and stop reading.
            yield rest
            return
        carry = rest


def _decode(raw: bytes | str, source: str, number: int) -> str:
    if isinstance(raw, bytes):
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise TranscriptError(
                source,
                f"is not UTF-8 text (byte 0x{raw[exc.start]:02x} at column {exc.start + 1})",
                line=number,
                hint="save the transcript as UTF-8 plain text",
            ) from None
    else:
        text = raw
    if text.endswith("\n"):
        text = text[:-1]
    if text.endswith("\r"):
        text = text[:-1]
    if len(text) > MAX_LINE_CHARS or (isinstance(raw, bytes) and len(raw) >= _MAX_LINE_BYTES):
        raise TranscriptError(
            source,
            f"the line is longer than {MAX_LINE_CHARS} characters",
            line=number,
            hint="one answer per line; is this a binary file?",
        )
    if "\x00" in text:
        raise TranscriptError(
            source,
            "the line holds a NUL character (is this a binary file?)",
            line=number,
            hint="a transcript is plain text, one answer per line",
        )
    if number == 1 and text.startswith("\ufeff"):
        text = text[1:]
    return text


def read_items(
    lines: Iterable[bytes | str], source: str = "<stdin>", *, first_line: int = 1
) -> Iterator[TranscriptItem]:
    """Parse transcript lines into inputs, lazily (an item is yielded as soon as its last line
    is read, so a program can answer questions one at a time through a pipe).

    Raises :class:`TranscriptError` (naming ``source`` and the line) for a line that is not
    UTF-8, too long or holds NUL, ``demo`` without a path, and a ``script`` block without its
    ``end``.
    """
    number = first_line - 1
    it = iter(lines)
    for raw in it:
        number += 1
        text = _decode(raw, source, number)
        stripped = text.strip()
        if not stripped or stripped.startswith("#"):
            continue
        if stripped == "script":
            start = number
            body: list[str] = []
            for raw2 in it:
                number += 1
                inner = _decode(raw2, source, number)
                if inner.strip() == "end":
                    break
                body.append(inner)
            else:
                raise TranscriptError(
                    source,
                    "the inline control script is not closed: no line 'end' after 'script'",
                    line=start,
                    hint="end the demonstration with a line holding only 'end'",
                )
            yield TranscriptItem("script", start, body=tuple(body), end_line=number)
            continue
        m = _DEMO_RE.fullmatch(stripped)
        if m is not None and (stripped == "demo" or stripped[4:5].isspace()):
            path = (m.group("path") or "").strip()
            if not path:
                raise TranscriptError(
                    source,
                    "'demo' needs the path of a Baxter SDK CSV recording",
                    line=number,
                    hint="write e.g. 'demo recordings/wave.csv'",
                )
            yield TranscriptItem("demo", number, text=path, end_line=number)
            continue
        yield TranscriptItem("answer", number, text=stripped, end_line=number)


def read_transcript_file(path: str | Path) -> IO[bytes]:
    """Open a transcript file for :func:`run` (TranscriptError if it cannot be read)."""
    return open_user_file(
        path, TranscriptError, what="a transcript", missing_hint="check the path of the transcript"
    )
