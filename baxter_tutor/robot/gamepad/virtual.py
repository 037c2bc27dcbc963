"""A real SDL virtual joystick, for tests and benchmarks (no hardware, no display).

SDL (2.0.14+) can attach a *virtual* joystick whose axes, buttons and hats a program sets.
It is a genuine SDL device: pygame sees it arrive (``JOYDEVICEADDED``), reads it through its
normal joystick API and event queue, and sees it leave (``JOYDEVICEREMOVED``). So tests drive
the exact code path a USB pad would, from SDL's joystick layer up.

It must be the *same* SDL library instance pygame uses (a second copy would have its own,
empty, device list). We therefore load SDL through ctypes by the exact path of the copy pygame
has already loaded (found in ``/proc/self/maps``, else pygame's bundled ``pygame.libs``), after
pygame's joystick module is initialised (:func:`baxter_tutor.robot.gamepad.pygame_pad.init_pygame`).
"""

from __future__ import annotations

import ctypes
import glob
import os
from collections.abc import Sequence

from baxter_tutor.common.errors import DeviceError

SDL_JOYSTICK_TYPE_GAMECONTROLLER = 1
SDL_VIRTUAL_JOYSTICK_DESC_VERSION = 1
#: SDL hat values.
HAT = {"centered": 0, "up": 1, "right": 2, "down": 4, "left": 8}

_sdl: ctypes.CDLL | None = None


class _Desc(ctypes.Structure):
    """``SDL_VirtualJoystickDesc`` as in SDL 2.24-2.28 (callbacks left NULL)."""

    _fields_ = [
        ("version", ctypes.c_uint16),
        ("type", ctypes.c_uint16),
        ("naxes", ctypes.c_uint16),
        ("nbuttons", ctypes.c_uint16),
        ("nhats", ctypes.c_uint16),
        ("vendor_id", ctypes.c_uint16),
        ("product_id", ctypes.c_uint16),
        ("padding", ctypes.c_uint16),
        ("button_mask", ctypes.c_uint32),
        ("axis_mask", ctypes.c_uint32),
        ("name", ctypes.c_char_p),
        ("userdata", ctypes.c_void_p),
        ("Update", ctypes.c_void_p),
        ("SetPlayerIndex", ctypes.c_void_p),
        ("Rumble", ctypes.c_void_p),
        ("RumbleTriggers", ctypes.c_void_p),
        ("SetLED", ctypes.c_void_p),
        ("SendEffect", ctypes.c_void_p),
    ]


def _loaded_sdl_path() -> str:
    """Path of the libSDL2 this process (pygame) has loaded, else pygame's bundled copy."""
    try:
        with open("/proc/self/maps", encoding="utf-8") as fh:
            for line in fh:
                path = line.rsplit(" ", 1)[-1].strip()
                base = os.path.basename(path)
                if base.startswith("libSDL2-") or base.startswith("libSDL2.so"):
                    return path
    except OSError:
        pass
    import pygame

    libs = os.path.join(os.path.dirname(os.path.dirname(pygame.__file__)), "pygame.libs")
    found = sorted(glob.glob(os.path.join(libs, "libSDL2-*.so*")))
    if not found:
        raise DeviceError("cannot find the SDL2 library pygame uses")
    return found[0]


def sdl_library() -> ctypes.CDLL:
    """pygame's SDL2 through ctypes, with the virtual-joystick functions typed."""
    global _sdl
    if _sdl is not None:
        return _sdl
    from baxter_tutor.robot.gamepad.pygame_pad import init_pygame

    init_pygame()
    lib = ctypes.CDLL(_loaded_sdl_path())
    vp, i, i16, u8 = ctypes.c_void_p, ctypes.c_int, ctypes.c_int16, ctypes.c_uint8
    for fname, args, res in [
        ("SDL_JoystickAttachVirtual", [i, i, i, i], i),
        ("SDL_JoystickAttachVirtualEx", [ctypes.POINTER(_Desc)], i),
        ("SDL_JoystickDetachVirtual", [i], i),
        ("SDL_JoystickOpen", [i], vp),
        ("SDL_JoystickClose", [vp], None),
        ("SDL_JoystickInstanceID", [vp], i),
        ("SDL_JoystickGetDeviceInstanceID", [i], i),
        ("SDL_NumJoysticks", [], i),
        ("SDL_JoystickNumAxes", [vp], i),
        ("SDL_JoystickNumButtons", [vp], i),
        ("SDL_JoystickNumHats", [vp], i),
        ("SDL_JoystickSetVirtualAxis", [vp, i, i16], i),
        ("SDL_JoystickSetVirtualButton", [vp, i, u8], i),
        ("SDL_JoystickSetVirtualHat", [vp, i, u8], i),
        ("SDL_JoystickUpdate", [], None),
        ("SDL_GetError", [], ctypes.c_char_p),
    ]:
        fn = getattr(lib, fname)
        fn.argtypes = args
        fn.restype = res
    _sdl = lib
    return lib


def axis_to_raw(value: float) -> int:
    """[-1, 1] -> SDL's int16 (-1 maps to -32768, the raw minimum a real trigger rests at)."""
    if value <= -1.0:
        return -32768
    return max(-32768, min(32767, round(value * 32767)))


