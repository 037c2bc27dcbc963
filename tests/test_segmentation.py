"""Segmentation on motions with known boundaries; the chatter rule; words; F1."""

from __future__ import annotations

import numpy as np
import pytest

from baxter_tutor.learning.describe import describe, joint_word
from baxter_tutor.learning.evaluation import change_point_f1, interior, match_boundaries
from baxter_tutor.learning.segmentation import (
    change_points,
    estimate_velocity,
    merge_chatter,
    segment_trajectory,
    unique_classes,
)
from baxter_tutor.learning.synthetic import random_script, simulate, true_boundaries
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


def test_chatter_merges_into_the_most_similar_neighbour_then_the_longer():
    A, B, C = (1, 2, 2), (1, 1, 2), (3, 3, 3)
    # B (3 samples) differs from A in one joint, from C in two: joins A
    starts, vecs = merge_chatter([0, 50, 53], [A, B, C], 100, 20)
    assert (starts, vecs) == ([0, 53], [A, C])
    # equally similar neighbours: the longer wins
    D = (1, 1, 1)
    starts, vecs = merge_chatter([0, 30, 33], [A, D, B], 100, 20)  # D differs by 2 from A, 1 from B
    assert (starts, vecs) == ([0, 30], [A, B])
    R = (1, 1, 3)
    starts, vecs = merge_chatter([0, 30, 33], [A, (1, 1, 2), R], 100, 20)
    assert (starts, vecs) == ([0, 30], [A, R])  # tie (1 each): the longer, right, neighbour
    # a short run between two equal runs disappears and they merge into one
    starts, vecs = merge_chatter([0, 40, 45], [A, B, A], 100, 20)
    assert (starts, vecs) == ([0], [A])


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


def test_reclassify_keeps_class_vectors_true_to_the_samples_and_the_displacement():
    from baxter_tutor.learning.primitives import ActionPrimitives
    from baxter_tutor.learning.segmentation import reclassify

    rng = np.random.default_rng(7)
    n = 300
    V = rng.normal(0, 0.004, (n, 2))
    V[100:200, 0] = 0.4  # joint 0 moves in the middle third
    prim = ActionPrimitives().fit(V)
    classes = prim.predict(V)
    pos = np.cumsum(V, axis=0) / 100
    # a merge left samples 100..300 as one segment called still in joint 0: most of its samples
    # move, so it moves
    starts, vecs = reclassify([0, 100], [(2, 2), (2, 2)], classes, pos, prim)
    assert vecs[-1][0] == 1
    # a segment whose samples all look still but whose joint travelled 0.3 rad is not still
    pos2 = pos.copy()
    pos2[150:, 1] += 0.3
    starts, vecs = reclassify([0, 100, 200], [(2, 2), (1, 2), (2, 2)], classes, pos2, prim)
    assert vecs[1] == (1, 1)
    # an uncontradicted segmentation is left as it is
    assert reclassify([0, 100, 200], [(2, 2), (1, 2), (2, 2)], classes, pos, prim) == (
        [0, 100, 200],
        [(2, 2), (1, 2), (2, 2)],
    )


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
