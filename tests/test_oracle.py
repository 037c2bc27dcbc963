"""The simulated expert (baxter_tutor/study/oracle.py): what it answers, and a whole dialogue.

Synthetic learned motions are made from the gold script itself, with one input corrupted, a
nudge inserted or two inputs run together; their segments come straight from the script's
input spans, so each test knows exactly which segment is which.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import baxter_tutor
from baxter_tutor.dialogue import ExpertDialogue, RequestDemonstration
from baxter_tutor.dialogue.answers import parse_answer
from baxter_tutor.learning.metrics import dtw_rmse
from baxter_tutor.learning.segmentation import Segment
from baxter_tutor.robot.control_script import (
    ControlInput,
    ControlScript,
    Wait,
    load_control_script,
    parse_control_script,
    run_control_script,
)
from baxter_tutor.robot.joints import SHORT_NAMES, joint_names
from baxter_tutor.study.oracle import OracleExpert, combined_label, label_components

GOLD_PATH = Path(baxter_tutor.__file__).parent / "data" / "gold.ctl"


@pytest.fixture(scope="module")
def gold_script() -> ControlScript:
    return load_control_script(GOLD_PATH)


@pytest.fixture(scope="module")
def gold(gold_script):
    traj, _ = run_control_script(gold_script)
    return traj


def _learned(script: ControlScript):
    """The script's motion (arm joints only) and one Segment per step (waits are still)."""
    traj, _ = run_control_script(script)
    traj = traj.select(joint_names("left"))
    t = 0.0
    segs = []
    for k, st in enumerate(script.steps):
        t1 = round(t + st.duration, 2)
        rates = st.rates if isinstance(st, ControlInput) else {}
        classes = tuple(
            1 if rates.get(j, 0) > 0 else 3 if rates.get(j, 0) < 0 else 2 for j in SHORT_NAMES
        )
        disp = tuple(float(x) for x in traj.at(t1) - traj.at(t))
        segs.append(Segment(k, t, min(t1, traj.end), classes, traj.joint_names, disp, f"step {k}"))
        t = t1
    return traj, segs


def _with_steps(script: ControlScript, steps) -> ControlScript:
    return ControlScript(script.arm, script.start, tuple(steps), script.parts)


def _input_step(script: ControlScript, k: int) -> int:
    """Position in ``script.steps`` of control input ``k``."""
    return [i for i, s in enumerate(script.steps) if isinstance(s, ControlInput)][k]


@pytest.fixture(scope="module")
def corrupted(gold_script):
    """The gold with a pure nudge (of a joint the gold never moves) before input 1, and
    input 4 (Please's "turn the palm to the chest") driven at 1.8 times its rates."""
    steps = list(gold_script.steps)
    i4 = _input_step(gold_script, 4)
    bad = steps[i4]
    steps[i4] = ControlInput(
        0, {j: 1.8 * r for j, r in bad.rates.items()}, bad.duration, None, bad.part
    )
    i1 = _input_step(gold_script, 1)
    used = {j for inp in gold_script.inputs for j in inp.rates}
    idle = next(j for j in SHORT_NAMES if j not in used)
    steps[i1:i1] = [ControlInput(0, {idle: 0.4}, 0.3, None, "Hello"), Wait(0, 0.3)]
    script = _with_steps(gold_script, steps)
    traj, segs = _learned(script)
    nudge = segs[i1].index
    bad_seg = segs[i4 + 2].index  # two steps were inserted before it
    return script, traj, segs, nudge, bad_seg, idle


def _dialogue_at(traj, segs, index: int, oracle: OracleExpert) -> ExpertDialogue:
    """A dialogue driven by the oracle up to the first question about segment ``index``."""
    d = ExpertDialogue(traj, segs)
    d.start()
    while d.current_segment is not None and d.current_segment.index != index:
        lines = oracle.answer_pending(d)
        if lines[0] == "script":
            req = next(e for e in d.prompt_effects() if isinstance(e, RequestDemonstration))
            d.demonstration(oracle.demonstration_trajectory(lines, req.start_pose))
        else:
            for ln in lines:
                d.answer(ln)
    assert d.pending is not None and d.pending.awaiting == "judgement"
    return d


