"""The home screen: start an expert or a novice session, resume one, watch the demo."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import ModalScreen, Screen
from textual.widgets import DataTable, Footer, Header, Input, Label, OptionList, Select, Static
from textual.widgets.option_list import Option

from baxter_tutor.tui.driver import SessionRow, check_name, list_saved

WELCOME = (
    'A simulated Baxter learns the sign "Hello, please" from an expert\'s demonstrations, '
    "asks the expert about each part of the motion, and then teaches it to novices."
)

MENU = [
    ("new_expert", "New expert session", "e"),
    ("new_novice", "New novice session", "n"),
    ("resume", "Resume the selected session", "r"),
    ("demo", "Watch the bundled demo", "d"),
    ("quit", "Quit", "q"),
]


class NameDialog(ModalScreen[str | None]):
    """Ask for a new session's name (pre-filled with a free one)."""

    BINDINGS = [Binding("escape", "cancel", "cancel")]

    def __init__(self, title: str, default: str) -> None:
        super().__init__()
        self.title_text = title
        self.default = default

    def compose(self) -> ComposeResult:
        with Vertical(id="dialog"):
            yield Label(self.title_text, id="dialog-title")
            yield Input(value=self.default, id="dialog-name")
            yield Static("Enter starts · Escape cancels", id="dialog-help")

    def on_input_submitted(self, event: Input.Submitted) -> None:
        event.stop()
        name = event.value.strip()
        problem = check_name(name)
        if problem:
            self.query_one("#dialog-help", Static).update(problem)
            return
        self.dismiss(name)

    def action_cancel(self) -> None:
        self.dismiss(None)


class NoviceDialog(ModalScreen[dict[str, str] | None]):
    """Participant id, condition and the expert session to learn from."""

    BINDINGS = [Binding("escape", "cancel", "cancel")]

    def __init__(self, experts: list[str]) -> None:
        super().__init__()
        self.experts = experts

    def compose(self) -> ComposeResult:
        with Vertical(id="dialog"):
            yield Label("New novice session", id="dialog-title")
            yield Input(value="P01", id="participant", placeholder="participant id")
            yield Select(
                [("semantic: labels and tree", "semantic"), ("control: joints only", "control")],
                value="semantic",
                allow_blank=False,
                id="condition",
            )
            options = [(f"expert session {e}", e) for e in self.experts]
            options.append(("bundled demonstrations (unlabelled)", "-"))
            yield Select(options, value=options[0][1], allow_blank=False, id="source")
            yield Static("Enter in the id field starts · Escape cancels", id="dialog-help")

    def on_input_submitted(self, event: Input.Submitted) -> None:
        event.stop()
        self.dismiss(
            {
                "participant": event.value.strip() or "P01",
                "condition": str(self.query_one("#condition", Select).value),
                "source": str(self.query_one("#source", Select).value),
            }
        )

    def action_cancel(self) -> None:
        self.dismiss(None)


class HomeScreen(Screen):
    """Menu on the left, saved sessions on the right."""

    BINDINGS = [
        Binding("e", "app.new_expert", "new expert"),
        Binding("n", "app.new_novice", "new novice"),
        Binding("r", "resume", "resume"),
        Binding("d", "app.demo", "demo"),
        Binding("f5", "refresh", "refresh"),
        Binding("q", "app.quit", "quit"),
    ]

    def compose(self) -> ComposeResult:
        yield Header(show_clock=False)
        with Horizontal(id="home-body"):
            with Vertical(id="home-menu"):
                yield Static(WELCOME, id="welcome")
                yield OptionList(
                    *[
                        Option(Text.assemble((f" {key} ", "bold reverse"), f" {text}"), id=action)
                        for action, text, key in MENU
                    ],
                    id="menu",
                )
            with Vertical(id="home-sessions"):
                yield Label("Saved sessions", id="sessions-title")
                yield DataTable(id="sessions", cursor_type="row", zebra_stripes=True)
                yield Static("", id="sessions-note")
        yield Footer()

    def on_mount(self) -> None:
        table = self.query_one("#sessions", DataTable)
        table.add_columns("name", "kind", "state", "last change")
        self.sub_title = "home"
        self.action_refresh()
        self.query_one("#menu", OptionList).focus()

    def on_screen_resume(self) -> None:
        self.action_refresh()

    @property
    def rows(self) -> list[SessionRow]:
        return self._rows

    def action_refresh(self) -> None:
        app: Any = self.app
        self._rows = list_saved(app.sessions_dir)
        table = self.query_one("#sessions", DataTable)
        table.clear()
        for row in self._rows:
            table.add_row(row.name, row.kind, row.state, row.updated or "—", key=row.name)
        note = self.query_one("#sessions-note", Static)
        where = _shown_path(app.sessions_dir)
        if not self._rows:
            note.update(f"no saved sessions in {where}")
        else:
            bad = [r for r in self._rows if r.problem]
            note.update(
                f"{len(self._rows)} sessions in {where}"
                + (f"; {len(bad)} unreadable" if bad else "")
                + " · Enter or r resumes"
            )

    def selected_row(self) -> SessionRow | None:
        table = self.query_one("#sessions", DataTable)
        if not self._rows or table.cursor_row is None:
            return None
        if 0 <= table.cursor_row < len(self._rows):
            return self._rows[table.cursor_row]
        return None

    def action_resume(self) -> None:
        row = self.selected_row()
        if row is None:
            self.notify("no saved session to resume", severity="warning")
            return
        self.app.resume_session(row)  # type: ignore[attr-defined]

    def on_data_table_row_selected(self, event: DataTable.RowSelected) -> None:
        event.stop()
        self.action_resume()

    def on_option_list_option_selected(self, event: OptionList.OptionSelected) -> None:
        event.stop()
        action = event.option.id
        if action == "resume":
            self.action_resume()
        elif action == "quit":
            self.app.exit()
        else:
            getattr(self.app, f"action_{action}")()


def _shown_path(path: Path) -> str:
    """The sessions folder as the user would type it (relative to here when inside)."""
    try:
        return str(Path(path).resolve().relative_to(Path.cwd().resolve())) or "."
    except ValueError:
        return str(path)
