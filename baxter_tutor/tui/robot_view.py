"""The simulated Baxter drawn in the terminal with half-block characters.

Each character cell shows two picture pixels: the upper one as the foreground colour of
``▀`` and the lower one as its background. The picture is rendered by PyBullet's tiny
renderer at exactly the widget's size (``width`` x ``2 * height`` pixels), so nothing is
scaled. Rendering happens in thread workers; a finished picture reaches the widget as a
:class:`RobotView.FrameReady` message, which coalesces: when frames arrive faster than the
UI draws, only the newest is drawn.
"""

from __future__ import annotations

import threading
from functools import lru_cache

import numpy as np
from rich.color import Color
from rich.segment import Segment
from rich.style import Style
from textual import work
from textual.containers import Vertical
from textual.message import Message
from textual.strip import Strip
from textual.widget import Widget
from textual.widgets import Static

from baxter_tutor.tui.simhost import SimHost

HALF = "▀"


@lru_cache(maxsize=65536)
def _style(key: int) -> Style:
    """The style of one cell from its packed colours (top RGB << 24 | bottom RGB)."""
    top, bottom = key >> 24, key & 0xFFFFFF
    return Style(
        color=Color.from_rgb(top >> 16, (top >> 8) & 255, top & 255),
        bgcolor=Color.from_rgb(bottom >> 16, (bottom >> 8) & 255, bottom & 255),
    )


#: Cell rows already converted, by the bytes of their two pixel rows. While the arm moves,
#: most rows of a picture (background, torso, the other arm) are the same as in the picture
#: before, so most rows are found here instead of being converted again.
_ROW_CACHE: dict[bytes, Strip] = {}
ROW_CACHE_SIZE = 2048


def image_to_strips(image: np.ndarray) -> list[Strip]:
    """Half-block strips of an RGB picture, shape ``(h, w, 3)`` uint8: ``ceil(h / 2)`` strips
    of ``w`` cells each (an odd last row is paired with black).

    Colours are lightly quantised (2 low bits dropped) so neighbouring cells share a style;
    runs of equal cells become one segment; rows seen recently come from a cache. The runs of
    the whole picture are found in one pass of array operations, so the Python work is one
    segment per run of a row not in the cache. Pure function of the picture, safe to call in
    a worker thread (strips are immutable).
    """
    img = np.asarray(image, dtype=np.uint8)
    h, w, _ = img.shape
    if h % 2:
        img = np.concatenate([img, np.zeros((1, w, 3), np.uint8)], axis=0)
    q = (img >> 2).astype(np.int64) << 2
    rgb = (q[..., 0] << 16) | (q[..., 1] << 8) | q[..., 2]  # (h, w)
    keys = (rgb[0::2] << 24) | rgb[1::2]  # (rows, w): top and bottom pixel of each cell
    rows = keys.shape[0]
    cache = _ROW_CACHE
    raw = keys.tobytes()
    step = w * keys.itemsize
    found = [cache.get(raw[r * step : (r + 1) * step]) for r in range(rows)]
    missing = [r for r in range(rows) if found[r] is None]
    if missing:
        sub = keys[missing]  # (m, w)
        starts = np.ones(sub.shape, dtype=bool)
        starts[:, 1:] = sub[:, 1:] != sub[:, :-1]
        r_idx, c_idx = np.nonzero(starts)  # row-major: the runs of each row in order
        ends = np.empty_like(c_idx)
        ends[:-1] = c_idx[1:]
        ends[-1] = w
        ends[:-1][r_idx[1:] != r_idx[:-1]] = w  # a row's last run ends at the edge
        values = sub[r_idx, c_idx].tolist()
        lengths = (ends - c_idx).tolist()
        bounds = np.searchsorted(r_idx, np.arange(len(missing) + 1)).tolist()
        if len(cache) + len(missing) > ROW_CACHE_SIZE:
            cache.clear()
        for k, r in enumerate(missing):
            lo, hi = bounds[k], bounds[k + 1]
            runs = zip(values[lo:hi], lengths[lo:hi], strict=True)
            strip = Strip([Segment(HALF * n, _style(v)) for v, n in runs], w)
            cache[raw[r * step : (r + 1) * step]] = strip
            found[r] = strip
    return [strip for strip in found if strip is not None]


