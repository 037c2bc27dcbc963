"""Device faults during a demonstration, at the session level (issue 7, "Devices").

tests/test_gamepad_virtual.py already drives REAL SDL virtual joysticks through the pygame
reader thread and checks each fault at the recorder: unplug and replug mid-recording (paused,
nothing lost, resumed), a second pad (ignored until the first leaves), a NaN axis (ignored,
said once); tests/test_gamepad_mapping.py checks an out-of-range axis (clipped, said once) and
a blocked jog reported by the recorder (with a fake arm); tests/test_pybullet_arm.py checks that
the simulator refuses a jog into the head or torso. What was missing is the whole chain, which
this file adds: one demonstration recorded from a virtual pad through the mapper and the
recorder on the REAL PyBullet arm while every fault happens (the arm driven into the body, an
axis sending NaN, an axis sending -7.5, the pad unplugged, two pads plugged back in), then fed
to a REAL expert session. The recording must say what happened each time, keep going, stay
within the joint limits, and the session must take it and go on to the next question.

Polling is synchronous (``PygameGamepad.poll`` in this thread, one call per control period):
no reader thread, no waiting.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator

import numpy as np
import pytest

from baxter_tutor.dialogue import Q_NAME
from baxter_tutor.dialogue.effects import Ask, RequestDemonstration
from baxter_tutor.robot.gamepad import TeleopMapper, TeleopRecorder
from baxter_tutor.robot.gamepad.pygame_pad import PygameGamepad, init_pygame, shutdown_pygame
from baxter_tutor.robot.gamepad.virtual import VirtualJoystick
from baxter_tutor.robot.joints import CONTROL_HZ, LOWER, UPPER, VELOCITY
from baxter_tutor.robot.ports import GamepadState
from baxter_tutor.robot.sdk_csv import read_sdk_csv
from baxter_tutor.robot.sim import PyBulletArm
from baxter_tutor.session import Journal
from baxter_tutor.session.expert import ExpertSession


@pytest.fixture(scope="module", autouse=True)
def sdl() -> Iterator[None]:
    pg = init_pygame()
    yield
    pg.event.clear()
    shutdown_pygame()


class FaultyPad:
    """The real pygame pad, with axis values replaced while ``override`` says so (a driver
    fault: NaN, or a value far outside -1..1)."""

    def __init__(self) -> None:
        self.inner = PygameGamepad()
        self.override: dict[int, float] = {}

    def poll(self) -> GamepadState:
        s = self.inner.poll()
        if s.connected and self.override:
            axes = list(s.axes)
            for k, v in self.override.items():
                axes[k] = v
            s = dataclasses.replace(s, axes=tuple(axes))
        return s

    def close(self) -> None:
        self.inner.close()


class Chain:
    """pad -> mapper -> recorder on the real simulated arm, one control period per tick."""

    def __init__(self, arm: PyBulletArm, pad: FaultyPad) -> None:
        self.arm = arm
        self.pad = pad
        self.mapper = TeleopMapper()
        self.recorder = TeleopRecorder(arm.jog, arm.get_positions())
        self.events: list[str] = []

    def tick(self, n: int = 1) -> None:
        for _ in range(n):
            cmd = self.mapper.update(self.pad.poll(), 1.0 / CONTROL_HZ)
            self.events += cmd.events + self.recorder.step(cmd)

    def until(self, text: str, limit: int = 1500) -> int:
        for k in range(limit):
            if any(text in e for e in self.events):
                return k
            self.tick()
        raise AssertionError(f"never said {text!r}; said: {self.events}")


def test_a_demonstration_through_every_device_fault_goes_into_the_session(tmp_path) -> None:
    made: list[VirtualJoystick] = []
    arm = PyBulletArm("left")
    pad = FaultyPad()
    session = ExpertSession.create("dev", None, root=tmp_path)
    try:
        effects = session.start()
        effects = session.feed_answer("no")
        request = next(e for e in effects if isinstance(e, RequestDemonstration))
        arm.set_positions(np.asarray(request.start_pose))
        chain = Chain(arm, pad)

        first = VirtualJoystick.xbox()
        made.append(first)
        chain.until("gamepad connected: Xbox 360 Controller")

        # 1. The stick raises the arm until the simulator refuses the step (head), then holds.
        first.set_axis(4, -1.0)
        first.update()
        chain.until("would touch the head; stopped")
        held = arm.get_positions()
        n = chain.recorder.n_samples
        chain.tick(20)  # the stick still pushes: refused every period, said once
        assert sum("would touch" in e for e in chain.events) == 1
        np.testing.assert_array_equal(arm.get_positions(), held)
        assert chain.recorder.n_samples == n + 20  # recording goes on (the arm held still)

        # 2. Axis 4 sends 7.5 (clipped, said once); axis 3 sends NaN (ignored, said once).
        first.set_axis(4, 1.0)  # back away from the head
        first.update()
        pad.override = {4: 7.5, 3: math.nan}
        chain.tick(30)
        assert any("axis 4 sent 7.5 (outside -1..1); clipped" in e for e in chain.events)
        assert sum("axis 3 sent NaN; ignored" in e for e in chain.events) == 1
        assert arm.get_positions()[1] > held[1]  # s1 came back down: clipped to full stick
        pad.override = {}

        # 3. Unplugged mid-recording: paused, nothing lost, nothing recorded while away.
        kept = chain.recorder.trajectory()
        first.detach()
        chain.until("recording paused: gamepad unplugged")
        chain.tick(25)
        assert chain.recorder.n_samples == kept.n_steps and chain.recorder.paused

        # 4. Two pads plugged back in: the first drives, the second is ignored.
        again, second = VirtualJoystick.xbox(), VirtualJoystick.logitech()
        made += [again, second]
        chain.until("recording resumed")
        chain.until("second gamepad ignored: Logitech Gamepad F310")
        second.set_axis(3, 1.0)  # the ignored pad pushes s0: nothing moves
        second.update()
        before = arm.get_positions()
        chain.tick(10)
        np.testing.assert_array_equal(arm.get_positions(), before)
        again.set_axis(3, 1.0)
        again.update()
        chain.tick(40)
        assert arm.get_positions()[0] > before[0]

        traj = chain.recorder.trajectory()
        assert traj.n_steps > kept.n_steps + 40
        np.testing.assert_array_equal(traj.positions[: kept.n_steps], kept.positions)
        assert np.isfinite(traj.positions).all()
        assert (traj.positions >= LOWER).all() and (traj.positions <= UPPER).all()
        speed = np.abs(np.diff(traj.positions, axis=0)) * CONTROL_HZ
        assert (speed <= VELOCITY + 1e-9).all()
        assert arm.check_collision(traj.positions[-1]) is None

        # 5. The session takes the demonstration and goes on.
        effects = session.feed_demonstration(traj)
        asks = [e for e in effects if isinstance(e, Ask)]
        assert asks and asks[-1].question == Q_NAME
        assert session.state == "asking"
        records = Journal.read(session.folder.journal_path).records
        assert [r["type"] for r in records] == ["answer", "demonstration"]
        saved = read_sdk_csv(session.folder.file(records[1]["file"])).arm("left")
        np.testing.assert_array_equal(saved.positions, traj.positions)
        session.feed_answer("reach")
        assert session.pending is not None and session.pending.question != Q_NAME
    finally:
        session.close()
        pad.close()
        arm.close()
        for v in made:
            v.detach()
