"""Segmentation of a motion into subtasks at the changes of its action-primitive class vector.

The core is the paper's (section 3.1.1, ``primitives.py``): per joint and sample, a class in
{1 rising, 2 still, 3 falling} from k-means Gaussians and the noise threshold eta; the
subtasks are the runs of equal class vectors. Around it, per joint, the rules below turn
those per-sample classes into *runs* (one per control input) before the joints are combined.
Each was added for a measured failure (``docs/learning.md``, "Segmentation"):

1. **Velocity with a fixed noise level.** The velocity is the Savitzky-Golay first derivative
   (a least-squares line) over a window chosen per joint from the recording's own position
   noise (:func:`velocity_windows`): the shortest window (0.11 s) unless the noise would put
   more than :data:`VELOCITY_NOISE` rad/s into the velocity, then longer (at most
   :data:`MAX_VELOCITY_WINDOW`). With a fixed window, sensor noise of 0.002 rad gives 0.019
   rad/s of velocity noise, the still band grows with it and slow real motion (0.03-0.08
   rad/s) comes and goes with the noise level.
2. **Runs that move the joint.** A run of moving samples counts only if it moves the joint by
   at least :data:`RUN_EXCURSION` (0.025 rad, the hand labels' own rule; measured by
   :func:`run_excursion` on positions smoothed over 0.11 s), and a joint moves at all only
   if one of its runs moves it by :data:`MIN_EXCURSION` (0.03 rad); otherwise it is still in
   every segment. This is the decision "does this joint move", replacing Ashman's D between
   clusters (docs/learning.md gives the margin measured on the real recordings and their
   jittered copies).
3. **Where an input ends.** A lagged or acceleration-limited arm keeps moving after the
   stick is released, and the velocity reaches the noise only a few time constants later.
   An input that stops (not one that reverses) ends at the half maximum of its final decline
   (:data:`END_FRACTION` of the largest speed in its last 0.8 s): a
   first-order lag is half way down 0.7 time constants after a step release, and an
   acceleration-limited brake half way through its braking.
4. **Where an input starts**: from the first moving sample back down the rising flank while
   the speed keeps falling and is above one standard deviation of the stationary Gaussian
   (at most 0.3 s): where the velocity leaves the noise, not where it crosses the band.
5. **Holds and reversals.** A still gap shorter than ``min_duration`` between two runs of
   the same direction is part of the input (a hesitation); between runs of opposite
   directions it is a reversal, split where the speed is least. A wave or a circle thus
   gives one run per half-cycle.
6. **Joints combined.** Every joint's run edges are collected; edges less than
   ``min_duration`` apart (greedily from the earliest) become one boundary at their mean,
   since two joints of one input never start at exactly the same sample; a whole input of
   one joint shorter than that gives two boundaries ``min_duration`` apart around it. Each
   segment's class for a joint is the class most of its samples have; equal neighbours
   merge.

:func:`merge_pieces` then gives the segments a dialogue asks about (for a learned motion).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from baxter_tutor.learning.describe import describe
from baxter_tutor.learning.primitives import STATIONARY, ActionPrimitives
from baxter_tutor.robot.joints import CONTROL_HZ
from baxter_tutor.robot.trajectory import Trajectory

#: Default minimum segment duration (s).
MIN_DURATION = 0.2
#: Shortest (and default) velocity window (s).
VELOCITY_WINDOW = 0.11
#: Longest velocity window (s) the noise may ask for.
MAX_VELOCITY_WINDOW = 0.25
#: Largest standard deviation (rad/s) of the velocity noise the window aims for.
VELOCITY_NOISE = 0.005
#: A joint moves only if one of its runs moves it by at least this much (rad).
MIN_EXCURSION = 0.03
#: A run of moving samples must move its joint by at least this much (rad).
RUN_EXCURSION = 0.025
#: A piece shorter than this many minimum durations that moves a strict subset of a
#: neighbour's joints, the same way, is that neighbour's staggered start or end
#: (:func:`merge_pieces`; measured in docs/learning.md, "Questions per session").
STAGGER_PIECES = 2
#: In the pieces a dialogue asks about, a joint that moves less than this fraction of the
#: largest move of the two pieces around a boundary does not make that boundary.
DOMINANCE = 0.2
#: An input that stops ends where its speed has fallen to this fraction of its last peak.
END_FRACTION = 0.5
#: How far back (s) an input's start may be moved down its rising flank.
MAX_START_SHIFT = 0.3
#: The window (s) over which an input's last peak speed is taken.
END_PEAK_WINDOW = 0.8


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
    positions: np.ndarray,
    hz: float = CONTROL_HZ,
    window: float | Sequence[float] | np.ndarray = VELOCITY_WINDOW,
) -> np.ndarray:
    """Savitzky-Golay first derivative of uniformly sampled ``positions`` (n, J), shape (n, J).

    ``window`` in seconds, one for all joints or one per joint; at least 3 samples. The ends,
    where the window does not fit, use the window truncated to the available side (still a
    least-squares slope).
    """
    x = np.asarray(positions, dtype=float)
    if x.ndim == 1:
        x = x.reshape(-1, 1)
    n, n_j = x.shape
    wins = np.broadcast_to(np.asarray(window, dtype=float), (n_j,))
    out = np.empty_like(x)
    for w in np.unique(wins):
        cols = np.flatnonzero(wins == w)
        out[:, cols] = _sg_slope(x[:, cols], hz, float(w))
    return out


def _sg_slope(x: np.ndarray, hz: float, window: float) -> np.ndarray:
    n = x.shape[0]
    h = max(1, int(window * hz / 2 + 1e-9))
    if n < 2:
        return np.zeros_like(x)
    if n < 2 * h + 1:
        return np.gradient(x, 1.0 / hz, axis=0)
    k = np.arange(-h, h + 1, dtype=float)
    w = k / (k @ k) * hz
    out = np.empty_like(x)
    for j in range(x.shape[1]):
        out[h : n - h, j] = np.correlate(x[:, j], w, mode="valid")
    for i in list(range(h)) + list(range(n - h, n)):
        lo, hi = max(0, i - h), min(n, i + h + 1)
        t = np.arange(lo, hi, dtype=float)
        t -= t.mean()
        out[i] = (t @ (x[lo:hi] - x[lo:hi].mean(axis=0))) / (t @ t) * hz
    return out


def position_noise(traj: Trajectory) -> tuple[np.ndarray, float]:
    """Robust standard deviation (rad) of each joint's sensor noise, shape ``(J,)``, and the
    sample rate (Hz) it refers to.

    A sample's residual from the line through its two neighbours, scaled to the sd of white
    noise, ``1.4826 * MAD`` (smooth motion leaves next to nothing at these rates). Read twice,
    and the larger taken: each reading can only miss noise, never invent it. On the
    recording's own samples at their own times, a recorder that writes each value twice
    (ysl208, 200 Hz) gives zero residuals; on the 100 Hz grid, interpolating between
    unevenly timed samples averages neighbours (0.6 of the true noise of a time-warped
    copy, while the velocity's slope over 0.1-0.25 s still sees all of it; docs/learning.md,
    "Stability"). Recordings slower than 90 Hz are read on their own samples only, at their
    own rate (interpolated samples add no noise of their own).
    """
    dt = np.diff(traj.times)
    rate = 1.0 / float(np.median(dt)) if dt.size else CONTROL_HZ
    if traj.n_steps < 5:
        return np.zeros(traj.n_joints), min(rate, CONTROL_HZ)
    sd = _line_residual_sd(traj.times, traj.positions)
    if rate >= 90.0:
        u = uniform(traj)
        sd = np.maximum(sd, _line_residual_sd(u.times, u.positions))
    return sd, min(rate, CONTROL_HZ)


def _line_residual_sd(t: np.ndarray, q: np.ndarray) -> np.ndarray:
    """``1.4826 * MAD`` of each sample's residual from the line through its neighbours
    (times ``t`` (n,), positions ``q`` (n, J)), scaled so white noise of sd s gives s."""
    span = t[2:] - t[:-2]
    ok = span > 0
    a = ((t[2:] - t[1:-1])[ok] / span[ok])[:, None]
    mid = q[1:-1][ok]
    resid = (mid - (a * q[:-2][ok] + (1.0 - a) * q[2:][ok])) / np.sqrt(1.0 + a**2 + (1.0 - a) ** 2)
    if resid.shape[0] == 0:
        return np.zeros(q.shape[1])
    return 1.4826 * np.median(np.abs(resid - np.median(resid, axis=0)), axis=0)


def velocity_windows(traj: Trajectory, target: float = VELOCITY_NOISE) -> np.ndarray:
    """Per joint, the velocity window (s), shape ``(J,)``: :data:`VELOCITY_WINDOW` unless the
    position noise would put more than ``target`` rad/s of noise into the slope, then the
    shortest window that does not (at most :data:`MAX_VELOCITY_WINDOW`).

    The least-squares slope over ``m`` samples at rate ``r`` of white noise of sd ``s`` has
    sd ``s r sqrt(12 / (m^3 - m))``.
    """
    sd, rate = position_noise(traj)
    m = np.cbrt(12.0 * (sd * rate / target) ** 2)  # m^3 - m ~ m^3 for these sizes
    return np.clip(m / rate, VELOCITY_WINDOW, MAX_VELOCITY_WINDOW)


def _runs_1d(c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Starts, ends (exclusive) and values of the runs of equal entries of 1-D ``c``."""
    change = np.flatnonzero(c[1:] != c[:-1]) + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [c.size]])
    return starts, ends, c[starts]


