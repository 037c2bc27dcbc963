"""The Textual app, driven with Pilot on the real pipeline (bundled demos, PyBullet, dialogue).

No sleeps: tests wait for the app's thread workers (``app.workers.wait_for_complete``), for
conditions the recorder signals (``Recorder.wait_for``) and let the UI process messages
with ``pilot.pause()``. Playback runs on simulated time at a high speed (``realtime=False``)
unless a test needs the wall clock's stillness, so a whole expert session takes seconds.
Answers are typed as a person types them: one key per character, then Enter.
"""

from __future__ import annotations

import asyncio
import functools
import io
import json
import re
import shutil
import subprocess
import sys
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
from baxter_tutor.tui.help import HelpScreen, joint_key_help
from baxter_tutor.tui.home import HomeScreen, NameDialog, NoviceDialog, RetentionDialog
from baxter_tutor.tui.joint_readout import JointReadout, fit, readout_text
from baxter_tutor.tui.layout import AnswerBox
from baxter_tutor.tui.motion import MotionDone
from baxter_tutor.tui.novice import NoviceScreen
from baxter_tutor.tui.recorder import trim_still
from baxter_tutor.tui.robot_view import HALF, RobotView, image_to_strips
from baxter_tutor.tui.tree_view import SemanticTree

SIZE = (160, 48)
SMALL = (80, 24)
LARGE = (200, 60)


def sync(test):
    """Run an ``async def`` test with asyncio.run (the suite has no asyncio plugin)."""

    @functools.wraps(test)
    def wrapper(*args, **kwargs):
        return asyncio.run(test(*args, **kwargs))

    return wrapper


Q_CORRECT = "Is the motion correct?"
Q_NAME = "What is the name of this motion?"
Q_DEMO = "Please show me the demonstration?"
TRIMMED = re.compile(r"trimmed (\d+\.\d) s still at the start, (\d+\.\d) s at the end")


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


@pytest.fixture(scope="module")
def learned_session(tmp_path_factory) -> Path:
    """A new expert session on the bundled demonstrations, learned once for the module and
    not answered yet; :func:`fresh_sessions` copies it for a test, which then opens it with
    ``start=("resume", "fresh")`` (reading the learned files, no learning again)."""
    from baxter_tutor.session.expert import ExpertSession

    root = tmp_path_factory.mktemp("learned")
    ExpertSession.create("fresh", root=root).close()
    return root / "fresh"


@pytest.fixture
def fresh_sessions(tmp_path, learned_session) -> Path:
    root = tmp_path / "sessions"
    root.mkdir()
    shutil.copytree(learned_session, root / "fresh")
    return root


async def open_fresh(app: BaxterTutorApp, pilot) -> ExpertScreen:
    """The app was made with ``start=("resume", "fresh")``: wait for its first question."""
    await pilot.pause()
    screen = app.screen
    assert isinstance(screen, ExpertScreen)
    await settle(app, pilot)
    assert screen.driver is not None and screen.driver.pending is not None
    return screen


async def type_text(pilot, text: str) -> None:
    await pilot.press(*[c if c != " " else "space" for c in text])


async def answer(app, pilot, text: str) -> None:
    """Type ``text`` key by key, press Enter, wait for the session's effects."""
    await type_text(pilot, text)
    await pilot.press("enter")
    await settle(app, pilot)


async def ui_until(pilot, condition, steps: int = 50) -> None:
    """Let the UI handle its messages until ``condition()`` holds (no wall clock: a bounded
    number of event-loop turns, for when a live playback keeps the app from going idle)."""
    for _ in range(steps):
        if condition():
            return
        await pilot.pause(0)
    assert condition()


def robot_lines(screen) -> list[str]:
    return [
        e.removeprefix("Baxter: ")
        for e in screen.query_one(ChatLog).entries
        if e.startswith("Baxter: ")
    ]


def chat_lines(screen) -> list[str]:
    return list(screen.query_one(ChatLog).entries)


def shown(screen, selector: str) -> str:
    return str(screen.query_one(selector, Static).content)


def footer_keys(screen) -> dict[str, str]:
    """What the footer shows: key -> description."""
    return {
        key: active.binding.description
        for key, active in screen.active_bindings.items()
        if active.binding.show
    }


def visible(screen, selector: str) -> bool:
    """The widget is displayed, has lines and lies inside the terminal."""
    w = screen.query_one(selector)
    r, size = w.region, screen.app.size
    return (
        w.display
        and r.height > 0
        and r.width > 0
        and r.y >= 0
        and r.y + r.height <= size.height
        and r.x + r.width <= size.width
    )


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


def test_cached_rows_give_the_same_strips_as_a_fresh_conversion():
    from baxter_tutor.tui import robot_view

    rng = np.random.default_rng(0)
    a = (rng.integers(0, 3, (12, 9, 3)) * 100).astype(np.uint8)
    b = a.copy()
    b[4:7] = 255 - b[4:7]  # rows 2 and 3 of cells change, the others are seen before
    plain = lambda strips: [[(s.text, s.style) for s in strip] for strip in strips]  # noqa: E731
    image_to_strips(a)
    cached = plain(image_to_strips(b))
    robot_view._ROW_CACHE.clear()
    assert cached == plain(image_to_strips(b))
    assert cached != plain(image_to_strips(a))


def test_frame_messages_coalesce_but_others_do_not():
    a = RobotView.FrameReady(np.zeros((2, 2, 3), np.uint8))
    b = RobotView.FrameReady(np.zeros((2, 2, 3), np.uint8))
    assert a.can_replace(b)
    assert not a.can_replace(JointReadout.Changed(np.zeros(7)))
    assert JointReadout.Changed(np.zeros(7)).can_replace(JointReadout.Changed(np.ones(7)))


def test_joint_readout_marks_angle_within_limits_and_fits_narrow_panels():
    q = np.array([1.7, -2.147, 0.0, 0.0, 0.0, 0.0, 0.0])
    lines = readout_text(q, limited=("s1",)).plain.splitlines()
    assert [ln.split()[0] for ln in lines] == list(SHORT_NAMES)
    s0 = lines[0]
    bar = s0.split()[2]
    assert bar.endswith("█")  # at its upper limit the marker is the last cell
    assert lines[1].split()[2].startswith("█")  # s1 at its lower limit
    for width in (20, 30, 40, 80):
        bar_len, limits = fit(width)
        text = readout_text(q, bar=bar_len, limits=limits).plain
        assert max(len(line) for line in text.splitlines()) <= width, width


