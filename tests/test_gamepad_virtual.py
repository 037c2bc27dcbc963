"""The pygame gamepad driven by REAL SDL virtual joysticks (no hardware, no display).

Each test attaches virtual pads through pygame's own SDL library, moves their axes and buttons,
and checks what pygame delivers through its event queue and the reader thread, what the mapper
commands, and what the recorder keeps. Waiting is on threading events set by the reader's
callbacks (never a sleep), each with a timeout so a broken path fails instead of hanging.
"""

from __future__ import annotations

import dataclasses
import math
import threading
from collections.abc import Callable, Iterator

import numpy as np
import pytest

from baxter_tutor.robot.gamepad import TeleopMapper, TeleopRecorder
from baxter_tutor.robot.gamepad.mapping import GRIPPER_CLOSED
from baxter_tutor.robot.gamepad.pygame_pad import (
    GamepadReader,
    PygameGamepad,
    init_pygame,
    shutdown_pygame,
)
from baxter_tutor.robot.gamepad.virtual import VirtualJoystick
from baxter_tutor.robot.joints import POSES, SHORT_NAMES
from baxter_tutor.robot.ports import GamepadState
from baxter_tutor.robot.teleop import jog_step

TIMEOUT = 5.0


def j(name: str) -> int:
    return SHORT_NAMES.index(name)


@pytest.fixture(scope="module", autouse=True)
def sdl() -> Iterator[None]:
    pg = init_pygame()
    yield
    pg.event.clear()
    shutdown_pygame()


@pytest.fixture
def pads() -> Iterator[list[VirtualJoystick]]:
    """Virtual pads made by a test; all unplugged afterwards, and the queue drained."""
    made: list[VirtualJoystick] = []
    yield made
    for v in made:
        v.detach()
    import pygame

    pygame.event.clear()


class Rig:
    """Reader thread + mapper + recorder over jog_step, with waitable conditions."""

    def __init__(self, factory: Callable[[], PygameGamepad] = PygameGamepad) -> None:
        self.mapper = TeleopMapper()
        self.q = POSES["neutral"]["left"].copy()
        self.recorder = TeleopRecorder(self._jog, self.q.copy())
        self.events: list[str] = []
        self.ticks = 0
        self.last = None
        self._cond = threading.Condition()
        self.reader = GamepadReader(factory, self._on_state, hz=100)

    def _jog(self, v: np.ndarray) -> np.ndarray:
        self.q, _a, _l = jog_step(self.q, v, 0.01)
        return self.q.copy()

    def _on_state(self, state: GamepadState) -> None:
        cmd = self.mapper.update(state, 0.01)
        rec_events = self.recorder.step(cmd)
        with self._cond:
            self.events += cmd.events + rec_events
            self.ticks += 1
            self.last = cmd
            self._cond.notify_all()

    def wait_for(self, pred: Callable[[], bool], what: str) -> None:
        with self._cond:
            if not self._cond.wait_for(pred, TIMEOUT):
                raise AssertionError(f"timed out waiting for {what}; events: {self.events}")

    def wait_event(self, text: str) -> None:
        self.wait_for(lambda: any(text in e for e in self.events), repr(text))

    def wait_ticks(self, n: int) -> None:
        target = self.ticks + n
        self.wait_for(lambda: self.ticks >= target, f"{n} ticks")

    def __enter__(self) -> Rig:
        self.reader.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.reader.stop()


def test_pygame_sees_the_virtual_pad_its_axes_buttons_and_removal(pads) -> None:
    pad = PygameGamepad()
    v = VirtualJoystick.xbox()
    pads.append(v)
    state = pad.poll()
    assert state.connected and state.name == "Xbox 360 Controller"
    assert "gamepad connected: Xbox 360 Controller" in state.events
    assert (len(state.axes), len(state.buttons), len(state.hats)) == (6, 11, 1)
    v.set_axis(4, -0.5)
    v.set_button(5, True)
    v.set_hat(0, "up")
    v.update()
    state = pad.poll()
    assert state.axes[4] == pytest.approx(-0.5, abs=1e-4)
    assert state.buttons[5] and state.hats[0] == (0, 1)
    assert pad.controller == "xbox"
    v.detach()
    state = pad.poll()
    assert not state.connected and "gamepad unplugged: Xbox 360 Controller" in state.events
    pad.close()


