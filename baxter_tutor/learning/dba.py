"""DTW barycenter averaging (DBA, Petitjean, Ketterlin & Gancarski 2011), exact and banded.

The learned motion L of the paper is the DBA average of the expert's demonstrations. DBA
alternates two steps: align every demonstration to the current average with DTW, then
replace each average sample by the mean of the demonstration samples aligned to it. Each
step cannot increase the sum of squared DTW costs, so it converges in a few iterations.

What makes this fast enough for a conversation (measured in ``benchmarks/bench_learning.py``
and ``benchmarks/bench_scaling.py``, figures in docs/performance.md):

* multi-resolution: the medoid is chosen on copies at ``medoid_hz`` (10 Hz), the iterations
  run at ``downsample_hz`` (25 Hz: 16x fewer cells than 100 Hz), and the last iteration and
  the final alignment at the input rate;
* each alignment after the first follows the previous one: the demonstration is first warped
  along the previous alignment (:func:`_follow`), then aligned to the new average inside a
  narrow band around that warp (``guide_radius`` seconds at the iteration rate,
  ``refine_radius`` at the input rate). DBA moves an alignment by little per iteration, so
  this costs the cells of a band a few tenths of a second wide instead of 10 % of the
  motion: past the first iteration the cost grows linearly with the length, not
  quadratically. The values averaged are then the demonstration read along the warp, each
  the mean over the stretch of samples it stands for (:func:`_read_along`). The first
  iteration stays exact in the Sakoe-Chiba band ``radius``;
* initialisation from the medoid demonstration (Petitjean's recommendation), so the result is
  deterministic and keeps the medoid's time base;
* two implementations of one computation: until :func:`warm_up` loads the compiled kernels
  (``learning/_dtw_jit.py``), dtaidistance's C and numpy, which a fresh process loads at
  once; then the kernels, which do the same floating-point operations in the same order
  without the Python between them: the same paths, tie for tie, and the same barycenter,
  spread and distances bit for bit on every test and benchmark set. One sum differs in
  order: a path's cost is added along the path in the kernel, by ``einsum`` in numpy, so
  the two costs can differ in the last bit; a cost only decides the stopping rule and the
  medoid, where such a difference matters only at an exact tie. Loading
  them costs a fresh process some tenths of a second, more than they save on a first
  learning, so only a fit large enough loads them by itself. The kernels release the GIL,
  so the independent alignments of one iteration (and the medoid's pairs) then run on
  every core, combined in their order (:func:`_in_order`: the same bits again);

* each demonstration has one vote per sample of the average (``weighting="series"``): where
  DTW matches many samples of one demonstration to a single sample of the average (it lingers
  where the others move on), Petitjean's update lets that one demonstration set the sample,
  which left single-sample spikes of up to 46 rad/s in the learned motions of the cohort.

With ``downsample_hz=None`` and ``weighting="samples"`` this is plain DBA (every alignment
an exact DTW in the Sakoe-Chiba band ``radius``) and agrees with tslearn's
``dtw_barycenter_averaging`` given the same initial barycenter, band and iteration count
(tested to 1e-10 rad).
"""

from __future__ import annotations

import functools
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import NamedTuple, Self, TypeVar

import numpy as np

from baxter_tutor.learning.dtw import (
    band_cells,
    band_offsets,
    band_samples,
    dtw_path,
    warping_path,
)


class _Match(NamedTuple):
    """One alignment of a series to the barycenter, as the DBA update needs it.

    ``rows`` (k,) barycenter indices along the path and ``cols`` (k,) the matched rows of
    ``src`` (m, d), the series or, read along a warp, its warped copy; ``cost`` the sum of
    squared differences along the path; read along a warp, ``along`` (n,), the warp
    (:func:`_read_along`). The matched positions in the series (fractional along a warp)
    and values are derived on demand (``pos``, ``values``): the iterations need neither.
    """

    rows: np.ndarray
    cols: np.ndarray
    src: np.ndarray
    cost: float
    along: np.ndarray | None = None

    @property
    def pos(self) -> np.ndarray:
        """The matched positions in the series, shape ``(k,)``."""
        return self.cols.astype(float) if self.along is None else self.along[self.cols]

    @property
    def values(self) -> np.ndarray:
        """The matched series values, shape ``(k, d)``."""
        return self.src[self.cols]