def test_trim_still_cuts_the_still_head_and_tail_only():
    from baxter_tutor.robot.trajectory import Trajectory

    t = np.arange(0, 5.0, 0.01)  # 500 samples
    q = np.zeros((t.size, 7))
    moving = (t >= 1.0) & (t < 3.0)
    q[moving, 1] = np.linspace(0.0, 0.5, moving.sum())
    q[t >= 3.0, 1] = 0.5
    q[(t >= 1.5) & (t < 2.0), 1] = q[t >= 1.5][0, 1]  # a pause inside is kept
    rec = Trajectory(t, q, tuple(f"left_{n}" for n in SHORT_NAMES))
    cut = trim_still(rec)
    assert cut.trajectory is not None
    assert cut.head == pytest.approx(1.0, abs=0.011) and cut.tail == pytest.approx(2.0, abs=0.011)
    assert cut.trajectory.times[0] == 0.0
    assert cut.trajectory.duration == pytest.approx(2.0, abs=0.021)
    assert np.any(cut.trajectory.positions[1] != cut.trajectory.positions[0])
    assert np.any(cut.trajectory.positions[-1] != cut.trajectory.positions[-2])
    assert TRIMMED.fullmatch(cut.describe()).groups() == ("1.0", "2.0")
    still = trim_still(Trajectory(t[:3], np.zeros((3, 7)), rec.joint_names))
    assert still.trajectory is None


