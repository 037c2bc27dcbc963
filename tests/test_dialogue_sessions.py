"""The new dialogue answers through the real session and transcript layers: ``continue`` in a
transcript, in JSONL and in the journal replay (resume lands exactly), parts started in the
dialogue surviving a resume, and known motions recognised by what they are on the motion
learned from the bundled demonstrations (the real pipeline, with its spread)."""

from __future__ import annotations

import io
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from test_transcripts import fixture_motion

from baxter_tutor.common.errors import ExitCode
from baxter_tutor.dialogue import SAY_KNOWN, SAY_NEW, Effect, ExpertDialogue, Play, Say
from baxter_tutor.dialogue import phrases as P
from baxter_tutor.dialogue.matching import segment_spread
from baxter_tutor.learning.pipeline import learn_motion
from baxter_tutor.robot.joints import joint_names
from baxter_tutor.robot.sdk_csv import read_sdk_csv
from baxter_tutor.robot.trajectory import Trajectory
from baxter_tutor.session import Journal, SessionFolder
from baxter_tutor.session.expert import ExpertSession, StoredSegment
from baxter_tutor.study import joystick_gen as jg
from baxter_tutor.transcript import runner as transcript

ANSWERS = ["lift the hand", "continue", "Goodbye:", "yes", "yank up", "continue", "u"]


@pytest.fixture(scope="module")
def template(tmp_path_factory) -> Path:
    """A new session on the fixed motion of tests/golden/fixture.ctl."""
    root = tmp_path_factory.mktemp("fixed")
    ExpertSession.create_from_learned("template", *fixture_motion(), root=root).close()
    return root


def _run(root: Path, lines: list[str], *, jsonl: bool = False) -> tuple[int, str]:
    out, err = io.StringIO(), io.StringIO()
    code = transcript.run(
        [f"{x}\n".encode() for x in lines],
        name="s",
        resume=True,
        root=root,
        out=out,
        err=err,
        sim=False,
        jsonl=jsonl,
    )
    return code, out.getvalue()


def _copy(template: Path, root: Path) -> Path:
    shutil.copytree(template / "template", root / "s")
    return root


def test_continue_in_a_transcript_and_in_jsonl(template, tmp_path):
    root = _copy(template, tmp_path / "text")
    code, out = _run(root, ANSWERS)
    assert code == ExitCode.INCOMPLETE
    lines = out.splitlines()
    assert lines.count(f"Baxter: {P.say_continued('lift the hand')}") == 1
    assert f"Baxter: {P.say_new_part('Goodbye')}" in lines
    assert f"Baxter: {P.say_continued('yank up')}" in lines
    with ExpertSession.open("s", root=root) as s:
        h = s.hierarchy
        assert h.node("motion:0")["joined"] == [1] and h.node("motion:2")["joined"] == [4]
        assert h.node("motion:2")["part"] == "Goodbye" and h.discarded == (6,)
        assert [m["kind"] for m in h.motions_in_order()] == ["motion", "motion"]
        # the subtask's file holds the joined motion: segment 0's start to segment 1's end
        d = s.dialogue
        seg1 = d.segments[1]
        saved = read_sdk_csv(s.folder.path / "motions" / "segment_000.csv").arm(s.side)
        assert np.allclose(saved.positions[-1], d.learned_trajectory.at(seg1.end), atol=1e-6)
    jroot = _copy(template, tmp_path / "jsonl")
    code, out = _run(jroot, ANSWERS, jsonl=True)
    events = [json.loads(x) for x in out.splitlines()]
    says = [e["text"] for e in events if e["kind"] == "say"]
    assert says == [
        SAY_NEW,
        P.say_continued("lift the hand"),
        P.say_new_part("Goodbye"),
        SAY_NEW,
        P.say_continued("yank up"),
    ]
    asks = [e for e in events if e["kind"] == "ask"]
    assert all("continue" in e["allowed"] for e in asks if e["awaiting"] == "judgement")