#: The compiled kernels (:mod:`baxter_tutor.learning._dtw_jit`) once loaded, else ``None``.
_JIT = None
#: Loading the kernels in a fresh process (numba, and the scipy.linalg it loads) costs more
#: than they save on a first learning (docs/performance.md, "Learning"); a fit this many DTW
#: cells large saves more than that with them.
_JIT_CELLS = 20_000_000
#: Threads for the independent alignments once the kernels are loaded (:func:`_in_order`).
_WORKERS = min(len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else 1, 4)
_T = TypeVar("_T")
#: Below this many DTW cells per alignment, handing them to threads costs more than it saves.
_PARALLEL_CELLS = 20_000


def warm_up() -> None:
    """Load DBA's compiled kernels (the first run on a machine compiles and caches them;
    what loading costs a fresh process is measured in docs/performance.md, "Learning").
    Until then, and for fits too small to pay for the loading, DBA runs on dtaidistance's C
    and numpy: the same paths and barycenters (``tests/test_dba.py``). A process that learns
    more than once calls this, in a worker thread where it has a UI: the learning experiment
    does, and so does the app once its first session has learned."""
    global _JIT
    if _JIT is not None:
        return
    from baxter_tutor.learning import _dtw_jit

    x = np.linspace(0.0, 1.0, 24).reshape(12, 2)
    _dtw_jit.band_path(x, x, -2, 2)
    _dtw_jit.read_along(x, np.linspace(0.0, 11.0, 6), _dtw_jit.integral(x))
    _dtw_jit.accumulate(np.arange(12), np.arange(12), x, x * 0, x * 0, np.zeros(12), True)
    _dtw_jit.resample(x, 2.0, 1.0, 6)
    _dtw_jit.follow(np.arange(12), np.arange(12.0), 1.0, 12, 12)
    _dtw_jit.in_samples(np.arange(6), np.arange(6), np.linspace(0.0, 11.0, 6), x[:6], x)
    _JIT = _dtw_jit


def _accumulate(
    match: _Match,
    sums: np.ndarray,
    sumsq: np.ndarray,
    counts: np.ndarray,
    per_series: bool = False,
) -> None:
    """Add the series values matched by ``match`` to the per-barycenter-sample ``sums``,
    ``sumsq`` (n, d) and ``counts`` (n,), in place.

    ``per_series``: add the *mean* (and mean square) of the values matched to each
    barycenter sample and count 1, so that a series weighs as one series wherever DTW matched
    many of its samples to one barycenter sample (``DBA(weighting="series")``).
    """
    if _JIT is not None:
        _JIT.accumulate(match.rows, match.cols, match.src, sums, sumsq, counts, per_series)
        return
    n, d = sums.shape
    xs = match.values
    cnt = np.bincount(match.rows, minlength=n).astype(float)
    cell = (match.rows[:, None] * d + np.arange(d)).ravel()  # one bincount for all columns
    s1 = np.bincount(cell, weights=xs.ravel(), minlength=n * d).reshape(n, d)
    s2 = np.bincount(cell, weights=(xs * xs).ravel(), minlength=n * d).reshape(n, d)
    if per_series:  # every row of the barycenter is on the path, so cnt >= 1
        sums += s1 / cnt[:, None]
        sumsq += s2 / cnt[:, None]
        counts += 1.0
    else:
        sums += s1
        sumsq += s2
        counts += cnt


def _resample_rows(x: np.ndarray, src_hz: float, dst_hz: float) -> np.ndarray:
    """Linear resampling of rows sampled at ``src_hz`` onto a ``dst_hz`` grid over the same span."""
    n = x.shape[0]
    span = (n - 1) / src_hz
    m = int(np.floor(span * dst_hz + 1e-9)) + 1
    return _upsample(x, src_hz, dst_hz, m)


