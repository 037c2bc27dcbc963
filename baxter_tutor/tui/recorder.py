"""Recording a demonstration from the keyboard (or a gamepad) in a thread worker.

The loop runs at the control rate (100 Hz): each period it asks the mapping for joint
velocities, jogs the simulated arm one period (``ports.Arm.jog``, which integrates with
``teleop.jog_step``, so limits hold) and appends the angles to the recording.

Keyboard semantics follow the Baxter SDK's ``joint_position_keyboard.py`` keys (9/6 s0, 8/7
s1, o/y e0, i/u e1, l/h w0, k/j w1, ./n w2); a press moves its joint at the mapping's speed
for its hold time (0.5 rad/s for 0.2 s: the SDK's 0.1 rad step). The mapping is
``baxter_tutor.robot.gamepad.mapping.KeyboardMapper``, run on the recording's own clock.

``realtime=False`` (tests, benchmarks) runs on simulated time: idle stretches with no key
held are skipped instead of recorded, so the same key presses always give the same
recording, and nothing waits on the wall clock.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from baxter_tutor.robot.joints import CONTROL_DT, joint_names
from baxter_tutor.robot.trajectory import Trajectory
from baxter_tutor.tui.simhost import SimHost

#: A sample counts as still when no joint moved more than this (rad) since the one before.
STILL_TOLERANCE = 1e-4


@dataclass(frozen=True)
class Trimmed:
    """A recording without its still head and tail.

    ``trajectory`` starts at t = 0 at the last still sample before the first move and ends at
    the first still sample after the last one (None when the arm never moved); ``head`` and
    ``tail`` are the seconds cut off at each end.
    """

    trajectory: Trajectory | None
    head: float
    tail: float

    def describe(self) -> str:
        """``trimmed 3.1 s still at the start, 2.0 s at the end`` (what the preview says)."""
        return f"trimmed {self.head:.1f} s still at the start, {self.tail:.1f} s at the end"


def trim_still(traj: Trajectory, tolerance: float = STILL_TOLERANCE) -> Trimmed:
    """Cut the still stretches off both ends of a recording (shape ``(n, 7)``).

    A demonstration is recorded from the first move until Enter, so its end holds the time the
    person took to reach for the key, and a gamepad's start the time to reach for the stick;
    neither is part of the motion that will replace a segment. Pauses inside it are kept.
    """
    q = np.asarray(traj.positions, dtype=float)
    steps = np.any(np.abs(np.diff(q, axis=0)) > tolerance, axis=1)  # (n - 1,)
    if not steps.any():
        return Trimmed(None, float(traj.duration), 0.0)
    first = int(np.argmax(steps))  # sample `first` is the last still one before the move
    last = len(steps) - int(np.argmax(steps[::-1]))  # the first still sample after it
    times = traj.times[first : last + 1]
    grippers = {k: v[first : last + 1] for k, v in traj.grippers.items()}
    cut = Trajectory(times - times[0], q[first : last + 1], traj.joint_names, grippers)
    return Trimmed(
        cut,
        head=float(traj.times[first] - traj.times[0]),
        tail=float(traj.times[-1] - traj.times[last]),
    )


class _MapperKeys:
    """``baxter_tutor.robot.gamepad.mapping.KeyboardMapper`` on the recorder's clock."""

    def __init__(self, clock: Callable[[], float]) -> None:
        from baxter_tutor.robot.gamepad.mapping import KeyboardMapper

        self.mapper = KeyboardMapper(clock=clock)

    def press(self, key: str) -> bool:
        if not self.mapper.handles(key):
            return False
        self.mapper.key(key)
        return True

    def velocities(self) -> np.ndarray:
        return np.asarray(self.mapper.update().velocities, dtype=float)

    def release_all(self) -> None:
        self.mapper.release_all()