def test_pure_nudge_is_unimportant(gold_script, gold, corrupted):
    _, traj, segs, nudge, _, idle = corrupted
    oracle = OracleExpert(gold_script, gold, learned=traj)
    plan = oracle.plan(traj, segs)
    assert plan[nudge].verdict == "unimportant"
    assert idle in plan[nudge].reason
    d = _dialogue_at(traj, segs, nudge, oracle)
    assert oracle.respond(d.pending, d) == ["unimportant"]


def test_good_segment_gets_its_label(gold_script, gold, corrupted):
    _, traj, segs, _, _, _ = corrupted
    oracle = OracleExpert(gold_script, gold, learned=traj)
    plan = oracle.plan(traj, segs)
    first = plan[segs[0].index]
    assert first.verdict == "label" and first.inputs == (0,)
    d = _dialogue_at(traj, segs, segs[0].index, oracle)
    lines = oracle.respond(d.pending, d)
    # the first good segment is answered with its label directly (yes + label)
    assert lines == [gold_script.inputs[0].label]
    assert parse_answer(lines[0], ("Hello", "Please")).kind == "label"
    # the next good one goes through "yes" then the name question
    second = next(
        s
        for s in segs
        if s.index in plan and plan[s.index].verdict == "label" and s.index != segs[0].index
    )
    assert plan[second.index].direct is False
    d2 = _dialogue_at(traj, segs, second.index, oracle)
    assert oracle.respond(d2.pending, d2) == ["yes"]
    (ask,) = [e for e in d2.answer("yes") if getattr(e, "awaiting", None) == "label"]
    assert oracle.respond(ask, d2) == [gold_script.inputs[plan[second.index].inputs[0]].label]


def test_bad_segment_gets_no_and_a_precise_demonstration(gold_script, gold, corrupted):
    _, traj, segs, _, bad, _ = corrupted
    oracle = OracleExpert(gold_script, gold, learned=traj, skill=None)
    decision = oracle.plan(traj, segs)[bad]
    assert decision.verdict == "redo" and decision.inputs == (4,)
    assert decision.error > oracle.tolerance
    d = _dialogue_at(traj, segs, bad, oracle)
    assert oracle.respond(d.pending, d) == ["no"]
    effects = d.answer("no")
    ask = next(e for e in effects if getattr(e, "awaiting", None) == "demonstration")
    req = next(e for e in effects if isinstance(e, RequestDemonstration))
    assert oracle.respond(ask, d) == []  # the demonstration answers the request
    lines = oracle.respond(req, d)
    assert lines[0] == "script" and lines[-1] == "end"
    assert not any(ln.startswith("start") for ln in lines)
    # the body is the gold input, rates and duration, and parses as a control script
    body = parse_control_script("start untuck\n" + "\n".join(lines[1:-1]))
    gold_input = gold_script.inputs[4]
    assert body.inputs[0].rates == pytest.approx(gold_input.rates)
    assert body.inputs[0].duration == pytest.approx(gold_input.duration)
    demo = oracle.demonstration_trajectory(lines, req.start_pose)
    np.testing.assert_allclose(demo.positions[0], req.start_pose, atol=1e-12)
    np.testing.assert_allclose(
        demo.positions[-1] - demo.positions[0], oracle.inputs[4].displacement, atol=1e-9
    )
    name_ask = d.demonstration(demo)[0]
    assert name_ask.awaiting == "label"
    assert oracle.respond(name_ask, d) == [gold_script.inputs[4].label]


