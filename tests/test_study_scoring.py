"""Scoring a performance against the gold standard, per subtask and joint, and the feedback."""

from __future__ import annotations

import json

import numpy as np
import pytest

from baxter_tutor.learning.metrics import dtw_rmse
from baxter_tutor.robot.control_script import parse_control_script, run_control_script
from baxter_tutor.robot.trajectory import Trajectory
from baxter_tutor.tutoring.phrases import (
    direction_words,
    feedback,
    feedback_numbered,
    feedback_timed,
)
from baxter_tutor.tutoring.scoring import (
    Subtask,
    place_subtasks,
    score_attempt,
    subtask_keys,
    subtasks_from_spans,
)

GOLD = """\
arm left
start untuck
rate 0.5
part Hello
s1- 1.0s  # raise the arm
e1+ 0.8s  # bend to the temple
s0+ 0.8s  # salute outward
wait 0.3s
part Please
s0- e1- 1.0s  # bring the hand to the chest
s1+ 0.6s  # circle down
e1+ 0.6s  # circle in
"""


@pytest.fixture(scope="module")
def gold() -> tuple[Trajectory, list[Subtask]]:
    traj, spans = run_control_script(parse_control_script(GOLD))
    return traj, subtasks_from_spans(spans)


def _offset(traj: Trajectory, sub: Subtask, joint: int, delta: float) -> Trajectory:
    pos = traj.positions.copy()
    inside = (traj.times >= sub.start) & (traj.times <= sub.end)
    pos[inside, joint] += delta
    return Trajectory(traj.times, pos, traj.joint_names, traj.grippers)


def test_subtasks_come_from_the_script_spans(gold):
    _, subs = gold
    assert [s.label for s in subs][:3] == ["raise the arm", "bend to the temple", "salute outward"]
    assert {s.part for s in subs} == {"Hello", "Please"}
    assert subs[0].start == 0.0 and subs[0].end == pytest.approx(1.0)
    # the wait sits between 'salute outward' and the next input
    assert subs[3].start == pytest.approx(subs[2].end + 0.3)


def test_identical_attempt_scores_zero_and_is_praised(gold):
    traj, subs = gold
    s = score_attempt(traj, traj, subs)
    assert s.rmse_time == 0.0 and s.rmse_dtw == 0.0
    assert all(st.rmse == 0.0 for st in s.subtasks)
    assert s.replay_suggestion() is None
    assert feedback(s).startswith("Well done")


def test_both_overall_measures_match_the_trajectory_methods(gold):
    traj, subs = gold
    rng = np.random.default_rng(1)
    noisy = Trajectory(
        traj.times * 1.1,
        traj.positions + rng.normal(0, 0.02, traj.positions.shape),
        traj.joint_names,
    )
    s = score_attempt(noisy, traj, subs)
    assert s.rmse_time == pytest.approx(noisy.rmse(traj), rel=1e-12)
    assert s.rmse_dtw == pytest.approx(dtw_rmse(noisy, traj), rel=1e-12)
    assert np.allclose(list(s.rmse_dtw_per_joint.values()), dtw_rmse(noisy, traj, per_joint=True))
    assert 0.01 < s.rmse_dtw < s.rmse_time


def test_s1_offset_in_one_subtask_is_named_with_its_direction(gold):
    traj, subs = gold
    target = subs[1]  # 'bend to the temple': s1 is still there
    attempt = _offset(traj, target, joint=1, delta=0.3)
    s = score_attempt(attempt, traj, subs)
    worst, joint = s.worst()
    assert worst.label == "bend to the temple" and joint == "s1"
    assert worst.mean_error["s1"] == pytest.approx(0.3, abs=0.06)
    # the other subtasks are (nearly) untouched
    others = [st.rmse for st in s.subtasks if st.index != 1]
    assert max(others) < 0.5 * worst.rmse
    text = feedback(s)
    assert "'bend to the temple'" in text and "shoulder s1" in text and "too low" in text
    assert s.replay_suggestion() == 1
    assert "replay 'bend to the temple'" in text


