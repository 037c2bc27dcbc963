"""Compiled inner loops of DBA (:mod:`baxter_tutor.learning.dba`): banded DTW with its path,
reading a series along a warp, and the per-sample sums of one alignment.

Why compiled: one DBA fit makes some fifty alignments of a few hundred to a few thousand
rows each, and before this module each went through dtaidistance's C (whose path comes back
as a Python list of tuples) and half a dozen numpy calls around it; the Python overhead
between the calls cost more than the DTW cells themselves.

The DTW here is the same computation as dtaidistance's ``warping_path_ndim`` (cell cost the
squared Euclidean distance summed over the dimensions in order, each cumulative cost that
cost plus the least of its three predecessors; the path traced back from the last cell,
preferring the diagonal, then the horizontal step, then the vertical one on exact ties), so
the paths are the same, tie for tie (``tests/test_dtw.py`` checks it against dtaidistance).
The band is given by its first and last diagonal, so the exact Sakoe-Chiba band and the
narrow band around a previous warp are one kernel. The other kernels reproduce numpy's
operations one for one (``interp``, ``bincount``'s sums in order), so a DBA fit gives the
same bits as the numpy code it replaces.

numba compiles this module on first use and caches the machine code beside it
(``cache=True``), so only the very first run on a machine pays the compilation.
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: From this band width on, the distances of a row are summed dimension by dimension over
#: the row (a loop the compiler vectorises); below it, cell by cell. Both sum the
#: dimensions in the same order, so the rounding is the same.
_WIDE = 32


@njit(cache=True, nogil=True)
def _row_distances(
    a: np.ndarray, bt: np.ndarray, i: int, first: int, w: int, out: np.ndarray
) -> None:
    """``out[jj]`` = the squared distance of row ``i`` of ``a`` (n, d) and column
    ``first + jj`` of ``bt`` (d, m), ``jj < w``, summed over the dimensions in order (as a
    cell-by-cell loop would); four dimensions per pass over ``out``, each pass a loop the
    compiler vectorises (contiguous slices: a strided view would not be)."""
    d = a.shape[1]
    row = out[:w]
    row[:] = 0.0
    k = 0
    while k + 4 <= d:
        a0, a1, a2, a3 = a[i, k], a[i, k + 1], a[i, k + 2], a[i, k + 3]
        b0, b1 = bt[k, first : first + w], bt[k + 1, first : first + w]
        b2, b3 = bt[k + 2, first : first + w], bt[k + 3, first : first + w]
        for jj in range(w):
            u0 = a0 - b0[jj]
            u1 = a1 - b1[jj]
            u2 = a2 - b2[jj]
            u3 = a3 - b3[jj]
            t = row[jj] + u0 * u0
            t += u1 * u1
            t += u2 * u2
            t += u3 * u3
            row[jj] = t
        k += 4
    while k < d:
        ak = a[i, k]
        bk = bt[k, first : first + w]
        for jj in range(w):
            u = ak - bk[jj]
            row[jj] += u * u
        k += 1


@njit(cache=True, nogil=True)
def band_path(
    a: np.ndarray, b: np.ndarray, omin: int, omax: int
) -> tuple[np.ndarray, np.ndarray, float]:
    """Optimal warping path of ``a`` (n, d) and ``b`` (m, d) through the cells ``(i, j)``
    with ``omin <= j - i <= omax`` (``omin <= min(0, m - n)``, ``omax >= max(0, m - n)``).

    Returns ``(rows, cols, cost)``: the path's indices, each shape ``(k,)``, from ``(0, 0)``
    to ``(n - 1, m - 1)``, and the sum of squared distances along it.

    Only two rows of cumulative costs are kept, and for the path the step each cell came
    from (one byte a cell): a band of 300 cells by 6000 rows takes 1.8 MB instead of 14 MB,
    which keeps the work in the processor's caches.
    """
    n, d = a.shape
    m = b.shape[0]
    omin = max(omin, -(n - 1))
    omax = min(omax, m - 1)
    width = omax - omin + 1
    inf = np.inf
    wide = width >= _WIDE
    bt = np.ascontiguousarray(b.T)  # (d, m)
    dist = np.empty(width)
    step = np.empty((n, width), dtype=np.int8)
    # prev[j - plo + 1]: the cumulative cost of cell (i - 1, j); infinity on both sides of
    # the cells written, so the predecessors are read without a test; before row 0, the
    # origin (0) at column -1
    prev = np.full(width + 2, inf)
    prev[0] = 0.0
    cur = np.full(width + 2, inf)
    plo = 0
    for i in range(n):
        first = max(0, i + omin)
        w = min(m - 1, i + omax) - first + 1
        if wide:
            _row_distances(a, bt, i, first, w, dist)
        else:  # four cells at a time (four independent sums), each in dimension order
            jj = 0
            while jj + 4 <= w:
                t0 = t1 = t2 = t3 = 0.0
                j0 = first + jj
                for k in range(d):
                    ak = a[i, k]
                    u0 = ak - bt[k, j0]
                    u1 = ak - bt[k, j0 + 1]
                    u2 = ak - bt[k, j0 + 2]
                    u3 = ak - bt[k, j0 + 3]
                    t0 += u0 * u0
                    t1 += u1 * u1
                    t2 += u2 * u2
                    t3 += u3 * u3
                dist[jj] = t0
                dist[jj + 1] = t1
                dist[jj + 2] = t2
                dist[jj + 3] = t3
                jj += 4
            while jj < w:
                t = 0.0
                for k in range(d):
                    u = a[i, k] - bt[k, first + jj]
                    t += u * u
                dist[jj] = t
                jj += 1
        off = first - plo  # 0 or 1: cell (i - 1, j) is prev[jj + off + 1]
        srow = step[i]
        left = inf
        for jj in range(w):
            diag = prev[jj + off]
            up = prev[jj + off + 1]
            # dtaidistance's order on ties: diagonal, then horizontal, then vertical
            side = left if left <= up else up
            took = 1 if left <= up else 2
            srow[jj] = 0 if diag <= side else took
            left = dist[jj] + (diag if diag <= side else side)
            cur[jj + 1] = left
        cur[0] = inf  # (the origin, in the buffer row 0 read)
        cur[w + 1] = inf  # the row before may have been wider
        prev, cur = cur, prev
        plo = first
    rows = np.empty(n + m, dtype=np.int64)
    cols = np.empty(n + m, dtype=np.int64)
    i, j, k = n - 1, m - 1, 0
    while True:
        rows[k] = i
        cols[k] = j
        k += 1
        if i == 0 and j == 0:
            break
        s = step[i, j - max(0, i + omin)]
        if s == 0:
            i -= 1
            j -= 1
        elif s == 1:
            j -= 1
        else:
            i -= 1
    return _finish(a, b, rows, cols, k)


@njit(cache=True, nogil=True)
def _finish(
    a: np.ndarray, b: np.ndarray, rows: np.ndarray, cols: np.ndarray, k: int
) -> tuple[np.ndarray, np.ndarray, float]:
    """The ``k`` path cells traced back from the end, in order, and the cost along them."""
    rows = rows[:k][::-1].copy()
    cols = cols[:k][::-1].copy()
    cost = 0.0
    for p in range(k):
        for c in range(a.shape[1]):
            t = a[rows[p], c] - b[cols[p], c]
            cost += t * t
    return rows, cols, cost


@njit(cache=True, nogil=True)
def integral(x: np.ndarray) -> np.ndarray:
    """The integral of the linear interpolant of ``x`` (m, d) from row 0 to each row, shape
    ``(m, d)``: numpy's ``cumsum`` of the trapezoids, in the same order."""
    m, d = x.shape
    area = np.zeros((m, d))
    for r in range(1, m):
        for c in range(d):
            area[r, c] = area[r - 1, c] + 0.5 * (x[r, c] + x[r - 1, c])
    return area