def test_the_app_loads_the_simulator_without_the_pybullet_banner(tmp_path):
    """pybullet prints "pybullet build time" on import; the app imports it before it takes
    the terminal, with both streams muted, so nothing reaches the screen."""
    code = (
        "from baxter_tutor.tui.simhost import SimHost\n"
        "SimHost().preload()\n"
        "import pybullet\n"
        "print('loaded', pybullet.__name__)\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert run.stdout == "loaded pybullet\n" and run.stderr == ""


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
        shown_keys = set(footer_keys(app.screen))
        assert {"e", "n", "r", "d"} <= shown_keys  # the footer shows them


# ------------------------------------------------------------------------------ expert
async def keyboard_demonstration(app, pilot, screen: ExpertScreen) -> dict[str, float]:
    """s1 and e1 each the way they have room to go from the start pose (it depends on the
    learned motion): 8/7 = s1 +/-, i/u = e1 +/- (the SDK's keys). Returns the signs."""
    assert screen.recorder is not None and screen.state == "recording"
    await pilot.pause()
    q0 = app.host.positions()
    signs = {}
    keys = []
    for joint, (up, down) in (("s1", ("8", "7")), ("e1", ("i", "u"))):
        k = SHORT_NAMES.index(joint)
        signs[joint] = 1.0 if UPPER[k] - q0[k] > q0[k] - LOWER[k] else -1.0
        keys += [up if signs[joint] > 0 else down] * 3
    for key in keys:
        await pilot.press(key)
    await pilot.pause()
    return signs


async def answer_whole_session(app: BaxterTutorApp, pilot, screen: ExpertScreen) -> dict:
    """Typed answers: y and a name, n with a keyboard demonstration (previewed, kept), a name
    put into the second part with ctrl+n, then u for the rest."""
    plan: dict = {"labelled": 0, "demonstrated": 0, "unimportant": 0}
    guard = 0
    while not screen.driver.finished:
        guard += 1
        assert guard < 200, "the session does not end"
        pending = screen.driver.pending
        assert pending is not None
        if pending.awaiting != "demonstration":  # (a recording takes the keys instead)
            assert screen.focused is screen.query_one("#answer", AnswerBox)
        if pending.awaiting == "judgement":
            if plan["labelled"] == 0:
                await answer(app, pilot, "y")
            elif plan["demonstrated"] == 0:
                await answer(app, pilot, "n")
            elif plan["labelled"] == 2:
                # ctrl+n: the next name joins "Please"; a name typed at the first question
                # means "yes" plus that name
                await pilot.press("ctrl+n")
                await settle(app, pilot)
                assert shown(screen, "#status").startswith("part Please")
                await answer(app, pilot, "tap")
                plan["labelled"] += 1
            else:
                await answer(app, pilot, "u")
                plan["unimportant"] += 1
        elif pending.awaiting == "label":
            label = "wave" if plan["labelled"] == 0 else "lift elbow"
            await answer(app, pilot, label)
            plan["labelled"] += 1
        elif pending.awaiting == "demonstration":
            plan["signs"] = await keyboard_demonstration(app, pilot, screen)
            await pilot.press("enter")
            await settle(app, pilot)
            assert screen.state == "review" and TRIMMED.search(shown(screen, "#question"))
            await pilot.press("enter")  # keeps it
            await settle(app, pilot)
            plan["demonstrated"] += 1
    return plan


@pytest.mark.slow
@sync
async def test_whole_expert_session_typed(tmp_path):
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
        parts = {m["label"]: m["part"] for m in hierarchy.motions_in_order()}
        assert parts["wave"] == "Hello" and parts["tap"] == "Please"
        demo_nodes = [m for m in hierarchy.motions_in_order() if m["source"] == "demonstration"]
        assert len(demo_nodes) == 1
        demo = screen.driver.dialogue.trajectory_of(demo_nodes[0]["id"])
        moved = demo.positions[-1] - demo.positions[0]
        for joint, sign in plan["signs"].items():
            assert sign * moved[SHORT_NAMES.index(joint)] > 0.05, (joint, sign, moved)
        assert np.allclose(moved[[0, 2, 4, 5, 6]], 0.0)  # nothing else moved
        assert screen.state == "finished"
        # finished: the footer offers no answer keys any more
        assert set(footer_keys(screen).values()) <= {"home", "help"}
        assert "saved as expert-tui" in shown(screen, "#question")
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
async def test_typing_at_the_first_question_runs_nothing(fresh_sessions):
    """Item 1: every printable key goes to the answer box; words made of the screen's old
    command letters (r replay, n no, y yes, u unimportant, l label) run nothing, not even
    after Enter beyond being the answer typed, and ``?`` opens the help only in an empty
    box."""
    app = make_app(fresh_sessions, start=("resume", "fresh"))
    async with app.run_test(size=SIZE) as pilot:
        screen = await open_fresh(app, pilot)
        box = screen.query_one("#answer", AnswerBox)
        before = chat_lines(screen)
        question = screen.driver.pending.question_id
        for word in ("reach", "nod", "yank up", "unimportant stuff", "lift arm"):
            await type_text(pilot, word)
            await settle(app, pilot)
            assert box.value == word
            assert screen.focused is box
            assert screen.driver.dialogue.history == []  # no answer was given
            assert screen.recorder is None and not screen.busy  # no recording, no replay
            assert screen.driver.pending.question_id == question
            assert chat_lines(screen) == before
            assert isinstance(app.screen, ExpertScreen)
            await pilot.press("ctrl+u")  # the box's own "delete to the start"
            assert box.value == ""
        await type_text(pilot, "what?")
        assert box.value == "what?" and isinstance(app.screen, ExpertScreen)
        await pilot.press("ctrl+u", "question_mark")
        await pilot.pause()
        assert isinstance(app.screen, HelpScreen) and box.value == ""
        await pilot.press("escape")
        await pilot.pause()
        assert app.screen is screen and screen.focused is box
        # Enter sends what was typed: "nod" is a name (only exact words are commands)
        await answer(app, pilot, "nod")
        assert chat_lines(screen)[len(before) : len(before) + 2] == [
            "You: nod",
            "Baxter: Sorry, this is new to me",
        ]
        assert [h["text"] for h in screen.driver.dialogue.history] == ["nod"]
        assert screen.recorder is None


@sync
async def test_undo_takes_back_the_last_answer(fresh_sessions):
    app = make_app(fresh_sessions, start=("resume", "fresh"))
    async with app.run_test(size=SIZE) as pilot:
        screen = await open_fresh(app, pilot)
        qid = screen.driver.pending.question_id
        await answer(app, pilot, "y")
        assert screen.driver.pending.awaiting == "label"
        await pilot.press("ctrl+z")
        await settle(app, pilot)
        assert screen.driver.pending.awaiting == "judgement"
        assert screen.driver.pending.question_id == qid


@sync
async def test_demonstration_escape_cancels_preview_trims_redo_keep(fresh_sessions, monkeypatch):
    """Items 2 and 5: Escape during a recording goes back to the question with nothing
    recorded; after Enter the recording is previewed without its still tail (and says so);
    ctrl+r records again; Enter keeps the trimmed recording. Real time here, so that the arm
    really stands still between the last key and Enter. The question shown while recording
    is the one the dialogue asked (its phrase reworded here: the screen follows)."""
    monkeypatch.setattr("baxter_tutor.dialogue.machine.Q_DEMO", "Show me how it goes?")
    sessions = fresh_sessions
    app = make_app(sessions, start=("resume", "fresh"), realtime=True, playback_speed=1000.0)
    async with app.run_test(size=SIZE) as pilot:
        screen = await open_fresh(app, pilot)
        qid = screen.driver.pending.question_id
        await answer(app, pilot, "n")
        assert screen.state == "recording" and screen.driver.pending.awaiting == "demonstration"
        assert shown(screen, "#question").splitlines()[0] == "Show me how it goes?"
        assert robot_lines(screen)[-1] == "Show me how it goes?"
        assert set(footer_keys(screen).values()) >= {"end recording", "cancel"}
        assert not {"replay", "next part", "undo"} & set(footer_keys(screen).values())
        await pilot.press("8", "8")
        await until(screen.recorder.wait_for, lambda r: r.started, 10.0)
        await pilot.press("escape")
        await settle(app, pilot)
        assert screen.recorder is None and screen.review is None
        assert screen.driver.pending.awaiting == "judgement"
        assert screen.driver.pending.question_id == qid
        assert screen.driver.dialogue.history == []  # the "no" is taken back, nothing recorded
        assert "· demonstration cancelled: nothing was recorded" in chat_lines(screen)
        journal = [json.loads(x) for x in (sessions / "fresh" / "journal.jsonl").open()]
        assert not any(r.get("type") == "demonstration" for r in journal)

        await answer(app, pilot, "n")
        rec = screen.recorder
        await pilot.press("8", "8", "8")
        # the keys move s1 for 0.2 s each; then the arm stands still until Enter
        await until(rec.wait_for, lambda r: r.started and r.elapsed > 1.2, 20.0)
        await pilot.press("enter")
        await settle(app, pilot)
        assert screen.state == "review"
        head, tail = map(float, TRIMMED.search(shown(screen, "#question")).groups())
        assert tail >= 0.5 and head <= 0.1
        note = next(e for e in chat_lines(screen) if e.startswith("· demonstration recorded"))
        assert TRIMMED.search(note)
        assert screen.last_playback.frames > 0  # the preview played
        assert set(footer_keys(screen).values()) >= {"keep", "record again", "cancel"}
        await pilot.press("ctrl+r")  # record again
        await settle(app, pilot)
        assert screen.state == "recording" and screen.review is None
        rec = screen.recorder
        await pilot.press("i", "i")
        await until(rec.wait_for, lambda r: r.started and r.elapsed > 1.0, 20.0)
        await pilot.press("enter")
        await settle(app, pilot)
        kept, full = screen.review.trimmed, screen.review.recording.duration
        await pilot.press("enter")  # keep
        await settle(app, pilot)
        assert screen.driver.pending.awaiting == "label"
        [demo] = [h for h in screen.driver.dialogue.history if h["type"] == "demonstration"]
        assert demo["duration"] == pytest.approx(kept.trajectory.duration)
        assert demo["duration"] < full - 0.5
        moved = kept.trajectory.positions[-1] - kept.trajectory.positions[-2]
        assert np.any(moved != 0.0)  # it ends on the last move, not in stillness


@sync
async def test_parts_are_shown_and_chosen_by_key_or_by_name(fresh_sessions):
    """Item 3: the screen shows the part the next name joins; ctrl+n moves to the next part
    (the dialogue's own ``Part:`` answer, so it is journalled and undone like any answer),
    ``Hello:`` names one, ``Part: name`` puts a name there."""
    app = make_app(fresh_sessions, start=("resume", "fresh"))
    async with app.run_test(size=SIZE) as pilot:
        screen = await open_fresh(app, pilot)
        assert shown(screen, "#status").startswith("part Hello")
        assert "ctrl+n next part" in shown(screen, "#question")
        qid = screen.driver.pending.question_id
        await pilot.press("ctrl+n")
        await settle(app, pilot)
        assert shown(screen, "#status").startswith("part Please")
        assert chat_lines(screen)[-3:-1] == [
            "You: Please:",
            "Baxter: Part 'Please': the next motions belong to it.",
        ]
        assert screen.driver.pending.question_id == qid  # the same question again
        await pilot.press("ctrl+n")  # round to the first part
        await settle(app, pilot)
        assert screen.driver.current_part == "Hello"
        await answer(app, pilot, "y")
        await answer(app, pilot, "Please:")  # at the name question too
        await answer(app, pilot, "wave")
        [node] = screen.driver.hierarchy.motions_in_order()
        assert node["label"] == "wave" and node["part"] == "Please"
        assert shown(screen, "#status").startswith("part Please")
        await answer(app, pilot, "Hello: lift")  # one name into another part
        labels = {m["label"]: m["part"] for m in screen.driver.hierarchy.motions_in_order()}
        assert labels == {"wave": "Please", "lift": "Hello"}
        assert screen.driver.current_part == "Hello"
        await pilot.press("ctrl+z")  # undoes the last answer (the name "Hello: lift")
        await settle(app, pilot)
        assert screen.driver.current_part == "Please"


@sync
async def test_confirmation_questions_are_shown_and_answered_and_control_characters_refused(
    fresh_sessions,
):
    """The dialogue's yes/no confirmations (``awaiting == "confirmation"``) are put on the
    screen as it words them and answered like every question, typed ``y``/``n`` and Enter:
    ``Part: label`` naming a part the task does not have (yes: the part is made, the name
    goes there), ``Part:`` alone naming one (no: the interrupted question comes back).
    Text with control characters: a paste holding them is not typed (the screen says why);
    such text that reaches the dialogue anyway is refused by its own label check, shown
    escaped, never crashing."""
    app = make_app(fresh_sessions, start=("resume", "fresh"))
    async with app.run_test(size=SMALL) as pilot:
        screen = await open_fresh(app, pilot)
        box = screen.query_one("#answer", AnswerBox)
        await answer(app, pilot, "Bye: wave")
        pending = screen.driver.pending
        assert pending.awaiting == "confirmation" and screen.state == "confirmation"
        assert "Bye" in pending.question and "wave" in pending.question
        question = shown(screen, "#question")
        assert question.startswith(pending.question) and "type y or n and Enter" in question
        assert visible(screen, "#question") and visible(screen, "#answer")
        assert screen.focused is box and robot_lines(screen)[-1] == pending.question
        await answer(app, pilot, "y")
        assert screen.driver.current_part == "Bye" and "Bye" in screen.driver.parts
        [node] = screen.driver.hierarchy.motions_in_order()
        assert (node["label"], node["part"]) == ("wave", "Bye")
        assert shown(screen, "#status").startswith("part Bye")
        judged = screen.driver.pending
        assert judged.awaiting == "judgement"
        await answer(app, pilot, "Later:")  # a part alone: asked first, then "no"
        assert screen.driver.pending.awaiting == "confirmation"
        assert shown(screen, "#question").startswith(screen.driver.pending.question)
        await answer(app, pilot, "n")
        assert screen.driver.pending.question_id == judged.question_id
        assert "Later" not in screen.driver.parts and screen.driver.current_part == "Bye"

        box.post_message(events.Paste("bad\x1b[2Jname"))  # a pasted escape sequence
        await pilot.pause()
        assert box.value == "" and box.refused == ("\\x1b",)
        history = list(screen.driver.dialogue.history)
        box.value = "bad\x1b[2Jname\u202e"  # past the box: the dialogue's own check
        await pilot.press("enter")
        await settle(app, pilot)
        pending = screen.driver.pending
        assert pending.awaiting == "judgement" and "control characters" in pending.question
        assert shown(screen, "#question").startswith(pending.question)
        assert "You: bad\\x1b[2Jname\\u202e" in chat_lines(screen)  # escaped, not obeyed
        assert not any("\x1b" in line for line in chat_lines(screen))
        assert screen.driver.hierarchy.motions_in_order() == [node]
        assert len(screen.driver.dialogue.history) <= len(history) + 1
        assert app.is_running and isinstance(app.screen, ExpertScreen)


@sync
async def test_layout_at_80x24_keeps_the_question_and_reflows_when_grown(fresh_sessions):
    """Item 4: at 80 x 24 the question, its hint and the answer box are on screen, the side
    panels are tabs (ctrl+t switches); grown to 200 x 60 the side panels stand side by side
    and the old dialogue lines are wrapped again at the new width."""
    app = make_app(fresh_sessions, start=("resume", "fresh"))
    async with app.run_test(size=SMALL) as pilot:
        screen = await open_fresh(app, pilot)
        await answer(app, pilot, "y")
        await answer(app, pilot, "a rather long name for the first motion of all")
        for selector in ("#question", "#answer", "#status", "#chat", "#robot"):
            assert visible(screen, selector), selector
        assert "type" in shown(screen, "#question")  # the hint line is there
        status = screen.query_one("#status")
        said = shown(screen, "#status")
        assert "continue joins" in said and len(said) > status.content_size.width
        assert status.content_size.height == 2  # the long status line wraps, not cut
        assert screen.narrow and visible(screen, "#side-tabs")
        assert not screen.query_one("#tree").display
        assert "panel" in footer_keys(screen).values()
        await pilot.press("ctrl+t")  # robot -> joints
        await pilot.pause()
        assert screen.side_panel == "joints" and visible(screen, "#joints")
        readout = screen.query_one(JointReadout)
        joint_lines = str(readout.content).splitlines()
        assert max(map(len, joint_lines)) <= readout.content_size.width  # no line wraps
        await pilot.press("ctrl+t")  # -> tree (it wraps round)
        await pilot.pause()
        assert screen.side_panel == "tree" and visible(screen, "#tree")
        chat = screen.query_one(ChatLog)
        narrow_rows = len(chat.lines)
        await pilot.resize_terminal(*LARGE)
        await settle(app, pilot)
        assert not screen.narrow and not visible(screen, "#side-tabs")
        for selector in ("#tree", "#robot", "#joints", "#question", "#answer"):
            assert visible(screen, selector), selector
        assert len(chat.lines) < narrow_rows  # the same entries on fewer, longer rows
        widest = max(line.cell_length for line in chat.lines)
        assert widest > SMALL[0] // 2


@sync
async def test_footer_follows_the_mode_and_help_lists_every_key(fresh_sessions):
    """Items 5-7: asking, playing and finished footers (recording and review are in the
    demonstration test); F1 shows the screen's keys, the joint keys and the gamepad; the
    palette finds "hide" once the keys panel is shown."""
    app = make_app(fresh_sessions, start=("resume", "fresh"), realtime=True, playback_speed=0.02)
    ready = asyncio.Event()

    def hook(message) -> None:
        if isinstance(message, SessionReady):
            ready.set()

    async with app.run_test(size=SIZE, message_hook=hook) as pilot:
        await asyncio.wait_for(ready.wait(), timeout=120)
        screen = app.screen
        await pilot.pause()
        assert screen.mode == "playing"  # a slow real-time playback of the first segment
        keys = footer_keys(screen)
        assert keys.get("escape") == "stop playback" and "ctrl+r" not in keys
        app.post_message(events.Key("escape", None))  # (Pilot.press waits for idle)
        await pilot.pause(0)
        await pilot.pause(0)
        await settle(app, pilot)
        assert screen.mode == "asking" and "playback stopped" in chat_lines(screen)[-1]
        keys = footer_keys(screen)
        assert {"ctrl+r", "ctrl+n", "ctrl+z", "f1", "ctrl+w"} <= set(keys)
        assert not {"enter", "escape"} & set(keys)
        await pilot.press("f1")
        await pilot.pause()
        help_screen = app.screen
        assert isinstance(help_screen, HelpScreen)
        text = help_screen.plain()
        for wanted in ("replay", "next part", "undo", "home", "Part: name", "s0", "w2"):
            assert wanted in text, wanted
        for name, plus, minus in (("s1", "8", "7"), ("e1", "i", "u")):
            assert re.search(rf"{name}\s+{plus}\s+{minus}", text), name
        assert "right bumper" in text and "xbox layout" in text and "rightStickHorz a3" in text
        assert joint_key_help().startswith("9/6 s0 · 8/7 s1")
        await pilot.press("escape")
        await pilot.pause()
        app.action_show_help_panel()
        await pilot.pause()
        await pilot.press("ctrl+p")
        await pilot.pause()
        await type_text(pilot, "hide")
        await settle(app, pilot)
        palette = app.screen
        from textual.command import CommandList

        results = palette.query_one(CommandList)
        prompts = [str(results.get_option_at_index(i).prompt) for i in range(results.option_count)]
        assert any("Hide the keys" in p for p in prompts), prompts
        await pilot.press("escape")
        await pilot.pause()
        screen.cancel_motions()


@sync
async def test_typing_stays_live_during_a_long_playback(fresh_sessions):
    """Playback paced in real time at a slow speed: the answer box still takes keys."""
    app = make_app(fresh_sessions, start=("resume", "fresh"), realtime=True, playback_speed=0.05)
    ready = asyncio.Event()

    def hook(message) -> None:  # learning done: the screen got its session
        if isinstance(message, SessionReady):
            ready.set()

    async with app.run_test(size=SIZE, message_hook=hook) as pilot:
        await asyncio.wait_for(ready.wait(), timeout=120)
        screen = app.screen
        assert isinstance(screen, ExpertScreen)
        await pilot.pause()
        assert screen.busy, "the segment should still be playing"
        box = screen.query_one("#answer", AnswerBox)
        await ui_until(pilot, lambda: screen.focused is box)
        # Pilot.press waits for the process to go CPU-idle, which a live playback never is;
        # so post the keys as the terminal driver does and wait only for the screen to have
        # handled them: the answer box takes every key while the robot keeps moving.
        for ch in "hello there":
            app.post_message(events.Key("space" if ch == " " else ch, ch))
            await pilot.pause(0)
        await ui_until(pilot, lambda: box.value == "hello there")
        assert screen.busy, "the playback ran out before the typing was checked"
        view = screen.query_one(RobotView)
        assert view.frames_shown >= 1
        # leaving mid-playback: the worker stops, the app stays up, the lock is released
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
async def test_resume_reopens_the_pending_question_and_exit_says_how(tmp_path):
    """Leaving with ctrl+w releases the lock at once (the home table does not show the
    session "in use"); ctrl+q says "saved as NAME: baxter-tutor resume NAME"; the session
    reopens at its pending question."""
    sessions = tmp_path / "sessions"
    app = make_app(sessions)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        screen = await open_new_expert(app, pilot, "resume-me")
        assert screen.driver.persisted
        await answer(app, pilot, "y")
        await answer(app, pilot, "wave")
        pending = screen.driver.pending
        await pilot.press("ctrl+w")
        await pilot.pause()
        home = app.screen
        assert isinstance(home, HomeScreen)
        [row] = home.rows
        assert row.name == "resume-me" and "in use" not in row.state
        assert "1 session in" in shown(home, "#sessions-note")
        await pilot.press("ctrl+q")
        await pilot.pause()
    assert app.said_on_exit == "saved as resume-me: baxter-tutor resume resume-me"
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


async def open_new_novice(
    app: BaxterTutorApp,
    pilot,
    participant: str,
    *,
    condition="semantic",
    proficiency="3",
    strategy="practice-feedback",
) -> NoviceScreen:
    await pilot.press("n")
    await pilot.pause()
    dialog = app.screen
    assert isinstance(dialog, NoviceDialog)
    field = dialog.query_one("#participant", Input)
    assert app.focused is field  # the dialog opens in the participant field: type into it
    await type_text(pilot, participant)
    await pilot.pause()
    assert field.value == participant
    dialog.query_one("#condition", Select).value = condition
    dialog.query_one("#proficiency", Select).value = proficiency
    dialog.query_one("#strategies", Select).value = strategy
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


async def open_dialog(app: BaxterTutorApp, pilot, key: str, kind: type):
    """Press ``key`` on the home screen; the dialog it opens (of type ``kind``)."""
    await pilot.press(key)
    await pilot.pause()
    assert isinstance(app.screen, kind)
    return app.screen


def select_row(home: HomeScreen, name: str) -> None:
    index = [r.name for r in home.rows].index(name)
    home.query_one(DataTable).move_cursor(row=index)


def read_journal(folder: Path) -> list[dict]:
    lines = (folder / "journal.jsonl").read_text().splitlines()
    return [r for r in map(json.loads, lines) if r.get("type") in ("answer", "demonstration")]


@pytest.mark.slow
@sync
async def test_novice_day1_paced_typed_commands_practice_performance_and_resume(sessions):
    """A semantic day-1 session on the finished expert session (item 8): each subtask's
    line appears as its playback starts, the prompt after the last one, and a replay does
    not write the prompt again; commands are typed (words of the old command letters run
    nothing before Enter); replays are journalled and counted; the session is resumed from
    the home table; a keyboard practice attempt gets the feedback sentence (ctrl+f replays
    its subtask), and the final performance is saved with its scores."""
    clock = lambda: T0  # noqa: E731
    at_play_end: list[int] = []

    def hook(message) -> None:
        # dispatched before the screen handles it: what the chat holds as a playback ends
        screen = app.screen_stack[-1] if app.screen_stack else None
        if (
            isinstance(message, MotionDone)
            and message.motion.kind == "play"
            and isinstance(screen, NoviceScreen)
        ):
            lines = screen.query_one(ChatLog).entries
            at_play_end.append(sum(e.startswith("Baxter: Subtask ") for e in lines))
            prompt = screen.session.pending
            at_play_end.append(-1 if prompt and f"Baxter: {prompt.question}" in lines else 0)

    app = make_app(sessions, clock=clock)
    async with app.run_test(size=SIZE, message_hook=hook) as pilot:
        await pilot.pause()
        await pilot.press("n")
        await pilot.pause()
        dialog = app.screen
        dialog.query_one("#participant", Input).value = "P07"
        dialog.query_one("#proficiency", Select).value = "3"
        # practice feedback, a teaching strategy (off by default, as in the paper): on
        dialog.query_one("#strategies", Select).value = "practice-feedback"
        await pilot.press("enter")
        await pilot.pause()
        screen = app.screen
        assert isinstance(screen, NoviceScreen)
        await settle(app, pilot)
        s = screen.session
        assert s is not None and s.name == "novice-P07" and s.semantic
        n = len(s.subtasks)
        # paced: at the end of playback k the chat held k subtask lines and no prompt
        assert at_play_end[0::2] == list(range(1, n + 1))
        assert set(at_play_end[1::2]) == {0}
        said = robot_lines(screen)
        assert said[0].startswith("Hello, P07.")
        captions = [line for line in said if line.startswith("Subtask ")]
        assert captions == [f"Subtask {k + 1} of {n}: {s.caption(k)}." for k in range(n)]
        assert said[-1] == s.pending.question  # the prompt, once, after the last subtask
        # the highlight followed the playback; the caption beside the robot is the Say line
        tree = screen.query_one(SemanticTree)
        assert screen.current == n - 1 and tree.current == f"sub:{n - 1}"
        assert all(sub.label in tree.labels() for sub in s.subtasks)
        assert shown(screen, "#segment-label") == f"▶ {captions[-1]}"
        assert screen.state == "command"
        box = screen.query_one("#answer", AnswerBox)
        for word in ("replay", "practice", "go", "perform"):
            await type_text(pilot, word)
            await settle(app, pilot)
            assert box.value == word and s.total_replays == 0 and screen.recorder is None
            await pilot.press("ctrl+u")
        await pilot.press("ctrl+r")  # the highlighted (last) subtask again
        await settle(app, pilot)
        await pilot.press("up", "ctrl+r")  # the one before it
        await settle(app, pilot)
        assert s.replays == {n - 1: 1, n - 2: 1} and s.total_replays == 2
        assert robot_lines(screen)[-1] == f"Subtask {n - 1} of {n}, again: {s.caption(n - 2)}."
        assert robot_lines(screen).count(s.pending.question) == 1  # not repeated
        assert tree.current == f"sub:{n - 2}"
        assert sum(t.endswith("↻1") for t in tree.labels()) == 2
        assert "2 replays" in shown(screen, "#status")
        # the same typed as words: "replay 1" and Enter replays the first subtask
        await type_text(pilot, "replay 1")
        await pilot.press("enter")
        await settle(app, pilot)
        assert s.replays == {n - 1: 1, n - 2: 1, 0: 1} and s.total_replays == 3
        assert robot_lines(screen)[-1] == f"Subtask 1 of {n}, again: {s.caption(0)}."
        assert box.value == ""
        await pilot.press("ctrl+w")
        await pilot.pause()
    folder = sessions / "novice-P07"
    assert [r["text"] for r in read_journal(folder)] == [
        f"replay {n}",
        f"replay {n - 1}",
        "replay 1",
    ]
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
        assert s.total_replays == 3 and screen.state == "command"
        assert robot_lines(screen)[-1] == s.pending.question
        # practice with the keyboard mapping: 8 = s1+, i = e1+ (the SDK's keys)
        await answer(app, pilot, "practice")
        await keyboard_attempt(app, pilot, screen)
        attempt = s.tutoring.practice_attempts[-1]
        assert FEEDBACK.fullmatch(attempt.feedback), attempt.feedback
        assert attempt.feedback in robot_lines(screen)
        assert "1 practice attempt" in shown(screen, "#status")
        named = s.subtasks[s.tutoring.offered_replay]
        assert f"(ctrl+f: watch '{named.label}' again)" in shown(screen, "#feedback")
        from baxter_tutor.robot.sdk_csv import read_sdk_csv_text

        rec = read_sdk_csv_text((folder / attempt.file).read_bytes()).arm("left")
        moved = rec.positions[-1] - rec.positions[0]
        assert moved[SHORT_NAMES.index("s1")] > 0.05 and moved[SHORT_NAMES.index("e1")] > 0.05
        assert np.allclose(moved[[0, 2, 4, 5, 6]], 0.0)
        await pilot.press("ctrl+f")  # replay just the subtask the feedback named
        await settle(app, pilot)
        assert s.replays.get(named.index, 0) >= 1 and s.total_replays == 4
        assert screen.current == named.index
        await answer(app, pilot, "perform")  # the final, recorded performance
        await keyboard_attempt(app, pilot, screen, keys=("9", "9", "o"))
        assert s.finished and screen.state == "finished"
        assert "Performance recorded: RMSE" in shown(screen, "#feedback")
        assert set(footer_keys(screen).values()) <= {"home", "help"}
        await pilot.press("ctrl+w")
        await pilot.pause()
        assert isinstance(app.screen, HomeScreen)
        row = next(r for r in app.screen.rows if r.name == "novice-P07")
        assert row.offers_retention
    scores = json.loads((folder / "scores.json").read_text())
    assert scores["replays"] == 4 and scores["proficiency"] == 3
    assert [p["feedback"] for p in scores["practice"]] == [attempt.feedback]
    perf = scores["performance"]
    assert perf["score"]["rmse_dtw"] > 0 and perf["score"]["rmse_time"] > 0
    assert perf["recorded_at"].startswith("2025-03-03T09:00")
    assert json.loads((folder / "meta.json").read_text())["state"] == "finished"


def test_novice_command_in_a_terminal_gives_the_app_its_strategy(sessions, monkeypatch):
    """`baxter-tutor novice ... --strategy practice-feedback` at a terminal opens the app on
    the novice screen: the strategy (and the minimum gap, checked) go through the one novice
    opener to the session the app creates, as they do in a transcript."""
    from baxter_tutor.cli.app import novice_in_app
    from baxter_tutor.common.errors import BaxterTutorError

    seen: dict[str, object] = {}

    def run(self) -> None:  # the app itself is tested with Pilot; here only what it is given
        seen["start"], seen["options"] = self._start, dict(self._start_options)

    monkeypatch.setattr(BaxterTutorApp, "run", run)
    code = novice_in_app(
        sessions_dir=sessions,
        expert="expert-oracle",
        participant="P31",
        condition="semantic",
        proficiency=3,
        strategies=("practice-feedback",),
    )
    assert code == 0 and seen["start"] == ("novice", "novice-P31")
    assert seen["options"]["strategies"] == ("practice-feedback",)
    with pytest.raises(BaxterTutorError, match="min-gap-days"):
        novice_in_app(sessions_dir=sessions, retention="P31", min_gap=float("nan"))


@sync
async def test_the_novice_screen_follows_the_presentation_not_the_condition_label(
    sessions, monkeypatch
):
    """With the "semantic" label given the control condition's presentation (the swap of
    the teaching tests), the app shows what the tutoring presents: no tree, no subtask
    lines, replay words for the whole task. A screen keyed on the label would show the
    subtasks."""
    from baxter_tutor.tutoring import machine

    monkeypatch.setitem(machine.PRESENTATIONS, "semantic", machine.PRESENTATIONS["control"])
    app = make_app(sessions, clock=lambda: T0)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        screen = await open_new_novice(app, pilot, "P21", condition="semantic")
        s = screen.session
        assert s.semantic and not s.shows_subtasks
        assert not screen.query_one("#tree").display
        said = robot_lines(screen)
        assert not any(line.startswith("Subtask ") for line in said)
        assert said[-1] == s.pending.question
        await answer(app, pilot, "replay")
        assert s.total_replays == 1 and robot_lines(screen).count(s.pending.question) == 1
        await pilot.press("ctrl+w")
        await pilot.pause()


@sync
async def test_novice_control_day1_shows_only_what_the_tutoring_says(sessions):
    """The control condition (the paper's: the whole demonstration, no semantic labels, no
    subtask names): no tree, no subtask count, no label, no subtask and no joint caption
    anywhere on the screen, through a replay and a practice attempt with feedback (which
    names a time in the task, so no "watch subtask N" key is offered); ctrl+r asks for the
    whole motion again; the help lists no subtask command or key."""
    from baxter_tutor.session.novice import load_expert_subtasks
    from baxter_tutor.tutoring.phrases import joint_cue

    subtasks = load_expert_subtasks("expert-oracle", sessions)[0]
    labels = [s.label for s in subtasks]
    captions = [s.instruction for s in subtasks] + [joint_cue(s.instruction) for s in subtasks]
    app = make_app(sessions, clock=lambda: T0)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        screen = await open_new_novice(app, pilot, "P11", condition="control")
        assert screen.state == "command" and not screen.session.semantic
        assert not screen.query_one("#tree").display
        await pilot.press("ctrl+r")
        await settle(app, pilot)
        assert [r["text"] for r in read_journal(sessions / "novice-P11")] == ["replay"]
        assert robot_lines(screen).count(screen.session.pending.question) == 1
        await answer(app, pilot, "replay")  # typed as a word: the whole task again
        assert [r["text"] for r in read_journal(sessions / "novice-P11")] == ["replay"] * 2
        await answer(app, pilot, "practice")
        await keyboard_attempt(app, pilot, screen)
        assert screen.session.tutoring.practice_attempts[-1].feedback in robot_lines(screen)
        on_screen = "\n".join(
            [*chat_lines(screen), *(str(w.content) for w in screen.query(Static))]
        )
        assert "into the task" in on_screen  # the feedback is shown...
        assert not any(re.search(rf"\b{re.escape(x)}\b", on_screen) for x in labels)
        assert "subtask" not in on_screen.lower()  # ...and nothing names a subtask
        assert not any(c and c in on_screen for c in captions), "a joint caption is shown"
        keys = footer_keys(screen)
        assert "ctrl+f" not in keys and "down" not in keys and "ctrl+r" in keys
        await pilot.press("ctrl+f")  # does nothing in this condition
        await settle(app, pilot)
        assert screen.session.total_replays == 2
        await pilot.press("f1")
        await pilot.pause()
        text = app.screen.plain()
        assert "subtask" not in text.lower() and "replay N" not in text
        assert "watch the whole task again" in text


@sync
async def test_retention_from_the_home_table_warns_about_the_gap_control_condition(sessions):
    """A finished control day 1 (made headless); 20 hours later its row offers the retention
    test, the dialog warns that the gap is below the minimum, and the test shows no label
    and no tree, cannot be cancelled, and records one performance."""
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
        # what the tutoring says, never a label; no tree, no playback
        assert screen.query_one("#tree").display is False
        assert not screen.query("#tab-tree").first().display
        everything = "\n".join(chat_lines(screen))
        assert not any(label in everything for label in labels)
        assert screen.state == "recording" and screen.last_playback.frames == 0
        assert "cancel attempt" not in footer_keys(screen).values()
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
async def test_dialogs_refuse_ids_with_control_characters_as_the_command_line_does(tmp_path):
    """Session names and participant ids typed in the app follow the command line's rules
    (the session name rule; the novice opener's participant rule): a paste holding control
    characters is not typed, and an id that holds them anyway is refused in the dialog with
    the command line's own message; nothing is made, nothing crashes."""
    from baxter_tutor.common.errors import SessionError
    from baxter_tutor.session.names import validate_session_name
    from baxter_tutor.session.opener import novice_session_name

    sessions = tmp_path / "sessions"
    app = make_app(sessions)
    async with app.run_test(size=SMALL) as pilot:
        await pilot.pause()
        dialog = await open_dialog(app, pilot, "e", NameDialog)
        field = dialog.query_one(Input)
        field.value = ""
        field.post_message(events.Paste("x\x1b]0;owned\x07"))
        await pilot.pause()
        assert field.value == "" and "\\x1b" in field.refused
        field.value = "bad\x1bname"
        await pilot.press("enter")
        await pilot.pause()
        assert app.screen is dialog
        with pytest.raises(SessionError) as cli:
            validate_session_name("bad\x1bname")
        assert shown(dialog, "#dialog-help") == str(cli.value)
        assert "\x1b" not in shown(dialog, "#dialog-help")
        await pilot.press("escape")
        await pilot.pause()
        dialog = await open_dialog(app, pilot, "n", NoviceDialog)
        dialog.query_one("#proficiency", Select).value = "3"
        for pid in ("P\x1b[2J", "P\u202e10", "P 01"):
            dialog.query_one("#participant", Input).value = pid
            await pilot.press("enter")
            await pilot.pause()
            assert app.screen is dialog
            with pytest.raises(SessionError) as cli:
                novice_session_name(pid)
            assert shown(dialog, "#dialog-help") == str(cli.value), pid
        assert app.is_running
    assert not sessions.exists() or not any(sessions.iterdir())


@sync
async def test_novice_dialog_without_expert_session_says_how_and_can_make_one(tmp_path):
    app = make_app(tmp_path / "sessions")
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        dialog = await open_dialog(app, pilot, "n", NoviceDialog)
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
        await answer(app, pilot, "4")  # typed, then Enter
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
    fresh_sessions, sdl_pads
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
        sessions_dir=fresh_sessions,
        start=("resume", "fresh"),
        realtime=True,
        playback_speed=500.0,
        fps=5.0,
        gamepad=True,
    )
    async with app.run_test(size=SIZE, message_hook=hook) as pilot:
        await pilot.pause()
        assert app.pad is not None
        screen = await open_fresh(app, pilot)
        await answer(app, pilot, "n")  # "no": the robot asks for a demonstration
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
        assert screen.recorder is None and screen.state == "review"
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
@pytest.fixture
def snap(snap_compare, request):
    """``snap_compare`` that refuses to pass while regenerating: with ``--snapshot-update``
    the SVG is written and the test then FAILS, so a regenerated snapshot is always looked
    at (``git diff``) and the suite run again without the flag before it counts."""

    def compare(*args, **kwargs) -> bool:
        ok = snap_compare(*args, **kwargs)
        if request.config.getoption("--snapshot-update", default=False):
            pytest.fail(
                "snapshot written (--snapshot-update): review it, then run the tests again "
                "without --snapshot-update",
                pytrace=False,
            )
        return ok

    return compare