def run_excursion(
    q_smooth: np.ndarray,
    v: np.ndarray,
    start: int,
    stop: int,
    sign: float,
    reach: int,
    half: int = 5,
) -> float:
    """How far (rad) a run of samples ``start .. stop - 1`` moving in direction ``sign``
    moves its joint: the net change of the smoothed positions ``q_smooth`` (a moving average
    over ``2 half + 1`` samples) over the run widened by ``half`` samples on each side (the
    average's own blur), then one sample at a time for as long as the velocity ``v`` keeps
    the run's sign (at most ``reach`` samples from the run). Measured this way it does not
    depend on where the still band cuts the run's flanks, which sensor noise moves."""
    return float(
        run_excursions(
            q_smooth, v, np.array([start]), np.array([stop]), np.array([sign]), reach, half
        )[0]
    )


def run_excursions(
    q_smooth: np.ndarray,
    v: np.ndarray,
    starts: np.ndarray,
    stops: np.ndarray,
    signs: np.ndarray,
    reach: int,
    half: int = 5,
    breaks: dict[float, tuple[np.ndarray, np.ndarray]] | None = None,
) -> np.ndarray:
    """:func:`run_excursion` of many runs of one joint at once: ``starts``, ``stops`` and
    ``signs`` shape ``(r,)``; returns shape ``(r,)``. Where a run's widening stops is the
    nearest sample beyond it whose velocity does not keep the sign, read from running
    extrema of those samples' indices (:func:`sign_breaks` of ``v``; pass them as
    ``breaks`` when ``v`` is the same for many calls) instead of a walk per run."""
    breaks = sign_breaks(v) if breaks is None else breaks
    n = q_smooth.size
    starts = np.asarray(starts, dtype=np.int64)
    stops = np.asarray(stops, dtype=np.int64)
    signs = np.asarray(signs, dtype=float)
    lo = np.maximum(0, starts - half)
    hi = np.minimum(stops - 1 + half, n - 1)
    lo_min = np.maximum(0, starts - reach)
    hi_max = np.minimum(n - 1, stops + reach)
    for sign in np.unique(signs):
        m = signs == sign
        last, first = breaks[float(sign)]
        lo0, hi0 = lo[m], hi[m]
        wider = lo0 > lo_min[m]
        lo[m] = np.where(wider, np.maximum(lo_min[m], last[np.maximum(lo0 - 1, 0)] + 1), lo0)
        wider = hi0 < hi_max[m]
        hi[m] = np.where(wider, np.minimum(hi_max[m], first[np.minimum(hi0 + 1, n - 1)] - 1), hi0)
    return np.abs(q_smooth[hi] - q_smooth[lo])


