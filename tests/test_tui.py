"""The Textual app, driven with Pilot on the real pipeline (bundled demos, PyBullet, dialogue).

No sleeps: tests wait for the app's thread workers (``app.workers.wait_for_complete``) and
let the UI process messages with ``pilot.pause()``. Playback runs on simulated time at a high
speed (``realtime=False``), so a whole expert session takes a few seconds.
"""

from __future__ import annotations

import asyncio
import functools
import io
import json
import re
import shutil
import threading
from datetime import UTC, datetime, timedelta
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from textual import events
from textual.widgets import DataTable, Input, Select, Static
from textual.worker import WorkerCancelled

from baxter_tutor.robot.joints import LOWER, SHORT_NAMES, UPPER
from baxter_tutor.tui.app import BaxterTutorApp
from baxter_tutor.tui.chat_log import ChatLog
from baxter_tutor.tui.driver import list_saved
from baxter_tutor.tui.expert import ExpertScreen, SessionReady
from baxter_tutor.tui.home import HomeScreen, NameDialog, NoviceDialog, RetentionDialog
from baxter_tutor.tui.joint_readout import JointReadout, readout_text
from baxter_tutor.tui.novice import NoviceScreen
from baxter_tutor.tui.robot_view import HALF, RobotView, image_to_strips
from baxter_tutor.tui.tree_view import SemanticTree

SIZE = (160, 48)


def sync(test):
    """Run an ``async def`` test with asyncio.run (the suite has no asyncio plugin)."""

    @functools.wraps(test)
    def wrapper(*args, **kwargs):
        return asyncio.run(test(*args, **kwargs))

    return wrapper


Q_CORRECT = "Is the motion correct?"
Q_NAME = "What is the name of this motion?"
Q_DEMO = "Please show me the demonstration?"


def make_app(sessions: Path, **kw) -> BaxterTutorApp:
    kw.setdefault("realtime", False)
    kw.setdefault("playback_speed", 50.0)
    kw.setdefault("gamepad", False)
    return BaxterTutorApp(sessions_dir=sessions, **kw)


async def settle(app: BaxterTutorApp, pilot) -> None:
    """Wait for the workers, then let the UI handle the messages they posted.

    A recording runs until Enter, so while one is open its worker is not waited for.
    """
    for _ in range(3):
        recording = getattr(app.screen, "recorder", None) is not None
        workers = [w for w in app.workers if not (recording and w.group == "motion")]
        if workers:  # (an empty list would mean "all workers")
            await app.workers.wait_for_complete(workers)
        await pilot.pause()


async def open_new_expert(app: BaxterTutorApp, pilot, name: str) -> ExpertScreen:
    await pilot.press("e")
    await pilot.pause()
    assert isinstance(app.screen, NameDialog)
    field = app.screen.query_one(Input)
    field.value = name
    await pilot.press("enter")
    await pilot.pause()
    assert isinstance(app.screen, ExpertScreen)
    await settle(app, pilot)
    return app.screen


async def type_text(pilot, text: str) -> None:
    await pilot.press(*[c if c != " " else "space" for c in text])


def robot_lines(screen: ExpertScreen) -> list[str]:
    return [
        e.removeprefix("Baxter: ")
        for e in screen.query_one(ChatLog).entries
        if e.startswith("Baxter: ")
    ]


# ------------------------------------------------------------------------------ widgets
def test_half_block_strips_carry_both_pixel_rows():
    img = np.zeros((5, 3, 3), np.uint8)
    img[0] = (200, 0, 0)  # top row of the first cell row red
    img[1] = (0, 0, 200)  # bottom row blue
    strips = image_to_strips(img)
    assert len(strips) == 3  # 5 rows -> 3 cell rows (last padded)
    assert all(s.cell_length == 3 for s in strips)
    seg = list(strips[0])[0]
    assert seg.text == HALF * 3  # one merged run
    assert seg.style.color.triplet == (200, 0, 0)
    assert seg.style.bgcolor.triplet == (0, 0, 200)


