"""The bundled demo: the gold-standard "Hello, please" played on the simulated Baxter."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import Screen
from textual.widgets import Header, Static

from baxter_tutor.tui.joint_readout import JointReadout
from baxter_tutor.tui.layout import KeyBar
from baxter_tutor.tui.motion import Motion, MotionRunner
from baxter_tutor.tui.robot_view import RobotPanel

ABOUT = (
    'The gold-standard motion of the sign "Hello, please" that the bundled expert '
    "demonstrations imitate, played on the simulated left arm.\n\n"
    "p  play again\nctrl+w  home"
)


class DemoScreen(MotionRunner, Screen):
    """Plays :func:`baxter_tutor.data.gold_trajectory` (``p`` plays it again)."""

    BINDINGS = [Binding("p", "play", "play"), Binding("ctrl+w", "go_home", "home")]

    def __init__(self) -> None:
        super().__init__()
        self._init_motion()
        self.plays = 0

    def compose(self) -> ComposeResult:
        yield Header(show_clock=False)
        with Horizontal():
            yield Static(ABOUT, id="demo-about")
            with Vertical(id="robot-side"):
                yield RobotPanel(self.app.host, id="robot")  # type: ignore[attr-defined]
                yield JointReadout(id="joints")
        yield KeyBar()

    def on_mount(self) -> None:
        self.sub_title = "bundled demo"
        self.action_play()

    def action_play(self) -> None:
        from baxter_tutor.data import gold_trajectory

        traj = gold_trajectory().arm("left")
        self.plays += 1
        self.run_motions(
            [
                Motion("goto", pose=traj.positions[0]),
                Motion("play", trajectory=traj, caption="▶ Hello, please (gold standard)"),
            ]
        )

    def action_go_home(self) -> None:
        self.cancel_motions()
        self.app.go_home()  # type: ignore[attr-defined]