class RobotView(Widget):
    """The robot picture. ``host`` is the shared :class:`SimHost`; ``frames_shown`` counts
    the pictures actually drawn (the benchmark reads it)."""

    DEFAULT_CSS = """
    RobotView { width: 1fr; height: 1fr; min-height: 6; }
    """

    class FrameReady(Message):
        """A rendered picture, shape ``(h, w, 3)`` uint8, for this view, with its half-block
        strips already built (in the sender's thread, so the UI thread only swaps them)."""

        def __init__(self, image: np.ndarray, strips: list[Strip] | None = None) -> None:
            super().__init__()
            self.image = image
            self.strips = strips if strips is not None else image_to_strips(image)

        def can_replace(self, message: Message) -> bool:
            return isinstance(message, RobotView.FrameReady)

    def __init__(self, host: SimHost, *, id: str | None = None) -> None:
        super().__init__(id=id)
        self.host = host
        self._strips: list[Strip] = []
        self.frames_shown = 0
        self.frames_posted = 0
        self._count_lock = threading.Lock()
        self._cells = (1, 1)  # content size in cells, set on the UI thread

    # -------------------------------------------------------------- rendering (any thread)
    def pixel_size(self) -> tuple[int, int]:
        """The picture size that fills the widget: (width, 2 * height) pixels, as of its
        last resize. (Read from worker threads: asking Textual for the widget's region there
        may lay the screen out off the UI thread, which fails; the UI thread records it.)"""
        width, height = self._cells
        return max(1, width), max(2, 2 * height)

    def capture(self) -> np.ndarray:
        """Render the arm now at the widget's pixel size (call from a worker thread)."""
        w, h = self.pixel_size()
        return self.host.render(w, h)

    def push(self, image: np.ndarray) -> None:
        """Hand a picture to the UI (thread-safe; coalesces with frames not yet drawn)."""
        with self._count_lock:
            self.frames_posted += 1
        self.post_message(self.FrameReady(image))

    def render_now(self) -> None:
        """Render and push one picture (call from a worker thread)."""
        self.push(self.capture())

    @work(thread=True, exclusive=True, group="robot-view-refresh")
    def request_frame(self) -> None:
        """Render one picture in a thread worker (after a resize or a jump of the arm)."""
        self.render_now()

    # -------------------------------------------------------------- UI thread
    def on_mount(self) -> None:
        self._cells = tuple(self.content_size)  # type: ignore[assignment]
        self.request_frame()

    def on_resize(self) -> None:
        self._cells = tuple(self.content_size)  # type: ignore[assignment]
        self.request_frame()

    def on_robot_view_frame_ready(self, message: FrameReady) -> None:
        message.stop()
        self._strips = message.strips
        self.frames_shown += 1
        self.refresh()

    def render_line(self, y: int) -> Strip:
        width = self.content_size.width
        if y < len(self._strips):
            strip = self._strips[y]
            if strip.cell_length == width:  # the usual case: drawn at this size
                return strip
            return strip.crop_extend(0, width, self.rich_style)
        return Strip.blank(width, self.rich_style)


class RobotPanel(Vertical):
    """The robot view with the current segment's label beside (under) it."""

    DEFAULT_CSS = """
    RobotPanel { height: 1fr; }
    RobotPanel > #segment-label { height: 2; padding: 0 1; }
    """

    def __init__(self, host: SimHost, *, id: str | None = None) -> None:
        super().__init__(id=id)
        self.host = host

    def compose(self):
        yield RobotView(self.host, id="robot-view")
        yield Static("", id="segment-label")

    @property
    def view(self) -> RobotView:
        return self.query_one(RobotView)

    def show_label(self, text: str) -> None:
        """Set the caption (``""`` clears it); UI thread only."""
        self.query_one("#segment-label", Static).update(text)
