"""Segmentation: motions with known boundaries, the per-joint run rules, the joints combined,
pieces merged for the dialogue, noise-adaptive velocity, words, F1."""

from __future__ import annotations

import numpy as np
import pytest

from baxter_tutor.learning.describe import describe, joint_word
from baxter_tutor.learning.evaluation import change_point_f1, interior, match_boundaries
from baxter_tutor.learning.segmentation import (
    change_points,
    combine_joints,
    estimate_velocity,
    joint_runs,
    merge_pieces,
    position_noise,
    segment_trajectory,
    uniform,
    unique_classes,
    velocity_windows,
)
from baxter_tutor.learning.synthetic import random_script, simulate, true_boundaries
from baxter_tutor.robot.joints import joint_names
from baxter_tutor.robot.trajectory import Trajectory


def test_known_motion_gives_its_boundaries_and_classes():
    # s1 up for 1 s, pause, e1 bends while s0 swings out, pause, e1 straightens
    script = [((1,), (-1,), 1.0), ((3, 0), (1, 1), 1.2), ((3,), (-1,), 0.8)]
    traj, inputs = simulate(script, seed=3)
    segs = segment_trajectory(traj)
    truth = interior(true_boundaries(inputs), traj.start, traj.end)
    score = change_point_f1(change_points(segs), truth, tolerance=0.2)
    assert score.f1 == 1.0
    moving = [s for s in segs if s.moving]
    assert [s.moving for s in moving] == [("left_s1",), ("left_s0", "left_e1"), ("left_e1",)]
    assert [s.description for s in moving] == ["s1 up", "s0 out, e1 bends", "e1 straightens"]
    assert moving[0].classes == (2, 3, 2, 2, 2, 2, 2)
    # displacement: s1 goes up by rate x duration (about 0.4 rad)
    expected = inputs[0].rates[1] * (inputs[0].end - inputs[0].start)
    assert moving[0].displacement[1] == pytest.approx(expected, rel=0.1)
    assert segs[0].start == traj.start and segs[-1].end == traj.end
    assert all(a.end == b.start for a, b in zip(segs, segs[1:], strict=False))
    hold = (2,) * 7
    assert unique_classes(segs) == [hold, moving[0].classes, moving[1].classes, moving[2].classes]
    assert len(segs) == 7  # hold, s1, hold, s0+e1, hold, e1, hold


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_joystick_motions_score_high(seed):
    rng = np.random.default_rng(seed)
    traj, inputs = simulate(random_script(rng, 14), seed=seed)
    segs = segment_trajectory(traj)
    truth = interior(true_boundaries(inputs), traj.start, traj.end)
    assert change_point_f1(change_points(segs), truth).f1 >= 0.95


def test_unique_classes_keeps_first_appearance_order():
    traj, _ = simulate([((0,), (1,), 1.0), ((0,), (1,), 1.0)], seed=0)
    segs = segment_trajectory(traj, joints=["left_s0", "left_s1"])
    assert [s.classes for s in segs] == [(2, 2), (1, 2), (2, 2), (1, 2), (2, 2)]
    assert unique_classes(segs) == [(2, 2), (1, 2)]


def test_segment_json_shape():
    traj, _ = simulate([((1,), (1,), 1.0)], seed=1)
    seg = segment_trajectory(traj)[1]
    js = seg.to_json()
    assert set(js) == {"index", "start", "end", "joints", "classes", "displacement", "description"}
    assert js["joints"][1] == "left_s1" and js["classes"][1] == 1 and js["description"] == "s1 down"
    assert len(js["displacement"]) == 7


def test_words_follow_the_fk_signs():
    assert joint_word("left_s1", 3) == "s1 up" and joint_word("left_s1", 1) == "s1 down"
    assert joint_word("left_e1", 1) == "e1 bends" and joint_word("left_e1", 3) == "e1 straightens"
    assert joint_word("left_s0", 1) == "s0 out" and joint_word("right_s0", 1) == "s0 in"
    assert joint_word("left_w1", 1) == "w1 pitches down" and joint_word("w0", 3) == "w0 rolls cw"
    assert describe((2, 2), ("left_s0", "left_s1")) == "hold still"


def test_velocity_estimate_is_exact_on_lines_and_quiet_on_noise():
    t = np.arange(300) / 100
    x = np.column_stack([0.3 * t, -0.2 * t + 1])
    np.testing.assert_allclose(estimate_velocity(x), [[0.3, -0.2]] * 300, atol=1e-9)
    noise = np.random.default_rng(0).normal(0, 1e-3, (3000, 1))
    smooth = estimate_velocity(noise).std()
    central = np.gradient(noise[:, 0], 0.01).std()
    assert smooth < central / 5


