"""The expert screen: the dialogue, the live semantic tree, the robot and its joints.

Answers are typed: while a question is asked the answer box has the focus, so every
printable key goes into it (``y``, ``n`` or ``u`` then Enter for yes / no / unimportant, or
a name, ``Part: name``, ``Part:`` or ``continue``: docs/dialogue.md). Commands are on keys
no word contains: ``ctrl+r`` replays the segment, ``ctrl+n`` moves to the next part (the
dialogue's own ``Part:`` answer), ``ctrl+z`` undoes the last answer, Escape stops a playback,
F1 (or ``?`` in the empty box) shows every key, ``ctrl+w`` goes home.

A demonstration is recorded from the first move of the arm (the keys of the Baxter SDK's
``joint_position_keyboard.py`` or the gamepad) until Enter; Escape cancels it and goes back
to the question, with nothing recorded. After Enter the recording is played back without its
still head and tail (the screen says how much was cut), and Enter keeps it, ``ctrl+r``
records it again, Escape cancels.
"""

from __future__ import annotations

from concurrent.futures import Future
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from rich.text import Text
from textual import events, work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.message import Message
from textual.screen import Screen
from textual.widgets import Header, Static

from baxter_tutor.robot.trajectory import Trajectory
from baxter_tutor.tui.chat_log import ChatLog
from baxter_tutor.tui.driver import ExpertDriver
from baxter_tutor.tui.feeding import Fed, Feeder
from baxter_tutor.tui.help import joint_key_help
from baxter_tutor.tui.joint_readout import JointReadout
from baxter_tutor.tui.layout import SESSION_KEYS, AnswerBox, KeyBar, SidePanels, side_panels
from baxter_tutor.tui.motion import Line, Motion, MotionDone, MotionRunner
from baxter_tutor.tui.recorder import Recorder, Trimmed, trim_still
from baxter_tutor.tui.tree_view import SemanticTree

JUDGEMENT_HINT = "type y, n, u or continue and Enter, or the motion's name"
LABEL_HINT = "type the motion's name (or Part: name) and Enter"
CONFIRM_HINT = "type y or n and Enter"
PART_HINT = "ctrl+n next part (or type {part}:) · ctrl+r replay · F1 keys"
RECORDING_HINT = "recording starts with your first move · Enter ends · Escape cancels"
REVIEW_HINT = "Enter keeps it · ctrl+r records again · Escape cancels (back to the question)"
#: What the typed answers mean (the help screen lists them).
TYPED_ANSWERS = [
    ("y / yes", "the motion is correct (then its name is asked)"),
    ("n / no", "it is not: show it (a demonstration is recorded)"),
    ("u / unimportant", "leave this segment out"),
    ("continue", "the same motion as the one before, continued"),
    ("a name", "the motion is correct and this is its name"),
    ("Part: name", "the name, in that part of the task (e.g. Please: wave)"),
    ("Part:", "the next names go to that part (ctrl+n: the next part)"),
    ("keep / redo / cancel", "after a demonstration (Enter alone keeps it)"),
]

#: Which actions each mode offers (the footer shows exactly these).
MODE_ACTIONS: dict[str, frozenset[str]] = {
    "asking": frozenset({"replay", "next_part", "undo"}),
    "playing": frozenset({"stop", "next_part", "undo"}),
    "recording": frozenset({"end_recording", "cancel_recording"}),
    "review": frozenset({"review_enter", "redo", "cancel_review"}),
    "finished": frozenset(),
    "loading": frozenset(),
    "error": frozenset(),
}
ALWAYS = frozenset({"go_home", "scroll_chat"})


class RecordingTick(Message):
    """The recording's duration so far (posted from the recorder's worker; coalesces)."""

    def __init__(self, seconds: float) -> None:
        super().__init__()
        self.seconds = seconds

    def can_replace(self, message: Message) -> bool:
        return isinstance(message, RecordingTick)


