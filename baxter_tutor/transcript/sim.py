"""The simulated arm of a transcript run, created at the first effect that moves it.

Why apart from the runner: it is the only part of the transcript front end that touches
PyBullet (lazily, so ``--no-sim`` never imports it), and pybullet's import banner must not
reach the dialogue-only stdout.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from baxter_tutor.robot.trajectory import Trajectory

__all__ = ["TranscriptSim"]


class TranscriptSim:
    """The simulated arm, created at the first effect that moves it."""

    def __init__(self, side: str, speed: float) -> None:
        self.side = side
        self.speed = speed
        self._arm: Any = None

    @property
    def arm(self) -> Any:
        if self._arm is None:
            # pybullet's banner never reaches the dialogue's stdout: robot.sim silences it
            from baxter_tutor.robot.sim import PyBulletArm

            self._arm = PyBulletArm(self.side)  # type: ignore[arg-type]
        return self._arm

    def play(self, traj: Trajectory) -> tuple[float, str] | None:
        """Play; ``(time, reason)`` if the arm stopped before a collision, else None."""
        last = None
        for frame in self.arm.play(traj, speed=self.speed):
            last = frame
            if frame.stopped:
                return float(frame.traj_time), str(frame.stopped)
        del last
        return None

    def move_to(self, pose: np.ndarray) -> None:
        self.arm.set_positions(np.asarray(pose, dtype=float))

    def close(self) -> None:
        if self._arm is not None:
            self._arm.close()
            self._arm = None
