"""The expert dialogue state machine: every answer kind, labels, parts, demonstrations, replay,
the strict answer parser, parts started in the dialogue, ``continue`` and known motions
recognised by what they are.

Unit tests on a synthetic learned motion with small fake segments that have the fields of
``baxter_tutor.learning.segmentation.Segment`` (index, start, end, classes, joint_names,
displacement, description, moving, duration).
"""

from __future__ import annotations

import dataclasses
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
    Confirmation,
    DialogueError,
    ExpertDialogue,
    Finished,
    Note,
    Play,
    RequestDemonstration,
    ReturnTo,
    Save,
    Say,
    SemanticHierarchy,
)
from baxter_tutor.dialogue import phrases as P
from baxter_tutor.dialogue.answers import normalize_label, parse_answer, parse_judgement
from baxter_tutor.dialogue.matching import DEFAULT_SPREAD, MATCH_FACTOR, match_motion
from baxter_tutor.dialogue.phrases import REASK_JUDGEMENT, REASK_NAME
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


@dataclass(frozen=True)
class SpreadSegment(FakeSegment):
    spread: tuple[float, ...] = ()


#: (start, end, {joint index: velocity rad/s}) of the synthetic learned motion.
PLAN = [
    (0.0, 2.0, {1: 0.3}),  # 0: s1 up
    (2.0, 2.4, {}),  # 1: still, short -> skipped
    (2.4, 4.0, {3: 0.4}),  # 2: e1 bends
    (4.0, 5.5, {}),  # 3: still, long -> asked (a hold)
    (5.5, 7.0, {1: -0.3}),  # 4: s1 down
    (7.0, 8.0, {5: 0.5}),  # 5: w1
]


def learned_motion(plan=PLAN, spread=None) -> tuple[Trajectory, list[FakeSegment]]:
    """The learned motion of ``plan`` and its segments (``spread``: what every segment
    carries, or None)."""
    n = int(round(plan[-1][1] * 100)) + 1
    t = np.round(np.arange(0, n) * 0.01, 10)
    vel = np.zeros((t.size, 7))
    for a, b, v in plan:
        m = (t >= a) & (t < b)
        for j, s in v.items():
            vel[m, j] = s
    q = POSES["neutral"]["left"] + np.vstack([np.zeros(7), np.cumsum(vel[:-1], axis=0) * 0.01])
    traj = Trajectory(t, q, NAMES)
    segs = []
    for i, (a, b, v) in enumerate(plan):
        cls = tuple(1 if v.get(j, 0) > 0 else 3 if v.get(j, 0) < 0 else 2 for j in range(7))
        disp = tuple(float(v.get(j, 0.0) * (b - a)) for j in range(7))
        desc = ", ".join(f"{NAMES[j][5:]} moves" for j in v) or "hold"
        seg = FakeSegment(i, a, b, cls, NAMES, disp, desc)
        if spread is not None:
            seg = SpreadSegment(*dataclasses.astuple(seg), spread=tuple(spread))
        segs.append(seg)
    return traj, segs