def _upsample(x: np.ndarray, src_hz: float, dst_hz: float, n_out: int) -> np.ndarray:
    """``x`` (n, d) sampled at ``src_hz`` from t = 0, linearly interpolated at ``n_out`` samples
    of ``dst_hz`` from t = 0 (the last row is held past its time)."""
    if _JIT is not None:
        return _JIT.resample(np.ascontiguousarray(x, dtype=float), src_hz, dst_hz, n_out)
    t_src = np.arange(x.shape[0]) / src_hz
    t_dst = np.arange(n_out) / dst_hz
    return np.column_stack([np.interp(t_dst, t_src, x[:, k]) for k in range(x.shape[1])])


def _read_at(x: np.ndarray, pos: np.ndarray) -> np.ndarray:
    """``x`` (m, d) at fractional row positions ``pos`` (k,) in ``[0, m - 1]``, linearly."""
    j = np.minimum(pos.astype(np.int64), x.shape[0] - 2)
    lo, out = x[j], x[j + 1]
    out -= lo  # in place: lo + (hi - lo) * f, no temporaries
    out *= (pos - j)[:, None]
    out += lo
    return out


def _stretches(pos: np.ndarray, m: int) -> np.ndarray:
    """The edges (k + 1,) of the stretches of a series of ``m`` rows that the non-decreasing
    positions ``pos`` (k,) stand for: the mid-points between neighbours, then 0 and m - 1."""
    edges = np.empty(pos.size + 1)
    edges[0], edges[-1] = 0.0, m - 1.0
    edges[1:-1] = 0.5 * (pos[1:] + pos[:-1])
    return edges


def _in_samples(bary: np.ndarray, x: np.ndarray, match: _Match) -> _Match:
    """An alignment read along a warp, with each averaged stretch replaced by the samples it
    holds: the pairs an exact DTW would list (every sample of a fast stretch matched to the
    rows that stretch was matched to), so the spread and the DTW RMSE count every sample
    with its own distance instead of their mean's.

    The cost is summed as numpy sums it (the compiled kernel sums in path order, a last
    bit apart), so the distances and the cost of a fit do not depend on which ran."""
    if match.along is None:
        if _JIT is None:
            return match
        diff = bary[match.rows] - match.values
        return match._replace(cost=float(np.einsum("ij,ij->", diff, diff)))
    if _JIT is not None:
        rows, values = _JIT.in_samples(match.rows, match.cols, match.along, match.src, x)
    else:
        m = x.shape[0]
        cols = match.cols
        edges = _stretches(match.along, m)
        first = np.ceil(edges[:-1] - 1e-9).astype(np.int64)  # first sample of each stretch
        stop = np.ceil(edges[1:] - 1e-9).astype(np.int64)
        stop[-1] = m
        wide = (np.diff(edges) > 1.0 + 1e-9) & (stop > first)
        per = np.where(wide[cols], (stop - first)[cols], 1)
        rows = np.repeat(match.rows, per)
        offset = np.arange(rows.size) - np.repeat(np.cumsum(per) - per, per)
        sample = np.repeat(first[cols], per) + offset
        use_sample = np.repeat(wide[cols], per)
        values = np.where(
            use_sample[:, None], x[np.minimum(sample, m - 1)], np.repeat(match.values, per, axis=0)
        )
    diff = bary[rows] - values
    return _Match(rows, np.arange(rows.size), values, float(np.einsum("ij,ij->", diff, diff)))


