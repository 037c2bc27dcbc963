"""ExpertSession: create, feed, persist, reopen exactly, lock, undo, damaged journals.

Real parts throughout (the real learning pipeline on seeded synthetic demonstrations, the real
storage layer on a temp folder); the demonstrations are small so each test learns in ~0.1 s.
"""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from baxter_tutor.common.errors import SessionError, SessionFileError, SessionLocked
from baxter_tutor.dialogue import Q_CORRECT, Q_DEMO, Q_NAME, Ask, DialogueError, Note
from baxter_tutor.dialogue.hierarchy import SemanticHierarchy
from baxter_tutor.learning.synthetic import random_script, simulate
from baxter_tutor.robot.sdk_csv import read_sdk_csv
from baxter_tutor.robot.trajectory import Trajectory
from baxter_tutor.session import Journal, SessionFolder
from baxter_tutor.session.expert import (
    STATE_ASKING,
    STATE_DEMONSTRATION,
    STATE_FINISHED,
    ExpertSession,
)


@pytest.fixture(scope="module")
def demos() -> list[Trajectory]:
    rng = np.random.default_rng(3)
    script = random_script(rng, 5)
    return [simulate(script, seed=s)[0] for s in range(4)]


@pytest.fixture
def root(tmp_path):
    return tmp_path / "sessions"


def _make(root, demos, name="s1") -> ExpertSession:
    return ExpertSession.create(name, demos, root=root)


def _answer_all(session: ExpertSession, k: int = 0) -> None:
    """Answer every question with a fixed pattern until finished (demos by the learned
    slice shifted a little)."""
    labels = ["wave", "circle", "wave", "tap", "Please: bow", "nod"]
    n = 0
    while not session.finished:
        ask = session.pending
        if ask.awaiting == "judgement":
            session.feed_answer(["yes", "no", labels[n % len(labels)], "unimportant"][(n + k) % 4])
        elif ask.awaiting == "label":
            session.feed_answer(labels[n % len(labels)])
        elif ask.awaiting == "confirmation":  # a known label on another motion: keep both
            session.feed_answer("yes")
        else:
            seg = session.dialogue.current_segment
            piece = session.dialogue.learned_trajectory.slice(seg.start, seg.end)
            session.feed_demonstration(
                Trajectory(piece.times, piece.positions + 0.01, piece.joint_names)
            )
        n += 1


def test_create_writes_a_complete_session(root, demos):
    with _make(root, demos) as s:
        folder = s.folder
        meta = folder.read_meta()
        assert meta["kind"] == "expert"
        assert meta["state"] == STATE_ASKING
        assert meta["task"] == "Hello, please" and meta["parts"] == ["Hello", "Please"]
        assert meta["arm"] == "left" and meta["learned"]["n_demos"] == 4
        assert sorted(p.name for p in folder.demos_dir.iterdir()) == [
            f"demo_{k:04d}.csv" for k in range(1, 5)
        ]
        assert folder.journal_path.read_bytes() == b""
        learned = read_sdk_csv(folder.learned_path).arm("left")
        assert np.array_equal(learned.positions, s.learned.trajectory.positions)
        assert np.array_equal(learned.times, s.learned.trajectory.times)
        segs = json.loads(folder.segments_path.read_text())["segments"]
        # full precision: exactly the learned segments' times
        assert [x["start"] for x in segs] == [seg.start for seg in s.learned.segments]
        hier = SemanticHierarchy.from_json(json.loads(folder.hierarchy_path.read_text()))
        assert hier.to_json() == s.hierarchy.to_json()
        assert folder.lock_path.exists()
    assert not folder.lock_path.exists()


def test_start_plays_and_asks_the_first_question(root, demos):
    with _make(root, demos) as s:
        effects = s.start()
        asks = [e for e in effects if isinstance(e, Ask)]
        assert asks and asks[-1].question == Q_CORRECT
        assert s.pending.question_id == asks[-1].question_id


def test_create_refuses_existing_and_bad_names(root, demos):
    _make(root, demos).close()
    with pytest.raises(SessionError, match="already exists"):
        _make(root, demos)
    for bad in ("../x", "/abs", "a/b", ".."):
        with pytest.raises(SessionError):
            ExpertSession.create(bad, demos, root=root)
    assert sorted(p.name for p in root.iterdir()) == ["s1"]