def sign_breaks(v: np.ndarray) -> dict[float, tuple[np.ndarray, np.ndarray]]:
    """For each direction (+1.0, -1.0), the samples of ``v`` (n,) that do not keep it, as
    running extrema of their indices: ``last[i]``, the last such sample at or before ``i``
    (-1 if none), and ``first[i]``, the first at or after ``i`` (n if none); shapes ``(n,)``."""
    n = v.size
    idx = np.arange(n)
    out = {}
    for sign in (1.0, -1.0):
        brk = ~(sign * v > 0)
        last = np.maximum.accumulate(np.where(brk, idx, -1))
        first = np.minimum.accumulate(np.where(brk, idx, n)[::-1])[::-1]
        out[sign] = (last, first)
    return out


def _drop_small(
    c: np.ndarray,
    q_smooth: np.ndarray,
    v: np.ndarray,
    min_excursion: float,
    reach: int,
    breaks: dict[float, tuple[np.ndarray, np.ndarray]] | None = None,
) -> None:
    """Runs of moving samples that move their joint less than ``min_excursion``
    (:func:`run_excursion`) become still (in place)."""
    starts, ends, vals = _runs_1d(c)
    moving = vals != STATIONARY
    if not np.any(moving):
        return
    s, e = starts[moving], ends[moving]
    sg = np.where(vals[moving] == 1, 1.0, -1.0)
    exc = run_excursions(q_smooth, v, s, e, sg, reach, breaks=breaks)
    for a, b in zip(s[exc < min_excursion], e[exc < min_excursion], strict=True):
        c[a:b] = STATIONARY


