"""Record a teleoperated demonstration at the control rate, surviving gamepad unplugs.

Core-safe (no pygame): it takes :class:`~baxter_tutor.robot.gamepad.mapping.TeleopCommand` objects
from any source (gamepad mapper, keyboard mapper, a test) and an arm's ``jog`` function.

Unplugging the pad pauses the recording and says so; every sample recorded so far is kept;
plugging a pad back in resumes it. Time does not advance while paused: the samples stay one
control period apart, so the demonstration reads as if the pause had not happened (the arm did
not move during it). This is the issue's "unplug during a demonstration pauses the recording
and says so; nothing recorded is lost".
"""

from __future__ import annotations

import threading
from collections.abc import Callable

import numpy as np

from baxter_tutor.common.errors import SessionError
from baxter_tutor.robot.gamepad.mapping import GRIPPER_OPEN, TeleopCommand
from baxter_tutor.robot.joints import CONTROL_HZ, Side, joint_names
from baxter_tutor.robot.ports import JogResult
from baxter_tutor.robot.trajectory import Trajectory

JogFunction = Callable[[np.ndarray], JogResult | np.ndarray]


class TeleopRecorder:
    """Accumulates one arm's positions, one sample per :meth:`step` (one control period).

    Parameters
    ----------
    jog : callable ``velocities (7,) -> JogResult | positions (7,)``
        Moves the arm one control period (``Arm.jog``, or a closure over
        :func:`baxter_tutor.robot.teleop.jog_step`).
    start : array, shape ``(7,)``, optional
        The arm's pose when recording starts; recorded as the first sample at ``start_time``.
    side : the arm's side (names the trajectory's joints ``left_s0``...).
    hz : sample rate; one sample per step, times ``start_time + k / hz``.
    gripper : the gripper position (0 closed .. 100 open) at the start.

    Thread-safe: the input thread may call :meth:`step` while the UI calls :meth:`trajectory`.
    """

    def __init__(
        self,
        jog: JogFunction,
        start: np.ndarray | None = None,
        *,
        side: Side = "left",
        hz: float = CONTROL_HZ,
        gripper: float = GRIPPER_OPEN,
        start_time: float = 0.0,
    ) -> None:
        self._jog = jog
        self.side: Side = side
        self.hz = float(hz)
        self.start_time = float(start_time)
        self._gripper = float(gripper)
        self._times: list[float] = []
        self._positions: list[np.ndarray] = []
        self._grippers: list[float] = []
        self._lock = threading.Lock()
        self._paused_by: str | None = None  # None, "user" or "unplug"
        self.last_blocked: str | None = None
        if start is not None:
            self._append(np.asarray(start, dtype=float))

    # ------------------------------------------------------------------ state
    @property
    def paused(self) -> bool:
        return self._paused_by is not None

    @property
    def n_samples(self) -> int:
        with self._lock:
            return len(self._times)

    @property
    def duration(self) -> float:
        """Seconds of recorded motion (paused time excluded)."""
        n = self.n_samples
        return max(0, n - 1) / self.hz

    def pause(self) -> None:
        """Stop recording (and moving) until :meth:`resume`; nothing recorded is dropped."""
        self._paused_by = "user"

    def resume(self) -> None:
        """Continue after :meth:`pause` or an unplug; the next sample follows the last one."""
        self._paused_by = None

    def _append(self, q: np.ndarray) -> None:
        with self._lock:
            self._times.append(self.start_time + len(self._times) / self.hz)
            self._positions.append(np.array(q, dtype=float).reshape(7))
            self._grippers.append(self._gripper)

    # ------------------------------------------------------------------ recording
    def step(self, command: TeleopCommand) -> list[str]:
        """Apply one control period's ``command`` and record the resulting pose.

        Returns sentences for the user: paused on unplug, resumed on reconnect, a blocked step.
        A disconnected command pauses; a connected one resumes a pause caused by an unplug (a
        pause asked for with :meth:`pause` stays until :meth:`resume`).
        """
        events: list[str] = []
        if not command.connected:
            if self._paused_by is None:
                self._paused_by = "unplug"
                events.append(
                    f"recording paused: gamepad unplugged ({self.n_samples} samples kept); "
                    "plug it back in to continue"
                )
            return events
        if self._paused_by == "unplug":
            self._paused_by = None
            events.append(f"recording resumed ({self.n_samples} samples so far)")
        if self._paused_by is not None:
            return events
        if command.gripper is not None:
            self._gripper = float(command.gripper)
        result = self._jog(np.asarray(command.velocities, dtype=float))
        if isinstance(result, JogResult):
            q = result.positions
            if result.blocked and result.blocked != self.last_blocked:
                events.append(result.blocked)
            self.last_blocked = result.blocked
        else:
            q = np.asarray(result, dtype=float)
        self._append(q)
        return events

    def trajectory(self) -> Trajectory:
        """Everything recorded so far, shape ``(n_samples, 7)``, with the arm's gripper.

        Raises :class:`SessionError` when nothing has been recorded yet.
        """
        with self._lock:
            if not self._times:
                raise SessionError(
                    "nothing has been recorded yet",
                    hint="move the arm with the gamepad or keys before stopping the recording",
                )
            return Trajectory(
                np.array(self._times),
                np.vstack(self._positions),
                tuple(joint_names(self.side)),
                {self.side: np.array(self._grippers)},
            )
