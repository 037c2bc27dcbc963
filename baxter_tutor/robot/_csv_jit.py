"""The compiled row parser behind :mod:`baxter_tutor.robot.sdk_csv` for large files.

numpy's text readers convert each number with a correctly rounded ``strtod``; that, not the
I/O, is what a 10^6-row recording costs. This parser reads the bytes in one pass and builds
each value as an integer mantissa and a power of ten, bit for bit what ``float()`` gives:

* a mantissa up to 2^53 and an exponent within 22: one IEEE multiplication or division of
  two exactly representable numbers is correctly rounded (Clinger's fast path);
* a longer mantissa (up to 18 digits: the 17-digit ``repr`` of a double) divided by a power
  of ten: the quotient is corrected by its exact remainder (the mantissa as two doubles,
  Dekker's exact product), and kept only when the exact value is provably not within
  2^-30 of half a unit in the last place from the rounding boundary;
* anything else (an exponent like ``1e300``, more digits, a case near a boundary) is only
  located here and converted by ``float()`` in Python.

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
#: A mantissa below this can take one more digit and stay below 2^63 (18 digits).
_MANTISSA_ROOM = 10**17
#: Mantissas up to this convert exactly to a double.
_EXACT_MANTISSA = 2**53
_SPLIT = 134217729.0  # 2^27 + 1, Veltkamp's splitter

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


@njit(cache=True, nogil=True, inline="always")
def _product_error(a: float, b: float, p: float) -> float:
    """The rounding error of ``p = fl(a * b)``, exactly (Dekker; no FMA needed)."""
    c = _SPLIT * a
    ah = c - (c - a)
    al = a - ah
    c = _SPLIT * b
    bh = c - (c - b)
    bl = b - bh
    return ((ah * bh - p) + ah * bl + al * bh) + al * bl


@njit(cache=True, nogil=True, inline="always")
def _to_double(mantissa: int, exponent: int) -> tuple[float, bool]:
    """``mantissa * 10**exponent`` correctly rounded, and whether it could be done here."""
    if exponent > 22 or exponent < -22:
        return 0.0, False
    if mantissa <= _EXACT_MANTISSA:
        if exponent >= 0:
            return float(mantissa) * _POW10[exponent], True
        return float(mantissa) / _POW10[-exponent], True
    if exponent == 0:
        return float(mantissa), True  # one correctly rounded conversion
    if exponent > 0:
        return 0.0, False
    p = _POW10[-exponent]
    hi = float(mantissa)
    lo = float(mantissa - int(hi))  # exact: |mantissa - hi| < 2^10
    q = hi / p
    qp = q * p
    remainder = ((hi - qp) - _product_error(q, p, qp)) + lo  # mantissa - q * p
    c = remainder / p
    y = q + c
    t = (q - y) + c  # the exact value is y + t, to about 2^-50 of an ulp
    half = 0.5 * min(np.nextafter(y, np.inf) - y, y - np.nextafter(y, -np.inf))
    if abs(t) < half * (1.0 - 2.0**-30):
        return y, True
    return 0.0, False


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
            value, done = (0.0, False) if hard_cell else _to_double(mantissa, exponent)
            if not done:
                hard[n_hard, 0] = row * n_cols + dest[c]
                hard[n_hard, 1] = cell_start
                hard[n_hard, 2] = cell_end
                n_hard += 1
            out[row, dest[c]] = -value if negative else value
        row += 1
    return pos, row, n_hard, DONE
