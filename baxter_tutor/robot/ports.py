"""The small interfaces the core talks to: a robot arm and a gamepad.

A driver for a real Baxter (baxter_interface over ROS) would implement :class:`Arm`; this
repository ships the PyBullet one in :mod:`baxter_tutor.robot.sim.pybullet_arm`. The core (dialogue,
tutoring, control scripts) only ever sees these protocols, so it runs unchanged against a
simulator, a fake in a unit test, or a robot.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from baxter_tutor.robot.joints import Side
from baxter_tutor.robot.trajectory import Trajectory


@dataclass(frozen=True)
class JogResult:
    """What one control period of teleoperation did.

    ``positions`` shape ``(7,)``: the joint angles after the step. ``limited`` names the joints
    whose command was clipped at a position or velocity limit. ``blocked`` is a sentence when the
    step was refused because it would collide (the arm then stays where it was).
    """

    positions: np.ndarray
    limited: tuple[str, ...] = ()
    blocked: str | None = None


@dataclass(frozen=True)
class PlaybackFrame:
    """One control period of a playback.

    ``sim_time`` is simulated seconds since the playback began; ``traj_time`` the trajectory's
    own time at this frame (``sim_time * speed`` plus its start). ``positions`` shape ``(7,)``.
    ``stopped`` is a sentence on the last frame when the playback stopped before a collision.
    """

    sim_time: float
    traj_time: float
    positions: np.ndarray
    stopped: str | None = None


@runtime_checkable
class Arm(Protocol):
    """One Baxter arm that can be jogged, played back and pictured."""

    side: Side
    control_dt: float

    @property
    def joint_names(self) -> list[str]: ...

    def get_positions(self) -> np.ndarray:
        """Current joint angles, shape ``(7,)``, in ``joints.SHORT_NAMES`` order."""
        ...

    def set_positions(self, q: np.ndarray) -> None:
        """Put the arm at ``q`` (shape ``(7,)``) at once, clipped to the joint limits."""
        ...

    def jog(self, velocities: np.ndarray) -> JogResult:
        """Move for one control period at ``velocities`` (shape ``(7,)``, rad/s)."""
        ...

    def play(self, trajectory: Trajectory, speed: float = 1.0) -> Iterator[PlaybackFrame]:
        """Play ``trajectory`` (this arm's joints) one control period per yielded frame."""
        ...

    def check_collision(self, q: np.ndarray) -> str | None:
        """A sentence naming the contact if pose ``q`` would touch head or torso, else None."""
        ...

    def render(self, width: int, height: int) -> np.ndarray:
        """RGB picture of the robot, shape ``(height, width, 3)``, dtype uint8."""
        ...

    def close(self) -> None: ...


@dataclass(frozen=True)
class GamepadState:
    """A snapshot of a gamepad: axes in [-1, 1] (pygame sign convention), pressed buttons."""

    axes: tuple[float, ...] = ()
    buttons: tuple[bool, ...] = ()
    hats: tuple[tuple[int, int], ...] = ()
    connected: bool = True
    name: str = ""
    events: tuple[str, ...] = field(default=())


@runtime_checkable
class Gamepad(Protocol):
    """A source of gamepad snapshots (pygame in :mod:`baxter_tutor.robot.gamepad`)."""

    def poll(self) -> GamepadState:
        """The latest state; ``connected`` is False when no pad is attached."""
        ...

    def close(self) -> None: ...
