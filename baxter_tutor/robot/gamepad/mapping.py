"""Gamepad and keyboard teleoperation mappings: input state in, joint velocity command out.

Pure logic, no pygame: the TUI, the transcript runner, the recorder and the tests share it.

The semantics follow the Baxter SDK examples (see ``docs/gamepad.md``):

* ``joint_position_joystick.py``: the RIGHT stick drives a pair of the LEFT arm's joints
  (horizontal -> first joint of the pair, vertical -> second); the right bumper cycles the pair
  (s0,s1) -> (s1,e0) -> ... -> (w2,s0); the right trigger closes the left gripper while held.
* ``joint_position_keyboard.py``: one key pair per left-arm joint.

Where the SDK re-commands "current angle +- 0.1 rad" at 100 Hz, here stick deflection beyond
the deadband sets a joint *velocity* proportional to the deflection, up to a configurable jog
speed, and :func:`baxter_tutor.robot.teleop.jog_step` integrates it within Baxter's limits.

Axis values arrive in pygame's convention (+right, +down). The SDK's ROS ``joy`` convention is
the opposite on both axes; its bindings ("stick value > 0 -> joint -0.1") therefore become
"pygame value > 0 -> joint velocity > 0" for both stick axes: pushing the right stick up gives a
negative pygame value, a negative s1 velocity, and raises the arm.
"""

from __future__ import annotations

import json
import math
import re
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from baxter_tutor.common.errors import InputFileError
from baxter_tutor.robot.joints import SHORT_NAMES, VELOCITY
from baxter_tutor.robot.ports import GamepadState

CONTROLLERS: tuple[str, ...] = ("xbox", "logitech", "ps3")
#: The SDK's deadbands (``baxter_external_devices/joystick.py``), for reference and for
#: ``"deadband": "sdk"`` in a config file.
SDK_DEADBAND: dict[str, float] = {"xbox": 0.5, "logitech": 0.1, "ps3": 0.1}
#: Analogue controls (must be bound to an axis) and button-like controls.
ANALOGUE_CONTROLS: tuple[str, ...] = ("rightStickHorz", "rightStickVert")
BUTTON_CONTROLS: tuple[str, ...] = (
    "rightBumper",
    "rightTrigger",
    "btnRight",
    "function1",
    "function2",
)
#: pygame reports an axis at -32768 as -1.00003; overshoot below this is silently clipped.
_AXIS_SLACK = 0.01
#: The gripper values a trigger press / release commands (SDK gripper scale: 0 closed, 100 open).
GRIPPER_CLOSED = 0.0
GRIPPER_OPEN = 100.0

_DEFAULT_FILE = "default_mapping.json"
_KEY_ALIASES = {"comma": ",", "full_stop": ".", "period": ".", "slash": "/"}
_KEY_ACTIONS = ("gripper_close", "gripper_open", "calibrate")
#: ``TeleopCommand.pair`` of keyboard commands (no stick pair).
KEYBOARD_PAIR: tuple[str, str] = ("", "")


# ----------------------------------------------------------------------------------- commands
@dataclass(frozen=True)
class TeleopCommand:
    """One control period's teleoperation command for the left arm.

    ``velocities`` shape ``(7,)`` rad/s in :data:`SHORT_NAMES` order (feed to ``Arm.jog`` or
    :func:`baxter_tutor.robot.teleop.jog_step`). ``pair`` is the joint pair the right stick
    drives now.
    ``gripper`` is a new gripper target (0 closed .. 100 open) or None for "no change".
    ``events`` are sentences to show the user (connect/unplug, pair change, bad axis values).
    ``connected`` is False while no gamepad is attached (velocities are then zero).
    """

    velocities: np.ndarray
    pair: tuple[str, str]
    gripper: float | None = None
    events: list[str] = field(default_factory=list)
    connected: bool = True


# ----------------------------------------------------------------------------------- bindings
_AXIS_RE = re.compile(r"^(-?)a(\d+)$")
_THRESH_RE = re.compile(r"^a(\d+)([<>])(-?\d+(?:\.\d+)?)$")
_BUTTON_RE = re.compile(r"^b(\d+)$")
_HAT_RE = re.compile(r"^h(\d+)(up|down|left|right)$")