def test_answers_are_journalled_before_state_and_files_follow(root, demos):
    with _make(root, demos) as s:
        s.start()
        qid = s.pending.question_id
        s.feed_answer("no")
        recs = Journal.read(s.folder.journal_path).records
        assert [(r["type"], r["text"], r["question_id"]) for r in recs] == [("answer", "no", qid)]
        assert s.folder.read_meta()["state"] == STATE_DEMONSTRATION
        assert s.pending.question == Q_DEMO
        seg = s.dialogue.current_segment
        piece = s.dialogue.learned_trajectory.slice(seg.start, seg.end)
        effects = s.feed_demonstration(piece)
        assert [e.question for e in effects if isinstance(e, Ask)] == [Q_NAME]
        recs = Journal.read(s.folder.journal_path).records
        assert recs[-1]["type"] == "demonstration"
        assert recs[-1]["file"] == "recordings/rec_0001.csv"
        assert s.folder.file(recs[-1]["file"]).exists()
        s.feed_answer("wave")
        meta = s.folder.read_meta()
        assert meta["state"] == STATE_ASKING and meta["inputs"] == 3
        on_disk = json.loads(s.folder.hierarchy_path.read_text())
        assert on_disk == json.loads(json.dumps(s.hierarchy.to_json()))
        assert s.folder.semantic_path.exists()
        sem = read_sdk_csv(s.folder.semantic_path).arm("left")
        assert sem.n_steps == s.dialogue.semantic_motion().n_steps
        motion_files = sorted(p.name for p in (s.folder.path / "motions").iterdir())
        assert motion_files == [f"segment_{seg.index:03d}.csv"]


def test_reopen_rebuilds_exactly_without_relearning(root, demos, monkeypatch):
    s = _make(root, demos)
    s.start()
    s.feed_answer("yes")
    s.feed_answer("wave")
    s.feed_answer("no")
    seg = s.dialogue.current_segment
    piece = s.dialogue.learned_trajectory.slice(seg.start, seg.end)
    s.feed_demonstration(Trajectory(piece.times, piece.positions + 0.02, piece.joint_names))
    s.feed_answer("Please: circle")
    before = (s.hierarchy.to_json(), s.pending, s.dialogue.semantic_motion())
    s.close()

    import baxter_tutor.learning.pipeline as pipeline

    def boom(*a, **k):
        raise AssertionError("open() must not re-learn")

    monkeypatch.setattr(pipeline, "learn_motion", boom)
    with ExpertSession.open("s1", root=root) as again:
        assert again.learned is None
        assert again.n_inputs == 5
        assert again.hierarchy.to_json() == before[0]
        assert again.pending == before[1]
        assert again.dialogue.semantic_motion().allclose(before[2])
        effects = again.start()  # re-prompt: the pending question again
        assert effects[-1] == before[1]


def test_whole_session_survives_reopen_after_every_input(root, demos):
    ref = _make(root, demos, "ref")
    ref.start()
    _answer_all(ref)
    assert ref.finished and ref.folder.read_meta()["state"] == STATE_FINISHED
    want = ref.hierarchy.to_json()
    ref.close()

    s = _make(root, demos, "step")
    s.start()
    steps = 0
    while not s.finished:
        n = s.n_inputs
        s.close()
        s = ExpertSession.open("step", root=root)
        assert s.n_inputs == n
        # one more input, as _answer_all would give it at this point
        ask = s.pending
        labels = ["wave", "circle", "wave", "tap", "Please: bow", "nod"]
        if ask.awaiting == "judgement":
            s.feed_answer(["yes", "no", labels[n % len(labels)], "unimportant"][n % 4])
        elif ask.awaiting == "label":
            s.feed_answer(labels[n % len(labels)])
        elif ask.awaiting == "confirmation":
            s.feed_answer("yes")
        else:
            seg = s.dialogue.current_segment
            piece = s.dialogue.learned_trajectory.slice(seg.start, seg.end)
            s.feed_demonstration(Trajectory(piece.times, piece.positions + 0.01, piece.joint_names))
        steps += 1
    assert s.hierarchy.to_json() == want
    assert [n for n in s.start() if isinstance(n, Note)]  # "this session is finished"
    s.close()
    assert steps > 3


def test_second_open_is_locked_out(root, demos):
    with _make(root, demos):
        with pytest.raises(SessionLocked, match="in use by"):
            ExpertSession.open("s1", root=root)


