"""The novice screen: a real novice session (``baxter_tutor.session.novice.NoviceSession``).

The screen shows what the tutoring machine emits and nothing else: ``Say`` and ``Ask``
become chat lines, each ``Play`` a playback captioned with the ``Say`` line before it, and
those lines appear as their playback starts, so on day 1 the chat keeps pace with the robot
(a repeated prompt is not written again: the question panel holds it).
``RequestDemonstration`` starts a recording of the novice's attempt (keyboard mapping or
gamepad, from the first move); ``Finished`` shows the result. In the semantic condition the
tree of the task's parts and subtask labels is beside the robot, and the subtask being
played is highlighted in it.

Typing: while the robot waits for a command (or the proficiency) the answer box has the
focus and every printable key is typed: ``replay 3``, ``practice``, ``perform``, ``help``,
``3`` then Enter. Keys no word contains do the rest: up/down choose a subtask (semantic
condition), ``ctrl+r`` replays it, ``ctrl+f`` replays the subtask the last feedback named,
Escape stops a playback or cancels an attempt, Enter ends an attempt, F1 lists every key.
Retention: one performance, no replay.

Nothing slow runs on the UI loop: opening or creating the session (which may replay and
re-score a journal), playback, recording and scoring are thread workers.
"""

from __future__ import annotations

from typing import Any

from rich.text import Text
from textual import events, work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.message import Message
from textual.screen import Screen
from textual.widgets import Header, Static

from baxter_tutor.tui.chat_log import ChatLog
from baxter_tutor.tui.expert import RecordingTick, effect_lines
from baxter_tutor.tui.feeding import Fed, Feeder
from baxter_tutor.tui.help import joint_key_help
from baxter_tutor.tui.joint_readout import JointReadout
from baxter_tutor.tui.layout import SESSION_KEYS, AnswerBox, KeyBar, SidePanels, side_panels
from baxter_tutor.tui.motion import Motion, MotionDone, MotionRunner
from baxter_tutor.tui.recorder import Recorder
from baxter_tutor.tui.robot_view import RobotPanel
from baxter_tutor.tui.tree_view import SemanticTree, TreeItem

COMMAND_HINT = "type replay N, practice or perform, Enter"
SELECT_HINT = "↑/↓ choose · ctrl+r replay it · F1 keys"
RATING_HINT = "type a number from 1 to 5, Enter"
PHASE_TEXT = {"day1": "day 1", "retention": "retention test"}
TYPED_COMMANDS = [
    ("replay N", "watch subtask N again (replay alone: the last one; replay all)"),
    ("replay NAME", "the subtask of that name (semantic condition)"),
    ("practice", "try the whole task; Baxter says what was furthest off"),
    ("perform", "the recorded performance (the session then ends)"),
    ("help", "what Baxter understands"),
    ("1 to 5", "the gamepad proficiency, when Baxter asks for it"),
]
#: The control condition's commands: the whole task, no subtask and no label (the paper's
#: control group saw the whole demonstration), so no ``replay N`` and no subtask keys.
TYPED_COMMANDS_WHOLE = [
    ("replay", "watch the whole task again"),
    ("practice", "try the whole task"),
    *TYPED_COMMANDS[3:],
]

MODE_ACTIONS: dict[str, frozenset[str]] = {
    "asking": frozenset({"select", "replay", "replay_named"}),
    "playing": frozenset({"select", "stop"}),
    "recording": frozenset({"end_attempt", "cancel_attempt"}),
    "scoring": frozenset(),
    "finished": frozenset(),
    "loading": frozenset(),
    "error": frozenset(),
}
_SCREEN_ACTIONS = frozenset().union(*MODE_ACTIONS.values())
RETENTION_HIDDEN = frozenset({"select", "replay", "replay_named", "cancel_attempt"})
#: Keys about subtasks: the control condition has none to choose or to be offered.
SUBTASK_ACTIONS = frozenset({"select", "replay_named"})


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


class NoviceReady(Message):
    """The session is open (created, reopened or the retention test made), or failed."""

    def __init__(self, session: Any, error: str | None = None, notes: list[str] | None = None):
        super().__init__()
        self.session = session
        self.error = error
        self.notes = notes or []