def test_frame_messages_coalesce_but_others_do_not():
    a = RobotView.FrameReady(np.zeros((2, 2, 3), np.uint8))
    b = RobotView.FrameReady(np.zeros((2, 2, 3), np.uint8))
    assert a.can_replace(b)
    assert not a.can_replace(JointReadout.Changed(np.zeros(7)))
    assert JointReadout.Changed(np.zeros(7)).can_replace(JointReadout.Changed(np.ones(7)))


def test_joint_readout_marks_angle_within_limits():
    q = np.array([1.7, -2.147, 0.0, 0.0, 0.0, 0.0, 0.0])
    lines = readout_text(q, limited=("s1",)).plain.splitlines()
    assert [ln.split()[0] for ln in lines] == list(SHORT_NAMES)
    s0 = lines[0]
    bar = s0.split()[2]
    assert bar.endswith("█")  # at its upper limit the marker is the last cell
    assert lines[1].split()[2].startswith("█")  # s1 at its lower limit


# ------------------------------------------------------------------------------ home
@sync
async def test_home_lists_actions_and_palette_commands(tmp_path):
    app = make_app(tmp_path / "sessions")
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        assert isinstance(app.screen, HomeScreen)
        titles = [c.title for c in app.get_system_commands(app.screen)]
        for wanted in ("New expert session", "New novice session", "Bundled demo"):
            assert wanted in titles
        shown = {key for key, active in app.screen.active_bindings.items() if active.binding.show}
        assert {"e", "n", "r", "d"} <= shown  # the footer shows them


# ------------------------------------------------------------------------------ expert
async def answer_whole_session(app: BaxterTutorApp, pilot, screen: ExpertScreen) -> dict:
    """Keyboard answers: label, no + keyboard demonstration, a Part: label, then unimportant."""
    plan: dict = {"labelled": 0, "demonstrated": 0, "unimportant": 0}
    guard = 0
    while not screen.driver.finished:
        guard += 1
        assert guard < 200, "the session does not end"
        pending = screen.driver.pending
        assert pending is not None
        if pending.awaiting == "judgement":
            if plan["labelled"] == 0:
                await pilot.press("y")
            elif plan["demonstrated"] == 0:
                await pilot.press("n")
            elif plan["labelled"] == 2:
                # a label typed straight at the first question means "yes" plus that label
                await pilot.press("l")
                await type_text(pilot, "Please: tap")
                await pilot.press("enter")
                plan["labelled"] += 1
            else:
                await pilot.press("u")
                plan["unimportant"] += 1
        elif pending.awaiting == "label":
            assert screen.focused is screen.query_one("#answer", Input)
            label = "wave" if plan["labelled"] == 0 else "lift elbow"
            await type_text(pilot, label)
            await pilot.press("enter")
            plan["labelled"] += 1
        elif pending.awaiting == "demonstration":
            await settle_until_recording(app, pilot, screen)
            # s1 and e1 each the way they have room to go from the start pose (it depends on
            # the learned motion): 8/7 = s1 +/-, i/u = e1 +/- (the SDK's keys)
            q0 = app.host.positions()
            signs = {}
            keys = []
            for joint, (up, down) in (("s1", ("8", "7")), ("e1", ("i", "u"))):
                k = SHORT_NAMES.index(joint)
                signs[joint] = 1.0 if UPPER[k] - q0[k] > q0[k] - LOWER[k] else -1.0
                keys += [up if signs[joint] > 0 else down] * 3
            plan["signs"] = signs
            for key in keys:
                await pilot.press(key)
            await pilot.pause()
            await pilot.press("enter")
            plan["demonstrated"] += 1
        await settle(app, pilot)
    return plan


async def settle_until_recording(app, pilot, screen) -> None:
    assert screen.recorder is not None
    assert screen.state == "recording"
    await pilot.pause()


