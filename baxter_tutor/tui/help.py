"""The help screen (F1, or ``?`` in an empty answer box): every key, the joint keys and the
gamepad mapping.

The joint keys and the gamepad bindings are read from the teleoperation mapping itself
(:func:`baxter_tutor.robot.gamepad.mapping.load_mapping`), so the help says what the keys
really do, and a remapped key shows up remapped.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

from rich.table import Table
from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import VerticalScroll
from textual.screen import ModalScreen, Screen
from textual.widgets import Static

from baxter_tutor.robot.joints import SHORT_NAMES


@lru_cache(maxsize=1)
def _mapping() -> Any:
    from baxter_tutor.robot.gamepad.mapping import load_mapping

    return load_mapping()


def _shown_key(key: str) -> str:
    return {"space": "Space"}.get(key, key)


def joint_keys() -> list[tuple[str, list[str], list[str]]]:
    """``(joint, keys that move it +, keys that move it -)`` for each left-arm joint, from
    the keyboard mapping."""
    plus: dict[int, list[str]] = {}
    minus: dict[int, list[str]] = {}
    for key, action in _mapping().keyboard.keys.items():
        if isinstance(action, tuple):
            j, direction = action
            (plus if direction > 0 else minus).setdefault(j, []).append(_shown_key(key))
    return [(name, plus.get(j, []), minus.get(j, [])) for j, name in enumerate(SHORT_NAMES)]


def joint_key_help() -> str:
    """One line: ``9/6 s0 · 8/7 s1 · ...`` (the + key, then the - key of each joint)."""
    return " · ".join(f"{'/'.join(p + m)} {name}" for name, p, m in joint_keys() if p or m)


def gamepad_lines() -> list[str]:
    """The gamepad mapping in words, one line per control, with each controller layout's
    buttons and axes."""
    config = _mapping()
    speed = float(max(config.max_speed))
    lines = [
        "right stick left/right: the first joint of the pair; up/down: the second "
        f"(up raises the arm; full deflection {speed:g} rad/s)",
        "right bumper: the next joint pair, s0+s1 -> s1+e0 -> ... -> w2+s0",
        "right trigger: close the gripper while held",
        "the joint pair and plug/unplug are shown as notifications",
    ]
    for name, layout in config.controllers.items():
        b = layout.bindings
        parts = [
            f"{control} {b[control].text}"
            for control in ("rightStickHorz", "rightStickVert", "rightBumper", "rightTrigger")
            if control in b
        ]
        lines.append(f"{name} layout (deadband {layout.deadband:g}): " + ", ".join(parts))
    return lines


def other_keys() -> list[tuple[str, str]]:
    """Keyboard-mapping keys that are not joints (gripper, calibrate)."""
    out = []
    for key, action in _mapping().keyboard.keys.items():
        if isinstance(action, str):
            out.append((_shown_key(key), action.replace("_", " ")))
    return out


def _bindings_table(bindings: Any, app: Any) -> Table:
    """Keys (``Binding`` objects) with what each does in every mode (one key can do one
    thing while asking and another while recording)."""
    table = Table(box=None, show_header=False, padding=(0, 2, 0, 0))
    table.add_column(style="bold")
    table.add_column()
    rows: dict[str, list[str]] = {}
    for binding in bindings:
        if not binding.description or binding.action.endswith("help_quit"):
            continue
        said = rows.setdefault(app.get_key_display(binding), [])
        if binding.description not in said:
            said.append(binding.description)
    for key, said in rows.items():
        table.add_row(key, " / ".join(said))
    return table


class HelpScreen(ModalScreen[None]):
    """What every key does on the screen below, the typed answers, the joint keys and the
    gamepad. Escape, F1 or q closes it."""

    BINDINGS = [
        Binding("escape", "close", "close"),
        Binding("f1", "close", "close", show=False),
        Binding("q", "close", "close", show=False),
    ]
    DEFAULT_CSS = """
    HelpScreen { align: center middle; }
    HelpScreen > VerticalScroll {
        width: 90%; max-width: 100; height: 90%;
        border: thick $primary; background: $surface; padding: 0 1;
    }
    """

    def __init__(self, under: Screen, typed: list[tuple[str, str]] | None = None) -> None:
        super().__init__()
        self.under = under
        self.typed = typed or []

    def compose(self) -> ComposeResult:
        with VerticalScroll():
            yield Static(self.text(), id="help-text")

    def text(self) -> Any:
        from rich.console import Group

        parts: list[Any] = []
        if self.typed:
            parts.append(Text("Answers: type them, then Enter", style="bold underline"))
            table = Table(box=None, show_header=False, padding=(0, 2, 0, 0))
            table.add_column(style="bold")
            table.add_column()
            for what, meaning in self.typed:
                table.add_row(what, meaning)
            parts.append(table)
            parts.append(Text("(? in an empty answer box opens this help)\n", style="dim"))
        # the screen's own keys (not Textual's focus and copy keys, nor the answer box's
        # editing keys), then the app's
        parts.append(Text("Keys on this screen", style="bold underline"))
        shows = getattr(self.under, "help_shows", None)
        own = [
            b
            for b in type(self.under).BINDINGS
            if isinstance(b, Binding) and (shows is None or shows(b.action.split("(")[0]))
        ]
        parts.append(_bindings_table(own, self.app))
        parts.append(Text("\nEverywhere", style="bold underline"))
        app_keys = [b for _k, bs in self.app._bindings.key_to_bindings.items() for b in bs]
        parts.append(_bindings_table(app_keys, self.app))
        parts.append(
            Text("\nJoint keys while recording (Baxter SDK keyboard)", style="bold underline")
        )
        joints = Table(box=None, show_header=True, padding=(0, 2, 0, 0))
        joints.add_column("joint", style="bold")
        joints.add_column("+")
        joints.add_column("-")
        for name, plus, minus in joint_keys():
            joints.add_row(name, " ".join(plus), " ".join(minus))
        for key, action in other_keys():
            joints.add_row(key, action, "")
        parts.append(joints)
        parts.append(Text("a tap moves a joint 0.1 rad; a held key keeps it moving", style="dim"))
        parts.append(Text("\nGamepad (Baxter SDK joystick mapping)", style="bold underline"))
        for line in gamepad_lines():
            parts.append(Text(f"· {line}"))
        parts.append(Text("\nEscape closes this help.", style="dim"))
        return Group(*parts)

    def plain(self, width: int = 100) -> str:
        """The help as plain text (what a test or a transcript reads)."""
        import io

        from rich.console import Console

        console = Console(file=io.StringIO(), width=width, record=True, color_system=None)
        console.print(self.text())
        return console.export_text()

    def action_close(self) -> None:
        self.dismiss(None)
