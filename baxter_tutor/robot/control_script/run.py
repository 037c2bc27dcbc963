"""Running a control script: the jog integration a person's gamepad goes through, period by
period, optionally on an :class:`~baxter_tutor.robot.ports.Arm` whose collision check applies.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal, overload

import numpy as np

from baxter_tutor.common.errors import CollisionError
from baxter_tutor.robot.control_script.model import ControlInput, ControlScript, InputSpan
from baxter_tutor.robot.joints import CONTROL_HZ, LOWER, SHORT_NAMES, UPPER, joint_names
from baxter_tutor.robot.teleop import jog_step
from baxter_tutor.robot.trajectory import Trajectory

if TYPE_CHECKING:
    from baxter_tutor.robot import ports

__all__ = ["CollisionStop", "run_control_script"]


def _step_periods(script: ControlScript, hz: int) -> list[int]:
    """Control periods per step: cumulative rounding (keeps the total), at least 1 each."""
    bounds: list[int] = []
    prev = 0
    elapsed = 0.0
    for step in script.steps:
        elapsed += step.duration
        b = max(prev + 1, int(round(elapsed * hz)))
        bounds.append(b - prev)
        prev = b
    return bounds


@dataclass(frozen=True)
class CollisionStop:
    """Where a script run on an arm stopped because its next step would collide.

    ``time`` is the trajectory time (s) of the last safe pose (the last sample kept),
    ``line`` the script line whose step the arm refused, ``reason`` the arm's sentence
    (``left hand would touch the torso; stopped``), ``where`` the script's name.
    """

    time: float
    line: int
    reason: str
    where: str = "<control script>"

    @property
    def message(self) -> str:
        return f"{self.where}, line {self.line}: {self.reason}"

    def error(self) -> CollisionError:
        """The :class:`~baxter_tutor.common.errors.CollisionError` a strict run raises."""
        return CollisionError(
            self.message,
            hint="change that control input (direction or duration) so the arm "
            "stays clear of the head and torso",
        )


@overload
def run_control_script(
    script: ControlScript,
    *,
    arm: ports.Arm | None = None,
    hz: int = CONTROL_HZ,
    t0: float = 0.0,
    on_collision: Literal["raise"] = "raise",
) -> tuple[Trajectory, list[InputSpan]]: ...


@overload
def run_control_script(
    script: ControlScript,
    *,
    arm: ports.Arm | None = None,
    hz: int = CONTROL_HZ,
    t0: float = 0.0,
    on_collision: Literal["stop"],
) -> tuple[Trajectory, list[InputSpan], CollisionStop | None]: ...


def run_control_script(
    script: ControlScript,
    *,
    arm: ports.Arm | None = None,
    hz: int = CONTROL_HZ,
    t0: float = 0.0,
    on_collision: Literal["raise", "stop"] = "raise",
) -> tuple[Trajectory, list[InputSpan]] | tuple[Trajectory, list[InputSpan], CollisionStop | None]:
    """Integrate the script at ``hz`` into a trajectory of the script's arm.

    Each control period applies the line's joint velocities through
    :func:`~baxter_tutor.robot.teleop.jog_step` (clipped at the position and velocity limits), or
    through ``arm.jog`` when an :class:`~baxter_tutor.robot.ports.Arm` is given (which is first put
    at ``script.start`` and whose collision check then applies). Durations are rounded to whole
    periods cumulatively, every step lasting at least one period.

    Returns
    -------
    trajectory : Trajectory
        ``n_steps = 1 + total periods`` samples at ``t0 + k / hz``; positions shape
        ``(n_steps, 7)`` for ``<arm>_s0`` .. ``<arm>_w2``; gripper ``{arm: 100}`` (open).
    spans : list of InputSpan
        One per control input, in order: its trajectory start and end time.
    stop : CollisionStop or None
        Only with ``on_collision="stop"``: where the arm refused a step, or None when the
        whole script ran.

    When the arm refuses a step because it would collide: with ``on_collision="raise"``
    (the default) :class:`~baxter_tutor.common.errors.CollisionError` naming the script line is
    raised; with ``"stop"`` the run ends there, as a person's demonstration does when the
    simulator holds the arm: the trajectory holds the samples up to the last safe pose
    (``n_steps = 1 +`` the periods run before the refused one; 1 when the very first was
    refused), ``spans`` the inputs up to it (the interrupted one cut at the stop, left out
    if it had not moved yet), and ``stop`` says where and why.
    """
    if on_collision not in ("raise", "stop"):
        raise ValueError(f"on_collision must be 'raise' or 'stop', not {on_collision!r}")
    if hz <= 0:
        raise ValueError("hz must be positive")
    dt = 1.0 / hz
    if arm is not None:
        if arm.side != script.arm:
            raise ValueError(f"the script drives the {script.arm} arm, not the {arm.side} arm")
        if abs(arm.control_dt - dt) > 1e-9:
            raise ValueError(f"arm control period {arm.control_dt} s does not match hz={hz}")
        arm.set_positions(np.array(script.start))
        q = np.array(arm.get_positions(), dtype=float)
    else:
        q = np.clip(np.array(script.start, dtype=float), LOWER, UPPER)
    periods = _step_periods(script, hz)
    total = int(sum(periods))
    positions = np.empty((total + 1, 7))
    positions[0] = q
    spans: list[InputSpan] = []
    k = 0
    n_input = 0
    where = script.path or "<control script>"
    stop: CollisionStop | None = None
    for step, count in zip(script.steps, periods, strict=True):
        v = np.zeros(7)
        if isinstance(step, ControlInput):
            for name, rate in step.rates.items():
                v[SHORT_NAMES.index(name)] = rate
        begin = k
        for _ in range(count):
            if arm is None:
                q, _, _ = jog_step(q, v, dt)
            else:
                result = arm.jog(v)
                if result.blocked:
                    stop = CollisionStop(t0 + k * dt, step.line, str(result.blocked), where)
                    if on_collision == "raise":
                        raise stop.error()
                    break
                q = np.array(result.positions, dtype=float)
            k += 1
            positions[k] = q
        if isinstance(step, ControlInput) and (stop is None or k > begin):
            spans.append(
                InputSpan(
                    index=n_input,
                    label=step.label,
                    part=step.part,
                    joints=tuple(step.rates),
                    start=t0 + begin * dt,
                    end=t0 + k * dt,
                )
            )
            n_input += 1
        if stop is not None:
            break
    if stop is not None:
        total = k
        positions = positions[: total + 1]
    times = t0 + np.arange(total + 1) * dt
    traj = Trajectory(
        times=times,
        positions=positions,
        joint_names=tuple(joint_names(script.arm)),
        grippers={script.arm: np.full(total + 1, 100.0)},
    )
    if on_collision == "stop":
        return traj, spans, stop
    return traj, spans