@pytest.mark.slow
@sync
async def test_whole_expert_session_with_keyboard(tmp_path):
    sessions = tmp_path / "sessions"
    app = make_app(sessions)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        screen = await open_new_expert(app, pilot, "expert-tui")
        assert screen.driver is not None
        first = robot_lines(screen)
        assert first and first[-1] == Q_CORRECT
        plan = await answer_whole_session(app, pilot, screen)
        assert plan["demonstrated"] == 1 and plan["labelled"] >= 2
        said = robot_lines(screen)
        assert Q_NAME in said and Q_DEMO in said and "Sorry, this is new to me" in said
        tree = screen.query_one(SemanticTree).labels()
        assert any(t.startswith("wave") for t in tree)
        assert any(t.startswith("tap") for t in tree)
        hierarchy = screen.driver.hierarchy
        demo_nodes = [m for m in hierarchy.motions_in_order() if m["source"] == "demonstration"]
        assert len(demo_nodes) == 1
        demo = screen.driver.dialogue.trajectory_of(demo_nodes[0]["id"])
        moved = demo.positions[-1] - demo.positions[0]
        for joint, sign in plan["signs"].items():
            assert sign * moved[SHORT_NAMES.index(joint)] > 0.05, (joint, sign, moved)
        assert np.allclose(moved[[0, 2, 4, 5, 6]], 0.0)  # nothing else moved
        assert screen.state == "finished"
        persisted = screen.driver.persisted
    if persisted:
        from baxter_tutor.session import list_sessions

        info = {i.name: i for i in list_sessions(sessions)}["expert-tui"]
        assert info.kind == "expert" and info.state == "finished"
        assert (sessions / "expert-tui" / "hierarchy.json").is_file()
        # the finished session is what a novice session teaches: its labels, in order
        from baxter_tutor.session.novice import load_expert_subtasks

        subtasks, _info = load_expert_subtasks("expert-tui", sessions)
        labels = [s.label for s in subtasks]
        assert labels[:1] == ["wave"] and "tap" in labels and "lift elbow" in labels
        assert subtasks[0].caption("semantic").endswith("wave")


@sync
async def test_undo_takes_back_the_last_answer(tmp_path):
    app = make_app(tmp_path / "sessions")
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        screen = await open_new_expert(app, pilot, "undo-me")
        qid = screen.driver.pending.question_id
        await pilot.press("y")
        await settle(app, pilot)
        assert screen.driver.pending.awaiting == "label"
        await pilot.press("escape")
        await pilot.press("ctrl+z")
        await settle(app, pilot)
        assert screen.driver.pending.awaiting == "judgement"
        assert screen.driver.pending.question_id == qid


@sync
async def test_typing_stays_live_during_a_long_playback(tmp_path):
    """Playback paced in real time at a slow speed: the Input still takes keys meanwhile."""
    app = make_app(tmp_path / "sessions", realtime=True, playback_speed=0.05)
    ready = asyncio.Event()

    def hook(message) -> None:  # learning done: the screen got its session
        if isinstance(message, SessionReady):
            ready.set()

    async with app.run_test(size=SIZE, message_hook=hook) as pilot:
        await pilot.pause()
        await pilot.press("e")
        await pilot.pause()
        await pilot.press("enter")
        await asyncio.wait_for(ready.wait(), timeout=60)
        screen = app.screen
        assert isinstance(screen, ExpertScreen)
        await pilot.pause()
        assert screen.busy, "the segment should still be playing"
        # Pilot.press waits for the process to go CPU-idle, which a live playback never is;
        # so post the keys as the terminal driver does and wait only for the screen to have
        # handled them: the Input takes every key while the robot keeps moving.
        app.post_message(events.Key("l", "l"))
        await pilot.pause(0)
        await pilot.pause(0)
        assert screen.focused is screen.query_one("#answer", Input)
        for ch in "hello there":
            app.post_message(events.Key("space" if ch == " " else ch, ch))
            await pilot.pause(0)
        assert screen.query_one("#answer", Input).value == "hello there"
        # No wall-clock bound (it failed under load): what matters is that every key landed
        # while the segment was still playing.
        assert screen.busy, "the playback ran out before the typing was checked"
        view = screen.query_one(RobotView)
        assert view.frames_shown >= 1
        # leaving mid-playback: the worker stops, the app stays up, the lock is released
        app.post_message(events.Key("escape", None))
        await pilot.pause(0)
        app.post_message(events.Key("ctrl+w", None))
        await pilot.pause(0)
        for worker in list(app.workers):
            try:
                await worker.wait()
            except WorkerCancelled:  # the playback, stopped by leaving the screen
                pass
        await pilot.pause()
        assert isinstance(app.screen, HomeScreen)
        assert app.is_running
        assert not (app.sessions_dir / screen.session_name / "lock").exists()


