"""One simulated arm shared by the screens, safe to use from thread workers.

PyBullet calls are cheap (well under a millisecond) but one client must not be driven from
two threads at once, so every access goes through :class:`SimHost`, which holds a lock. The
arm is created on first use: the home screen never pays for PyBullet.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterator

import numpy as np

from baxter_tutor.robot.ports import Arm, JogResult, PlaybackFrame
from baxter_tutor.robot.trajectory import Trajectory


def _default_arm() -> Arm:
    from baxter_tutor.robot.sim import PyBulletArm

    return PyBulletArm("left")


def quiet_import_sim() -> None:
    """Import the PyBullet backend before the app takes the terminal (its banner is silenced
    where pybullet is imported, ``robot.sim.pybullet_arm``); later imports are free."""
    import baxter_tutor.robot.sim.pybullet_arm  # noqa: F401


class SimHost:
    """A lock around one :class:`baxter_tutor.robot.ports.Arm` (the PyBullet one by default)."""

    def __init__(self, arm_factory: Callable[[], Arm] | None = None) -> None:
        self._factory = arm_factory or _default_arm
        self._arm: Arm | None = None
        self.lock = threading.RLock()

    def preload(self) -> None:
        """Load the default (PyBullet) backend now, quietly (see :func:`quiet_import_sim`)."""
        if self._factory is _default_arm:
            quiet_import_sim()

    @property
    def arm(self) -> Arm:
        with self.lock:
            if self._arm is None:
                self._arm = self._factory()
            return self._arm

    def positions(self) -> np.ndarray:
        """Current joint angles, shape ``(7,)``."""
        with self.lock:
            return self.arm.get_positions()

    def set_positions(self, q: np.ndarray) -> np.ndarray:
        """Put the arm at ``q`` (shape ``(7,)``); returns the angles actually set."""
        with self.lock:
            self.arm.set_positions(np.asarray(q, dtype=float))
            return self.arm.get_positions()

    def jog(self, velocities: np.ndarray) -> JogResult:
        """One control period at ``velocities`` (shape ``(7,)``, rad/s)."""
        with self.lock:
            return self.arm.jog(np.asarray(velocities, dtype=float))

    def play(self, trajectory: Trajectory, speed: float = 1.0) -> Iterator[PlaybackFrame]:
        """The arm's playback generator; each step is taken under the lock."""
        with self.lock:
            frames = self.arm.play(trajectory, speed=speed)
        while True:
            with self.lock:
                try:
                    frame = next(frames)
                except StopIteration:
                    return
            yield frame

    def render(self, width: int, height: int) -> np.ndarray:
        """RGB picture, shape ``(height, width, 3)`` uint8."""
        with self.lock:
            return self.arm.render(max(1, width), max(1, height))

    @property
    def control_dt(self) -> float:
        return float(self.arm.control_dt)

    def close(self) -> None:
        with self.lock:
            if self._arm is not None:
                self._arm.close()
                self._arm = None