def make(**kw) -> ExpertDialogue:
    traj, segs = learned_motion()
    return ExpertDialogue(traj, segs, **kw)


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
def test_only_exact_one_word_answers_are_commands():
    for w in ("yes", "Y", " YES ", "\tyes"):
        assert parse_judgement(w) == "yes"
    for w in ("no", "N", " No "):
        assert parse_judgement(w) == "no"
    for w in ("unimportant", "U", "Unimportant "):
        assert parse_judgement(w) == "unimportant"
    assert parse_judgement(" Continue ") == "continue"
    parts = ("Hello", "Please")
    # anything else is a label, however it starts (issue 15)
    for label in (
        "yank up",
        "nope",
        "unimportant stuff",
        "nod",
        "reach",
        "yeah",
        "skip",
        "correct",
        "not important",
        "uno",
        "continued",
        "y wave",
    ):
        assert parse_judgement(label) is None, label
        a = parse_answer(label, parts)
        assert (a.kind, a.label) == ("label", label), label
    # a command word with punctuation is neither a command nor a label
    for odd in ("yes.", "No!", "u."):
        assert parse_answer(odd, parts).problem == "reserved", odd
    assert normalize_label("  Wave \t Hand ") == normalize_label("wave hand") == "wave hand"
    a = parse_answer("please:  Big   Circle", parts)
    assert (a.kind, a.part, a.label, a.new_part) == ("label", "Please", "Big Circle", False)
    a = parse_answer("Goodbye: wave", parts)
    assert (a.kind, a.part, a.label, a.new_part) == ("label", "Goodbye", "wave", True)
    a = parse_answer(" please : ", parts)
    assert (a.kind, a.part, a.new_part) == ("part", "Please", False)
    assert parse_answer("Please: circle: up", parts).label == "circle: up"
    for bad in ("42", "???", "maybe", "help", "x" * 61, "42: wave", ": wave"):
        assert parse_answer(bad, parts).kind == "invalid", bad
    assert parse_answer("   ", parts).kind == "empty"


@pytest.mark.parametrize(
    "text, code",
    [
        ("\x1b[2Jwave", "U+001B"),
        ("wave\u202e", "U+202E"),
        ("Please: \u2066wave", "U+2066"),
        ("wa\x7fve", "U+007F"),
        ("\x85wave", "U+0085"),
        ("wave\u2028hand", "U+2028"),
        ("yes\x00", "U+0000"),
    ],
)
def test_control_characters_are_refused_with_a_clear_re_ask(text, code):
    assert parse_answer(text, ("Hello",)).codes == (code,)
    for first in (True, False):
        d = make()
        d.start()
        if not first:
            d.answer("yes")
        eff = d.answer(text)
        [ask] = eff
        assert code in ask.question and text not in ask.question
        assert ask.question_id == ("segment-0/judgement" if first else "segment-0/label")
        assert d.hierarchy.motions_in_order() == [] and d.parts == ("Hello", "Please")
    assert parse_answer("wave\u200dhand", ("Hello",)).kind == "label"  # a joiner is fine


@pytest.mark.parametrize(
    "task, parts, what, code",
    [
        ("Hello, please", ("He\u202ello", "Please"), "part 1", "U+202E"),
        ("Hello, please", ("Hello", "Plea\x1bse"), "part 2", "U+001B"),
        ("Hello,\u2028please", ("Hello",), "the task's name", "U+2028"),
        ("Hello\x85", ("Hello",), "the task's name", "U+0085"),  # \s would eat it
        ("Hello", ("Hel\x1flo",), "part 1", "U+001F"),  # and this
    ],
)
def test_control_characters_in_the_task_or_parts_are_refused(task, parts, what, code):
    traj, segs = learned_motion()
    with pytest.raises(DialogueError) as err:
        ExpertDialogue(traj, segs, task=task, parts=parts)
    text = str(err.value)
    assert text.startswith(f"{what} contains control characters ({code})") and err.value.hint
    assert chr(int(code[2:], 16)) not in text  # named, never echoed
    assert ExpertDialogue(traj, segs, task="Hello,\tplease", parts=("Hel\u200dlo",)).parts == (
        "Hel\u200dlo",
    )  # a tab is a space, a joiner is fine (as in answers)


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


