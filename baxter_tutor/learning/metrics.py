"""The DTW-aligned error of a trajectory against another (docs/metrics.md).

The time-normalised RMSE is :meth:`baxter_tutor.robot.trajectory.Trajectory.rmse`; this one
needs DTW, so it lives with the learning code rather than on the trajectory itself.
"""

from __future__ import annotations

import numpy as np

from baxter_tutor.learning.dtw import dtw_path
from baxter_tutor.robot.trajectory import Trajectory


def dtw_rmse(
    a: Trajectory, b: Trajectory, *, per_joint: bool = False, radius: float | None = None
) -> float | np.ndarray:
    """RMSE (rad) of ``a`` against ``b`` along their DTW alignment, over their shared joints.

    DTW uses the squared Euclidean distance over the shared joints; the RMSE averages over the
    pairs on the warping path, so it measures the shape more than the timing. ``radius`` is an
    optional Sakoe-Chiba band as a fraction of the longer length. Returns a float, or an
    array shape ``(n_shared,)`` with ``per_joint=True``.
    """
    a_full, b_full = a.common_positions(b)
    path, _ = dtw_path(a_full, b_full, radius=radius)
    sq = (a_full[path[:, 0]] - b_full[path[:, 1]]) ** 2
    return np.sqrt(sq.mean(axis=0)) if per_joint else float(np.sqrt(sq.mean()))