def test_two_inputs_run_together_are_redone_as_one(gold_script, gold):
    """Input 0 and 1 with the wait between them dropped and one segment over both."""
    steps = list(gold_script.steps)
    i0, i1 = _input_step(gold_script, 0), _input_step(gold_script, 1)
    merged = [steps[i0], steps[i1]]
    script = _with_steps(gold_script, merged + steps[i1 + 1 :])
    traj, segs = _learned(script)
    one = Segment(
        0,
        segs[0].start,
        segs[1].end,
        segs[0].classes,
        segs[0].joint_names,
        segs[0].displacement,
        "merged",
    )
    segs = [one] + [
        Segment(s.index, s.start, s.end, s.classes, s.joint_names, s.displacement, s.description)
        for s in segs[2:]
    ]
    oracle = OracleExpert(gold_script, gold, learned=traj, skill=None)
    decision = oracle.plan(traj, segs)[0]
    assert decision.verdict == "redo" and decision.inputs == (0, 1)
    lines = oracle.demonstration_lines(decision)
    assert lines[0] == "script" and lines[-1] == "end"
    assert len(lines) == 5 and lines[2].startswith("wait")  # input, gold wait, input
    label, part = oracle.label_for(decision)
    first, second = (i.label for i in gold_script.inputs[:2])
    assert label == f"{first} + {second}" and part == "Hello"


def test_full_dialogue_keeps_all_nine_labels_under_their_parts(gold_script, gold, corrupted):
    _, traj, segs, nudge, bad, _ = corrupted
    oracle = OracleExpert(gold_script, gold, learned=traj, skill=None)  # an exact expert
    d = oracle.run_dialogue(traj, segs)
    assert d.finished
    h = d.hierarchy
    kept = h.motions_in_order()
    want = [(i.label, i.part) for i in gold_script.inputs]
    assert [(m["label"], m["part"]) for m in kept] == want
    assert nudge in h.discarded
    assert [m["source"] for m in kept].count("demonstration") == 1
    # The semantic motion is closer to the gold than the learned one. It keeps each learned
    # piece at its absolute pose, so the offsets the nudge and the bad input left behind stay
    # in the later pieces; joined relatively (chained), nothing but the gold is left.
    from baxter_tutor.study.learning_experiment import chained_motion

    assert dtw_rmse(d.semantic_motion(), gold) < dtw_rmse(traj, gold)
    assert dtw_rmse(chained_motion(d), gold) < 1e-9 < 0.05 < dtw_rmse(traj, gold)


def test_transcript_replays_to_the_same_hierarchy(gold_script, gold, corrupted):
    """The transcript is a complete, deterministic answer sheet: fed line by line into a
    fresh dialogue (inline scripts started from the requested pose) it gives the same tree."""
    _, traj, segs, _, _, _ = corrupted
    oracle = OracleExpert(gold_script, gold, learned=traj, skill=None)
    lines = oracle.transcript_for(traj, segs, comments=True)
    assert any(ln.startswith("# segment") for ln in lines)
    assert "no" in lines and "unimportant" in lines and "script" in lines
    assert any(ln.startswith("Please: circle: ") for ln in lines)  # ':' in a label
    d = ExpertDialogue(traj, segs)
    effects = d.start()
    it = iter(lines)
    for ln in it:
        if ln.startswith("#"):
            continue
        if ln == "script":
            block = [ln]
            while block[-1] != "end":
                block.append(next(it))
            req = next(e for e in effects if isinstance(e, RequestDemonstration))
            effects = d.demonstration(oracle.demonstration_trajectory(block, req.start_pose))
        else:
            effects = d.answer(ln)
    assert d.finished
    expected = oracle.run_dialogue(traj, segs).hierarchy.to_json()
    assert d.hierarchy.to_json() == expected


def test_oracle_on_the_bundled_default_expert(gold_script, gold):
    """The real pipeline on the bundled expert: every gold label ends up in the hierarchy,
    under its part."""
    from baxter_tutor.data import default_demos
    from baxter_tutor.learning.pipeline import learn_motion

    demos = [getattr(d, "trajectory", d) for d in default_demos()]
    lm = learn_motion(demos)
    oracle = OracleExpert(gold_script, gold, learned=lm.trajectory)
    d = oracle.run_dialogue(lm.trajectory, lm.segments)
    assert d.finished
    kept = d.hierarchy.motions_in_order()
    for gi in oracle.inputs:
        holders = [m for m in kept if gi.label in label_components(m["label"])]
        assert holders, f"{gi.label!r} missing from {[m['label'] for m in kept]}"
        assert holders[0]["part"] == gi.part


