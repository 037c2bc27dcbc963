"""Control scripts: gamepad input over time as text, one control input per line.

A control script says what a person does with the gamepad: which joints they push, in which
direction, for how long, with pauses between (``docs/control-scripts.md``). The gold standard
"Hello, please" and the simulated experts are written in it. :func:`run_control_script` turns a
script into a :class:`~baxter_tutor.robot.trajectory.Trajectory` through the same jog integration
the gamepad uses (:func:`baxter_tutor.robot.teleop.jog_step`, or an
:class:`~baxter_tutor.robot.ports.Arm` so that a collision stops it), so a scripted motion
obeys exactly the limits a human's does.

Example::

    # Hello, please: the gold standard
    arm left
    start untuck
    rate 0.5
    part Hello
    s1- e1+ 1.2s   # raise the arm
    wait 0.5s

The package is split by responsibility: :mod:`~baxter_tutor.robot.control_script.model` (the
parsed script's value types), :mod:`~baxter_tutor.robot.control_script.parser` (text to a
script, line-numbered errors), :mod:`~baxter_tutor.robot.control_script.run` (a script to a
trajectory) and :mod:`~baxter_tutor.robot.control_script.writer` (a script back to text).
Import the names from here.
"""

from __future__ import annotations

from baxter_tutor.robot.control_script.model import (
    DEFAULT_RATE,
    DIRECTIVES,
    MAX_DURATION,
    MAX_TOTAL_DURATION,
    ControlInput,
    ControlScript,
    InputSpan,
    Wait,
)
from baxter_tutor.robot.control_script.parser import load_control_script, parse_control_script
from baxter_tutor.robot.control_script.run import CollisionStop, run_control_script
from baxter_tutor.robot.control_script.writer import format_control_script

__all__ = [
    "DEFAULT_RATE",
    "DIRECTIVES",
    "MAX_DURATION",
    "MAX_TOTAL_DURATION",
    "CollisionStop",
    "ControlInput",
    "ControlScript",
    "InputSpan",
    "Wait",
    "format_control_script",
    "load_control_script",
    "parse_control_script",
    "run_control_script",
]