class NoviceScreen(SidePanels, Feeder, MotionRunner, Screen):
    """One novice session named ``name``.

    ``mode``: ``"open"`` a saved session; ``"create"`` a new day-1 session with ``options``
    (``expert``, ``participant``, ``condition``, ``proficiency``, ``strategies``; ``expert``
    ``"+oracle"``
    first makes a finished expert session with the simulated expert); ``"retention"`` the
    retention test of ``options["participant"]`` (``options["day1"]`` the day-1 session).
    ``session`` hands in an open ``NoviceSession`` directly.
    """

    AUTO_FOCUS = None
    BINDINGS = [
        # priority: the answer box's own up/down (scrolling) would hide them otherwise
        Binding("up", "select(-1)", "previous", show=False, priority=True),
        Binding("down", "select(1)", "next subtask", priority=True),
        Binding("ctrl+r", "replay", "replay it"),
        Binding("ctrl+f", "replay_named", "replay named"),
        Binding("escape", "stop", "stop playback"),
        Binding("enter", "end_attempt", "end attempt"),
        Binding("escape", "cancel_attempt", "cancel attempt"),
        *SESSION_KEYS,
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
        self.open_mode = mode
        self.options = dict(options or {})
        self.session: Any = session
        self.current = -1
        self.recorder: Recorder | None = None
        self.attempt_kind = ""
        self.scoring = False
        self.state = "loading"
        self.feedback = ""
        self.saves = 0
        self._last_ask = ""
        self._session_closed = False
        self.tree_wanted = self.options.get("condition", "semantic") == "semantic"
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
                yield Static("", id="feedback")
                yield AnswerBox(placeholder="type a command, Enter sends", id="answer")
            tree = SemanticTree(id="tree")
            tree.border_title = "the task"
            yield from side_panels(self.app.host, tree)  # type: ignore[attr-defined]
        yield KeyBar()

    def on_mount(self) -> None:
        self.sub_title = f"novice session {self.session_name}"
        self.query_one(JointReadout).show(self.app.host.positions())  # type: ignore[attr-defined]
        self.query_one("#answer", AnswerBox).disabled = True
        chat = self.query_one("#chat", ChatLog)
        if self.session is not None:
            self.post_message(NoviceReady(self.session))
            return
        if self.open_mode == "open":
            chat.note(f"opening saved session {self.session_name}…")
        elif self.open_mode == "retention":
            chat.note(f"preparing the retention test of {self.options.get('participant')}…")
        else:
            chat.note(f"preparing session {self.session_name}…")
        self._open_session()

    @work(thread=True, exclusive=True, group="session", exit_on_error=False)
    def _open_session(self) -> None:
        """Creating (reads the expert session), reopening (replays and re-scores the
        journal) or the retention test: off the UI loop."""
        from baxter_tutor.tui import driver

        app: Any = self.app
        root, clock = app.sessions_dir, getattr(app, "clock", None)
        notes: list[str] = []
        try:
            if self.open_mode == "open":
                session = driver.open_novice(self.session_name, root=root, clock=clock)
            elif self.open_mode == "retention":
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
                    strategies=tuple(self.options.get("strategies") or ()),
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
            self.refresh_bindings()
            return
        if not self.is_attached or self._session_closed:  # left before it was ready: let go of it
            message.session.close()
            return
        s = self.session = message.session
        self.session_name = s.name
        self.app.opened_session(s.name, "novice")  # type: ignore[attr-defined]
        self.sub_title = (
            f"novice {s.participant} · {s.condition} condition · "
            f"{PHASE_TEXT.get(s.phase, s.phase)} · session {s.name}"
        )
        self.tree_wanted = bool(s.shows_subtasks)
        self._show_panels()
        for note in message.notes:
            chat.note(note)
        for warning in getattr(s, "warnings", []):
            chat.note(f"warning: {warning}")
            self.notify(warning, severity="warning", timeout=12)
        self.apply(s.start())

    @property
    def TYPED(self) -> list[tuple[str, str]]:  # noqa: N802 - the help reads it from every screen
        """The typed commands the help lists: the control condition's have no subtask."""
        s = self.session
        return TYPED_COMMANDS if s is None or s.shows_subtasks else TYPED_COMMANDS_WHOLE

    def help_shows(self, action: str) -> bool:
        """Whether the help lists the key of ``action``: the control condition's help has
        no subtask keys, the retention test's none it cannot use."""
        s = self.session
        if s is not None and not s.shows_subtasks and action in SUBTASK_ACTIONS:
            return False
        return not (s is not None and s.phase == "retention" and action in RETENTION_HIDDEN)

    # ------------------------------------------------------------------ effects
    def ask_line(self, ask: Any) -> bool:
        """An Ask goes into the chat unless it repeats the last one word for word (the
        command prompt after every replay): the question panel shows it anyway."""
        repeated = ask.question == self._last_ask
        self._last_ask = ask.question
        return not repeated

    def saved(self) -> None:
        self.saves += 1
        self.sub_title = (self.sub_title or "").removesuffix(" · saved") + " · saved"

    def motions_for(self, effect: Any) -> list[Motion]:
        if effect.kind == "play":
            traj = effect.trajectory
            return [
                Motion("goto", pose=traj.positions[0]),
                Motion("play", trajectory=traj, tag=("subtask", effect.segment_index)),
            ]
        if effect.kind == "request_demonstration":
            return self._start_attempt(effect.start_pose)
        return [Motion("goto", pose=effect.pose)]

    def apply(self, effects: list[Any]) -> None:
        """Carry out the session's effects in order (UI thread). The lines said before a
        playback appear as it starts (the last one is its caption); the lines after the
        last playback, the prompt among them, when it has ended."""
        motions, rest = effect_lines(self, effects, ask_after=True)
        for k, motion in enumerate(motions):
            if motion.kind == "play":
                said = [text for who, text in motions[k - 1].lines if who == "robot"] if k else []
                said += [text for who, text in motion.lines if who == "robot"]
                motion.caption = f"▶ {said[-1]}" if said else "▶ demonstration"
        if rest:
            motions.append(Motion("say", lines=rest))
        self._update_feedback()
        self.run_motions(motions)
        self._show_state()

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

    # ------------------------------------------------------------------ modes
    @property
    def mode(self) -> str:
        """``loading``, ``error``, ``recording``, ``scoring``, ``finished``, ``playing``
        (the robot shows something; typing works) or ``asking``."""
        s = self.session
        if s is None:
            return "error" if self.state == "error" else "loading"
        if self.recorder is not None:
            return "recording"
        if self.scoring:
            return "scoring"
        if s.finished:
            return "finished"
        return "playing" if self.playing else "asking"

    def footer_key(self) -> tuple[Any, ...]:
        s = self.session
        offered = s is not None and s.tutoring.offered_replay is not None
        return (self.mode, self.narrow, offered, getattr(s, "phase", None))

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        """The footer shows the keys of the mode; the retention test has no replay and no
        cancel; choosing a subtask needs the semantic condition's tree."""
        if action == "next_panel":
            return self.narrow
        if action not in _SCREEN_ACTIONS:
            return True
        s = self.session
        if s is not None and s.phase == "retention" and action in RETENTION_HIDDEN:
            return False
        if action in SUBTASK_ACTIONS and (s is None or not s.shows_subtasks or not s.subtasks):
            return False
        if action == "replay_named" and s.tutoring.offered_replay is None:
            return False
        return action in MODE_ACTIONS.get(self.mode, frozenset())

    def batch_finished(self) -> None:
        self._show_state()

    def motion_started(self, motion: Motion) -> None:
        tag = motion.tag
        if isinstance(tag, tuple) and tag and tag[0] == "subtask" and tag[1] is not None:
            self.current = int(tag[1])
            self._refresh_guide()
            self._update_status()

    # ------------------------------------------------------------------ showing state
    def _counts(self) -> dict[int, int]:
        return dict(self.session.replays) if self.session is not None else {}

    def _refresh_guide(self) -> None:
        s = self.session
        if s is None or not s.shows_subtasks:
            return
        current = self.current if self.current >= 0 else None
        self.query_one(SemanticTree).show_items(novice_tree(s, self._counts()), current)

    def _show_state(self) -> None:
        s = self.session
        if s is None:
            return
        question = self.query_one("#question", Static)
        answer = self.query_one("#answer", AnswerBox)
        pending = s.pending
        mode = self.mode
        if mode in ("recording", "scoring", "finished"):
            self.state = mode
        elif pending is not None:
            self.state = str(pending.awaiting)
        else:
            self.state = "waiting"
        q = Text()
        if mode == "recording":
            q.append(pending.question if pending is not None else "", style="bold")
            q.append(f"\n{joint_key_help()}", style="dim")
            cancel = "" if s.phase == "retention" else " · Escape cancels"
            q.append(
                f"\nthe recording starts with your first move · Enter ends{cancel}", style="dim"
            )
        elif mode == "scoring":
            q.append("Scoring your attempt…", style="bold")
        elif mode == "finished":
            q.append("Session finished and saved.", style="bold green")
            q.append("\nctrl+w goes home · ctrl+q quits", style="dim")
        elif mode == "playing":
            q.append("Watch the robot.", style="bold")
            q.append("\nEscape stops the playback · you can type a command meanwhile", style="dim")
        elif pending is not None and pending.awaiting == "command":
            # the whole question is in the chat; here its gist and how to answer
            q.append(pending.question.split("?", 1)[0] + "?", style="bold")
            hint = COMMAND_HINT if s.shows_subtasks else COMMAND_HINT.replace("replay N", "replay")
            q.append(f"\n{hint}", style="dim")
            if s.shows_subtasks and s.subtasks and s.phase == "day1":
                q.append(f"\n{SELECT_HINT}", style="dim")
        elif pending is not None:
            q.append(pending.question, style="bold")
            q.append(f"\n{RATING_HINT}", style="dim")
        question.update(q)
        typing = mode in ("asking", "playing") and pending is not None
        typing = typing and pending.awaiting in ("command", "rating")
        answer.disabled = not typing
        if typing:
            answer.focus()
        elif self.focused is answer:
            self.set_focus(None)
        self._refresh_guide()
        self._update_status()
        self._refresh_footer()

    def _update_status(self, seconds: float | None = None) -> None:
        s = self.session
        if s is None:
            return
        status = self.query_one("#status", Static)
        if self.recorder is not None:
            if self.recorder.started:
                rec = f"● REC {seconds or 0.0:4.1f} s  {self.attempt_kind}"
            else:
                rec = f"● REC waiting for your first move ({self.attempt_kind})"
            if self.recorder.paused:
                rec += " (paused: gamepad unplugged)"
            status.update(Text(rec, style="bold red"))
            return
        parts = []
        if s.shows_subtasks and s.subtasks:
            n = len(s.subtasks)
            parts.append(
                f"subtask {self.current + 1} of {n}" if self.current >= 0 else f"{n} subtasks"
            )
        if s.phase == "day1":
            parts.append(_count(s.total_replays, "replay"))
            parts.append(_count(len(s.tutoring.practice_attempts), "practice attempt"))
        prof = s.tutoring.proficiency
        if prof is not None:
            parts.append(f"gamepad {prof}/5")
        status.update(Text(" · ".join(parts), style="dim"))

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
            text.append(f"Practice {last.number}", style="bold")
            offered = t.offered_replay
            # the control condition's feedback names a time, never a subtask: ctrl+r
            # replays the whole task, and the line says so itself
            if offered is not None and s.shows_subtasks and not s.finished:
                text.append(f" (ctrl+f: watch '{s.subtasks[offered].label}' again)", style="dim")
            text.append(": ", style="bold")
            text.append(self.feedback, style="bold yellow")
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
        """While recording, the joint keys drive the arm (other keys go to the bindings)."""
        if self.recorder is None or event.key in ("enter", "escape"):
            return
        key = event.character if event.character and event.character.isprintable() else event.key
        if self.recorder.press(key):
            event.stop()
            event.prevent_default()

    def action_end_attempt(self) -> None:
        if self.recorder is not None:
            self.recorder.stop()

    def motion_done(self, message: MotionDone) -> None:
        motion = message.motion
        if message.stopped:
            self.query_one("#chat", ChatLog).note(message.stopped)
        if motion.kind != "record" or motion.recorder is not self.recorder:
            return
        traj = message.result
        self.recorder = None
        if traj is None:
            return
        self.query_one("#chat", ChatLog).note(
            f"attempt recorded: {traj.duration:.2f} s, {traj.n_steps} samples"
        )
        self.query_one(RobotPanel).show_label(
            f"your {self.attempt_kind}: {traj.duration:.1f} s recorded and scored"
        )
        self.scoring = True
        self.feed(self.session.feed_demonstration, traj, what="attempt")
        self._show_state()

    # ------------------------------------------------------------------ inputs
    def fed(self, message: Fed) -> None:
        if message.what == "attempt":
            self.scoring = False
        if message.error is not None:
            self.query_one("#chat", ChatLog).note(f"not accepted: {message.error}")
            if message.what == "attempt":  # the attempt is asked for again
                self.apply(self.session.prompt_effects())
            else:
                self._show_state()
            return
        self.apply(message.effects)

    def _command(self, text: str) -> None:
        """Give the session a typed line (shown as the novice's)."""
        self.query_one("#chat", ChatLog).expert(text)
        self.feed(self.session.feed_answer, text, what="answer")

    def _ready_for_command(self) -> bool:
        s = self.session
        if s is None or self.recorder is not None or self.scoring or s.finished:
            return False
        return s.pending is not None and s.pending.awaiting == "command"

    def action_replay(self) -> None:
        """ctrl+r: the chosen subtask again (semantic), or the last one shown."""
        if not self._ready_for_command():
            return
        s = self.session
        if s.shows_subtasks and s.subtasks:
            self._command(f"replay {max(self.current, 0) + 1}")
        else:
            self._command("replay")

    def action_replay_named(self) -> None:
        if not self._ready_for_command() or not self.session.shows_subtasks:
            return
        offered = self.session.tutoring.offered_replay
        if offered is None:
            self.notify("no practice feedback has named a subtask yet", severity="warning")
            return
        self._command(f"replay {offered + 1}")

    def action_select(self, step: int) -> None:
        s = self.session
        if s is None or self.recorder is not None or not s.subtasks or not s.shows_subtasks:
            return
        self.current = max(0, min(self.current + step, len(s.subtasks) - 1))
        self._refresh_guide()
        self._update_status()
        self.query_one(RobotPanel).show_label(
            f"chosen: {s.subtasks[self.current].label} (ctrl+r replays it)"
        )

    def on_input_submitted(self, event: AnswerBox.Submitted) -> None:
        event.stop()
        text = event.value
        event.input.value = ""
        if not text.strip():
            return
        s = self.session
        pending = s.pending if s is not None else None
        if (
            pending is None
            or pending.awaiting not in ("command", "rating")
            or self.mode not in ("asking", "playing")
        ):
            self.notify("the robot is not waiting for a command now", severity="warning")
            return
        self._command(text.strip())

    def action_stop(self) -> None:
        if self.mode == "playing":
            self.cancel_motions()
            self.query_one("#chat", ChatLog).note("playback stopped")
            self._show_state()

    def action_cancel_attempt(self) -> None:
        if self.recorder is None:
            return
        if self.session.phase == "retention":
            self.notify("the retention test needs one performance: move the arm, then Enter")
            return
        recorder, self.recorder = self.recorder, None
        self.cancel_motions()  # first, so the abandoned recording is never delivered
        recorder.stop()
        self._command("cancel")

    def action_scroll_chat(self, direction: int) -> None:
        chat = self.query_one("#chat", ChatLog)
        (chat.scroll_page_down if direction > 0 else chat.scroll_page_up)()

    def action_go_home(self) -> None:
        self.close_session()
        self.app.go_home()  # type: ignore[attr-defined]

    def close_session(self) -> None:
        """Stop the arm and release the session's lock (after a scoring still running has
        written its files)."""
        if self._session_closed:
            return
        self._session_closed = True
        if self.recorder is not None:
            self.recorder.stop()
        self.cancel_motions(flush=False)
        if self.session is not None:
            self.close_when_idle(self.session.close)

    def on_unmount(self) -> None:
        self.close_session()


def _count(n: int, noun: str) -> str:
    """``1 replay``, ``2 replays``."""
    return f"{n} {noun}{'' if n == 1 else 's'}"
