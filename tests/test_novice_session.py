"""Novice sessions on disk: the tutoring protocol, journal-first persistence, retention."""

from __future__ import annotations

import json
from datetime import UTC, datetime, timedelta

import pytest

from baxter_tutor.common.errors import SessionError
from baxter_tutor.dialogue.effects import Ask, Play, RequestDemonstration, Say
from baxter_tutor.session import Journal
from baxter_tutor.session.novice import NoviceSession
from baxter_tutor.study.novices import SimulatedNovice, read_joint_words
from baxter_tutor.study.teaching import EXPERT_NAME, make_expert_session
from baxter_tutor.tutoring.machine import TutoringError, gold_to_teaching, parse_proficiency

T0 = datetime(2025, 3, 3, 9, 0, tzinfo=UTC)


class Clock:
    def __init__(self, t: datetime = T0) -> None:
        self.t = t

    def __call__(self) -> datetime:
        return self.t


@pytest.fixture(scope="module")
def root(tmp_path_factory):
    r = tmp_path_factory.mktemp("novice")
    make_expert_session(r)
    return r


class Attempts:
    """Attempts of a simulated novice who watched the gold standard (any attempt will do)."""

    def __init__(self) -> None:
        from baxter_tutor.data import gold_trajectory

        gold = gold_trajectory()
        self.n = SimulatedNovice("X", 3, 0, start_pose=gold.positions[0])
        for _ in range(3):
            self.n.watch(gold, "whole")

    def attempt(self, day: int = 1, gap_days: float = 0.0):
        return self.n.attempt(day, gap_days=gap_days)


@pytest.fixture(scope="module")
def novice():
    return Attempts()


def _says(effects):
    return [e.text for e in effects if isinstance(e, Say)]


def test_proficiency_parsing():
    assert parse_proficiency("3") == 3
    assert parse_proficiency(" 4/5 ") == 4
    assert parse_proficiency("5.") == 5
    for bad in ("0", "6", "three", "3.5", "", "35"):
        assert parse_proficiency(bad) is None


def test_semantic_day1_replays_feedback_and_scores(root, novice):
    clock = Clock()
    s = NoviceSession.create(
        "sem",
        expert=EXPERT_NAME,
        participant="P1",
        condition="semantic",
        root=root,
        clock=clock,
        strategies=("practice-feedback",),
    )
    try:
        opening = s.start()
        assert isinstance(opening[-1], Ask) and opening[-1].awaiting == "rating"
        assert s.feed_answer("seven")[-1].question.startswith("Please answer with one whole")
        shown = s.feed_answer("4")
        plays = [e for e in shown if isinstance(e, Play)]
        assert len(plays) == len(s.subtasks) >= 5
        captions = [t for t in _says(shown) if t.startswith("Subtask ")]
        first = s.subtasks[0]
        assert captions[0] == f"Subtask 1 of {len(s.subtasks)}: {first.part} > {first.label}."
        assert s.tutoring.proficiency == 4
        # replays: by number, by label, bare (= last shown), all; each counted
        s.feed_answer("replay 2")
        s.feed_answer(f"replay {s.subtasks[2].label.upper()}")
        s.feed_answer("replay")
        assert s.replays == {1: 1, 2: 2}
        bad = s.feed_answer("replay 99")
        assert "There is no subtask 99" in bad[-1].question
        assert s.total_replays == 3
        s.feed_answer("replay all")
        assert s.total_replays == 3 + len(s.subtasks)
        # practice -> feedback naming a taught subtask and a joint, offering its replay
        req = s.feed_answer("practice")
        assert isinstance(req[-1], RequestDemonstration)
        fb = _says(s.feed_demonstration(novice.attempt(1)))
        assert len(fb) == 1 and fb[0].startswith("In '")
        att = s.tutoring.practice_attempts[-1]
        offered = s.tutoring.offered_replay
        assert offered is not None
        assert f"'{s.subtasks[offered].label}'" in fb[0]
        assert any(w in fb[0] for w in ("shoulder", "elbow", "wrist"))
        assert att.score.rmse_dtw > 0
        again = s.feed_answer("replay")
        assert [e.segment_index for e in again if isinstance(e, Play)] == [offered]
        n_before = s.total_replays
        s.feed_answer("perform")
        clock.t = T0 + timedelta(minutes=30)
        done = s.feed_demonstration(novice.attempt(1))
        assert s.finished and done[-1].kind == "finished"
        assert s.performed_at == "2025-03-03T09:30:00.000000Z"
        scores = json.loads((s.folder.path / "scores.json").read_text())
        assert scores["replays"] == n_before
        assert scores["proficiency"] == 4
        assert len(scores["practice"]) == 1 and scores["practice"][0]["feedback"] == fb[0]
        perf = scores["performance"]["score"]
        assert {"rmse_time", "rmse_dtw", "rmse_time_per_joint", "subtasks"} <= set(perf)
        assert len(perf["subtasks"]) == 9  # one per gold input
        assert (s.folder.path / scores["performance"]["file"]).exists()
    finally:
        s.close()
    # reopened: the same state, rebuilt from the journal
    with NoviceSession.open("sem", root=root) as again_s:
        assert again_s.finished and again_s.total_replays == n_before
        assert again_s.tutoring.performance.score.rmse_dtw == pytest.approx(perf["rmse_dtw"], abs=0)


