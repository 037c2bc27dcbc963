"""The dialogue as a chat: the robot's exact phrases, the person's answers, notes.

A :class:`~textual.widgets.RichLog` wraps each entry once, at the width it has when the entry
is written; a chat that stays readable after the terminal is resized has to wrap again. So the
chat keeps every entry as Rich text and rewrites them all whenever its width changes.
"""

from __future__ import annotations

from rich.text import Text
from textual.events import Resize
from textual.widgets import RichLog

from baxter_tutor.common.text import safe_block, safe_line


class ChatLog(RichLog):
    """A scrolling chat. ``entries`` keeps the plain text of every entry (tests read it)."""

    DEFAULT_CSS = """
    ChatLog { height: 1fr; border: round $primary; padding: 0 1; }
    """

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__(id=id, wrap=True, markup=False, highlight=False, min_width=10)
        self.entries: list[str] = []
        self._texts: list[Text] = []
        self._wrapped_at = 0
        self.border_title = "dialogue"

    def _write(self, entry: Text, plain: str) -> None:
        self.entries.append(plain)
        self._texts.append(entry)
        self.write(entry)

    def robot(self, text: str) -> None:
        """A robot utterance, written exactly as the dialogue said it (a label read from a
        session's files shown with its control characters escaped)."""
        text = safe_line(text)
        self._write(Text.assemble(("Baxter: ", "bold cyan"), text), f"Baxter: {text}")

    def expert(self, text: str) -> None:
        """What the person answered, control characters shown as escapes (a terminal
        would obey them)."""
        text = safe_line(text)
        self._write(Text.assemble(("You: ", "bold yellow"), text), f"You: {text}")

    def note(self, text: str) -> None:
        """A log line that is not spoken (skipped segments, saves, recordings)."""
        text = safe_block(text)
        self._write(Text(f"· {text}", style="dim italic"), f"· {text}")

    def on_resize(self, event: Resize) -> None:
        """Wrap every entry again at the new width. (Textual also runs RichLog's own
        handler after this one: on the first size it writes what was written before.)"""
        width = event.size.width
        if not width or width == self._wrapped_at:
            return
        first = self._wrapped_at == 0
        self._wrapped_at = width
        if first:
            return
        self.clear()
        for entry in self._texts:
            self.write(entry, scroll_end=False)
        self.scroll_end(animate=False)  # the newest lines are the ones that matter
