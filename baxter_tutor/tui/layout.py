"""What the expert and novice screens share: the answer box and the side panels.

**Typing.** While a question is asked the answer box has the focus and nothing else can take
it, so every printable key is typed; commands are on keys a word never contains (ctrl+...,
F1, Escape, arrows). The one exception is ``?`` in an *empty* box, which opens the help: no
answer starts with a question mark (the dialogue refuses ``?`` in a name).

**Layout.** Wide terminals show the tree, the robot view and the joint readout side by side
beside the conversation. Below :data:`NARROW` columns the side shrinks to one panel at a time
under a row of tabs (ctrl+t or a click switches), so at 80 x 24 the question, its hint and the
answer box keep their lines.
"""

from __future__ import annotations

from typing import Any

from textual import events
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import Screen
from textual.widget import Widget
from textual.widgets import Footer, Input, Tab, Tabs

from baxter_tutor.common.text import control_characters
from baxter_tutor.tui.joint_readout import JointReadout
from baxter_tutor.tui.robot_view import RobotPanel

#: The keys every session screen ends its bindings with: the side panels, the chat's
#: scrolling and going home.
SESSION_KEYS = [
    Binding("ctrl+t", "next_panel", "panel"),
    Binding("pageup", "scroll_chat(-1)", "scroll up", show=False),
    Binding("pagedown", "scroll_chat(1)", "scroll down", show=False),
    Binding("ctrl+w", "go_home", "home", priority=True),
]

#: Below this many columns the side panels become tabs.
NARROW = 120


class TextBox(Input):
    """An input that refuses control and invisible formatting characters (a pasted escape
    sequence, a newline, U+202E), as the command line refuses them in ids and labels
    (:func:`baxter_tutor.common.text.control_characters`): nothing is typed and the screen
    says why. What gets in by other ways is still checked where it is used (the session
    name rule, the participant rule, the dialogue's label check)."""

    refused: tuple[str, ...] = ()

    def replace(self, text: str, start: int, end: int) -> None:
        bad = control_characters(text)
        if bad:
            self.refused = tuple(bad)
            self.notify(
                f"not typed: the text holds control characters ({', '.join(bad)}); "
                "names and ids cannot contain them",
                severity="error",
                timeout=8,
            )
            return
        super().replace(text, start, end)


class AnswerBox(TextBox):
    """The answer input: ``?`` while it is empty opens the help instead of being typed."""

    async def _on_key(self, event: events.Key) -> None:
        if event.character == "?" and not self.value:
            event.stop()
            event.prevent_default()
            self.app.action_help()  # type: ignore[attr-defined]
            return
        await super()._on_key(event)


class KeyBar(Footer):
    """Textual's footer, rebuilt only when the keys it shows change. (The stock footer makes
    a widget per key again at every focus change; at start-up that is most of the screen's
    own cost.)"""

    _shown: tuple[tuple[str, str, bool], ...] | None = None

    def bindings_changed(self, screen: Screen) -> None:
        shown = tuple(
            (key, active.binding.description, active.enabled)
            for key, active in screen.active_bindings.items()
            if active.binding.show
        )
        if shown == self._shown:
            return
        self._shown = shown
        super().bindings_changed(screen)


def side_panels(host: Any, tree: Widget | None) -> ComposeResult:
    """The side: tabs (narrow only), the tree (when given), the robot view and joints."""
    names = (["tree"] if tree is not None else []) + ["robot", "joints"]
    tabs = Tabs(*[Tab(n, id=f"tab-{n}") for n in names], active="tab-robot", id="side-tabs")
    tabs.can_focus = False
    with Vertical(id="side"):
        yield tabs
        with Horizontal(id="side-body"):
            if tree is not None:
                tree.can_focus = False
                yield tree
            with Vertical(id="robot-side"):
                yield RobotPanel(host, id="robot")
                yield JointReadout(id="joints")


class SidePanels:
    """Mixin for a screen composed with :func:`side_panels`: the wide/narrow switch, and the
    footer's refresh when the keys on offer change."""

    narrow = False
    _footer_for: tuple[Any, ...] = ()

    def footer_key(self) -> tuple[Any, ...]:
        """What the footer's keys depend on (the screen's mode)."""
        return (getattr(self, "mode", ""), self.narrow)

    def _refresh_footer(self) -> None:
        """Rebuild the footer only when the keys on offer change: a rebuild makes a widget
        per key, and answering must not pay for that every time."""
        key = self.footer_key()
        if key != self._footer_for:
            self._footer_for = key
            self.refresh_bindings()  # type: ignore[attr-defined]

    def on_resize(self, event: events.Resize) -> None:
        narrow = event.size.width < NARROW
        if narrow != self.narrow:
            self.narrow = narrow
            self.set_class(narrow, "-narrow")  # type: ignore[attr-defined]
            self._refresh_footer()
        self._show_panels()

    def on_tabs_tab_activated(self, event: Tabs.TabActivated) -> None:
        event.stop()
        self._show_panels()

    def action_next_panel(self) -> None:
        """ctrl+t: the next side panel (narrow layout)."""
        tabs = self.query_one("#side-tabs", Tabs)  # type: ignore[attr-defined]
        tabs.action_next_tab()

    @property
    def side_panel(self) -> str:
        """The tab shown in the narrow layout: ``tree``, ``robot`` or ``joints``."""
        tabs = self.query_one("#side-tabs", Tabs)  # type: ignore[attr-defined]
        active = tabs.active or "tab-robot"
        return active.removeprefix("tab-")

    def _show_panels(self) -> None:
        q = self.query_one  # type: ignore[attr-defined]
        trees = self.query("#side-body > #tree")  # type: ignore[attr-defined]
        has_tree = bool(trees) and getattr(self, "tree_wanted", True)
        panel = self.side_panel
        wide = not self.narrow
        if trees:
            trees.first().display = has_tree and (wide or panel == "tree")
        q("#robot-side").display = wide or panel in ("robot", "joints")
        q("#robot").display = wide or panel == "robot"
        q("#joints").display = wide or panel == "joints"
        tabs = q("#side-tabs", Tabs)
        tabs.display = self.narrow
        if trees:
            tree_tab = tabs.query("#tab-tree")
            if tree_tab:
                tree_tab.first().display = has_tree
            if not has_tree and panel == "tree":
                tabs.active = "tab-robot"