async def _expert_mid_session(pilot) -> None:
    app = pilot.app
    await pilot.press("e")
    await pilot.pause()
    app.screen.query_one(Input).value = "snapshot"
    await pilot.press("enter")
    await settle(app, pilot)
    await answer(app, pilot, "y")
    await answer(app, pilot, "wave")
    await type_text(pilot, "lift")  # typed, not sent: the box shows it
    steady_cursor(app)


async def _novice_after_practice(pilot) -> None:
    """A new semantic day-1 session on a finished expert session, after the opening
    demonstration, one replay and a keyboard practice attempt (its feedback shown)."""
    app = pilot.app
    screen = await open_new_novice(app, pilot, "P01", proficiency="3")
    await pilot.press("up", "ctrl+r")
    await settle(app, pilot)
    await answer(app, pilot, "practice")
    await keyboard_attempt(app, pilot, screen, keys=("8", "8", "i"))
    steady_cursor(app)


def steady_cursor(app) -> None:
    """The answer box's cursor stops blinking, so a snapshot does not depend on when in
    the blink it was taken."""
    box = app.screen.query_one("#answer", AnswerBox)
    box.cursor_blink = False


@pytest.fixture
def in_tmp(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return Path("sessions")


def test_snapshot_home(snap, in_tmp):
    assert snap(make_app(in_tmp), terminal_size=SMALL)


def test_snapshot_expert_80x24(snap, in_tmp):
    assert snap(make_app(in_tmp), terminal_size=SMALL, run_before=_expert_mid_session)


def test_snapshot_expert_200x60(snap, in_tmp):
    assert snap(make_app(in_tmp), terminal_size=LARGE, run_before=_expert_mid_session)


def test_snapshot_novice_80x24(snap, in_tmp, oracle_expert):
    shutil.copytree(oracle_expert, in_tmp / oracle_expert.name)
    assert snap(make_app(in_tmp), terminal_size=SMALL, run_before=_novice_after_practice)


def test_snapshot_novice_200x60(snap, in_tmp, oracle_expert):
    shutil.copytree(oracle_expert, in_tmp / oracle_expert.name)
    assert snap(make_app(in_tmp), terminal_size=LARGE, run_before=_novice_after_practice)


# ------------------------------------------------------------------------------ cli
def test_no_terminal_runs_transcript_mode_and_says_so(tmp_path):
    """CliRunner's stdin is not a terminal: ``baxter-tutor`` alone runs the transcript."""
    from baxter_tutor.cli import main

    result = CliRunner().invoke(
        main, [], input="yes\n", env={"BAXTER_TUTOR_SESSIONS": str(tmp_path)}
    )
    assert "stdin is not a terminal" in result.stderr
    assert "transcript mode" in result.stderr
    # one answer, then the input ends: the session is saved and says how to go on
    assert "Baxter: Is the motion correct?" in result.stdout
    assert result.exit_code == 3, result.stderr
    assert "baxter-tutor resume" in result.stderr


@sync
async def test_the_app_loads_the_learning_kernels_once_its_first_question_is_shown(
    fresh_sessions, monkeypatch
):
    """After the first question is drawn the app loads DBA's compiled kernels in a thread,
    so that a second session in the same app learns at warm speed (docs/performance.md)."""
    from baxter_tutor.learning import dba

    monkeypatch.setattr(dba, "_JIT", None)
    app = make_app(fresh_sessions, start=("resume", "fresh"))
    async with app.run_test(size=SIZE) as pilot:
        await open_fresh(app, pilot)
        for _ in range(600):  # a thread: wait for it (at most 30 s)
            if dba._JIT is not None:
                break
            await asyncio.sleep(0.05)
        assert dba._JIT is not None