class VirtualJoystick:
    """One attached SDL virtual pad (type game controller).

    ``rest`` gives each axis's value at rest (sticks 0, triggers -1); SDL's own default for a
    game-controller-type pad rests axes 4 and 5 at -1, which the Xbox layout reads as the right
    stick pushed fully up, so the rest values are always set explicitly. Changes take effect
    at :meth:`update` (or at the next event pump, which calls SDL_JoystickUpdate too).
    """

    def __init__(
        self,
        naxes: int = 6,
        nbuttons: int = 11,
        nhats: int = 1,
        *,
        name: str | None = "Xbox 360 Controller",
        rest: Sequence[float] | None = None,
    ) -> None:
        self.sdl = sdl_library()
        self.naxes, self.nbuttons, self.nhats = naxes, nbuttons, nhats
        self.name = name
        self.rest = tuple(rest) if rest is not None else (0.0,) * naxes
        if len(self.rest) != naxes:
            raise ValueError(f"{len(self.rest)} rest values for {naxes} axes")
        self._handle: int | None = None
        self.instance_id = -1
        self._attach()

    # ------------------------------------------------------------------ presets
    @classmethod
    def xbox(cls, name: str = "Xbox 360 Controller") -> VirtualJoystick:
        """Xbox layout as the SDK and Linux evdev see it: a2, a5 are triggers (rest -1)."""
        return cls(6, 11, 1, name=name, rest=(0.0, 0.0, -1.0, 0.0, 0.0, -1.0))

    @classmethod
    def logitech(cls, name: str = "Logitech Gamepad F310") -> VirtualJoystick:
        return cls(6, 11, 1, name=name, rest=(0.0, 0.0, -1.0, 0.0, 0.0, -1.0))

    @classmethod
    def ps3(cls, name: str = "Sony PLAYSTATION(R)3 Controller") -> VirtualJoystick:
        return cls(4, 17, 0, name=name, rest=(0.0, 0.0, 0.0, 0.0))

    # ------------------------------------------------------------------ lifecycle
    def _error(self, what: str) -> DeviceError:
        msg = (self.sdl.SDL_GetError() or b"").decode("utf-8", "replace")
        return DeviceError(f"SDL virtual joystick: {what} failed: {msg}")

    def _attach(self) -> None:
        sdl = self.sdl
        index = -1
        if self.name is not None:
            desc = _Desc(
                version=SDL_VIRTUAL_JOYSTICK_DESC_VERSION,
                type=SDL_JOYSTICK_TYPE_GAMECONTROLLER,
                naxes=self.naxes,
                nbuttons=self.nbuttons,
                nhats=self.nhats,
                name=self.name.encode("utf-8"),
            )
            index = sdl.SDL_JoystickAttachVirtualEx(ctypes.byref(desc))
        if index < 0:  # no name wanted, or an SDL whose descriptor layout differs
            self.name = None
            index = sdl.SDL_JoystickAttachVirtual(
                SDL_JOYSTICK_TYPE_GAMECONTROLLER, self.naxes, self.nbuttons, self.nhats
            )
        if index < 0:
            raise self._error("attach")
        handle = sdl.SDL_JoystickOpen(index)
        if not handle:
            sdl.SDL_JoystickDetachVirtual(index)
            raise self._error("open")
        counts = (
            sdl.SDL_JoystickNumAxes(handle),
            sdl.SDL_JoystickNumButtons(handle),
            sdl.SDL_JoystickNumHats(handle),
        )
        if counts != (self.naxes, self.nbuttons, self.nhats):
            sdl.SDL_JoystickClose(handle)
            sdl.SDL_JoystickDetachVirtual(index)
            raise DeviceError(f"SDL virtual joystick has {counts}, asked for a different layout")
        self._handle = handle
        self.instance_id = sdl.SDL_JoystickInstanceID(handle)
        for a, v in enumerate(self.rest):
            self.set_axis(a, v)
        self.update()

    @property
    def attached(self) -> bool:
        return self._handle is not None

    def _device_index(self) -> int:
        for i in range(self.sdl.SDL_NumJoysticks()):
            if self.sdl.SDL_JoystickGetDeviceInstanceID(i) == self.instance_id:
                return i
        return -1

    def detach(self) -> None:
        """Unplug: SDL reports JOYDEVICEREMOVED to pygame at its next event pump."""
        if self._handle is None:
            return
        index = self._device_index()
        self.sdl.SDL_JoystickClose(self._handle)
        self._handle = None
        if index >= 0 and self.sdl.SDL_JoystickDetachVirtual(index) < 0:
            raise self._error("detach")

    def __enter__(self) -> VirtualJoystick:
        return self

    def __exit__(self, *exc: object) -> None:
        self.detach()

    # ------------------------------------------------------------------ input
    def _h(self) -> int:
        if self._handle is None:
            raise DeviceError("the virtual joystick is detached")
        return self._handle

    def set_axis(self, axis: int, value: float) -> None:
        """Axis ``axis`` to ``value`` in [-1, 1] (pygame's sign: +right, +down)."""
        self.set_axis_raw(axis, axis_to_raw(value))

    def set_axis_raw(self, axis: int, raw: int) -> None:
        if self.sdl.SDL_JoystickSetVirtualAxis(self._h(), axis, raw) < 0:
            raise self._error(f"set axis {axis}")

    def set_button(self, button: int, pressed: bool) -> None:
        if self.sdl.SDL_JoystickSetVirtualButton(self._h(), button, 1 if pressed else 0) < 0:
            raise self._error(f"set button {button}")

    def set_hat(self, hat: int, value: str | int) -> None:
        v = HAT[value] if isinstance(value, str) else int(value)
        if self.sdl.SDL_JoystickSetVirtualHat(self._h(), hat, v) < 0:
            raise self._error(f"set hat {hat}")

    def update(self) -> None:
        """SDL_JoystickUpdate: turn the set values into SDL events now."""
        self.sdl.SDL_JoystickUpdate()