#: A motion with a repeat: s1 up, back down, up again from the same pose, then up further
#: (same shape, another start pose) and e1 (another shape, from where 5 ended).
REPEAT_PLAN = [
    (0.0, 1.0, {1: 0.3}),  # 0: s1 up from P
    (1.0, 1.5, {}),  # 1: skipped
    (1.5, 2.5, {1: -0.3}),  # 2: s1 down, back to P
    (2.5, 3.0, {}),  # 3: skipped
    (3.0, 4.0, {1: 0.3}),  # 4: s1 up from P: the same motion as 0
    (4.0, 5.0, {1: 0.3}),  # 5: s1 up again, from higher up: same shape, another start
    (5.0, 6.0, {3: 0.3}),  # 6: e1 from where 5 ended: another shape
]
#: Shape and start pose apart: s1 up from P and back to P exactly, then e1 from P (another
#: shape from exactly segment 0's start pose), e1 back to 0.04 rad short of P, then s1 up
#: from there (segment 0's shape, its start pose 0.04 rad off on e1: within the tolerance
#: 2 * sqrt(2) * DEFAULT_SPREAD = 0.057 rad of segments without a spread).
SHAPE_PLAN = [
    (0.0, 1.0, {1: 0.3}),  # 0: s1 up from P
    (1.0, 2.0, {1: -0.3}),  # 1: s1 down, back to P
    (2.0, 3.0, {3: 0.3}),  # 2: e1 bends from P: another shape, the same start pose
    (3.0, 4.0, {3: -0.26}),  # 3: e1 back, to P + 0.04 rad on e1
    (4.0, 5.0, {1: 0.3}),  # 4: s1 up from P + 0.04 on e1: the same shape, offset
]


def make_repeat(spread=None) -> ExpertDialogue:
    return ExpertDialogue(*learned_motion(REPEAT_PLAN, spread))


def test_known_label_on_the_same_motion_says_i_know_plays_stored_and_records_repeat():
    d = make_repeat()
    d.start()
    d.answer("yes")
    d.answer("wave")  # segment 0
    d.answer("down")  # segment 2
    d.answer("yes")  # segment 4
    eff = d.answer("  WAVE ")  # same label, other spelling, same motion from the same pose
    assert texts(eff) == [SAY_KNOWN]
    stored = of(eff, Play)[0]
    learned, _ = learned_motion(REPEAT_PLAN)
    assert stored.label == "wave" and stored.segment_index == 0
    assert stored.trajectory.allclose(learned.slice(0.0, 1.0))  # the stored motion itself
    rep = d.hierarchy.node("repeat:4")
    assert rep["kind"] == "repeat" and rep["repeats"] == "motion:0" and rep["label"] == "wave"
    returns = of(eff, ReturnTo)
    assert len(returns) == 1 and np.allclose(returns[0].pose, learned.at(4.0))
    # the effects come in order: say, play the stored motion, ..., return, next segment
    kinds = [type(e).__name__ for e in eff]
    assert kinds.index("Say") < kinds.index("Play") < kinds.index("ReturnTo")
    assert of(eff, Play)[-1].segment_index == 5 and d.hierarchy.labels() == ["wave", "down"]


@pytest.mark.parametrize(
    "plan, before, segment, why",
    [
        (REPEAT_PLAN, ["wave", "down", "up"], 5, "the same shape from another start pose"),
        (SHAPE_PLAN, ["wave", "down"], 2, "another shape from exactly the same start pose"),
    ],
    ids=["same-shape-other-pose", "other-shape-same-pose"],
)
def test_known_label_on_a_different_motion_is_asked_about(plan, before, segment, why):
    """Shape and start pose are each enough to make another motion of a known label."""
    learned, segs = learned_motion(plan)
    d = ExpertDialogue(learned, segs)
    d.start()
    for a in before:
        d.answer(a)
    assert d.current_segment.index == segment
    seg = segs[segment]
    piece, known = learned.slice(seg.start, seg.end), learned.slice(0.0, 1.0)
    match = match_motion(piece, known, None, None)
    if plan is SHAPE_PLAN:  # the premise: nothing but the shape differs
        assert np.allclose(piece.positions[0], known.positions[0], rtol=0, atol=1e-12)
        assert match.pose_ratio < 1e-9 and match.shape_ratio > 1.0
    else:
        assert match.shape_ratio < 1e-9 and match.pose_ratio > 1.0
    eff = d.answer("Wave")
    [ask] = eff
    assert (
        ask.question
        == P.q_same_name("Wave")
        == ("'Wave' was a different motion before: is this a new motion with the same name?")
    ), why
    assert ask.awaiting == "confirmation" and ask.question_id.endswith("/confirmation/same_name")
    assert d.confirmation.kind == "same_name" and d.confirmation.known == ("motion:0",)
    assert not of(eff, Play) and d.hierarchy.holds_segment(segment) is None
    # anything but yes or no is re-asked
    [again] = d.answer("maybe")
    assert again.question.startswith(P.REASK_YES_NO) and again.question_id == ask.question_id
    # yes: a new motion with the same name, kept distinct (a red box, not a repeat)
    eff = d.answer("y")
    assert texts(eff) == [SAY_NEW]
    node = d.hierarchy.node(f"motion:{segment}")
    assert node["kind"] == "motion" and node["label"] == "Wave"
    assert d.hierarchy.motions_named("wave") == ["motion:0", f"motion:{segment}"]
    assert not [m for m in d.hierarchy.motions_in_order() if m["kind"] == "repeat"]


