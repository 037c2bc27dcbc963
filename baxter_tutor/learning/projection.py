"""Projection of the averaged motion onto its primitives, only where that is true to it.

A gamepad input moves the joints it drives at a constant rate and leaves the others still, so
where the demonstrations are joystick inputs the intended motion is piecewise linear in every
joint: straight ramps and exact holds with corners at the segment boundaries. The DBA average
of several demonstrations rounds those corners (the demonstrations start an input at slightly
different moments) and lets a still joint drift where one demonstration nudged it. Where the
motion is not made of ramps (a wave, a hand-guided sweep, a circle), a ramp would flatten it.

So, per joint and segment, the ramp (class 1 or 3) or hold (class 2) is kept only where it
explains the average within the demonstrations' own spread; elsewhere the average itself is
kept (:func:`fit_primitives`). The rules:

* the candidate is the continuous piecewise-linear least-squares fit to the average with a
  knot at every boundary, tied across a hold and pinned to the average at the first and
  last sample (L starts and ends exactly where the average does; a joint held still
  throughout is held at its first pose, its last then within the tolerance);
* a segment that keeps the average is shifted by the straight line that joins it to its
  neighbours' knots, so L stays continuous; since a kept neighbour is within the tolerance
  of the average at that knot, the shift is too;
* a segment keeps its ramp or hold only if the fit is within ``spread_factor`` standard
  deviations of the demonstrations (their spread around the average, at least
  ``tolerance`` rad) at every one of its samples, moves the way its class says, and is no
  faster than ``max_speed`` (the demonstrations' peak speed, bounded by the joint's velocity
  limit); otherwise it keeps the average and the fit is repeated (a segment never comes
  back), which takes a few rounds at most.

The least squares needs only the sums of the average over each segment (running sums), so a
joint costs O(samples + segments) and no matrix of the samples is formed.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from baxter_tutor.learning.segmentation import Segment
from baxter_tutor.robot.joints import CONTROL_HZ

#: A ramp or hold is kept where it is within this many standard deviations of the
#: demonstrations (their spread around the average).
SPREAD_FACTOR = 1.0
#: ... or within this many radians, where the demonstrations agree more closely than that.
TOLERANCE = 0.005


def segment_bounds(segments: Sequence[Segment], n: int, hz: float = CONTROL_HZ) -> np.ndarray:
    """Sample index of every segment boundary of a motion of ``n`` samples at ``hz``, counted
    from the first segment's start, shape ``(len(segments) + 1,)``: 0, each later segment's
    start, ``n - 1``. Raises ``ValueError`` when the starts are out of order or past the end.
    """
    t0 = segments[0].start
    inner = [int(round((s.start - t0) * hz)) for s in segments[1:]]
    bounds = np.asarray([0, *inner, n - 1], dtype=int)
    if np.any(np.diff(bounds) < 0):
        raise ValueError(
            f"segment boundaries at samples {bounds.tolist()} are out of order or past the "
            f"last of {n} samples: the segments must be this motion's, in time order"
        )
    return bounds


def _segment_sums(y: np.ndarray, bounds: np.ndarray) -> np.ndarray:
    """Per segment k (samples ``bounds[k] .. bounds[k+1] - 1``, the last one including
    ``bounds[-1]``), the least-squares sums of the line between its two knots, shape
    ``(K, 5)``: sum (1-u)^2, sum u(1-u), sum u^2, sum (1-u) y, sum u y with
    ``u = (t - bounds[k]) / (bounds[k+1] - bounds[k])``."""
    n = y.size
    t = np.arange(n, dtype=float)
    p0 = np.concatenate([[0.0], np.cumsum(y)])
    p1 = np.concatenate([[0.0], np.cumsum(t * y)])
    a = bounds[:-1].astype(float)
    m = np.maximum(np.diff(bounds), 1).astype(float)
    length = np.diff(bounds).astype(float)
    length[-1] += 1.0  # the last segment holds the last sample too
    stop = (bounds[:-1] + length).astype(int)
    s1 = length * (length - 1) / 2
    s2 = (length - 1) * length * (2 * length - 1) / 6
    y0 = p0[stop] - p0[bounds[:-1]]
    y1 = (p1[stop] - p1[bounds[:-1]]) - a * y0
    uu = s2 / m**2
    u1 = s1 / m
    return np.column_stack([length - 2 * u1 + uu, u1 - uu, uu, y0 - y1 / m, y1 / m])


def _solve(
    sums: np.ndarray, keep: np.ndarray, hold: np.ndarray, pins: dict[int, float]
) -> np.ndarray | None:
    """Knot values, shape ``(K + 1,)``, of the least-squares fit over the kept segments
    (``keep``, bool ``(K,)``), with both knots of a kept hold tied and the ``pins`` fixed.
    ``None`` when a tied group holds two different pins."""
    # a kept hold ties its end knot to its start knot: runs of tied knots share one label
    tie = np.r_[False, keep & hold]
    group = np.cumsum(~tie) - 1
    fixed: dict[int, float] = {}
    for knot, val in pins.items():
        g = int(group[knot])
        if g in fixed and abs(fixed[g] - val) > 1e-12:
            return None
        fixed[g] = val
    gids, var = np.unique(group, return_inverse=True)
    n_v = gids.size
    G = np.zeros((n_v, n_v))
    r = np.zeros(n_v)
    ks = np.flatnonzero(keep)
    i, j = var[ks], var[ks + 1]
    aa, ab, bb, ya, yb = sums[ks].T
    np.add.at(G, (i, i), aa)
    np.add.at(G, (j, j), bb)
    np.add.at(G, (i, j), ab)
    np.add.at(G, (j, i), ab)
    np.add.at(r, i, ya)
    np.add.at(r, j, yb)
    x = np.zeros(n_v)
    is_fixed = np.zeros(n_v, dtype=bool)
    for g, val in fixed.items():
        v = int(np.searchsorted(gids, g))
        x[v] = val
        is_fixed[v] = True
    free = ~is_fixed & (np.diag(G) > 0)
    if np.any(free):
        rhs = r[free] - G[np.ix_(free, is_fixed)] @ x[is_fixed]
        x[free] = np.linalg.solve(G[np.ix_(free, free)], rhs)
    return x[var]


def _project_joint(
    y: np.ndarray,
    bounds: np.ndarray,
    classes: np.ndarray,
    tol: np.ndarray,
    max_step: float,
) -> tuple[np.ndarray, np.ndarray]:
    """One joint: the projected samples ``(n,)`` and which segments kept their primitive
    (bool ``(K,)``). ``max_step`` is the largest allowed change per sample (rad)."""
    n = y.size
    n_seg = bounds.size - 1
    sums = _segment_sums(y, bounds)
    hold = classes == 2
    keep = np.ones(n_seg, dtype=bool)
    t = np.arange(n, dtype=float)
    seg_of = np.clip(np.searchsorted(bounds, t, side="right") - 1, 0, n_seg - 1)
    span = np.maximum(np.diff(bounds), 1)
    for _ in range(n_seg + 1):
        touched = np.zeros(n_seg + 1, dtype=bool)
        touched[:-1] |= keep
        touched[1:] |= keep
        pins: dict[int, float] = {int(k): float(y[bounds[k]]) for k in np.flatnonzero(~touched)}
        pins[0], pins[n_seg] = float(y[0]), float(y[-1])
        x = _solve(sums, keep, hold, pins)
        if x is None and abs(y[-1] - y[0]) <= tol[-1]:
            # held over every segment: held at the first pose, the last within tolerance
            del pins[n_seg]
            x = _solve(sums, keep, hold, pins)
        if x is None:  # held over every segment, the two end poses far apart
            keep &= ~hold
            continue
        # a segment that keeps the average is shifted linearly to meet its neighbours' knots
        off = x - y[bounds]
        u = (t - bounds[seg_of]) / span[seg_of]
        fit = np.where(
            keep[seg_of],
            np.interp(t, bounds, x),
            y + off[seg_of] * (1.0 - u) + off[seg_of + 1] * u,
        )
        step = np.diff(x)
        dev = np.abs(fit - y) > tol
        bad_dev = np.bincount(seg_of[dev], minlength=n_seg) > 0
        bad_sign = np.where(classes == 1, step < 0, np.where(classes == 3, step > 0, False))
        bad_speed = np.abs(step) > max_step * span + 1e-12
        bad = keep & (bad_dev | bad_sign | bad_speed)
        if not np.any(bad):
            for k in np.flatnonzero(keep & hold):  # exactly still, not an interpolation
                fit[bounds[k] : bounds[k + 1] + 1] = x[k]
            fit[0] = y[0]
            if n_seg in pins:
                fit[-1] = y[-1]
            return fit, keep
        keep &= ~bad
    return y.copy(), np.zeros(n_seg, dtype=bool)


def fit_primitives(
    positions: np.ndarray,
    segments: Sequence[Segment],
    *,
    spread: np.ndarray | None = None,
    max_speed: np.ndarray | None = None,
    hz: float = CONTROL_HZ,
    spread_factor: float = SPREAD_FACTOR,
    tolerance: float = TOLERANCE,
) -> tuple[np.ndarray, list[Segment], np.ndarray]:
    """Project ``positions`` (the average, shape ``(n, J)``, uniform at ``hz``) onto its
    segments' ramps and holds where they are true to it (module docstring).

    ``spread`` (n, J): the demonstrations' standard deviation around the average (default
    0: only ``tolerance`` applies); ``max_speed`` (J,) in rad/s (default: no bound).
    Returns the projected positions ``(n, J)``, the segments with their displacement over
    the result (times, classes and descriptions unchanged) and ``kept`` (K, J), bool: which
    segment kept its primitive in which joint.
    """
    q = np.asarray(positions, dtype=float)
    if q.ndim != 2:
        raise ValueError(f"positions must have shape (n, J), got {q.shape}")
    n, n_j = q.shape
    if not segments or n < 2:
        return q.copy(), list(segments), np.zeros((len(segments), n_j), dtype=bool)
    if any(len(s.classes) != n_j for s in segments):
        raise ValueError(f"segments have class vectors of another length than {n_j} joints")
    bounds = segment_bounds(segments, n, hz)
    if np.any(np.diff(bounds) < 1):
        raise ValueError("segments shorter than one sample cannot be projected")
    sd = np.zeros_like(q) if spread is None else np.asarray(spread, dtype=float)
    if sd.shape != q.shape:
        raise ValueError(f"spread has shape {sd.shape}, expected {q.shape}")
    speed = np.full(n_j, np.inf) if max_speed is None else np.asarray(max_speed, dtype=float)
    cls = np.asarray([s.classes for s in segments])  # (K, J)
    out = np.empty_like(q)
    kept = np.zeros((len(segments), n_j), dtype=bool)
    for j in range(n_j):
        tol = np.maximum(spread_factor * sd[:, j], tolerance)
        out[:, j], kept[:, j] = _project_joint(q[:, j], bounds, cls[:, j], tol, speed[j] / hz)
    new = [
        dataclasses.replace(
            seg, displacement=tuple(float(d) for d in out[bounds[k + 1]] - out[bounds[k]])
        )
        for k, seg in enumerate(segments)
    ]
    return out, new, kept
