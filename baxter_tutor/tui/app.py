"""BaxterTutorApp: the Textual front end (home, expert, novice and demo screens).

Everything slow runs in thread workers: learning, opening a session, playback, recording.
The app owns the one simulated arm (:class:`SimHost`) that every screen shows.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from textual import work
from textual.app import App, SystemCommand
from textual.screen import Screen

from baxter_tutor.ports import Arm
from baxter_tutor.trajectory import Trajectory
from baxter_tutor.tui.driver import (
    PARTS,
    TASK,
    SessionRow,
    list_saved,
    next_free_name,
    novice_from_learned,
    sessions_root,
)
from baxter_tutor.tui.simhost import SimHost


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
    session, ``("resume", name)`` a saved one.
    """

    CSS_PATH = str(Path(__file__).with_name("styles.tcss"))
    TITLE = "Baxter tutor"
    SUB_TITLE = "home"

    def __init__(
        self,
        *,
        sessions_dir: str | Path | None = None,
        demos: Sequence[Trajectory] | None = None,
        playback_speed: float = 1.0,
        realtime: bool = True,
        fps: float = 20.0,
        arm_factory: Callable[[], Arm] | None = None,
        gamepad: bool = True,
        task: str = TASK,
        parts: Sequence[str] = PARTS,
        start: tuple[str, str | None] | None = None,
    ) -> None:
        super().__init__()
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

    # ------------------------------------------------------------------ lifecycle
    def on_mount(self) -> None:
        from baxter_tutor.tui.home import HomeScreen

        self.push_screen(HomeScreen())
        if self.use_gamepad:
            self._start_gamepad()
        if self._start is not None:
            what, name = self._start
            if what == "resume" and name:
                self.open_expert(name, resume=True)
            else:
                self.open_expert(name or next_free_name("expert", self.sessions_dir))

    def _start_gamepad(self) -> None:
        """Start the background pygame reader (hot-plug: it runs with no pad attached too).

        The reader thread maps every state to joint velocities at 100 Hz; recordings read the
        newest command with :meth:`pad_velocities`. Plug and unplug events are shown.
        """
        try:
            from baxter_tutor.gamepad.mapping import TeleopMapper
            from baxter_tutor.gamepad.pygame_pad import GamepadReader, PygameGamepad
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
    def action_new_expert(self) -> None:
        """Ask for a name, then open the expert screen on a new session."""
        from baxter_tutor.tui.home import NameDialog

        def chosen(name: str | None) -> None:
            if name:
                self.open_expert(name)

        self.push_screen(
            NameDialog("New expert session", next_free_name("expert", self.sessions_dir)), chosen
        )

    def open_expert(self, name: str, *, resume: bool = False) -> Screen:
        """Push the expert screen for session ``name`` (new, or ``resume``)."""
        from baxter_tutor.tui.expert import ExpertScreen

        screen = ExpertScreen(name, resume=resume)
        self.push_screen(screen)
        return screen

    def resume_session(self, row: SessionRow) -> None:
        if row.problem:
            self.notify(f"{row.name}: {row.problem}", severity="error", timeout=8)
            return
        if row.kind == "expert":
            self.open_expert(row.name, resume=True)
        else:
            self.notify(f"resuming {row.kind} sessions comes with the tutoring work", timeout=6)

    def action_new_novice(self) -> None:
        """Ask participant and condition, then open the novice screen."""
        from baxter_tutor.tui.home import NoviceDialog

        experts = [
            r.name
            for r in list_saved(self.sessions_dir)
            if r.kind == "expert" and r.state.startswith("finished")
        ]

        def chosen(answer: dict[str, str] | None) -> None:
            if answer:
                self._build_novice(answer)

        self.push_screen(NoviceDialog(experts), chosen)

    @work(thread=True, exclusive=True, group="novice-setup")
    def _build_novice(self, answer: dict[str, str]) -> None:
        """Learning (or reading the expert session) runs off the UI loop."""
        from baxter_tutor.tui.driver import novice_from_expert

        try:
            if answer["source"] == "-":
                from baxter_tutor.data import default_demos
                from baxter_tutor.learning.pipeline import learn_motion

                learned = learn_motion(self.demos or default_demos())
                driver = novice_from_learned(learned, answer["participant"], answer["condition"])
            else:
                driver = novice_from_expert(
                    answer["source"],
                    answer["participant"],
                    answer["condition"],
                    root=self.sessions_dir,
                )
        except Exception as err:  # noqa: BLE001 - shown, not a crash
            self.call_from_thread(self.notify, f"cannot start: {err}", severity="error")
            return
        self.call_from_thread(self.open_novice, driver)

    def open_novice(self, driver: Any) -> Screen:
        from baxter_tutor.tui.novice import NoviceScreen

        screen = NoviceScreen(driver)
        self.push_screen(screen)
        return screen

    def action_demo(self) -> None:
        from baxter_tutor.tui.demo import DemoScreen

        self.push_screen(DemoScreen())

    # ------------------------------------------------------------------ palette
    def get_system_commands(self, screen: Screen) -> Iterable[SystemCommand]:
        yield from super().get_system_commands(screen)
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
            if row.kind == "expert" and not row.problem:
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