def test_the_same_shape_from_a_start_pose_within_tolerance_is_the_known_motion():
    """Segment 4 of SHAPE_PLAN does what segment 0 did, from 0.04 rad off on e1: shapes are
    compared relative to their own first pose, so the offset counts once (as the start pose,
    within tolerance), not along the whole motion too."""
    learned, segs = learned_motion(SHAPE_PLAN)
    piece, known = learned.slice(4.0, 5.0), learned.slice(0.0, 1.0)
    offset = piece.positions[0] - known.positions[0]
    assert np.allclose(offset, [0, 0, 0, 0.04, 0, 0, 0])  # the premise
    match = match_motion(piece, known, None, None)
    tol = MATCH_FACTOR * np.sqrt(2) * DEFAULT_SPREAD
    assert match.shape_ratio < 1e-9, "the shape, taken relative to the start, is the same"
    assert match.pose_ratio == pytest.approx(0.04 / tol) and match.same
    d = ExpertDialogue(learned, segs)
    d.start()
    for a in ["wave", "down", "bend", "straighten"]:
        d.answer(a)
    eff = d.answer("wave")  # segment 4
    assert texts(eff) == [SAY_KNOWN] and d.hierarchy.node("repeat:4")["repeats"] == "motion:0"


def test_no_to_the_same_name_question_asks_for_another_name():
    d = make_repeat()
    d.start()
    d.answer("wave")
    d.answer("down")
    d.answer("up")
    [ask] = d.answer("wave")  # segment 5: another start pose
    [ask] = d.answer("no")
    assert ask.question == P.Q_OTHER_NAME and ask.awaiting == "label"
    assert ask.question_id == "segment-5/label" and d.confirmation is None
    assert texts(d.answer("higher wave")) == [SAY_NEW]
    assert d.hierarchy.node("motion:5")["label"] == "higher wave"


def test_a_repeat_matches_the_right_one_of_two_motions_with_one_name():
    """After 'yes, a new motion with the same name', a later segment is matched against each
    motion of that name and repeats the one it is."""
    plan = REPEAT_PLAN[:5] + [(4.0, 5.0, {1: -0.3}), (5.0, 6.0, {1: 0.3})]  # 5 down, 6 up
    d = ExpertDialogue(*learned_motion(plan))
    d.start()
    d.answer("wave")  # 0: up from P
    d.answer("wave")  # 2: down from P + 0.3: a different motion ...
    assert d.confirmation is not None
    d.answer("yes")  # ... kept as a second "wave"
    eff = d.answer("wave")  # 4: up from P: the first one
    assert texts(eff) == [SAY_KNOWN] and d.hierarchy.node("repeat:4")["repeats"] == "motion:0"
    eff = d.answer("wave")  # 5: down from P + 0.3: the second one
    assert texts(eff) == [SAY_KNOWN] and d.hierarchy.node("repeat:5")["repeats"] == "motion:2"


