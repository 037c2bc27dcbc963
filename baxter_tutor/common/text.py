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

import unicodedata

__all__ = ["control_characters", "json_safe", "safe_block", "safe_line"]

#: Unicode categories a terminal may obey or hide: controls (C0, DEL, C1: ESC, CSI, ...),
#: format characters (bidi embeddings, overrides and isolates, zero-width characters, the
#: soft hyphen, the BOM), lone surrogates (undecodable bytes carried through) and the line
#: and paragraph separators.
_UNSAFE_CATEGORIES = frozenset({"Cc", "Cf", "Cs", "Zl", "Zp"})


def _escape(ch: str) -> str:
    code = ord(ch)
    if code < 0x100:
        return f"\\x{code:02x}"
    return f"\\u{code:04x}" if code < 0x10000 else f"\\U{code:08x}"


def _sanitise(text: str, keep: str) -> str:
    if text.isprintable():  # the usual case: nothing to do
        return text
    return "".join(
        _escape(ch) if ch not in keep and unicodedata.category(ch) in _UNSAFE_CATEGORIES else ch
        for ch in text
    )


def safe_line(text: str) -> str:
    """``text`` with every control, direction or invisible format character escaped
    (newlines too): safe to print as part of one line."""
    return _sanitise(text, "")


def safe_block(text: str) -> str:
    """Like :func:`safe_line`, but newlines and tabs are kept (a message with a hint line)."""
    return _sanitise(text, "\n\t")


def json_safe(text: str) -> str:
    """A JSON document (from ``json.dumps(..., ensure_ascii=False)``) with the characters that
    JSON leaves raw but a terminal obeys written as ``\\uXXXX`` escapes: the same value when
    parsed, harmless when shown."""
    if text.isprintable():
        return text
    out = []
    for ch in text:
        if ch not in "\n\t" and unicodedata.category(ch) in _UNSAFE_CATEGORIES:
            code = ord(ch)
            if code < 0x10000:
                out.append(f"\\u{code:04x}")
            else:  # a surrogate pair, as JSON writes it
                code -= 0x10000
                out.append(f"\\u{0xD800 + (code >> 10):04x}\\u{0xDC00 + (code & 0x3FF):04x}")
        else:
            out.append(ch)
    return "".join(out)


def control_characters(text: str) -> list[str]:
    """The characters of ``text`` that are controls or invisible formatting (Unicode
    categories Cc, Cf, Cs, Zl, Zp), each once, as escapes for a message (``['\\x1b']``)."""
    seen: list[str] = []
    for ch in text:
        if unicodedata.category(ch) in _UNSAFE_CATEGORIES:
            shown = _escape(ch)
            if shown not in seen:
                seen.append(shown)
    return seen


def plural(n: int, noun: str, many: str | None = None) -> str:
    """``"1 replay"``, ``"2 replays"`` (``many`` for irregular plurals): every count the
    program prints goes through here, so no message says "1 inputs"."""
    return f"{n} {noun if n == 1 else (many or noun + 's')}"