def test_f1_one_to_one_matching_with_tolerance():
    assert change_point_f1([1.0, 1.05], [1.0]).precision == 0.5  # one true point, one match
    assert change_point_f1([1.0, 2.0], [1.19, 2.3]).f1 == 0.5
    assert change_point_f1([], []).f1 == 1.0 and change_point_f1([1.0], []).f1 == 0.0
    assert match_boundaries([0.9, 1.1], [1.0, 1.25]) == [(0, 0), (1, 1)]


def test_non_uniform_recording_is_resampled():
    traj, inputs = simulate([((1,), (-1,), 1.0)], seed=2)
    jitter = traj.times + np.random.default_rng(0).uniform(0, 0.004, traj.n_steps)
    jitter[0] = traj.times[0]
    irregular = Trajectory(np.sort(jitter), traj.positions, traj.joint_names)
    segs = segment_trajectory(irregular)
    assert len(segs) == 3 and segs[1].moving == ("left_s1",)


@pytest.mark.parametrize("expert", ["E03", "E06"])
def test_single_demonstrations_of_the_cohort_find_the_true_boundaries(expert):
    """The issue's measure on the real simulated experts (the least and the most skilled)."""
    from baxter_tutor.study.experts import cohort
    from baxter_tutor.study.experts import true_boundaries as expert_boundaries

    rec = next(r for r in cohort() if r.expert_id == expert)
    scores = []
    for d in rec.demos:
        tr = d.trajectory.arm("left")
        truth = interior(expert_boundaries(d), tr.start, tr.end)
        scores.append(change_point_f1(change_points(segment_trajectory(tr)), truth, 0.2).f1)
    assert np.mean(scores) >= 0.95 and min(scores) >= 0.9


def _line_motion(rates_and_durations, hz=100, noise=0.0, seed=0):
    """One joint driven by piecewise-constant velocities ``[(rate, duration), ...]``:
    positions (n,) and the exact velocity (n,)."""
    v = np.concatenate([np.full(int(round(d * hz)), r) for r, d in rates_and_durations])
    q = np.cumsum(v) / hz + np.random.default_rng(seed).normal(0, noise, v.size)
    return q, v


def test_a_wave_gives_one_run_per_half_cycle():
    """Opposite runs joined at a reversal (no hold between them) are split where the speed is
    least: one run per half-cycle, the boundary at the turning point."""
    t = np.arange(600) / 100
    v = np.where((t > 1) & (t < 5), 0.8 * np.sin(2 * np.pi * (t - 1) / 2), 0.0)
    q = np.cumsum(v) / 100
    c = np.where(v > 0.05, 1, np.where(v < -0.05, 3, 2)).astype(np.int8)
    runs = joint_runs(c, v, q, noise=0.01, min_len=20)
    kinds = [int(k) for k in np.asarray(runs)[np.r_[True, runs[1:] != runs[:-1]]]]
    assert kinds == [2, 1, 3, 1, 3, 2]
    turns = np.flatnonzero((runs[1:] != runs[:-1]) & (runs[1:] != 2) & (runs[:-1] != 2)) + 1
    np.testing.assert_allclose(turns / 100, [2.0, 3.0, 4.0], atol=0.03)


def test_small_runs_are_still_and_short_holds_bridged():
    # a push, a 0.1 s hesitation, the push again; later a 0.01 rad twitch
    q, v = _line_motion(
        [(0, 0.5), (0.5, 0.6), (0, 0.1), (0.5, 0.6), (0, 1.0), (0.2, 0.05), (0, 0.5)]
    )
    c = np.where(v > 0.02, 1, 2).astype(np.int8)
    runs = joint_runs(c, v, q, noise=0.005, min_len=20)
    moving = np.flatnonzero(runs != 2)
    assert moving.min() < 55 and 160 < moving.max() < 180  # one input 0.5-1.8 s, bridged
    assert np.all(runs[185:] == 2)  # the 0.01 rad twitch is no input
    # the joint-level rule: a joint whose only run moves it 0.028 rad is still
    q2, v2 = _line_motion([(0, 0.5), (0.14, 0.2), (0, 0.5)])
    c2 = np.where(v2 > 0.02, 1, 2).astype(np.int8)
    assert np.any(joint_runs(c2, v2, q2, noise=0.005, min_len=20, min_excursion=0.025) != 2)
    assert np.all(
        joint_runs(c2, v2, q2, noise=0.005, min_len=20, min_excursion=0.025, joint_excursion=0.03)
        == 2
    )


