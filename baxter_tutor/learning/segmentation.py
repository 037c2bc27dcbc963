"""Segmentation of a motion into subtasks at the changes of its action-primitive class vector.

Per sample the class vector over the joints (``primitives.py``); neighbouring samples with
equal vectors form a segment; *chatter* (a segment shorter than ``min_duration``, default
0.2 s) is merged into a neighbour; the boundaries left are the change points, where the robot
asks its questions.

Chatter rule (docs/learning.md): repeatedly take the shortest segment under ``min_duration``
(earliest on ties) and merge it into the neighbour whose class vector differs from it in the
fewest joints; on a tie, into the longer neighbour (the earlier one if equally long). When
that makes two neighbours equal, they merge too. A segment at either end has one neighbour.

Velocity estimate: recordings are first put on a uniform 100 Hz grid (linear interpolation),
then differentiated with a Savitzky-Golay first-derivative filter (a least-squares line over
``velocity_window`` s, 11 samples at 100 Hz; for the first derivative orders 1 and 2 give the
same filter). It divides the encoder noise in the velocity by about 7 relative to central
differences while a step in velocity still shows within half a window (0.05 s).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from baxter_tutor.learning.describe import describe
from baxter_tutor.learning.primitives import ActionPrimitives
from baxter_tutor.robot.joints import CONTROL_HZ
from baxter_tutor.robot.trajectory import Trajectory

#: Default minimum segment duration (s).
MIN_DURATION = 0.2
#: Default velocity window (s).
VELOCITY_WINDOW = 0.11


@dataclass(frozen=True)
class Segment:
    """One subtask of a motion.

    ``start``/``end`` are times (s) on the segmented trajectory's clock (for a learned motion,
    learned-motion time, starting at 0); ``classes`` one of 1/2/3 per joint in
    ``joint_names``; ``displacement`` the net change (rad) of each joint over the segment.
    """

    index: int
    start: float
    end: float
    classes: tuple[int, ...]
    joint_names: tuple[str, ...]
    displacement: tuple[float, ...]
    description: str

    @property
    def duration(self) -> float:
        return self.end - self.start

    @property
    def moving(self) -> tuple[str, ...]:
        """Names of the joints that move (class 1 or 3) in this segment."""
        return tuple(n for n, c in zip(self.joint_names, self.classes, strict=True) if c != 2)

    def to_json(self) -> dict[str, object]:
        """The object ``segment --json`` prints and ``learn --segments`` writes (docs/cli.md)."""
        return {
            "index": self.index,
            "start": round(self.start, 4),
            "end": round(self.end, 4),
            "joints": list(self.joint_names),
            "classes": list(self.classes),
            "displacement": [round(d, 5) for d in self.displacement],
            "description": self.description,
        }


def uniform(traj: Trajectory, hz: float = CONTROL_HZ) -> Trajectory:
    """``traj`` on a uniform ``hz`` grid from its first sample (unchanged if it already is)."""
    dt = np.diff(traj.times)
    if traj.n_steps >= 2 and np.allclose(dt, 1.0 / hz, rtol=0, atol=1e-9):
        return traj
    return traj.resample(hz)


def estimate_velocity(
    positions: np.ndarray, hz: float = CONTROL_HZ, window: float = VELOCITY_WINDOW
) -> np.ndarray:
    """Savitzky-Golay first derivative of uniformly sampled ``positions`` (n, J), shape (n, J).

    The ends, where the window does not fit, use the window truncated to the available side
    (still a least-squares slope). ``window`` in seconds; at least 3 samples.
    """
    x = np.asarray(positions, dtype=float)
    if x.ndim == 1:
        x = x.reshape(-1, 1)
    n = x.shape[0]
    h = max(1, int(window * hz / 2 + 1e-9))
    if n < 2:
        return np.zeros_like(x)
    if n < 2 * h + 1:
        return np.gradient(x, 1.0 / hz, axis=0)
    k = np.arange(-h, h + 1, dtype=float)
    w = k / (k @ k) * hz
    out = np.empty_like(x)
    # interior: correlation with the slope kernel
    for j in range(x.shape[1]):
        out[h : n - h, j] = np.correlate(x[:, j], w, mode="valid")
    # ends: least-squares slope over the truncated window
    for i in list(range(h)) + list(range(n - h, n)):
        lo, hi = max(0, i - h), min(n, i + h + 1)
        t = np.arange(lo, hi, dtype=float)
        t -= t.mean()
        out[i] = (t @ (x[lo:hi] - x[lo:hi].mean(axis=0))) / (t @ t) * hz
    return out


def _runs(classes: np.ndarray) -> tuple[list[int], list[tuple[int, ...]]]:
    """Start indices and class vectors of maximal runs of equal rows of ``classes`` (n, J)."""
    change = np.any(classes[1:] != classes[:-1], axis=1)
    starts = [0, *(np.flatnonzero(change) + 1).tolist()]
    return starts, [tuple(int(c) for c in classes[s]) for s in starts]


def merge_chatter(
    starts: list[int], vectors: list[tuple[int, ...]], n: int, min_len: int
) -> tuple[list[int], list[tuple[int, ...]]]:
    """Apply the chatter rule to runs given by ``starts`` (sample indices) over ``n`` samples.

    Returns the new ``starts`` and ``vectors``; no run is shorter than ``min_len`` samples
    unless it is the only one.
    """
    starts = list(starts)
    vecs = list(vectors)

    def lengths() -> np.ndarray:
        return np.diff(np.asarray([*starts, n]))

    while len(starts) > 1:
        lens = lengths()
        k = int(np.argmin(lens))
        if lens[k] >= min_len:
            break
        cands = [c for c in (k - 1, k + 1) if 0 <= c < len(starts)]

        def key(c: int, k: int = k, lens: np.ndarray = lens) -> tuple[int, int, int]:
            diff = sum(a != b for a, b in zip(vecs[c], vecs[k], strict=True))
            return (diff, -int(lens[c]), c)

        target = min(cands, key=key)
        # merge run k into target (target keeps its vector)
        if target == k - 1:
            del starts[k], vecs[k]
            k = target
        else:
            starts[target] = starts[k]
            del starts[k], vecs[k]
            k = target - 1
        # neighbours that became equal merge as well
        if k + 1 < len(starts) and vecs[k + 1] == vecs[k]:
            del starts[k + 1], vecs[k + 1]
        if k - 1 >= 0 and vecs[k - 1] == vecs[k]:
            del starts[k], vecs[k]
    return starts, vecs


def reclassify(
    starts: list[int],
    vectors: list[tuple[int, ...]],
    classes: np.ndarray,
    positions: np.ndarray,
    primitives: ActionPrimitives,
    hz: float = CONTROL_HZ,
) -> tuple[list[int], list[tuple[int, ...]]]:
    """Class vectors of segments from their own samples and displacement; then equal
    neighbours merge (repeated until nothing changes).

    Per joint, a segment's class is the class most of its samples have (ties keep the current
    one: a merge never overturns a tie). Then a joint called stationary whose mean velocity
    over the segment (net displacement / duration, from ``positions`` (n, J)) is outside the
    stationary band (:meth:`ActionPrimitives.stationary_band`: the eta rule applied to that
    mean) takes the class of its sign, even for a joint without a moving cluster: no segment
    is "still" in a joint that moved. ``classes`` (n, J) per sample.
    """
    starts = list(starts)
    vecs = list(vectors)
    n = classes.shape[0]
    mu, band = primitives.stationary_mean_, primitives.stationary_band()
    for _ in range(len(starts) + 1):
        ends = [*starts[1:], n]
        new = []
        for s, e, v in zip(starts, ends, vecs, strict=True):
            block = classes[s:e]
            counts = np.stack([(block == c).sum(axis=0) for c in (1, 2, 3)])  # (3, J)
            cur = np.asarray(v) - 1
            best = counts.argmax(axis=0)
            keep_cur = counts[cur, np.arange(len(v))] == counts.max(axis=0)
            out = np.where(keep_cur, cur, best) + 1
            last = min(e, n - 1)
            mean_v = (positions[last] - positions[s]) / max(last - s, 1) * hz
            off = mean_v - mu
            mean_cls = np.where(off > band, 1, np.where(off < -band, 3, 2))
            out = np.where((out == 2) & (mean_cls != 2), mean_cls, out)
            new.append(tuple(int(c) for c in out))
        merged_s, merged_v = [starts[0]], [new[0]]
        for s, v in zip(starts[1:], new[1:], strict=True):
            if v == merged_v[-1]:
                continue
            merged_s.append(s)
            merged_v.append(v)
        if merged_s == starts and merged_v == vecs:
            break
        starts, vecs = merged_s, merged_v
    return starts, vecs


def classify(
    traj: Trajectory,
    *,
    primitives: ActionPrimitives | None = None,
    velocity_window: float = VELOCITY_WINDOW,
    velocities: np.ndarray | None = None,
) -> tuple[Trajectory, np.ndarray, ActionPrimitives, np.ndarray]:
    """Per-sample classes of ``traj`` (all its joints) on a uniform 100 Hz grid.

    Returns ``(uniform trajectory, classes (n, J), fitted primitives, velocities (n, J))``.
    ``primitives`` is fitted on this motion's velocities unless it is already fitted.
    ``velocities`` (n, J) on the uniform grid replace the Savitzky-Golay estimate (the
    learned motion carries its own, see ``pipeline.py``).
    """
    u = uniform(traj)
    if velocities is None:
        V = estimate_velocity(u.positions, CONTROL_HZ, velocity_window)
    else:
        V = np.asarray(velocities, dtype=float)
        if V.shape != u.positions.shape:
            raise ValueError(f"velocities have shape {V.shape}, expected {u.positions.shape}")
    prim = primitives if primitives is not None else ActionPrimitives()
    if not hasattr(prim, "means_"):
        prim.fit(V)
    return u, prim.predict(V), prim, V


def segment_trajectory(
    traj: Trajectory,
    *,
    primitives: ActionPrimitives | None = None,
    min_duration: float = MIN_DURATION,
    joints: Sequence[str] | None = None,
    velocity_window: float = VELOCITY_WINDOW,
    velocities: np.ndarray | None = None,
) -> list[Segment]:
    """Segments of ``traj`` over ``joints`` (default: all of its joints), in time order.

    ``primitives``: an :class:`ActionPrimitives` (fitted or not) to use instead of one fitted
    on this motion. ``velocities``: shape ``(n_steps, J)`` for ``traj`` on its uniform 100 Hz
    grid (all of ``traj``'s joints; ``joints`` selects from them), instead of the
    Savitzky-Golay estimate. Times are ``traj``'s own; the last segment ends at ``traj.end``.
    """
    sel = traj.select(list(joints)) if joints is not None else traj
    if sel.n_steps < 2:
        raise ValueError("cannot segment a trajectory of fewer than 2 samples")
    vel = None
    if velocities is not None:
        vel = np.asarray(velocities, dtype=float)
        if joints is not None:
            vel = vel[:, [traj.joint_names.index(j) for j in sel.joint_names]]
    u, classes, prim, V = classify(
        sel, primitives=primitives, velocity_window=velocity_window, velocities=vel
    )
    n = u.n_steps
    starts, vecs = _runs(classes)
    min_len = max(1, int(round(min_duration * CONTROL_HZ)))
    starts, vecs = merge_chatter(starts, vecs, n, min_len)
    starts, vecs = reclassify(starts, vecs, classes, u.positions, prim)
    segs = []
    ends = [*starts[1:], n - 1]
    for idx, (s, e, v) in enumerate(zip(starts, ends, vecs, strict=True)):
        disp = u.positions[e] - u.positions[s]
        t_end = float(u.times[e]) if idx < len(starts) - 1 else sel.end
        segs.append(
            Segment(
                index=idx,
                start=float(u.times[s]),
                end=t_end,
                classes=v,
                joint_names=u.joint_names,
                displacement=tuple(float(d) for d in disp),
                description=describe(v, u.joint_names),
            )
        )
    return segs


def change_points(segments: Sequence[Segment]) -> np.ndarray:
    """Boundary times between consecutive segments, shape ``(len(segments) - 1,)``."""
    return np.asarray([s.start for s in segments[1:]], dtype=float)


def unique_classes(segments: Sequence[Segment]) -> list[tuple[int, ...]]:
    """The distinct class vectors among ``segments``, in order of first appearance."""
    seen: dict[tuple[int, ...], None] = {}
    for s in segments:
        seen.setdefault(s.classes, None)
    return list(seen)
