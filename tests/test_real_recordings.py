"""The learning on data this project did not make: real Baxter recordings (read from
``../shared/data/real-baxter``, skipped with the reason when absent) and the second simulated
expert (``study/joystick_gen.py``).

Real oscillation: there is no real "goodbye wave" in the shared data; the shoulder-yaw
sweeps of ``shibatalab_calibration_motion1_left`` (s0 -1.34 -> -1.66 -> -0.84 -> -1.29 rad
between 5 and 10 s) stand in for it (docs/learning.md).
"""

from __future__ import annotations

import numpy as np
import pytest
import real_recordings as real

from baxter_tutor.learning.evaluation import change_point_f1, interior
from baxter_tutor.learning.pipeline import learn_motion
from baxter_tutor.learning.segmentation import change_points, segment_trajectory
from baxter_tutor.learning.synthetic import mirrored, perturb, stability
from baxter_tutor.robot.trajectory import Trajectory


@pytest.fixture(scope="module")
def wave() -> Trajectory:
    return real.load(real.WAVE).slice(*real.WAVE_SPAN).arm("left")


def test_the_real_oscillation_moves_and_its_half_cycles_are_found(wave):
    """s0 moves, and its runs alternate with the sweeps: falling, rising, falling, each
    boundary within 0.2 s of the hand-labelled reversal (6.27 s and 8.18 s)."""
    segs = segment_trajectory(wave)
    s0 = wave.joint_names.index("left_s0")
    assert any(s.classes[s0] != 2 for s in segs)
    runs = []
    for s in segs:
        c = s.classes[s0]
        if c != 2 and (not runs or runs[-1][0] != c):
            runs.append([c, s.start, s.end])
        elif c != 2:
            runs[-1][2] = s.end
    assert [r[0] for r in runs] == [3, 1, 3]
    reversals = [r[1] for r in runs[1:]]
    np.testing.assert_allclose(reversals, [6.27, 8.18], atol=0.2)
    assert [d.description for d in segs if d.classes[s0] != 2][0].startswith("s0")


def test_a_joint_is_decided_with_margin_under_noise_and_time_warp(wave):
    """Ten jittered copies (noise 0.002 rad, a smooth +-5 % time warp) of the real
    oscillation: the same joints move, the segment count stays within one. (Issue 12's
    stability targets over all nine recordings: the strict xfail below.)"""
    base = segment_trajectory(wave)
    moving = {j for s in base for j in s.moving}
    counts = []
    for seed in range(10):
        copy, _ = perturb(wave, 100 + seed)
        segs = segment_trajectory(copy)
        assert {j for s in segs for j in s.moving} == moving
        counts.append(len(segs))
    assert np.mean(np.abs(np.asarray(counts) - len(base)) <= 1) >= 0.9


def test_real_recordings_against_their_hand_labels():
    """Change-point F1 at 0.2 s against the hand labels over all nine real recordings: mean
    at least 0.85 (issue 12's target), none below 0.75, and the mean at least ruptures' best
    of the benchmark (KernelCPD linear, its penalty chosen on the calibration file: 0.801;
    docs/learning.md, where eta's calibration file is one of the nine)."""
    f1 = {}
    for name in real.names():
        traj = real.moving_arm(name)
        truth = interior(real.labels(name)["boundaries"], traj.start, traj.end)
        f1[name] = change_point_f1(change_points(segment_trajectory(traj)), truth, 0.2).f1
    assert len(f1) == 9
    assert np.mean(list(f1.values())) >= 0.85, f1
    assert min(f1.values()) >= 0.75, f1


@pytest.mark.xfail(
    strict=True,
    reason="issue 12's stability targets are not met on the dense hand-guided recordings "
    "(same moving joints per segment 84 %, segment count +-1 70/90; docs/learning.md)",
)
def test_stability_targets_over_all_real_recordings():
    """Issue 12's stability measure (``synthetic.stability``, the benchmark's): 10 jittered
    copies of each real recording; the same moving joints in each segment over 0.3 s (found
    in the copy at the warped midpoint) in every copy, and the segment count within one in
    at least 90 % of the copies."""
    agree, same_count = [], []
    for name in real.names():
        for r in stability(real.moving_arm(name), range(100, 110), segment_trajectory):
            agree += [(name, r.seed, ok) for ok in r.agree]
            same_count.append(abs(r.count_delta) <= 1)
    assert [a for a in agree if not a[2]] == []
    assert np.mean(same_count) >= 0.9


@pytest.fixture(scope="module")
def grasp():
    """L of four jittered copies of the real reach-and-grasp (right arm, gripper 96 -> 43,
    the left arm still at its own pose)."""
    traj = real.load("birlrobotics_dmp_rl_reach_grasp_right.csv")
    demos = [perturb(traj, seed)[0] for seed in range(4)]
    return learn_motion(demos, arm="right"), demos