@dataclass(frozen=True)
class Binding:
    """Where one control lives on the pad.

    ``kind`` is ``"axis"`` (analogue, ``sign`` -1 inverts), ``"axis_threshold"`` (pressed when
    the axis is beyond ``threshold`` in direction ``sign``), ``"button"`` or ``"hat"``
    (``direction`` up/down/left/right). ``text`` is the config spelling, e.g. ``"a5>0"``.
    """

    text: str
    kind: str
    index: int
    sign: float = 1.0
    threshold: float = 0.0
    direction: str = ""

    @classmethod
    def parse(cls, text: str) -> Binding:
        """Parse ``a3``, ``-a3``, ``a5>0``, ``a2<-0.5``, ``b5`` or ``h0up``; ValueError if bad."""
        if not isinstance(text, str):
            raise ValueError(f"expected a string such as 'a3' or 'b5', got {text!r}")
        t = text.strip()
        if m := _AXIS_RE.match(t):
            return cls(t, "axis", int(m.group(2)), sign=-1.0 if m.group(1) else 1.0)
        if m := _THRESH_RE.match(t):
            return cls(
                t,
                "axis_threshold",
                int(m.group(1)),
                sign=1.0 if m.group(2) == ">" else -1.0,
                threshold=float(m.group(3)),
            )
        if m := _BUTTON_RE.match(t):
            return cls(t, "button", int(m.group(1)))
        if m := _HAT_RE.match(t):
            return cls(t, "hat", int(m.group(1)), direction=m.group(2))
        raise ValueError(f"{text!r} is not a binding (use a3, -a3, a5>0, a2<-0.5, b5 or h0up)")


@dataclass(frozen=True)
class ControllerLayout:
    """One controller type's index map and deadband. ``bindings``: control name -> Binding."""

    name: str
    deadband: float
    bindings: Mapping[str, Binding]


@dataclass(frozen=True)
class KeyboardConfig:
    """Keyboard fallback: ``keys`` maps a key to ``(joint index, direction)`` or an action name.

    ``speed`` rad/s is the jog speed of a held key; ``hold`` s is how long one key press keeps
    the joint moving (auto-repeat renews it). speed * hold = 0.1 rad per tap, the SDK's step.
    """

    speed: float
    hold: float
    keys: Mapping[str, tuple[int, float] | str]


@dataclass(frozen=True)
class MappingConfig:
    """A validated teleoperation mapping (defaults merged with an optional user file).

    ``controller`` is ``"auto"`` (detect from the pad's name) or one of :data:`CONTROLLERS`.
    ``max_speed`` shape ``(7,)`` rad/s, full-deflection jog speed per joint, already clipped to
    :data:`baxter_tutor.robot.joints.VELOCITY`.
    """

    controller: str
    max_speed: np.ndarray
    controllers: Mapping[str, ControllerLayout]
    keyboard: KeyboardConfig
    source: str | None = None

    def layout(self, pad_name: str = "") -> ControllerLayout:
        """The layout for a pad called ``pad_name`` (fixed, or detected when ``auto``)."""
        kind = detect_controller(pad_name) if self.controller == "auto" else self.controller
        return self.controllers[kind]


def detect_controller(name: str) -> str:
    """Controller type from a pad's name: ``xbox``, ``logitech`` or ``ps3`` (default xbox).

    >>> detect_controller("Logitech Gamepad F310")
    'logitech'
    """
    n = name.lower()
    if any(w in n for w in ("playstation", "ps3", "sony", "sixaxis", "dualshock 3")):
        return "ps3"
    if any(w in n for w in ("logitech", "f310", "f510", "f710", "rumblepad", "dual action")):
        return "logitech"
    return "xbox"


# ----------------------------------------------------------------------------------- loading
def _default_data() -> dict[str, Any]:
    text = resources.files("baxter_tutor.robot.gamepad").joinpath(_DEFAULT_FILE).read_text("utf-8")
    return json.loads(text)