@njit(cache=True, nogil=True)
def read_along(x: np.ndarray, pos: np.ndarray, area: np.ndarray) -> np.ndarray:
    """``x`` (m, d) read along the non-decreasing positions ``pos`` (k,): the mean of its
    linear interpolant over the stretch a position stands for where that spans more than
    one sample, else the value at the position (``dba._read_along`` says why). ``area``:
    :func:`integral` of ``x``, or an empty array to compute it here if needed."""
    m, d = x.shape
    k = pos.size
    out = np.empty((k, d))
    for p in range(k):
        e0 = 0.0 if p == 0 else 0.5 * (pos[p] + pos[p - 1])
        e1 = m - 1.0 if p == k - 1 else 0.5 * (pos[p + 1] + pos[p])
        if e1 - e0 > 1.0 + 1e-9:
            if area.shape[0] != m:
                area = integral(x)
            j0 = min(int(e0), m - 2)
            j1 = min(int(e1), m - 2)
            f0 = e0 - j0
            f1 = e1 - j1
            width = e1 - e0
            for c in range(d):
                u0 = area[j0, c] + f0 * x[j0, c] + 0.5 * f0 * f0 * (x[j0 + 1, c] - x[j0, c])
                u1 = area[j1, c] + f1 * x[j1, c] + 0.5 * f1 * f1 * (x[j1 + 1, c] - x[j1, c])
                out[p, c] = (u1 - u0) / width
        else:
            j = min(int(pos[p]), m - 2)
            f = pos[p] - j
            for c in range(d):
                lo_v = x[j, c]
                out[p, c] = (x[j + 1, c] - lo_v) * f + lo_v
    return out


