"""The expert screen: the dialogue, the live semantic tree, the robot and its joints.

Keys: ``y`` / ``n`` / ``u`` answer "Is the motion correct?" (yes, no, unimportant); a label
(or any answer) is typed into the input and sent with Enter; ``l`` jumps to the input;
``r`` replays the segment under discussion; ``ctrl+z`` undoes the last answer; ``escape``
leaves the input. During a demonstration the keys of the Baxter SDK's
``joint_position_keyboard.py`` drive the left arm and Enter ends the recording.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from rich.text import Text
from textual import events, work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.message import Message
from textual.screen import Screen
from textual.widgets import Footer, Header, Input, Static

from baxter_tutor.tui.chat_log import ChatLog
from baxter_tutor.tui.driver import ExpertDriver
from baxter_tutor.tui.joint_readout import JointReadout
from baxter_tutor.tui.motion import Motion, MotionDone, MotionRunner
from baxter_tutor.tui.recorder import Recorder
from baxter_tutor.tui.robot_view import RobotPanel
from baxter_tutor.tui.tree_view import SemanticTree

KEY_HELP = "9/6 s0 · 8/7 s1 · o/y e0 · i/u e1 · l/h w0 · k/j w1 · ./n w2 · Enter ends"
JUDGEMENT_HELP = "y yes · n no · u unimportant · or type a label and press Enter"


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


class ExpertScreen(MotionRunner, Screen):
    """One expert session. ``create`` a new one named ``name`` or ``resume`` a saved one."""

    BINDINGS = [
        Binding("y", "judge('yes')", "yes"),
        Binding("n", "judge('no')", "no"),
        Binding("u", "judge('unimportant')", "unimportant"),
        Binding("l", "focus_input", "label"),
        Binding("r", "replay", "replay"),
        Binding("ctrl+z", "undo", "undo"),
        Binding("escape", "leave_input", "leave input", show=False),
        Binding("ctrl+w", "go_home", "home"),
    ]

    def __init__(self, name: str, *, resume: bool = False, driver: ExpertDriver | None = None):
        super().__init__()
        self.session_name = name
        self.resume = resume
        self.driver: ExpertDriver | None = driver
        self.recorder: Recorder | None = None
        self.last_play: Any = None
        self.state = "loading"
        self.saves = 0
        self._init_motion()

    # ------------------------------------------------------------------ layout
    def compose(self) -> ComposeResult:
        yield Header(show_clock=False)
        with Horizontal(id="expert-body"):
            with Vertical(id="conversation"):
                yield ChatLog(id="chat")
                yield Static("", id="question")
                yield Static("", id="recording")
                yield Input(placeholder="type a label or an answer, Enter sends", id="answer")
            yield SemanticTree(id="tree")
            with Vertical(id="robot-side"):
                yield RobotPanel(self.app.host, id="robot")  # type: ignore[attr-defined]
                yield JointReadout(id="joints")
        yield Footer()

    def on_mount(self) -> None:
        self.sub_title = f"expert session {self.session_name}"
        self.query_one("#chat", ChatLog).note(
            f"opening saved session {self.session_name}…"
            if self.resume
            else f"learning from the demonstrations for {self.session_name}…"
        )
        self.query_one("#question", Static).update("")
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
            if self.resume:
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
            self.query_one("#question", Static).update(Text(message.error or "", style="red"))
            return
        self.driver = message.driver
        if not self.driver.persisted:
            chat.note("the session layer is not available: this session is not saved")
        self.apply(self.driver.start())

    # ------------------------------------------------------------------ effects
    def apply(self, effects: list[Any]) -> None:
        """Carry out the dialogue's effects in order (UI thread); motions go to a worker."""
        chat = self.query_one("#chat", ChatLog)
        motions: list[Motion] = []
        for effect in effects:
            kind = getattr(effect, "kind", "")
            if kind == "say":
                chat.robot(effect.text)
            elif kind == "ask":
                chat.robot(effect.question)
            elif kind == "note":
                chat.note(effect.text)
            elif kind == "play":
                self.last_play = effect
                motions.append(
                    Motion("play", trajectory=effect.trajectory, caption=self._caption(effect))
                )
            elif kind == "return_to":
                motions.append(Motion("goto", pose=effect.pose))
            elif kind == "request_demonstration":
                self.recorder = Recorder(
                    self.app.host,  # type: ignore[attr-defined]
                    realtime=bool(self.app.realtime),  # type: ignore[attr-defined]
                    on_tick=self._recording_tick,
                    on_pause=self._recording_paused,
                    fps=float(self.app.fps),  # type: ignore[attr-defined]
                    pad=self.app.pad_velocities if self.app.pad is not None else None,  # type: ignore[attr-defined]
                )
                motions.append(Motion("goto", pose=effect.start_pose))
                motions.append(
                    Motion(
                        "record",
                        recorder=self.recorder,
                        caption=f"recording segment {effect.segment_index}",
                    )
                )
            elif kind == "save":
                self.saves += 1
                if self.driver is not None and self.driver.persisted:
                    self.sub_title = f"expert session {self.session_name} · saved"
            elif kind == "finished":
                chat.note(effect.summary)
        self.run_motions(motions)
        self._show_state()

    def _caption(self, play: Any) -> str:
        if self.driver is None:
            return ""
        seg = play.segment_index
        if play.label:
            head = f"▶ {play.label}"
        elif seg is not None:
            head = f"▶ segment {seg} of {self.driver.n_segments}"
        else:
            head = "▶ motion"
        desc = self.driver.segment_description(seg)
        span = f"{play.start:.2f}–{play.end:.2f} s"
        return f"{head}  ({span})" + (f"\n{desc}" if desc else "")

    def _show_state(self) -> None:
        question = self.query_one("#question", Static)
        answer = self.query_one("#answer", Input)
        tree = self.query_one(SemanticTree)
        rec = self.query_one("#recording", Static)
        driver = self.driver
        if driver is None:
            return
        pending = driver.pending
        if self.recorder is not None:
            self.state = "recording"
        elif driver.finished:
            self.state = "finished"
        elif pending is not None:
            self.state = pending.awaiting
        else:
            self.state = "waiting"
        if driver.finished:
            tree.show_hierarchy(driver.hierarchy, None)
        else:
            tree.show_hierarchy(driver.hierarchy, driver.current_index, pending=True)
        if self.state == "recording":
            q = Text()
            q.append("Please show me the demonstration?", style="bold")
            q.append(f"\n{KEY_HELP}", style="dim")
            question.update(q)
            rec.update(Text("● REC  0.0 s", style="bold red"))
            answer.disabled = True
            self.set_focus(None)
        elif self.state == "finished":
            question.update(Text("Session finished. ctrl+w goes home.", style="bold green"))
            rec.update("")
            answer.disabled = True
            self.set_focus(None)
        elif pending is not None:
            hint = JUDGEMENT_HELP if pending.awaiting == "judgement" else "type the name, Enter"
            q = Text()
            q.append(pending.question, style="bold")
            q.append(f"\n{hint}", style="dim")
            question.update(q)
            rec.update("")
            answer.disabled = False
            if pending.awaiting == "label":
                answer.focus()
            else:
                self.query_one("#chat", ChatLog).focus()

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
            self.query_one("#recording", Static).update(
                Text(f"● REC {message.seconds:4.1f} s   (Enter ends)", style="bold red")
            )

    def on_key(self, event: events.Key) -> None:
        if self.recorder is None:
            return
        if event.key == "enter":
            event.stop()
            event.prevent_default()
            self.recorder.stop()
            return
        key = event.character if event.character and event.character.isprintable() else event.key
        if self.recorder.press(key):
            event.stop()
            event.prevent_default()

    def on_motion_done(self, message: MotionDone) -> None:
        message.stop()
        motion = message.motion
        chat = self.query_one("#chat", ChatLog)
        if message.stopped:
            chat.note(message.stopped)
        if motion.kind == "record" and message.result is not None and self.driver is not None:
            traj = message.result
            self.recorder = None
            self.query_one("#recording", Static).update("")
            chat.note(f"demonstration recorded: {traj.duration:.2f} s, {traj.n_steps} samples")
            self._feed(self.driver.demonstration, traj)

    # ------------------------------------------------------------------ answering
    def _feed(self, call: Any, *args: Any) -> None:
        """Give the session an input; a refused input is shown, never a crash."""
        from baxter_tutor.common.errors import BaxterTutorError

        try:
            effects = call(*args)
        except BaxterTutorError as err:
            self.query_one("#chat", ChatLog).note(f"not accepted: {err}")
            self._show_state()
            return
        self.apply(effects)

    def _answer(self, text: str) -> None:
        if self.driver is None or self.recorder is not None or self.driver.finished:
            return
        self.query_one("#chat", ChatLog).expert(text)
        self._feed(self.driver.answer, text)

    def action_judge(self, word: str) -> None:
        pending = self.driver.pending if self.driver is not None else None
        if pending is None or pending.awaiting != "judgement":
            self.notify("there is no yes/no question now", severity="warning")
            return
        self._answer(word)

    def on_input_submitted(self, event: Input.Submitted) -> None:
        event.stop()
        text = event.value
        event.input.value = ""
        if not text.strip():
            self.notify("type an answer first", severity="warning")
            return
        self._answer(text)

    def action_focus_input(self) -> None:
        answer = self.query_one("#answer", Input)
        if not answer.disabled:
            answer.focus()

    def action_leave_input(self) -> None:
        self.query_one("#chat", ChatLog).focus()

    def action_replay(self) -> None:
        if self.last_play is not None and self.recorder is None:
            self.run_motions(
                [
                    Motion(
                        "play",
                        trajectory=self.last_play.trajectory,
                        caption=self._caption(self.last_play),
                    )
                ]
            )

    def action_undo(self) -> None:
        if self.driver is None or self.recorder is not None:
            return
        self._feed(self.driver.undo)

    def action_go_home(self) -> None:
        self.app.pop_screen()

    def on_unmount(self) -> None:
        """Leaving the screen (or the app): stop the arm and release the session's lock."""
        if self.recorder is not None:
            self.recorder.stop()
        self.cancel_motions()
        if self.driver is not None:
            self.driver.close()

    @property
    def sessions_path(self) -> Path | None:
        return getattr(self.app, "sessions_dir", None)