def _bridge(c: np.ndarray, v: np.ndarray, min_len: int) -> bool:
    """Still gaps shorter than ``min_len`` between two moving runs (in place): filled when
    both runs go the same way, split where the speed is least when they reverse. Returns
    whether anything changed."""
    starts, ends, vals = _runs_1d(c)
    changed = False
    for i in range(1, len(starts) - 1):
        s, e = starts[i], ends[i]
        if vals[i] != STATIONARY or e - s >= min_len:
            continue
        left, right = vals[i - 1], vals[i + 1]
        if left == STATIONARY or right == STATIONARY:
            continue
        if left == right:
            c[s:e] = left
        else:
            k = s + int(np.argmin(np.abs(v[s:e])))
            c[s:k] = left
            c[k:e] = right
        changed = True
    return changed


def _refine_edges(
    c: np.ndarray, v: np.ndarray, noise: float, end_fraction: float, hz: float
) -> None:
    """Ends of runs that stop moved back to the half maximum of their final decline, starts
    of runs that begin from rest moved back down their rising flank (in place; rules 3 and 4
    of the module docstring)."""
    peak_len = max(1, int(round(END_PEAK_WINDOW * hz)))
    back = max(0, int(round(MAX_START_SHIFT * hz)))
    n = c.size
    for s, e, k in zip(*_runs_1d(c.copy()), strict=True):
        if k == STATIONARY:
            continue
        sign = 1.0 if k == 1 else -1.0
        if e < n and c[e] == STATIONARY:
            speed = sign * v[s:e]
            level = speed[max(0, speed.size - peak_len) :].max()
            above = np.flatnonzero(speed >= end_fraction * level)
            if above.size:
                c[s + above[-1] + 1 : e] = STATIONARY
        if s > 0 and c[s - 1] == STATIONARY:
            i = s
            while (
                i > 0
                and i > s - back
                and c[i - 1] == STATIONARY
                and noise < sign * v[i - 1] < sign * v[i]
            ):
                i -= 1
            c[i:s] = k


