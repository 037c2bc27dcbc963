"""The new dialogue answers through the real session and transcript layers: ``continue`` in a
transcript, in JSONL and in the journal replay (resume lands exactly), parts started in the
dialogue surviving a resume, and known motions recognised by what they are on the motion
learned from the bundled demonstrations (the real pipeline, with its spread)."""

from __future__ import annotations

import io
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from test_transcripts import fixture_motion

from baxter_tutor.common.errors import ExitCode
from baxter_tutor.dialogue import SAY_KNOWN, SAY_NEW
from baxter_tutor.dialogue import phrases as P
from baxter_tutor.robot.sdk_csv import read_sdk_csv
from baxter_tutor.session import Journal, SessionFolder
from baxter_tutor.session.expert import ExpertSession
from baxter_tutor.transcript import runner as transcript

ANSWERS = ["lift the hand", "continue", "Goodbye:", "yank up", "continue", "u"]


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
