"""Projection of a motion onto its primitives: exact on ramps and holds, least squares,
boundary times fitted; and on the learned motion of the bundled demonstrations."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import make_lsq_spline

from baxter_tutor.joints import velocity_for
from baxter_tutor.learning.pipeline import learn_motion
from baxter_tutor.learning.projection import (
    fit_primitives,
    project_onto_primitives,
    segment_bounds,
)
from baxter_tutor.learning.segmentation import Segment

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
    """Where every joint moves in every segment, the projection is the least-squares linear
    spline with knots at the boundaries (scipy's make_lsq_spline, an independent solver)."""
    rng = np.random.default_rng(4)
    n = 400
    bounds = [0, 50, 170, 260, n - 1]
    t = np.arange(n, dtype=float)
    q = np.column_stack([np.sin(t / 40 + j) + rng.normal(scale=0.05, size=n) for j in range(3)])
    segs = _segments(bounds, [(1, 3, 1), (3, 1, 3), (1, 1, 1), (3, 3, 3)])
    ours = project_onto_primitives(q, segs, HZ)
    knots = np.r_[bounds[0], bounds, bounds[-1]].astype(float)
    for j in range(3):
        ref = make_lsq_spline(t, q[:, j], knots, k=1)(t)
        np.testing.assert_allclose(ours[:, j], ref, atol=1e-9)
    # and it is closer to the signal than any nearby function of the same family
    best = np.sum((ours - q) ** 2)
    for _ in range(20):
        knot_vals = ours[bounds] + rng.normal(scale=0.01, size=(len(bounds), 3))
        other = np.column_stack([np.interp(t, bounds, knot_vals[:, j]) for j in range(3)])
        assert np.sum((other - q) ** 2) > best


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
    assert lm.trajectory.dtw_rmse(gold) < raw.trajectory.dtw_rmse(gold)
    assert lm.trajectory.rmse(gold) <= raw.trajectory.rmse(gold)
