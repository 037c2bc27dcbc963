"""The novice screen: the robot shows each subtask, the novice tries it.

Semantic condition: the subtask's label is highlighted in the tree beside the playback.
Control condition: only which joints to move is shown. ``space`` plays the next subtask,
``r`` replays the current one (every replay is counted), ``left``/``right`` choose a
subtask, ``a`` starts the novice's own attempt (keyboard mapping or gamepad; Enter ends it).
Scoring and the study protocol come with the tutoring issue; this screen gives the frame.
"""

from __future__ import annotations

from typing import Any

from rich.text import Text
from textual import events
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import Screen
from textual.widgets import Footer, Header, Static

from baxter_tutor.tui.chat_log import ChatLog
from baxter_tutor.tui.driver import NoviceDriver
from baxter_tutor.tui.expert import KEY_HELP, RecordingTick
from baxter_tutor.tui.joint_readout import JointReadout
from baxter_tutor.tui.motion import Motion, MotionDone, MotionRunner
from baxter_tutor.tui.recorder import Recorder
from baxter_tutor.tui.robot_view import RobotPanel
from baxter_tutor.tui.tree_view import SemanticTree, TreeItem


def novice_tree(driver: NoviceDriver) -> TreeItem:
    """Task -> parts -> subtask labels, for the semantic condition's tree."""
    root = TreeItem(key="task", kind="task", text=driver.task)
    parts: dict[str, TreeItem] = {}
    for sub in driver.subtasks:
        part = parts.get(sub.part)
        if part is None:
            part = TreeItem(key=f"part:{sub.part}", kind="part", text=sub.part)
            parts[sub.part] = part
            root.children.append(part)
        part.children.append(
            TreeItem(
                key=f"sub:{sub.index}",
                kind="motion",
                text=sub.label,
                segment_index=sub.index,
                label=sub.label,
            )
        )
    return root


class NoviceScreen(MotionRunner, Screen):
    """Day-1 teaching frame for one novice (``driver``)."""

    BINDINGS = [
        Binding("space", "next", "play next", priority=True),
        Binding("r", "replay", "replay", priority=True),
        Binding("left", "select(-1)", "previous", priority=True),
        Binding("right", "select(1)", "next subtask", priority=True),
        Binding("a", "attempt", "my attempt", priority=True),
        Binding("ctrl+w", "go_home", "home"),
    ]

    def __init__(self, driver: NoviceDriver) -> None:
        super().__init__()
        self.driver = driver
        self.current = -1
        self.recorder: Recorder | None = None
        self._init_motion()

    def compose(self) -> ComposeResult:
        yield Header(show_clock=False)
        with Horizontal(id="novice-body"):
            with Vertical(id="novice-guide"):
                if self.driver.semantic:
                    yield SemanticTree(id="tree")
                else:
                    yield Static("", id="instructions")
                yield ChatLog(id="chat")
            with Vertical(id="robot-side"):
                yield RobotPanel(self.app.host, id="robot")  # type: ignore[attr-defined]
                yield JointReadout(id="joints")
        yield Static("", id="novice-status")
        yield Footer()

    def on_mount(self) -> None:
        self.sub_title = f"novice {self.driver.participant} · {self.driver.condition} condition"
        self.query_one(JointReadout).show(self.app.host.positions())  # type: ignore[attr-defined]
        chat = self.query_one("#chat", ChatLog)
        chat.robot(f'I will show you "{self.driver.task}" one part at a time.')
        chat.note("space: watch the next subtask · r: see it again · a: try it yourself")
        self._refresh_guide()

    # ------------------------------------------------------------------ guide
    def _refresh_guide(self) -> None:
        if self.driver.semantic:
            tree = self.query_one(SemanticTree)
            tree.show_items(novice_tree(self.driver), self.current if self.current >= 0 else None)
        else:
            text = Text()
            for sub in self.driver.subtasks:
                style = "reverse bold" if sub.index == self.current else ""
                text.append(f"{sub.index + 1}. move {sub.instruction}\n", style=style)
            self.query_one("#instructions", Static).update(text)
        n = len(self.driver.subtasks)
        shown = f"subtask {self.current + 1} of {n}" if self.current >= 0 else f"{n} subtasks"
        status = f"{shown} · replays asked: {self.driver.total_replays}"
        status += f" · attempts: {len(self.driver.attempts)}"
        if self.recorder is not None:
            status = f"● REC   {KEY_HELP}"
        self.query_one("#novice-status", Static).update(status)

    def _show(self, index: int, replay: bool) -> None:
        if self.recorder is not None or not self.driver.subtasks:
            return
        index = max(0, min(index, len(self.driver.subtasks) - 1))
        sub = self.driver.replay(index) if replay else self.driver.subtasks[index]
        self.current = index
        chat = self.query_one("#chat", ChatLog)
        caption = self.driver.caption(index)
        chat.robot(f"Watch: {caption}" + (" (again)" if replay else ""))
        start = sub.trajectory.positions[0]
        self.run_motions(
            [
                Motion("goto", pose=start),
                Motion("play", trajectory=sub.trajectory, caption=f"▶ {caption}"),
            ]
        )
        self._refresh_guide()

    def action_next(self) -> None:
        self._show(self.current + 1, replay=False)

    def action_replay(self) -> None:
        if self.current >= 0:
            self._show(self.current, replay=True)

    def action_select(self, step: int) -> None:
        if self.recorder is None and self.driver.subtasks:
            self.current = max(0, min(self.current + step, len(self.driver.subtasks) - 1))
            self._refresh_guide()

    # ------------------------------------------------------------------ attempt
    def action_attempt(self) -> None:
        if self.recorder is not None or not self.driver.subtasks:
            return
        app: Any = self.app
        self.recorder = Recorder(
            app.host,
            realtime=bool(app.realtime),
            on_tick=self._tick,
            pad=app.pad_velocities if app.pad is not None else None,
        )
        start = self.driver.subtasks[0].trajectory.positions[0]
        self.query_one("#chat", ChatLog).robot("Your turn: show me the whole motion.")
        self.run_motions(
            [
                Motion("goto", pose=start),
                Motion("record", recorder=self.recorder, caption="your attempt"),
            ]
        )
        self._refresh_guide()

    def _tick(self, q: Any, limited: tuple[str, ...], seconds: float) -> None:
        view, readout = self._panel_parts()
        view.render_now()
        readout.push(q, limited)
        self.post_message(RecordingTick(seconds))

    def on_recording_tick(self, message: RecordingTick) -> None:
        message.stop()
        if self.recorder is not None:
            self.query_one("#novice-status", Static).update(
                Text(f"● REC {message.seconds:4.1f} s   {KEY_HELP}", style="bold red")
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
        if message.motion.kind == "record" and message.result is not None:
            self.recorder = None
            line = self.driver.record_attempt(message.result)
            self.query_one("#chat", ChatLog).note(line)
            self._refresh_guide()

    def action_go_home(self) -> None:
        if self.recorder is not None:
            self.recorder.stop()
        self.cancel_motions()
        self.app.pop_screen()