def test_negative_offsets_and_other_joints_have_their_words(gold):
    traj, subs = gold
    high = score_attempt(_offset(traj, subs[2], 1, -0.4), traj, subs)
    assert high.worst()[0].label == "salute outward"
    assert "went 0.4" in feedback(high) and "too high" in feedback(high)
    bent = score_attempt(_offset(traj, subs[0], 3, 0.35), traj, subs)
    assert bent.worst()[1] == "e1" and "bent" in feedback(bent) and "too much" in feedback(bent)


def test_direction_words_and_mirroring():
    assert direction_words("s1", 0.3) == "stayed 0.30 rad too low"
    assert direction_words("s1", -0.3) == "went 0.30 rad too high"
    assert direction_words("e1", -0.1) == "stayed 0.10 rad too straight"
    assert "ccw" in direction_words("w0", 0.2) and "cw" in direction_words("w0", -0.2)
    assert "outward" in direction_words("s0", 0.2, "left")
    assert "inward" in direction_words("s0", 0.2, "right")  # mirrored arm


def test_oscillating_error_has_no_direction(gold):
    traj, subs = gold
    pos = traj.positions.copy()
    inside = (traj.times >= subs[0].start) & (traj.times <= subs[0].end)
    pos[inside, 4] += 0.3 * np.sign(np.sin(np.arange(inside.sum()) / 3.0))
    s = score_attempt(Trajectory(traj.times, pos, traj.joint_names), traj, subs)
    assert s.worst()[1] == "w0"
    assert "back and forth" in feedback(s)


def test_skipped_subtask_is_the_worst(gold):
    traj, subs = gold
    script = parse_control_script(GOLD.replace("e1+ 0.8s  # bend to the temple", "wait 0.8s"))
    attempt, _ = run_control_script(script)
    s = score_attempt(attempt, traj, subs)
    # without the bend, e1 stays 0.4 rad too straight from the bend on
    assert s.worst()[1] == "e1"
    assert s.subtasks[0].rmse < 0.05 < s.subtasks[2].rmse


def test_json_ready_and_unique_keys(gold):
    traj, subs = gold
    s = score_attempt(_offset(traj, subs[1], 1, 0.2), traj, subs)
    data = json.loads(json.dumps(s.to_json()))
    assert data["subtasks"][1]["label"] == "bend to the temple"
    assert data["replay"] == 1 and "too low" in feedback(s)
    # the other wordings of the same score: by number (no label), by time (no subtask)
    assert feedback_numbered(s, 2).startswith("In subtask 2, ") and "bend" not in feedback_numbered(
        s, 2
    )
    timed = feedback_timed(s)
    assert timed.startswith(f"About {subs[1].start:.1f} s into the task") and "ubtask" not in timed
    keys = subtask_keys(
        [Subtask("circle", "P", 0, 1), Subtask("x", "P", 1, 2), Subtask("circle", "P", 2, 3)]
    )
    assert keys == ["circle", "x", "circle #2"]


def test_bad_subtask_and_disjoint_joints_raise(gold):
    traj, _ = gold
    with pytest.raises(ValueError, match="ends"):
        score_attempt(traj, traj, [Subtask("x", "", 2.0, 1.0)])
    other = Trajectory(
        traj.times, traj.positions, tuple(n.replace("left", "right") for n in traj.joint_names)
    )
    with pytest.raises(ValueError, match="share no joint"):
        score_attempt(other, traj, [])


def test_taught_pieces_are_placed_on_a_reference_without_labels(gold):
    """A reference with no labelled inputs (a recorded gold, the semantic motion): the
    pieces, chained and DTW-aligned to it, land on the right spans."""
    traj, subs = gold
    pieces = [traj.slice(s.start, s.end).relative() for s in subs]
    placed = place_subtasks(pieces, [(s.label, s.part) for s in subs], traj)
    assert [p.label for p in placed] == [s.label for s in subs]
    assert placed[0].start == traj.start and placed[-1].end == traj.end
    for p, s in zip(placed[1:], subs[1:], strict=True):
        assert p.start == pytest.approx(s.start, abs=0.35)
    assert all(a.end <= b.start + 1e-9 for a, b in zip(placed, placed[1:], strict=False))