@sync
async def test_resume_reopens_the_pending_question(tmp_path):
    sessions = tmp_path / "sessions"
    app = make_app(sessions)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        screen = await open_new_expert(app, pilot, "resume-me")
        if not screen.driver.persisted:
            pytest.fail("the session layer (baxter_tutor.session.expert) is not there yet")
        await pilot.press("y")
        await settle(app, pilot)
        await type_text(pilot, "wave")
        await pilot.press("enter")
        await settle(app, pilot)
        pending = screen.driver.pending
        await pilot.press("ctrl+w")
        await pilot.pause()
    app2 = make_app(sessions)
    async with app2.run_test(size=SIZE) as pilot:
        await pilot.pause()
        home = app2.screen
        assert isinstance(home, HomeScreen)
        table = home.query_one(DataTable)
        assert table.row_count == 1
        await pilot.press("r")
        await pilot.pause()
        screen = app2.screen
        assert isinstance(screen, ExpertScreen)
        await settle(app2, pilot)
        assert screen.driver.pending.question_id == pending.question_id
        assert robot_lines(screen)[-1] == pending.question
        assert any(t.startswith("wave") for t in screen.query_one(SemanticTree).labels())


# ------------------------------------------------------------------------------ novice
T0 = datetime(2025, 3, 3, 9, 0, tzinfo=UTC)
FEEDBACK = re.compile(
    r"In '(?P<label>.+?)', the (shoulder|elbow|wrist) [sew][012] (stayed|went) \d+\.\d+ rad "
    r"too \w+\. You can replay '(?P=label)' to watch it again\."
)


@pytest.fixture(scope="module")
def oracle_expert(tmp_path_factory) -> Path:
    """A finished expert session made in-process by the simulated expert on the bundled
    demonstrations (what ``baxter-tutor expert --oracle`` does); copied into each test."""
    from baxter_tutor.transcript import runner as transcript

    root = tmp_path_factory.mktemp("experts")
    code = transcript.run(
        None,
        name="expert-oracle",
        oracle=True,
        root=root,
        sim=False,
        out=io.StringIO(),
        err=io.StringIO(),
    )
    assert code == 0
    return root / "expert-oracle"


@pytest.fixture
def sessions(tmp_path, oracle_expert) -> Path:
    root = tmp_path / "sessions"
    root.mkdir()
    shutil.copytree(oracle_expert, root / oracle_expert.name)
    return root


def chat_lines(screen) -> list[str]:
    return list(screen.query_one(ChatLog).entries)


def shown(screen, selector: str) -> str:
    return str(screen.query_one(selector, Static).content)


async def open_new_novice(
    app: BaxterTutorApp, pilot, participant: str, *, condition="semantic", proficiency="3"
) -> NoviceScreen:
    await pilot.press("n")
    await pilot.pause()
    dialog = app.screen
    assert isinstance(dialog, NoviceDialog)
    dialog.query_one("#participant", Input).value = participant
    dialog.query_one("#condition", Select).value = condition
    dialog.query_one("#proficiency", Select).value = proficiency
    await pilot.press("enter")  # in the participant field
    await pilot.pause()
    assert isinstance(app.screen, NoviceScreen)
    await settle(app, pilot)
    return app.screen


async def keyboard_attempt(app, pilot, screen: NoviceScreen, keys=("8", "8", "8", "i", "i")):
    await settle(app, pilot)
    assert screen.state == "recording" and screen.recorder is not None
    await pilot.press(*keys)
    await pilot.pause()
    await pilot.press("enter")
    await settle(app, pilot)


def select_row(home: HomeScreen, name: str) -> None:
    index = [r.name for r in home.rows].index(name)
    home.query_one(DataTable).move_cursor(row=index)


def read_journal(folder: Path) -> list[dict]:
    lines = (folder / "journal.jsonl").read_text().splitlines()
    return [r for r in map(json.loads, lines) if r.get("type") in ("answer", "demonstration")]


