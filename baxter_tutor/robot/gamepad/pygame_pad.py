"""The pygame gamepad: :class:`PygameGamepad` (a :class:`baxter_tutor.robot.ports.Gamepad`) and a
background :class:`GamepadReader` thread with hot-plug.

pygame is imported only here, and only when a pad is created.

Threading (see ``docs/gamepad.md``): SDL wants its event queue pumped from the thread that
initialised the video subsystem. We never open a window (the video driver is ``dummy``), and
measured headless on Linux, initialising and pumping from a non-main thread works. The safe
rule, and the one :class:`GamepadReader` follows when given a factory, is: create the pad, poll
it and close it all in the reader thread, and nowhere else.
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable
from dataclasses import replace
from typing import Any, cast

from baxter_tutor.common.errors import DeviceError
from baxter_tutor.robot.gamepad.mapping import CONTROLLERS, detect_controller
from baxter_tutor.robot.ports import Gamepad, GamepadState

_pygame: Any = None


def init_pygame() -> Any:
    """Import pygame and start its display (dummy driver, no window) and joystick modules.

    The event queue needs the video subsystem; the ``dummy`` driver gives it without a window
    and without a display server. Background joystick events are allowed because there is no
    window to have focus. Returns the pygame module.
    """
    global _pygame
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
    os.environ.setdefault("SDL_JOYSTICK_ALLOW_BACKGROUND_EVENTS", "1")
    import pygame

    try:
        if not pygame.display.get_init():
            pygame.display.init()
        if not pygame.joystick.get_init():
            pygame.joystick.init()
    except pygame.error as exc:
        raise DeviceError(
            f"cannot start SDL for the gamepad: {exc}",
            hint="set SDL_VIDEODRIVER=dummy, or use the keyboard keys instead",
        ) from None
    # Only joystick events matter; blocking the rest keeps wait() from waking for nothing.
    pygame.event.set_blocked(None)
    pygame.event.set_allowed(_joy_event_types(pygame))
    _pygame = pygame
    return pygame


def _joy_event_types(pygame: Any) -> list[int]:
    return [
        pygame.JOYAXISMOTION,
        pygame.JOYBUTTONDOWN,
        pygame.JOYBUTTONUP,
        pygame.JOYHATMOTION,
        pygame.JOYBALLMOTION,
        pygame.JOYDEVICEADDED,
        pygame.JOYDEVICEREMOVED,
    ]


def shutdown_pygame() -> None:
    """Quit pygame's joystick and display modules (call from the thread that started them)."""
    global _pygame
    if _pygame is not None:
        _pygame.joystick.quit()
        _pygame.display.quit()
        _pygame = None


