"""Giving a session an input off the UI loop, one at a time, in order.

Every input is journalled with an fsync and the session's files are rewritten atomically
before the effects come back (tens of milliseconds, more on a busy disk), so a screen hands
the call to :meth:`Feeder.feed`: a thread worker runs it and posts :class:`Fed` back. Inputs
given meanwhile wait in a queue and go in the order they were given.
"""

from __future__ import annotations

import threading
from collections import deque
from collections.abc import Callable
from typing import Any

from textual import work
from textual.message import Message


class Fed(Message):
    """The effects of one input, or why it was refused (``error``)."""

    def __init__(self, effects: list[Any], error: str | None, what: str) -> None:
        super().__init__()
        self.effects = effects
        self.error = error
        self.what = what


class Feeder:
    """Mixin for a screen: :meth:`feed` runs session calls in a worker, in order; the
    screen's :meth:`fed` gets each result on the UI thread."""

    feeding = False

    def _init_feeder(self) -> None:
        self._feed_queue: deque[tuple[Callable[..., Any], tuple[Any, ...], str]] = deque()
        self.feeding = False
        self._feed_guard = threading.Lock()
        self._feed_running = False
        self._feed_closer: Callable[[], None] | None = None

    def feed(self, call: Callable[..., Any], *args: Any, what: str = "") -> None:
        """Run ``call(*args)`` (a session input) after the inputs given before it."""
        self._feed_queue.append((call, args, what))
        if not self.feeding:
            self._feed_next()

    def _feed_next(self) -> None:
        if self._feed_queue:
            self.feeding = True
            call, args, what = self._feed_queue.popleft()
            with self._feed_guard:
                self._feed_running = True
            self._feed_worker(call, args, what)

    def close_when_idle(self, close: Callable[[], None]) -> None:
        """Drop the inputs not started yet and run ``close`` (release the session) now, or,
        while an input is being written, right after it in that worker: a session is never
        closed under an input, and the UI never waits for one."""
        self._feed_queue.clear()
        with self._feed_guard:
            if self._feed_running:
                self._feed_closer = close
                return
        close()

    @work(thread=True, group="feed", exit_on_error=False)
    def _feed_worker(self, call: Callable[..., Any], args: tuple[Any, ...], what: str) -> None:
        from baxter_tutor.common.errors import BaxterTutorError

        try:
            effects = list(call(*args))
        except BaxterTutorError as err:
            result = Fed([], str(err), what)
        except Exception as err:  # noqa: BLE001 - shown in the chat; the journal has the input
            result = Fed([], f"{type(err).__name__}: {err}", what)
        else:
            result = Fed(effects, None, what)
        finally:
            with self._feed_guard:
                self._feed_running = False
                closer, self._feed_closer = self._feed_closer, None
            if closer is not None:
                closer()
        self.post_message(result)  # type: ignore[attr-defined]

    def on_fed(self, message: Fed) -> None:
        message.stop()
        self.feeding = False
        self.fed(message)
        self._feed_next()

    def fed(self, message: Fed) -> None:
        """One input's result (UI thread)."""