@pytest.mark.slow
@sync
async def test_novice_day1_in_the_app_replays_practice_feedback_performance_and_resume(
    sessions, monkeypatch
):
    """A semantic day-1 session on the finished expert session: the opening plays every
    subtask with its label highlighted, replays are journalled and counted, the session is
    resumed from the home table, a keyboard practice attempt gets the feedback sentence (and
    its subtask replays with f), and the final performance is saved with its scores."""
    clock = lambda: T0  # noqa: E731
    # Practice feedback is a teaching strategy, off by default (the paper gave none): on here.
    from baxter_tutor.session.novice import NoviceSession

    create = NoviceSession.create.__func__  # type: ignore[attr-defined]
    monkeypatch.setattr(
        NoviceSession,
        "create",
        classmethod(lambda cls, *a, **k: create(cls, *a, **k, strategies=("practice-feedback",))),
    )
    app = make_app(sessions, clock=clock)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        screen = await open_new_novice(app, pilot, "P07")
        s = screen.session
        assert s is not None and s.name == "novice-P07" and s.semantic
        n = len(s.subtasks)
        said = robot_lines(screen)
        assert said[0].startswith("Hello, P07.")
        captions = [line for line in said if line.startswith("Subtask ")]
        assert captions == [f"Subtask {k + 1} of {n}: {s.caption(k)}." for k in range(n)]
        # the highlight followed the playback; the caption beside the robot is the Say line
        tree = screen.query_one(SemanticTree)
        assert screen.current == n - 1 and tree.current == f"sub:{n - 1}"
        assert all(sub.label in tree.labels() for sub in s.subtasks)
        assert shown(screen, "#segment-label") == f"▶ {captions[-1]}"
        assert screen.state == "command" and screen.query_one("#instructions").display is False
        await pilot.press("r")  # the highlighted (last) subtask again
        await settle(app, pilot)
        await pilot.press("left", "r")  # the one before it
        await settle(app, pilot)
        assert s.replays == {n - 1: 1, n - 2: 1} and s.total_replays == 2
        assert robot_lines(screen)[-2] == f"Subtask {n - 1} of {n}, again: {s.caption(n - 2)}."
        assert tree.current == f"sub:{n - 2}"
        assert sum(t.endswith("↻1") for t in tree.labels()) == 2
        assert "replays asked: 2" in shown(screen, "#novice-status")
        await pilot.press("ctrl+w")
        await pilot.pause()
    folder = sessions / "novice-P07"
    assert [r["text"] for r in read_journal(folder)] == [f"replay {n}", f"replay {n - 1}"]
    assert not (folder / "lock").exists()

    app = make_app(sessions, clock=clock)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        home = app.screen
        assert isinstance(home, HomeScreen)
        row = next(r for r in home.rows if r.name == "novice-P07")
        assert row.kind == "novice" and row.about == "P07 · semantic · day 1"
        select_row(home, "novice-P07")
        await pilot.press("r")
        await pilot.pause()
        screen = app.screen
        assert isinstance(screen, NoviceScreen)
        await settle(app, pilot)
        s = screen.session
        assert s.total_replays == 2 and screen.state == "command"
        assert robot_lines(screen)[-1] == s.pending.question
        # practice with the keyboard mapping: 8 = s1+, i = e1+ (the SDK's keys)
        await pilot.press("p")
        await keyboard_attempt(app, pilot, screen)
        attempt = s.tutoring.practice_attempts[-1]
        assert FEEDBACK.fullmatch(attempt.feedback), attempt.feedback
        assert attempt.feedback in robot_lines(screen)
        named = s.subtasks[s.tutoring.offered_replay]
        assert f"f: watch '{named.label}' again" in shown(screen, "#feedback")
        from baxter_tutor.robot.sdk_csv import read_sdk_csv_text

        rec = read_sdk_csv_text((folder / attempt.file).read_bytes()).arm("left")
        moved = rec.positions[-1] - rec.positions[0]
        assert moved[SHORT_NAMES.index("s1")] > 0.05 and moved[SHORT_NAMES.index("e1")] > 0.05
        assert np.allclose(moved[[0, 2, 4, 5, 6]], 0.0)
        await pilot.press("f")  # replay just the subtask the feedback named
        await settle(app, pilot)
        assert s.replays.get(named.index, 0) >= 1 and s.total_replays == 3
        assert screen.current == named.index
        await pilot.press("g")  # the final, recorded performance
        await keyboard_attempt(app, pilot, screen, keys=("9", "9", "o"))
        assert s.finished and screen.state == "finished"
        assert "Performance recorded: RMSE" in shown(screen, "#feedback")
        await pilot.press("ctrl+w")
        await pilot.pause()
        assert isinstance(app.screen, HomeScreen)
        row = next(r for r in app.screen.rows if r.name == "novice-P07")
        assert row.offers_retention
    scores = json.loads((folder / "scores.json").read_text())
    assert scores["replays"] == 3 and scores["proficiency"] == 3
    assert [p["feedback"] for p in scores["practice"]] == [attempt.feedback]
    perf = scores["performance"]
    assert perf["score"]["rmse_dtw"] > 0 and perf["score"]["rmse_time"] > 0
    assert perf["recorded_at"].startswith("2025-03-03T09:00")
    assert json.loads((folder / "meta.json").read_text())["state"] == "finished"


