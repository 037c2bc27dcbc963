"""Projection of a motion onto its own action primitives: straight ramps and exact holds.

A gamepad input moves the joints it drives at a constant rate and leaves the others still, so
the expert's intended motion is piecewise linear in every joint, with its corners where the
inputs start and stop. The DBA average of several demonstrations is not: where the
demonstrations start an input at slightly different moments, its corners are rounded, and a
joint that one demonstration nudged or kept moving a little longer drifts where the segments
call it still. The segmentation already says, per segment, which joints move. This module
takes that at its word: each joint becomes the continuous piecewise-linear function of time
with a knot at every segment boundary, held constant over every segment in which the joint is
stationary (class 2), that is closest to the average in least squares.

Measured on the cohort and against tslearn in ``docs/learning.md`` ("Projection onto the
primitives"): it brings L closer to the gold standard and puts its corners where the
segments are.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from baxter_tutor.joints import CONTROL_HZ
from baxter_tutor.learning.segmentation import MIN_DURATION, Segment

#: How far (s) a boundary may move from where the classification put it when its time is
#: fitted: the change-point tolerance of the quality measure (docs/learning.md), so that the
#: fit refines where a corner is but never turns it into another change point.
MAX_SHIFT = 0.2
#: Alternations of knot values and knot times at most (it usually settles in 2 or 3).
MAX_SWEEPS = 4


def segment_bounds(segments: Sequence[Segment], n: int, hz: float = CONTROL_HZ) -> np.ndarray:
    """Sample index of every segment boundary of a motion of ``n`` samples at ``hz``, shape
    ``(len(segments) + 1,)``: the first sample, each later segment's start, the last sample
    (segment k runs from entry k to entry k + 1; a very short one may round to one sample)."""
    inner = [min(int(round(s.start * hz)), n - 1) for s in segments[1:]]
    return np.asarray([0, *inner, n - 1], dtype=int)


def _hat_basis(knots: np.ndarray, n: int) -> np.ndarray:
    """Shape ``(n, len(knots))``: column k is the piecewise-linear function that is 1 at
    ``knots[k]`` and 0 at the other knots (linear interpolation of unit vectors)."""
    t = np.arange(n, dtype=float)
    eye = np.eye(len(knots))
    return np.column_stack([np.interp(t, knots, eye[k]) for k in range(len(knots))])


def project_onto_primitives(
    positions: np.ndarray, segments: Sequence[Segment], hz: float = CONTROL_HZ
) -> np.ndarray:
    """The least-squares piecewise-linear version of ``positions`` (shape ``(n, J)``, uniform
    at ``hz``, on the clock of ``segments``), shape ``(n, J)``.

    Per joint j: continuous, linear between consecutive segment boundaries, and constant over
    every segment whose class for j is 2 (stationary); among such functions the one with the
    least sum of squared differences to ``positions[:, j]``. A joint still in every segment
    becomes its mean; a piecewise-linear input with the same knots is returned unchanged (to
    rounding). ``segments`` come from ``segmentation.segment_trajectory`` on this motion
    (their ``classes`` in the column order of ``positions``).
    """
    q = np.asarray(positions, dtype=float)
    if q.ndim != 2:
        raise ValueError(f"positions must have shape (n, J), got {q.shape}")
    n, n_j = q.shape
    if not segments or n < 2:
        return q.copy()
    if any(len(s.classes) != n_j for s in segments):
        raise ValueError(f"segments have class vectors of another length than {n_j} joints")
    bounds = segment_bounds(segments, n, hz)
    knots = np.unique(bounds)
    at = np.searchsorted(knots, bounds)  # the knot of each boundary
    basis = _hat_basis(knots, n)
    out = np.empty_like(q)
    for j in range(n_j):
        # union of knots joined by a stationary segment: they share one value
        group = np.arange(len(knots))
        for k, seg in enumerate(segments):
            a, b = at[k], at[k + 1]
            if seg.classes[j] == 2 and b > a:
                group[group == group[b]] = group[a]
        _, member = np.unique(group, return_inverse=True)
        tie = np.zeros((len(knots), member.max() + 1))
        tie[np.arange(len(knots)), member] = 1.0
        design = basis @ tie
        coef, *_ = np.linalg.lstsq(design, q[:, j], rcond=None)
        out[:, j] = design @ coef
    return out


def _with_bounds(
    segments: Sequence[Segment], bounds: np.ndarray, q: np.ndarray, hz: float
) -> list[Segment]:
    """``segments`` moved to the boundary samples ``bounds`` (the first start and the last end
    kept), each with its displacement over ``q`` (n, J)."""
    out = []
    last = len(segments) - 1
    for k, seg in enumerate(segments):
        a, b = int(bounds[k]), int(bounds[k + 1])
        out.append(
            dataclasses.replace(
                seg,
                start=seg.start if k == 0 else a / hz,
                end=seg.end if k == last else b / hz,
                displacement=tuple(float(d) for d in q[b] - q[a]),
            )
        )
    return out


def fit_primitives(
    positions: np.ndarray,
    segments: Sequence[Segment],
    *,
    hz: float = CONTROL_HZ,
    max_shift: float = MAX_SHIFT,
    min_duration: float = MIN_DURATION,
    max_sweeps: int = MAX_SWEEPS,
) -> tuple[np.ndarray, list[Segment]]:
    """Project ``positions`` (n, J) onto its primitives and fit the boundary times too.

    Alternates (at most ``max_sweeps`` times, stopping when no boundary moves):
    :func:`project_onto_primitives` for the knot values, then every inner boundary in turn
    moved to the sample within ``max_shift`` s of where the classification put it that
    minimises the squared error of the two ramps meeting there (their far ends and all values
    held), never making a segment shorter than ``min_duration`` (or than it already is).
    Where the demonstrations start an input at different moments the average turns over a
    span, and the classification's boundary (a threshold on the averaged velocity) sits
    somewhere in it; fitting it puts each corner where the ramps of the average meet.

    Returns the projected positions, shape ``(n, J)``, and the segments with their refined
    times and their displacement over the result (classes and descriptions unchanged).
    """
    q = np.asarray(positions, dtype=float)
    n = q.shape[0]
    segs = list(segments)
    if not segs or n < 2:
        return q.copy(), segs
    bounds = segment_bounds(segs, n, hz)
    origin = bounds.copy()
    reach = max(0, int(round(max_shift * hz)))
    min_len = max(1, int(round(min_duration * hz)))
    out = project_onto_primitives(q, segs, hz)
    for _ in range(max_sweeps):
        moved = False
        vals = out[bounds]
        for k in range(1, len(bounds) - 1):
            lo, hi, cur = int(bounds[k - 1]), int(bounds[k + 1]), int(bounds[k])
            if cur - lo < 1 or hi - cur < 1:
                continue  # a segment that rounded to one sample: nothing to place
            floor_lo = min(min_len, cur - lo)
            floor_hi = min(min_len, hi - cur)
            first = max(lo + floor_lo, min(cur, origin[k] - reach))
            cands = np.arange(first, max(cur, min(hi - floor_hi, origin[k] + reach)) + 1)
            if len(cands) < 2:
                continue
            t = np.arange(lo, hi + 1, dtype=float)[None, :]
            c = cands[:, None].astype(float)
            # weight of the knot's value at each sample of [lo, hi] for each candidate time
            w_mid = np.where(
                t <= c, (t - lo) / np.maximum(c - lo, 1), (hi - t) / np.maximum(hi - c, 1)
            )
            w_lo = np.where(t <= c, 1.0 - w_mid, 0.0)
            w_hi = np.where(t > c, 1.0 - w_mid, 0.0)
            fit = (
                w_lo[:, :, None] * vals[k - 1]
                + w_mid[:, :, None] * vals[k]
                + w_hi[:, :, None] * vals[k + 1]
            )  # (candidates, samples, J)
            err = np.sum((fit - q[lo : hi + 1][None]) ** 2, axis=(1, 2))
            best = int(cands[int(np.argmin(err))])
            if err[cands == best][0] < err[cands == cur][0] - 1e-15 and best != cur:
                bounds[k] = best
                moved = True
        if not moved:
            break
        segs = _with_bounds(segs, bounds, out, hz)
        out = project_onto_primitives(q, segs, hz)
    return out, _with_bounds(segs, bounds, out, hz)
