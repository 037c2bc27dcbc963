"""Text that reaches a terminal: control and direction characters made visible.

Why: participant ids, session folder names, labels and file names come from people and from
disk, and a terminal obeys what it is sent. ``ESC [ 2 J`` clears the screen, a newline can
forge a line of output, U+202E (RIGHT-TO-LEFT OVERRIDE) shows the rest of a line
backwards. Everything the program prints that it did not write itself goes through
:func:`safe_line` (one line: every control character escaped) or :func:`safe_block` (several
lines: newlines and tabs kept). The escapes look like Python's (``\\x1b``, ``\\u202e``), so a
person sees exactly which character was there, and the same text always gives the same output.

Input is the other half: ids and labels with such characters are refused where they are
read (:func:`control_characters` says which); this module only makes output safe.
"""

from __future__ import annotations

import re
import unicodedata

__all__ = ["control_characters", "json_safe", "safe_block", "safe_line"]

# C0 and C1 controls, DEL, lone surrogates (undecodable bytes carried through), and the
# format characters that reorder or hide text: bidi embeddings/overrides/isolates, marks,
# zero-width characters, the line and paragraph separators and the BOM.
_BIDI_AND_FORMAT = (
    "\u061c\u200b-\u200f\u2028\u2029\u202a-\u202e\u2060-\u2064\u2066-\u2069\ufeff\ufff9-\ufffb"
)
_UNSAFE_LINE = re.compile(f"[\x00-\x1f\x7f-\x9f\ud800-\udfff{_BIDI_AND_FORMAT}]")
_UNSAFE_BLOCK = re.compile(f"[\x00-\x08\x0b-\x1f\x7f-\x9f\ud800-\udfff{_BIDI_AND_FORMAT}]")
_UNSAFE_JSON = re.compile(f"[\x7f-\x9f\ud800-\udfff{_BIDI_AND_FORMAT}]")


def _escape(m: re.Match[str]) -> str:
    code = ord(m.group(0))
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"


def safe_line(text: str) -> str:
    """``text`` with every control, direction or invisible format character escaped
    (newlines too): safe to print as part of one line."""
    return _UNSAFE_LINE.sub(_escape, text)


def safe_block(text: str) -> str:
    """Like :func:`safe_line`, but newlines and tabs are kept (a message with a hint line)."""
    return _UNSAFE_BLOCK.sub(_escape, text)


def json_safe(text: str) -> str:
    """A JSON document (from ``json.dumps(..., ensure_ascii=False)``) with the characters that
    JSON leaves raw but a terminal obeys written as ``\\uXXXX`` escapes: the same value when
    parsed, harmless when shown."""
    return _UNSAFE_JSON.sub(lambda m: f"\\u{ord(m.group(0)):04x}", text)


def control_characters(text: str) -> list[str]:
    """The characters of ``text`` that are controls or invisible formatting (Unicode
    categories Cc, Cf, Cs, Zl, Zp), each once, as escapes for a message (``['\\x1b']``)."""
    seen: list[str] = []
    for ch in text:
        if unicodedata.category(ch) in ("Cc", "Cf", "Cs", "Zl", "Zp"):
            shown = safe_line(ch) if _UNSAFE_LINE.match(ch) else f"\\u{ord(ch):04x}"
            if shown not in seen:
                seen.append(shown)
    return seen