def _deep_merge(base: dict[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for k, v in over.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = _deep_merge(dict(out[k]), v)
        else:
            out[k] = v
    return out


class _Checker:
    """Validation helpers that raise :class:`InputFileError` naming the file and the key."""

    def __init__(self, source: str | None) -> None:
        self.source = source

    def fail(self, key: str, problem: str) -> InputFileError:
        return InputFileError(
            self.source,
            f"key {key!r}: {problem}",
            hint="see docs/gamepad.md for the mapping file format",
        )

    def keys(self, obj: Any, allowed: tuple[str, ...], key: str) -> Mapping[str, Any]:
        if not isinstance(obj, Mapping):
            raise self.fail(key or "<top>", f"expected an object, got {type(obj).__name__}")
        for k in obj:
            if k not in allowed:
                where = f"{key}.{k}" if key else str(k)
                raise self.fail(where, f"unknown key (expected one of {', '.join(allowed)})")
        return obj

    def number(self, obj: Any, key: str, lo: float, hi: float, *, lo_open: bool = False) -> float:
        if isinstance(obj, bool) or not isinstance(obj, int | float) or not math.isfinite(obj):
            raise self.fail(key, f"expected a number, got {obj!r}")
        if obj < lo or obj > hi or (lo_open and obj == lo):
            bracket = "(" if lo_open else "["
            raise self.fail(key, f"{obj!r} is outside {bracket}{lo}, {hi}]")
        return float(obj)


def mapping_from_dict(data: Mapping[str, Any], source: str | None = None) -> MappingConfig:
    """Validate a user mapping (merged over the defaults) into a :class:`MappingConfig`.

    Raises :class:`InputFileError` naming ``source`` and the dotted key of the first problem.
    """
    chk = _Checker(source)
    chk.keys(data, ("version", "controller", "max_speed", "controllers", "keyboard"), "")
    if "version" in data and data["version"] != 1:
        raise chk.fail("version", f"unsupported version {data['version']!r} (expected 1)")
    merged = _deep_merge(_default_data(), data)

    controller = merged["controller"]
    if controller not in ("auto", *CONTROLLERS):
        raise chk.fail("controller", f"{controller!r} is not auto, {', '.join(CONTROLLERS)}")

    max_speed = _max_speed(chk, merged["max_speed"])

    controllers_obj = chk.keys(merged["controllers"], CONTROLLERS, "controllers")
    controllers: dict[str, ControllerLayout] = {}
    for cname in CONTROLLERS:
        key = f"controllers.{cname}"
        cobj = chk.keys(controllers_obj[cname], ("deadband", "bindings"), key)
        db_raw = cobj["deadband"]
        deadband = (
            SDK_DEADBAND[cname]
            if db_raw == "sdk"
            else chk.number(db_raw, f"{key}.deadband", 0.0, 0.95)
        )
        bobj = chk.keys(cobj["bindings"], ANALOGUE_CONTROLS + BUTTON_CONTROLS, f"{key}.bindings")
        bindings: dict[str, Binding] = {}
        for control, text in bobj.items():
            bkey = f"{key}.bindings.{control}"
            try:
                b = Binding.parse(text)
            except ValueError as exc:
                raise chk.fail(bkey, str(exc)) from None
            if control in ANALOGUE_CONTROLS and b.kind != "axis":
                raise chk.fail(bkey, f"{control} is a stick axis: bind it to aN or -aN")
            if control in BUTTON_CONTROLS and b.kind == "axis":
                raise chk.fail(bkey, f"{control} is a button: use bN, hNup or a threshold aN>x")
            bindings[control] = b
        controllers[cname] = ControllerLayout(cname, deadband, bindings)

    keyboard = _keyboard(chk, merged["keyboard"])
    return MappingConfig(controller, max_speed, controllers, keyboard, source)


def _max_speed(chk: _Checker, obj: Any) -> np.ndarray:
    top = float(VELOCITY.max())
    if isinstance(obj, Mapping):
        chk.keys(obj, SHORT_NAMES, "max_speed")
        speeds = np.full(7, 0.5)
        for j, v in obj.items():
            speeds[SHORT_NAMES.index(j)] = chk.number(v, f"max_speed.{j}", 0.0, top, lo_open=True)
    else:
        speeds = np.full(7, chk.number(obj, "max_speed", 0.0, top, lo_open=True))
    return np.minimum(speeds, VELOCITY)


def _keyboard(chk: _Checker, obj: Any) -> KeyboardConfig:
    kobj = chk.keys(obj, ("speed", "hold", "keys"), "keyboard")
    speed = chk.number(kobj["speed"], "keyboard.speed", 0.0, float(VELOCITY.max()), lo_open=True)
    hold = chk.number(kobj["hold"], "keyboard.hold", 0.0, 2.0, lo_open=True)
    keys_obj = kobj["keys"]
    if not isinstance(keys_obj, Mapping):
        raise chk.fail("keyboard.keys", "expected an object mapping keys to actions")
    keys: dict[str, tuple[int, float] | str] = {}
    for key, action in keys_obj.items():
        kkey = f"keyboard.keys.{key}"
        name = _KEY_ALIASES.get(str(key), str(key))
        if action is None:  # lets a user file unbind a default key
            keys.pop(name, None)
            continue
        if not isinstance(action, str):
            raise chk.fail(
                kkey, f"expected a string such as 's0+' or 'gripper_close', got {action!r}"
            )
        if action in _KEY_ACTIONS:
            keys[name] = action
        elif len(action) == 3 and action[:2] in SHORT_NAMES and action[2] in "+-":
            keys[name] = (SHORT_NAMES.index(action[:2]), 1.0 if action[2] == "+" else -1.0)
        else:
            raise chk.fail(
                kkey,
                f"{action!r} is not a joint direction (s0+ .. w2-) or {', '.join(_KEY_ACTIONS)}",
            )
    return KeyboardConfig(speed, hold, keys)


def load_mapping(path: str | Path | None = None) -> MappingConfig:
    """The default mapping, or the defaults overridden by the JSON file at ``path``.

    Raises :class:`InputFileError` (naming the file, and the key when the JSON is valid) for an
    unreadable file, bad JSON or a bad value.
    """
    if path is None:
        return mapping_from_dict({}, source=None)
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputFileError(p, "mapping file does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputFileError(p, f"cannot read mapping file: {exc}") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputFileError(p, f"not valid JSON: {exc.msg}", line=exc.lineno) from None
    return mapping_from_dict(data, source=str(p))


# ----------------------------------------------------------------------------------- gamepad
def _cycle(order: tuple[str, ...]) -> tuple[str, ...]:
    return order[1:] + order[:1]


class TeleopMapper:
    """Turns gamepad snapshots into left-arm velocity commands (SDK joystick semantics).

    Stateful: it remembers the button states (the bumper and trigger act on edges), which joint
    pair the stick drives, and which axes have already been reported as sending bad values.
    Not thread-safe; use one mapper per input thread.
    """

    def __init__(self, config: MappingConfig | None = None) -> None:
        self.config = config if config is not None else load_mapping()
        self._order: tuple[str, ...] = SHORT_NAMES
        self._prev: dict[str, bool] = {}
        self._bad_axes: set[int] = set()
        self._missing: set[str] = set()
        self._connected: bool | None = None
        self._layout_name: str | None = None
        self.time = 0.0

    @property
    def pair(self) -> tuple[str, str]:
        """The joints the right stick drives now: (horizontal, vertical)."""
        return (self._order[0], self._order[1])

    def reset(self) -> None:
        """Forget button states and bad-axis reports (the pair is kept)."""
        self._prev.clear()
        self._bad_axes.clear()
        self._missing.clear()

    # ------------------------------------------------------------------ reading the pad
    def _axis(self, state: GamepadState, index: int, events: list[str], control: str) -> float:
        if index >= len(state.axes):
            if control not in self._missing:
                self._missing.add(control)
                events.append(
                    f"{state.name or 'gamepad'} has no axis {index} ({control}); "
                    "remap it in the mapping file"
                )
            return 0.0
        raw = state.axes[index]
        try:
            value = float(raw)
        except (TypeError, ValueError):
            value = math.nan
        if not math.isfinite(value):
            if index not in self._bad_axes:
                self._bad_axes.add(index)
                shown = "NaN" if math.isnan(value) else ("inf" if value > 0 else "-inf")
                events.append(f"axis {index} sent {shown}; ignored")
            return 0.0
        if abs(value) > 1.0 + _AXIS_SLACK and index not in self._bad_axes:
            self._bad_axes.add(index)
            events.append(f"axis {index} sent {value:g} (outside -1..1); clipped")
        return max(-1.0, min(1.0, value))

    def _pressed(self, state: GamepadState, b: Binding, events: list[str], control: str) -> bool:
        if b.kind == "button":
            if b.index >= len(state.buttons):
                if control not in self._missing:
                    self._missing.add(control)
                    events.append(
                        f"{state.name or 'gamepad'} has no button {b.index} ({control}); "
                        "remap it in the mapping file"
                    )
                return False
            return bool(state.buttons[b.index])
        if b.kind == "axis_threshold":
            v = self._axis(state, b.index, events, control)
            return v > b.threshold if b.sign > 0 else v < b.threshold
        if b.kind == "hat":
            if b.index >= len(state.hats):
                return False
            x, y = state.hats[b.index]
            return {"up": y > 0, "down": y < 0, "left": x < 0, "right": x > 0}[b.direction]
        return False

    def _stick(self, value: float, deadband: float) -> float:
        """Deflection beyond the deadband rescaled to 0..1 (sign kept)."""
        mag = abs(value)
        if mag <= deadband:
            return 0.0
        return math.copysign(min(1.0, (mag - deadband) / (1.0 - deadband)), value)

    # ------------------------------------------------------------------ the command
    def update(self, state: GamepadState, dt: float = 0.01) -> TeleopCommand:
        """The command for one control period of ``dt`` seconds, given the pad's ``state``."""
        self.time += dt
        events: list[str] = list(state.events)
        if not state.connected:
            if self._connected is not False:
                self.reset()
            self._connected = False
            return TeleopCommand(np.zeros(7), self.pair, None, events, connected=False)
        self._connected = True

        layout = self.config.layout(state.name)
        if layout.name != self._layout_name:
            if self._layout_name is not None:
                events.append(f"using the {layout.name} layout for {state.name or 'the gamepad'}")
            self._layout_name = layout.name
            self._missing.clear()
        bind = layout.bindings

        pressed: dict[str, bool] = {}
        for control in BUTTON_CONTROLS:
            if control in bind:
                pressed[control] = self._pressed(state, bind[control], events, control)

        def edge(control: str) -> int:
            now, before = pressed.get(control, False), self._prev.get(control, False)
            return 1 if now and not before else -1 if before and not now else 0

        if edge("rightBumper") == 1:
            self._order = _cycle(self._order)
            events.append(f"right stick now drives {self.pair[0]} and {self.pair[1]}")
        gripper: float | None = None
        trig = edge("rightTrigger")
        if trig == 1:
            gripper = GRIPPER_CLOSED
        elif trig == -1:
            gripper = GRIPPER_OPEN
        if edge("btnRight") == 1:
            events.append("gripper calibrate: not needed in the simulation")
        if edge("function1") == 1 or edge("function2") == 1:
            events.append(self.help())
        self._prev = pressed

        velocities = np.zeros(7)
        for control, joint in zip(ANALOGUE_CONTROLS, self.pair, strict=True):
            b = bind.get(control)
            if b is None:
                continue
            v = self._stick(b.sign * self._axis(state, b.index, events, control), layout.deadband)
            j = SHORT_NAMES.index(joint)
            velocities[j] = v * self.config.max_speed[j]
        return TeleopCommand(velocities, self.pair, gripper, events)

    def help(self) -> str:
        """A one-line help text like the SDK's function-button help."""
        return (
            f"right stick: left/right moves {self.pair[0]}, up/down moves {self.pair[1]}; "
            "right bumper: next joint pair; right trigger: close gripper (release opens)"
        )


# ----------------------------------------------------------------------------------- keyboard
class KeyboardMapper:
    """The SDK keyboard mapping for the left arm, shaped for apps that only see key *presses*.

    A terminal (and Textual) reports key presses, repeated by the terminal's auto-repeat while
    held, but no key releases. So each press sets its joint moving at ``keyboard.speed`` for a
    hold window of ``keyboard.hold`` seconds from now; auto-repeat (typically every 30-50 ms)
    renews the window, so a held key moves the joint smoothly, and the joint stops at most
    ``hold`` seconds after the last repeat. A single tap moves ``speed * hold`` = 0.1 rad with the
    defaults, the SDK's step. Pressing the opposite key reverses the joint at once.

    Call :meth:`key` for every key press and :meth:`update` every control period.
    ``clock`` returns seconds (``time.monotonic`` by default; tests pass a fake one).
    """

    def __init__(
        self,
        config: MappingConfig | None = None,
        *,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.config = config if config is not None else load_mapping()
        self.clock = clock
        #: joint index -> (direction, deadline)
        self._held: dict[int, tuple[float, float]] = {}

    @staticmethod
    def normalise(key: str) -> str:
        """Textual key names (``comma``, ``full_stop``, ``slash``) -> the character."""
        return _KEY_ALIASES.get(key, key)

    def handles(self, key: str) -> bool:
        """Whether ``key`` is bound (so a UI can leave other keys to other handlers)."""
        return self.normalise(key) in self.config.keyboard.keys

    def key(self, key: str) -> TeleopCommand:
        """Register one key press; the command for now (unbound keys change nothing)."""
        action = self.config.keyboard.keys.get(self.normalise(key))
        now = self.clock()
        gripper: float | None = None
        events: list[str] = []
        if isinstance(action, tuple):
            j, direction = action
            self._held[j] = (direction, now + self.config.keyboard.hold)
        elif action == "gripper_close":
            gripper = GRIPPER_CLOSED
        elif action == "gripper_open":
            gripper = GRIPPER_OPEN
        elif action == "calibrate":
            events.append("gripper calibrate: not needed in the simulation")
        cmd = self.update()
        return TeleopCommand(cmd.velocities, cmd.pair, gripper, events)

    def update(self) -> TeleopCommand:
        """The velocities of the keys whose hold window has not yet run out."""
        now = self.clock()
        velocities = np.zeros(7)
        for j, (direction, deadline) in list(self._held.items()):
            if now >= deadline:
                del self._held[j]
            else:
                velocities[j] = direction * min(self.config.keyboard.speed, VELOCITY[j])
        return TeleopCommand(velocities, KEYBOARD_PAIR)

    def release_all(self) -> None:
        """Stop every joint now (e.g. when the app loses focus or a recording ends)."""
        self._held.clear()
