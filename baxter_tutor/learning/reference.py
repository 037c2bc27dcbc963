"""tslearn's DBA as a reference averaging (``learn --averaging tslearn``).

Our DBA (``dba.py``) is fast and votes one demonstration per sample; a user who wants to see
what the textbook algorithm makes of the same demonstrations can ask for
``tslearn.barycenters.dtw_barycenter_averaging`` instead (docs/learning.md, "Reference
averaging"). It runs on the same series (positions and weighted velocities) at the same
down-sampled rate as our iterations (25 Hz: tslearn keeps dense T x T matrices, 36 MB for
four 30 s demonstrations there, 580 MB at 100 Hz), from tslearn's own start (the Euclidean
mean of the series resampled to the longest one), with the same band and iteration budget;
the result is up-sampled to 100 Hz. The spread and the distances come from one alignment of
every demonstration to it at 100 Hz, as for our DBA, so everything downstream (segments,
projection, dialogue) is computed the same way.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from baxter_tutor.learning.dtw import dtw_path
from baxter_tutor.robot.joints import CONTROL_HZ


@dataclass
class ReferenceAverage:
    """What the pipeline reads from an averaging: the fitted attributes of :class:`DBA`.

    ``barycenter_`` and ``spread_`` shape ``(T, d)`` at 100 Hz, ``distances_`` ``(n,)``
    (DTW RMSE over the first ``distance_dims`` columns), ``medoid_index_`` -1 (no medoid
    start), ``n_iter_`` the iteration budget given to tslearn.
    """

    barycenter_: np.ndarray
    spread_: np.ndarray
    distances_: np.ndarray
    medoid_index_: int
    n_iter_: int


def _resample(x: np.ndarray, src_hz: float, dst_hz: float, n_out: int | None = None) -> np.ndarray:
    t_src = np.arange(x.shape[0]) / src_hz
    m = n_out if n_out is not None else int(np.floor((x.shape[0] - 1) / src_hz * dst_hz)) + 1
    t_dst = np.arange(m) / dst_hz
    return np.column_stack([np.interp(t_dst, t_src, x[:, k]) for k in range(x.shape[1])])


def tslearn_dba(
    model: object, series: Sequence[np.ndarray], distance_dims: int, *, rate: float = 25.0
) -> ReferenceAverage:
    """tslearn's DBA of ``series`` (arrays ``(T_k, d)`` at 100 Hz) with the band, tolerance
    and iteration count of ``model`` (a :class:`~baxter_tutor.learning.dba.DBA`)."""
    import warnings

    with warnings.catch_warnings():  # tslearn warns on import that h5py is missing
        warnings.simplefilter("ignore", UserWarning)
        from tslearn.barycenters import dtw_barycenter_averaging
        from tslearn.utils import to_time_series_dataset

    radius = getattr(model, "radius", 0.1)
    n_iter = int(getattr(model, "n_iter", 30))
    tol = float(getattr(model, "tol", 1e-5))
    low = [_resample(np.asarray(x, dtype=float), CONTROL_HZ, rate) for x in series]
    longest = max(x.shape[0] for x in low)
    params = {} if radius is None else {"sakoe_chiba_radius": int(np.ceil(radius * longest))}
    bary_low = dtw_barycenter_averaging(
        to_time_series_dataset(low), max_iter=n_iter, tol=tol, metric_params=params
    )
    n_full = int(round((bary_low.shape[0] - 1) / rate * CONTROL_HZ)) + 1
    bary = _resample(np.asarray(bary_low, dtype=float), rate, CONTROL_HZ, n_full)
    sums = np.zeros_like(bary)
    sumsq = np.zeros_like(bary)
    dists = np.empty(len(series))
    for k, x in enumerate(series):
        path, _ = dtw_path(bary, np.asarray(x, dtype=float), radius)
        idx, xs = path[:, 0], np.asarray(x, dtype=float)[path[:, 1]]
        cnt = np.bincount(idx, minlength=bary.shape[0]).astype(float)[:, None]
        first = np.column_stack(
            [np.bincount(idx, xs[:, c], bary.shape[0]) for c in range(xs.shape[1])]
        )
        sq = np.column_stack(
            [np.bincount(idx, xs[:, c] ** 2, bary.shape[0]) for c in range(xs.shape[1])]
        )
        sums += first / cnt
        sumsq += sq / cnt
        diff = bary[idx, :distance_dims] - xs[:, :distance_dims]
        dists[k] = float(np.sqrt(np.mean(diff * diff)))
    avg = sums / len(series)
    spread = np.sqrt(np.maximum(sumsq / len(series) - avg**2, 0.0))
    return ReferenceAverage(bary, spread, dists, -1, n_iter)
