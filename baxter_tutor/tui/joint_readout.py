"""Each joint's angle drawn against its limits, updated from playback and teleop.

The update arrives as a coalescing :class:`JointReadout.Changed` message posted from the
worker that moved the arm, so a 100 Hz control loop never floods the UI.
"""

from __future__ import annotations

import numpy as np
from rich.text import Text
from textual.message import Message
from textual.widgets import Static

from baxter_tutor.robot.joints import LOWER, SHORT_NAMES, UPPER

BAR = 18


#: Characters of a line besides the bar: with the limits printed, and without.
WITH_LIMITS = 23
WITHOUT_LIMITS = 11


def fit(width: int) -> tuple[int, bool]:
    """The bar length and whether the limits are printed, for ``width`` characters (so a
    line never wraps): the limits go first, the bar keeps at least 4 cells."""
    if width - WITH_LIMITS >= 8:
        return min(BAR, width - WITH_LIMITS), True
    return max(4, min(BAR, width - WITHOUT_LIMITS)), False


def readout_text(
    q: np.ndarray, limited: tuple[str, ...] = (), bar: int = BAR, *, limits: bool = True
) -> Text:
    """One line per joint: name, a bar from lower to upper limit with a marker, the angle.

    ``q`` shape ``(7,)`` rad, in ``joints.SHORT_NAMES`` order. Joints in ``limited`` (at a
    limit this step) are shown in red. ``limits`` False leaves out the printed limits.
    """
    q = np.asarray(q, dtype=float)
    text = Text()
    for i, name in enumerate(SHORT_NAMES):
        frac = (q[i] - LOWER[i]) / (UPPER[i] - LOWER[i])
        pos = int(round(float(np.clip(frac, 0.0, 1.0)) * (bar - 1)))
        zero = int(round((0.0 - LOWER[i]) / (UPPER[i] - LOWER[i]) * (bar - 1)))
        cells = ["─"] * bar
        if 0 <= zero < bar:
            cells[zero] = "┼"
        cells[pos] = "█"
        colour = "red" if name in limited else "green"
        text.append(f"{name} ", style="bold")
        if limits:
            text.append(f"{LOWER[i]:+5.2f} ", style="dim")
        left, right = "".join(cells[:pos]), "".join(cells[pos + 1 :])
        text.append(left, style="dim")
        text.append(cells[pos], style=colour)
        text.append(right, style="dim")
        text.append(f" {UPPER[i]:+5.2f} " if limits else " ", style="dim")
        text.append(f"{q[i]:+6.3f}", style=colour)
        if i < len(SHORT_NAMES) - 1:
            text.append("\n")
    return text


class JointReadout(Static):
    """The seven joints of the arm against their limits. ``positions`` shape ``(7,)``."""

    DEFAULT_CSS = """
    JointReadout { height: 9; border: round $secondary; padding: 0 1; }
    """

    class Changed(Message):
        """New joint angles (shape ``(7,)``) for the readout; coalesces."""

        def __init__(self, positions: np.ndarray, limited: tuple[str, ...] = ()) -> None:
            super().__init__()
            self.positions = np.asarray(positions, dtype=float).copy()
            self.limited = limited

        def can_replace(self, message: Message) -> bool:
            return isinstance(message, JointReadout.Changed)

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__(id=id)
        self.positions = np.zeros(7)
        self.limited: tuple[str, ...] = ()
        self.border_title = "joints (rad)"
        self._fit = (BAR, True)

    def on_mount(self) -> None:
        self._draw()

    def on_resize(self) -> None:
        fitted = fit(self.content_size.width)
        if fitted != self._fit:
            self._fit = fitted
            self._draw()

    def _draw(self) -> None:
        bar, limits = self._fit
        # seven lines whatever the angles: no layout pass (it would be one per frame)
        text = readout_text(self.positions, self.limited, bar, limits=limits)
        self.update(text, layout=False)

    def show(self, positions: np.ndarray, limited: tuple[str, ...] = ()) -> None:
        """Draw ``positions`` (shape ``(7,)``); UI thread only."""
        self.positions = np.asarray(positions, dtype=float).copy()
        self.limited = tuple(limited)
        self._draw()

    def push(self, positions: np.ndarray, limited: tuple[str, ...] = ()) -> None:
        """Thread-safe: post the new angles to the readout."""
        self.post_message(self.Changed(positions, limited))

    def on_joint_readout_changed(self, message: Changed) -> None:
        message.stop()
        self.show(message.positions, message.limited)
