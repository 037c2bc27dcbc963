"""The dialogue as a chat: the robot's exact phrases, the expert's answers, notes."""

from __future__ import annotations

from rich.text import Text
from textual.widgets import RichLog


class ChatLog(RichLog):
    """A scrolling chat. ``entries`` keeps the plain text of every entry (tests read it)."""

    DEFAULT_CSS = """
    ChatLog { height: 1fr; border: round $primary; padding: 0 1; }
    """

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__(id=id, wrap=True, markup=False, highlight=False, min_width=20)
        self.entries: list[str] = []
        self.border_title = "dialogue"

    def _add(self, who: str, text: str, style: str) -> None:
        line = f"{who}{text}"
        self.entries.append(line)
        entry = Text()
        entry.append(who, style=style)
        entry.append(text)
        self.write(entry)

    def robot(self, text: str) -> None:
        """A robot utterance, written exactly as the dialogue said it."""
        self._add("Baxter: ", text, "bold cyan")

    def expert(self, text: str) -> None:
        """What the person answered."""
        self._add("You: ", text, "bold yellow")

    def note(self, text: str) -> None:
        """A log line that is not spoken (skipped segments, saves, recordings)."""
        self.entries.append(f"· {text}")
        self.write(Text(f"· {text}", style="dim italic"))
