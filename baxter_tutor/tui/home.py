"""The home screen: start an expert or a novice session, resume one, watch the demo."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import ModalScreen, Screen
from textual.widgets import DataTable, Header, Input, Label, OptionList, Select, Static
from textual.widgets.option_list import Option

from baxter_tutor.common.text import safe_line
from baxter_tutor.tui.driver import SessionRow, check_name, list_saved
from baxter_tutor.tui.layout import KeyBar, TextBox

WELCOME = (
    'A simulated Baxter learns the sign "Hello, please" from an expert\'s demonstrations, '
    "asks the expert about each part of the motion, and then teaches it to novices."
)

MENU = [
    ("new_expert", "New expert session", "e"),
    ("new_novice", "New novice session", "n"),
    ("resume", "Resume the selected session", "r"),
    ("retention", "Retention test (selected row)", "t"),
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
            yield TextBox(value=self.default, id="dialog-name")
            yield Static("Enter starts · Escape cancels", id="dialog-help")

    def on_input_submitted(self, event: Input.Submitted) -> None:
        event.stop()
        name = event.value.strip()
        problem = check_name(name)
        if problem:
            self.query_one("#dialog-help", Static).update(Text(problem, style="bold red"))
            return
        self.dismiss(name)

    def action_cancel(self) -> None:
        self.dismiss(None)


NO_EXPERT = (
    "A novice session teaches what a finished expert session taught the robot, and there is "
    "none in {where} yet. Make one with `baxter-tutor expert --oracle` (the simulated expert "
    "answers on the bundled demonstrations, a few seconds), run one here (e on the home "
    'screen), or choose "make one now" below.'
)
ORACLE = "+oracle"
PROFICIENCY = [
    ("1 · never used a gamepad", "1"),
    ("2", "2"),
    ("3", "3"),
    ("4", "4"),
    ("5 · very well", "5"),
    ("Baxter asks at the start", "ask"),
]


class NoviceDialog(ModalScreen[dict[str, Any] | None]):
    """A new day-1 novice session: the finished expert session it teaches from, the
    participant id, the condition, the self-reported gamepad proficiency (1-5) and whether
    practice attempts get feedback (a teaching strategy, off as in the paper)."""

    BINDINGS = [Binding("escape", "cancel", "cancel")]

    def __init__(self, experts: list[str], *, where: str = "sessions", root: Path | None = None):
        super().__init__()
        self.experts = experts
        self.where = where
        self.root = root

    def compose(self) -> ComposeResult:
        with Vertical(id="dialog"):
            yield Label("New novice session", id="dialog-title")
            if not self.experts:
                yield Static(NO_EXPERT.format(where=self.where), id="no-expert")
            options = [(f"teach from expert session {e}", e) for e in self.experts]
            options.append(("make one now: the simulated expert on the bundled demos", ORACLE))
            yield Select(options, value=options[0][1], allow_blank=False, id="expert")
            yield TextBox(value="P01", id="participant", placeholder="participant id")
            yield Select(
                [
                    ("semantic: labels and tree", "semantic"),
                    ("control: the whole task, no labels", "control"),
                ],
                value="semantic",
                allow_blank=False,
                id="condition",
            )
            yield Select(
                PROFICIENCY, prompt="self-reported gamepad proficiency (1-5)", id="proficiency"
            )
            yield Select(
                [
                    ("no feedback after practice (the paper's protocol)", ""),
                    ("feedback after practice: what was furthest off", "practice-feedback"),
                ],
                value="",
                allow_blank=False,
                id="strategies",
            )
            yield Static(
                "Tab moves between fields · Enter in the id field starts · Escape cancels",
                id="dialog-help",
            )

    def on_mount(self) -> None:
        self.query_one("#participant", Input).focus()

    def answer(self) -> dict[str, Any] | str:
        """The chosen options, or why they cannot start a session."""
        from baxter_tutor.tui.driver import novice_name

        participant = self.query_one("#participant", Input).value.strip()
        if not participant:
            return "type the participant's id"
        name, problem = novice_name(participant)
        if problem:
            return problem
        if self.root is not None and (Path(self.root) / name).exists():
            return f"session {name} exists already: resume it from the table (Escape)"
        select = self.query_one("#proficiency", Select)
        prof = select.value
        if select.is_blank():
            return "choose the self-reported gamepad proficiency (1 to 5)"
        return {
            "name": name,
            "participant": participant,
            "condition": str(self.query_one("#condition", Select).value),
            "expert": str(self.query_one("#expert", Select).value),
            "proficiency": None if prof == "ask" else int(str(prof)),
            "strategies": tuple(x for x in [str(self.query_one("#strategies", Select).value)] if x),
        }

    def on_input_submitted(self, event: Input.Submitted) -> None:
        event.stop()
        result = self.answer()
        if isinstance(result, str):
            self.query_one("#dialog-help", Static).update(Text(result, style="bold red"))
            return
        self.dismiss(result)

    def action_cancel(self) -> None:
        self.dismiss(None)


class RetentionDialog(ModalScreen[str | None]):
    """Before a retention test: who, when day 1 was, the gap so far (warned when it is
    below the minimum). Dismissed with ``"retention"``, ``"view"`` (day 1) or None."""

    BINDINGS = [
        Binding("enter", "choose('retention')", "retention test"),
        Binding("t", "choose('retention')", "retention test", show=False),
        Binding("v", "choose('view')", "view day 1"),
        Binding("escape", "choose('')", "cancel"),
    ]

    def __init__(self, info: Any) -> None:
        super().__init__()
        self.info = info

    def compose(self) -> ComposeResult:
        i = self.info
        text = Text()
        text.append(
            f"Participant {i.participant} ({i.condition} condition) finished day 1 "
            f"in session {i.day1}."
        )
        if i.gap_days is not None:
            text.append(f"\nThe day-1 performance was recorded {i.gap_days:.1f} days ago.")
        if i.too_soon:
            text.append(
                f"\nWarning: that is less than the minimum of {i.min_gap_days:g} days (the "
                "paper's retention test came at least two days later). The test can run; the "
                "real gap is recorded.",
                style="bold red",
            )
        text.append(
            "\n\nThe retention test shows the instructions only and records one performance."
        )
        with Vertical(id="dialog"):
            yield Label("Retention test", id="dialog-title")
            yield Static(text, id="retention-text")
            yield Static(
                "Enter starts the retention test · v views day 1 · Escape cancels",
                id="dialog-help",
            )

    def action_choose(self, what: str) -> None:
        self.dismiss(what or None)


class HomeScreen(Screen):
    """Menu on the left, saved sessions on the right."""

    BINDINGS = [
        Binding("e", "app.new_expert", "new expert"),
        Binding("n", "app.new_novice", "new novice"),
        Binding("r", "resume", "resume"),
        Binding("t", "retention", "retention test"),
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
        yield KeyBar()

    def on_mount(self) -> None:
        table = self.query_one("#sessions", DataTable)
        table.add_columns("name", "kind", "about", "state", "last change")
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
            state = f"{row.state} · t: retention test" if row.offers_retention else row.state
            # names and ids come from disk: plain text, control characters escaped
            cells = (row.name, row.kind, row.about, state, row.updated or "—")
            table.add_row(*(Text(safe_line(c)) for c in cells), key=row.name)
        note = self.query_one("#sessions-note", Static)
        where = _shown_path(app.sessions_dir)
        if not self._rows:
            note.update(f"no saved sessions in {where}")
        else:
            bad = [r for r in self._rows if r.problem]
            n = len(self._rows)
            note.update(
                f"{n} {'session' if n == 1 else 'sessions'} in {where}"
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

    def action_retention(self) -> None:
        row = self.selected_row()
        if row is None:
            self.notify("no saved session selected", severity="warning")
            return
        self.app.retention_for(row)  # type: ignore[attr-defined]

    def on_data_table_row_selected(self, event: DataTable.RowSelected) -> None:
        event.stop()
        self.action_resume()

    def on_option_list_option_selected(self, event: OptionList.OptionSelected) -> None:
        event.stop()
        action = event.option.id
        if action == "resume":
            self.action_resume()
        elif action == "retention":
            self.action_retention()
        elif action == "quit":
            app: Any = self.app  # BaxterTutorApp: its quit says how to resume
            app.action_quit()
        else:
            getattr(self.app, f"action_{action}")()


def _shown_path(path: Path) -> str:
    """The sessions folder as the user would type it (relative to here when inside)."""
    try:
        return str(Path(path).resolve().relative_to(Path.cwd().resolve())) or "."
    except ValueError:
        return str(path)
