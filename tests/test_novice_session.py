"""Novice sessions on disk: the tutoring protocol, journal-first persistence, retention."""

from __future__ import annotations

import json
from datetime import UTC, datetime, timedelta

import pytest

from baxter_tutor.common.errors import SessionError
from baxter_tutor.dialogue.effects import Ask, Play, RequestDemonstration, Say
from baxter_tutor.session import Journal
from baxter_tutor.session.novice import NoviceSession
from baxter_tutor.study.novices import SimulatedNovice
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


@pytest.fixture(scope="module")
def novice():
    n = SimulatedNovice("X", "semantic", 3, 0)
    n.watch_demonstration()
    return n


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
        "sem", expert=EXPERT_NAME, participant="P1", condition="semantic", root=root, clock=clock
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
        fb = _says(s.feed_demonstration(novice.attempt(1, 0)))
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
        done = s.feed_demonstration(novice.attempt(1, 3))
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


def test_control_condition_never_shows_labels(root, novice):
    with NoviceSession.create(
        "ctl", expert=EXPERT_NAME, participant="P2", condition="control", proficiency=2, root=root
    ) as s:
        opening = s.start()
        labels = [st.label for st in s.subtasks]
        text = " ".join(_says(opening))
        assert all(lab not in text for lab in labels)
        assert "Move s1" in text or "Move s0" in text
        assert all(e.label is None for e in opening if isinstance(e, Play))
        refused = s.feed_answer(f"replay {labels[0]}")
        assert "by its number" in refused[-1].question and s.total_replays == 0
        s.feed_answer("practice")
        fb = _says(s.feed_demonstration(novice.attempt(1, 0)))[0]
        assert fb.startswith("In subtask ") and all(lab not in fb for lab in labels)
        s.feed_answer("perform")
        s.feed_demonstration(novice.attempt(1, 1))
        assert s.finished
        with pytest.raises(TutoringError):
            s.feed_answer("late")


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
        r.feed_demonstration(novice.attempt(1, 0))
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
        s.perform(novice.attempt(1, 0))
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
        r.feed_demonstration(novice.attempt(2, 0, 1.5))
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
        s.perform(novice.attempt(1, 0))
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
