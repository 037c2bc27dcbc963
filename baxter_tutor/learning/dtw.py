"""Exact dynamic time warping, optionally inside a Sakoe-Chiba band.

DTW (Sakoe & Chiba 1978) aligns two sampled motions that run at different speeds. It is the
inner loop of DBA averaging (``dba.py``) and of the DTW-aligned RMSE
(:meth:`baxter_tutor.robot.trajectory.Trajectory.dtw_rmse`). The recursion runs in dtaidistance's
C library (``dtw_cc.warping_path_ndim``): compiled ahead of time, so there is no JIT to pay in
a fresh process (docs/performance.md, "first call"), it keeps only the band of cumulative
costs (``n * band_width`` doubles instead of ``n * m``) and imports in about 20 ms.

Band convention (the same as tslearn's ``sakoe_chiba_radius``, so results can be compared):
with ``r`` samples of radius and ``n <= m``, row ``i`` may be matched with columns
``i - r <= j <= i + (m - n) + r`` (mirrored when ``n > m``). The band is thus always at least
``|n - m|`` wide and always contains a warping path. dtaidistance's ``window`` is the same
band with ``window = r + 1``. ``radius`` given to the public functions is a *fraction* of
``max(n, m)``: ``r = ceil(radius * max(n, m))``.

The cost always equals tslearn's ``dtw`` (squared), and so does the path except where two
predecessors tie exactly: then dtaidistance prefers the horizontal step (``j - 1``) where
tslearn prefers the vertical one (``i - 1``). Exact ties happen on integer-valued toy data,
never on sampled recordings with noise (on the bundled demonstrations every path equals
tslearn's); ``tests/test_dtw.py`` checks both cases.
"""

from __future__ import annotations

import math
from itertools import chain

import numpy as np
from dtaidistance import dtw_cc


def band_samples(n: int, m: int, radius: float | None) -> int | None:
    """Band radius in samples for a fractional ``radius`` of ``max(n, m)``; ``None`` = no band."""
    if radius is None:
        return None
    if radius < 0:
        raise ValueError(f"band radius must be >= 0, got {radius}")
    return int(math.ceil(radius * max(n, m) - 1e-12))


def band_limits(n: int, m: int, r: int | None) -> tuple[np.ndarray, np.ndarray]:
    """Per-row column limits ``lo, hi`` (inclusive), each shape ``(n,)``, for ``r`` samples.

    ``r=None`` is the full matrix. Both limits are non-decreasing in the row.
    """
    i = np.arange(n, dtype=np.int64)
    if r is None:
        return np.zeros(n, dtype=np.int64), np.full(n, m - 1, dtype=np.int64)
    lo = np.maximum(0, i - r - max(0, n - m))
    hi = np.minimum(m - 1, i + r + max(0, m - n))
    return lo.astype(np.int64), hi.astype(np.int64)


def band_offsets(n: int, m: int, r: int | None) -> tuple[int, int]:
    """The band of :func:`band_limits` as its first and last diagonal ``(omin, omax)`` of
    ``j - i`` (``r=None``: the whole matrix)."""
    if r is None:
        return -(n - 1), m - 1
    return -(r + max(0, n - m)), r + max(0, m - n)


def _as_2d(x: np.ndarray, name: str) -> np.ndarray:
    arr = np.ascontiguousarray(x, dtype=np.float64)
    if not arr.flags.writeable:  # Trajectory arrays are read-only; the C code wants a buffer
        arr = arr.copy()  # it could write to (it never does)
    if arr.ndim == 1:
        arr = arr.reshape(-1, 1)
    if arr.ndim != 2 or arr.shape[0] == 0 or arr.shape[1] == 0:
        raise ValueError(f"{name} must be a non-empty (n, d) array, got shape {arr.shape}")
    return arr


def _prepare(
    a: np.ndarray, b: np.ndarray, radius: float | None, r_samples: int | None
) -> tuple[np.ndarray, np.ndarray, int | None]:
    a2 = _as_2d(a, "a")
    b2 = _as_2d(b, "b")
    if a2.shape[1] != b2.shape[1]:
        raise ValueError(f"dimension mismatch: {a2.shape[1]} vs {b2.shape[1]}")
    r = r_samples if r_samples is not None else band_samples(a2.shape[0], b2.shape[0], radius)
    if r is not None and r < 0:
        raise ValueError(f"band radius must be >= 0 samples, got {r}")
    return a2, b2, r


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
    a2, b2, r = _prepare(a, b, radius, r_samples)
    path = warping_path(a2, b2, r)
    # the cost summed along the path, not dtaidistance's distance squared (a square root
    # squared is off by an ulp; a summed cost is exact for exact inputs)
    diff = a2[path[:, 0]] - b2[path[:, 1]]
    return path, float(np.einsum("ij,ij->", diff, diff))


def warping_path(a: np.ndarray, b: np.ndarray, r: int | None) -> np.ndarray:
    """The path of :func:`dtw_path` without its cost, for C-contiguous float64 ``a`` (n, d)
    and ``b`` (m, d) and a band of ``r`` samples (``None``: full matrix); shape ``(k, 2)``.

    The lean entry for callers that validated their arrays and gather the matched rows
    themselves (DBA needs the rows, not only the cost)."""
    # dtaidistance's ``window=w`` allows |i - j| <= w - 1 around the diagonal shifted by the
    # length difference, i.e. our band of r samples is ``window = r + 1`` (0 = no band).
    pairs = dtw_cc.warping_path_ndim(a, b, ndim=a.shape[1], window=0 if r is None else r + 1)
    # the C code returns a list of tuples; flattening it through an iterator is 2-3x faster
    # than np.asarray's generic sequence walk (it was half the cost of a narrow-band DTW)
    flat = np.fromiter(chain.from_iterable(pairs), dtype=np.int64, count=2 * len(pairs))
    return flat.reshape(-1, 2)


def dtw_distance(
    a: np.ndarray, b: np.ndarray, radius: float | None = None, *, r_samples: int | None = None
) -> float:
    """The cost of :func:`dtw_path` (the path comes with it at no extra cost)."""
    return dtw_path(a, b, radius, r_samples=r_samples)[1]


def band_cells(n: int, m: int, radius: float | None) -> int:
    """Number of DTW cells computed for an ``n`` by ``m`` problem (for throughput figures)."""
    lo, hi = band_limits(n, m, band_samples(n, m, radius))
    return int((hi - lo + 1).sum())
