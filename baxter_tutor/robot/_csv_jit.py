"""The compiled row parser behind :mod:`baxter_tutor.robot.sdk_csv` for large files.

numpy's text readers convert each number with a correctly rounded ``strtod``; that, not the
I/O, is what a 10^6-row recording costs. This parser reads the bytes in one pass and builds
each value as an integer mantissa and a power of ten. When the mantissa has at most 15
digits and the exponent is within 22, one IEEE multiplication or division of two exactly
representable numbers gives the correctly rounded result (Clinger's fast path), so the value
is bit for bit what ``float()`` gives. Any other number (the 17-digit ``repr`` of a double, an
exponent like ``1e300``) is only located here and converted by ``float()`` in Python.

The grammar is exactly the one the line-by-line reader accepts: optional spaces or tabs, an
optional sign, digits with an optional decimal point (at least one digit), an optional
exponent, optional spaces or tabs, then a comma or the end of the line. A row that does not
fit (a letter, an empty cell, the wrong number of cells, ``nan``) stops the parse at the
start of that row, and the caller reads that one line in Python to say what is wrong.

numba compiles this module on first use and caches the machine code beside it (or in the
user's cache folder), so only the very first run anywhere pays the compilation; loading the
cache still costs a few tenths of a second, which is why small files never come here.
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: Exactly representable powers of ten, 10^0 .. 10^22.
_POW10 = np.array([10.0**k for k in range(23)])
#: A mantissa below this can take one more digit and stay below 2^53.
_MANTISSA_ROOM = (2**53) // 10

#: Return codes of :func:`parse_rows`.
DONE, STOPPED, HARD_FULL = 0, 1, 2


@njit(cache=True, nogil=True, inline="always")
def _digits(
    buf: np.ndarray, pos: int, stop: int, value: int, room: int
) -> tuple[int, int, int, int]:
    """Read the digits at ``pos`` into ``value`` while it stays below ``room`` (later digits
    are only counted). Returns ``(pos after them, value, digits read, digits kept)``."""
    n = 0
    kept = 0
    while pos < stop:
        d = int(buf[pos]) - 48
        if d < 0 or d > 9:
            break
        if value < room:
            value = value * 10 + d
            kept += 1
        n += 1
        pos += 1
    return pos, value, n, kept


@njit(cache=True, nogil=True)
def parse_rows(  # noqa: C901 - one pass, one function, for speed
    buf: np.ndarray,
    pos: int,
    stop: int,
    dest: np.ndarray,
    out: np.ndarray,
    row: int,
    hard: np.ndarray,
) -> tuple[int, int, int, int]:
    """Parse rows of ``n_cols = dest.size`` numbers from ``buf[pos:stop]`` (uint8) into ``out``.

    Cell ``c`` of a row goes to ``out[row, dest[c]]``; ``out`` shape ``(n_rows, n_cols)``
    float64; ``hard`` shape ``(k, 3)`` int64 receives ``(flat index into out, start, end)`` of
    each number left for ``float()``. Returns
    ``(pos, row, n_hard, code)``: ``DONE`` at ``stop``; ``STOPPED`` at the start of a row this
    grammar refuses (or a row beyond ``out``); ``HARD_FULL`` before a row when ``hard`` could
    overflow (convert those, then call again from ``pos``, ``row``).
    """
    n_cols = dest.size
    n_hard = 0
    cap = hard.shape[0]
    n_rows = out.shape[0]
    while pos < stop:
        if row >= n_rows:
            return pos, row, n_hard, STOPPED
        if n_hard + n_cols > cap:
            return pos, row, n_hard, HARD_FULL
        line_start = pos
        for c in range(n_cols):
            while pos < stop and (buf[pos] == 32 or buf[pos] == 9):
                pos += 1
            cell_start = pos
            negative = False
            if pos < stop and (buf[pos] == 45 or buf[pos] == 43):
                negative = buf[pos] == 45
                pos += 1
            pos, mantissa, n_int, kept = _digits(buf, pos, stop, 0, _MANTISSA_ROOM)
            hard_cell = kept < n_int
            exponent = 0
            n_frac = 0
            if pos < stop and buf[pos] == 46:
                pos, mantissa, n_frac, kept = _digits(buf, pos + 1, stop, mantissa, _MANTISSA_ROOM)
                hard_cell = hard_cell or kept < n_frac
                exponent = -kept
            if n_int + n_frac == 0:
                return line_start, row, n_hard, STOPPED
            if pos < stop and (buf[pos] == 101 or buf[pos] == 69):
                pos += 1
                exp_negative = False
                if pos < stop and (buf[pos] == 45 or buf[pos] == 43):
                    exp_negative = buf[pos] == 45
                    pos += 1
                pos, e, n_exp, _ = _digits(buf, pos, stop, 0, 100_000)
                if n_exp == 0:
                    return line_start, row, n_hard, STOPPED
                exponent += -e if exp_negative else e
            cell_end = pos
            while pos < stop and (buf[pos] == 32 or buf[pos] == 9):
                pos += 1
            if c < n_cols - 1:
                if pos >= stop or buf[pos] != 44:
                    return line_start, row, n_hard, STOPPED
                pos += 1
            elif pos < stop:
                if buf[pos] != 10:
                    return line_start, row, n_hard, STOPPED
                pos += 1
            if hard_cell or exponent > 22 or exponent < -22:
                hard[n_hard, 0] = row * n_cols + dest[c]
                hard[n_hard, 1] = cell_start
                hard[n_hard, 2] = cell_end
                n_hard += 1
                value = 0.0
            elif exponent >= 0:
                value = float(mantissa) * _POW10[exponent]
            else:
                value = float(mantissa) / _POW10[-exponent]
            out[row, dest[c]] = -value if negative else value
        row += 1
    return pos, row, n_hard, DONE


@njit(cache=True, nogil=True)
def count_newlines(buf: np.ndarray, start: int, stop: int) -> int:
    """How many ``\\n`` bytes ``buf[start:stop]`` holds (a loop the compiler vectorises)."""
    n = 0
    for i in range(start, stop):
        n += buf[i] == 10
    return n