def smooth_positions(q: np.ndarray, k: int = 11) -> np.ndarray:
    """``q`` (n,) averaged over ``k`` samples (the ends repeated), shape ``(n,)``."""
    return np.convolve(np.pad(q, (k // 2, k - 1 - k // 2), mode="edge"), np.ones(k) / k, "valid")


def joint_runs(
    classes: np.ndarray,
    velocity: np.ndarray,
    positions: np.ndarray,
    *,
    noise: float,
    min_len: int,
    min_excursion: float = MIN_EXCURSION,
    joint_excursion: float = 0.0,
    end_fraction: float = END_FRACTION,
    hz: float = CONTROL_HZ,
) -> np.ndarray:
    """One joint's per-sample classes (n,) turned into its input runs, shape ``(n,)``.

    ``velocity`` (n,) relative to the stationary mean, ``positions`` (n,), ``noise`` the
    stationary standard deviation (rad/s), ``min_len`` the minimum duration in samples.
    Rules 2-5 of the module docstring: runs that do not move the joint become still, edges
    are placed, then short gaps are bridged (repeated until nothing changes).
    """
    c = np.asarray(classes, dtype=np.int8).copy()
    k = min(11, positions.size)
    q_smooth = smooth_positions(positions, k)
    reach = int(round(MAX_START_SHIFT * hz))
    breaks = sign_breaks(velocity)  # the same velocity for every excursion below
    _drop_small(c, q_smooth, velocity, min_excursion, reach, breaks)
    _refine_edges(c, velocity, noise, end_fraction, hz)
    for _ in range(c.size):
        changed = _bridge(c, velocity, min_len)
        before = c.copy()
        _drop_small(c, q_smooth, velocity, min_excursion, reach, breaks)
        if not changed and np.array_equal(before, c):
            break
    if joint_excursion > min_excursion:
        starts, ends, vals = _runs_1d(c)
        moving = vals != STATIONARY
        big = run_excursions(
            q_smooth,
            velocity,
            starts[moving],
            ends[moving],
            np.where(vals[moving] == 1, 1.0, -1.0),
            reach,
            breaks=breaks,
        )
        if big.size == 0 or big.max() < joint_excursion:
            c[:] = STATIONARY
    return c


def all_joint_runs(
    u: Trajectory,
    classes: np.ndarray,
    prim: ActionPrimitives,
    velocities: np.ndarray,
    *,
    min_len: int,
    min_excursion: float = MIN_EXCURSION,
    joint_excursion: float = 0.0,
    end_fraction: float = END_FRACTION,
) -> np.ndarray:
    """:func:`joint_runs` of every joint: ``classes`` and ``velocities`` (n, J) from
    :func:`classify` on ``u``'s grid, ``prim`` its fitted primitives; shape ``(n, J)``."""
    runs = np.empty_like(classes)
    for j in range(classes.shape[1]):
        runs[:, j] = joint_runs(
            classes[:, j],
            velocities[:, j] - prim.stationary_mean_[j],
            u.positions[:, j],
            noise=float(prim.stationary_std_[j]),
            min_len=min_len,
            min_excursion=min_excursion,
            joint_excursion=joint_excursion,
            end_fraction=end_fraction,
        )
    return runs


def combine_joints(runs: np.ndarray, min_len: int) -> tuple[list[int], list[tuple[int, ...]]]:
    """Segment starts (sample indices) and class vectors from per-joint runs ``(n, J)``.

    Rule 6: the edges of all joints, grouped greedily from the earliest so that a group spans
    less than ``min_len`` samples, give one boundary each at their mean; a group that holds
    a whole input of one joint (both edges of a moving run shorter than ``min_len``) gives
    two, ``min_len`` apart around it, so that a short input stays a segment of the minimum
    duration. A segment's class for a joint is the class most of its samples have; equal
    neighbours merge.
    """
    n, n_j = runs.shape
    pos: list[int] = []
    left: list[int] = []  # the run ending at the edge (global id)
    right: list[int] = []  # the run starting there
    moving_run: list[bool] = []
    for j in range(n_j):
        starts_j, _, vals_j = _runs_1d(runs[:, j])
        base = len(moving_run)
        moving_run.extend(bool(v != STATIONARY) for v in vals_j)
        for r in range(1, starts_j.size):
            pos.append(int(starts_j[r]))
            left.append(base + r - 1)
            right.append(base + r)
    order = np.argsort(np.asarray(pos, dtype=np.int64), kind="stable")
    edges = np.asarray(pos, dtype=np.int64)[order]
    lefts = np.asarray(left, dtype=np.int64)[order]
    rights = np.asarray(right, dtype=np.int64)[order]
    bounds: list[int] = []
    i = 0
    while i < edges.size:
        k = i
        while k + 1 < edges.size and edges[k + 1] - edges[i] < min_len:
            k += 1
        centre = float(edges[i : k + 1].mean())
        whole = set(rights[i : k + 1].tolist()) & set(lefts[i : k + 1].tolist())
        if any(moving_run[r] for r in whole):
            cands = [int(round(centre - min_len / 2)), int(round(centre + min_len / 2))]
        else:
            cands = [int(round(centre))]
        for b in cands:
            if 0 < b < n and (not bounds or b > bounds[-1]):
                bounds.append(b)
        i = k + 1
    starts = [0, *bounds]
    stops = [*bounds, n]
    vecs = []
    for a, b in zip(starts, stops, strict=True):
        block = runs[a:b]
        counts = np.stack([(block == c).sum(axis=0) for c in (1, 2, 3)])
        vecs.append(tuple(int(x) + 1 for x in counts.argmax(axis=0)))
    out_s, out_v = [starts[0]], [vecs[0]]
    for st, v in zip(starts[1:], vecs[1:], strict=True):
        if v != out_v[-1]:
            out_s.append(st)
            out_v.append(v)
    return out_s, out_v


def classify(
    traj: Trajectory,
    *,
    primitives: ActionPrimitives | None = None,
    velocity_window: float | Sequence[float] | np.ndarray | None = None,
    velocities: np.ndarray | None = None,
) -> tuple[Trajectory, np.ndarray, ActionPrimitives, np.ndarray]:
    """Per-sample classes of ``traj`` (all its joints) on a uniform 100 Hz grid.

    Returns ``(uniform trajectory, classes (n, J), fitted primitives, velocities (n, J))``.
    ``primitives`` is fitted on this motion's velocities unless it is already fitted.
    ``velocities`` (n, J) on the uniform grid replace the Savitzky-Golay estimate (the
    learned motion carries its own, see ``pipeline.py``); ``velocity_window`` (s, one or per
    joint) replaces the noise-adaptive windows of :func:`velocity_windows`.
    """
    u = uniform(traj)
    if velocities is None:
        win = velocity_windows(traj) if velocity_window is None else velocity_window
        V = estimate_velocity(u.positions, CONTROL_HZ, win)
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
    velocity_window: float | Sequence[float] | np.ndarray | None = None,
    velocities: np.ndarray | None = None,
    min_excursion: float = MIN_EXCURSION,
    min_run_excursion: float = RUN_EXCURSION,
    end_fraction: float = END_FRACTION,
) -> list[Segment]:
    """Segments of ``traj`` over ``joints`` (default: all of its joints), in time order.

    ``primitives``: an :class:`ActionPrimitives` (fitted or not) to use instead of one fitted
    on this motion. ``velocities``: shape ``(n_steps, J)`` for ``traj`` on its uniform 100 Hz
    grid (all of ``traj``'s joints; ``joints`` selects from them), instead of the
    Savitzky-Golay estimate. ``min_excursion``: a joint moves only if one of its runs moves
    it this far (rad); ``min_run_excursion``: a run counts only if it moves its joint this far;
    ``end_fraction``: rule 3. Times are ``traj``'s own; the last segment ends at ``traj.end``.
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
    min_len = max(1, int(round(min_duration * CONTROL_HZ)))
    runs = all_joint_runs(
        u,
        classes,
        prim,
        V,
        min_len=min_len,
        min_excursion=min_run_excursion,
        joint_excursion=min_excursion,
        end_fraction=end_fraction,
    )
    starts, vecs = combine_joints(runs, min_len)
    return make_segments(u, starts, vecs, sel.end)


def make_segments(
    u: Trajectory, starts: Sequence[int], vecs: Sequence[tuple[int, ...]], end: float
) -> list[Segment]:
    """:class:`Segment` objects for runs starting at sample ``starts`` of the uniform ``u``
    with class vectors ``vecs``; the last ends at time ``end``."""
    segs = []
    stops = [*starts[1:], u.n_steps - 1]
    for idx, (s, e, v) in enumerate(zip(starts, stops, vecs, strict=True)):
        disp = u.positions[e] - u.positions[s]
        t_end = float(u.times[e]) if idx < len(starts) - 1 else end
        segs.append(
            Segment(
                index=idx,
                start=float(u.times[s]),
                end=t_end,
                classes=tuple(int(c) for c in v),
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


def merge_pieces(
    segments: Sequence[Segment],
    u: Trajectory,
    *,
    min_duration: float = MIN_DURATION,
    noise: np.ndarray | None = None,
    dominance: float = DOMINANCE,
) -> list[Segment]:
    """The segments a dialogue asks about: pieces shorter than ``min_duration``, or whose
    moving joints each move less than the noise, merged into a neighbour.

    ``u`` is the segmented motion on its uniform 100 Hz grid (positions ``(n, J)``), ``noise``
    ``(n, J)`` the per-sample noise level in rad (for a learned motion, twice the
    demonstrations' spread; default 0) below which a joint's move over a piece is not
    motion, never below :data:`MIN_EXCURSION`. A piece merges into the neighbour whose class
    vector differs from it in the fewest joints (on a tie the longer one); that neighbour
    keeps its classes; equal neighbours merge. The shortest offending piece goes first.
    Then two neighbours merge when the joints that tell them apart move less than the noise
    over both, the noise of a joint being at least ``dominance`` times the largest move of
    any joint there (a hand that sweeps one joint through 0.5 rad moves the others by a
    tenth of it without meaning to; docs/learning.md). Last, a piece under
    :data:`STAGGER_PIECES` minimum durations that moves a subset of a neighbour's joints the
    same way joins that neighbour (an input that starts or stops one joint at a time).
    """
    if len(segments) < 2:
        return list(segments)
    n = u.n_steps
    t0 = float(u.times[0])
    starts = [int(round((s.start - t0) * CONTROL_HZ)) for s in segments]
    vecs = [tuple(s.classes) for s in segments]
    floor = np.zeros(u.positions.shape) if noise is None else np.asarray(noise, dtype=float)
    min_len = max(1, int(round(min_duration * CONTROL_HZ)))

    # a piece's verdict depends only on its span and classes: kept across the merges, so
    # each pass re-reads only the pieces a merge changed (the same result, linear work)
    verdicts: dict[tuple[int, int, tuple[int, ...]], bool] = {}

    def offending(k: int) -> bool:
        a = starts[k]
        b = starts[k + 1] if k + 1 < len(starts) else n - 1
        if b - a < min_len:
            return True
        key = (a, b, vecs[k])
        if key not in verdicts:
            moving = [j for j, c in enumerate(vecs[k]) if c != STATIONARY]
            move = np.abs(u.positions[b] - u.positions[a])
            level = np.maximum(floor[a : b + 1].max(axis=0), MIN_EXCURSION)
            verdicts[key] = bool(moving) and bool(np.all(move[moving] < level[moving]))
        return verdicts[key]

    while len(starts) > 1:
        lens = np.diff([*starts, n])
        bad = [k for k in range(len(starts)) if offending(k)]
        if not bad:
            break
        k = min(bad, key=lambda i: (lens[i], i))
        cands = [c for c in (k - 1, k + 1) if 0 <= c < len(starts)]

        def key(c: int, k: int = k, lens: np.ndarray = lens) -> tuple[int, int, int]:
            diff = sum(a != b for a, b in zip(vecs[c], vecs[k], strict=True))
            return (diff, -int(lens[c]), c)

        target = min(cands, key=key)
        if target == k - 1:
            del starts[k], vecs[k]
            k = target
        else:
            starts[target] = starts[k]
            del starts[k], vecs[k]
            k = target - 1
        if k + 1 < len(starts) and vecs[k + 1] == vecs[k]:
            del starts[k + 1], vecs[k + 1]
        if k - 1 >= 0 and vecs[k - 1] == vecs[k]:
            del starts[k], vecs[k]
    _merge_minor_boundaries(starts, vecs, u.positions, floor, dominance)
    _merge_staggered(starts, vecs, n, STAGGER_PIECES * min_len)
    return make_segments(u, starts, vecs, segments[-1].end)


def _merge_staggered(starts: list[int], vecs: list[tuple[int, ...]], n: int, max_len: int) -> None:
    """Merge the staggered start or end of an input into it (in place): a piece shorter than
    ``max_len`` samples whose moving joints are a strict subset of a neighbour's, each turning
    the same way there, is that neighbour's input starting or stopping one joint at a time (a
    lagged arm, a hand that releases one axis of the stick first), not an input of its own.
    The neighbour keeps its classes. The shortest such piece goes first."""
    while len(starts) > 1:
        lens = np.diff([*starts, n])
        found = None
        for k in sorted(range(len(starts)), key=lambda i: (lens[i], i)):
            if lens[k] >= max_len:
                break
            mine = {j for j, c in enumerate(vecs[k]) if c != STATIONARY}
            for c in (k - 1, k + 1):
                if not mine or not 0 <= c < len(starts):
                    continue
                theirs = {j for j, x in enumerate(vecs[c]) if x != STATIONARY}
                if mine < theirs and all(vecs[k][j] == vecs[c][j] for j in mine):
                    found = (k, c)
                    break
            if found:
                break
        if found is None:
            return
        k, c = found
        if c == k + 1:
            starts[c] = starts[k]
        del starts[k], vecs[k]


def _merge_minor_boundaries(
    starts: list[int],
    vecs: list[tuple[int, ...]],
    q: np.ndarray,
    floor: np.ndarray,
    dominance: float,
) -> None:
    """Merge neighbours whose boundary only changes joints that move less than the noise
    over both of them (in place): the noise of a joint is the larger of ``floor`` there,
    :data:`MIN_EXCURSION`, and ``dominance`` times the largest move of any joint over the
    two pieces. The weakest such boundary goes first; the merged piece calls each joint
    still or moving by its net move over both."""
    n = q.shape[0]
    # a boundary's strength depends only on its two pieces: kept across the merges
    strengths: dict[tuple[int, int, int, tuple[int, ...], tuple[int, ...]], float] = {}
    while len(starts) > 1:
        best, best_k = np.inf, -1
        for k in range(len(starts) - 1):
            a, m = starts[k], starts[k + 1]
            b = starts[k + 2] if k + 2 < len(starts) else n - 1
            key = (a, m, b, vecs[k], vecs[k + 1])
            if key not in strengths:
                diff = [
                    j for j, (x, y) in enumerate(zip(vecs[k], vecs[k + 1], strict=True)) if x != y
                ]
                move = np.maximum(np.abs(q[m] - q[a]), np.abs(q[b] - q[m]))
                level = np.maximum(
                    np.maximum(floor[a : b + 1].max(axis=0), MIN_EXCURSION), dominance * move.max()
                )
                strengths[key] = float(np.max(move[diff] / level[diff]))
            strength = strengths[key]
            if strength < 1.0 and strength < best:
                best, best_k = strength, k
        if best_k < 0:
            return
        k = best_k
        a = starts[k]
        b = starts[k + 2] if k + 2 < len(starts) else n - 1
        net = q[b] - q[a]
        level = np.maximum(floor[a : b + 1].max(axis=0), MIN_EXCURSION)
        merged = tuple(
            x if x == y else (2 if abs(net[j]) < level[j] else (1 if net[j] > 0 else 3))
            for j, (x, y) in enumerate(zip(vecs[k], vecs[k + 1], strict=True))
        )
        del starts[k + 1], vecs[k + 1]
        vecs[k] = merged
        for i in (k + 1, k):  # equal neighbours merge
            if 0 < i < len(starts) and vecs[i] == vecs[i - 1]:
                del starts[i], vecs[i]
