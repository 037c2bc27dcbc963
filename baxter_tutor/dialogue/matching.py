"""Is this the motion the robot already knows under that label? (the paper's "I know this
motion", matched "with the preconditions or previous learned semantic labels").

A label alone is not enough: an expert who calls four different pieces of a circle "circle"
would otherwise get the first piece replayed for all four. A candidate (a segment of the
learned motion, or its demonstration) is the known motion when, on every joint,

- its **shape** (positions relative to its own first pose) is within tolerance of the known
  motion's along their DTW alignment (:func:`baxter_tutor.learning.metrics.dtw_rmse`, per
  joint), and
- its **start pose** (the precondition) is within tolerance of the known motion's.

The tolerance of joint ``j`` is ``max(MATCH_FLOOR, MATCH_FACTOR * sqrt(s_c[j]**2 +
s_k[j]**2))``, where ``s_c`` and ``s_k`` are the demonstrations' spread (standard deviation
around the learned motion, RMS over the segment: :func:`segment_spread`) of the candidate's and
of the known motion's segments: two executions of one motion differ by about that much. A
segment that carries no spread (a session made without the demonstrations) counts
:data:`DEFAULT_SPREAD` per joint. The constants are assumptions, stated in docs/dialogue.md.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from baxter_tutor.learning.metrics import dtw_rmse
from baxter_tutor.robot.trajectory import Trajectory

#: How many standard deviations of the difference of two executions still count as one motion.
MATCH_FACTOR = 2.0
#: Smallest tolerance (rad): below this a joint has not moved at all (the learning's own
#: "moves" threshold; encoder noise is about 1e-3 rad).
MATCH_FLOOR = 0.02
#: Spread (rad, per joint) assumed for a segment without one.
DEFAULT_SPREAD = 0.02


@dataclass(frozen=True)
class MotionMatch:
    """The outcome of :func:`match_motion`.

    ``shape_ratio`` and ``pose_ratio``: the largest, over the joints, of the shape distance
    and the start-pose distance divided by that joint's tolerance (``<= 1`` passes);
    ``joint``: the short index of the joint that decided the larger ratio.
    """

    shape_ratio: float
    pose_ratio: float
    joint: int

    @property
    def same(self) -> bool:
        return self.shape_ratio <= 1.0 and self.pose_ratio <= 1.0

    @property
    def score(self) -> float:
        """The larger ratio: smaller is a closer match."""
        return max(self.shape_ratio, self.pose_ratio)


def segment_spread(
    spread: np.ndarray, times: np.ndarray, start: float, end: float
) -> tuple[float, ...]:
    """Per-joint RMS over ``start <= t <= end`` of ``spread`` (shape ``(n_steps, n_joints)``,
    the demonstrations' standard deviation at each sample ``times`` of the learned motion):
    the spread a segment carries. The nearest sample is used for a span between samples."""
    sp = np.asarray(spread, dtype=float)
    t = np.asarray(times, dtype=float)
    mask = (t >= start - 1e-9) & (t <= end + 1e-9)
    rows = sp[mask] if mask.any() else sp[[int(np.argmin(np.abs(t - start)))]]
    return tuple(float(x) for x in np.sqrt(np.mean(rows**2, axis=0)))


def combine_spreads(
    spreads: Sequence[Sequence[float]], weights: Sequence[float]
) -> tuple[float, ...]:
    """The spread of pieces joined into one (``continue``): per joint, the RMS of their spreads
    weighted by ``weights`` (their durations)."""
    s = np.asarray(spreads, dtype=float)
    w = np.asarray(weights, dtype=float)
    w = w / w.sum() if w.sum() > 0 else np.full(len(w), 1.0 / len(w))
    return tuple(float(x) for x in np.sqrt((w[:, None] * s**2).sum(axis=0)))


def _relative(traj: Trajectory) -> Trajectory:
    return Trajectory(traj.times, traj.positions - traj.positions[0], traj.joint_names)


def match_motion(
    candidate: Trajectory,
    known: Trajectory,
    spread_candidate: Sequence[float] | None,
    spread_known: Sequence[float] | None,
) -> MotionMatch:
    """Compare ``candidate`` with ``known`` (same joints, shape ``(n, n_joints)`` each) given
    each one's spread (per joint, rad; ``None``: :data:`DEFAULT_SPREAD`)."""
    nj = candidate.n_joints
    s_c = np.full(nj, DEFAULT_SPREAD) if spread_candidate is None else np.asarray(spread_candidate)
    s_k = np.full(nj, DEFAULT_SPREAD) if spread_known is None else np.asarray(spread_known)
    tol = np.maximum(MATCH_FLOOR, MATCH_FACTOR * np.sqrt(s_c**2 + s_k**2))
    shape = np.asarray(dtw_rmse(_relative(candidate), _relative(known), per_joint=True))
    pose = np.abs(candidate.positions[0] - known.select(list(candidate.joint_names)).positions[0])
    shape_r, pose_r = shape / tol, pose / tol
    worst = shape_r if shape_r.max() >= pose_r.max() else pose_r
    return MotionMatch(
        shape_ratio=float(shape_r.max()),
        pose_ratio=float(pose_r.max()),
        joint=int(np.argmax(worst)),
    )


def check_spread(spread: Sequence[float] | None, n_joints: int) -> str | None:
    """Why a segment's ``spread`` cannot be used (wrong length, negative or not finite), or
    ``None`` when it can (or is absent)."""
    if spread is None:
        return None
    values = list(spread)
    if len(values) != n_joints:
        return f"spread has {len(values)} values for {n_joints} joints"
    if not all(isinstance(v, int | float) and math.isfinite(v) and v >= 0 for v in values):
        return "spread values must be finite numbers >= 0"
    return None


__all__ = [
    "DEFAULT_SPREAD",
    "MATCH_FACTOR",
    "MATCH_FLOOR",
    "MotionMatch",
    "check_spread",
    "combine_spreads",
    "match_motion",
    "segment_spread",
]