def test_practice_without_the_feedback_strategy_says_nothing_about_the_attempt(root, novice):
    with NoviceSession.create(
        "nofb", expert=EXPERT_NAME, participant="P9", condition="semantic", proficiency=3, root=root
    ) as s:
        s.start()
        s.feed_answer("practice")
        effects = s.feed_demonstration(novice.attempt(1))
        assert _says(effects) == ["Thank you. You can practise again, watch the task again, "
                                  "or perform when you are ready."]  # fmt: skip
        assert not any(e.kind == "note" for e in effects)  # no score shown either
        att = s.tutoring.practice_attempts[-1]
        assert att.feedback is None and att.score.rmse_dtw > 0  # scored, stored, not said
        assert s.tutoring.offered_replay is None


def test_control_condition_shows_the_whole_motion_without_labels_or_subtasks(root, novice):
    """The paper's control group: the whole demonstration as often as wished, no subtasks,
    no labels, no joint captions on day 1; at retention, the joints to move."""
    with NoviceSession.create(
        "ctl",
        expert=EXPERT_NAME,
        participant="P2",
        condition="control",
        proficiency=2,
        root=root,
        strategies=("practice-feedback",),
    ) as s:
        opening = s.start()
        labels = [st.label for st in s.subtasks]
        plays = [e for e in opening if isinstance(e, Play)]
        assert len(plays) == 1 and plays[0].segment_index is None and plays[0].label is None
        assert plays[0].trajectory.duration == pytest.approx(s.whole.duration)
        text = " ".join(_says(opening)) + " ".join(
            e.question for e in opening if isinstance(e, Ask)
        )
        assert all(lab not in text for lab in labels)
        assert "ubtask" not in text and not read_joint_words(text)  # no joint captions
        refused = s.feed_answer("replay 2")
        assert "as a whole" in refused[-1].question and s.total_replays == 0
        again = s.feed_answer("replay")
        assert [e.segment_index for e in again if isinstance(e, Play)] == [None]
        assert s.total_replays == 1
        s.feed_answer("practice")
        fb = _says(s.feed_demonstration(novice.attempt(1)))[0]
        assert fb.startswith("About ") and "s into the task" in fb
        assert "ubtask" not in fb and all(lab not in fb for lab in labels)
        help_text = _says(s.feed_answer("help"))[0]
        assert "ubtask" not in help_text
        s.feed_answer("perform")
        s.feed_demonstration(novice.attempt(1))
        assert s.finished
        with pytest.raises(TutoringError):
            s.feed_answer("late")
    clock = Clock(T0 + timedelta(days=3))
    with NoviceSession.create_retention("P2", root=root, clock=clock) as r:
        lines = _says(r.start())
        assert "Here are the joints to move, in order:" in " ".join(lines)
        moves = [ln for ln in lines if ln[0].isdigit()]
        assert len(moves) == len(labels)
        assert all(read_joint_words(m) or "Hold" in m for m in moves)
        assert all(lab not in " ".join(lines) for lab in labels)


