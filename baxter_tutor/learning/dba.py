"""DTW barycenter averaging (DBA, Petitjean, Ketterlin & Gancarski 2011), exact and banded.

The learned motion L of the paper is the DBA average of the expert's demonstrations. DBA
alternates two steps: align every demonstration to the current average with DTW, then
replace each average sample by the mean of the demonstration samples aligned to it. Each
step cannot increase the sum of squared DTW costs, so it converges in a few iterations.

What makes this fast enough for a conversation (measurements in ``docs/learning.md``):

* the DTW runs inside a Sakoe-Chiba band (``radius``, a fraction of the length);
* the iterations run on a copy down-sampled to ``downsample_hz`` (25 Hz: 16x fewer cells);
  a last alignment at that rate gives the per-sample spread and each demonstration's
  distance, and the barycenter and spread are linearly up-sampled to the input rate
  (``refine_iter`` > 0 adds full-rate iterations after up-sampling, and the final alignment
  is then at the full rate);
* initialisation from the medoid demonstration (Petitjean's recommendation), so the result is
  deterministic and keeps the medoid's time base.

* each demonstration has one vote per sample of the average (``weighting="series"``): where
  DTW matches many samples of one demonstration to a single sample of the average (it lingers
  where the others move on), Petitjean's update lets that one demonstration set the sample,
  which left single-sample spikes of up to 46 rad/s in the learned motions of the cohort.

With ``downsample_hz=None``, ``refine_iter=0`` and ``weighting="samples"`` this is plain DBA
and agrees with tslearn's ``dtw_barycenter_averaging`` given the same initial barycenter,
band and iteration count (tested to 1e-10 rad).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from sklearn.base import BaseEstimator

from baxter_tutor.learning.dtw import band_cells, dtw_distance, dtw_path


def _accumulate(
    path: np.ndarray,
    x: np.ndarray,
    sums: np.ndarray,
    sumsq: np.ndarray,
    counts: np.ndarray,
    per_series: bool = False,
) -> None:
    """Add the samples of ``x`` (m, d) matched by ``path`` (k, 2) to the per-barycenter-sample
    ``sums``, ``sumsq`` (n, d) and ``counts`` (n,), in place (numpy ``bincount``: no JIT).

    ``per_series``: add the *mean* (and mean square) of the samples matched to each
    barycenter sample and count 1, so that ``x`` weighs as one series wherever DTW matched
    many of its samples to one barycenter sample (``DBA(weighting="series")``).
    """
    n = counts.shape[0]
    i = path[:, 0]
    xs = x[path[:, 1]]
    cnt = np.bincount(i, minlength=n).astype(float)
    s1 = np.column_stack([np.bincount(i, weights=xs[:, k], minlength=n) for k in range(x.shape[1])])
    s2 = np.column_stack(
        [np.bincount(i, weights=xs[:, k] * xs[:, k], minlength=n) for k in range(x.shape[1])]
    )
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
    t_src = np.arange(n) / src_hz
    t_dst = np.arange(m) / dst_hz
    return np.column_stack([np.interp(t_dst, t_src, x[:, k]) for k in range(x.shape[1])])


def _upsample(x: np.ndarray, src_hz: float, dst_hz: float, n_out: int) -> np.ndarray:
    """``x`` (n, d) sampled at ``src_hz`` from t = 0, linearly interpolated at ``n_out`` samples
    of ``dst_hz`` from t = 0 (the last row is held past its time)."""
    t_src = np.arange(x.shape[0]) / src_hz
    t_dst = np.arange(n_out) / dst_hz
    return np.column_stack([np.interp(t_dst, t_src, x[:, k]) for k in range(x.shape[1])])


def medoid_index(X: Sequence[np.ndarray], radius: float | None = 0.1) -> int:
    """Index of the series with the least sum of DTW costs to the others (ties: lowest index)."""
    n = len(X)
    totals = np.zeros(n)
    for a in range(n):
        for b in range(a + 1, n):
            c = dtw_distance(X[a], X[b], radius)
            totals[a] += c
            totals[b] += c
    return int(np.argmin(totals))


class DBA(BaseEstimator):
    """DTW barycenter averaging estimator (scikit-learn conventions).

    Parameters
    ----------
    n_iter : int
        Maximum number of DBA iterations (at the down-sampled rate when ``downsample_hz``).
    radius : float or None
        Sakoe-Chiba band as a fraction of the longer series; ``None`` is unconstrained DTW.
    tol : float
        Stop when the mean DTW cost changes by less than this between iterations
        (tslearn's rule: the update of the iteration that detects it is still applied).
    downsample_hz : float or None
        Rate of the iterations; ``None`` iterates at the input rate.
    refine_iter : int
        Full-rate iterations after up-sampling (ignored without ``downsample_hz``).
    weighting : {"series", "samples"}
        How the samples matched to one barycenter sample are averaged. ``"samples"`` is
        Petitjean's update (and tslearn's): the mean of all of them, so a series that DTW
        matched there with many samples (it lingers where the others move on: a pause, an
        overshoot and its correction) outweighs the others. ``"series"`` (default) first
        averages each series' matched samples, then the series with equal weight: every
        demonstration has one vote per sample of L (docs/learning.md, "One vote per
        demonstration"). The spread uses the same weights.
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
        n_iter: int = 30,
        radius: float | None = 0.1,
        tol: float = 1e-5,
        downsample_hz: float | None = 25.0,
        refine_iter: int = 1,
        weighting: str = "series",
        random_state: int | None = None,
    ) -> None:
        self.n_iter = n_iter
        self.radius = radius
        self.tol = tol
        self.downsample_hz = downsample_hz
        self.refine_iter = refine_iter
        self.weighting = weighting
        self.random_state = random_state

    # ------------------------------------------------------------------ fitting
    @property
    def _per_series(self) -> bool:
        """One vote per series (``weighting="series"``), read from the hyperparameter."""
        return self.weighting == "series"

    def _iterate(
        self, X: list[np.ndarray], bary: np.ndarray, n_iter: int
    ) -> tuple[np.ndarray, int]:
        """Up to ``n_iter`` DBA updates from ``bary``.

        ``weighting="samples"``: tslearn's rule, stop when the mean DTW cost changes by less
        than ``tol`` or rises, the update of that iteration still applied. ``"series"``: that
        update does not always lower the cost (it is not the least-squares step), so the
        barycenter with the lowest *measured* cost is returned: the iterations stop at the
        first rise (the previous barycenter is kept) or when the cost falls by less than
        ``tol`` (the barycenter just measured is kept). When the iterations run out, both
        return the last update.
        """
        cost_prev = np.inf
        best = bary
        done = 0
        for _ in range(n_iter):
            sums = np.zeros_like(bary)
            sumsq = np.zeros_like(bary)
            counts = np.zeros(bary.shape[0])
            cost = 0.0
            for x in X:
                path, c = dtw_path(bary, x, self.radius)
                self.cells_ += band_cells(bary.shape[0], x.shape[0], self.radius)
                _accumulate(path, x, sums, sumsq, counts, self._per_series)
                cost += c
            cost /= len(X)
            if self._per_series:
                if cost >= cost_prev:
                    return best, done
                best = bary
                if cost_prev - cost < self.tol:
                    return best, done
            bary = sums / counts[:, None]
            done += 1
            if not self._per_series and (abs(cost_prev - cost) < self.tol or cost > cost_prev):
                break
            cost_prev = cost
        # iterations exhausted: the last update is returned unmeasured, as tslearn does (the
        # final alignment measures it; with refine_iter=1 this *is* the refinement)
        return bary, done

    def fit(
        self,
        X: Sequence[np.ndarray],
        y: None = None,
        *,
        sample_hz: float = 100.0,
        init_barycenter: np.ndarray | None = None,
        distance_dims: int | None = None,
    ) -> DBA:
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
        low_hz = sample_hz if self.downsample_hz is None else float(self.downsample_hz)
        low = low_hz < sample_hz
        work = [_resample_rows(x, sample_hz, low_hz) for x in series] if low else series
        if init_barycenter is None:
            self.medoid_index_ = medoid_index(work, self.radius)
            n_pairs = len(work) * (len(work) - 1) // 2
            self.cells_ += n_pairs * band_cells(work[0].shape[0], work[0].shape[0], self.radius)
            bary = work[self.medoid_index_].copy()
            full_len = series[self.medoid_index_].shape[0]
        else:
            init = np.asarray(init_barycenter, dtype=float).reshape(-1, d)
            self.medoid_index_ = -1
            full_len = init.shape[0]
            bary = _resample_rows(init, sample_hz, low_hz) if low else init
        bary, done = self._iterate(work, bary, self.n_iter)
        if low and self.refine_iter > 0:
            up = _upsample(bary, low_hz, sample_hz, full_len)
            bary, more = self._iterate(series, up, self.refine_iter)
            done += more
            low = False
        self.n_iter_ = done
        # the final alignment runs at the rate of the last iteration; at the low rate the
        # barycenter and spread are then up-sampled to the input rate
        spread, dists, cost = self._final_alignment(
            work if low else series, bary, distance_dims or d
        )
        if low:
            hz = low_hz
            bary = _upsample(bary, hz, sample_hz, full_len)
            spread = _upsample(spread, hz, sample_hz, full_len)
        self.barycenter_ = bary
        self.spread_ = spread
        self.distances_ = dists
        self.cost_ = cost
        return self

    def _final_alignment(
        self, series: list[np.ndarray], bary: np.ndarray, dims: int
    ) -> tuple[np.ndarray, np.ndarray, float]:
        sums = np.zeros_like(bary)
        sumsq = np.zeros_like(bary)
        counts = np.zeros(bary.shape[0])
        dists = np.empty(len(series))
        total = 0.0
        for k, x in enumerate(series):
            path, c = dtw_path(bary, x, self.radius)
            self.cells_ += band_cells(bary.shape[0], x.shape[0], self.radius)
            _accumulate(path, x, sums, sumsq, counts, self._per_series)
            if dims == bary.shape[1]:
                sq = c
            else:
                diff = bary[path[:, 0], :dims] - x[path[:, 1], :dims]
                sq = float(np.sum(diff * diff))
            dists[k] = np.sqrt(sq / (path.shape[0] * dims))
            total += c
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