def test_matching_is_within_the_demonstrations_spread():
    """Segment 5 (s1 up from 0.3 rad higher) is another motion when the demonstrations agree
    within 0.02 rad, and the same when they spread 0.15 rad on every joint (tolerance
    2 * sqrt(2) * 0.15 = 0.42 rad > 0.3 rad)."""
    for spread, known in ((0.02, False), (0.15, True)):
        d = make_repeat(spread=[spread] * 7)
        d.start()
        d.answer("wave")
        d.answer("down")
        d.answer("up")
        eff = d.answer("wave")  # segment 5
        assert (texts(eff) == [SAY_KNOWN]) is known, spread
        assert (d.confirmation is None) is known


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


def test_an_unknown_part_prefix_asks_before_starting_a_part():
    d = make()
    d.start()
    eff = d.answer("Goodbye: wave")
    assert len(eff) == 1 and isinstance(eff[0], Ask)
    assert (
        eff[0].question
        == P.q_new_part("Goodbye", "wave")
        == ("There is no part 'Goodbye' yet: start a new part 'Goodbye' with the motion 'wave'?")
    )
    assert eff[0].question_id == "segment-0/confirmation/new_part"
    assert d.confirmation == Confirmation("new_part", "wave", "Goodbye")
    assert d.hierarchy.motions_in_order() == [] and d.parts == ("Hello", "Please")
    # no: the part is not made; the robot asks for the name again
    [ask] = d.answer("n")
    assert ask.question == P.Q_OTHER_NAME and ask.awaiting == "label"
    assert d.parts == ("Hello", "Please") and d.current_part == "Hello"
    d.answer("Goodbye: wave")
    eff = d.answer("yes")  # yes: the part is started and the motion joins it
    assert texts(eff) == [P.say_new_part("Goodbye"), SAY_NEW]
    assert d.parts == ("Hello", "Please", "Goodbye") and d.current_part == "Goodbye"
    assert d.hierarchy.node("motion:0")["part"] == "Goodbye"
    assert d.hierarchy.children("part:2") == ["motion:0", "endpoint:2"]


def test_a_part_name_alone_moves_to_that_part_at_any_question():
    d = make()
    d.start()
    eff = d.answer("please:")  # at "Is the motion correct?"
    assert texts(eff) == [P.say_part("Please")] and eff[-1] is d.pending
    assert d.pending.question == Q_CORRECT and d.pending.question_id == "segment-0/judgement"
    assert d.current_part == "Please" and d.hierarchy.motions_in_order() == []
    d.answer("yes")
    d.answer("Goodbye:")  # at the name question: a new part, asked first ...
    eff = d.answer("yes")  # ... and started
    assert texts(eff) == [P.say_new_part("Goodbye")] and of(eff, Save)
    assert d.pending.question == Q_NAME and d.current_part == "Goodbye"
    d.answer("wave")
    d.answer("no")  # segment 2: a demonstration is awaited
    eff = d.answer("Hello:")
    assert texts(eff) == [P.say_part("Hello")] and d.pending.awaiting == "demonstration"
    assert d.parts == ("Hello", "Please", "Goodbye") and d.current_part == "Hello"
    assert d.hierarchy.node("motion:0")["part"] == "Goodbye"
    # undo takes a new part back like any answer
    for _ in range(4):
        d.undo()
    assert d.parts == ("Hello", "Please") and d.hierarchy.parts == ("Hello", "Please")
    assert d.pending.question_id == "segment-0/confirmation/new_part"


