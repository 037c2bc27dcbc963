"""Projection of a motion onto its own action primitives: straight ramps and exact holds.

A gamepad input moves the joints it drives at a constant rate and leaves the others still, so
the expert's intended motion is piecewise linear in every joint, with its corners where the
inputs start and stop. The DBA average of several demonstrations is not: where the
demonstrations start an input at slightly different moments, its corners are rounded, and a
joint that one demonstration nudged or kept moving a little longer drifts where the segments
call it still. The segmentation already says, per segment, which joints move and which way.
This module takes that at its word: each joint becomes the continuous piecewise-linear
function of time with a knot at every segment boundary, held constant over every segment in
which the joint is stationary (class 2), never moving against its class, that is closest to
the average in least squares; then the boundary times are fitted too.

Measured in ``docs/learning.md`` ("Projection onto the primitives", with
``benchmarks/bench_projection.py``) and in docs/performance.md next to tslearn: L gets closer
to the gold standard and its boundaries closer to the gold's inputs.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from baxter_tutor.learning.segmentation import MIN_DURATION, Segment
from baxter_tutor.robot.joints import CONTROL_HZ

#: How far (s) a boundary may move from where the classification put it when its time is
#: fitted: the change-point tolerance of the quality measure (docs/learning.md), so that the
#: fit refines where a corner is but never turns it into another change point.
MAX_SHIFT = 0.2
#: Alternations of knot values and knot times at most (it stops earlier when no boundary
#: moves; docs/learning.md gives how many it takes).
MAX_SWEEPS = 30


def segment_bounds(segments: Sequence[Segment], n: int, hz: float = CONTROL_HZ) -> np.ndarray:
    """Sample index of every segment boundary of a motion of ``n`` samples at ``hz``, counted
    from the first segment's start, shape ``(len(segments) + 1,)``: 0, each later segment's
    start, ``n - 1`` (segment k runs from entry k to entry k + 1; one shorter than a sample
    rounds to none). Raises ``ValueError`` when the starts are out of order or past the end.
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


def _hat_basis(knots: np.ndarray, n: int) -> np.ndarray:
    """Shape ``(n, len(knots))``: column k is the piecewise-linear function that is 1 at
    ``knots[k]`` and 0 at the other knots (linear interpolation of unit vectors)."""
    t = np.arange(n, dtype=float)
    eye = np.eye(len(knots))
    return np.column_stack([np.interp(t, knots, eye[k]) for k in range(len(knots))])


def _fit_joint(
    gram: np.ndarray, rhs: np.ndarray, at: np.ndarray, classes: Sequence[int]
) -> np.ndarray:
    """Knot values, shape ``(n_knots,)``, for one joint.

    The knot values are the first one plus one step per segment k (from knot ``at[k]`` to
    ``at[k + 1]``): no step where the class is 2, a step >= 0 where it is 1 (rising), <= 0
    where it is 3 (falling). Least squares over these, from the normal equations of the hat
    basis B (one column per knot): ``gram`` = B^T B (n_knots, n_knots), ``rhs`` = B^T y
    (n_knots,). Where the unconstrained steps already have their classes' signs that is the
    answer; otherwise the bounded problem is solved exactly (``scipy.optimize.lsq_linear``,
    bounded-variable least squares, on the Cholesky factor of the normal equations).
    """
    n_knots = gram.shape[0]
    cols: list[int] = []  # end knot of each free step
    sign: list[float] = []
    for k, c in enumerate(classes):
        if at[k + 1] > at[k] and c != 2:
            cols.append(int(at[k + 1]))
            sign.append(1.0 if c == 1 else -1.0)
    steps = np.zeros((n_knots, 1 + len(cols)))  # knot values = steps @ x
    steps[:, 0] = 1.0
    for i, end in enumerate(cols):
        steps[end:, i + 1] = 1.0
    g = steps.T @ gram @ steps  # positive definite: every hat has support
    r = steps.T @ rhs
    x = np.linalg.solve(g, r)
    sg = np.asarray(sign)
    if np.any(sg * x[1:] < 0):  # rare: only then pay for the bounded solver
        from scipy.linalg import solve_triangular
        from scipy.optimize import lsq_linear

        low = np.linalg.cholesky(g)
        target = solve_triangular(low, r, lower=True)
        lb = np.r_[-np.inf, np.where(sg > 0, 0.0, -np.inf)]
        ub = np.r_[np.inf, np.where(sg > 0, np.inf, 0.0)]
        x = lsq_linear(low.T, target, bounds=(lb, ub), method="bvls").x
    return steps @ x


