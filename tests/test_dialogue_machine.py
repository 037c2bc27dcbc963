"""The expert dialogue state machine: every answer kind, labels, parts, demonstrations, replay.

Unit tests on a synthetic learned motion with small fake segments that have the fields of
``baxter_tutor.learning.segmentation.Segment`` (index, start, end, classes, joint_names,
displacement, description, moving, duration).
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np
import pytest

from baxter_tutor.dialogue import (
    Q_CORRECT,
    Q_DEMO,
    Q_NAME,
    SAY_KNOWN,
    SAY_NEW,
    Ask,
    DialogueError,
    ExpertDialogue,
    Finished,
    Note,
    Play,
    RequestDemonstration,
    ReturnTo,
    Save,
    Say,
)
from baxter_tutor.dialogue.answers import normalize_label, parse_answer, parse_judgement
from baxter_tutor.dialogue.machine import REASK_JUDGEMENT, REASK_NAME
from baxter_tutor.robot.joints import POSES, VELOCITY, joint_names
from baxter_tutor.robot.trajectory import Trajectory

NAMES = tuple(joint_names("left"))


@dataclass(frozen=True)
class FakeSegment:
    index: int
    start: float
    end: float
    classes: tuple[int, ...]
    joint_names: tuple[str, ...]
    displacement: tuple[float, ...]
    description: str

    @property
    def moving(self) -> tuple[str, ...]:
        return tuple(n for n, c in zip(self.joint_names, self.classes, strict=True) if c != 2)

    @property
    def duration(self) -> float:
        return self.end - self.start


#: (start, end, {joint index: velocity rad/s}) of the synthetic learned motion.
PLAN = [
    (0.0, 2.0, {1: 0.3}),  # 0: s1 up
    (2.0, 2.4, {}),  # 1: still, short -> skipped
    (2.4, 4.0, {3: 0.4}),  # 2: e1 bends
    (4.0, 5.5, {}),  # 3: still, long -> asked (a hold)
    (5.5, 7.0, {1: -0.3}),  # 4: s1 down
    (7.0, 8.0, {5: 0.5}),  # 5: w1
]


def learned_motion() -> tuple[Trajectory, list[FakeSegment]]:
    t = np.round(np.arange(0, 801) * 0.01, 10)
    vel = np.zeros((t.size, 7))
    for a, b, v in PLAN:
        m = (t >= a) & (t < b)
        for j, s in v.items():
            vel[m, j] = s
    q = POSES["neutral"]["left"] + np.vstack([np.zeros(7), np.cumsum(vel[:-1], axis=0) * 0.01])
    traj = Trajectory(t, q, NAMES)
    segs = []
    for i, (a, b, v) in enumerate(PLAN):
        cls = tuple(1 if v.get(j, 0) > 0 else 3 if v.get(j, 0) < 0 else 2 for j in range(7))
        disp = tuple(float(v.get(j, 0.0) * (b - a)) for j in range(7))
        desc = ", ".join(f"{NAMES[j][5:]} moves" for j in v) or "hold"
        segs.append(FakeSegment(i, a, b, cls, NAMES, disp, desc))
    return traj, segs


def make() -> ExpertDialogue:
    traj, segs = learned_motion()
    return ExpertDialogue(traj, segs)


def demo_from(pose: np.ndarray, joint: int = 4, amount: float = 0.6, seconds: float = 1.2):
    """A gamepad-like demonstration from ``pose``: one joint moves at a legal speed."""
    n = int(round(seconds * 100)) + 1
    t = 50.0 + np.arange(n) * 0.01  # recordings do not start at 0
    q = np.tile(np.asarray(pose, dtype=float), (n, 1))
    q[:, joint] += np.linspace(0.0, amount, n)
    return Trajectory(t, q, NAMES)


def of(effects, kind):
    return [e for e in effects if isinstance(e, kind)]


def texts(effects) -> list[str]:
    return [e.text for e in of(effects, Say)]


# ---------------------------------------------------------------------- answers module
def test_judgement_words_and_label_normalisation():
    for w in ("yes", "Y", "yeah", "Correct", " yes. "):
        assert parse_judgement(w) == "yes"
    for w in ("no", "N", "wrong", "Nope!"):
        assert parse_judgement(w) == "no"
    for w in ("unimportant", "U", "skip", "irrelevant", "not important"):
        assert parse_judgement(w) == "unimportant"
    assert parse_judgement("wave") is None
    assert normalize_label("  Wave \t Hand ") == normalize_label("wave hand") == "wave hand"
    parts = ("Hello", "Please")
    a = parse_answer("please:  Big   Circle", parts)
    assert (a.kind, a.part, a.label) == ("label", "Please", "Big Circle")
    assert parse_answer("Goodbye: wave", parts).problem == "unknown_part"
    for bad in ("42", "???", "maybe", "help", "x" * 61):
        assert parse_answer(bad, parts).kind == "invalid", bad
    assert parse_answer("   ", parts).kind == "empty"
    assert parse_answer("Hello:  ", parts).kind == "empty"


# ---------------------------------------------------------------------- the protocol
def test_start_plays_first_segment_and_asks():
    d = make()
    eff = d.start()
    play = of(eff, Play)[0]
    assert (play.segment_index, play.start, play.end, play.label) == (0, 0.0, 2.0, None)
    assert play.trajectory.start == 0.0 and play.trajectory.end == 2.0
    assert isinstance(eff[-1], Ask) and eff[-1].question == Q_CORRECT
    assert d.pending is eff[-1] and d.pending.awaiting == "judgement"
    assert d.pending.question_id == "segment-0/judgement"
    assert d.current_index == 0 and not d.finished


def test_yes_then_new_label_stores_segment():
    d = make()
    d.start()
    eff = d.answer("yes")
    assert eff == [eff[0]] and eff[0].question == Q_NAME and d.pending.awaiting == "label"
    eff = d.answer("Wave")
    assert texts(eff) == [SAY_NEW]
    assert of(eff, Save) and "hierarchy" in of(eff, Save)[0].what
    m = d.hierarchy.node("motion:0")
    assert (m["label"], m["part"], m["source"], m["segment_index"]) == (
        "Wave",
        "Hello",
        "learned",
        0,
    )
    assert m["joints_moving"] == ["s1"] and m["trajectory_file"] == "motions/segment_000.csv"
    assert m["start"] == 0.0 and m["end"] == 2.0 and m["duration"] == pytest.approx(2.0)
    # segment 1 is still and short: skipped with a note; segment 2 is played next
    notes = [n.text for n in of(eff, Note)]
    assert notes == ["skipped segment 1 (0.40 s, no joint moves)"]
    assert of(eff, Play)[0].segment_index == 2 and eff[-1].question == Q_CORRECT
    assert d.hierarchy.skipped == (1,)


def test_known_label_says_i_know_plays_stored_and_records_repeat():
    d = make()
    d.start()
    d.answer("yes")
    d.answer("wave")  # segment 0
    d.answer("yes")  # segment 2
    eff = d.answer("  WAVE ")  # same label, other spelling
    assert texts(eff) == [SAY_KNOWN]
    stored = of(eff, Play)[0]
    learned, _ = learned_motion()
    assert stored.label == "wave" and stored.segment_index == 0
    assert stored.trajectory.allclose(learned.slice(0.0, 2.0))  # the stored motion itself
    rep = d.hierarchy.node("repeat:2")
    assert rep["kind"] == "repeat" and rep["repeats"] == "motion:0" and rep["label"] == "wave"
    returns = of(eff, ReturnTo)
    assert len(returns) == 1 and np.allclose(returns[0].pose, learned.at(4.0))
    # the effects come in order: say, play the stored motion, ..., return, next segment
    kinds = [type(e).__name__ for e in eff]
    assert kinds.index("Say") < kinds.index("Play") < kinds.index("ReturnTo")
    assert of(eff, Play)[-1].segment_index == 3 and d.hierarchy.labels() == ["wave"]


def test_label_as_first_answer_means_yes_plus_label():
    a, b = make(), make()
    a.start()
    b.start()
    a.answer("yes")
    eff_a = a.answer("wave")
    eff_b = b.answer("wave")
    assert texts(eff_b) == [SAY_NEW]
    assert [e.to_json() for e in eff_a] == [e.to_json() for e in eff_b]
    assert a.hierarchy.to_json() == b.hierarchy.to_json()


def test_part_prefix_attaches_and_becomes_current():
    d = make()
    d.start()
    d.answer("wave")  # joins the first part
    d.answer("Please: circle")
    assert d.current_part == "Please"
    d.answer("hold")  # segment 3 joins the current part
    h = d.hierarchy
    assert h.node("motion:0")["part"] == "Hello"
    assert h.node("motion:2")["part"] == "Please" and h.node("motion:3")["part"] == "Please"
    assert [c for c in h.children("part:1")] == ["motion:2", "motion:3", "endpoint:1"]
    assert h.node("endpoint:1")["pose"] == h.node("motion:3")["end_pose"]


def test_unknown_part_is_refused_with_the_parts_listed():
    d = make()
    d.start()
    eff = d.answer("Goodbye: wave")
    assert len(eff) == 1 and isinstance(eff[0], Ask)
    assert "Goodbye" in eff[0].question and "Hello, Please" in eff[0].question
    assert eff[0].question_id == "segment-0/judgement" and d.pending.awaiting == "judgement"
    assert d.hierarchy.motions_in_order() == []


@pytest.mark.parametrize("bad", ["maybe", "???", "42", "", "   ", "help"])
def test_bad_first_answers_are_re_asked(bad):
    d = make()
    d.start()
    eff = d.answer(bad)
    assert len(eff) == 1 and eff[0].question == REASK_JUDGEMENT
    assert eff[0].awaiting == "judgement" and eff[0].question_id == "segment-0/judgement"
    assert d.current_index == 0 and d.hierarchy.motions_in_order() == []
    assert texts(d.answer("yes")) == [] and d.pending.question == Q_NAME  # still answerable


def test_empty_and_bad_labels_are_refused():
    d = make()
    d.start()
    d.answer("yes")
    for empty in ("", "  \t ", "Please:   "):
        eff = d.answer(empty)
        assert len(eff) == 1 and eff[0].question.startswith("The name cannot be empty.")
        assert eff[0].awaiting == "label" and eff[0].question_id == "segment-0/label"
    for bad in ("yes", "no", "123"):
        assert d.answer(bad)[0].question == REASK_NAME
    assert d.hierarchy.motions_in_order() == []
    assert texts(d.answer("wave")) == [SAY_NEW]


@pytest.mark.parametrize("word", ["unimportant", "u", "skip", "irrelevant"])
def test_unimportant_discards_without_more_questions(word):
    d = make()
    d.start()
    eff = d.answer(word)
    assert [n.text for n in of(eff, Note)][0] == "discarded segment 0 (unimportant)"
    assert not of(eff, Say) and not of(eff, RequestDemonstration)
    asks = of(eff, Ask)
    assert len(asks) == 1 and asks[0].question == Q_CORRECT
    assert asks[0].question_id == "segment-2/judgement"
    assert d.hierarchy.discarded == (0,) and d.hierarchy.motions_in_order() == []


def test_long_still_segment_is_asked():
    d = make()
    d.start()
    d.answer("unimportant")  # 0
    eff = d.answer("unimportant")  # 2 -> 3 is still but 1.5 s long
    assert of(eff, Play)[0].segment_index == 3 and d.pending.question_id == "segment-3/judgement"


def test_skip_threshold_is_a_parameter():
    traj, segs = learned_motion()
    d = ExpertDialogue(traj, segs, still_threshold=2.0)
    d.start()
    eff = d.answer("unimportant")  # 0 -> 1 skipped, 2 asked
    eff = d.answer("unimportant")  # 2 -> 3 (1.5 s, still) now skipped too
    assert "skipped segment 3 (1.50 s, no joint moves)" in [n.text for n in of(eff, Note)]
    assert of(eff, Play)[0].segment_index == 4


def test_demonstration_flow():
    learned, _ = learned_motion()
    d = make()
    d.start()
    # "no" before anything is kept: start where the segment starts in the learned motion
    eff = d.answer("no")
    assert eff[0].question == Q_DEMO and eff[0].awaiting == "demonstration"
    req = of(eff, RequestDemonstration)[0]
    assert req.segment_index == 0 and np.allclose(req.start_pose, learned.at(0.0))
    d.answer("unimportant")  # abandon it: discarded
    d.answer("bend")  # segment 2 kept (ends at learned(4.0))
    eff = d.answer("no")  # segment 3
    req = of(eff, RequestDemonstration)[0]
    assert np.allclose(req.start_pose, learned.at(4.0))  # where the last kept subtask ended
    demo = demo_from(req.start_pose)
    eff = d.demonstration(demo, file="recordings/rec_0001.csv")
    assert eff == [d.pending] and d.pending.question == Q_NAME
    eff = d.answer("twist")
    assert texts(eff) == [SAY_NEW]
    node = d.hierarchy.node("motion:3")
    assert node["source"] == "demonstration" and node["recording"] == "recordings/rec_0001.csv"
    assert node["joints_moving"] == ["w0"] and node["duration"] == pytest.approx(1.2)
    assert np.allclose(node["end_pose"], demo.positions[-1])
    ret = of(eff, ReturnTo)
    assert len(ret) == 1 and np.allclose(ret[0].pose, learned.at(5.5))  # where it ended
    kinds = [type(e).__name__ for e in eff]
    assert kinds.index("ReturnTo") < kinds.index("Play")  # return, then the next motion
    assert of(eff, Play)[0].segment_index == 4
    # the next demonstration starts where the demonstration (the last kept subtask) ended
    req = of(d.answer("no"), RequestDemonstration)[0]
    assert np.allclose(req.start_pose, demo.positions[-1])
    assert d.trajectory_of("motion:3").allclose(demo)
    assert d.trajectories()["motions/segment_003.csv"].allclose(demo)


def test_demonstration_then_known_label_repeats():
    d = make()
    d.start()
    d.answer("wave")
    req = of(d.answer("no"), RequestDemonstration)[0]
    d.demonstration(demo_from(req.start_pose))
    eff = d.answer("Wave")
    assert texts(eff) == [SAY_KNOWN] and of(eff, Play)[0].segment_index == 0
    rep = d.hierarchy.node("repeat:2")
    assert rep["source"] == "demonstration" and rep["repeats"] == "motion:0"
    assert len(of(eff, ReturnTo)) == 1


def test_wrong_inputs_raise():
    d = make()
    with pytest.raises(DialogueError):
        d.answer("yes")  # not started
    d.start()
    with pytest.raises(DialogueError, match="no demonstration was asked"):
        d.demonstration(demo_from(POSES["neutral"]["left"]))
    d.answer("no")
    right = Trajectory(np.arange(3) * 0.01, np.zeros((3, 7)), tuple(joint_names("right")))
    with pytest.raises(DialogueError, match="lacks the joints"):
        d.demonstration(right)
    assert d.history[-1]["type"] == "answer"  # a refused demonstration is not recorded
    eff = d.answer("what?")
    assert eff[0].awaiting == "demonstration" and "unimportant" in eff[0].question
    while not d.finished:
        d.answer("unimportant")
    assert d.hierarchy.discarded == (0, 2, 3, 4, 5)
    with pytest.raises(DialogueError, match="finished"):
        d.answer("yes")


def test_whole_session_finishes_with_a_summary():
    d = make()
    eff = d.start()
    answers = ["wave", "yes", "bend", "hold", "unimportant", "Please: lift"]
    for a in answers:
        eff = d.answer(a)
    assert d.finished and d.pending is None and d.current_index == 6
    fin = of(eff, Finished)
    assert len(fin) == 1 and eff[-1] is fin[0]
    assert "4 subtasks kept (4 new, 0 repeated, 0 demonstrated)" in fin[0].summary
    assert "1 discarded" in fin[0].summary and "1 skipped" in fin[0].summary
    assert [m["label"] for m in d.hierarchy.motions_in_order()] == ["wave", "bend", "hold", "lift"]


# ---------------------------------------------------------------------- replay, undo
SCRIPT = ["yes", "wave", "huh", "Please: circle", "no", "DEMO", "twist", "unimportant", "wave"]


def run_script(d: ExpertDialogue) -> list[dict]:
    log = [e.to_json() for e in d.start()]
    for a in SCRIPT:
        if a == "DEMO":
            req_pose = d.semantic_motion().positions[-1]
            eff = d.demonstration(demo_from(req_pose), file="recordings/rec_0001.csv")
        else:
            eff = d.answer(a)
        log += [e.to_json() for e in eff]
    return log


def test_same_inputs_give_the_same_state():
    a, b = make(), make()
    log_a, log_b = run_script(a), run_script(b)
    assert a.finished and b.finished
    assert log_a == log_b
    assert json.dumps(a.hierarchy.to_json()) == json.dumps(b.hierarchy.to_json())
    assert a.semantic_motion().allclose(b.semantic_motion())
    assert a.history == b.history
    json.dumps(a.history)  # JSON-ready
    # replaying the recorded history (as the session layer does from its journal)
    c = make()
    c.start()
    for rec in a.history:
        if rec["type"] == "answer":
            c.answer(rec["text"])
        else:
            c.demonstration(demo_from(c.semantic_motion().positions[-1]), file=rec["file"])
    assert c.hierarchy.to_json() == a.hierarchy.to_json()


def test_undo_takes_back_the_last_input():
    d = make()
    d.start()
    d.answer("yes")
    eff = d.undo()
    assert d.pending.question == Q_CORRECT and d.pending.question_id == "segment-0/judgement"
    assert of(eff, Play)[0].segment_index == 0 and eff[-1] is d.pending
    d.answer("wave")
    assert d.hierarchy.find_label("wave") == "motion:0"
    d.undo()
    assert d.hierarchy.find_label("wave") is None and d.history == []
    assert d.undo() == [Note("nothing to undo")]
    d.answer("no")
    eff = d.undo()
    d.answer("no")
    eff = d.undo()
    d.answer("no")
    eff = d.prompt_effects()
    assert isinstance(eff[-1], RequestDemonstration) and eff[0] is d.pending


# ---------------------------------------------------------------------- semantic motion
def test_semantic_motion_is_continuous_within_velocity_limits():
    learned, _ = learned_motion()
    d = make()
    d.start()
    d.answer("wave")  # 0: 0..2 s kept
    d.answer("unimportant")  # 2 discarded: a gap between 0's end and 3's start
    d.answer("hold")  # 3 kept
    req = of(d.answer("no"), RequestDemonstration)[0]  # 4 replaced
    # the demonstration ends far from where segment 5 starts (w0 +1.2 rad)
    demo = demo_from(req.start_pose, joint=4, amount=1.2, seconds=1.0)
    d.demonstration(demo)
    d.answer("twist")
    d.answer("lift")  # 5 kept
    sm = d.semantic_motion()
    assert sm.joint_names == NAMES
    assert np.allclose(np.diff(sm.times), 0.01) and sm.start == 0.0
    v = np.abs(sm.velocities())
    assert np.all(v <= VELOCITY + 1e-9), v.max(axis=0)
    steps = np.abs(np.diff(sm.positions, axis=0))
    assert np.all(steps <= VELOCITY * 0.01 + 1e-12)
    # it begins with segment 0, contains the demonstration, ends where segment 5 ends
    assert np.allclose(sm.positions[0], learned.at(0.0))
    assert np.allclose(sm.positions[-1], learned.at(8.0))
    assert np.isclose(sm.positions[:, 4].max(), demo.positions[-1, 4])
    # a transition was inserted: longer than the kept pieces alone
    kept = 2.0 + 1.5 + 1.0 + 1.0
    assert sm.duration > kept + 0.2
    # no transition where pieces meet: only segment 0 kept -> exactly its slice
    e = make()
    e.start()
    e.answer("wave")
    assert e.semantic_motion().allclose(learned.slice(0.0, 2.0), atol=1e-9)


def test_semantic_motion_needs_something_kept():
    d = make()
    d.start()
    assert not d.has_semantic_motion
    with pytest.raises(DialogueError):
        d.semantic_motion()
    eff = d.answer("unimportant")
    assert of(eff, Save)[0].what == ("hierarchy",)


def test_runs_on_real_segments():
    """The machine takes the learning package's Segment objects as they are."""
    from baxter_tutor.learning.segmentation import Segment, segment_trajectory

    learned, _ = learned_motion()
    segs = segment_trajectory(learned)
    assert segs and all(isinstance(s, Segment) for s in segs)
    d = ExpertDialogue(learned, segs)
    eff = d.start()
    asked = []
    while not d.finished:
        asked.append(d.current_segment.index)
        eff = d.answer(f"motion {len(asked)}")
    assert isinstance(eff[-1], Finished)
    skipped = set(d.hierarchy.skipped)
    assert sorted(set(asked) | skipped) == [s.index for s in segs]
    for s in segs:
        if s.index in skipped:
            assert s.moving == () and s.duration < 1.0
    sm = d.semantic_motion()
    assert np.all(np.abs(sm.velocities()) <= VELOCITY + 1e-9)
    assert np.allclose(sm.positions[-1], learned.positions[-1], atol=1e-6)


def test_grippers_are_carried_through_the_semantic_motion():
    learned, segs = learned_motion()
    grip = np.linspace(0.0, 100.0, learned.n_steps)
    learned = Trajectory(learned.times, learned.positions, NAMES, {"left": grip})
    d = ExpertDialogue(learned, segs)
    d.start()
    d.answer("wave")
    req = of(d.answer("no"), RequestDemonstration)[0]
    d.demonstration(demo_from(req.start_pose))  # no gripper column
    d.answer("bend")
    sm = d.semantic_motion()
    g = sm.grippers["left"]
    assert g.shape == (sm.n_steps,) and g[0] == 0.0
    # the learned gripper over segment 0 (0..25), then the demonstration of segment 2 (no
    # gripper column) holds the learned value where segment 2 starts (2.4 s -> 30)
    assert np.isclose(g[200], 25.0) and np.isclose(g[-1], 30.0) and np.all(np.diff(g) >= 0)