@sync
async def test_retention_from_the_home_table_warns_about_the_gap_control_condition(sessions):
    """A finished control day 1 (made headless); 20 hours later its row offers the retention
    test, the dialog warns that the gap is below the minimum, and the test shows only the
    joint instructions and records one performance."""
    from baxter_tutor.data import gold_trajectory
    from baxter_tutor.session.novice import NoviceSession

    gold = gold_trajectory().arm("left")
    with NoviceSession.create(
        "novice-P08",
        expert="expert-oracle",
        participant="P08",
        condition="control",
        proficiency=2,
        root=sessions,
        clock=lambda: T0,
    ) as day1:
        day1.start()
        day1.perform(gold)
        assert day1.finished
        labels = [sub.label for sub in day1.subtasks]
    app = make_app(sessions, clock=lambda: T0 + timedelta(hours=20))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        home = app.screen
        row = next(r for r in home.rows if r.name == "novice-P08")
        assert row.offers_retention and row.about == "P08 · control · day 1"
        select_row(home, "novice-P08")
        await pilot.press("t")
        await pilot.pause()
        dialog = app.screen
        assert isinstance(dialog, RetentionDialog)
        text = shown(dialog, "#retention-text")
        assert "0.8 days ago" in text and "less than the minimum of 2 days" in text
        await pilot.press("enter")
        await pilot.pause()
        screen = app.screen
        assert isinstance(screen, NoviceScreen)
        await settle(app, pilot)
        s = screen.session
        assert s.phase == "retention" and s.name == "novice-P08-retention"
        assert any(
            e.startswith("· warning: only 0.83 days have passed") for e in chat_lines(screen)
        )
        # instructions only: the joints to move, never a label, and no playback
        assert screen.query_one("#tree").display is False
        guide = shown(screen, "#instructions")
        assert guide.startswith("1. Move ") or guide.startswith("1. Hold still")
        everything = "\n".join(chat_lines(screen)) + guide
        assert not any(label in everything for label in labels)
        assert screen.state == "recording"
        await pilot.press("escape")  # no way out of the one performance
        assert screen.state == "recording"
        await keyboard_attempt(app, pilot, screen, keys=("7", "7", "u"))
        assert s.finished and screen.state == "finished"
        assert "Retention test recorded: RMSE" in shown(screen, "#feedback")
    scores = json.loads((sessions / "novice-P08-retention" / "scores.json").read_text())
    assert scores["phase"] == "retention" and scores["replays"] == 0
    assert scores["retention_gap_days"] == pytest.approx(20 / 24)
    assert scores["performance"]["score"]["rmse_dtw"] > 0
    # `baxter-tutor resume NAME` opens the app on the screen of the session's kind
    app = make_app(sessions, start=("resume", "novice-P08-retention"))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        screen = app.screen
        assert isinstance(screen, NoviceScreen)
        await settle(app, pilot)
        assert screen.state == "finished" and screen.session.phase == "retention"
        assert "Retention test recorded: RMSE" in shown(screen, "#feedback")


