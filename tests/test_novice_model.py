"""The simulated novice: one model for both conditions, acting only on what it was shown."""

from __future__ import annotations

import dataclasses
import inspect

import numpy as np
import pytest

from baxter_tutor.learning.metrics import dtw_rmse
from baxter_tutor.robot.control_script import parse_control_script, run_control_script
from baxter_tutor.robot.joints import LOWER, UPPER
from baxter_tutor.study import novices
from baxter_tutor.study.novices import (
    DEFAULT_MODEL,
    PARAMETER_SOURCES,
    NoviceModel,
    SimulatedNovice,
    assumptions,
    draw_proficiency,
    perceive,
    read_joint_words,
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
s1- 0.6s  # circle up
e1- 0.6s  # circle out
w1+ 0.4s  # rest the hand
"""
#: The same task with the fourth input done with other joints (what a robot might play).
OTHER = GOLD.replace("s0- e1- 1.0s", "w0+ w1- 1.0s")


@pytest.fixture(scope="module")
def played():
    traj, spans = run_control_script(parse_control_script(GOLD))
    pieces = [traj.slice(s.start, s.end).relative() for s in spans]
    return traj, pieces, spans


def _watch_whole(n, traj, times=1):
    for _ in range(times):
        n.watch(traj, "whole", None)


def test_one_parameter_object_without_a_condition():
    """Every parameter is a named field of one object, with a source or 'assumption'; the
    novice takes no condition and the model has no per-group value."""
    fields = [f.name for f in dataclasses.fields(NoviceModel)]
    assert set(fields) == set(PARAMETER_SOURCES)
    assert all(PARAMETER_SOURCES[f] for f in fields)
    for f in fields:
        assert "semantic" not in f and "control" not in f
    params = inspect.signature(SimulatedNovice).parameters
    assert "condition" not in params and "group" not in params
    for name in ("watch", "attempt", "attempt_script", "next_replay", "wants"):
        assert "condition" not in inspect.signature(getattr(SimulatedNovice, name)).parameters
    rows = assumptions()
    assert [r["name"] for r in rows] == fields
    assert {r["value"] for r in rows if r["name"] == "capacity"} == {DEFAULT_MODEL.capacity}


def test_perception_finds_the_moves_that_were_played(played):
    traj, _, spans = played
    moves = perceive(traj)
    assert len(moves) == len(spans) == 9
    script = parse_control_script(GOLD)
    for mv, inp in zip(moves, script.inputs, strict=True):
        assert mv.signs == {(j, 1 if r > 0 else -1) for j, r in inp.rates.items()}
        assert mv.duration == pytest.approx(inp.duration, abs=0.15)


def test_attempts_come_from_what_the_robot_played_not_the_gold():
    gold, _ = run_control_script(parse_control_script(GOLD))
    other, _ = run_control_script(parse_control_script(OTHER))
    n = SimulatedNovice("P1", 4, 0, start_pose=gold.positions[0])
    _watch_whole(n, other, times=6)
    att = n.attempt(1)
    assert dtw_rmse(att, other) < 0.5 * dtw_rmse(att, gold)
    moved = np.ptp(att.select(["left_w0"]).positions)
    assert moved > 0.3  # the played w0 move is there; the gold has none


def test_labelled_units_are_chunks_with_cues_the_whole_motion_is_cut_by_capacity(played):
    traj, pieces, spans = played
    a = SimulatedNovice("A", 3, 0, start_pose=traj.positions[0])
    for k, (p, s) in enumerate(zip(pieces, spans, strict=True)):
        a.watch(p, k, s.label)
    assert len(a.chunks) == 9 and all(c.cue for c in a.chunks)
    assert a.notes == [s.label for s in spans]
    b = SimulatedNovice("A", 3, 0, start_pose=traj.positions[0])
    b.watch(traj, "whole", None)
    assert [len(c.moves) for c in b.chunks] == [4, 4, 1] and not any(c.cue for c in b.chunks)
    # a viewing of a 9-move unit encodes each chunk at weight 4/9, a 1-move unit at 1
    assert b.chunks[0].encodings[0][1] == pytest.approx(4 / 9)
    assert a.chunks[0].encodings[0][1] == 1.0


def test_memory_grows_with_viewings_decays_with_time_and_cues_help(played):
    traj, pieces, spans = played
    n = SimulatedNovice("M", 3, 0, start_pose=traj.positions[0])
    n.watch(pieces[0], 0, spans[0].label)
    c = n.chunks[0]
    once = n.p_recall(c, n.t + 600)
    n.watch(pieces[0], 0, spans[0].label)
    twice = n.p_recall(c, n.t + 600)
    assert twice > once
    later = n.p_recall(c, n.t + 86400 * 3 * DEFAULT_MODEL.gap_scale)
    assert later < twice
    cued = n.p_recall(c, n.t + 86400 * 3 * DEFAULT_MODEL.gap_scale, [f"1. {spans[0].label}."])
    assert cued > later
    # the mean perceived duration converges with viewings (Weber noise averages out)
    assert c.moves[0].n == 2


def test_replays_until_the_novice_feels_sure_and_the_judgement_is_shared(played):
    traj, pieces, spans = played
    n = SimulatedNovice("R", 3, 1, start_pose=traj.positions[0])
    _watch_whole(n, traj)
    asked = 0
    while (u := n.next_replay()) is not None:
        assert u == "whole"
        n.replayed()
        _watch_whole(n, traj)
        asked += 1
    assert 1 <= asked <= DEFAULT_MODEL.max_views
    assert n.replays == asked and n.views["whole"] == asked + 1


def test_joint_instructions_are_read_and_followed_when_memory_fails(played):
    traj, pieces, spans = played
    assert read_joint_words("3. Move s1 down and roll e0 cw.") == {("s1", 1), ("e0", -1)}
    assert read_joint_words("e1 bends, w1 pitches up") == {("e1", 1), ("w1", -1)}
    assert read_joint_words("3. Hello > salute outward.") == frozenset()
    weak = dataclasses.replace(DEFAULT_MODEL, threshold=50.0)  # nothing is ever recalled
    n = SimulatedNovice("I", 3, 0, start_pose=traj.positions[0], model=weak)
    _watch_whole(n, traj)
    n.attempt(2, instructions=["1. Move s1 up.", "2. Bend e1."], gap_days=3)
    assert n.last is not None and n.last.outcomes == ("vague", "vague")
    n.attempt(2, instructions=["1. Hello > raise the arm."], gap_days=3)
    assert set(n.last.outcomes) == {"skip"}  # a label without memory gives nothing to do


def test_same_seed_same_attempt_other_seed_or_person_differs(played):
    traj, _, _ = played

    def run(pid, seed):
        n = SimulatedNovice(pid, 3, seed, start_pose=traj.positions[0])
        _watch_whole(n, traj, 2)
        return n.attempt(1)

    a, b, c, d = run("P1", 5), run("P1", 5), run("P1", 6), run("P2", 5)
    assert a.allclose(b)
    for other in (c, d):
        assert not (a.positions.shape == other.positions.shape and a.allclose(other))


def test_attempt_is_a_100hz_trajectory_from_the_start_pose_within_limits(played):
    traj, _, _ = played
    n = SimulatedNovice("P1", 2, 0, start_pose=traj.positions[0])
    _watch_whole(n, traj)
    t = n.attempt(1)
    assert t.joint_names[0] == "left_s0" and t.n_joints == 7
    assert np.allclose(np.diff(t.times), 0.01)
    assert np.allclose(t.positions[0], traj.positions[0])
    assert np.all(t.positions >= LOWER - 1e-12) and np.all(t.positions <= UPPER + 1e-12)
    # nothing watched: nothing recalled, the attempt is a still hold
    blank = SimulatedNovice("P0", 3, 0, start_pose=traj.positions[0]).attempt(1)
    assert np.ptp(blank.positions, axis=0).max() == 0.0


def test_proficiency_is_drawn_from_one_population_with_no_group_to_give():
    """Proficiency drives the motor noise, pauses and slips, so it is never drawn per group:
    the draw takes no group, and its mean is the paper's pooled 2.80."""
    assert list(inspect.signature(draw_proficiency).parameters) == ["rng"]
    rng = np.random.default_rng(0)
    pooled = [draw_proficiency(rng) for _ in range(2000)]
    assert np.mean(pooled) == pytest.approx(novices.POOLED_PROFICIENCY, abs=0.06)
    assert set(pooled) <= {1, 2, 3, 4, 5}


def test_retention_labels_add_no_cue_beyond_the_notes_at_hand(played):
    """The printed assumption ``notes_at_hand``: every label shown on day 1 stays in the
    notes, so a retention line naming it adds nothing (the same attempt as with no line);
    a line in joint words does change the attempt. If the model ever drops the notes at
    retention, this fails and the printed assumption and docs/results.md must change."""
    traj, pieces, spans = played

    def retention(instructions):
        n = SimulatedNovice("N", 3, 5, start_pose=traj.positions[0])
        for k, (p, s) in enumerate(zip(pieces, spans, strict=True)):
            n.watch(p, k, s.label)
        n.wait_days(3.0)
        script = n.attempt_script(2, instructions=instructions, gap_days=3.0)
        assert n.last is not None
        return script.steps, n.last.recalled

    labels = [f"{k + 1}. {s.label}." for k, s in enumerate(spans)]
    assert retention(labels) == retention([])
    assert retention(["1. Move s1 up.", "2. Bend e1."]) != retention([])


_FOLLOW = r"""
import sys, json
sys.path.insert(0, sys.argv[1])
import dataclasses
from test_novice_model import GOLD, DEFAULT_MODEL, SimulatedNovice, _watch_whole
from baxter_tutor.robot.control_script import parse_control_script, run_control_script
traj, _ = run_control_script(parse_control_script(GOLD))
weak = dataclasses.replace(DEFAULT_MODEL, threshold=50.0)  # follows the words only
n = SimulatedNovice("I", 3, 7, start_pose=traj.positions[0], model=weak)
_watch_whole(n, traj)
a = n.attempt(2, instructions=["1. Move s1 down and roll e0 cw.", "2. Bend e1 and pitch w1 up."],
              gap_days=3)
print(json.dumps(a.positions[::25].round(9).tolist()))
"""


def test_an_attempt_does_not_depend_on_the_process_string_hash():
    """The same novice, seed and instructions give the same attempt in processes with other
    string-hash seeds (a set of joint words iterated in hash order once made the control
    group's retention scores differ from run to run)."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    here = str(Path(__file__).resolve().parent)
    outs = set()
    for hash_seed in ("1", "2", "3"):
        env = dict(os.environ, PYTHONHASHSEED=hash_seed)
        run = subprocess.run(
            [sys.executable, "-c", _FOLLOW, here], capture_output=True, text=True, env=env
        )
        assert run.returncode == 0, run.stderr
        outs.add(run.stdout)
    assert len(outs) == 1
