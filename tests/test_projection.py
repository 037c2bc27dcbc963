"""Projection of a motion onto its primitives: exact on ramps and holds, least squares,
boundary times fitted; and on the learned motion of the bundled demonstrations."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.interpolate import make_lsq_spline

from baxter_tutor.learning.metrics import dtw_rmse
from baxter_tutor.learning.pipeline import learn_motion
from baxter_tutor.learning.projection import (
    fit_primitives,
    project_onto_primitives,
    segment_bounds,
)
from baxter_tutor.learning.segmentation import Segment
from baxter_tutor.robot.joints import velocity_for

HZ = 100.0
NAMES = ("j0", "j1", "j2")


def _segments(bounds: list[int], classes: list[tuple[int, ...]]) -> list[Segment]:
    """Segments between the sample indices ``bounds`` (first 0, last n - 1)."""
    return [
        Segment(
            index=k,
            start=bounds[k] / HZ,
            end=bounds[k + 1] / HZ,
            classes=c,
            joint_names=NAMES,
            displacement=(0.0,) * len(NAMES),
            description="",
        )
        for k, c in enumerate(classes)
    ]


def _ramps_and_holds() -> tuple[np.ndarray, list[int], list[tuple[int, ...]]]:
    """A piecewise-linear motion of 3 joints: values at knots, joint 0 still in segment 1."""
    bounds = [0, 60, 140, 190, 300]
    classes = [(1, 2, 3), (2, 1, 2), (3, 3, 1), (2, 2, 2)]
    values = np.array(
        [[0.0, 0.5, 1.0], [0.3, 0.5, 0.8], [0.3, 0.9, 0.8], [0.1, 0.6, 1.1], [0.1, 0.6, 1.1]]
    )
    t = np.arange(bounds[-1] + 1)
    q = np.column_stack([np.interp(t, bounds, values[:, j]) for j in range(3)])
    return q, bounds, classes


def test_a_motion_of_ramps_and_holds_is_its_own_projection():
    q, bounds, classes = _ramps_and_holds()
    segs = _segments(bounds, classes)
    assert list(segment_bounds(segs, len(q), HZ)) == bounds
    np.testing.assert_allclose(project_onto_primitives(q, segs, HZ), q, atol=1e-12)
    out, fitted = fit_primitives(q, segs, hz=HZ)
    np.testing.assert_allclose(out, q, atol=1e-12)
    assert [s.start for s in fitted] == [s.start for s in segs]
    # displacements are those of the result; a still joint's is exactly 0
    assert fitted[1].displacement == pytest.approx((0.0, 0.4, 0.0), abs=1e-12)
    assert fitted[1].displacement[0] == 0.0


def test_projection_is_the_least_squares_linear_spline():
    """Where every joint moves in every segment, the way the unconstrained fit goes, the
    projection is the least-squares linear spline with knots at the boundaries (scipy's
    make_lsq_spline, an independent solver)."""
    rng = np.random.default_rng(4)
    n = 400
    bounds = [0, 50, 170, 260, n - 1]
    t = np.arange(n, dtype=float)
    q = np.column_stack([np.sin(t / 40 + j) + rng.normal(scale=0.05, size=n) for j in range(3)])
    knots = np.r_[bounds[0], bounds, bounds[-1]].astype(float)
    ref = np.column_stack([make_lsq_spline(t, q[:, j], knots, k=1)(t) for j in range(3)])
    steps = np.diff(ref[bounds], axis=0)  # (segments, joints)
    classes = [tuple(1 if d > 0 else 3 for d in row) for row in steps]
    ours = project_onto_primitives(q, _segments(bounds, classes), HZ)
    np.testing.assert_allclose(ours, ref, atol=1e-9)
    # and it is closer to the signal than any nearby function of the same family
    best = np.sum((ours - q) ** 2)
    for _ in range(20):
        knot_vals = ours[bounds] + rng.normal(scale=0.01, size=(len(bounds), 3))
        other = np.column_stack([np.interp(t, bounds, knot_vals[:, j]) for j in range(3)])
        assert np.sum((other - q) ** 2) > best


def test_a_ramp_that_would_go_against_its_class_is_held():
    """A joint called rising (class 1) over a segment where it falls a little (what a
    disagreement between demonstrations leaves in the average) is held there, not lowered."""
    t = np.arange(301, dtype=float)
    y = np.interp(t, [0, 100, 200, 300], [0.0, 0.5, 0.48, 0.9])
    q = np.column_stack([y, np.zeros_like(y), np.zeros_like(y)])
    segs = _segments([0, 100, 200, 300], [(1, 2, 2), (1, 2, 2), (1, 2, 2)])
    out = project_onto_primitives(q, segs, HZ)
    assert np.all(np.diff(out[:, 0]) >= 0)
    assert np.ptp(out[100:201, 0]) == 0.0
    # the other two ramps are then the least-squares fit with that segment held
    assert out[100, 0] == pytest.approx(0.49, abs=0.02)


def test_ramps_against_their_classes_are_the_exact_bounded_least_squares():
    """Three ramps that all come out the wrong way unconstrained: the result is the best of
    every choice of ramps to hold that keeps the others the right way (brute force over the
    choices), not simply all of them held."""
    from itertools import product

    t = np.arange(301, dtype=float)
    y = np.interp(t, [0, 100, 200, 300], [-0.8, 0.8, 0.3, 0.9])
    classes = [(3,), (1,), (3,)]
    segs = [
        Segment(k, b0 / HZ, b1 / HZ, c, ("j0",), (0.0,), "")
        for k, (b0, b1, c) in enumerate(zip([0, 100, 200], [100, 200, 300], classes, strict=True))
    ]
    out = project_onto_primitives(y[:, None], segs, HZ)[:, 0]
    steps = np.diff(out[[0, 100, 200, 300]])
    assert steps[0] <= 0 and steps[1] >= 0 and steps[2] <= 0
    best = np.inf
    for held in product([False, True], repeat=3):
        # knots joined by held segments share a value; least squares; keep if signs hold
        group = [0, 1, 2, 3]
        for k in range(3):
            if held[k]:
                group = [group[k] if g == group[k + 1] else g for g in group]
        names = sorted(set(group))
        basis = np.column_stack(
            [np.interp(t, [0, 100, 200, 300], [1.0 * (g == n) for g in group]) for n in names]
        )
        fit = basis @ np.linalg.lstsq(basis, y, rcond=None)[0]
        d = np.diff(fit[[0, 100, 200, 300]])
        if d[0] <= 1e-12 and d[1] >= -1e-12 and d[2] <= 1e-12:
            best = min(best, float(np.sum((fit - y) ** 2)))
    assert np.sum((out - y) ** 2) == pytest.approx(best, rel=1e-9)
    assert np.sum((out - y) ** 2) < 0.9 * np.sum((y - y.mean()) ** 2)  # not all held


def test_a_still_joint_is_held_exactly_and_a_nudge_is_taken_out():
    clean, bounds, classes = _ramps_and_holds()
    q = clean.copy()
    q[70:100, 0] += 0.05 * np.sin(np.linspace(0, np.pi, 30))  # joint 0 nudged where still
    q += np.random.default_rng(1).normal(scale=1e-3, size=q.shape)
    segs = _segments(bounds, classes)
    out = project_onto_primitives(q, segs, HZ)
    a, b = bounds[1], bounds[2]
    assert np.ptp(out[a : b + 1, 0]) == 0.0  # held over the whole segment
    assert np.ptp(out[bounds[3] :], axis=0).max() == 0.0  # the final hold: every joint
    assert np.abs(out - clean).max() < 0.25 * np.abs(q - clean).max()
    assert np.sqrt(np.mean((out - clean) ** 2)) < 0.5 * np.sqrt(np.mean((q - clean) ** 2))


@pytest.mark.parametrize("offset", [-4, -2, 3, 5])
def test_a_boundary_placed_off_the_corner_moves_back_to_it(offset):
    q, bounds, classes = _ramps_and_holds()
    moved = list(bounds)
    moved[2] += offset  # the corner at sample 140, as a late or early classification finds it
    out, fitted = fit_primitives(q, _segments(moved, classes), hz=HZ)
    assert round(fitted[2].start * HZ) == bounds[2]
    assert fitted[1].end == fitted[2].start
    np.testing.assert_allclose(out, q, atol=1e-9)


def test_a_boundary_moves_at_most_max_shift_and_keeps_the_minimum_duration():
    q, bounds, classes = _ramps_and_holds()
    moved = list(bounds)
    moved[2] += 15  # further off than the 5 samples a boundary may move in all
    out, fitted = fit_primitives(q, _segments(moved, classes), hz=HZ, max_shift=0.05)
    assert round(fitted[2].start * HZ) == moved[2] - 5  # as far towards the corner as allowed
    # the 0.5 s segment 2 cannot shrink below 0.45 s, whatever fits best
    out, fitted = fit_primitives(q, _segments(bounds, classes), hz=HZ, min_duration=0.45)
    assert all(s.duration >= 0.45 - 1e-9 for s in fitted[:-1])


def test_the_learned_motion_moves_only_the_joints_its_segments_name():
    """On the bundled demonstrations: a joint called still in a segment does not move in L
    there, L keeps within the joint speed limits, and the projection brings L closer to the
    gold standard than the DBA average it comes from."""
    from baxter_tutor.data import default_demos, gold_trajectory

    demos = default_demos()
    lm = learn_motion(demos)
    raw = learn_motion(demos, project=False)
    q = lm.trajectory.positions
    assert [s.classes for s in lm.segments] == [s.classes for s in raw.segments]
    for s in lm.segments:
        a, b = round(s.start * HZ), round(s.end * HZ)
        for j, c in enumerate(s.classes):
            if c == 2:
                assert np.ptp(q[a : b + 1, j]) == 0.0, (s.index, j)
                assert s.displacement[j] == 0.0
    speed = np.abs(np.diff(q, axis=0)).max(axis=0) * HZ
    assert np.all(speed <= velocity_for(lm.trajectory.joint_names))
    gold = gold_trajectory().arm("left")
    assert dtw_rmse(lm.trajectory, gold) < dtw_rmse(raw.trajectory, gold)
    assert lm.trajectory.rmse(gold) <= raw.trajectory.rmse(gold)


def _rounded_corners(seed: int) -> tuple[np.ndarray, list[Segment], np.ndarray]:
    """A noisy motion whose corners are rounded (a sum of time-shifted copies, as an average
    of demonstrations is), the segments a classification would give (boundaries a few samples
    off the corners), and the clean motion."""
    clean, bounds, classes = _ramps_and_holds()
    rng = np.random.default_rng(seed)
    a, b = (int(v) for v in rng.integers(1, 7, size=2))
    shifted = []
    for shift in (-a, -b, b, a):  # demonstrations early and late by as much: centred
        x = np.roll(clean, shift, axis=0)
        if shift > 0:
            x[:shift] = clean[0]
        else:
            x[shift:] = clean[-1]
        shifted.append(x)
    q = np.mean(shifted, axis=0) + rng.normal(scale=2e-3, size=clean.shape)
    off = [bounds[0]] + [b + int(rng.integers(-4, 5)) for b in bounds[1:-1]] + [bounds[-1]]
    return q, _segments(off, classes), clean


@pytest.mark.parametrize("seed", range(6))
def test_fitting_the_corner_times_lowers_the_error_and_keeps_the_segments_sound(seed):
    q, segs, clean = _rounded_corners(seed)
    plain = project_onto_primitives(q, segs, HZ)
    out, fitted = fit_primitives(q, segs, hz=HZ)
    assert np.sum((out - q) ** 2) <= np.sum((plain - q) ** 2)
    assert np.sqrt(np.mean((out - clean) ** 2)) < np.sqrt(np.mean((q - clean) ** 2))
    # the corners end up nearer the true ones (samples 60, 140, 190) than the classification's
    true = np.array([60, 140, 190])
    given = np.array([round(s.start * HZ) for s in segs[1:]])
    found = np.array([round(s.start * HZ) for s in fitted[1:]])
    assert np.abs(found - true).sum() <= np.abs(given - true).sum()
    # ordered, contiguous, none shorter than the minimum it had, the first and last kept
    assert fitted[0].start == segs[0].start and fitted[-1].end == segs[-1].end
    assert all(a.end == b.start for a, b in zip(fitted, fitted[1:], strict=False))
    assert all(s.duration >= min(0.2, o.duration) - 1e-9 for s, o in zip(fitted, segs, strict=True))
    for s, o in zip(fitted, segs, strict=True):
        assert abs(s.start - o.start) <= 0.2 + 1e-9 and s.classes == o.classes
        a, b = round(s.start * HZ), round(s.end * HZ)
        np.testing.assert_allclose(s.displacement, out[b] - out[a], atol=1e-12)
        for j, c in enumerate(s.classes):
            d = s.displacement[j]
            assert (c == 2 and d == 0.0) or (c == 1 and d >= 0) or (c == 3 and d <= 0)


def test_segments_on_a_clock_that_does_not_start_at_zero():
    q, bounds, classes = _ramps_and_holds()
    late = [
        Segment(s.index, s.start + 5.0, s.end + 5.0, s.classes, s.joint_names, s.displacement, "")
        for s in _segments(bounds, classes)
    ]
    moved = list(late)
    moved[2] = dataclasses.replace(late[2], start=late[2].start + 0.03, end=late[2].end)
    moved[1] = dataclasses.replace(late[1], start=late[1].start, end=late[1].end + 0.03)
    np.testing.assert_allclose(project_onto_primitives(q, late, HZ), q, atol=1e-12)
    out, fitted = fit_primitives(q, moved, hz=HZ)
    assert fitted[2].start == pytest.approx(5.0 + bounds[2] / HZ)
    assert fitted[0].start == 5.0 and fitted[-1].end == late[-1].end
    np.testing.assert_allclose(out, q, atol=1e-9)


def test_degenerate_inputs():
    q, bounds, classes = _ramps_and_holds()
    one = _segments([0, len(q) - 1], [(1, 3, 1)])
    out, fitted = fit_primitives(q, one, hz=HZ)  # one segment: a straight line per joint
    assert np.allclose(np.diff(out, n=2, axis=0), 0.0, atol=1e-12)
    assert fitted[0].start == one[0].start and fitted[0].end == one[0].end
    single = q[:, :1]  # one joint
    segs1 = [
        Segment(s.index, s.start, s.end, s.classes[:1], ("j0",), (0.0,), "")
        for s in _segments(bounds, classes)
    ]
    np.testing.assert_allclose(project_onto_primitives(single, segs1, HZ), single, atol=1e-12)
    np.testing.assert_array_equal(fit_primitives(q[:1], one, hz=HZ)[0], q[:1])  # n < 2
    # a segment shorter than a sample keeps its exact times
    tiny = _segments([0, 60, 140, 190, 300], classes)
    tiny.insert(2, Segment(2, 1.4, 1.403, (2, 2, 2), NAMES, (0.0,) * 3, ""))
    tiny[1] = dataclasses.replace(tiny[1], start=0.6, end=1.4)
    tiny[3] = dataclasses.replace(tiny[3], start=1.403, end=1.9)
    out, fitted = fit_primitives(q, tiny, hz=HZ)
    assert (fitted[2].start, fitted[2].end) == (1.4, 1.403)
    with pytest.raises(ValueError, match="out of order"):
        project_onto_primitives(q, list(reversed(_segments(bounds, classes))), HZ)