def test_kill_between_inputs_resumes_at_the_pending_question(root, novice):
    s = NoviceSession.create(
        "kill", expert=EXPERT_NAME, participant="P3", condition="semantic", proficiency=3, root=root
    )
    s.start()
    s.feed_answer("replay 1")
    s.feed_answer("practice")
    qid = s.pending.question_id
    s._lock.release()  # as if killed: nothing more is written
    with NoviceSession.open("kill", root=root) as r:
        assert r.pending.question_id == qid and r.state == "awaiting_demonstration"
        assert isinstance(r.start()[-1], RequestDemonstration)
        assert r.total_replays == 1
        r.feed_demonstration(novice.attempt(1))
    recs = Journal.read(s.folder.journal_path).records
    assert [r["type"] for r in recs] == ["answer", "answer", "demonstration"]
    assert all("clock" in r for r in recs)


def test_retention_gap_recorded_and_warned(root, novice):
    clock = Clock()
    with NoviceSession.create(
        "ret-d1",
        expert=EXPERT_NAME,
        participant="P4",
        condition="semantic",
        proficiency=5,
        root=root,
        clock=clock,
    ) as s:
        s.start()
        s.perform(novice.attempt(1))
    with NoviceSession.create(
        "ret-x", expert=EXPERT_NAME, participant="P5", condition="control", root=root
    ) as unfinished:
        unfinished.start()
    with pytest.raises(SessionError, match="has not finished day 1"):
        NoviceSession.create_retention("P5", root=root)
    clock.t = T0 + timedelta(days=1, hours=12)
    with NoviceSession.create_retention("P4", root=root, clock=clock) as r:
        assert r.name == "ret-d1-retention" and r.phase == "retention"
        assert r.meta["gap_days"] == pytest.approx(1.5)
        assert any("only 1.50 days" in w for w in r.warnings)
        opening = r.start()
        texts = _says(opening)
        assert "It has been 1.5 days" in texts[0]
        assert not any(isinstance(e, Play) for e in opening)
        assert any(r.subtasks[0].label in t for t in texts)
        assert "no demonstration" in r.feed_answer("replay 1")[-1].question
        r.feed_demonstration(novice.attempt(2, 1.5))
        assert r.finished
        sc = json.loads((r.folder.path / "scores.json").read_text())
        assert sc["retention_gap_days"] == pytest.approx(1.5) and sc["proficiency"] == 5
    clock.t = T0 + timedelta(days=4)
    with pytest.raises(SessionError, match="already done the retention test"):
        NoviceSession.create_retention("P4", root=root, clock=clock)


def test_retention_after_the_minimum_gap_does_not_warn(root, novice, monkeypatch):
    clock = Clock()
    with NoviceSession.create(
        "gap-d1",
        expert=EXPERT_NAME,
        participant="P6",
        condition="control",
        proficiency=1,
        root=root,
        clock=clock,
    ) as s:
        s.start()
        s.perform(novice.attempt(1))
    clock.t = T0 + timedelta(days=2, minutes=1)
    with NoviceSession.create_retention("P6", root=root, clock=clock) as r:
        assert r.warnings == []
    monkeypatch.setenv("BAXTER_TUTOR_MIN_GAP_DAYS", "7")
    with NoviceSession.open("gap-d1-retention", root=root) as r2:
        assert r2.meta["min_gap_days"] == 2.0  # recorded when the test started


def test_gold_mapping_by_label_and_position():
    from baxter_tutor.data import gold_spans
    from baxter_tutor.tutoring.machine import TeachingSubtask
    from baxter_tutor.tutoring.scoring import subtasks_from_spans

    gold = subtasks_from_spans(gold_spans())
    traj = None
    taught = [
        TeachingSubtask(0, "lift the hand up in front", "Hello", "", traj),  # type: ignore[arg-type]
        TeachingSubtask(1, "wave", "Hello", "", traj),  # type: ignore[arg-type]
        TeachingSubtask(2, "circle: up and in + circle: across and down", "Please", "", traj),  # type: ignore[arg-type]
    ]
    m = gold_to_teaching(gold, taught)
    assert m[0] == 0 and m[5] == 2 and m[6] == 2
    assert all(0 <= k < 3 for k in m)