@pytest.mark.parametrize("stage", ["judgement", "label", "demonstration", "confirmation"])
def test_an_unknown_part_name_alone_asks_first_like_part_and_label(stage):
    """``Goodbye:`` alone, at any question, asks before it starts a part, as ``Goodbye: wave``
    does: a typo never grows the task silently. ``yes`` starts the part and puts the question
    before it again; ``no`` puts that question again and starts nothing."""
    for answer in ("yes", "no"):
        d = make_repeat()
        d.start()
        if stage == "label":
            d.answer("yes")
        elif stage == "demonstration":
            d.answer("no")
        elif stage == "confirmation":
            d.answer("wave")
            d.answer("down")
            d.answer("up")
            d.answer("wave")  # segment 5: the same-name question
        before = d.pending
        assert before.awaiting == stage
        eff = d.answer(" goodbye :")
        [ask] = eff
        assert (
            ask.question
            == P.q_new_part("goodbye")
            == ("There is no part 'goodbye' yet: start a new part 'goodbye'?")
        )
        assert ask.question_id == before.question_id.split("/")[0] + "/confirmation/new_part"
        assert d.confirmation == Confirmation("new_part", None, "goodbye")
        assert d.parts == ("Hello", "Please") and d.hierarchy.parts == ("Hello", "Please")
        [again] = d.answer("maybe")  # re-asked like any yes/no question
        assert again.question == f"{P.REASK_YES_NO} {ask.question}"
        eff = d.answer(answer)
        assert eff[-1] == before and d.pending == before and d.awaiting == stage
        if answer == "yes":
            assert texts(eff) == [P.say_new_part("goodbye")] and of(eff, Save)
            assert d.parts == ("Hello", "Please", "goodbye") and d.current_part == "goodbye"
        else:
            assert eff == [before] and d.parts == ("Hello", "Please")
            assert d.current_part == "Hello"
        if stage == "confirmation":  # the question it interrupted is still pending
            assert d.confirmation == Confirmation("same_name", "wave", None, ("motion:0",))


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
    for empty in ("", "  \t "):
        eff = d.answer(empty)
        assert len(eff) == 1 and eff[0].question.startswith("The name cannot be empty.")
        assert eff[0].awaiting == "label" and eff[0].question_id == "segment-0/label"
    for bad in ("yes", "no", "u", "123", "42: wave"):
        assert d.answer(bad)[0].question == REASK_NAME
    assert d.hierarchy.motions_in_order() == []
    assert texts(d.answer("wave")) == [SAY_NEW]


@pytest.mark.parametrize("word", ["unimportant", "u", "U ", " Unimportant"])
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
    """A re-demonstration of segment 4 that does what segment 0 did, from where it started."""
    d = make_repeat()
    d.start()
    d.answer("wave")
    d.answer("down")
    req = of(d.answer("no"), RequestDemonstration)[0]  # segment 4
    demo = demo_from(req.start_pose, joint=1, amount=0.3, seconds=1.0)
    d.demonstration(demo)
    eff = d.answer("Wave")
    assert texts(eff) == [SAY_KNOWN] and of(eff, Play)[0].segment_index == 0
    rep = d.hierarchy.node("repeat:4")
    assert rep["source"] == "demonstration" and rep["repeats"] == "motion:0"
    assert len(of(eff, ReturnTo)) == 1
    # a demonstration of another joint under the same name is asked about
    req = of(d.answer("no"), RequestDemonstration)[0]  # segment 5
    d.demonstration(demo_from(req.start_pose, joint=4, amount=0.3, seconds=1.0))
    assert d.answer("wave")[0].awaiting == "confirmation"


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
SCRIPT = [
    "yes",
    "wave",
    "huh",
    "Please: circle",
    "no",
    "DEMO",
    "twist",
    "Goodbye:",
    "yes",
    "continue",
    "wave",
    "yes",
]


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