@pytest.mark.parametrize("cut", range(1, len(ANSWERS)))
def test_resume_after_continue_lands_exactly(template, tmp_path, cut):
    """Straight through, or stopped after ``cut`` answers and resumed: the same journal,
    hierarchy, files and pending question."""
    straight = _copy(template, tmp_path / "straight")
    _run(straight, ANSWERS)
    split = _copy(template, tmp_path / "split")
    _run(split, ANSWERS[:cut])
    with ExpertSession.open("s", root=split) as s:
        pending = s.pending.question_id
        assert [r.get("text") for r in Journal.read(s.folder.journal_path).records][-1] == ANSWERS[
            cut - 1
        ]
    code, out = _run(split, ANSWERS[cut:])
    assert code == ExitCode.INCOMPLETE
    assert pending in {
        r["question_id"] for r in Journal.read(SessionFolder(split, "s").journal_path).records
    }
    for name in ("hierarchy.json", "semantic.csv", "motions/segment_000.csv"):
        a = (straight / "s" / name).read_text()
        b = (split / "s" / name).read_text()
        assert a == b, name
    with ExpertSession.open("s", root=straight) as a, ExpertSession.open("s", root=split) as b:
        assert a.pending == b.pending and a.dialogue.parts == b.dialogue.parts


# ---------------------------------------------------------------------- the bundled motion
@pytest.fixture(scope="module")
def bundled(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("bundled")
    ExpertSession.create("template", None, root=root).close()
    return root


def test_segments_carry_the_demonstrations_spread(bundled):
    doc = json.loads((bundled / "template" / "segments.json").read_text())
    spreads = [np.asarray(s["spread"]) for s in doc["segments"]]
    assert all(s.shape == (7,) and np.all(s >= 0) for s in spreads)
    assert max(float(s.max()) for s in spreads) > 0.01  # real spread, not a placeholder


def test_four_different_circle_pieces_named_circle_are_not_one_motion(bundled, tmp_path):
    """Issue 13: labelling four different circle segments "circle" made the robot replay the
    first one for all four. Now each other piece gets the same-name question."""
    shutil.copytree(bundled / "template", tmp_path / "s")
    with ExpertSession.open("s", root=tmp_path) as s:
        d = s.dialogue
        circle = {
            seg.index for seg in d.segments if {"s0", "s1"} <= {n.split("_")[1] for n in seg.moving}
        }
        assert len(circle) >= 3
        said: list[str] = []
        while not s.finished:
            if s.pending.awaiting == "confirmation":
                assert s.pending.question == P.q_same_name("circle")
                eff = s.feed_answer("yes")
            elif d.current_segment.index in circle:
                eff = s.feed_answer("circle")
            else:
                eff = s.feed_answer("unimportant")
            said += [e.text for e in eff if e.kind == "say"]
        assert SAY_KNOWN not in said and said.count(SAY_NEW) == len(circle)
        h = s.hierarchy
        assert len(h.motions_named("circle")) == len(circle)
        assert not [m for m in h.motions_in_order() if m["kind"] == "repeat"]


# ---------------------------------------------------------------------- the second generator
@pytest.fixture(scope="module")
def joystick_wave() -> tuple[Trajectory, list[StoredSegment]]:
    """The motion learned from 4 demonstrations of ``wave(3)`` by the second generator's
    expert (skill 0.8, seed 1), with its segments carrying the demonstrations' spread as a
    session stores them. Data written apart from the dialogue and the learning."""
    demos = jg.simulate(jg.wave(3), skill=0.8, seed=1, n_demos=4)
    names = tuple(joint_names("left"))
    learned = learn_motion([Trajectory(d.times, d.positions, names) for d in demos], arm="left")
    traj = learned.trajectory
    segs = [
        StoredSegment.from_segment(s, segment_spread(learned.spread, traj.times, s.start, s.end))
        for s in learned.segments
    ]
    return traj, segs


def _strokes(traj: Trajectory, segs: list[StoredSegment]) -> dict[int, str]:
    """Segment index -> "wave out" / "wave back" for the segments in which w0 alone moves,
    by the direction w0 moves in (the generator's wave pushes w0+ first)."""
    w0 = traj.joint_names.index("left_w0")
    out = {}
    for s in segs:
        if [n.split("_")[1] for n in s.moving] == ["w0"]:
            rise = traj.at(s.end)[w0] - traj.at(s.start)[w0]
            out[s.index] = "wave out" if rise > 0 else "wave back"
    return out


def test_repeats_on_the_second_generators_wave(joystick_wave):
    """The six half-cycles of a 3-cycle wave, labelled "wave out" and "wave back" in turn:
    the first of each is new, each later one is "I know this motion" and repeats the first
    of its own direction."""
    traj, segs = joystick_wave
    strokes = _strokes(traj, segs)
    order = sorted(strokes)
    assert [strokes[i] for i in order] == ["wave out", "wave back"] * 3  # the generator's truth
    d = ExpertDialogue(traj, segs)
    d.start()
    said: dict[int, list[Effect]] = {}
    while not d.finished:
        index = d.current_segment.index
        if index in strokes:
            assert d.answer("yes") == [d.pending]
            said[index] = d.answer(strokes[index])
            assert d.confirmation is None, f"segment {index} was taken for another motion"
        else:
            d.answer("unimportant")
    first: dict[str, str] = {}  # label -> the node of its first stroke
    for i in order:
        first.setdefault(strokes[i], f"motion:{i}")
    h = d.hierarchy
    for i in order:
        says = [e.text for e in said[i] if isinstance(e, Say)]
        if f"motion:{i}" in first.values():
            assert says == [SAY_NEW], i
            continue
        assert says == [SAY_KNOWN], i
        node = h.node(f"repeat:{i}")
        assert node["repeats"] == first[strokes[i]] and node["label"] == strokes[i]
        [play] = [e for e in said[i] if isinstance(e, Play)][:1]
        assert play.label == strokes[i] and f"motion:{play.segment_index}" == first[strokes[i]]
    assert sorted(h.motions_named("wave out") + h.motions_named("wave back")) == sorted(
        first.values()
    )


def test_a_stroke_named_like_the_other_direction_is_asked_about(joystick_wave):
    """The back stroke called "wave out" is not the out stroke: the same-name question."""
    traj, segs = joystick_wave
    strokes = _strokes(traj, segs)
    out, back = sorted(strokes)[:2]
    d = ExpertDialogue(traj, segs)
    d.start()
    while d.current_segment.index != back:
        d.answer("wave out" if d.current_segment.index == out else "unimportant")
    [ask] = d.answer("wave out")
    assert ask.question == P.q_same_name("wave out")
    assert d.confirmation is not None and d.confirmation.known == (f"motion:{out}",)


# ---------------------------------------------------------------------- the CLI
CLI = str(Path(sys.executable).with_name("baxter-tutor"))


@pytest.mark.parametrize(
    "option, value, what, code",
    [
        ("--parts", "He\u202ello,Please", "part 1", "U+202E"),
        ("--task", "Hello,\x1b[2J please", "the task's name", "U+001B"),
    ],
)
def test_the_cli_refuses_control_characters_in_task_and_parts(tmp_path, option, value, what, code):
    """``baxter-tutor expert`` with a control character in --task or --parts: exit 2, the
    character named by code and never printed, no traceback, no session made (and nothing
    learned first: the check comes before learning)."""
    script = tmp_path / "answers.in"
    script.write_text("unimportant\n", encoding="utf-8")
    sessions = tmp_path / "sessions"
    res = subprocess.run(
        [CLI, "expert", option, value, "--script", str(script), "--no-sim"]
        + ["--sessions-dir", str(sessions), "--session", "s"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert res.returncode == ExitCode.BAD_INPUT, res.stderr
    assert f"{what} contains control characters ({code})" in res.stderr
    bad = chr(int(code[2:], 16))
    assert bad not in res.stderr and bad not in res.stdout
    assert "Traceback" not in res.stderr and not (sessions / "s").exists()