def test_combined_labels_fit_and_split_back():
    two = ["lift the hand up in front", "bring the hand beside the head"]
    assert combined_label(two) == "lift the hand up in front + bring the hand beside the head"
    assert label_components(combined_label(two)) == two
    circles = ["circle: across to the middle", "circle: down", "circle: out to the side"]
    short = combined_label(circles)
    assert short == "circle: across to the middle + down + out to the side"
    assert len(short) <= 60 and label_components(short) == circles
    assert label_components("circle: up") == ["circle: up"]


def test_redemonstrations_are_made_at_the_experts_own_skill(gold_script, gold):
    """Never a copy of the gold: the expert means the gold input, aimed from the requested
    pose, and pushes it through the single-subtask error model; the clumsier the expert, the
    further off. Deterministic per seed."""
    from baxter_tutor.study.experts import REDEMONSTRATION

    traj, segs = _learned(gold_script)
    exact = OracleExpert(gold_script, gold, learned=traj, skill=None)
    decision = exact.plan(traj, segs)[segs[4].index]
    pose = gold.at(gold_script_span(gold_script, 4)[0]) + 0.05
    meant = exact.demonstration_lines(decision, pose)

    def errors(skill):
        out = []
        for seed in range(12):
            o = OracleExpert(gold_script, gold, learned=traj, skill=skill, seed=seed)
            lines = o.demonstration_lines(decision, pose)
            assert lines[0] == "script" and lines[-1] == "end"
            demo = o.demonstration_trajectory(lines, pose)
            np.testing.assert_allclose(demo.positions[0], np.clip(pose, -9, 9), atol=1e-9)
            target = exact.demonstration_trajectory(meant, pose).positions[-1]
            out.append(float(np.abs(demo.positions[-1] - target).max()))
            assert o.demonstration_lines(decision, pose) == lines  # deterministic
        return np.array(out)

    good, clumsy = errors(0.95), errors(0.3)
    assert good.max() > 1e-4  # not the meant script
    assert clumsy.mean() > 1.5 * good.mean()
    lines = OracleExpert(gold_script, gold, learned=traj, skill=0.5, seed=3).demonstration_lines(
        decision, pose
    )
    assert lines != meant
    assert REDEMONSTRATION.at("skip", 0.0) == 0.0  # a re-demonstration never leaves it out


def gold_script_span(script, k):
    _, spans = run_control_script(script)
    return spans[k].start, spans[k].end


def test_an_input_cut_in_two_is_labelled_then_continued(gold_script, gold):
    """The segmentation cut input 4 in two halves; neither alone executes it, together they
    do: the expert names the first and answers ``continue`` to the second (the dialogue
    joins them), instead of re-demonstrating."""
    traj, segs = _learned(gold_script)
    k = 3  # the sweep to the chest, 3.2 s
    s = next(sg for sg in segs if sg.start == pytest.approx(gold_script_span(gold_script, k)[0]))
    mid = 0.5 * (s.start + s.end)
    halves = [
        Segment(s.index, s.start, mid, s.classes, s.joint_names, s.displacement, "first half"),
        Segment(s.index + 1, mid, s.end, s.classes, s.joint_names, s.displacement, "second"),
    ]
    cut = []
    for sg in segs:
        if sg is s:
            cut += halves
        else:
            shift = 1 if sg.index > s.index else 0
            cut.append(
                Segment(sg.index + shift, sg.start, sg.end, sg.classes, sg.joint_names,
                        sg.displacement, sg.description)
            )  # fmt: skip
    oracle = OracleExpert(gold_script, gold, learned=traj, skill=None)
    plan = oracle.plan(traj, cut)
    assert plan[s.index].verdict == "label" and plan[s.index].inputs == (k,)
    assert plan[s.index + 1].verdict == "continue" and "together" in plan[s.index + 1].reason
    d = oracle.run_dialogue(traj, cut)
    kept = d.hierarchy.motions_in_order()
    assert [m["label"] for m in kept] == [i.label for i in gold_script.inputs]
    assert d.hierarchy.joined == (s.index + 1,) or list(d.hierarchy.joined) == [s.index + 1]
    assert dtw_rmse(d.semantic_motion(), gold) < 1e-6