# ---------------------------------------------------------------------- continue
def test_continue_joins_the_segment_to_the_previous_subtask():
    learned, _ = learned_motion()
    d = make()
    d.start()
    d.answer("lift")  # segment 0 (s1 up, 0..2 s)
    eff = d.answer("Continue")  # segment 2 (e1 bends, 2.4..4 s): the same motion, continued
    assert texts(eff) == [P.say_continued("lift")]
    assert of(eff, Save)[0].what == ("hierarchy", "semantic_motion")
    assert d.pending.question_id == "segment-3/judgement"  # on to the next segment
    h = d.hierarchy
    node = h.node("motion:0")
    assert node["joined"] == [2] and node["end"] == 4.0 and node["kind"] == "motion"
    assert node["joints_moving"] == ["s1", "e1"] and "then e1 moves" in node["description"]
    assert [m["id"] for m in h.motions_in_order()] == ["motion:0"]  # no false repeat ...
    assert h.discarded == () and h.joined == (2,)  # ... and nothing thrown away
    # the subtask's trajectory now runs from segment 0's start to segment 2's end, and so
    # does the semantic motion (the skipped still segment 1 between them is bridged over)
    traj = d.trajectory_of("motion:0")
    assert np.allclose(traj.positions[0], learned.at(0.0))
    assert np.allclose(traj.positions[-1], learned.at(4.0))
    assert node["duration"] == pytest.approx(traj.duration) and traj.duration >= 3.6 - 1e-9
    assert d.semantic_motion().allclose(traj.shifted(-traj.start), atol=1e-9)
    assert np.allclose(h.node("endpoint:0")["pose"], learned.at(4.0))
    while not d.finished:
        eff = d.answer("unimportant")
    assert "1 joined to the previous subtask" in of(eff, Finished)[0].summary


def test_continue_needs_a_subtask_before_it():
    d = make()
    d.start()
    [ask] = d.answer("continue")
    assert ask.question == f"{P.NOTHING_TO_CONTINUE} {P.REASK_JUDGEMENT}"
    assert ask.question_id == "segment-0/judgement" and d.continues is None
    d.answer("u")
    [ask] = d.answer("continue")  # segment 0 was discarded: still nothing kept
    assert ask.question_id == "segment-2/judgement"
    d.answer("bend")
    assert d.continues == "bend"


def test_continue_at_the_name_question_joins_the_demonstration():
    learned, _ = learned_motion()
    d = make()
    d.start()
    d.answer("lift")
    req = of(d.answer("no"), RequestDemonstration)[0]  # segment 2 re-demonstrated
    demo = demo_from(req.start_pose, joint=4, amount=0.4, seconds=1.0)
    d.demonstration(demo, file="recordings/rec_0001.csv")
    assert d.continues == "lift"
    eff = d.answer("continue")
    assert texts(eff) == [P.say_continued("lift")]
    [ret] = of(eff, ReturnTo)
    assert np.allclose(ret.pose, learned.at(4.0))  # back to where segment 2 ends
    node = d.hierarchy.node("motion:0")
    assert node["source"] == "demonstration" and node["recording"] == "recordings/rec_0001.csv"
    assert np.allclose(node["end_pose"], demo.positions[-1])
    assert np.allclose(d.trajectory_of("motion:0").positions[-1], demo.positions[-1])
    # the next demonstration starts where the joined subtask ends
    req = of(d.answer("no"), RequestDemonstration)[0]
    assert np.allclose(req.start_pose, demo.positions[-1])


def test_continue_is_replayed_and_undone_like_any_answer():
    a = make()
    a.start()
    for text in ["lift", "continue", "hold"]:
        a.answer(text)
    b = make()
    b.start()
    for rec in a.history:
        b.answer(rec["text"])
    assert b.hierarchy.to_json() == a.hierarchy.to_json()
    assert b.semantic_motion().allclose(a.semantic_motion())
    assert [r["question_id"] for r in a.history][1] == "segment-2/judgement"
    a.undo()
    a.undo()
    assert a.hierarchy.joined == () and a.pending.question_id == "segment-2/judgement"
    assert a.hierarchy.node("motion:0")["end"] == 2.0