class SessionReady(Message):
    """The driver is built (learning done, or the saved session rebuilt)."""

    def __init__(self, driver: ExpertDriver | None, error: str | None = None) -> None:
        super().__init__()
        self.driver = driver
        self.error = error


@dataclass
class Review:
    """A finished recording waiting to be kept, redone or cancelled."""

    recording: Trajectory
    trimmed: Trimmed
    start_pose: np.ndarray


def effect_lines(
    screen: Any, effects: list[Any], *, ask_after: bool
) -> tuple[list[Motion], list[Line]]:
    """The motions of a list of effects, each carrying the chat lines said before it, and the
    lines after the last one (``ask_after`` False: those go with the last playback, so a
    question about a segment appears as it starts playing)."""
    motions: list[Motion] = []
    lines: list[Line] = []
    for effect in effects:
        kind = getattr(effect, "kind", "")
        if kind == "say":
            lines.append(("robot", effect.text))
        elif kind == "ask":
            if screen.ask_line(effect):
                lines.append(("robot", effect.question))
        elif kind == "note":
            lines.append(("note", effect.text))
        elif kind == "finished":
            lines.append(("note", effect.summary))
        elif kind in ("play", "return_to", "request_demonstration"):
            new = screen.motions_for(effect)
            if new:
                new[0].lines, lines = lines, []
            motions += new
        elif kind == "save":
            screen.saved()
    if lines and not ask_after:
        plays = [m for m in motions if m.kind == "play"]
        if plays:
            plays[-1].lines += lines
            lines = []
    return motions, lines


