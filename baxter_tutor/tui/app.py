"""BaxterTutorApp: the Textual front end (home, expert, novice and demo screens).

Everything slow runs in thread workers: learning, opening a session, playback, recording.
The app owns the one simulated arm (:class:`SimHost`) that every screen shows.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import Future
from pathlib import Path
from typing import Any

import numpy as np
from textual.app import App, SystemCommand
from textual.binding import Binding
from textual.screen import Screen

from baxter_tutor.robot.ports import Arm
from baxter_tutor.robot.trajectory import Trajectory
from baxter_tutor.tui.driver import (
    PARTS,
    TASK,
    SessionRow,
    finished_experts,
    list_saved,
    next_free_name,
    sessions_root,
)
from baxter_tutor.tui.simhost import SimHost

#: The robot view's default frame rate (frames rendered per second during playback).
DEFAULT_FPS = 30.0


class BaxterTutorApp(App[None]):
    """The terminal app.

    Parameters (all optional; the defaults are what ``baxter-tutor`` uses):
    ``sessions_dir`` the sessions folder; ``demos`` the expert demonstrations to learn from
    (default: the bundled ones); ``playback_speed`` factor on every playback; ``realtime``
    False runs playback and recordings on simulated time (tests, benchmarks); ``fps`` the
    robot view's frame rate; ``arm_factory`` builds the arm (default PyBullet, left);
    ``gamepad`` True starts the pygame reader when the gamepad package has one;
    ``task``/``parts`` (kept as ``session_task``/``session_parts``) for new expert
    sessions; ``start`` opens a screen at once: ``("expert", name or None)`` a new expert
    session, ``("resume", name)`` a saved one (the expert or the novice screen, by its kind),
    ``("novice", name)`` a new day-1 novice session with ``start_options`` (``expert``,
    ``participant``, ``condition``, ``proficiency``), ``("retention", participant)`` that
    participant's retention test (``start_options``: ``day1``);
    ``clock`` the time source of novice sessions (default the session layer's:
    ``$BAXTER_TUTOR_NOW`` or the real clock; tests pass their own).
    """

    CSS_PATH = str(Path(__file__).with_name("styles.tcss"))
    TITLE = "Baxter tutor"
    SUB_TITLE = "home"
    BINDINGS = [Binding("f1", "help", "help")]

    def __init__(
        self,
        *,
        sessions_dir: str | Path | None = None,
        demos: Sequence[Trajectory] | None = None,
        playback_speed: float = 1.0,
        realtime: bool = True,
        fps: float = DEFAULT_FPS,
        arm_factory: Callable[[], Arm] | None = None,
        gamepad: bool = True,
        task: str = TASK,
        parts: Sequence[str] = PARTS,
        start: tuple[str, str | None] | None = None,
        start_options: dict[str, Any] | None = None,
        clock: Callable[[], Any] | None = None,
    ) -> None:
        super().__init__()
        self.clock = clock
        self._start_options = dict(start_options or {})
        self.session_task = task
        self.session_parts = tuple(parts)
        self._start = start
        self.sessions_dir = Path(sessions_dir) if sessions_dir is not None else sessions_root()
        self.demos = list(demos) if demos is not None else None
        self.playback_speed = float(playback_speed)
        self.realtime = bool(realtime)
        self.fps = float(fps)
        self.host = SimHost(arm_factory)
        self.use_gamepad = gamepad
        self.pad: Any = None
        self._teleop: Any = None
        self._pad_command: Any = None
        #: sessions opened in this run, name -> kind (said on exit: how to resume them)
        self.opened: dict[str, str] = {}
        #: what was said on exit (printed after the app has given the terminal back)
        self.said_on_exit = ""
        self._prepared: Future[Any] | None = None
        self._learning_warmed = False

    def run(self, *args: Any, **kwargs: Any) -> Any:
        """Run in the terminal. The simulator is loaded first, while the terminal is still
        ours: pybullet prints its build-time banner when it is imported, and inside the app
        that line would land on the screen."""
        self.host.preload()
        return super().run(*args, **kwargs)

    # ------------------------------------------------------------------ lifecycle
    def on_load(self) -> None:
        """Opened on a new expert session: start learning now, before any screen is built,
        so that the app's own start runs beside the learning instead of before it."""
        if self._start is not None and self._start[0] == "expert":
            name = self._start[1] or next_free_name("expert", self.sessions_dir)
            self._start = ("expert", name)
            self._prepared = self._prepare_expert(name)

    def _prepare_expert(self, name: str) -> Future[Any]:
        """``ExpertDriver.create`` for session ``name`` in a thread of its own; the expert
        screen's worker waits for the result and posts it to the screen."""
        from baxter_tutor.tui.driver import ExpertDriver

        future: Future[Any] = Future()

        def create() -> None:
            try:
                future.set_result(
                    ExpertDriver.create(
                        name,
                        demos=self.demos,
                        task=self.session_task,
                        parts=self.session_parts,
                        root=self.sessions_dir,
                    )
                )
            except BaseException as err:  # noqa: BLE001 - handed to the screen, shown there
                future.set_exception(err)

        threading.Thread(target=create, name=f"learn {name}", daemon=True).start()
        return future

    def warm_learning(self) -> None:
        """Once per app, after its first session has opened: load the learning's compiled
        kernels in a thread (``learning.dba.warm_up``), so that the next session learns at
        warm speed. Called after the first question is drawn, so it never delays it."""
        if self._learning_warmed:
            return
        self._learning_warmed = True
        from baxter_tutor.learning.dba import warm_up

        threading.Thread(target=warm_up, name="warm learning", daemon=True).start()

    def on_mount(self) -> None:
        from baxter_tutor.tui.home import HomeScreen

        if self.use_gamepad:
            self._start_gamepad()
        if self._start is None:
            self.push_screen(HomeScreen())
        else:  # straight to the session: the home screen is made when it is first wanted
            what, name = self._start
            if what == "resume" and name:
                self.resume_name(name)
            elif what == "novice" and name:
                self.open_novice(name, options=self._start_options or None)
            elif what == "retention" and name:
                self.open_retention(name, self._start_options.get("day1"))
            else:
                prepared, self._prepared = self._prepared, None
                self.open_expert(name or next_free_name("expert", self.sessions_dir), prepared)
            if len(self.screen_stack) < 2:  # it could not be opened: say so at home
                self.push_screen(HomeScreen())

    def _start_gamepad(self) -> None:
        """Start the background pygame reader (hot-plug: it runs with no pad attached too).

        The reader thread maps every state to joint velocities at 100 Hz; recordings read the
        newest command with :meth:`pad_velocities`. Plug and unplug events are shown.
        """
        try:
            from baxter_tutor.robot.gamepad.mapping import TeleopMapper
            from baxter_tutor.robot.gamepad.pygame_pad import GamepadReader, PygameGamepad
        except ImportError:
            return
        self._teleop = TeleopMapper()
        try:
            self.pad = GamepadReader(PygameGamepad, self._pad_state).start()
        except Exception as err:  # noqa: BLE001 - no pad is fine: the keyboard works
            self.pad = None
            self.log(f"gamepad not available: {err}")

    def _pad_state(self, state: Any) -> None:
        """Reader thread, every control period: the newest command from the pad."""
        command = self._teleop.update(state)
        self._pad_command = command if state.connected else None
        events = [e for e in command.events if "no gamepad connected" not in e]
        if events:
            self.call_from_thread(self.notify, "; ".join(events), timeout=4)

    def pad_velocities(self) -> np.ndarray | None:
        """Joint velocities (shape ``(7,)``) from the gamepad now; None while none is plugged."""
        command = self._pad_command
        if command is None:
            return None
        return np.asarray(command.velocities, dtype=float)

    def on_unmount(self) -> None:
        if self.pad is not None:
            try:
                self.pad.stop()
            except Exception:  # noqa: BLE001 - shutting down anyway
                pass
        self.host.close()

    # ------------------------------------------------------------------ actions
    def go_home(self) -> None:
        """Back to the home screen (ctrl+w): the one below, or a new one when the app was
        opened straight on a session."""
        if self._home() is not None:
            self.pop_screen()
        else:
            from baxter_tutor.tui.home import HomeScreen

            self.switch_screen(HomeScreen())

    def opened_session(self, name: str, kind: str) -> None:
        """A screen opened session ``name``: it is named on exit."""
        self.opened[name] = kind

    def exit_message(self) -> str:
        """``saved as NAME: baxter-tutor resume NAME`` for each session opened in this run."""
        lines = []
        states = {r.name: r for r in list_saved(self.sessions_dir)}
        for name in self.opened:
            row = states.get(name)
            if row is None:
                continue
            done = " (finished)" if row.finished else ""
            lines.append(f"saved as {name}{done}: baxter-tutor resume {name}")
        return "\n".join(lines)

    def action_quit(self) -> None:  # type: ignore[override]
        """ctrl+q (and q at home): leave, saying how to resume what was open. The screens
        are closed first, so their sessions' locks are released and their state is final."""
        for screen in list(self.screen_stack):
            close = getattr(screen, "close_session", None)
            if close is not None:
                close()
        self.said_on_exit = self.exit_message()
        self.exit(message=self.said_on_exit or None)

    def action_help(self) -> None:
        """F1 (or ``?`` in an empty answer box): every key of this screen, the joint keys
        and the gamepad mapping."""
        from baxter_tutor.tui.help import HelpScreen

        if isinstance(self.screen, HelpScreen):
            self.screen.dismiss(None)
            return
        typed = getattr(self.screen, "TYPED", None)  # a screen may vary them (novice)
        self.push_screen(HelpScreen(self.screen, typed))

    def action_new_expert(self) -> None:
        """Ask for a name, then open the expert screen on a new session."""
        from baxter_tutor.tui.home import NameDialog

        def chosen(name: str | None) -> None:
            if name:
                self.open_expert(name)

        self.push_screen(
            NameDialog("New expert session", next_free_name("expert", self.sessions_dir)), chosen
        )

    def open_expert(
        self, name: str, prepared: Future[Any] | None = None, *, resume: bool = False
    ) -> Screen:
        """Push the expert screen for session ``name`` (new, or ``resume``; ``prepared``:
        the driver already being created)."""
        from baxter_tutor.tui.expert import ExpertScreen

        screen = ExpertScreen(name, resume=resume, prepared=prepared)
        self.push_screen(screen)
        return screen

    def resume_name(self, name: str) -> None:
        """Open the saved session ``name`` on the screen of its kind."""
        for row in list_saved(self.sessions_dir):
            if row.name == name:
                self.resume_session(row, ask_retention=False)
                return
        self.open_expert(name, resume=True)  # shows why it cannot be opened

    def resume_session(self, row: SessionRow, *, ask_retention: bool = True) -> None:
        """Resume ``row`` on the screen of its kind; a finished day-1 novice session offers
        its participant's retention test first."""
        if row.problem:
            self.notify(f"{row.name}: {row.problem}", severity="error", timeout=8)
            return
        if row.kind == "expert":
            self.open_expert(row.name, resume=True)
        elif row.kind == "novice":
            if row.offers_retention and ask_retention:
                self.retention_for(row)
            else:
                self.open_novice(row.name)
        else:
            self.notify(f"{row.name}: a {row.kind} session cannot be opened here", timeout=6)

    def retention_for(self, row: SessionRow) -> None:
        """The retention test of the participant of the finished day-1 session ``row``: a
        dialog with the gap since day 1 (warned below the minimum), then the novice screen."""
        from baxter_tutor.tui.driver import retention_info
        from baxter_tutor.tui.home import RetentionDialog

        if row.kind != "novice" or row.phase != "day1":
            self.notify("choose a participant's day-1 novice session", severity="warning")
            return
        if not row.finished:
            self.notify(
                f"{row.participant} has not finished day 1: resume {row.name} first",
                severity="warning",
            )
            return
        try:
            info = retention_info(row.name, root=self.sessions_dir, clock=self.clock)
        except Exception as err:  # noqa: BLE001 - shown, not a crash
            self.notify(f"{row.name}: {err}", severity="error", timeout=8)
            return

        def chosen(what: str | None) -> None:
            if what == "retention":
                self.open_retention(info.participant, row.name)
            elif what == "view":
                self.open_novice(row.name)

        self.push_screen(RetentionDialog(info), chosen)

    def action_new_novice(self) -> None:
        """Ask for the expert session, participant, condition and proficiency, then open
        the novice screen on a new NoviceSession."""
        from baxter_tutor.tui.home import NoviceDialog, _shown_path

        def chosen(answer: dict[str, Any] | None) -> None:
            if answer:
                self.open_novice(answer["name"], options=answer)

        self.push_screen(
            NoviceDialog(
                finished_experts(self.sessions_dir),
                where=_shown_path(self.sessions_dir),
                root=self.sessions_dir,
            ),
            chosen,
        )

    def open_novice(self, name: str, *, options: dict[str, Any] | None = None) -> Screen:
        """Push the novice screen: a new session with ``options`` (see
        :class:`~baxter_tutor.tui.novice.NoviceScreen`) or the saved session ``name``."""
        from baxter_tutor.tui.novice import NoviceScreen

        screen = NoviceScreen(name, mode="create" if options else "open", options=options)
        self.push_screen(screen)
        return screen

    def open_retention(self, participant: str, day1: str | None = None) -> Screen:
        """Push the novice screen on ``participant``'s retention test (new or unfinished)."""
        from baxter_tutor.tui.novice import NoviceScreen

        screen = NoviceScreen(
            f"{day1 or participant}-retention",
            mode="retention",
            options={"participant": participant, "day1": day1},
        )
        self.push_screen(screen)
        return screen

    def action_demo(self) -> None:
        from baxter_tutor.tui.demo import DemoScreen

        self.push_screen(DemoScreen())

    # ------------------------------------------------------------------ palette
    def get_system_commands(self, screen: Screen) -> Iterable[SystemCommand]:
        for command in super().get_system_commands(screen):
            if command.title != "Keys":  # its title alone is searched: "hide" found nothing
                yield command
        if screen.query("HelpPanel"):
            yield SystemCommand(
                "Hide the keys", "Hide the keys and widget help panel", self.action_hide_help_panel
            )
        else:
            yield SystemCommand(
                "Show the keys",
                "Show the keys of the focused widget in a side panel",
                self.action_show_help_panel,
            )
        yield SystemCommand(
            "Help: every key",
            "The screen's keys, the joint keys and the gamepad (F1)",
            self.action_help,
        )
        yield SystemCommand(
            "New expert session", "Learn from the bundled demonstrations", self.action_new_expert
        )
        yield SystemCommand(
            "New novice session", "Teach the learned task to a novice", self.action_new_novice
        )
        yield SystemCommand("Bundled demo", "Play the gold-standard motion", self.action_demo)
        home = self._home()
        if home is not None:
            yield SystemCommand("Resume session", "Resume the selected session", home.action_resume)
        for row in list_saved(self.sessions_dir)[:20]:
            if row.kind in ("expert", "novice") and not row.problem:
                yield SystemCommand(
                    f"Resume {row.name}",
                    f"{row.kind} session, {row.state}",
                    lambda r=row: self.resume_session(r),
                    discover=False,
                )

    def _home(self) -> Any:
        from baxter_tutor.tui.home import HomeScreen

        for s in self.screen_stack:
            if isinstance(s, HomeScreen):
                return s
        return None
