"""The novice screen: a real novice session (``baxter_tutor.session.novice.NoviceSession``).

The session's effects drive the screen, as the expert dialogue's drive the expert screen:
``Say`` and ``Ask`` become chat lines (the question also fills the question panel), each
``Play`` becomes a playback whose ``Say`` line is its caption beside the robot view, while
the subtask being played is highlighted in the tree (semantic condition) or in the list of
joint instructions (control condition); ``RequestDemonstration`` starts a recording of the
novice's attempt (keyboard mapping or gamepad); ``Finished`` shows the result.

Keys (day 1): ``left``/``right`` choose a subtask, ``r`` replays it (journalled and counted
by the session), ``p`` starts a practice attempt, ``f`` replays the subtask the last feedback
named, ``g`` starts the final, recorded performance, ``c`` goes to the command input (any
command of docs/tutoring.md: ``replay 3``, ``replay all``, ``help``...), ``1``-``5`` answer
the proficiency question when the robot asks it. During an attempt the keys of the Baxter
SDK's ``joint_position_keyboard.py`` (or the gamepad) drive the left arm; Enter ends it,
Escape cancels it. Retention: the instructions only, one performance.

Nothing slow runs on the UI loop: opening or creating the session (which may replay and
re-score a journal), playback, recording and scoring are thread workers.
"""

from __future__ import annotations

import threading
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
from baxter_tutor.tui.expert import KEY_HELP, RecordingTick
from baxter_tutor.tui.joint_readout import JointReadout
from baxter_tutor.tui.motion import Motion, MotionDone, MotionRunner, MotionStarted
from baxter_tutor.tui.recorder import Recorder
from baxter_tutor.tui.robot_view import RobotPanel
from baxter_tutor.tui.tree_view import SemanticTree, TreeItem

COMMAND_HELP = (
    "←/→ choose a subtask · r replay it · f replay the one the feedback named · "
    "p practice · g perform (recorded) · c type a command"
)
RATING_HELP = "press 1 to 5 (1: never used one, 5: very well)"
RETENTION_HIDDEN = frozenset(
    {"replay", "replay_named", "practice", "perform", "select", "focus_command"}
)
PHASE_TEXT = {"day1": "day 1", "retention": "retention test"}


def novice_tree(session: Any, counts: dict[int, int] | None = None) -> TreeItem:
    """Task -> parts -> subtask labels (the semantic condition's tree), with each subtask's
    replay count (``↻2``) once it has been replayed."""
    root = TreeItem(key="task", kind="task", text=str(session.task))
    parts: dict[str, TreeItem] = {}
    for sub in session.subtasks:
        part = parts.get(sub.part)
        if part is None:
            part = TreeItem(key=f"part:{sub.part}", kind="part", text=sub.part)
            parts[sub.part] = part
            root.children.append(part)
        n = (counts or {}).get(sub.index, 0)
        part.children.append(
            TreeItem(
                key=f"sub:{sub.index}",
                kind="motion",
                text=f"{sub.label}" + (f"  ↻{n}" if n else ""),
                segment_index=sub.index,
                label=sub.label,
            )
        )
    return root


def instruction_lines(session: Any, current: int | None, counts: dict[int, int]) -> Text:
    """The control condition's guide: the joints to move, subtask by subtask (no labels)."""
    text = Text()
    for sub in session.subtasks:
        n = counts.get(sub.index, 0)
        line = f"{sub.number}. {sub.caption('control')}" + (f"  ↻{n}" if n else "")
        text.append(line + "\n", style="reverse bold" if sub.index == current else "")
    return text


class NoviceReady(Message):
    """The session is open (created, reopened or the retention test made), or failed."""

    def __init__(self, session: Any, error: str | None = None, notes: list[str] | None = None):
        super().__init__()
        self.session = session
        self.error = error
        self.notes = notes or []


class AttemptScored(Message):
    """The recorded attempt was journalled and scored: the session's effects, or the reason
    it was refused."""

    def __init__(self, effects: list[Any], error: str | None = None) -> None:
        super().__init__()
        self.effects = effects
        self.error = error