class PygameGamepad:
    """A pygame joystick as a :class:`baxter_tutor.robot.ports.Gamepad`, with hot-plug.

    ``index`` is the device index preferred at start; when it is absent the first pad found is
    used. Later pads are opened but ignored (reported as "second gamepad ... ignored") until the
    active one is unplugged, when the next becomes active. ``mapping`` is ``"auto"`` (detect the
    layout from the pad's name) or one of ``xbox``, ``logitech``, ``ps3``; see :attr:`controller`.

    Call every method from one thread (the one that created it).
    """

    def __init__(self, index: int = 0, *, mapping: str = "auto") -> None:
        if mapping not in ("auto", *CONTROLLERS):
            raise ValueError(f"mapping must be auto or one of {CONTROLLERS}, not {mapping!r}")
        self.mapping = mapping
        self._pg = init_pygame()
        self._pads: dict[int, Any] = {}  # instance id -> pygame Joystick
        self._names: dict[int, str] = {}
        self._active: int | None = None
        self._events: list[str] = []
        count = self._pg.joystick.get_count()
        for i in [index, *range(count)]:
            if 0 <= i < count:
                self._open(i)
        if self._active is None:
            self._events.append("no gamepad connected; plug one in or use the keyboard keys")

    # ------------------------------------------------------------------ devices
    @property
    def name(self) -> str:
        """The active pad's name, '' when none."""
        return "" if self._active is None else self._names[self._active]

    @property
    def connected(self) -> bool:
        return self._active is not None

    @property
    def controller(self) -> str:
        """The layout for the active pad: the fixed ``mapping``, or detected from its name."""
        return detect_controller(self.name) if self.mapping == "auto" else self.mapping

    def _open(self, device_index: int) -> None:
        pg = self._pg
        try:
            js = pg.joystick.Joystick(device_index)
            js.init()
            iid = js.get_instance_id()
            name = js.get_name()
        except pg.error as exc:
            self._events.append(f"could not open gamepad {device_index}: {exc}")
            return
        if iid in self._pads:
            return
        self._pads[iid] = js
        self._names[iid] = name
        if self._active is None:
            self._active = iid
            self._events.append(f"gamepad connected: {name}")
        else:
            self._events.append(f"second gamepad ignored: {name} (using {self.name})")

    def _remove(self, instance_id: int) -> None:
        js = self._pads.pop(instance_id, None)
        if js is None:
            return
        name = self._names.pop(instance_id)
        try:
            js.quit()
        except self._pg.error:
            pass
        if instance_id != self._active:
            self._events.append(f"second gamepad unplugged: {name}")
            return
        self._active = next(iter(self._pads), None)
        if self._active is None:
            self._events.append(f"gamepad unplugged: {name}")
        else:
            self._events.append(f"gamepad unplugged: {name}; using {self.name} now")

    def _handle(self, event: Any) -> bool:
        """Apply one pygame event; True when it changed the active pad's state or the pads."""
        pg = self._pg
        if event.type == pg.JOYDEVICEADDED:
            before = len(self._pads)
            self._open(event.device_index)
            return len(self._pads) != before
        if event.type == pg.JOYDEVICEREMOVED:
            before = len(self._pads)
            self._remove(event.instance_id)
            return len(self._pads) != before
        return getattr(event, "instance_id", None) == self._active and self._active is not None

    # ------------------------------------------------------------------ Gamepad protocol
    def pump(self) -> bool:
        """Handle every queued event; True when any changed the state."""
        changed = False
        for event in self._pg.event.get():
            changed = self._handle(event) or changed
        return changed

    def wait(self, timeout: float) -> bool:
        """Block up to ``timeout`` s for input; True as soon as an event changed the state.

        Lets a reader sleep between control ticks yet notice input within about a millisecond
        (SDL polls the devices every millisecond while waiting).
        """
        ms = int(timeout * 1000)
        if ms < 1:  # SDL waits in whole milliseconds: sleep the remainder instead of spinning
            changed = self.pump()
            if not changed and timeout > 0:
                time.sleep(timeout)
            return changed
        event = self._pg.event.wait(ms)
        if event.type == self._pg.NOEVENT:
            return False
        changed = self._handle(event)
        return self.pump() or changed

    def poll(self) -> GamepadState:
        """Pump events and return the active pad's state (events since the last poll included)."""
        self.pump()
        events, self._events = tuple(self._events), []
        if self._active is None:
            return GamepadState(connected=False, events=events)
        js = self._pads[self._active]
        return GamepadState(
            axes=tuple(js.get_axis(i) for i in range(js.get_numaxes())),
            buttons=tuple(bool(js.get_button(i)) for i in range(js.get_numbuttons())),
            hats=tuple(tuple(js.get_hat(i)) for i in range(js.get_numhats())),
            connected=True,
            name=self.name,
            events=events,
        )

    def close(self) -> None:
        """Release every opened pad (pygame itself stays initialised; see shutdown_pygame)."""
        for js in self._pads.values():
            try:
                js.quit()
            except self._pg.error:
                pass
        self._pads.clear()
        self._names.clear()
        self._active = None