def _read_along(x: np.ndarray, pos: np.ndarray, area: np.ndarray | None = None) -> np.ndarray:
    """``x`` (m, d) read along a warp at the non-decreasing positions ``pos`` (k,): where the
    stretch a position stands for (from the mid-point to its previous neighbour to the
    mid-point to its next; the first from 0, the last to m - 1) spans more than one sample,
    the mean of ``x``'s linear interpolant over it; elsewhere the value at the position.

    Where the warp runs faster than the barycenter (several samples per row) every sample
    so keeps its share of the average, as in an exact DTW, which matches every sample to
    some row; reading single points there skipped samples and left the average about 0.5 %
    further from the gold. Elsewhere a point is what an exact DTW matches, and an identity
    warp reads ``x`` itself. ``area``: the compiled kernels' ``integral`` of ``x``, when the
    caller keeps it for the next reading of the same series.
    """
    x = np.ascontiguousarray(x, dtype=float)
    pos = np.asarray(pos, dtype=float)
    if _JIT is not None:
        return _JIT.read_along(x, pos, np.empty((0, x.shape[1])) if area is None else area)
    m, d = x.shape
    out = _read_at(x, pos)
    edges = _stretches(pos, m)
    wide = np.flatnonzero(np.diff(edges) > 1.0 + 1e-9)
    if wide.size:  # only there: the integral of the interpolant from row 0 to each edge
        area = np.zeros((m, d))
        np.cumsum(0.5 * (x[1:] + x[:-1]), axis=0, out=area[1:])
        ends = np.concatenate([edges[wide], edges[wide + 1]])
        j = np.minimum(ends.astype(np.int64), m - 2)
        f = (ends - j)[:, None]
        upto = area[j] + f * x[j] + 0.5 * f * f * (x[j + 1] - x[j])
        width = (edges[wide + 1] - edges[wide])[:, None]
        out[wide] = (upto[wide.size :] - upto[: wide.size]) / width
    return out


def _follow(guide: _Match, scale: float, n: int, m: int) -> np.ndarray:
    """Where a previous alignment puts each of ``n`` barycenter rows in a series of ``m`` rows.

    ``guide`` was computed at ``1 / scale`` of the present rate. Each of its barycenter rows
    takes the mean position it was matched with; rows in between are interpolated, from
    ``(0, 0)`` to ``(n - 1, m - 1)``. Returns fractional positions, shape ``(n,)``,
    non-decreasing (the mean of a monotone path's columns is monotone).
    """
    if _JIT is not None:
        return _JIT.follow(guide.rows, guide.pos, float(scale), n, m)
    n_g = int(guide.rows[-1]) + 1
    hits = np.bincount(guide.rows, minlength=n_g)
    mean = np.bincount(guide.rows, weights=guide.pos, minlength=n_g) / hits
    xp = np.arange(n_g) * scale
    fp = mean * scale
    fp[0] = 0.0
    if xp[-1] < n - 1:
        xp = np.append(xp, n - 1.0)
        fp = np.append(fp, m - 1.0)
    else:
        fp[-1] = m - 1.0
    return np.clip(np.interp(np.arange(n, dtype=float), xp, fp), 0.0, m - 1.0)


def _path(a: np.ndarray, b: np.ndarray, r: int | None) -> tuple[np.ndarray, np.ndarray, float]:
    """The DTW path ``rows, cols`` (k,) of ``a`` (n, d) and ``b`` (m, d), both C-contiguous,
    in the Sakoe-Chiba band of ``r`` samples (:func:`dtw.band_limits`; ``None``: the whole
    matrix), and its cost: the compiled kernel once loaded, else dtaidistance's C."""
    if _JIT is not None:
        rows, cols, cost = _JIT.band_path(a, b, *band_offsets(a.shape[0], b.shape[0], r))
        return rows, cols, cost
    path = warping_path(a, b, r)
    rows, cols = path[:, 0], path[:, 1]
    diff = a[rows] - b[cols]
    return rows, cols, float(np.einsum("ij,ij->", diff, diff))