class Recorder:
    """One demonstration in progress.

    ``on_tick(q, limited, elapsed)`` is called from the worker thread every
    ``1 / fps`` seconds (and at the end) so the screen can refresh its view; ``pad`` is an
    optional callable returning gamepad velocities (shape ``(7,)``) or None when unplugged:
    a pad that goes away mid-recording pauses it (``on_pause(True)``; nothing recorded is
    lost, time does not advance) until it is back or a key moves the arm.

    ``start_on_motion`` (demonstrations and novice attempts): nothing is recorded before the
    first key or stick movement, so the time the person takes to get ready is not part of it.
    """

    def __init__(
        self,
        host: SimHost,
        *,
        side: str = "left",
        realtime: bool = True,
        keys: Any = None,
        pad: Callable[[], np.ndarray | None] | None = None,
        on_tick: Callable[[np.ndarray, tuple[str, ...], float], None] | None = None,
        fps: float = 20.0,
        on_pause: Callable[[bool], None] | None = None,
        start_on_motion: bool = False,
    ) -> None:
        self.host = host
        self.side = side
        self.realtime = realtime
        self.keys = keys if keys is not None else _MapperKeys(lambda: self._sim_time)
        self.pad = pad
        self.on_tick = on_tick
        self.fps = fps
        self._cond = threading.Condition()
        self._stop = False
        self._sim_time = 0.0
        self.key_presses = 0
        self.press_times: list[float] = []  # wall clock of each accepted press (latency)
        self.command_times: list[float] = []  # wall clock of the first jog after each press
        self._pending_latency = 0
        self._pad_seen = False
        self.paused = False
        self.on_pause = on_pause
        self.start_on_motion = start_on_motion
        self.started = not start_on_motion
        self.n_samples = 0
        #: the newest recorded pose, shape ``(7,)`` (None before the recording starts)
        self.q: np.ndarray | None = None

    # ---- UI thread
    def press(self, key: str) -> bool:
        """A key from the terminal: True when it is a joint key (it then moves the arm)."""
        with self._cond:
            ok = self.keys.press(key)
            if ok:
                self.key_presses += 1
                self.press_times.append(time.perf_counter())
                self._pending_latency += 1
                self._cond.notify_all()
            return ok

    def stop(self) -> None:
        """End the recording (the worker returns the trajectory)."""
        with self._cond:
            self._stop = True
            self._cond.notify_all()

    @property
    def elapsed(self) -> float:
        return self._sim_time

    def wait_for(self, predicate: Callable[[Recorder], bool], timeout: float) -> bool:
        """Block (a test's or a benchmark's thread, never the UI) until ``predicate(self)``
        holds, re-checked after every recorded sample and pause change; False on timeout."""
        with self._cond:
            return self._cond.wait_for(lambda: predicate(self), timeout)

    # ---- worker thread
    def run(self, cancelled: Callable[[], bool] = lambda: False) -> Trajectory:
        """The control loop; returns the recording, shape ``(n, 7)`` at 100 Hz from t = 0."""
        dt = CONTROL_DT
        q = self.host.positions()
        times = [0.0]
        rows = [q.copy()]
        with self._cond:
            self.n_samples = 1
            self.q = q.copy()
            self._cond.notify_all()
        wall0 = time.perf_counter()
        last_tick = -1.0
        k = 0
        limited: tuple[str, ...] = ()
        while True:
            with self._cond:
                if self._stop or cancelled():
                    break
                v = self.keys.velocities()
                if not self.realtime and not np.any(v) and self.pad is None:
                    # Simulated time: wait for the next key instead of recording stillness.
                    self._cond.wait(timeout=0.5)
                    continue
                latency_due = self._pending_latency
                self._pending_latency = 0
            if self.pad is not None:
                pv = self.pad()
                if pv is not None:
                    self._pad_seen = True
                    v = v + np.asarray(pv, dtype=float)
                paused = pv is None and self._pad_seen and not np.any(v)
                if paused != self.paused:
                    with self._cond:
                        self.paused = paused
                        self._cond.notify_all()
                    if self.on_pause is not None:
                        self.on_pause(paused)
                if paused:  # unplugged mid-recording: keep what we have, record nothing
                    with self._cond:
                        if not self._stop:
                            self._cond.wait(timeout=dt)
                    wall0 = time.perf_counter() - k * dt  # no catching up after the pause
                    continue
            if not self.started:
                if not np.any(v):  # not moving yet: wait for the first key or stick input
                    with self._cond:
                        if not self._stop:
                            self._cond.wait(timeout=dt)
                    wall0 = time.perf_counter() - k * dt
                    continue
                self.started = True
            result = self.host.jog(v)
            if latency_due:
                stamp = time.perf_counter()
                self.command_times.extend([stamp] * latency_due)
            k += 1
            q = result.positions
            limited = result.limited
            times.append(k * dt)
            rows.append(np.asarray(q, dtype=float).copy())
            with self._cond:
                self._sim_time = k * dt
                self.n_samples = len(rows)
                self.q = rows[-1]
                self._cond.notify_all()
            if self.on_tick is not None and (
                self._sim_time - last_tick >= 1.0 / self.fps or last_tick < 0
            ):
                last_tick = self._sim_time
                self.on_tick(q, limited, self._sim_time)
            if self.realtime:
                delay = wall0 + k * dt - time.perf_counter()
                if delay > 0:
                    with self._cond:
                        if not self._stop:
                            self._cond.wait(timeout=delay)
        if self.on_tick is not None:
            self.on_tick(q, limited, self._sim_time)
        return Trajectory(np.array(times), np.array(rows), tuple(joint_names(self.side)))  # type: ignore[arg-type]