class ExpertScreen(SidePanels, Feeder, MotionRunner, Screen):
    """One expert session. ``create`` a new one named ``name`` or ``resume`` a saved one."""

    AUTO_FOCUS = None
    TYPED = TYPED_ANSWERS
    BINDINGS = [
        Binding("ctrl+r", "replay", "replay"),
        Binding("escape", "stop", "stop playback"),
        Binding("ctrl+n", "next_part", "next part"),
        Binding("ctrl+z", "undo", "undo"),
        Binding("enter", "end_recording", "end recording"),
        Binding("escape", "cancel_recording", "cancel"),
        Binding("enter", "review_enter", "keep", priority=True),
        Binding("ctrl+r", "redo", "record again"),
        Binding("escape", "cancel_review", "cancel"),
        *SESSION_KEYS,
    ]

    def __init__(
        self,
        name: str,
        *,
        resume: bool = False,
        driver: ExpertDriver | None = None,
        prepared: Future[Any] | None = None,
    ):
        super().__init__()
        self.prepared = prepared
        self.session_name = name
        self.resume = resume
        self.driver: ExpertDriver | None = driver
        self.recorder: Recorder | None = None
        self.review: Review | None = None
        self.demo_start: np.ndarray | None = None
        self.last_play: Any = None
        self.state = "loading"
        self.saves = 0
        self._last_ask = ""
        self._session_closed = False
        self._init_motion()
        self._init_feeder()

    # ------------------------------------------------------------------ layout
    def compose(self) -> ComposeResult:
        yield Header(show_clock=False)
        with Horizontal(id="body"):
            with Vertical(id="conversation"):
                chat = ChatLog(id="chat")
                chat.can_focus = False
                yield chat
                yield Static("", id="status")
                yield Static("", id="question")
                yield AnswerBox(placeholder="type your answer, Enter sends", id="answer")
            yield from side_panels(self.app.host, SemanticTree(id="tree"))  # type: ignore[attr-defined]
        yield KeyBar()

    def on_mount(self) -> None:
        self.sub_title = f"expert session {self.session_name}"
        self.query_one("#chat", ChatLog).note(
            f"opening saved session {self.session_name}…"
            if self.resume
            else f"learning from the demonstrations for {self.session_name}…"
        )
        self.query_one("#answer", AnswerBox).disabled = True
        self.query_one("#question", Static).update(
            Text(
                "Opening the saved session…"
                if self.resume
                else "Learning the motion from the demonstrations: the first question "
                "comes in a few seconds.",
                style="dim",
            )
        )
        self.query_one(JointReadout).show(self.app.host.positions())  # type: ignore[attr-defined]
        if self.driver is not None:
            self.post_message(SessionReady(self.driver))
        else:
            self._build_driver()

    @work(thread=True, exclusive=True, group="session", exit_on_error=False)
    def _build_driver(self) -> None:
        """Learning (or replaying the journal) runs here, off the UI loop."""
        app: Any = self.app
        try:
            if self.prepared is not None:  # being created since the app started
                driver = self.prepared.result()
            elif self.resume:
                driver = ExpertDriver.open(self.session_name, root=app.sessions_dir)
            else:
                driver = ExpertDriver.create(
                    self.session_name,
                    demos=app.demos,
                    task=app.session_task,
                    parts=app.session_parts,
                    root=app.sessions_dir,
                )
        except Exception as err:  # noqa: BLE001 - shown to the user, not a crash
            self.post_message(SessionReady(None, f"{type(err).__name__}: {err}"))
            return
        self.post_message(SessionReady(driver))

    def on_session_ready(self, message: SessionReady) -> None:
        message.stop()
        chat = self.query_one("#chat", ChatLog)
        if message.driver is None:
            self.state = "error"
            chat.note(f"could not open the session: {message.error}")
            self.query_one("#question", Static).update(
                Text(f"{message.error}\nctrl+w goes home.", style="red")
            )
            self.refresh_bindings()
            return
        if not self.is_attached or self._session_closed:  # left before it was ready: let go of it
            message.driver.close()
            return
        self.driver = message.driver
        self.app.opened_session(self.driver.name, "expert")  # type: ignore[attr-defined]
        if not self.driver.persisted:
            chat.note("the session layer is not available: this session is not saved")
        self.apply(self.driver.start())
        self.call_after_refresh(self.app.warm_learning)  # type: ignore[attr-defined]

    # ------------------------------------------------------------------ effects
    def ask_line(self, ask: Any) -> bool:
        """Whether an Ask goes into the chat (every question does on this screen)."""
        self._last_ask = ask.question
        return True

    def saved(self) -> None:
        self.saves += 1
        if self.driver is not None and self.driver.persisted:
            self.sub_title = f"expert session {self.session_name} · saved"

    def motions_for(self, effect: Any) -> list[Motion]:
        if effect.kind == "play":
            self.last_play = effect
            return [Motion("play", trajectory=effect.trajectory, caption=self._caption(effect))]
        if effect.kind == "return_to":
            return [Motion("goto", pose=effect.pose)]
        return self._record_motions(np.asarray(effect.start_pose, dtype=float))

    def apply(self, effects: list[Any]) -> None:
        """Carry out the dialogue's effects in order (UI thread); motions go to a worker and
        the lines said before each motion appear when it starts."""
        motions, rest = effect_lines(self, effects, ask_after=False)
        if rest:
            motions.append(Motion("say", lines=rest))
        self.run_motions(motions)
        self._show_state()

    def _record_motions(self, start_pose: np.ndarray) -> list[Motion]:
        app: Any = self.app
        self.demo_start = start_pose
        self.recorder = Recorder(
            app.host,
            realtime=bool(app.realtime),
            on_tick=self._recording_tick,
            on_pause=self._recording_paused,
            fps=float(app.fps),
            pad=app.pad_velocities if app.pad is not None else None,
            start_on_motion=True,
        )
        return [
            Motion("goto", pose=start_pose),
            Motion("record", recorder=self.recorder, caption="● recording your demonstration"),
        ]

    def _caption(self, play: Any) -> str:
        if self.driver is None:
            return ""
        seg = play.segment_index
        if play.label:
            head = f"▶ {play.label}"
        elif seg is not None:
            head = f"▶ segment {seg}"
        else:
            head = "▶ motion"
        desc = self.driver.segment_description(seg)
        span = f"{play.start:.2f}–{play.end:.2f} s"
        return f"{head}  ({span})" + (f"\n{desc}" if desc else "")

    # ------------------------------------------------------------------ modes
    @property
    def mode(self) -> str:
        """``loading``, ``error``, ``recording``, ``review``, ``finished``, ``playing`` (a
        question is asked while the robot moves) or ``asking``."""
        if self.driver is None:
            return "error" if self.state == "error" else "loading"
        if self.recorder is not None:
            return "recording"
        if self.review is not None:
            return "review"
        if self.driver.finished:
            return "finished"
        return "playing" if self.playing else "asking"

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        """The footer shows the keys of the mode (and ctrl+t only in the narrow layout)."""
        if action == "next_panel":
            return self.narrow
        if action in ALWAYS or action not in _SCREEN_ACTIONS:
            return True
        return action in MODE_ACTIONS.get(self.mode, frozenset())

    def batch_finished(self) -> None:
        self._show_state()

    def _status_text(self) -> Text:
        driver = self.driver
        text = Text()
        if driver is None:
            return text
        if self.recorder is not None:
            text.append("● REC waiting for your first move", style="bold red")
            return text
        if driver.finished:
            return text
        text.append("part ", style="dim")
        text.append(driver.current_part, style="bold")
        seg = getattr(driver.dialogue, "current_segment", None)
        if seg is not None:
            text.append(f" · segment {seg.index} ({driver.n_segments} in all)", style="dim")
        continues = getattr(driver.dialogue, "continues", None)
        if continues and driver.pending is not None and driver.pending.awaiting == "judgement":
            text.append(f" · continue joins '{continues}'", style="dim")
        return text

    def _show_state(self) -> None:
        question = self.query_one("#question", Static)
        answer = self.query_one("#answer", AnswerBox)
        driver = self.driver
        if driver is None:
            return
        pending = driver.pending
        tree = self.query_one(SemanticTree)
        if driver.finished:
            tree.show_hierarchy(driver.hierarchy, None)
        else:
            tree.show_hierarchy(driver.hierarchy, driver.current_index, pending=True)
        mode = self.mode
        if mode == "recording":
            self.state = "recording"
        elif mode == "review":
            self.state = "review"
        elif driver.finished:
            self.state = "finished"
        elif pending is not None:
            self.state = str(pending.awaiting)
        else:
            self.state = "waiting"
        self.query_one("#status", Static).update(self._status_text())
        q = Text()
        if mode == "recording":
            # the dialogue's own question (its phrases module words it), not a copy of it
            asked = pending.question if pending is not None else self._last_ask
            q.append(asked, style="bold")
            q.append(f"\n{joint_key_help()}", style="dim")
            q.append(f"\n{RECORDING_HINT}", style="dim")
        elif mode == "review":
            assert self.review is not None
            t = self.review.trimmed
            if t.trajectory is None:
                q.append("Nothing was recorded: the arm did not move.", style="bold")
                q.append("\nctrl+r records again · Escape cancels", style="dim")
            else:
                q.append(f"Keep this demonstration ({t.trajectory.duration:.1f} s)?", style="bold")
                q.append(f"\n{t.describe()}", style="yellow")
                q.append(f"\n{REVIEW_HINT}", style="dim")
        elif mode == "finished":
            q.append(f"Session finished and saved as {self.session_name}.", style="bold green")
            q.append("\nctrl+w goes home · ctrl+q quits", style="dim")
        elif pending is not None:
            hint = {"judgement": JUDGEMENT_HINT, "confirmation": CONFIRM_HINT}.get(
                str(pending.awaiting), LABEL_HINT
            )
            q.append(pending.question, style="bold")
            q.append(f"\n{hint}", style="dim")
            parts = driver.parts
            now = parts.index(driver.current_part) if driver.current_part in parts else -1
            hint = PART_HINT.format(part=parts[(now + 1) % len(parts)] if parts else "Part")
            q.append(f"\n{hint}" + (" · Escape stops" if self.playing else ""), style="dim")
        question.update(q)
        typing = mode in ("asking", "playing", "review")
        answer.disabled = not typing
        if typing:
            answer.focus()
        elif self.focused is answer:
            self.set_focus(None)
        self._refresh_footer()

    # ------------------------------------------------------------------ recording
    def _recording_tick(self, q: Any, limited: tuple[str, ...], seconds: float) -> None:
        """From the recorder's worker: refresh view and readout, post the duration."""
        view, readout = self._panel_parts()
        view.render_now()
        readout.push(q, limited)
        self.post_message(RecordingTick(seconds))

    def _recording_paused(self, paused: bool) -> None:
        """From the recorder's worker: the gamepad went away (or came back)."""
        text = (
            "gamepad unplugged: the recording is paused, nothing is lost; plug it back in, "
            "use the keys, or press Enter to end"
            if paused
            else "gamepad back: recording again"
        )
        self.app.call_from_thread(self._note, text)

    def _note(self, text: str) -> None:
        self.query_one("#chat", ChatLog).note(text)

    def on_recording_tick(self, message: RecordingTick) -> None:
        message.stop()
        if self.recorder is not None:
            self.query_one("#status", Static).update(
                Text(f"● REC {message.seconds:4.1f} s   (Enter ends)", style="bold red")
            )

    def on_key(self, event: events.Key) -> None:
        """While recording, the joint keys drive the arm (other keys go to the bindings)."""
        if self.recorder is None or event.key in ("enter", "escape"):
            return
        key = event.character if event.character and event.character.isprintable() else event.key
        if self.recorder.press(key):
            event.stop()
            event.prevent_default()

    def action_end_recording(self) -> None:
        if self.recorder is not None:
            self.recorder.stop()

    def motion_done(self, message: MotionDone) -> None:
        motion = message.motion
        if message.stopped:
            self._note(message.stopped)
        if motion.kind != "record" or motion.recorder is not self.recorder:
            return
        self.recorder = None
        traj = message.result
        if traj is None:
            self._show_state()
            return
        trimmed = trim_still(traj)
        start = self.demo_start if self.demo_start is not None else traj.positions[0]
        self.review = Review(traj, trimmed, start)
        if trimmed.trajectory is None:
            self._note("nothing was recorded: the arm did not move")
            self._show_state()
            return
        cut = trimmed.trajectory
        self._note(
            f"demonstration recorded: {traj.duration:.2f} s; {trimmed.describe()}; "
            f"previewing the {cut.duration:.2f} s that remain"
        )
        self.run_motions(
            [
                Motion("goto", pose=cut.positions[0]),
                Motion(
                    "play",
                    trajectory=cut,
                    caption=f"▶ preview: your demonstration, {cut.duration:.1f} s "
                    f"({trimmed.describe()})",
                ),
            ]
        )
        self._show_state()

    # ------------------------------------------------------------------ review
    def action_review_enter(self) -> None:
        """Enter after a demonstration: the typed word (keep, redo, cancel; none keeps)."""
        box = self.query_one("#answer", AnswerBox)
        word = box.value.strip().lower()
        box.value = ""
        if word in ("", "keep", "k", "y", "yes"):
            self._keep()
        elif word in ("redo", "r", "again"):
            self.action_redo()
        elif word in ("cancel", "c", "no", "n"):
            self.action_cancel_review()
        else:
            self.notify(f"{word!r}: type keep, redo or cancel (Enter alone keeps)", timeout=5)

    def _keep(self) -> None:
        review = self.review
        if review is None or self.driver is None:
            return
        if review.trimmed.trajectory is None:
            self.notify("nothing to keep: ctrl+r records again, Escape cancels", timeout=5)
            return
        self.review = None
        self.cancel_motions()
        self._note("demonstration kept")
        self.feed(self.driver.demonstration, review.trimmed.trajectory, what="demonstration")
        self._show_state()

    def action_redo(self) -> None:
        if self.review is None:
            return
        start = self.review.start_pose
        self.review = None
        self.cancel_motions()
        self._note("recording the demonstration again")
        self.run_motions(self._record_motions(start))
        self._show_state()

    def _cancel_demonstration(self) -> None:
        """Back to the question, nothing recorded: the "no" that asked for it is undone."""
        if self.driver is None:
            return
        self.review = None
        self.cancel_motions()  # first, so the abandoned recording is never delivered
        if self.recorder is not None:
            recorder, self.recorder = self.recorder, None
            recorder.stop()
        self._note("demonstration cancelled: nothing was recorded")
        self.feed(self.driver.undo, what="cancel")
        self._show_state()

    def action_cancel_recording(self) -> None:
        self._cancel_demonstration()

    def action_cancel_review(self) -> None:
        self._cancel_demonstration()

    # ------------------------------------------------------------------ answering
    def fed(self, message: Fed) -> None:
        if message.error is not None:
            self._note(f"not accepted: {message.error}")
            if message.what == "demonstration" and self.demo_start is not None:
                self.run_motions(self._record_motions(self.demo_start))  # asked for again
            self._show_state()
            return
        self.apply(message.effects)

    def _answer(self, text: str) -> None:
        driver = self.driver
        if driver is None or driver.finished:
            return
        self.query_one("#chat", ChatLog).expert(text)
        self.feed(driver.answer, text, what="answer")

    def on_input_submitted(self, event: AnswerBox.Submitted) -> None:
        event.stop()
        text = event.value
        event.input.value = ""
        if self.mode == "review":
            event.input.value = text
            self.action_review_enter()
            return
        if self.mode not in ("asking", "playing"):
            return
        if not text.strip():
            self.notify("type an answer first: y, n, u or the motion's name", timeout=4)
            return
        self._answer(text)

    def action_next_part(self) -> None:
        """ctrl+n: move to the part after the current one (cycling), with the dialogue's
        own answer ``Part:`` (journalled like any answer, undone by ctrl+z)."""
        driver = self.driver
        if driver is None or not driver.parts or self.mode not in ("asking", "playing"):
            return
        parts = driver.parts
        now = driver.current_part
        k = parts.index(now) if now in parts else -1
        self._answer(f"{parts[(k + 1) % len(parts)]}:")

    def action_replay(self) -> None:
        if self.last_play is not None and self.mode == "asking":
            self.run_motions(
                [
                    Motion(
                        "play",
                        trajectory=self.last_play.trajectory,
                        caption=self._caption(self.last_play),
                    )
                ]
            )
            self._show_state()

    def action_stop(self) -> None:
        """Escape while the robot plays: stop it where it is (the question stays)."""
        if self.mode == "playing":
            self.cancel_motions()
            self._note("playback stopped")
            self._show_state()

    def action_undo(self) -> None:
        if self.driver is None or self.mode not in ("asking", "playing"):
            return
        self.cancel_motions()
        self.feed(self.driver.undo, what="undo")

    def action_scroll_chat(self, direction: int) -> None:
        chat = self.query_one("#chat", ChatLog)
        (chat.scroll_page_down if direction > 0 else chat.scroll_page_up)()

    def action_go_home(self) -> None:
        self.close_session()
        self.app.go_home()  # type: ignore[attr-defined]

    def close_session(self) -> None:
        """Stop the arm and release the session's lock (after an input being written)."""
        if self._session_closed:
            return
        self._session_closed = True
        if self.recorder is not None:
            self.recorder.stop()
        self.cancel_motions(flush=False)
        if self.driver is not None:
            self.close_when_idle(self.driver.close)

    def on_unmount(self) -> None:
        """Leaving the screen (or the app): stop the arm and release the session's lock."""
        self.close_session()

    @property
    def sessions_path(self) -> Path | None:
        return getattr(self.app, "sessions_dir", None)


_SCREEN_ACTIONS = frozenset().union(*MODE_ACTIONS.values())