@sync
async def test_novice_dialog_without_expert_session_says_how_and_can_make_one(tmp_path):
    app = make_app(tmp_path / "sessions")
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        await pilot.press("n")
        await pilot.pause()
        dialog = app.screen
        assert isinstance(dialog, NoviceDialog)
        assert "baxter-tutor expert --oracle" in shown(dialog, "#no-expert")
        assert dialog.query_one("#expert", Select).value == "+oracle"
        await pilot.press("enter")  # no proficiency chosen yet: refused, and said why
        await pilot.pause()
        assert app.screen is dialog
        assert "proficiency" in shown(dialog, "#dialog-help")
        # "make one now": the simulated expert finishes an expert session first; the robot
        # then asks the proficiency itself, answered with a key
        dialog.query_one("#proficiency", Select).value = "ask"
        await pilot.press("enter")
        await pilot.pause()
        screen = app.screen
        assert isinstance(screen, NoviceScreen)
        await settle(app, pilot)
        assert any(
            "simulated expert taught the robot in session expert-1" in e for e in chat_lines(screen)
        )
        assert screen.state == "rating" and robot_lines(screen)[-1].startswith("Before we start")
        await pilot.press("4")
        await settle(app, pilot)
        s = screen.session
        assert (
            s.tutoring.proficiency == 4
            and s.name == "novice-P01"
            and s.meta["expert"] == ("expert-1")
        )
        assert screen.state == "command" and screen.current == len(s.subtasks) - 1
    rows = {r.name: r for r in list_saved(tmp_path / "sessions")}
    assert rows["expert-1"].kind == "expert" and rows["expert-1"].finished


# ------------------------------------------------------------------------------ gamepad
class PadApp(BaxterTutorApp):
    """The app with one thing added for the test: a condition notified at every gamepad
    reader tick, so the test can wait for control periods to pass (never a sleep)."""

    def __init__(self, **kw) -> None:
        super().__init__(**kw)
        self.ticks = 0
        self.tick_cond = threading.Condition()

    def _pad_state(self, state) -> None:
        super()._pad_state(state)
        with self.tick_cond:
            self.ticks += 1
            self.tick_cond.notify_all()

    def wait_ticks(self, n: int, timeout: float = 10.0) -> bool:
        with self.tick_cond:
            target = self.ticks + n
            return self.tick_cond.wait_for(lambda: self.ticks >= target, timeout)


@pytest.fixture
def sdl_pads():
    """Real SDL (pygame's, dummy video driver); virtual pads made by the test are unplugged
    afterwards."""
    from baxter_tutor.robot.gamepad.pygame_pad import init_pygame, shutdown_pygame

    pg = init_pygame()
    made: list = []
    yield made
    for pad in made:
        pad.detach()
    pg.event.clear()
    shutdown_pygame()


async def until(predicate_wait, *args) -> None:
    """Run a blocking wait (on a condition) off the event loop; fail on its timeout."""
    assert await asyncio.to_thread(predicate_wait, *args), f"timed out: {args}"


