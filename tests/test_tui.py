"""The Textual app, driven with Pilot on the real pipeline (bundled demos, PyBullet, dialogue).

No sleeps: tests wait for the app's thread workers (``app.workers.wait_for_complete``) and
let the UI process messages with ``pilot.pause()``. Playback runs on simulated time at a high
speed (``realtime=False``), so a whole expert session takes a few seconds.
"""

from __future__ import annotations

import asyncio
import functools
import time
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from textual import events
from textual.widgets import DataTable, Input
from textual.worker import WorkerCancelled

from baxter_tutor.joints import SHORT_NAMES
from baxter_tutor.tui.app import BaxterTutorApp
from baxter_tutor.tui.chat_log import ChatLog
from baxter_tutor.tui.expert import ExpertScreen, SessionReady
from baxter_tutor.tui.home import HomeScreen, NameDialog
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
    plan = {"labelled": 0, "demonstrated": 0, "unimportant": 0}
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
            for key in ("8", "8", "8", "i", "i"):  # s1 up (+), e1 bends (+): SDK keys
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
        assert moved[SHORT_NAMES.index("s1")] > 0.05  # 8 = s1+
        assert moved[SHORT_NAMES.index("e1")] > 0.05  # i = e1+
        assert np.allclose(moved[[0, 2, 4, 5, 6]], 0.0)  # nothing else moved
        assert screen.state == "finished"
        persisted = screen.driver.persisted
    if persisted:
        from baxter_tutor.session import list_sessions

        info = {i.name: i for i in list_sessions(sessions)}["expert-tui"]
        assert info.kind == "expert" and info.state == "finished"
        assert (sessions / "expert-tui" / "hierarchy.json").is_file()
        # the finished session feeds the novice screen: its labels, in order
        from baxter_tutor.tui.driver import novice_from_expert

        novice = novice_from_expert("expert-tui", "P07", "semantic", root=sessions)
        labels = [s.label for s in novice.subtasks]
        assert labels[:1] == ["wave"] and "tap" in labels and "lift elbow" in labels
        assert novice.caption(0).endswith("wave")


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
        t0 = time.perf_counter()
        for ch in "hello there":
            app.post_message(events.Key("space" if ch == " " else ch, ch))
            await pilot.pause(0)
        typing = time.perf_counter() - t0
        assert screen.query_one("#answer", Input).value == "hello there"
        assert typing < 5.0, f"11 keys took {typing:.2f} s"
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
@sync
async def test_novice_screen_counts_replays_and_records_an_attempt(tmp_path):
    app = make_app(tmp_path / "sessions")
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        await pilot.press("n")
        await pilot.pause()
        await pilot.press("enter")  # participant P01, semantic, bundled demonstrations
        await settle(app, pilot)
        screen = app.screen
        assert isinstance(screen, NoviceScreen)
        await pilot.press("space")
        await settle(app, pilot)
        assert screen.current == 0
        assert screen.query_one(SemanticTree).current == "sub:0"
        await pilot.press("r", "r")
        await settle(app, pilot)
        assert screen.driver.total_replays == 2
        await pilot.press("a")
        await pilot.pause()
        await pilot.press("9", "9")  # s0+
        await pilot.pause()
        await pilot.press("enter")
        await settle(app, pilot)
        assert len(screen.driver.attempts) == 1
        att = screen.driver.attempts[0]
        assert att.positions[-1][0] > att.positions[0][0]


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
    app = pilot.app
    await pilot.press("n")
    await pilot.pause()
    await pilot.press("enter")
    await settle(app, pilot)
    await pilot.press("space")
    await settle(app, pilot)


@pytest.fixture
def in_tmp(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return Path("sessions")


def test_snapshot_home(snap_compare, in_tmp):
    assert snap_compare(make_app(in_tmp), terminal_size=SIZE)


def test_snapshot_expert(snap_compare, in_tmp):
    assert snap_compare(make_app(in_tmp), terminal_size=SIZE, run_before=_expert_mid_session)


def test_snapshot_novice(snap_compare, in_tmp):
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
