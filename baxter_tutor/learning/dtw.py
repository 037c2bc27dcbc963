"""Exact dynamic time warping, optionally inside a Sakoe-Chiba band, compiled with numba.

DTW (Sakoe & Chiba 1978) aligns two sampled motions that run at different speeds. It is the
inner loop of DBA averaging (``dba.py``) and of the DTW-aligned RMSE
(:meth:`baxter_tutor.trajectory.Trajectory.dtw_rmse`), so it is written for speed: one pass
over the band with two rolling rows of cumulative cost and one byte per cell of back-pointer,
so memory is ``n * band_width`` bytes instead of ``8 n m``.

Band convention (the same as tslearn's ``sakoe_chiba_radius``, so results can be compared):
with ``r`` samples of radius and ``n <= m``, row ``i`` may be matched with columns
``i - r <= j <= i + (m - n) + r`` (mirrored when ``n > m``). The band is thus always at least
``|n - m|`` wide and always contains a warping path. ``radius`` given to the public functions
is a *fraction* of ``max(n, m)``: ``r = ceil(radius * max(n, m))``.

Ties between predecessors are broken diagonal first, then vertical (``i - 1``), then
horizontal (``j - 1``), as tslearn does, so equal-cost paths agree too.
"""

from __future__ import annotations

import math

import numpy as np

from baxter_tutor.learning._jit import njit

_DIAG, _UP, _LEFT = 0, 1, 2


def band_samples(n: int, m: int, radius: float | None) -> int | None:
    """Band radius in samples for a fractional ``radius`` of ``max(n, m)``; ``None`` = no band."""
    if radius is None:
        return None
    if radius < 0:
        raise ValueError(f"band radius must be >= 0, got {radius}")
    return int(math.ceil(radius * max(n, m) - 1e-12))


def band_limits(n: int, m: int, r: int | None) -> tuple[np.ndarray, np.ndarray]:
    """Per-row column limits ``lo, hi`` (inclusive), each shape ``(n,)``, for ``r`` samples.

    ``r=None`` is the full matrix. Both limits are non-decreasing in the row, which the
    rolling-row recursion relies on.
    """
    i = np.arange(n, dtype=np.int64)
    if r is None:
        return np.zeros(n, dtype=np.int64), np.full(n, m - 1, dtype=np.int64)
    lo = np.maximum(0, i - r - max(0, n - m))
    hi = np.minimum(m - 1, i + r + max(0, m - n))
    return lo.astype(np.int64), hi.astype(np.int64)


@njit(fastmath=False)
def _dtw_back(a, b, lo, hi, width):  # pragma: no cover - compiled
    # Rolling rows padded by one: buf[j + 1] holds column j, buf[0] is column -1 (= inf, except
    # the virtual start cell before row 0 so that cell (0, 0) costs just its distance).
    n = a.shape[0]
    m = b.shape[0]
    d = a.shape[1]
    inf = np.inf
    prev = np.full(m + 1, inf)
    cur = np.full(m + 1, inf)
    prev[0] = 0.0
    dirs = np.empty((n, width), dtype=np.uint8)
    for i in range(n):
        l0 = lo[i]
        h0 = hi[i]
        cur[l0] = inf
        for j in range(l0, h0 + 1):
            s = 0.0
            for k in range(d):
                t = a[i, k] - b[j, k]
                s += t * t
            best = prev[j]
            dd = 0
            up = prev[j + 1]
            left = cur[j]
            if up < best:
                best = up
                dd = 1
            if left < best:
                best = left
                dd = 2
            cur[j + 1] = s + best
            dirs[i, j - l0] = dd
        tmp = prev
        prev = cur
        cur = tmp
    cost = prev[m]
    # back-track from (n-1, m-1)
    path = np.empty((n + m - 1, 2), dtype=np.int64)
    i = n - 1
    j = m - 1
    k = 0
    while True:
        path[k, 0] = i
        path[k, 1] = j
        k += 1
        if i == 0 and j == 0:
            break
        dd = dirs[i, j - lo[i]]
        if dd == 0:
            i -= 1
            j -= 1
        elif dd == 1:
            i -= 1
        else:
            j -= 1
    return path[:k][::-1].copy(), cost


def _as_2d(x: np.ndarray, name: str) -> np.ndarray:
    arr = np.ascontiguousarray(x, dtype=np.float64)
    if arr.ndim == 1:
        arr = arr.reshape(-1, 1)
    if arr.ndim != 2 or arr.shape[0] == 0:
        raise ValueError(f"{name} must be a non-empty (n, d) array, got shape {arr.shape}")
    return arr


def _prepare(
    a: np.ndarray, b: np.ndarray, radius: float | None, r_samples: int | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    a2 = _as_2d(a, "a")
    b2 = _as_2d(b, "b")
    if a2.shape[1] != b2.shape[1]:
        raise ValueError(f"dimension mismatch: {a2.shape[1]} vs {b2.shape[1]}")
    r = r_samples if r_samples is not None else band_samples(a2.shape[0], b2.shape[0], radius)
    lo, hi = band_limits(a2.shape[0], b2.shape[0], r)
    return a2, b2, lo, hi


def dtw_path(
    a: np.ndarray, b: np.ndarray, radius: float | None = None, *, r_samples: int | None = None
) -> tuple[np.ndarray, float]:
    """Optimal warping path between ``a`` (n, d) and ``b`` (m, d) and its cost.

    Returns ``(path, cost)``: ``path`` an int array shape ``(k, 2)`` of matched index pairs
    from ``(0, 0)`` to ``(n-1, m-1)``; ``cost`` the sum of squared Euclidean distances along
    it (tslearn's ``dtw`` returns the square root of this). ``radius`` is the Sakoe-Chiba
    band as a fraction of ``max(n, m)`` (``None``: full matrix); ``r_samples`` gives it in
    samples instead (tslearn's ``sakoe_chiba_radius``). 1-D inputs are treated as ``d = 1``.
    """
    a2, b2, lo, hi = _prepare(a, b, radius, r_samples)
    width = int((hi - lo).max()) + 1
    path, cost = _dtw_back(a2, b2, lo, hi, width)
    return path, float(cost)


def dtw_distance(
    a: np.ndarray, b: np.ndarray, radius: float | None = None, *, r_samples: int | None = None
) -> float:
    """The cost of :func:`dtw_path` (one compiled kernel serves both: a fresh install JIT-
    compiles less)."""
    return dtw_path(a, b, radius, r_samples=r_samples)[1]


def band_cells(n: int, m: int, radius: float | None) -> int:
    """Number of DTW cells computed for an ``n`` by ``m`` problem (for throughput figures)."""
    lo, hi = band_limits(n, m, band_samples(n, m, radius))
    return int((hi - lo + 1).sum())