def test_refused_demonstrations_write_nothing(root, demos):
    with _make(root, demos) as s:
        s.start()
        seg = s.dialogue.current_segment
        piece = s.dialogue.learned_trajectory.slice(seg.start, seg.end)
        with pytest.raises(DialogueError, match="no demonstration was asked for"):
            s.feed_demonstration(piece)
        s.feed_answer("no")
        right = Trajectory(
            piece.times,
            piece.positions,
            tuple(n.replace("left", "right") for n in piece.joint_names),
        )
        with pytest.raises(DialogueError, match="lacks the joints"):
            s.feed_demonstration(right)
        assert len(Journal.read(s.folder.journal_path).records) == 1
        assert list(s.folder.recordings_dir.iterdir()) == []


def test_undo_is_journalled_and_survives_reopen(root, demos):
    with _make(root, demos) as s:
        s.start()
        assert isinstance(s.undo()[0], Note)  # nothing to undo: nothing written
        assert s.folder.journal_path.read_bytes() == b""
        s.feed_answer("yes")
        s.feed_answer("wave")
        assert s.hierarchy.find_label("wave") is not None
        assert list((s.folder.path / "motions").glob("*.csv"))
        s.undo()
        assert s.hierarchy.find_label("wave") is None
        assert s.pending.question == Q_NAME
        assert not list((s.folder.path / "motions").glob("*.csv"))  # its file is gone too
        want = s.hierarchy.to_json()
    with ExpertSession.open("s1", root=root) as again:
        assert again.hierarchy.to_json() == want
        assert again.pending.question == Q_NAME
        assert [r["type"] for r in Journal.read(again.folder.journal_path).records] == [
            "answer",
            "answer",
            "undo",
        ]


def test_torn_journal_tail_is_ignored_then_repaired(root, demos):
    with _make(root, demos) as s:
        s.start()
        s.feed_answer("yes")
    jp = SessionFolder(root, "s1").journal_path
    with open(jp, "ab") as fh:
        fh.write(b'{"seq": 2, "type": "answer", "te')  # killed mid-write
    with ExpertSession.open("s1", root=root) as again:
        assert again.n_inputs == 1
        assert any("no newline" in w for w in again.warnings)
        assert again.pending.question == Q_NAME
        again.feed_answer("wave")
    recs = Journal.read(jp).records
    assert [r["text"] for r in recs] == ["yes", "wave"]
    assert list(jp.parent.glob("journal.jsonl.torn-*"))


def test_derived_files_lagging_behind_are_rebuilt_on_open(root, demos):
    with _make(root, demos) as s:
        s.start()
        qid = s.pending.question_id
    # As if killed right after the journal fsync, before hierarchy/meta were rewritten:
    Journal(SessionFolder(root, "s1").journal_path).append(
        {"type": "answer", "text": "wave", "question_id": qid}
    )
    with ExpertSession.open("s1", root=root) as again:
        assert again.hierarchy.find_label("wave") is not None
        meta = again.folder.read_meta()
        assert meta["inputs"] == 1
        on_disk = SemanticHierarchy.from_json(json.loads(again.folder.hierarchy_path.read_text()))
        assert on_disk.find_label("wave") is not None


def test_a_journal_that_does_not_fit_is_refused_with_its_line(root, demos):
    with _make(root, demos) as s:
        s.start()
        s.feed_answer("yes")
    jp = SessionFolder(root, "s1").journal_path
    lines = jp.read_text().splitlines()
    rec = json.loads(lines[0])
    rec["question_id"] = "segment-99/judgement"
    jp.write_text(json.dumps(rec) + "\n")
    with pytest.raises(SessionFileError, match="line 1") as info:
        ExpertSession.open("s1", root=root)
    assert "segment-99" in str(info.value)
    # the failed open released the lock
    assert not SessionFolder(root, "s1").lock_path.exists()


def test_a_missing_recording_is_named(root, demos):
    with _make(root, demos) as s:
        s.start()
        s.feed_answer("no")
        seg = s.dialogue.current_segment
        s.feed_demonstration(s.dialogue.learned_trajectory.slice(seg.start, seg.end))
    os.unlink(SessionFolder(root, "s1").recordings_dir / "rec_0001.csv")
    with pytest.raises(SessionFileError, match="rec_0001.csv"):
        ExpertSession.open("s1", root=root)


def test_closed_session_refuses_input(root, demos):
    s = _make(root, demos)
    s.start()
    s.close()
    s.close()  # idempotent
    with pytest.raises(SessionError, match="closed"):
        s.feed_answer("yes")