def test_stick_up_for_one_second_raises_the_arm_and_bumper_cycles(pads) -> None:
    v = VirtualJoystick.xbox()
    pads.append(v)
    with Rig() as rig:
        rig.wait_event("gamepad connected")
        start = rig.q.copy()
        v.set_axis(4, -1.0)  # right stick fully up
        v.update()
        rig.wait_for(lambda: rig.last is not None and rig.last.velocities[j("s1")] < 0, "s1 jog")
        rig.wait_ticks(100)  # ~1 s of 100 Hz control
        v.set_axis(4, 0.0)
        v.update()
        rig.wait_for(lambda: not rig.last.velocities.any(), "stick released")
        moved = rig.q - start
        assert moved[j("s1")] < -0.45  # 100+ ticks at -0.5 rad/s
        assert np.allclose(np.delete(moved, j("s1")), 0.0)

        v.set_axis(3, 1.0)  # right stick right: s0 increases
        v.update()
        rig.wait_for(lambda: rig.last.velocities[j("s0")] > 0, "s0 jog")
        v.set_axis(3, 0.0)
        v.update()
        rig.wait_for(lambda: not rig.last.velocities.any(), "stick released")
        assert rig.q[j("s0")] > start[j("s0")]

        v.set_button(5, True)  # right bumper: (s0, s1) -> (s1, e0)
        v.update()
        rig.wait_event("right stick now drives s1 and e0")
        v.set_button(5, False)
        v.update()
        e0 = rig.q[j("e0")]
        v.set_axis(4, 1.0)  # vertical now drives e0
        v.update()
        rig.wait_for(lambda: rig.q[j("e0")] > e0 + 0.05, "e0 to move")
        v.set_axis(4, 0.0)
        v.set_axis(5, 1.0)  # right trigger pulled: gripper closes
        v.update()
        rig.wait_for(
            lambda: rig.recorder.trajectory().grippers["left"][-1] == GRIPPER_CLOSED, "grip"
        )
    traj = rig.recorder.trajectory()
    assert traj.n_steps >= 100 and np.allclose(np.diff(traj.times), 0.01)
    assert traj.column("s1")[-1] == pytest.approx(rig.q[j("s1")])
    # The recorded demonstration itself: s1 fell (arm raised), s0 and e0 rose, w0..w2 still.
    assert traj.column("s1")[-1] < traj.column("s1")[0] - 0.45
    assert traj.column("s0")[-1] > traj.column("s0")[0]
    assert traj.column("e0")[-1] > traj.column("e0")[0] + 0.05
    assert np.ptp(traj.positions[:, j("w0") :], axis=0).max() == 0.0


def test_unplug_mid_recording_pauses_without_loss_and_replug_resumes(pads) -> None:
    v = VirtualJoystick.xbox()
    pads.append(v)
    with Rig() as rig:
        rig.wait_event("gamepad connected")
        v.set_axis(3, 1.0)
        v.update()
        rig.wait_for(lambda: rig.recorder.n_samples > 30, "30 samples")
        v.detach()  # unplugged while the stick is held
        rig.wait_event("recording paused: gamepad unplugged")
        assert any(e == "gamepad unplugged: Xbox 360 Controller" for e in rig.events)
        kept = rig.recorder.trajectory()
        rig.wait_ticks(20)  # 20 control periods without a pad
        assert rig.recorder.n_samples == kept.n_steps
        assert rig.recorder.paused

        v2 = VirtualJoystick.xbox()
        pads.append(v2)
        rig.wait_event("recording resumed")
        v2.set_axis(4, -1.0)
        v2.update()
        rig.wait_for(lambda: rig.recorder.n_samples > kept.n_steps + 20, "more samples")
    traj = rig.recorder.trajectory()
    assert np.array_equal(traj.positions[: kept.n_steps], kept.positions)  # nothing lost
    assert np.allclose(np.diff(traj.times), 0.01)  # no gap, no duplicate
    assert traj.column("s0")[kept.n_steps - 1] > POSES["neutral"]["left"][j("s0")]
    assert traj.column("s1")[-1] < POSES["neutral"]["left"][j("s1")]


