"""The immutable Trajectory and the two error measures defined in docs/metrics.md."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from baxter_tutor.learning.metrics import dtw_rmse
from baxter_tutor.robot.trajectory import Trajectory

NAMES = ("left_s0", "left_s1")


def _line(n: int = 11, t0: float = 0.0, dt: float = 0.1, slope=(1.0, -2.0)) -> Trajectory:
    t = t0 + dt * np.arange(n)
    pos = np.column_stack([s * (t - t0) for s in slope])
    return Trajectory(t, pos, NAMES, {"left": np.linspace(100, 0, n)})


# ------------------------------------------------------------------ immutability
def test_arrays_are_read_only_copies():
    times = np.arange(5) * 0.1
    pos = np.zeros((5, 2))
    grip = np.full(5, 100.0)
    traj = Trajectory(times, pos, NAMES, {"left": grip})
    pos[0, 0] = 9.0
    times[0] = -1.0
    grip[0] = 0.0
    assert traj.positions[0, 0] == 0.0 and traj.times[0] == 0.0 and traj.grippers["left"][0] == 100
    for arr in (traj.times, traj.positions, traj.grippers["left"]):
        with pytest.raises(ValueError):
            arr[0] = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        traj.times = np.zeros(5)  # type: ignore[misc]


def test_operations_return_new_trajectories_and_leave_the_source_alone():
    traj = _line()
    before = traj.positions.copy()
    for other in (traj.resample(50), traj.slice(0.2, 0.7), traj.concatenate(traj), traj.shifted(1)):
        assert other is not traj
    assert np.array_equal(traj.positions, before)


def test_constructor_rejects_inconsistent_input():
    with pytest.raises(ValueError, match="increase strictly"):
        Trajectory([0.0, 0.1, 0.1], np.zeros((3, 2)), NAMES)
    with pytest.raises(ValueError, match="does not match"):
        Trajectory([0.0, 0.1], np.zeros((3, 2)), NAMES)
    with pytest.raises(ValueError, match="joint names"):
        Trajectory([0.0, 0.1], np.zeros((2, 3)), NAMES)
    with pytest.raises(ValueError, match="gripper"):
        Trajectory([0.0, 0.1], np.zeros((2, 2)), NAMES, {"left": np.zeros(3)})


def test_basic_facts_and_selection():
    traj = _line(t0=0.41)
    assert (traj.n_steps, traj.n_joints, len(traj)) == (11, 2, 11)
    assert traj.start == 0.41 and traj.duration == pytest.approx(1.0)
    assert traj.short_names == ("s0", "s1") and traj.sides == ("left",)
    assert np.array_equal(traj.column("s1"), traj.positions[:, 1])
    sel = traj.select(["left_s1"])
    assert sel.joint_names == ("left_s1",) and set(sel.grippers) == {"left"}
    assert traj.relative().start == 0.0


# ------------------------------------------------------------------ time operations
def test_resample_at_a_rate_keeps_start_and_is_exact_for_linear_motion():
    traj = _line(n=11, t0=0.41, dt=0.1)  # 1 s long
    r = traj.resample(100)
    assert r.n_steps == 101 and r.start == traj.start
    assert np.allclose(np.diff(r.times), 0.01)
    assert np.allclose(r.positions[:, 0], r.times - 0.41)
    assert np.allclose(r.positions[:, 1], -2 * (r.times - 0.41))
    assert np.allclose(r.grippers["left"], 100 - 100 * (r.times - 0.41))


def test_resample_to_n_samples_spans_the_same_interval():
    traj = _line()
    r = traj.resample(n=4)
    assert np.allclose(r.times, [0.0, 1 / 3, 2 / 3, 1.0])
    assert np.array_equal(r.positions[[0, -1]], traj.positions[[0, -1]])
    with pytest.raises(ValueError):
        traj.resample(n=1)
    with pytest.raises(ValueError):
        traj.resample(hz=0)


def test_resample_never_leaves_the_range_of_the_source():
    rng = np.random.default_rng(0)
    t = np.cumsum(rng.uniform(0.001, 0.05, 200))
    traj = Trajectory(t, rng.uniform(-1, 1, (200, 2)), NAMES)
    r = traj.resample(333)
    assert r.positions.min() >= traj.positions.min() and r.positions.max() <= traj.positions.max()


def test_slice_interpolates_its_end_points():
    traj = _line()
    s = traj.slice(0.25, 0.75)
    assert s.start == 0.25 and s.end == 0.75
    assert np.allclose(s.times[1:-1], [0.3, 0.4, 0.5, 0.6, 0.7])
    assert np.allclose(s.positions[:, 0], s.times)
    clipped = traj.slice(-5, 0.5)
    assert clipped.start == 0.0
    with pytest.raises(ValueError):
        traj.slice(0.5, 0.5)
    with pytest.raises(ValueError):
        traj.slice(2.0, 3.0)


def test_concatenate_appends_after_a_gap():
    a = _line(n=3)
    b = _line(n=2, t0=7.0)
    c = a.concatenate(b)
    assert np.allclose(c.times, [0.0, 0.1, 0.2, 0.21, 0.31])
    assert np.array_equal(c.positions, np.vstack([a.positions, b.positions]))
    assert c.grippers["left"].shape == (5,)
    assert np.allclose(a.concatenate(b, gap=1.0).times[3], 1.2)
    with pytest.raises(ValueError):
        a.concatenate(a.select(["left_s0"]))


def test_velocities_of_linear_and_quadratic_motion():
    traj = _line(slope=(0.5, -1.5))
    assert np.allclose(traj.velocities(), [[0.5, -1.5]] * traj.n_steps)
    t = np.linspace(0, 1, 101)
    quad = Trajectory(t, np.column_stack([t**2, t]), NAMES)
    assert np.allclose(quad.velocities()[1:-1, 0], 2 * t[1:-1])
    single = Trajectory([0.0], [[1.0, 2.0]], NAMES)
    assert np.array_equal(single.velocities(), np.zeros((1, 2)))


# ------------------------------------------------------------------ error measures
def _wave(n: int, warp=None, offset: float = 0.0, duration: float = 2.0, t0: float = 0.0):
    u = np.linspace(0, 1, n)
    w = u if warp is None else warp(u)
    pos = np.column_stack([np.sin(2 * np.pi * w), np.cos(3 * np.pi * w)]) + offset
    return Trajectory(t0 + duration * u, pos, NAMES)


def test_rmse_of_identical_and_offset_motion():
    a = _wave(200)
    assert a.rmse(a) == 0.0
    assert a.rmse(_wave(200, offset=0.1)) == pytest.approx(0.1)
    per = a.rmse(Trajectory(a.times, a.positions + [0.3, -0.4], NAMES), per_joint=True)
    assert per.shape == (2,) and np.allclose(per, [0.3, 0.4])


def test_rmse_is_time_normalised():
    # the same motion recorded slower, later and with more samples compares as identical
    a = _wave(200, duration=2.0)
    b = _wave(301, duration=3.0, t0=5.0)
    assert a.rmse(b) == pytest.approx(0.0, abs=1e-3)


def test_rmse_uses_shared_joints_only():
    a = _wave(100)
    extra = Trajectory(a.times, np.column_stack([a.positions, np.ones(100)]), (*NAMES, "left_e0"))
    assert a.rmse(extra) == pytest.approx(0.0)
    with pytest.raises(ValueError, match="share no joint"):
        a.rmse(Trajectory(a.times, a.positions, ("right_s0", "right_s1")))


def _brute_dtw(a: np.ndarray, b: np.ndarray) -> list[tuple[int, int]]:
    """Textbook O(n m) DTW with squared Euclidean cost, back-tracked."""
    n, m = len(a), len(b)
    acc = np.full((n + 1, m + 1), np.inf)
    acc[0, 0] = 0.0
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            d = float(np.sum((a[i - 1] - b[j - 1]) ** 2))
            acc[i, j] = d + min(acc[i - 1, j - 1], acc[i - 1, j], acc[i, j - 1])
    i, j, path = n, m, []
    while (i, j) != (0, 0):
        path.append((i - 1, j - 1))
        step = np.argmin([acc[i - 1, j - 1], acc[i - 1, j], acc[i, j - 1]])
        i, j = (i - 1, j - 1) if step == 0 else (i - 1, j) if step == 1 else (i, j - 1)
    return path[::-1]


def test_dtw_rmse_matches_its_definition():
    rng = np.random.default_rng(4)
    a = Trajectory(np.arange(25) * 0.1, rng.normal(size=(25, 2)), NAMES)
    b = Trajectory(np.arange(31) * 0.1, rng.normal(size=(31, 2)), NAMES)
    path = np.array(_brute_dtw(a.positions, b.positions))
    d = a.positions[path[:, 0]] - b.positions[path[:, 1]]
    assert dtw_rmse(a, b) == pytest.approx(float(np.sqrt(np.mean(d**2))), rel=1e-12)
    assert np.allclose(dtw_rmse(a, b, per_joint=True), np.sqrt(np.mean(d**2, axis=0)))


def test_dtw_rmse_of_identical_and_time_warped_motion():
    a = _wave(300)
    assert dtw_rmse(a, a) == 0.0
    warped = _wave(260, warp=lambda u: u**1.6)  # same path, very different timing
    assert a.rmse(warped) > 0.2  # time-normalised RMSE sees the timing
    assert dtw_rmse(a, warped) < 0.03  # the aligned error sees (almost) only the shape
    assert dtw_rmse(a, warped, radius=0.5) == pytest.approx(dtw_rmse(a, warped), rel=1e-9)
    per = dtw_rmse(a, warped, per_joint=True)
    assert per.shape == (2,) and np.all(per < 0.03)