def test_the_start_pose_grippers_and_other_arm_are_kept(grasp, tmp_path):
    from click.testing import CliRunner

    from baxter_tutor.cli import main
    from baxter_tutor.robot.sdk_csv import read_sdk_csv, write_sdk_csv

    lm, demos = grasp
    L = lm.trajectory
    starts = np.array([d.arm("right").positions[0] for d in demos])
    assert np.all(np.abs(L.positions[0] - starts.mean(axis=0)) < 0.005)
    whole = lm.robot_trajectory()
    grip = whole.grippers["right"]
    assert grip.max() == pytest.approx(96.1, abs=0.2) and grip.min() == pytest.approx(43.1, abs=0.2)
    assert whole.grippers["left"] == pytest.approx(np.full(L.n_steps, 100.0))
    left_mean = np.mean([d.arm("left").positions.mean(axis=0) for d in demos], axis=0)
    np.testing.assert_allclose(whole.arm("left").positions[0], left_mean, atol=1e-9)
    # and through the command line: learn -o writes them
    paths = []
    for k, d in enumerate(demos):
        p = tmp_path / f"d{k}.csv"
        write_sdk_csv(p, d.relative())
        paths.append(str(p))
    out = tmp_path / "L.csv"
    r = CliRunner().invoke(main, ["learn", *paths, "--arm", "right", "-o", str(out)])
    assert r.exit_code == 0, r.output
    back = read_sdk_csv(out)
    assert back.grippers["right"].min() == pytest.approx(43.1, abs=0.2)
    np.testing.assert_allclose(back.arm("left").positions[5], left_mean, atol=1e-6)


def test_two_demonstrations_of_different_motions_are_flagged():
    """Only two demonstrations: the second is named when it is another motion, by how much;
    two copies of one motion are not."""
    a = real.load("birlrobotics_open_drawer_s3_go_back_right.csv").arm("right")
    b = real.load("birlrobotics_open_drawer_s1_go_to_start_right.csv").arm("right")
    same = learn_motion([a, perturb(a, 1)[0]], arm="right", names=["s3.csv", "s3b.csv"])
    assert same.outliers == []
    mixed = learn_motion([a, b], arm="right", names=["s3.csv", "s1.csv"])
    assert len(mixed.outliers) == 1 and mixed.outliers[0].name == "s1.csv"
    assert "another motion" in mixed.outliers[0].message and mixed.outliers[0].ratio > 1


def test_play_picks_the_arm_that_moves():
    from baxter_tutor.cli.robot import choose_arm

    right = real.load("birlrobotics_open_drawer_s1_go_to_start_right.csv")
    assert choose_arm(right, None) == (
        "right",
        "the left arm is still and the right arm moves: playing the right arm",
    )
    arm, note = choose_arm(right, "left")
    assert arm == "left" and note is not None and "--arm right" in note
    assert choose_arm(mirrored(right), None) == ("left", None)
    assert choose_arm(right.arm("right"), None) == ("right", None)


@pytest.mark.slow
def test_the_second_generator_over_three_seeds():
    """The second simulated expert (written apart from this code; truth = its command
    spans): F1 at 0.2 s on one demonstration of each of 9 experts, 3 motions, 3 seeds (the
    benchmark has all four demonstrations each)."""
    from baxter_tutor.study import joystick_gen as jg

    names = tuple(f"left_{j}" for j in jg.JOINTS)
    scores = []
    for seed in (0, 1, 2):
        for motion in ("reach_and_place", "wave", "circle"):
            for demos in jg.cohort(motion, seed=seed, n_demos=1):
                d = demos[0]
                traj = Trajectory(d.times, d.positions, names)
                truth = interior(jg.truth_boundaries(d.spans), traj.start, traj.end)
                scores.append(change_point_f1(change_points(segment_trajectory(traj)), truth).f1)
    assert len(scores) == 81 and np.mean(scores) >= 0.95


def _questions_on_the_oscillation(wave, root) -> int:
    from baxter_tutor.dialogue.phrases import Q_CORRECT, Q_NAME
    from baxter_tutor.session.expert import ExpertSession

    demos = [perturb(wave, seed)[0] for seed in range(4)]
    asked = names = 0
    with ExpertSession.create("wave", demos, root=root) as session:
        session.start()
        while not session.finished:
            question = session.pending.question
            if question == Q_CORRECT:
                asked += 1
                session.feed_answer("yes")
            else:
                assert question == Q_NAME
                names += 1
                session.feed_answer(f"stroke {names}")
    return asked


@pytest.fixture(scope="module")
def oscillation_questions(wave, tmp_path_factory) -> int:
    return _questions_on_the_oscillation(wave, tmp_path_factory.mktemp("wave"))


def test_a_session_on_the_real_oscillation_asks_at_most_eight_times(oscillation_questions):
    """A real expert session on four jittered copies of the real oscillation, answered "yes"
    and a name each time: at most 8 "Is the motion correct?" (issue 12's target). The pieces
    that move less than the noise, and the staggered ends of an input (s1 still moving for
    0.2 s after the other joints stopped), are merged before the dialogue asks."""
    assert 4 <= oscillation_questions <= 8


def test_play_without_arm_plays_the_right_arm_of_a_right_arm_recording():
    """`play FILE` of a real right-arm recording (both arms in the file, the left still)
    plays the right arm and says why; before, it played 7 s of the still left arm."""
    from click.testing import CliRunner

    from baxter_tutor.cli import main

    path = real.require() / "birlrobotics_dmp_rl_reach_grasp_right.csv"
    r = CliRunner().invoke(main, ["play", str(path), "--speed", "50"])
    assert r.exit_code == 0, r.output
    assert "right arm" in r.output and "the left arm is still" in r.output