# ---------------------------------------------------------------------- one home for phrases
def test_the_dialogue_phrases_are_not_copied_elsewhere():
    """Every sentence of ``phrases.py`` is written there only: a copy elsewhere (the session
    layer's "nothing to undo" was one) drifts apart when the wording changes. The scan
    covers the package except the TUI, whose own copy (tui/expert.py, Q_DEMO) belongs to the
    TUI's engineer."""
    import ast
    from pathlib import Path

    import baxter_tutor

    sentences = {v: k for k, v in vars(P).items() if k.isupper() and isinstance(v, str)}
    package = Path(baxter_tutor.__file__).parent
    copies = []
    for path in sorted(package.rglob("*.py")):
        rel = path.relative_to(package).as_posix()
        if rel == "dialogue/phrases.py" or rel.startswith("tui/"):
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Constant) and node.value in sentences:
                copies.append(f"{rel}:{node.lineno} copies phrases.{sentences[node.value]}")
    assert copies == []


def test_continue_after_a_repeat_makes_it_a_motion_of_its_own():
    """A repeat extended by ``continue`` is no longer the motion it repeated (it is longer,
    and goes on elsewhere): it becomes a new motion with the same name, and a note says so,
    instead of a repeat of 'wave' (1 s) that holds 2 s of motion."""
    learned, _ = learned_motion(REPEAT_PLAN)
    d = make_repeat()
    d.start()
    for a in ["wave", "down", "wave"]:  # segment 4 repeats segment 0
        d.answer(a)
    assert d.hierarchy.node("repeat:4")["repeats"] == "motion:0" and d.continues == "wave"
    eff = d.answer("continue")  # segment 5 continues it
    assert texts(eff) == [P.say_continued("wave")]
    assert [n.text for n in of(eff, Note)] == [P.note_repeat_continued(4, "wave")]
    h = d.hierarchy
    assert "repeat:4" not in h.graph and h.holds_segment(5) == "motion:4"
    node = h.node("motion:4")
    assert node["kind"] == "motion" and "repeats" not in node and node["joined"] == [5]
    assert node["label"] == "wave" and node["end"] == 5.0 and node["duration"] == 2.0
    assert h.motions_named("wave") == ["motion:0", "motion:4"]
    assert h.children("part:0") == ["motion:0", "motion:2", "motion:4", "endpoint:0"]
    assert d.trajectory_of("motion:4").allclose(learned.slice(3.0, 5.0), atol=1e-9)
    assert SemanticHierarchy.from_json(h.to_json()).to_json() == h.to_json()  # still valid
    eff = d.answer("u")  # segment 6, and the end
    assert "3 subtasks kept (3 new, 0 repeated, 0 demonstrated)" in of(eff, Finished)[0].summary
    # undo brings the repeat back
    d.undo()
    d.undo()
    assert d.hierarchy.node("repeat:4")["repeats"] == "motion:0"
    assert d.trajectory_of("repeat:4").duration == pytest.approx(1.0)


def test_continue_after_a_discarded_segment_joins_the_last_kept_subtask():
    """``continue`` right after an unimportant segment joins the subtask kept before it: the
    discarded segment stays discarded and is bridged by a velocity-limited transition, as
    in the semantic motion."""
    learned, _ = learned_motion()
    d = make()
    d.start()
    d.answer("lift")  # segment 0 (s1 up, 0..2 s)
    d.answer("u")  # segment 2 (e1 bends 0.64 rad) discarded
    assert d.current_segment.index == 3 and d.continues == "lift"
    eff = d.answer("continue")  # segment 3 (a hold, where segment 2 ended) joins "lift"
    assert texts(eff) == [P.say_continued("lift")]
    h = d.hierarchy
    assert h.discarded == (2,) and h.joined == (3,) and h.node("motion:0")["joined"] == [3]
    traj = d.trajectory_of("motion:0")
    assert np.allclose(traj.positions[0], learned.at(0.0))
    assert np.allclose(traj.positions[-1], learned.at(5.5))
    steps = np.abs(np.diff(traj.positions, axis=0))
    assert np.all(steps <= VELOCITY * 0.01 + 1e-12)  # the 0.64 rad gap is bridged ...
    assert traj.duration > 2.0 + 1.5 + 0.2  # ... by a transition between the two pieces
    assert h.node("motion:0")["duration"] == pytest.approx(traj.duration)