def test_an_input_that_stops_ends_where_its_speed_has_halved():
    """A lagged arm (first-order lag, 0.15 s) keeps moving after the stick is released: the
    end is placed at the half maximum of the decline, 0.7 time constants after the release,
    not where the speed reaches the noise (several time constants later)."""
    hz, tau = 100, 0.15
    cmd = np.r_[np.zeros(50), np.full(100, 0.6), np.zeros(150)]
    v = np.zeros_like(cmd)
    for i in range(1, cmd.size):
        v[i] = v[i - 1] + (cmd[i] - v[i - 1]) / (tau * hz + 1)
    q = np.cumsum(v) / hz
    c = np.where(v > 0.01, 1, 2).astype(np.int8)
    runs = joint_runs(c, v, q, noise=0.003, min_len=20)
    end = np.flatnonzero(runs != 2).max() + 1
    assert abs(end / hz - (1.5 + tau * np.log(2))) < 0.03  # 1.5 s is the release
    assert np.flatnonzero(c != 2).max() / hz > 1.5 + 3 * tau  # the band crossing is far later
    start = np.flatnonzero(runs != 2).min()
    assert abs(start / hz - 0.5) < 0.03


def test_joints_combine_edges_closer_than_the_minimum_into_one_boundary():
    n = 400
    runs = np.full((n, 3), 2, dtype=np.int8)
    runs[100:300, 0] = 1
    runs[108:290, 1] = 3  # starts 0.08 s after joint 0, ends 0.1 s before it
    runs[350:365, 2] = 1  # a 0.15 s input alone: kept as a segment of the minimum duration
    starts, vecs = combine_joints(runs, 20)
    assert starts == [0, 104, 295, 348, 368]  # 0.2 s around the short input (3.5-3.65 s)
    assert vecs == [(2, 2, 2), (1, 3, 2), (2, 2, 2), (2, 2, 1), (2, 2, 2)]


def test_pieces_too_short_or_too_small_merge_into_the_most_similar_neighbour():
    hz = 100
    t = np.arange(500) / hz
    q = np.zeros((500, 2))
    q[:, 0] = np.clip(t - 1, 0, 2) * 0.5  # joint 0 rises 1-3 s by 1 rad
    q[:, 1] = np.where((t > 3.0) & (t < 3.5), (t - 3.0) * 0.02, 0.0).cumsum() / hz  # tiny
    u = Trajectory(t, q, ("left_s0", "left_s1"))
    from baxter_tutor.learning.segmentation import make_segments

    segs = make_segments(u, [0, 100, 300, 350, 400], [(2, 2), (1, 2), (2, 1), (2, 2), (2, 2)], 4.99)
    merged = merge_pieces(segs, u)
    assert [s.classes for s in merged] == [(2, 2), (1, 2), (2, 2)]
    assert [round(s.start, 2) for s in merged] == [0.0, 1.0, 3.0]
    # with noise above the first joint's move, its piece goes too
    big = np.full(q.shape, 2.0)
    assert [s.classes for s in merge_pieces(segs, u, noise=big)] == [(2, 2)]


def test_velocity_window_follows_the_noise():
    """Quiet recordings keep the shortest window; noisy ones get a longer one, so that the
    noise in the velocity stays near 0.005 rad/s (capped at 0.25 s)."""
    rng = np.random.default_rng(1)
    t = np.arange(2000) / 100
    for sd in (0.0002, 0.001, 0.002):
        tr = Trajectory(t, rng.normal(0, sd, (2000, 1)), ("left_s0",))
        est, rate = position_noise(tr)
        assert rate == 100 and est[0] == pytest.approx(sd, rel=0.1)
        w = velocity_windows(tr)[0]
        V = estimate_velocity(uniform(tr).positions, 100, w)
        if sd == 0.0002:
            assert w == pytest.approx(0.11)
        else:
            assert w > 0.11 and (V.std() < 0.0065 or w == pytest.approx(0.25))
    # a 32 Hz recording is read at its own rate (interpolation would hide its noise)
    slow = Trajectory(np.arange(400) / 32, rng.normal(0, 0.002, (400, 1)), ("left_s0",))
    est, rate = position_noise(slow)
    assert rate == pytest.approx(32) and est[0] == pytest.approx(0.002, rel=0.15)


def _two_joint_input(second: str) -> Trajectory:
    """s0 and s1 start together at 1 s; s1 stops at 1.75 s and s0 goes on to 2 s, the same
    way (``second="same"``) or turning back (``"back"``)."""
    t = np.arange(0, 3.0, 0.01)
    q = np.zeros((t.size, 7))

    def ramp(a: float, b: float, h: float) -> np.ndarray:
        return h * np.clip((t - a) / (b - a), 0, 1)

    q[:, 1] = ramp(1.0, 1.75, 0.375)
    if second == "same":
        q[:, 0] = ramp(1.0, 2.0, 0.5)
    else:
        q[:, 0] = ramp(1.0, 1.75, 0.375) - ramp(1.75, 2.0, 0.125)
    return Trajectory(t, q, tuple(joint_names("left")))