@sync
async def test_gamepad_drives_a_demonstration_and_unplugging_pauses_without_loss(
    tmp_path, sdl_pads
):
    """An SDL virtual Xbox pad, read by the app's GamepadReader thread, drives the expert
    screen's demonstration: right stick up lowers s1 (the arm rises), right stick right
    raises s0; unplugged mid-recording, the recording pauses (said in the chat) and keeps
    every sample; plugged back in, it goes on."""
    from baxter_tutor.robot.gamepad.virtual import VirtualJoystick
    from baxter_tutor.tui.motion import MotionDone

    pad = VirtualJoystick.xbox()
    sdl_pads.append(pad)
    recorded = []

    def hook(message) -> None:
        if isinstance(message, MotionDone) and message.motion.kind == "record":
            recorded.append(message.result)

    app = PadApp(
        sessions_dir=tmp_path / "sessions",
        realtime=True,
        playback_speed=500.0,
        fps=5.0,
        gamepad=True,
    )
    async with app.run_test(size=SIZE, message_hook=hook) as pilot:
        await pilot.pause()
        assert app.pad is not None
        screen = await open_new_expert(app, pilot, "pad-demo")
        await pilot.press("n")  # "no": the robot asks for a demonstration
        await settle(app, pilot)
        assert screen.state == "recording"
        rec = screen.recorder
        s0, s1 = SHORT_NAMES.index("s0"), SHORT_NAMES.index("s1")
        await until(rec.wait_for, lambda r: r.q is not None, 10.0)
        q0 = rec.q.copy()
        pad.set_axis(4, -1.0)  # right stick fully up
        pad.update()
        await until(rec.wait_for, lambda r: r.q[s1] < q0[s1] - 0.25, 10.0)
        pad.detach()  # unplugged with the stick held
        await until(rec.wait_for, lambda r: r.paused, 10.0)
        kept = rec.n_samples
        await until(app.wait_ticks, 20)  # 20 control periods without a pad
        assert rec.n_samples == kept and rec.paused
        await pilot.pause()
        assert any("gamepad unplugged: the recording is paused" in e for e in chat_lines(screen))
        pad2 = VirtualJoystick.xbox()
        sdl_pads.append(pad2)
        await until(rec.wait_for, lambda r: not r.paused, 10.0)
        q1 = rec.q.copy()
        pad2.set_axis(3, 1.0)  # right stick right
        pad2.update()
        await until(rec.wait_for, lambda r: r.q[s0] > q1[s0] + 0.2, 10.0)
        pad2.set_axis(3, 0.0)
        pad2.update()
        app.post_message(events.Key("enter", "\r"))  # ends the recording
        await settle(app, pilot)
        assert screen.recorder is None
        assert any(e.startswith("· demonstration recorded") for e in chat_lines(screen))
    traj = recorded[0]
    assert traj is not None and traj.n_steps > kept
    assert np.allclose(np.diff(traj.times), 0.01)  # no gap, no duplicate, nothing lost
    before, after = traj.positions[:kept], traj.positions[kept - 1 :]
    assert np.array_equal(before[-1], q1)  # the pose at the unplug is the last one kept
    assert before[-1, s1] < before[0, s1] - 0.25  # stick up: s1 fell, the arm rose
    assert before[-1, s0] == pytest.approx(before[0, s0])
    assert after[-1, s0] > after[0, s0] + 0.2  # stick right: s0 rose
    assert after[-1, s1] == pytest.approx(after[0, s1])
    others = [SHORT_NAMES.index(j) for j in ("e0", "e1", "w0", "w1", "w2")]
    assert np.ptp(traj.positions[:, others], axis=0).max() == 0.0


# ------------------------------------------------------------------------------ snapshots
async def _expert_mid_session(pilot) -> None:
    app = pilot.app
    await pilot.press("e")
    await pilot.pause()
    app.screen.query_one(Input).value = "snapshot"
    await pilot.press("enter")
    await settle(app, pilot)
    await pilot.press("y")
    await settle(app, pilot)
    await type_text(pilot, "wave")
    await pilot.press("enter")
    await settle(app, pilot)


async def _novice_playing(pilot) -> None:
    """A new semantic day-1 session on a finished expert session, after the opening
    demonstration, one replay and a keyboard practice attempt (its feedback shown)."""
    app = pilot.app
    screen = await open_new_novice(app, pilot, "P01", proficiency="3")
    await pilot.press("left", "r")
    await settle(app, pilot)
    await pilot.press("p")
    await keyboard_attempt(app, pilot, screen, keys=("8", "8", "i"))


@pytest.fixture
def in_tmp(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return Path("sessions")


def test_snapshot_home(snap_compare, in_tmp):
    assert snap_compare(make_app(in_tmp), terminal_size=SIZE)


def test_snapshot_expert(snap_compare, in_tmp):
    assert snap_compare(make_app(in_tmp), terminal_size=SIZE, run_before=_expert_mid_session)


def test_snapshot_novice(snap_compare, in_tmp, oracle_expert):
    shutil.copytree(oracle_expert, in_tmp / oracle_expert.name)
    assert snap_compare(make_app(in_tmp), terminal_size=SIZE, run_before=_novice_playing)


# ------------------------------------------------------------------------------ cli
def test_no_terminal_runs_transcript_mode_and_says_so(tmp_path):
    """CliRunner's stdin is not a terminal: ``baxter-tutor`` alone runs the transcript."""
    from baxter_tutor.cli import main

    result = CliRunner().invoke(
        main, [], input="yes\n", env={"BAXTER_TUTOR_SESSIONS": str(tmp_path)}
    )
    assert "stdin is not a terminal" in result.stderr
    assert "transcript mode" in result.stderr
    if "not built yet" in result.stderr:
        assert result.exit_code == 2
    else:
        assert "Baxter: Is the motion correct?" in result.stdout