def test_second_pad_is_ignored_until_the_first_leaves(pads) -> None:
    first = VirtualJoystick.xbox("Xbox 360 Controller")
    second = VirtualJoystick.logitech()
    pads += [first, second]
    with Rig() as rig:
        rig.wait_event("second gamepad ignored: Logitech Gamepad F310")
        second.set_axis(3, 1.0)
        second.update()
        rig.wait_ticks(5)
        assert not rig.last.velocities.any()  # the ignored pad moves nothing
        first.detach()
        rig.wait_event("using Logitech Gamepad F310 now")
        # Now the Logitech pad drives, with its own layout (deadband 0.1).
        second.set_axis(3, 0.15)
        second.update()
        rig.wait_for(lambda: rig.last.velocities[j("s0")] > 0, "logitech pad to drive s0")
        assert any("logitech layout" in e for e in rig.events)


def test_ps3_layout_is_detected_from_the_name(pads) -> None:
    v = VirtualJoystick.ps3()
    pads.append(v)
    with Rig() as rig:
        rig.wait_event("gamepad connected: Sony PLAYSTATION(R)3 Controller")
        v.set_axis(3, -1.0)  # PS3 right stick vertical is a3
        v.update()
        rig.wait_for(lambda: rig.last.velocities[j("s1")] < 0, "s1 from a3")
        v.set_button(11, True)  # PS3 right bumper is b11
        v.update()
        rig.wait_event("right stick now drives s1 and e0")


class NaNPad:
    """A driver fault: the real pygame pad, but axis 3 arrives as NaN."""

    def __init__(self) -> None:
        self.inner = PygameGamepad()
        self.wait = self.inner.wait

    def poll(self) -> GamepadState:
        s = self.inner.poll()
        if s.connected:
            axes = list(s.axes)
            axes[3] = math.nan
            s = dataclasses.replace(s, axes=tuple(axes))
        return s

    def close(self) -> None:
        self.inner.close()


def test_nan_axis_values_are_ignored_with_one_event(pads) -> None:
    v = VirtualJoystick.xbox()
    pads.append(v)
    with Rig(NaNPad) as rig:
        rig.wait_event("axis 3 sent NaN; ignored")
        v.set_axis(4, -1.0)
        v.update()
        rig.wait_for(lambda: rig.last.velocities[j("s1")] < 0, "s1 still driven")
        rig.wait_ticks(10)
        assert rig.last.velocities[j("s0")] == 0
        assert sum("sent NaN" in e for e in rig.events) == 1
        assert rig.reader.running


def test_input_reaches_on_input_between_ticks(pads) -> None:
    """The low-latency path: on_input fires on the event, not at the next 100 Hz tick."""
    v = VirtualJoystick.xbox()
    pads.append(v)
    got = threading.Event()
    seen: list[GamepadState] = []

    def on_input(state: GamepadState) -> None:
        seen.append(state)
        if state.connected and state.axes[3] > 0.9:
            got.set()

    reader = GamepadReader(PygameGamepad, lambda s: None, hz=2, on_input=on_input)
    with reader:
        v.set_axis(3, 1.0)
        v.update()
        assert got.wait(TIMEOUT)
    assert reader.ticks <= 3  # at 2 Hz, the input came through well before ticks did
    assert all(s.events == () for s in seen)