def test_a_staggered_end_joins_its_input_but_a_turn_back_stays_apart():
    """An input whose joints stop one after the other (s1 first, s0 0.25 s later, the same
    way) is one piece for the dialogue; s0 turning back after s1 stops is a piece of its own."""
    from baxter_tutor.learning.segmentation import merge_pieces

    same = _two_joint_input("same")
    segs = segment_trajectory(same)
    assert [s.moving for s in segs] == [(), ("left_s0", "left_s1"), ("left_s0",), ()]
    merged = merge_pieces(segs, same)
    assert [s.moving for s in merged] == [(), ("left_s0", "left_s1"), ()]
    assert merged[1].end == pytest.approx(2.0, abs=0.02)
    back = _two_joint_input("back")
    segs = segment_trajectory(back)
    assert len(merge_pieces(segs, back)) == len(segs) == 4


def test_position_noise_is_read_where_interpolation_does_not_hide_it():
    """A time-warped copy (samples 1/100 s +-5 % apart, as ``perturb`` makes) and a recorder
    that writes each value twice at 200 Hz both read the noise they carry: on the 100 Hz grid
    alone the warped copy read 0.6 of it (interpolation averages neighbours), on the raw
    samples alone the doubled recorder read about half."""
    from baxter_tutor.learning.synthetic import perturb

    rng = np.random.default_rng(3)
    t = np.arange(1500) / 100
    still = Trajectory(t, np.zeros((t.size, 1)), ("left_s0",))
    warped, _ = perturb(still, 7)
    assert position_noise(warped)[0][0] == pytest.approx(0.002, rel=0.1)
    t2 = np.arange(3000) / 200
    held = np.repeat(rng.normal(0, 0.001, 1500), 2).reshape(-1, 1)
    est, rate = position_noise(Trajectory(t2, held, ("left_s0",)))
    assert rate == 100 and est[0] == pytest.approx(0.001, rel=0.15)


def test_stability_looks_a_segment_up_at_its_warped_midpoint():
    """``synthetic.stability`` finds the copy's segment at the original's midpoint carried
    through the copy's warp, and compares only the segments over 0.3 s: segments cut at the
    warped times of fixed cuts agree; one whose joints differ in the copy does not."""
    from baxter_tutor.learning.synthetic import perturb, stability

    t = np.arange(1000) / 100
    traj = Trajectory(t, np.zeros((t.size, 1)), ("left_s0",))

    class Piece:
        def __init__(self, start: float, end: float, moving: tuple[str, ...]) -> None:
            self.start, self.end, self.moving = start, end, moving

    cuts = np.array([0.0, 3.0, 3.2, 7.0, 9.99])
    moves = [(), ("left_s0",), (), ("left_s0",)]
    warps = {}

    def seg(tr: Trajectory) -> list[Piece]:
        c = cuts if tr is traj else warps[tr.n_steps, float(tr.end)](cuts)
        m = list(moves) if tr is traj else [(), ("left_s0",), (), ()]
        return [Piece(x, y, k) for x, y, k in zip(c[:-1], c[1:], m, strict=True)]

    for seed in range(3):
        copy, forward = perturb(traj, seed)
        warps[copy.n_steps, float(copy.end)] = forward
    res = stability(traj, range(3), seg)
    assert [r.count_delta for r in res] == [0] * 3
    # the 0.2 s piece is not compared; the last differs in every copy
    assert all(r.agree == (True, True, False) for r in res)


def _excursion_by_steps(q, v, start, stop, sign, reach, half):
    """run_excursion's rule written out one sample at a time (the reference)."""
    n = q.size
    lo = max(0, start - half)
    while lo > 0 and start - lo < reach and sign * v[lo - 1] > 0:
        lo -= 1
    hi = min(stop - 1 + half, n - 1)
    while hi < n - 1 and hi - stop < reach and sign * v[hi + 1] > 0:
        hi += 1
    return abs(q[hi] - q[lo])


def test_run_excursion_widens_one_sample_at_a_time_while_the_sign_holds():
    from baxter_tutor.learning.segmentation import run_excursion

    rng = np.random.default_rng(11)
    for _ in range(3000):
        n = int(rng.integers(2, 40))
        q = rng.normal(size=n).cumsum()
        v = rng.normal(size=n) + rng.normal() * 2
        v[rng.random(n) < 0.2] = 0.0
        start = int(rng.integers(0, n))
        stop = int(rng.integers(start + 1, n + 1))
        sign, reach, half = (
            float(rng.choice([-1.0, 1.0])),
            int(rng.integers(0, 12)),
            int(rng.integers(0, 7)),
        )
        assert run_excursion(q, v, start, stop, sign, reach, half) == _excursion_by_steps(
            q, v, start, stop, sign, reach, half
        )