class GamepadReader:
    """Reads a gamepad in a background thread and hands out its state at a fixed rate.

    ``pad_or_factory`` is a :class:`Gamepad` or a zero-argument callable making one; a factory
    is called inside the thread (so SDL is started, pumped and closed by one thread) and the pad
    it made is closed when the reader stops.

    ``on_state(state)`` is called every ``1/hz`` s (100 Hz: one control period) from the reader
    thread: drive the arm and the recorder from it. ``on_input(state)``, if given, is called as
    soon as input arrives between ticks (within about 1 ms) for consumers that want the lowest
    latency; its states carry no events (those go to the next ``on_state`` call, so each event
    reaches ``on_state`` exactly once). An exception in a callback is kept and re-raised by
    :meth:`stop`; the reader keeps running meanwhile.
    """

    def __init__(
        self,
        pad_or_factory: Gamepad | Callable[[], Gamepad],
        on_state: Callable[[GamepadState], None],
        hz: float = 100.0,
        *,
        on_input: Callable[[GamepadState], None] | None = None,
    ) -> None:
        if hz <= 0:
            raise ValueError("hz must be positive")
        self._source = pad_or_factory
        self._owns = isinstance(pad_or_factory, type) or not isinstance(pad_or_factory, Gamepad)
        self.on_state = on_state
        self.on_input = on_input
        self.period = 1.0 / hz
        self.pad: Gamepad | None = None
        self.latest: GamepadState = GamepadState(connected=False)
        self.ticks = 0
        self._stop = threading.Event()
        self._ready = threading.Event()
        self._errors: list[BaseException] = []
        self._thread = threading.Thread(target=self._run, name="gamepad-reader", daemon=True)

    def start(self, timeout: float = 10.0) -> GamepadReader:
        """Start the thread and wait until the pad exists; DeviceError if it could not be made."""
        self._thread.start()
        if not self._ready.wait(timeout):
            raise DeviceError("the gamepad reader did not start in time")
        if self.pad is None:
            err = self._errors[0] if self._errors else None
            if isinstance(err, DeviceError):
                raise err
            raise DeviceError(f"cannot open the gamepad: {err}")
        return self

    def stop(self, timeout: float = 5.0) -> None:
        """Stop the thread (and close a pad it made); re-raise a callback's exception."""
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout)
        if self._errors:
            raise self._errors[0]

    def __enter__(self) -> GamepadReader:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    @property
    def running(self) -> bool:
        return self._thread.is_alive() and not self._stop.is_set()

    def _pad_given(self) -> Gamepad:
        assert isinstance(self._source, Gamepad)
        return self._source

    def _call(self, fn: Callable[[GamepadState], None], state: GamepadState) -> None:
        try:
            fn(state)
        except Exception as exc:  # kept for stop(); the reader must outlive a bad callback
            self._errors.append(exc)

    def _run(self) -> None:
        try:
            # A factory (a class too: it is an instance of the Protocol) is called here.
            pad = cast(Callable[[], Gamepad], self._source)() if self._owns else self._pad_given()
            self.pad = pad
        except Exception as exc:
            self._errors.append(exc)
            self._ready.set()
            return
        self._ready.set()
        wait = getattr(pad, "wait", None)
        pump = getattr(pad, "pump", None)
        pending: tuple[str, ...] = ()
        next_tick = time.perf_counter()
        try:
            while not self._stop.is_set():
                remaining = next_tick - time.perf_counter()
                if remaining > 0:
                    if wait is None:
                        self._stop.wait(remaining)
                        continue
                    try:
                        changed = wait(remaining)
                    except Exception as exc:
                        self._errors.append(exc)
                        self._stop.wait(remaining)
                        continue
                    if changed and self.on_input is not None:
                        try:
                            state = pad.poll()
                        except Exception as exc:
                            self._errors.append(exc)
                            continue
                        pending += state.events
                        state = replace(state, events=())
                        self.latest = state
                        self._call(self.on_input, state)
                    continue
                changed = False
                try:
                    # Input that lands just as the tick pumps must still reach on_input.
                    changed = bool(pump()) if pump is not None else False
                    state = pad.poll()
                except Exception as exc:
                    self._errors.append(exc)
                    state = GamepadState(connected=False, events=(f"gamepad read failed: {exc}",))
                if changed and self.on_input is not None:
                    self._call(self.on_input, replace(state, events=()))
                if pending:
                    state = replace(state, events=pending + state.events)
                    pending = ()
                self.latest = state
                self.ticks += 1
                self._call(self.on_state, state)
                next_tick += self.period
                now = time.perf_counter()
                if next_tick < now:  # fell behind (a slow callback): skip, do not burst
                    next_tick = now + self.period
        finally:
            if self._owns:
                pad.close()