class NoviceScreen(MotionRunner, Screen):
    """One novice session named ``name``.

    ``mode``: ``"open"`` a saved session; ``"create"`` a new day-1 session with ``options``
    (``expert``, ``participant``, ``condition``, ``proficiency``; ``expert`` ``"+oracle"``
    first makes a finished expert session with the simulated expert); ``"retention"`` the
    retention test of ``options["participant"]`` (``options["day1"]`` the day-1 session).
    ``session`` hands in an open ``NoviceSession`` directly.
    """

    AUTO_FOCUS = None
    BINDINGS = [
        Binding("r", "replay", "replay"),
        Binding("left", "select(-1)", "previous"),
        Binding("right", "select(1)", "next"),
        Binding("up", "select(-1)", "previous", show=False),
        Binding("down", "select(1)", "next", show=False),
        Binding("f", "replay_named", "replay named"),
        Binding("p", "practice", "practice"),
        Binding("g", "perform", "perform"),
        Binding("c", "focus_command", "command"),
        Binding("escape", "escape", "cancel", show=False),
        Binding("ctrl+w", "go_home", "home"),
    ]

    def __init__(
        self,
        name: str,
        *,
        mode: str = "open",
        options: dict[str, Any] | None = None,
        session: Any = None,
    ) -> None:
        super().__init__()
        self.session_name = name
        self.mode = mode
        self.options = dict(options or {})
        self.session: Any = session
        self.current = -1
        self.recorder: Recorder | None = None
        self.attempt_kind = ""
        self.scoring = False
        self.state = "loading"
        self.feedback = ""
        self.saves = 0
        self._close_lock = threading.Lock()
        self._closing = False
        self._init_motion()

    # ------------------------------------------------------------------ layout
    def compose(self) -> ComposeResult:
        yield Header(show_clock=False)
        with Horizontal(id="novice-body"):
            with Vertical(id="conversation"):
                chat = ChatLog(id="chat")
                chat.can_focus = False
                yield chat
                yield Static("", id="question")
                yield Static("", id="feedback")
                yield Input(
                    placeholder="c: type a command (replay 3, practice, help)", id="command"
                )
            tree = SemanticTree(id="tree")
            tree.can_focus = False
            tree.border_title = "the task"
            yield tree
            instructions = Static("", id="instructions")
            instructions.border_title = "joints to move"
            yield instructions
            with Vertical(id="robot-side"):
                yield RobotPanel(self.app.host, id="robot")  # type: ignore[attr-defined]
                yield JointReadout(id="joints")
        yield Static("", id="novice-status")
        yield Footer()

    def on_mount(self) -> None:
        self.sub_title = f"novice session {self.session_name}"
        self.query_one(JointReadout).show(self.app.host.positions())  # type: ignore[attr-defined]
        self.query_one("#command", Input).disabled = True
        condition = self.options.get("condition")
        self._show_guide_for(condition or "semantic")
        chat = self.query_one("#chat", ChatLog)
        if self.session is not None:
            self.post_message(NoviceReady(self.session))
            return
        if self.mode == "open":
            chat.note(f"opening saved session {self.session_name}…")
        elif self.mode == "retention":
            chat.note(f"preparing the retention test of {self.options.get('participant')}…")
        else:
            chat.note(f"preparing session {self.session_name}…")
        self._open_session()

    def _show_guide_for(self, condition: str) -> None:
        semantic = condition == "semantic"
        self.query_one("#tree").display = semantic
        self.query_one("#instructions").display = not semantic

    @work(thread=True, exclusive=True, group="session", exit_on_error=False)
    def _open_session(self) -> None:
        """Creating (reads the expert session), reopening (replays and re-scores the
        journal) or the retention test: off the UI loop."""
        from baxter_tutor.tui import driver

        app: Any = self.app
        root, clock = app.sessions_dir, getattr(app, "clock", None)
        notes: list[str] = []
        try:
            if self.mode == "open":
                session = driver.open_novice(self.session_name, root=root, clock=clock)
            elif self.mode == "retention":
                session = driver.create_retention(
                    str(self.options["participant"]),
                    day1=self.options.get("day1"),
                    root=root,
                    clock=clock,
                )
            else:
                expert = str(self.options["expert"])
                if expert == "+oracle":
                    expert = driver.next_free_name("expert", root)
                    driver.make_oracle_expert(expert, root=root)
                    notes.append(
                        f"the simulated expert taught the robot in session {expert} "
                        "(the bundled demonstrations)"
                    )
                session = driver.create_novice(
                    self.session_name,
                    expert=expert,
                    participant=str(self.options["participant"]),
                    condition=str(self.options["condition"]),
                    proficiency=self.options.get("proficiency"),
                    root=root,
                    clock=clock,
                )
        except Exception as err:  # noqa: BLE001 - shown to the user, not a crash
            self.post_message(NoviceReady(None, f"{type(err).__name__}: {err}"))
            return
        self.post_message(NoviceReady(session, notes=notes))

    def on_novice_ready(self, message: NoviceReady) -> None:
        message.stop()
        chat = self.query_one("#chat", ChatLog)
        if message.session is None:
            self.state = "error"
            chat.note(f"could not open the session: {message.error}")
            self.query_one("#question", Static).update(
                Text(f"{message.error}\nctrl+w goes home.", style="red")
            )
            return
        if not self.is_attached:  # left before it was ready: let go of it
            message.session.close()
            return
        s = self.session = message.session
        self.session_name = s.name
        self.sub_title = (
            f"novice {s.participant} · {s.condition} condition · "
            f"{PHASE_TEXT.get(s.phase, s.phase)} · session {s.name}"
        )
        self._show_guide_for(s.condition)
        self.refresh_bindings()
        for note in message.notes:
            chat.note(note)
        for warning in getattr(s, "warnings", []):
            chat.note(f"warning: {warning}")
            self.notify(warning, severity="warning", timeout=12)
        self.apply(s.start())

    # ------------------------------------------------------------------ effects
    def apply(self, effects: list[Any]) -> None:
        """Carry out the session's effects in order (UI thread); motions go to a worker."""
        chat = self.query_one("#chat", ChatLog)
        motions: list[Motion] = []
        last_say = ""
        for effect in effects:
            kind = getattr(effect, "kind", "")
            if kind == "say":
                chat.robot(effect.text)
                last_say = effect.text
            elif kind == "ask":
                chat.robot(effect.question)
            elif kind == "note":
                chat.note(effect.text)
            elif kind == "play":
                traj = effect.trajectory
                index = effect.segment_index
                motions.append(Motion("goto", pose=traj.positions[0]))
                motions.append(
                    Motion(
                        "play",
                        trajectory=traj,
                        caption=f"▶ {last_say or self._caption(index)}",
                        tag=("subtask", index),
                    )
                )
            elif kind == "request_demonstration":
                motions += self._start_attempt(effect.start_pose)
            elif kind == "save":
                self.saves += 1
                self.sub_title = (self.sub_title or "").removesuffix(" · saved") + " · saved"
            elif kind == "finished":
                chat.note(effect.summary)
        self._update_feedback()
        self.run_motions(motions)
        self._show_state()

    def _caption(self, index: int | None) -> str:
        if self.session is None or index is None:
            return ""
        return str(self.session.caption(index))

    def _start_attempt(self, start_pose: Any) -> list[Motion]:
        app: Any = self.app
        stage = str(self.session.tutoring.stage)
        self.attempt_kind = {"perform": "performance", "retention": "performance"}.get(
            stage, "practice"
        )
        self.recorder = Recorder(
            app.host,
            realtime=bool(app.realtime),
            on_tick=self._tick,
            on_pause=self._paused,
            pad=app.pad_velocities if app.pad is not None else None,
            start_on_motion=True,
            fps=float(app.fps),
        )
        what = "your practice attempt" if self.attempt_kind == "practice" else "your performance"
        return [
            Motion("goto", pose=start_pose),
            Motion("record", recorder=self.recorder, caption=f"● {what} (from the start pose)"),
        ]

    # ------------------------------------------------------------------ showing state
    def _counts(self) -> dict[int, int]:
        return dict(self.session.replays) if self.session is not None else {}

    def _refresh_guide(self) -> None:
        s = self.session
        if s is None:
            return
        current = self.current if self.current >= 0 else None
        if s.semantic:
            self.query_one(SemanticTree).show_items(novice_tree(s, self._counts()), current)
        else:
            self.query_one("#instructions", Static).update(
                instruction_lines(s, current, self._counts())
            )

    def _show_state(self) -> None:
        s = self.session
        if s is None:
            return
        question = self.query_one("#question", Static)
        command = self.query_one("#command", Input)
        pending = s.pending
        if self.recorder is not None:
            self.state = "recording"
        elif self.scoring:
            self.state = "scoring"
        elif s.finished:
            self.state = "finished"
        elif pending is not None:
            self.state = str(pending.awaiting)
        else:
            self.state = "waiting"
        q = Text()
        if self.state == "recording":
            q.append(pending.question if pending is not None else "", style="bold")
            cancel = "" if s.phase == "retention" else " · Escape cancels"
            q.append(f"\n{KEY_HELP}{cancel}", style="dim")
            q.append("\nthe recording starts with your first move", style="dim")
        elif self.state == "scoring":
            q.append("Scoring your attempt…", style="bold")
        elif self.state == "finished":
            q.append("Session finished. ctrl+w goes home.", style="bold green")
        elif pending is not None and pending.awaiting == "command":
            # the whole question is the chat's last line; here its gist and the keys
            q.append(pending.question.split("?", 1)[0] + "?", style="bold")
            q.append(f"\n{COMMAND_HELP}", style="dim")
        elif pending is not None:
            q.append(pending.question, style="bold")
            q.append(f"\n{RATING_HELP}", style="dim")
        question.update(q)
        command.disabled = self.state not in ("command", "rating")
        if command.disabled and self.focused is command:
            self.set_focus(None)
        self._refresh_guide()
        self._update_status()

    def _update_status(self, seconds: float | None = None) -> None:
        s = self.session
        if s is None:
            return
        if self.recorder is not None:
            rec = f"● REC {seconds or 0.0:4.1f} s  {self.attempt_kind}"
            if self.recorder.paused:
                rec += " (paused: gamepad unplugged)"
            self.query_one("#novice-status", Static).update(
                Text(f"{rec}   {KEY_HELP}", style="bold red")
            )
            return
        n = len(s.subtasks)
        parts = [f"{n} subtasks"]
        if self.current >= 0:
            parts[0] = f"subtask {self.current + 1} of {n} selected"
        if s.phase == "day1":
            parts.append(f"replays asked: {s.total_replays}")
            parts.append(f"practice attempts: {len(s.tutoring.practice_attempts)}")
        prof = s.tutoring.proficiency
        if prof is not None:
            parts.append(f"gamepad proficiency {prof}/5")
        self.query_one("#novice-status", Static).update(" · ".join(parts))

    def _update_feedback(self) -> None:
        s = self.session
        if s is None:
            return
        t = s.tutoring
        text = Text()
        if t.performance is not None:
            sc = t.performance.score
            what = "Performance" if s.phase == "day1" else "Retention test"
            text.append(
                f"{what} recorded: RMSE {sc.rmse_dtw:.3f} rad (DTW-aligned), "
                f"{sc.rmse_time:.3f} rad (time-normalised)",
                style="bold green",
            )
        elif t.practice_attempts:
            last = t.practice_attempts[-1]
            self.feedback = last.feedback or ""
            text.append(f"Practice {last.number}: ", style="bold")
            text.append(self.feedback, style="bold yellow")
            offered = t.offered_replay
            if offered is not None and not s.finished:
                name = s.subtasks[offered].name(s.condition)
                shown = f"'{name}'" if s.semantic else name
                text.append(f"\nf: watch {shown} again", style="dim")
        self.query_one("#feedback", Static).update(text)

    # ------------------------------------------------------------------ recording
    def _tick(self, q: Any, limited: tuple[str, ...], seconds: float) -> None:
        """From the recorder's worker: refresh view and readout, post the duration."""
        view, readout = self._panel_parts()
        view.render_now()
        readout.push(q, limited)
        self.post_message(RecordingTick(seconds))

    def _paused(self, paused: bool) -> None:
        """From the recorder's worker: the gamepad went away (or came back)."""
        text = (
            "gamepad unplugged: the attempt is paused, nothing is lost; plug it back in, "
            "use the keys, or press Enter to end"
            if paused
            else "gamepad back: recording again"
        )
        self.app.call_from_thread(self.query_one("#chat", ChatLog).note, text)

    def on_recording_tick(self, message: RecordingTick) -> None:
        message.stop()
        self._update_status(message.seconds)

    def on_key(self, event: events.Key) -> None:
        if self.recorder is not None:
            if event.key == "enter":
                event.stop()
                event.prevent_default()
                self.recorder.stop()
                return
            key = (
                event.character if event.character and event.character.isprintable() else event.key
            )
            if self.recorder.press(key):
                event.stop()
                event.prevent_default()
            return
        pending = self.session.pending if self.session is not None else None
        if (
            pending is not None
            and pending.awaiting == "rating"
            and event.character in ("1", "2", "3", "4", "5")
        ):
            event.stop()
            event.prevent_default()
            self._command(event.character)

    def on_motion_started(self, message: MotionStarted) -> None:
        message.stop()
        tag = message.motion.tag
        if isinstance(tag, tuple) and tag and tag[0] == "subtask":
            self.current = int(tag[1])
            self._refresh_guide()
            self._update_status()

    def on_motion_done(self, message: MotionDone) -> None:
        message.stop()
        motion = message.motion
        chat = self.query_one("#chat", ChatLog)
        if message.stopped:
            chat.note(message.stopped)
        if motion.kind != "record" or motion.recorder is not self.recorder:
            return
        traj = message.result
        self.recorder = None
        if traj is None:
            return
        chat.note(f"attempt recorded: {traj.duration:.2f} s, {traj.n_steps} samples")
        self.query_one(RobotPanel).show_label(
            f"your {self.attempt_kind}: {traj.duration:.1f} s recorded, scored against the "
            "gold standard"
        )
        self.scoring = True
        self._show_state()
        self._score(traj)

    @work(thread=True, exclusive=True, group="scoring", exit_on_error=False)
    def _score(self, traj: Any) -> None:
        """Journal the attempt (its file first) and score it against the gold standard."""
        from baxter_tutor.common.errors import BaxterTutorError

        try:
            effects = self.session.feed_demonstration(traj)
        except BaxterTutorError as err:
            self.post_message(AttemptScored([], str(err)))
        else:
            self.post_message(AttemptScored(effects))
        finally:
            with self._close_lock:
                self.scoring = False
                if self._closing:
                    self.session.close()

    def on_attempt_scored(self, message: AttemptScored) -> None:
        message.stop()
        self.scoring = False
        if message.error is not None:
            self.query_one("#chat", ChatLog).note(f"not accepted: {message.error}")
            self.apply(self.session.prompt_effects())  # the attempt is asked for again
            return
        self.apply(message.effects)

    # ------------------------------------------------------------------ inputs
    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        """The retention test has no replay, practice or command: its keys are hidden."""
        s = self.session
        if s is not None and s.phase == "retention" and action in RETENTION_HIDDEN:
            return False
        return True

    def _ready_for(self, *awaiting: str) -> bool:
        s = self.session
        if s is None or self.recorder is not None or self.scoring:
            return False
        pending = s.pending
        return pending is not None and pending.awaiting in awaiting

    def _command(self, text: str) -> None:
        """Give the session a typed line (shown as the novice's); refusals are shown."""
        from baxter_tutor.common.errors import BaxterTutorError

        self.query_one("#chat", ChatLog).expert(text)
        try:
            effects = self.session.feed_answer(text)
        except BaxterTutorError as err:
            self.query_one("#chat", ChatLog).note(f"not accepted: {err}")
            self._show_state()
            return
        self.apply(effects)

    def _no_command(self) -> None:
        s = self.session
        if s is not None and s.phase == "retention" and not s.finished:
            self.notify("today there is no demonstration: perform the task from memory")
        elif s is not None and not s.finished and self.recorder is None:
            self.notify("answer the question first", severity="warning")

    def action_replay(self) -> None:
        if not self._ready_for("command"):
            self._no_command()
            return
        index = max(self.current, 0)
        self._command(f"replay {index + 1}")

    def action_replay_named(self) -> None:
        if not self._ready_for("command"):
            self._no_command()
            return
        offered = self.session.tutoring.offered_replay
        if offered is None:
            self.notify("no practice feedback has named a subtask yet", severity="warning")
            return
        self._command(f"replay {offered + 1}")

    def action_select(self, step: int) -> None:
        s = self.session
        if s is None or self.recorder is not None or not s.subtasks:
            return
        self.current = max(0, min(self.current + step, len(s.subtasks) - 1))
        self._refresh_guide()
        self._update_status()
        self.query_one(RobotPanel).show_label(f"selected: {s.caption(self.current)}")

    def action_practice(self) -> None:
        if not self._ready_for("command"):
            self._no_command()
            return
        self._command("practice")

    def action_perform(self) -> None:
        if not self._ready_for("command"):
            self._no_command()
            return
        self._command("perform")

    def action_focus_command(self) -> None:
        command = self.query_one("#command", Input)
        if not command.disabled:
            command.focus()

    def on_input_submitted(self, event: Input.Submitted) -> None:
        event.stop()
        text = event.value
        event.input.value = ""
        if not text.strip():
            return
        if not self._ready_for("command", "rating"):
            self.notify("the robot is not waiting for a command now", severity="warning")
            return
        self._command(text.strip())

    def action_escape(self) -> None:
        if self.recorder is None:
            self.set_focus(None)
            return
        if self.session.phase == "retention":
            self.notify("the retention test needs one performance: move the arm, then Enter")
            return
        recorder, self.recorder = self.recorder, None
        self.cancel_motions()  # first, so the abandoned recording is never delivered
        recorder.stop()
        self._command("cancel")

    def action_go_home(self) -> None:
        self.app.pop_screen()

    def on_unmount(self) -> None:
        """Leaving the screen (or the app): stop the arm and release the session's lock
        (after a scoring still running has written its files)."""
        if self.recorder is not None:
            self.recorder.stop()
        self.cancel_motions()
        if self.session is None:
            return
        with self._close_lock:
            if self.scoring:
                self._closing = True
            else:
                self.session.close()