def project_onto_primitives(
    positions: np.ndarray, segments: Sequence[Segment], hz: float = CONTROL_HZ
) -> np.ndarray:
    """The piecewise-linear version of ``positions`` (shape ``(n, J)``, uniform at ``hz``
    from the first segment's start) that its segments describe, shape ``(n, J)``.

    Per joint j: continuous, linear between consecutive segment boundaries, constant over
    every segment whose class for j is 2 (stationary), never moving against a segment's
    class (1: angle rising, 3: falling), and among such functions the one with the least sum
    of squared differences to ``positions[:, j]`` (a ramp the unconstrained fit would run the
    wrong way comes out held). A joint still in every segment becomes
    its mean; a piecewise-linear input with the same knots that moves the way its classes
    say comes back unchanged (to rounding). ``segments`` come from
    ``segmentation.segment_trajectory`` on this motion (``classes`` in the column order of
    ``positions``).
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
    gram = basis.T @ basis
    rhs = basis.T @ q  # (n_knots, J)
    out = np.empty_like(q)
    for j in range(n_j):
        vals = _fit_joint(gram, rhs[:, j], at, [s.classes[j] for s in segments])
        out[:, j] = basis @ vals
        # a held run is written as its value itself: interpolating between two equal knot
        # values can be off by an ulp, and "still" should be exactly still
        for k in range(len(segments)):
            if vals[at[k]] == vals[at[k + 1]]:
                out[bounds[k] : bounds[k + 1] + 1, j] = vals[at[k]]
    return out


def _with_bounds(
    segments: Sequence[Segment],
    bounds: np.ndarray,
    origin: np.ndarray,
    q: np.ndarray,
    hz: float,
) -> list[Segment]:
    """``segments`` with each boundary that moved away from ``origin`` set to the time of
    its new sample ``bounds[k]`` (the others keep their exact times), and each segment's
    displacement taken over ``q`` (n, J)."""
    t0 = segments[0].start
    times = [s.start for s in segments] + [segments[-1].end]
    for k in range(1, len(segments)):
        if bounds[k] != origin[k]:
            times[k] = t0 + bounds[k] / hz
    return [
        dataclasses.replace(
            seg,
            start=times[k],
            end=times[k + 1],
            displacement=tuple(float(d) for d in q[bounds[k + 1]] - q[bounds[k]]),
        )
        for k, seg in enumerate(segments)
    ]


def _prefix_sums(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Running sums of ``y``, ``t * y`` and ``y * y`` over the samples ``t`` of ``q`` (n, J),
    each shape ``(n + 1, J)`` (row t sums the samples before t), for the ramp errors."""
    t = np.arange(q.shape[0], dtype=float)[:, None]
    zero = np.zeros((1, q.shape[1]))
    return (
        np.vstack([zero, np.cumsum(q, axis=0)]),
        np.vstack([zero, np.cumsum(t * q, axis=0)]),
        np.vstack([zero, np.cumsum(q * q, axis=0)]),
    )


def _ramp_error(
    sums: tuple[np.ndarray, np.ndarray, np.ndarray],
    a: np.ndarray,
    b: np.ndarray,
    start: np.ndarray,
    slope: np.ndarray,
) -> np.ndarray:
    """Squared error, per candidate and joint ``(C, J)``, of the line ``start + slope (t - a)``
    against the samples ``a .. b`` (inclusive, ``a`` and ``b`` shape ``(C,)``), in O(1) each
    from the running sums of :func:`_prefix_sums`."""
    s_y, s_ty, s_yy = sums
    sy = s_y[b + 1] - s_y[a]
    suy = (s_ty[b + 1] - s_ty[a]) - a[:, None] * sy  # sum of (t - a) y
    syy = s_yy[b + 1] - s_yy[a]
    m = (b - a).astype(float)[:, None]  # the samples are u = t - a = 0 .. m
    su = m * (m + 1) / 2
    suu = m * (m + 1) * (2 * m + 1) / 6
    cross = start * sy + slope * suy
    square = (m + 1) * start**2 + 2 * start * slope * su + slope**2 * suu
    return syy - 2 * cross + square