@njit(cache=True, nogil=True)
def accumulate(
    rows: np.ndarray,
    cols: np.ndarray,
    src: np.ndarray,
    sums: np.ndarray,
    sumsq: np.ndarray,
    counts: np.ndarray,
    per_series: bool,
) -> None:
    """Add the rows ``src[cols]`` (src (m, d)), matched to the barycenter rows ``rows`` (k,,
    non-decreasing, as along a warping path), to ``sums``, ``sumsq`` (n, d) and ``counts``
    (n,), in place; ``per_series``: the mean per barycenter row, counted once
    (``dba._accumulate``). Each sum runs in path order from 0, as numpy's ``bincount``."""
    k = rows.size
    d = src.shape[1]
    s1 = np.zeros(d)
    s2 = np.zeros(d)
    start = 0
    while start < k:
        r = rows[start]
        stop = start
        s1[:] = 0.0
        s2[:] = 0.0
        while stop < k and rows[stop] == r:
            j = cols[stop]
            for c in range(d):
                v = src[j, c]
                s1[c] += v
                s2[c] += v * v
            stop += 1
        cnt = float(stop - start)
        if per_series:
            for c in range(d):
                sums[r, c] += s1[c] / cnt
                sumsq[r, c] += s2[c] / cnt
            counts[r] += 1.0
        else:
            for c in range(d):
                sums[r, c] += s1[c]
                sumsq[r, c] += s2[c]
            counts[r] += cnt
        start = stop


@njit(cache=True, nogil=True)
def _interp_sorted(xs: np.ndarray, xp: np.ndarray, fp: np.ndarray, out: np.ndarray) -> None:
    """numpy's ``interp(xs, xp, fp)`` into ``out`` for increasing ``xs``, operation for
    operation (the same bits): the value at the last ``xp[j] <= x``, or on the line from it
    to the next knot; the knot found by walking along ``xp`` with ``xs``."""
    last = xp.size - 1
    j = 0
    for k in range(xs.size):
        x = xs[k]
        if x >= xp[last]:
            out[k] = fp[last]
            continue
        if x < xp[0]:
            out[k] = fp[0]
            continue
        while xp[j + 1] <= x:
            j += 1
        if xp[j] == x:
            out[k] = fp[j]
        else:
            slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j])
            out[k] = slope * (x - xp[j]) + fp[j]


@njit(cache=True, nogil=True)
def resample(x: np.ndarray, src_hz: float, dst_hz: float, n_out: int) -> np.ndarray:
    """``x`` (n, d) sampled at ``src_hz`` from t = 0, linearly interpolated at ``n_out``
    times ``k / dst_hz``, shape ``(n_out, d)``: numpy's ``interp`` of each column at once."""
    n, d = x.shape
    t_src = np.arange(n) / src_hz
    t_dst = np.arange(n_out) / dst_hz
    out = np.empty((n_out, d))
    col = np.empty(n)
    res = np.empty(n_out)
    for c in range(d):
        col[:] = x[:, c]
        _interp_sorted(t_dst, t_src, col, res)
        out[:, c] = res
    return out


@njit(cache=True, nogil=True)
def follow(rows: np.ndarray, pos: np.ndarray, scale: float, n: int, m: int) -> np.ndarray:
    """``dba._follow`` (which says what it is) on an alignment's ``rows`` and ``pos``."""
    n_g = rows[-1] + 1
    hits = np.zeros(n_g)
    total = np.zeros(n_g)
    for p in range(rows.size):
        hits[rows[p]] += 1.0
        total[rows[p]] += pos[p]
    extra = 1 if (n_g - 1) * scale < n - 1 else 0
    xp = np.empty(n_g + extra)
    fp = np.empty(n_g + extra)
    for r in range(n_g):
        xp[r] = r * scale
        fp[r] = total[r] / hits[r] * scale
    fp[0] = 0.0
    if extra:
        xp[n_g] = n - 1.0
    fp[n_g + extra - 1] = m - 1.0
    out = np.empty(n)
    _interp_sorted(np.arange(n, dtype=np.float64), xp, fp, out)
    for i in range(n):
        out[i] = min(max(out[i], 0.0), m - 1.0)
    return out


@njit(cache=True, nogil=True)
def in_samples(
    rows: np.ndarray, cols: np.ndarray, along: np.ndarray, warped: np.ndarray, x: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``dba._in_samples`` (which says what it is): the barycenter rows (k',) and the values
    (k', d) of the alignment ``rows, cols`` of ``warped`` (``x`` (m, d) read along ``along``)
    with every wide stretch replaced by the samples of ``x`` it holds."""
    m, d = x.shape
    n = along.size
    first = np.empty(n, dtype=np.int64)
    size = np.ones(n, dtype=np.int64)  # samples per warped row: 1 unless a wide stretch
    for r in range(n):
        e0 = 0.0 if r == 0 else 0.5 * (along[r] + along[r - 1])
        e1 = m - 1.0 if r == n - 1 else 0.5 * (along[r + 1] + along[r])
        f = int(np.ceil(e0 - 1e-9))
        s = m if r == n - 1 else int(np.ceil(e1 - 1e-9))
        first[r] = f
        if e1 - e0 > 1.0 + 1e-9 and s > f:
            size[r] = s - f
        else:
            first[r] = -1
    total = 0
    for p in range(rows.size):
        total += size[cols[p]]
    out_rows = np.empty(total, dtype=np.int64)
    values = np.empty((total, d))
    q = 0
    for p in range(rows.size):
        c = cols[p]
        if first[c] < 0:
            out_rows[q] = rows[p]
            values[q] = warped[c]
            q += 1
        else:
            for t in range(size[c]):
                out_rows[q] = rows[p]
                values[q] = x[min(first[c] + t, m - 1)]
                q += 1
    return out_rows, values