def _align(
    bary: np.ndarray,
    x: np.ndarray,
    radius: float | None,
    guide: tuple[_Match, float] | None = None,
    band: int = 0,
    area: np.ndarray | None = None,
) -> tuple[_Match, int]:
    """DTW of ``x`` (m, d) to ``bary`` (n, d), and the number of cells it computed.

    Without ``guide``: exact DTW in the Sakoe-Chiba band ``radius``. With ``guide`` (a
    previous alignment and its rate ratio): ``x`` is read along it at one position per
    barycenter row (``area``: see :func:`_read_along`), then aligned in a band of ``band``
    samples around that warp. ``x`` equal to ``bary`` (the medoid's first alignment to
    itself) is matched along the diagonal, the path any DTW finds there (every diagonal
    cell costs 0, and the diagonal step is preferred on ties), without computing the band.
    """
    n, m = bary.shape[0], x.shape[0]
    if guide is None:
        if x.shape == bary.shape and np.array_equal(x, bary):
            diagonal = np.arange(n)
            return _Match(diagonal, diagonal, x, 0.0), band_cells(n, m, radius)
        rows, cols, cost = _path(bary, x, band_samples(n, m, radius))
        return _Match(rows, cols, x, cost), band_cells(n, m, radius)
    along = _follow(guide[0], guide[1], n, m)
    warped = _read_along(x, along, area)
    rows, cols, cost = _path(bary, warped, band)
    b = min(band, n - 1)
    cells = n * (2 * b + 1) - b * (b + 1)
    return _Match(rows, cols, warped, cost, along), cells


def _in_order(fn: Callable[[int], _T], n: int, cells: float = np.inf) -> list[_T]:
    """``[fn(0), ..., fn(n - 1)]``; on the compiled kernels, which release the GIL, computed
    on every core (the alignments of one iteration, the medoid's pairs: each independent of
    the others). The results come back in order and are combined in that order, so the sums
    are the same bits as one at a time."""
    if _JIT is None or n < 2 or _WORKERS < 2 or cells < _PARALLEL_CELLS:
        return [fn(i) for i in range(n)]
    return list(_pool().map(fn, range(n)))


@functools.cache
def _pool() -> ThreadPoolExecutor:
    return ThreadPoolExecutor(max_workers=_WORKERS, thread_name_prefix="dba")


def medoid_index(X: Sequence[np.ndarray], radius: float | None = 0.1) -> int:
    """Index of the series with the least sum of DTW costs to the others (ties: lowest index)."""
    series = [np.ascontiguousarray(np.asarray(x, dtype=float).reshape(len(x), -1)) for x in X]
    n = len(series)
    pairs = [(a, b) for a in range(n) for b in range(a + 1, n)]

    def cost(i: int) -> float:
        a, b = pairs[i]
        return _path(series[a], series[b], band_samples(len(series[a]), len(series[b]), radius))[2]

    totals = np.zeros(n)
    rows = max((len(x) for x in series), default=0)
    each = rows * rows * 2 * (radius if radius is not None else 0.5)
    for (a, b), c in zip(pairs, _in_order(cost, len(pairs), each), strict=True):
        totals[a] += c
        totals[b] += c
    return int(np.argmin(totals))