def _best_time(
    sums: tuple[np.ndarray, np.ndarray, np.ndarray],
    vals: np.ndarray,
    lo: int,
    cur: int,
    hi: int,
    cands: np.ndarray,
) -> int:
    """Of the candidate samples ``cands`` for the knot between ``lo`` and ``hi`` (now at
    ``cur``), the one where the two ramps through the knot values ``vals`` (3, J) fit the
    samples ``lo .. hi`` best; ``cur`` unless another is strictly better."""
    c = cands.astype(int)
    span_l = (c - lo).astype(float)[:, None]
    span_r = (hi - c).astype(float)[:, None]
    slope_l = (vals[1] - vals[0]) / span_l
    slope_r = (vals[2] - vals[1]) / span_r
    left = _ramp_error(
        sums, np.full_like(c, lo), c, np.broadcast_to(vals[0], slope_l.shape), slope_l
    )
    right = _ramp_error(sums, c + 1, np.full_like(c, hi), vals[1] + slope_r, slope_r)
    err = np.sum(left + right, axis=1)  # (candidates,)
    i = int(np.argmin(err))
    return int(cands[i]) if err[i] < err[cands == cur][0] - 1e-12 * max(1.0, err[i]) else cur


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

    Alternates :func:`project_onto_primitives` (the knot values) with a sweep over the inner
    boundaries, each moved to the sample that minimises the squared error of the two ramps
    meeting there (their far ends and all values held), at most ``max_shift`` s from where
    the classification put it and never making a segment shorter than ``min_duration`` (or
    than it already is); it stops when a sweep moves nothing or no longer lowers the squared
    error of the whole fit, or after ``max_sweeps``. Where the demonstrations start an input
    at different moments the average turns over a span, and the classification's boundary (a
    threshold on the averaged velocity) sits somewhere in it; fitting it puts each corner
    where the ramps of the average meet.

    Returns the projected positions, shape ``(n, J)``, and the segments with their fitted
    times and their displacement over the result (classes and descriptions unchanged).
    """
    q = np.asarray(positions, dtype=float)
    n = q.shape[0]
    if not segments or n < 2:
        return q.copy(), list(segments)
    origin = segment_bounds(segments, n, hz)
    bounds = origin.copy()
    reach = max(0, int(round(max_shift * hz)))
    min_len = max(1, int(round(min_duration * hz)))
    out = project_onto_primitives(q, segments, hz)
    err = float(np.sum((out - q) ** 2))
    offset = q.mean(axis=0)  # running sums of centred angles keep the rounding small
    sums = _prefix_sums(q - offset)
    for _ in range(max_sweeps):
        before = bounds.copy()
        vals = out[bounds]
        for k in range(1, len(bounds) - 1):
            lo, cur, hi = int(bounds[k - 1]), int(bounds[k]), int(bounds[k + 1])
            if cur - lo < 1 or hi - cur < 1:
                continue  # a segment shorter than a sample: nothing to place
            first = max(lo + min(min_len, cur - lo), min(cur, origin[k] - reach))
            last = min(hi - min(min_len, hi - cur), max(cur, origin[k] + reach))
            cands = np.arange(first, last + 1)
            if len(cands) < 2:
                continue
            bounds[k] = _best_time(sums, vals[k - 1 : k + 2] - offset, lo, cur, hi, cands)
        if np.array_equal(bounds, before):
            break
        trial = project_onto_primitives(q, _with_bounds(segments, bounds, origin, out, hz), hz)
        trial_err = float(np.sum((trial - q) ** 2))
        if trial_err >= err * (1.0 - 1e-9):  # no real gain: keep the previous fit
            bounds = before
            break
        out, err = trial, trial_err
    return out, _with_bounds(segments, bounds, origin, out, hz)
