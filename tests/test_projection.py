"""Projection of the average onto its primitives, only where that is true to it: exact on
ramps and holds, the least-squares spline, the spread, the end poses, the speed bound, and
on real recordings (oscillations not flattened, start pose kept, no invented turns)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import make_lsq_spline

from baxter_tutor.learning.projection import fit_primitives, segment_bounds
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
    out, fitted, kept = fit_primitives(q, segs, hz=HZ)
    np.testing.assert_allclose(out, q, atol=1e-12)
    assert kept.all()
    assert [s.start for s in fitted] == [s.start for s in segs]
    assert fitted[1].displacement == pytest.approx((0.0, 0.4, 0.0), abs=1e-12)
    assert fitted[1].displacement[0] == 0.0  # a held joint is exactly still


def test_where_everything_fits_it_is_the_least_squares_linear_spline():
    """With a tolerance that lets every ramp through, L is the least-squares linear spline
    with knots at the boundaries, its two end knots pinned to the signal: checked against a
    dense least squares over the hat basis (numpy's lstsq), and without the pins against
    scipy's make_lsq_spline."""
    rng = np.random.default_rng(4)
    n = 400
    bounds = [0, 50, 170, 260, n - 1]
    t = np.arange(n, dtype=float)
    q = np.column_stack([np.sin(t / 40 + j) + rng.normal(scale=0.05, size=n) for j in range(3)])
    eye = np.eye(len(bounds))
    basis = np.column_stack([np.interp(t, bounds, eye[k]) for k in range(len(bounds))])
    ref = np.empty_like(q)
    for j in range(3):
        inner, *_ = np.linalg.lstsq(
            basis[:, 1:-1], q[:, j] - basis[:, 0] * q[0, j] - basis[:, -1] * q[-1, j], rcond=None
        )
        ref[:, j] = basis @ np.r_[q[0, j], inner, q[-1, j]]
    classes = [tuple(1 if d > 0 else 3 for d in row) for row in np.diff(ref[bounds], axis=0)]
    out, _, kept = fit_primitives(q, _segments(bounds, classes), tolerance=10.0)
    assert kept.all()
    np.testing.assert_allclose(out, ref, atol=1e-9)
    knots = np.r_[bounds[0], bounds, bounds[-1]].astype(float)
    free = np.column_stack([make_lsq_spline(t, q[:, j], knots, k=1)(t) for j in range(3)])
    assert np.sum((free - q) ** 2) <= np.sum((out - q) ** 2)  # pins cost a little fit


def test_ramps_are_kept_only_within_the_demonstrations_spread():
    """A rounded corner within the spread: ramps and holds. A half sine (an oscillation)
    whose demonstrations agree closely: the average is kept, not a ramp."""
    t = np.arange(301, dtype=float)
    corner = np.interp(t, [0, 100, 200, 300], [0.0, 0.0, 0.5, 0.5])
    rounded = np.convolve(np.pad(corner, 10, mode="edge"), np.ones(21) / 21, "valid")
    wave = 0.3 * np.sin(np.pi * np.clip(t - 100, 0, 100) / 100)  # one half-cycle, up and down
    q = np.column_stack([rounded, wave, np.full_like(t, 0.2)])
    segs = _segments([0, 100, 150, 200, 300], [(2, 2, 2), (1, 1, 2), (1, 3, 2), (2, 2, 2)])
    spread = np.full(q.shape, 0.02)
    out, _, kept = fit_primitives(q, segs, spread=spread)
    assert kept[:, 0].all() and kept[:, 2].all()
    assert np.ptp(out[:100, 0]) == 0.0 and np.ptp(out[200:, 0]) == 0.0
    assert not kept[1:3, 1].any()  # the half sine is no pair of ramps within 0.02 rad
    assert np.abs(out[:, 1] - wave).max() <= 0.02 + 1e-12  # within the spread
    # with a wide spread (demonstrations that disagree) the ramps are taken
    _, _, loose = fit_primitives(q, segs, spread=np.full(q.shape, 0.1))
    assert loose.all()


def test_the_first_and_last_pose_are_the_averages():
    q, bounds, classes = _ramps_and_holds()
    q = q + np.random.default_rng(2).normal(0, 0.003, q.shape)
    out, _, _ = fit_primitives(q, _segments(bounds, classes), spread=np.full(q.shape, 0.01))
    np.testing.assert_array_equal(out[0], q[0])
    np.testing.assert_array_equal(out[-1], q[-1])
    assert np.abs(np.diff(out, axis=0)).max() < 0.02  # continuous: no jump anywhere


def test_no_ramp_is_faster_than_the_demonstrations_or_against_its_class():
    t = np.arange(301, dtype=float)
    y = np.interp(t, [0, 100, 120, 300], [0.0, 0.0, 0.3, 0.3])  # 1.5 rad/s over 0.2 s
    falling = np.interp(t, [0, 100, 200, 300], [0.0, 0.5, 0.48, 0.9])  # class 1, falls a bit
    q = np.column_stack([y, falling, np.zeros_like(t)])
    segs = _segments([0, 100, 120, 200, 300], [(2, 1, 2), (1, 1, 2), (2, 1, 2), (2, 1, 2)])
    _, _, fast = fit_primitives(q, segs, max_speed=np.array([1.0, 9.0, 9.0]), tolerance=1.0)
    assert not fast[1, 0]  # 1.5 rad/s against a 1.0 rad/s peak
    out, _, ok = fit_primitives(q, segs, max_speed=np.array([2.0, 9.0, 9.0]), tolerance=1.0)
    assert ok[1, 0]
    assert not ok[2, 1] or np.all(np.diff(out[120:201, 1]) >= -1e-12)


def test_degenerate_inputs():
    q = np.zeros((5, 3))
    out, segs, kept = fit_primitives(q, [])
    assert segs == [] and kept.shape == (0, 3)
    with pytest.raises(ValueError, match="shape"):
        fit_primitives(np.zeros(5), _segments([0, 4], [(2, 2, 2)]))
    with pytest.raises(ValueError, match="spread"):
        fit_primitives(np.zeros((5, 3)), _segments([0, 4], [(2, 2, 2)]), spread=np.zeros((4, 3)))


@pytest.fixture(scope="module")
def real_learned():
    """L learned from four jittered copies of the real oscillation (the s0 sweeps), and the
    copies."""
    import real_recordings as real

    from baxter_tutor.learning.pipeline import learn_motion
    from baxter_tutor.learning.synthetic import perturb

    traj = real.load(real.WAVE).slice(*real.WAVE_SPAN)
    demos = [perturb(traj, seed)[0] for seed in range(4)]
    return learn_motion(demos, arm="left"), demos


def test_on_a_real_oscillation_the_sweeps_are_not_flattened(real_learned):
    """No segment of s0 is a ramp where the real sweep is a half sine, the learned motion
    follows the sweeps, starts where every copy starts and turns nowhere they do not."""
    import real_recordings as real

    from baxter_tutor.learning.metrics import dtw_rmse

    lm, demos = real_learned
    L = lm.trajectory
    s0 = L.joint_names.index("left_s0")
    ref = real.load(real.WAVE).slice(*real.WAVE_SPAN).arm("left").relative()
    assert dtw_rmse(L, ref) < 0.005
    # the sweeps are half sines: no moving segment of s0 is replaced by a ramp
    moving_s0 = [k for k, s in enumerate(lm.segments) if s.classes[s0] != 2]
    assert moving_s0 and not lm.projected[moving_s0, s0].any()
    assert np.ptp(L.positions[:, s0]) == pytest.approx(np.ptp(ref.positions[:, s0]), abs=0.03)
    starts = np.array([d.arm("left").positions[0] for d in demos])
    assert np.all(np.abs(L.positions[0] - starts.mean(axis=0)) < 0.01)
    # turns: s0 reverses where the recording does, and only there
    from baxter_tutor.learning.segmentation import estimate_velocity, uniform

    def turns(q: np.ndarray) -> np.ndarray:
        v = estimate_velocity(q, 100, 0.25)[:, 0]
        fast = np.flatnonzero(np.abs(v) > 0.1)
        flips = np.flatnonzero(np.diff(np.sign(v[fast])) != 0)
        return fast[flips] / 100

    ours, theirs = turns(L.positions[:, [s0]]), turns(uniform(ref).positions[:, [s0]])
    assert len(ours) == len(theirs) >= 2
    assert np.allclose(ours, theirs, atol=0.3)
    # every ramp kept is no faster than the fastest copy (Savitzky-Golay peak speed)

    peak = np.max(
        [np.abs(estimate_velocity(d.arm("left").positions)).max(axis=0) for d in demos], axis=0
    )
    bounds = segment_bounds(lm.segments, L.n_steps)
    slope = (
        np.abs(np.diff(L.positions[bounds], axis=0)) / np.maximum(np.diff(bounds), 1)[:, None] * 100
    )
    assert np.all(
        slope[lm.projected] <= peak[None, :].repeat(len(lm.segments), 0)[lm.projected] + 1e-9
    )