class DBA:
    """DTW barycenter averaging (scikit-learn's estimator conventions).

    Without ``BaseEstimator`` as its base, so that ``learn`` starts without loading
    scikit-learn; :class:`baxter_tutor.learning.estimators.DBA` is this class with that base
    (``get_params``, ``set_params``, ``clone``, repr).

    Parameters
    ----------
    n_iter : int
        Maximum number of DBA iterations (at the down-sampled rate when ``downsample_hz``).
    radius : float or None
        Sakoe-Chiba band, as a fraction of the longer series, of the alignments that follow
        no earlier one; ``None`` is unconstrained DTW.
    tol : float
        Stop when the mean DTW cost changes by less than this between iterations
        (tslearn's rule: the update of the iteration that detects it is still applied).
    downsample_hz : float or None
        Rate of the iterations; ``None`` iterates at the input rate, every alignment exact
        in the band ``radius`` (plain DBA: ``medoid_hz``, ``guide_radius`` and
        ``refine_radius`` are then not used).
    refine_iter : int
        Iterations at the input rate after up-sampling (ignored without ``downsample_hz``).
    weighting : {"series", "samples"}
        How the samples matched to one barycenter sample are averaged. ``"samples"`` is
        Petitjean's update (and tslearn's): the mean of all of them, so a series that DTW
        matched there with many samples (it lingers where the others move on: a pause, an
        overshoot and its correction) outweighs the others. ``"series"`` (default) first
        averages each series' matched samples, then the series with equal weight: every
        demonstration has one vote per sample of L (docs/learning.md, "One vote per
        demonstration"). The spread uses the same weights.
    medoid_hz : float or None
        Rate of the copies the medoid is chosen on (their pairwise DTW in the band
        ``radius``); ``None``: the iteration rate.
    guide_radius : float or None
        Half-width (s) of the band around the previous alignment for the alignments at the
        iteration rate; ``None``: each one exact in the Sakoe-Chiba band ``radius``.
    refine_radius : float or None
        Half-width (s) of the band around the up-sampled alignment for the alignments at the
        input rate; ``None``: exact in the Sakoe-Chiba band ``radius``.
    random_state : None
        Accepted for API uniformity; DBA from the medoid is deterministic.

    Attributes
    ----------
    barycenter_ : array, shape ``(T, d)``
        The average, at the input rate, ``T`` = length of the medoid demonstration.
    spread_ : array, shape ``(T, d)``
        Per sample and dimension, the standard deviation of the demonstration samples that
        the final alignment matches to it.
    distances_ : array, shape ``(n_series,)``
        DTW RMSE of each series to the barycenter (square root of the mean squared
        difference over the aligned pairs and dimensions), in the input's unit.
    medoid_index_ : int
        The series used as the initial barycenter.
    n_iter_ : int
        Iterations run (down-sampled plus full-rate refinement).
    cost_ : float
        Mean DTW cost (sum of squared differences along the path) at the final alignment.
    cells_ : int
        DTW cells computed in ``fit`` (for throughput figures).
    """

    def __init__(
        self,
        n_iter: int = 10,
        radius: float | None = 0.1,
        tol: float = 1e-5,
        downsample_hz: float | None = 25.0,
        refine_iter: int = 1,
        weighting: str = "series",
        medoid_hz: float | None = 10.0,
        guide_radius: float | None = 0.2,
        refine_radius: float | None = 0.08,
        random_state: int | None = None,
    ) -> None:
        self.n_iter = n_iter
        self.radius = radius
        self.tol = tol
        self.downsample_hz = downsample_hz
        self.refine_iter = refine_iter
        self.weighting = weighting
        self.medoid_hz = medoid_hz
        self.guide_radius = guide_radius
        self.refine_radius = refine_radius
        self.random_state = random_state

    # ------------------------------------------------------------------ fitting
    @property
    def _per_series(self) -> bool:
        """One vote per series (``weighting="series"``), read from the hyperparameter."""
        return self.weighting == "series"

    def _align_all(
        self,
        X: list[np.ndarray],
        bary: np.ndarray,
        guides: list[tuple[_Match, float]] | None,
        band: int,
    ) -> list[_Match]:
        areas: list[np.ndarray | None] = [None] * len(X)
        if guides is not None and _JIT is not None:  # one integral per series and fit
            for k, x in enumerate(X):
                if id(x) not in self._areas:
                    self._areas[id(x)] = _JIT.integral(x)
                areas[k] = self._areas[id(x)]

        def align(k: int) -> tuple[_Match, int]:
            guide = None if guides is None else guides[k]
            return _align(bary, X[k], self.radius, guide, band, areas[k])

        out = []
        rows = bary.shape[0]
        each = (
            rows * (2 * band + 1) if guides is not None else rows * rows * 2 * (self.radius or 0.5)
        )
        for match, cells in _in_order(align, len(X), each):
            self.cells_ += cells
            out.append(match)
        return out

    def _iterate(
        self,
        X: list[np.ndarray],
        bary: np.ndarray,
        n_iter: int,
        guides: list[tuple[_Match, float]] | None = None,
        band: int | None = None,
    ) -> tuple[np.ndarray, int, list[_Match] | None]:
        """Up to ``n_iter`` DBA updates from ``bary``; the last alignments computed.

        ``band`` (samples) set: every alignment follows the previous one, the first ones
        ``guides`` (or, without them, exact in the band ``radius``). ``band=None``: every
        alignment exact in the band ``radius``.

        ``weighting="samples"``: tslearn's rule, stop when the mean DTW cost changes by less
        than ``tol`` or rises, the update of that iteration still applied. ``"series"``: that
        update does not always lower the cost (it is not the least-squares step), so the
        barycenter with the lowest *measured* cost is returned: the iterations stop at the
        first rise (the previous barycenter is kept) or when the cost falls by less than
        ``tol`` (the barycenter just measured is kept). When the iterations run out, both
        return the last update.
        """
        cost_prev = np.inf
        best, best_matches = bary, None
        matches: list[_Match] | None = None
        done = 0
        for _ in range(n_iter):
            matches = self._align_all(X, bary, guides, band or 0)
            if band is not None:
                guides = [(mt, 1.0) for mt in matches]
            sums = np.zeros_like(bary)
            sumsq = np.zeros_like(bary)
            counts = np.zeros(bary.shape[0])
            for mt in matches:
                _accumulate(mt, sums, sumsq, counts, self._per_series)
            cost = sum(mt.cost for mt in matches) / len(X)
            if self._per_series:
                if cost >= cost_prev:
                    return best, done, best_matches
                best, best_matches = bary, matches
                if cost_prev - cost < self.tol:
                    return best, done, best_matches
            bary = sums / counts[:, None]
            done += 1
            if not self._per_series and (abs(cost_prev - cost) < self.tol or cost > cost_prev):
                break
            cost_prev = cost
        # iterations exhausted: the last update is returned unmeasured, as tslearn does (the
        # final alignment measures it; with refine_iter=1 this *is* the refinement); the
        # alignments it came from guide the next ones
        return bary, done, matches

    def _medoid(self, work: list[np.ndarray], low_hz: float, coarse: bool) -> int:
        """The medoid of ``work`` (sampled at ``low_hz``), chosen on copies at ``medoid_hz``
        when that is lower (``coarse`` runs only)."""
        tiny_hz = self.medoid_hz
        tiny = work
        if coarse and tiny_hz is not None and tiny_hz < low_hz:
            tiny = [_resample_rows(x, low_hz, float(tiny_hz)) for x in work]
        for a in range(len(tiny)):
            for b in range(a + 1, len(tiny)):
                self.cells_ += band_cells(tiny[a].shape[0], tiny[b].shape[0], self.radius)
        return medoid_index(tiny, self.radius)

    def fit(
        self,
        X: Sequence[np.ndarray],
        y: None = None,
        *,
        sample_hz: float = 100.0,
        init_barycenter: np.ndarray | None = None,
        distance_dims: int | None = None,
    ) -> Self:
        """Average ``X``: a sequence of arrays shape ``(T_k, d)`` sampled at ``sample_hz``.

        ``init_barycenter`` (shape ``(T, d)`` at ``sample_hz``) replaces the medoid start.
        ``distance_dims``: ``distances_`` over the first this many dimensions only (the
        positions, when the series also carry weighted velocities); default all.
        """
        if self.weighting not in ("series", "samples"):
            raise ValueError(f"weighting must be 'series' or 'samples', got {self.weighting!r}")
        series = [np.ascontiguousarray(np.asarray(x, dtype=float)) for x in X]
        series = [x.reshape(-1, 1) if x.ndim == 1 else x for x in series]
        if len(series) < 1:
            raise ValueError("DBA needs at least one series")
        d = series[0].shape[1]
        for k, x in enumerate(series):
            if x.ndim != 2 or x.shape[1] != d:
                raise ValueError(f"series {k} has shape {x.shape}, expected (T, {d})")
            if x.shape[0] < 2:
                raise ValueError(f"series {k} has fewer than 2 samples")
            if not np.all(np.isfinite(x)):
                raise ValueError(f"series {k} has non-finite values")
        self.cells_ = 0
        self._areas: dict[int, np.ndarray] = {}
        low_hz = sample_hz if self.downsample_hz is None else float(self.downsample_hz)
        if _JIT is None:  # the exact alignments are about 40 % of a fit's cells
            rows = [x.shape[0] * min(low_hz / sample_hz, 1.0) for x in series]
            share = 2.0 * (self.radius if self.radius is not None else 0.5)
            if 2.5 * sum(r * r * share for r in rows) * max(self.n_iter, 1) / 10 >= _JIT_CELLS:
                warm_up()
        low = low_hz < sample_hz
        work = [_resample_rows(x, sample_hz, low_hz) for x in series] if low else series
        if init_barycenter is None:
            self.medoid_index_ = self._medoid(work, low_hz, low)
            bary = work[self.medoid_index_].copy()
            full_len = series[self.medoid_index_].shape[0]
        else:
            init = np.asarray(init_barycenter, dtype=float).reshape(-1, d)
            self.medoid_index_ = -1
            full_len = init.shape[0]
            bary = _resample_rows(init, sample_hz, low_hz) if low else init
        band = None
        if low and self.guide_radius is not None:
            band = int(np.ceil(self.guide_radius * low_hz))
        # the first alignments are exact in the band ``radius``: started from the medoid's
        # own low-rate alignments instead, DBA settled on a slightly worse average
        bary, done, matches = self._iterate(work, bary, self.n_iter, None, band)
        final_guides = None
        final_band = 0
        if low and self.refine_iter > 0:
            up = _upsample(bary, low_hz, sample_hz, full_len)
            refine_band = None
            if self.refine_radius is not None and matches is not None:
                refine_band = int(np.ceil(self.refine_radius * sample_hz))
                guides = [(mt, sample_hz / low_hz) for mt in matches]
            else:
                guides = None
            bary, more, matches = self._iterate(series, up, self.refine_iter, guides, refine_band)
            done += more
            low = False
            if refine_band is not None and matches is not None:
                final_guides, final_band = [(mt, 1.0) for mt in matches], refine_band
        elif band is not None and matches is not None:
            final_guides, final_band = [(mt, 1.0) for mt in matches], band
        self.n_iter_ = done
        # the final alignment runs at the rate of the last iteration; at the low rate the
        # barycenter and spread are then up-sampled to the input rate
        spread, dists, cost = self._final_alignment(
            work if low else series, bary, distance_dims or d, final_guides, final_band
        )
        del self._areas  # the fit's working memory, not fitted state
        if low:
            bary = _upsample(bary, low_hz, sample_hz, full_len)
            spread = _upsample(spread, low_hz, sample_hz, full_len)
        self.barycenter_ = bary
        self.spread_ = spread
        self.distances_ = dists
        self.cost_ = cost
        return self

    def _final_alignment(
        self,
        series: list[np.ndarray],
        bary: np.ndarray,
        dims: int,
        guides: list[tuple[_Match, float]] | None = None,
        band: int = 0,
    ) -> tuple[np.ndarray, np.ndarray, float]:
        sums = np.zeros_like(bary)
        sumsq = np.zeros_like(bary)
        counts = np.zeros(bary.shape[0])
        dists = np.empty(len(series))
        total = 0.0
        for k, warped in enumerate(self._align_all(series, bary, guides, band)):
            mt = _in_samples(bary, series[k], warped)
            _accumulate(mt, sums, sumsq, counts, self._per_series)
            if dims == bary.shape[1]:
                sq = mt.cost
            else:
                diff = bary[mt.rows, :dims] - mt.values[:, :dims]
                sq = float(np.sum(diff * diff))
            dists[k] = np.sqrt(sq / (mt.rows.shape[0] * dims))
            total += mt.cost
        mean = sums / counts[:, None]
        var = np.maximum(sumsq / counts[:, None] - mean**2, 0.0)
        return np.sqrt(var), dists, total / len(series)

    def transform(self, X: Sequence[np.ndarray]) -> np.ndarray:
        """DTW RMSE of each series in ``X`` to the fitted barycenter, shape ``(len(X),)``."""
        out = []
        for x in X:
            x2 = np.asarray(x, dtype=float).reshape(len(x), -1)
            path, c = dtw_path(self.barycenter_, x2, self.radius)
            out.append(np.sqrt(c / (path.shape[0] * self.barycenter_.shape[1])))
        return np.asarray(out)
